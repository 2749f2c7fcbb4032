//! `beltsim-rapier serve`: the geometry playground in the browser (see `serve`).

use crate::serve::{self, Limits};
use std::net::IpAddr;

#[derive(clap::Args, Debug)]
pub struct ServeArgs {
    /// Address to listen on. Anything but loopback lets other machines start runs here.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: IpAddr,
    /// Port to listen on (0: any free port; the URL is printed).
    #[arg(long, default_value_t = 8080)]
    pub port: u16,
    /// Runs going at once; more are refused (HTTP 429).
    #[arg(long, default_value_t = Limits::default().max_runs)]
    pub max_runs: usize,
    /// Disks per interactive run (and per drawing); more are refused (HTTP 422).
    #[arg(long, default_value_t = Limits::default().max_disks)]
    pub max_disks: u32,
    /// Largest request body [bytes]; more are refused (HTTP 413).
    #[arg(long, default_value_t = Limits::default().max_body_bytes)]
    pub max_body: usize,
}

pub fn execute(args: ServeArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.max_runs >= 1, "--max-runs = 0: must be at least 1");
    anyhow::ensure!(args.max_disks >= 1, "--max-disks = 0: must be at least 1");
    let limits = Limits {
        max_runs: args.max_runs,
        max_disks: args.max_disks,
        max_body_bytes: args.max_body,
    };
    serve::serve(args.host, args.port, limits)
}
