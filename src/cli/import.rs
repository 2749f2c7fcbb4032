//! `beltsim-rapier import lammps`: a finished LAMMPS run of an exported deck into our crossings
//! and summary (the same measurement as `run`'s).

use crate::lammps::import;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ImportArgs {
    #[command(subcommand)]
    pub source: ImportSource,
}

#[derive(clap::Subcommand, Debug)]
pub enum ImportSource {
    /// The band dump and log of a deck made by `export lammps`: crossings interpolated between
    /// the two dump frames around the barrier plane (the dump interval bounds the timing error),
    /// Q ± error and P measured with the scenario's window rules.
    Lammps(LammpsImportArgs),
}

#[derive(clap::Args, Debug)]
pub struct LammpsImportArgs {
    /// The run's directory, its dump.crossings or its log.lammps (scenario.json and log.lammps
    /// are read from the same directory).
    pub path: PathBuf,
    /// Write summary.json, crossings.csv and flow.csv into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn execute(args: ImportArgs) -> anyhow::Result<()> {
    match args.source {
        ImportSource::Lammps(a) => {
            let imp = import::import(&a.path)?;
            if let Some(dir) = &a.out {
                imp.write(dir)?;
            }
            let d = &imp.dump;
            eprintln!(
                "{} dump frames every {} steps ({} sqrt(d/g): the bound on each crossing's timing error); \
                 {} crossings not bracketed by two frames, {} across a gap",
                d.frames, d.dump_every, d.frame_interval, d.unbracketed, d.gapped
            );
            if a.json {
                println!("{}", imp.summary_json());
            } else {
                let s = crate::output::summary::Summary::new(&imp.scenario, &imp.record);
                print!("{}", s.to_text());
            }
            Ok(())
        }
    }
}
