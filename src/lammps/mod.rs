//! LAMMPS as a third engine, outside this program: `export lammps` writes an input deck and a
//! data file for a scenario, LAMMPS runs it, and `import lammps` turns its band dump and log back
//! into our crossings and summary, measured by [`crate::compute::sensor::measure`] like our runs.
//!
//! What the deck can express: the `flat`, `double` and `obstacle` builders and the frame (walls
//! that are axis-aligned segments or circles), the discharge mode, the LAMMPS tangential
//! convention, and the spring-free belt (`belt.shear_spring = false`); anything else is refused
//! with the key or primitive named. The deck's header states what is equivalent to docs/model.md.

pub mod deck;
pub mod import;

use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Debug, thiserror::Error)]
pub enum LammpsError {
    #[error("LAMMPS export: this scenario cannot be expressed in the deck: {what}")]
    Unsupported { what: String },
    #[error("LAMMPS export: placement: {0}")]
    Placement(String),
    #[error("{path}: {reason}")]
    Io { path: PathBuf, reason: String },
    #[error("no LAMMPS binary found: set BELTSIM_LMP to its path, or install one named lmp, lmp_serial, lmp_stable or lmp_mpi on the PATH (Debian: apt-get install lammps)")]
    NotFound,
    #[error("LAMMPS ({binary}) failed in {dir} with {status}; the last lines of its log:\n{tail}")]
    Failed {
        binary: String,
        dir: PathBuf,
        status: String,
        tail: String,
    },
    #[error("import: {0}")]
    Import(String),
}

/// The LAMMPS binary: `BELTSIM_LMP` if set, else the first of the usual names on the PATH.
pub fn find_lmp() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("BELTSIM_LMP").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for name in ["lmp", "lmp_serial", "lmp_stable", "lmp_mpi"] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// The MPI launcher for `procs` > 1 processes.
fn find_mpirun() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("mpirun"))
        .find(|p| p.is_file())
}

/// Runs the deck in `dir` with LAMMPS on `procs` MPI processes (1: no mpirun), writing
/// `log.lammps` and the dump there. Returns the wall time [s].
pub fn run_deck(dir: &Path, procs: usize) -> Result<f64, LammpsError> {
    let lmp = find_lmp().ok_or(LammpsError::NotFound)?;
    let mut cmd = if procs > 1 {
        let mpirun = find_mpirun().ok_or_else(|| LammpsError::Failed {
            binary: lmp.display().to_string(),
            dir: dir.to_path_buf(),
            status: format!("no mpirun on the PATH for {procs} processes"),
            tail: String::new(),
        })?;
        let mut c = Command::new(mpirun);
        c.arg("-np").arg(procs.to_string()).arg(&lmp);
        c
    } else {
        Command::new(&lmp)
    };
    cmd.current_dir(dir)
        .args([
            "-in",
            deck::INPUT,
            "-log",
            deck::LOG,
            "-screen",
            "none",
            "-nocite",
        ])
        // Open MPI refuses to start as root without these (CI containers run as root); one
        // OpenMP thread per process, so that `procs` is the whole parallelism.
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_rmaps_base_oversubscribe", "1")
        .env("OMP_NUM_THREADS", "1")
        .stdin(std::process::Stdio::null());
    let start = std::time::Instant::now();
    let out = cmd.output().map_err(|e| LammpsError::Failed {
        binary: lmp.display().to_string(),
        dir: dir.to_path_buf(),
        status: format!("could not start: {e}"),
        tail: String::new(),
    })?;
    let wall = start.elapsed().as_secs_f64();
    if !out.status.success() {
        let log = std::fs::read_to_string(dir.join(deck::LOG)).unwrap_or_default();
        let mut tail: Vec<&str> = log.lines().rev().take(15).collect();
        tail.reverse();
        let mut tail = tail.join("\n");
        let stderr = String::from_utf8_lossy(&out.stderr);
        if !stderr.trim().is_empty() {
            tail.push_str("\nstderr: ");
            tail.push_str(stderr.trim());
        }
        return Err(LammpsError::Failed {
            binary: lmp.display().to_string(),
            dir: dir.to_path_buf(),
            status: out.status.to_string(),
            tail,
        });
    }
    Ok(wall)
}
