//! When a run saves its state, and the stop request a signal handler leaves for it.

use super::{Checkpoint, CheckpointError, Store};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What a run does besides stepping. The default writes nothing and never stops early.
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    /// Where checkpoints go (None: none are written).
    pub store: Option<&'a Store>,
    /// Simulated time between two checkpoints [sqrt(d/g)]; None: only at the end of settling
    /// and on a signal.
    pub every: Option<f64>,
    /// A signal handler stores its signal number here: the run checkpoints (with a store) and
    /// stops at the next step boundary.
    pub interrupt: Option<&'a AtomicUsize>,
}

/// A run stopped between two steps by a signal.
#[derive(Debug, thiserror::Error)]
#[error("interrupted by signal {signal}{}", match .checkpoint {
    Some(d) => format!("; checkpoint written to {}", d.display()),
    None => "; no checkpoint (no --checkpoint), nothing written".into(),
})]
pub struct Interrupted {
    pub signal: i32,
    /// The checkpoint directory, when one was written.
    pub checkpoint: Option<PathBuf>,
}

impl Interrupted {
    /// Tells how to continue ([`Interrupted::hint`]) and exits with 128 + the signal's number.
    pub fn exit(&self, every: Option<f64>, out: Option<&std::path::Path>) -> ! {
        eprintln!("{}", self.hint(every, out));
        std::process::exit(crate::checkpoint::signals::exit_status(self.signal))
    }

    /// What to tell the user: where the state is and the command that continues the run.
    pub fn hint(&self, every: Option<f64>, out: Option<&std::path::Path>) -> String {
        let sig = crate::checkpoint::signals::name(self.signal);
        let Some(dir) = &self.checkpoint else {
            return format!("{sig}: stopped; nothing was written (no --checkpoint)");
        };
        let every = every
            .map(|t| format!(" --checkpoint-every {t}"))
            .unwrap_or_default();
        let out = out
            .map(|o| format!(" --out {}", o.display()))
            .unwrap_or_default();
        let d = dir.display();
        format!("{sig}: stopped; the run's state is in {d}; continue it with: beltsim-rapier run --resume {d}{every}{out}")
    }
}

#[derive(Debug, thiserror::Error)]
pub enum StopError {
    #[error(transparent)]
    Interrupted(#[from] Interrupted),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
}

/// The shortest checkpoint interval [sqrt(d/g)]: the protocol's check interval. Each
/// checkpoint is written whole and synced to the disk, so an interval of a few steps would make
/// the run a disk benchmark (at 1e-9 every step was an fsync).
pub const MIN_INTERVAL: f64 = 0.1;

/// Checks a `--checkpoint-every` value: a finite simulated time of at least [`MIN_INTERVAL`].
pub fn check_every(every: Option<f64>) -> Result<(), String> {
    match every {
        Some(t) if !(t.is_finite() && t >= MIN_INTERVAL) => Err(format!(
            "--checkpoint-every = {}: out of range, allowed [{MIN_INTERVAL}, inf) sqrt(d/g) (each \
             checkpoint is synced to the disk)",
            crate::files::number(t)
        )),
        _ => Ok(()),
    }
}

impl<'a> Control<'a> {
    /// The control of one `run`: checkpoints into `store` every `every` (which needs a store and
    /// must be a positive time), stopping on the signal left in `interrupt`.
    pub fn for_run(
        store: Option<&'a Store>,
        every: Option<f64>,
        interrupt: &'a AtomicUsize,
    ) -> Result<Self, String> {
        if every.is_some() && store.is_none() {
            return Err("--checkpoint-every needs --checkpoint DIR (or --resume DIR)".into());
        }
        check_every(every)?;
        Ok(Control {
            store,
            every,
            interrupt: Some(interrupt),
        })
    }
}

impl Control<'_> {
    /// True when checkpoints are written (the engines then sum pairs in canonical order).
    pub fn checkpoints(&self) -> bool {
        self.store.is_some()
    }

    /// The first checkpoint time after `t` [sqrt(d/g)] (infinite without `every`).
    pub fn next_after(&self, t: f64) -> f64 {
        match self.every {
            Some(e) if e > 0.0 => e * ((t / e).floor() + 1.0),
            _ => f64::INFINITY,
        }
    }

    /// The signal received, if any.
    pub fn signal(&self) -> Option<i32> {
        self.interrupt
            .map(|a| a.load(Ordering::Relaxed))
            .filter(|&s| s != 0)
            .map(|s| s as i32)
    }

    /// At a step boundary at phase time `t`: writes the checkpoint `make` builds when one is
    /// due (then moves `next` on) or a signal arrived, and stops on a signal.
    pub fn boundary(
        &self,
        t: f64,
        next: &mut f64,
        make: impl FnOnce() -> Checkpoint,
    ) -> Result<(), StopError> {
        let signal = self.signal();
        let due = t >= *next;
        if !due && signal.is_none() {
            return Ok(());
        }
        if due {
            *next = self.next_after(t);
        }
        if let Some(store) = self.store {
            store.save(&make())?;
        }
        match signal {
            Some(signal) => Err(Interrupted {
                signal,
                checkpoint: self.store.map(|s| s.dir.clone()),
            }
            .into()),
            None => Ok(()),
        }
    }

    /// Writes the checkpoint now (the end of settling), if checkpoints are written.
    pub fn save_now(&self, make: impl FnOnce() -> Checkpoint) -> Result<(), StopError> {
        if let Some(store) = self.store {
            store.save(&make())?;
        }
        Ok(())
    }
}
