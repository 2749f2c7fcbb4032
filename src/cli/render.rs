//! `beltsim-rapier render CONFIG`: a picture of the geometry a config builds, before it runs,
//! with the initial placement (drawn by `crate::draw::scene`). PNG or SVG by the extension.

use crate::draw::scene::write_initial_placement;
use crate::scenario::Scenario;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// Scenario JSON (keys it omits keep the paper's defaults).
    pub config: PathBuf,
    /// Override a key by its dotted path, e.g. --set barrier.kind=funnel (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Output image, .png or .svg; default: the config's name with .png, in the current directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn execute(args: RenderArgs) -> anyhow::Result<()> {
    let scenario = Scenario::load(Some(&args.config), &args.sets)?;
    let out = args.out.unwrap_or_else(|| {
        let stem = args
            .config
            .file_stem()
            .map(|s| s.to_os_string())
            .unwrap_or_else(|| "geometry".into());
        PathBuf::from(stem).with_extension("png")
    });
    write_initial_placement(&scenario, &out)?;
    println!("{}", out.display());
    Ok(())
}
