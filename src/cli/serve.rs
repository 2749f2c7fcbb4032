//! `beltsim-rapier serve`: the geometry playground in the browser (see `serve`).

use crate::serve::{self, Limits};
use std::net::IpAddr;
use std::time::Duration;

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
    /// Connections open at once; past them a new one waits, unanswered, until one closes.
    #[arg(long, default_value_t = Limits::default().max_connections)]
    pub max_connections: usize,
    /// A connection that sends no complete request head for this long [s], from its opening or
    /// from its last answer, is closed. A run's event stream is not cut by it.
    #[arg(long, default_value_t = Limits::default().idle_timeout.as_secs_f64())]
    pub idle_timeout: f64,
    /// A request body that has not arrived in full this long [s] after its head gets 408 and its
    /// connection is closed.
    #[arg(long, default_value_t = Limits::default().read_timeout.as_secs_f64())]
    pub read_timeout: f64,
}

/// A timeout flag's seconds as a duration, or what is wrong with them.
fn seconds(flag: &str, s: f64) -> anyhow::Result<Duration> {
    anyhow::ensure!(
        s.is_finite() && s > 0.0,
        "{flag} = {s}: must be a positive number of seconds"
    );
    Duration::try_from_secs_f64(s).map_err(|_| anyhow::anyhow!("{flag} = {s}: too many seconds"))
}

pub fn execute(args: ServeArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.max_runs >= 1, "--max-runs = 0: must be at least 1");
    anyhow::ensure!(args.max_disks >= 1, "--max-disks = 0: must be at least 1");
    anyhow::ensure!(
        (1..=tokio::sync::Semaphore::MAX_PERMITS).contains(&args.max_connections),
        "--max-connections = {}: must be at least 1 and at most {}",
        args.max_connections,
        tokio::sync::Semaphore::MAX_PERMITS
    );
    let limits = Limits {
        max_runs: args.max_runs,
        max_disks: args.max_disks,
        max_body_bytes: args.max_body,
        max_connections: args.max_connections,
        idle_timeout: seconds("--idle-timeout", args.idle_timeout)?,
        read_timeout: seconds("--read-timeout", args.read_timeout)?,
    };
    serve::serve(args.host, args.port, limits)
}
