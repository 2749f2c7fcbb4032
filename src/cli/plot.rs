//! `beltsim-rapier plot RESULTS.jsonl...`: the paper's Figs. 2-5 from sweep results, as PNG and
//! SVG (the figures are `crate::figures::paper`).

use super::ResultsFiles;
use crate::analysis;
use crate::figures::paper::{write_paper_figures, Written};
use anyhow::Context;

#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    #[command(flatten)]
    pub files: ResultsFiles,
}

pub fn execute(args: PlotArgs) -> anyhow::Result<()> {
    crate::draw::font::register_fonts()?;
    let a = analysis::analyze_files(&args.files.results)?;
    for w in &a.warnings {
        eprintln!("warning: {w}");
    }
    let dir = args.files.out_dir();
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create --out directory {}", dir.display()))?;
    let written = write_paper_figures(&a, &dir)?;
    for w in &written {
        match w {
            Written::Files([png, svg]) => println!("wrote {} and {}", png.display(), svg.display()),
            Written::Skipped(name, why) => println!("skipped {name}: {why}"),
        }
    }
    let n = written
        .iter()
        .filter(|w| matches!(w, Written::Files(_)))
        .count();
    println!("{n} of {} figures written", written.len());
    Ok(())
}
