//! `beltsim-rapier plot RESULTS.jsonl...`: the paper's Figs. 2-5 from sweep results, as PNG and
//! SVG (the figures are `crate::figures::paper`).

use crate::analysis;
use crate::figures::paper::{write_paper_figures, Written};
use crate::output::out_dir_or_inputs;
use anyhow::Context;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// Results files (JSON lines from `sweep`; shards or several sweeps together).
    #[arg(required = true, value_name = "RESULTS.jsonl")]
    pub results: Vec<PathBuf>,
    /// Directory for the figures; default: the directory of the first results file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn execute(args: PlotArgs) -> anyhow::Result<()> {
    crate::draw::font::register_fonts()?;
    let a = analysis::analyze_files(&args.results)?;
    for w in &a.warnings {
        eprintln!("warning: {w}");
    }
    let dir = out_dir_or_inputs(&args.out, &args.results);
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
