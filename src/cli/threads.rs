//! `--threads`, shared by the commands that step the reference engine.

#[derive(clap::Args, Debug)]
pub struct ThreadsArgs {
    /// Threads of the reference engine's step (default: all cores); the result is the same,
    /// bit for bit, for any count.
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
}

impl ThreadsArgs {
    /// Starts the pool; returns the thread count.
    pub fn apply(&self) -> anyhow::Result<usize> {
        crate::engine::reference::threads::use_threads(self.threads).map_err(anyhow::Error::msg)
    }
}
