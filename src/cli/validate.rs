//! `beltsim-rapier validate`: every analytic case on both engines and the statistical
//! cross-check of the same discharge; prints the table, writes it as Markdown.

use crate::validate::engines;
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
    /// Only the LAMMPS comparison (part of the full version): 300 disks, 3 seeds, v = 0.5 and 6,
    /// LAMMPS against both engines with belt.shear_spring = false.
    #[arg(long, conflicts_with = "quick")]
    pub lammps: bool,
}

pub fn execute(args: ValidateArgs) -> anyhow::Result<()> {
    // The table is written at the end of minutes of runs: its place is checked first.
    let default_out = (!args.quick && !args.lammps).then(|| PathBuf::from("validation/engines.md"));
    if let Some(path) = args.out.as_ref().or(default_out.as_ref()) {
        crate::files::check_writable_file("--out", path).map_err(anyhow::Error::msg)?;
    }
    if args.lammps {
        let (table, n, failed) = crate::validate::lammps::section()?;
        print!("{table}");
        if let Some(path) = &args.out {
            crate::files::write_atomic(path, table.as_bytes())?;
        }
        if failed > 0 {
            anyhow::bail!("{failed} of {n} LAMMPS comparison cases failed");
        }
        return Ok(());
    }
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
    rows.extend(crate::validate::geometries::outlet_rows(disks, seeds, 2.0));
    let mut table = engines::markdown(&rows);
    let mut failed = rows.iter().filter(|r| !r.pass).count();
    let mut total = rows.len();
    if !args.quick {
        let (t, n, f) = crate::validate::lammps::section()?;
        table.push_str(
            "\nLAMMPS against both engines (spring-free belt, the law all three run):\n\n",
        );
        table.push_str(&t);
        failed += f;
        total += n;
    }
    print!("{table}");
    let out = args
        .out
        .or_else(|| (!args.quick).then(|| PathBuf::from("validation/engines.md")));
    if let Some(path) = out {
        let seconds = start.elapsed().as_secs_f64();
        let doc = engines::document(&command, seconds, &table, total - failed, total);
        if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        crate::files::write_atomic(&path, doc.as_bytes())?;
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {total} validation cases failed");
    }
    eprintln!(
        "all {} cases pass ({:.0} s)",
        total,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
