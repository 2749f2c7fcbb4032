//! `beltsim-rapier validate`: every analytic case on both engines and the statistical
//! cross-check of the same discharge; prints the table, writes it as Markdown.

use crate::validation::engines;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ValidateArgs {
    /// The CI-sized version: 300-disk discharges, 2 seeds (full: 1000 disks, 3 seeds).
    #[arg(long)]
    pub quick: bool,
    /// Where to write the Markdown table (default: validation/engines.md for the full version,
    /// nothing for --quick).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn execute(args: ValidateArgs) -> anyhow::Result<()> {
    let (disks, seeds) = if args.quick { (300, 2) } else { (1000, 3) };
    let command = format!(
        "beltsim-rapier validate{}",
        if args.quick { " --quick" } else { "" }
    );
    let start = std::time::Instant::now();
    eprintln!("analytic cases on both engines ...");
    let mut rows = engines::analytic_rows();
    eprintln!("discharges: N = {disks}, {seeds} seeds per engine, v = 0.5 and 6 sqrt(d g) ...");
    rows.extend(engines::discharge_rows(disks, seeds, &[0.5, 6.0]));
    eprintln!("two outlets: N = {disks}, {seeds} seeds per engine, v = 2 sqrt(d g) ...");
    rows.extend(crate::validation::geometries::outlet_rows(
        disks, seeds, 2.0,
    ));
    let table = engines::markdown(&rows);
    print!("{table}");
    let failed = rows.iter().filter(|r| !r.pass).count();
    let out = args
        .out
        .or_else(|| (!args.quick).then(|| PathBuf::from("validation/engines.md")));
    if let Some(path) = out {
        let doc = format!(
            "# Engine validation\n\nCommand: `{command}` ({:.0} s wall on this machine).\n\
             Analytic values from SPEC.md; the discharge rows compare the means over seeds of the two \
             engines within three combined standard errors (the spread between seeds, floored by the \
             runs' own batch-means errors).\n\n{table}\n{} of {} cases pass.\n",
            start.elapsed().as_secs_f64(),
            rows.len() - failed,
            rows.len()
        );
        if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        crate::output::write_atomic(&path, doc.as_bytes())?;
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {} validation cases failed", rows.len());
    }
    eprintln!(
        "all {} cases pass ({:.0} s)",
        rows.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
