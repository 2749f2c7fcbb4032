//! `beltsim-rapier predict --aperture A --friction MU --velocity V [--velocity V ...] [--json]
//! [--model FILE]`: Q, P and v_c from the outflow model (`crate::outflow_model`), instantly.

use crate::outflow_model::predict::{predict, text};
use crate::outflow_model::stored::ModelFile;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct PredictArgs {
    /// Aperture width A, in d (the model covers A >= 4 d).
    #[arg(long)]
    pub aperture: f64,
    /// Belt friction coefficient mu.
    #[arg(long)]
    pub friction: f64,
    /// Belt velocity v, in sqrt(d g); repeat for several.
    #[arg(long = "velocity", required = true)]
    pub velocities: Vec<f64>,
    /// One JSON object: the (A, mu) with v_c, and one object per velocity under `points`.
    #[arg(long)]
    pub json: bool,
    /// Model file (from `fit-model`); default: the committed assets/outflow_model.json.
    #[arg(long)]
    pub model: Option<PathBuf>,
}

pub fn execute(args: PredictArgs) -> anyhow::Result<()> {
    let model = ModelFile::load(args.model.as_deref())?;
    let p = predict(&model, args.aperture, args.friction, &args.velocities)?;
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
