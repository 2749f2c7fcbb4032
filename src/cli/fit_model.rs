//! `beltsim-rapier fit-model RESULTS.jsonl... [--fields DIR ...] --out FILE`: the arch-and-belt
//! model's constants fitted to sweep results (and the outlet packings of `run --fields`
//! directories), written as a model file for `predict --model` (`crate::outflow_model::fit`).

use crate::outflow_model::fit::{fit, read_flows, read_packing};
use crate::outflow_model::PackingLaw;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct FitModelArgs {
    /// Results files (JSON lines from `sweep`).
    #[arg(required = true, value_name = "RESULTS.jsonl")]
    pub results: Vec<PathBuf>,
    /// `run --fields` directories whose outlet packing (fields.json) pins the dilatancy.
    #[arg(long = "fields", value_name = "DIR")]
    pub fields: Vec<PathBuf>,
    /// The packing law's form: `specific_volume`, n = n0 / (1 + beta r d/W) (the committed
    /// model's), or `linear`, n = n0 (1 - beta r d/W) (the first model's; validation/outflow_model/REPORT.md).
    #[arg(long, value_enum, default_value = "specific_volume")]
    pub packing: PackingLaw,
    /// The model file to write.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn execute(args: FitModelArgs) -> anyhow::Result<()> {
    let flows = read_flows(&args.results)?;
    let packings = args
        .fields
        .iter()
        .map(|d| read_packing(d))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let inputs = args
        .results
        .iter()
        .chain(args.fields.iter())
        .map(|p| p.display().to_string())
        .collect();
    let m = fit(&flows, &packings, args.packing, inputs)?;
    m.write(&args.out)?;
    let (c, f) = (&m.constants, &m.fit);
    println!(
        "fitted on {} flow points and {} packings, {} (A, mu) group(s), packing law {}: chi2 = {:.2} for {} dof",
        m.fitted_on.flow_points,
        m.fitted_on.packing_points,
        m.fitted_on.groups.len(),
        c.packing.name(),
        f.chi2,
        f.dof
    );
    println!(
        "  density n0          = {} disks per d^2 ({:.5})",
        f.density.fmt(4),
        c.density
    );
    println!(
        "  arch height ratio   = {} ({:.5})",
        f.arch_height_ratio.fmt(4),
        c.arch_height_ratio
    );
    println!(
        "  dilatancy beta      = {} d ({:.5})",
        f.dilatancy.fmt(4),
        c.dilatancy
    );
    if let Some(p) = &f.reference_packing {
        println!("  reference packing   = {} (nuisance)", p.fmt(4));
    }
    println!("wrote {}", args.out.display());
    Ok(())
}
