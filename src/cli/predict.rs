//! `beltsim-rapier predict --aperture A --friction MU --velocity V [--velocity V ...] [--json]
//! [--model FILE] [--extrapolate]`: Q, P and v_c from the outflow model (`crate::outflow_model`), instantly.

use crate::outflow_model::predict::{predict, text};
use crate::outflow_model::stored::ModelFile;
use std::path::PathBuf;

// Negative numbers are taken as values, so that the range check names them (rather than clap
// reading `-1` as an unknown option).
#[derive(clap::Args, Debug)]
pub struct PredictArgs {
    /// Aperture width A, in d (the model answers for A in [4, 25) d).
    #[arg(long, allow_negative_numbers = true)]
    pub aperture: f64,
    /// Belt friction coefficient mu.
    #[arg(long, allow_negative_numbers = true)]
    pub friction: f64,
    /// Belt velocity v, in sqrt(d g); repeat for several.
    #[arg(long = "velocity", required = true, allow_negative_numbers = true)]
    pub velocities: Vec<f64>,
    /// Compute inputs outside the range the model answers for (an aperture of the fitted
    /// frame's width or more, a friction or belt velocity more than 10 times beyond the fitted
    /// ones), flagged as extrapolations, instead of refusing them.
    #[arg(long)]
    pub extrapolate: bool,
    /// One JSON object: the (A, mu) with v_c, and one object per velocity under `points`.
    #[arg(long)]
    pub json: bool,
    /// Model file (from `fit-model`); default: the committed assets/outflow_model.json.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

pub fn execute(args: PredictArgs) -> anyhow::Result<()> {
    let model = ModelFile::load(args.model.as_deref())?;
    let p = predict(
        &model,
        args.aperture,
        args.friction,
        &args.velocities,
        args.extrapolate,
    )?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&p)?);
        for w in &p.warnings {
            eprintln!("warning: {w}");
        }
    } else {
        print!("{}", text(&p));
    }
    Ok(())
}
