//! The command line: parsing and dispatch; each subcommand lives in its own file.

pub mod run;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "beltsim-rapier",
    version,
    about = "Granular flow of disks driven by a conveyor belt through an aperture (DEM).",
    long_about = "Granular flow of disks driven by a conveyor belt through an aperture (DEM).\n\n\
        Reduced units: lengths in disk diameters d, masses in disk masses m, time in sqrt(d/g), \
        velocities in sqrt(d g), flow rates in disks per sqrt(d/g)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run one discharge and measure the flow rate Q and the fraction P at belt velocity.
    Run(run::RunArgs),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run::execute(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
