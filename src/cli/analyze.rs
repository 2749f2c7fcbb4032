//! `beltsim-rapier analyze RESULTS.jsonl...`: the regimes per (A, mu) and the paper's fits, as
//! a table beside the paper's values, and `fits.json`.

use crate::analysis::{self, report};
use crate::output::out_dir_or_inputs;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct AnalyzeArgs {
    /// Results files (JSON lines from `sweep`; shards or several sweeps together).
    #[arg(required = true, value_name = "RESULTS.jsonl")]
    pub results: Vec<PathBuf>,
    /// Directory for fits.json; default: the directory of the first results file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn execute(args: AnalyzeArgs) -> anyhow::Result<()> {
    let a = analysis::analyze_files(&args.results)?;
    for w in &a.warnings {
        eprintln!("warning: {w}");
    }
    print!("{}", report::report(&a));
    let path = analysis::write_fits(&a, &out_dir_or_inputs(&args.out, &args.results))?;
    println!("\nwrote {}", path.display());
    Ok(())
}
