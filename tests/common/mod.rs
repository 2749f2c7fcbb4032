//! What the integration tests share: the binary under test and fresh scratch directories.
//! (Each test crate uses a part of it, hence the allow.)
#![allow(dead_code)]

pub mod server;

use std::path::PathBuf;
use std::process::{Command, Output};

/// The `beltsim-rapier` binary cargo built for these tests.
pub const BIN: &str = env!("CARGO_BIN_EXE_beltsim-rapier");

/// A command running the binary.
pub fn bin() -> Command {
    Command::new(BIN)
}

/// Runs the binary with `args`: (success, stdout, stderr).
pub fn run_bin(args: &[&str]) -> (bool, String, String) {
    let out: Output = bin().args(args).output().expect("the test binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// An empty directory of its own for one test: `beltsim-NAME-PID` under the system's temporary
/// directory, emptied first if a previous run left it.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("beltsim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("a scratch directory can be created");
    d
}
