//! `beltsim-rapier export lammps`: a LAMMPS input deck and data file for a scenario.

use crate::lammps::deck;
use crate::scenario::Scenario;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    #[command(subcommand)]
    pub target: ExportTarget,
}

#[derive(clap::Subcommand, Debug)]
pub enum ExportTarget {
    /// LAMMPS (units lj, 2-D, gran/hooke/history, wall/gran/region): in.beltsim, data.beltsim
    /// and scenario.json; run it with `lmp -in in.beltsim` (or `mpirun -np P lmp -in in.beltsim`)
    /// in that directory, then `beltsim-rapier import lammps DIR`. The belt must be the
    /// spring-free one (--set belt.shear_spring=false); the walls axis-aligned segments and
    /// circles (builders flat, double, obstacle).
    Lammps(LammpsExportArgs),
}

#[derive(clap::Args, Debug)]
pub struct LammpsExportArgs {
    /// Scenario JSON (keys it omits keep the paper's defaults); none: the embedded paper system.
    pub config: Option<PathBuf>,
    /// Override a key by its dotted path, e.g. --set belt.velocity=6 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Directory to write the deck into.
    #[arg(long, default_value = "lammps")]
    pub out: PathBuf,
}

pub fn execute(args: ExportArgs) -> anyhow::Result<()> {
    match args.target {
        ExportTarget::Lammps(a) => {
            let s = Scenario::load(a.config.as_deref(), &a.sets)?;
            let e = deck::export(&s, &a.out)?;
            eprintln!(
                "wrote {} ({} walls, band dump every {} steps = {} sqrt(d/g)), {} and {} in {}",
                deck::INPUT,
                e.walls,
                e.dump_every,
                e.dump_every as f64 * s.time.dt,
                deck::DATA,
                deck::SCENARIO,
                e.dir.display()
            );
            eprintln!(
                "run: cd {} && lmp -in {}   then: beltsim-rapier import lammps {} --out DIR",
                e.dir.display(),
                deck::INPUT,
                e.dir.display()
            );
            Ok(())
        }
    }
}
