//! `beltsim-rapier compare-model RESULTS.jsonl... [--model FILE] --out DIR`: the arch-and-belt
//! model and the paper's piecewise law against sweep results (`crate::outflow_model::compare`):
//! DIR/comparison.md, DIR/comparison.json and a Q(v) and a P(v) figure per (A, mu).

use super::ResultsFiles;
use crate::analysis;
use crate::files::write_atomic;
use crate::outflow_model::compare::{compare, markdown};
use crate::outflow_model::stored::ModelFile;
use anyhow::Context;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct CompareModelArgs {
    #[command(flatten)]
    pub files: ResultsFiles,
    /// Model file; default: the committed assets/outflow_model.json.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

pub fn execute(args: CompareModelArgs) -> anyhow::Result<()> {
    let model = ModelFile::load(args.model.as_deref())?;
    let a = analysis::analyze_files(&args.files.results)?;
    let dir = args.files.out_dir();
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create --out directory {}", dir.display()))?;
    let c = compare(&model, &a);
    let md = markdown(&c);
    write_atomic(&dir.join("comparison.md"), md.as_bytes())?;
    write_atomic(
        &dir.join("comparison.json"),
        serde_json::to_string_pretty(&c)?.as_bytes(),
    )?;
    let figs = crate::figures::outflow_model::write_model_figures(&a, &model.constants, &dir)?;
    print!("{}", md.split("\n\n").next().unwrap_or_default());
    println!(
        "\nwrote comparison.md, comparison.json and {} figure files in {}",
        figs.len(),
        dir.display()
    );
    Ok(())
}
