//! `beltsim-rapier analyze RESULTS.jsonl...`: the regimes per (A, mu) and the paper's fits, as
//! a table beside the paper's values, and `fits.json` (the analysis is `crate::analysis`).

use super::ResultsFiles;
use crate::analysis::{self, report};

#[derive(clap::Args, Debug)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub files: ResultsFiles,
}

pub fn execute(args: AnalyzeArgs) -> anyhow::Result<()> {
    let a = analysis::analyze_files(&args.files.results)?;
    for w in &a.warnings {
        eprintln!("warning: {w}");
    }
    print!("{}", report::report(&a));
    let path = analysis::write_fits(&a, &args.files.out_dir())?;
    println!("\nwrote {}", path.display());
    Ok(())
}
