//! The command line: parsing and dispatch; each subcommand lives in its own file.

pub mod analyze;
pub mod bench;
pub mod compare_model;
pub mod config;
pub mod export;
pub mod fields;
pub mod fit_model;
pub mod import;
pub mod optimize;
pub mod plot;
pub mod predict;
pub mod progress;
pub mod remeasure;
pub mod render;
pub mod run;
pub mod serve;
pub mod sweep;
pub mod threads;
pub mod validate;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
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
    /// Run a grid of points in parallel; resumable and shardable (Slurm job arrays).
    Sweep(sweep::SweepArgs),
    /// Search barrier designs: a study's parameters, objective and budget, by Bayesian optimisation or CMA-ES over the sweep's runs.
    Optimize(optimize::OptimizeArgs),
    /// Measure a sweep on another sweep's kept crossings (other windows, stops, P criterion).
    Remeasure(remeasure::RemeasureArgs),
    /// Run every analytic case and a statistical discharge cross-check on both engines.
    Validate(validate::ValidateArgs),
    /// Particle-steps per second of an engine on a settled, packed, discharging system.
    Bench(bench::BenchArgs),
    /// Fit the paper's laws to sweep results: a table per (A, mu), global fits, fits.json.
    Analyze(analyze::AnalyzeArgs),
    /// Draw the paper's Figs. 2-5 from sweep results (PNG and SVG).
    Plot(plot::PlotArgs),
    /// Draw the maps and outlet profiles of `run --fields` directories (PNG and SVG).
    PlotFields(fields::PlotFieldsArgs),
    /// Draw the geometry of a config (frame, barrier, obstacles, outlets, initial placement).
    Render(render::RenderArgs),
    /// Write the scenario for another simulator: `export lammps` (input deck and data file).
    Export(export::ExportArgs),
    /// Read another simulator's run back as our crossings and summary: `import lammps`.
    Import(import::ImportArgs),
    /// Q, P and v_c from the outflow model of the outflow, without a simulation.
    Predict(predict::PredictArgs),
    /// Fit the outflow model's constants to sweep results (and outlet packings).
    FitModel(fit_model::FitModelArgs),
    /// The outflow model and the paper's piecewise law against sweep results.
    CompareModel(compare_model::CompareModelArgs),
    /// The geometry playground: a local web page to edit a barrier, see it and watch it discharge.
    Serve(serve::ServeArgs),
    /// Print the embedded default config, or with --keys the table of every key (meaning, unit,
    /// default).
    Config(config::ConfigArgs),
}

/// The inputs of `analyze` and `plot`.
#[derive(clap::Args, Debug)]
pub struct ResultsFiles {
    /// Results files (JSON lines from `sweep`; shards or several sweeps together).
    #[arg(required = true, value_name = "RESULTS.jsonl")]
    pub results: Vec<PathBuf>,
    /// Output directory; default: the directory of the first results file.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl ResultsFiles {
    pub fn out_dir(&self) -> PathBuf {
        crate::files::out_dir_or_inputs(&self.out, &self.results)
    }
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    if !matches!(cli.command, Command::Serve(_)) {
        crate::checkpoint::signals::quiet_broken_pipe();
    }
    if let Err(e) = crate::engine::isa::from_env().and(crate::engine::lanes::from_env()) {
        eprintln!("error: {e}");
        return ExitCode::FAILURE;
    }
    let result = match cli.command {
        Command::Run(args) => run::execute(args),
        Command::Sweep(args) => sweep::execute(args),
        Command::Optimize(args) => optimize::execute(args),
        Command::Remeasure(args) => remeasure::execute(args),
        Command::Validate(args) => validate::execute(args),
        Command::Bench(args) => bench::execute(args),
        Command::Analyze(args) => analyze::execute(args),
        Command::Plot(args) => plot::execute(args),
        Command::PlotFields(args) => fields::plot(args),
        Command::Render(args) => render::execute(args),
        Command::Export(args) => export::execute(args),
        Command::Import(args) => import::execute(args),
        Command::Serve(args) => serve::execute(args),
        Command::Predict(args) => predict::execute(args),
        Command::FitModel(args) => fit_model::execute(args),
        Command::CompareModel(args) => compare_model::execute(args),
        Command::Config(args) => config::execute(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", causes_once(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes, "outer: cause: ...", each cause once: an error whose message
/// already quotes its source (`{source}` in its text) would otherwise print it twice.
fn causes_once(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain().map(|c| c.to_string()) {
        if !text.contains(&cause) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&cause);
        }
    }
    text
}
