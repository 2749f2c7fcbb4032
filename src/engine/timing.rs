//! Where an engine's step spends its wall time, in stages that mean the same on every engine
//! (what `bench` splits the time into). Off by default: reading the clock costs a little on
//! every stage of every step.

use serde::Serialize;
use std::cell::Cell;
use std::time::Instant;

/// Cumulative wall time per stage of the steps [s]. A stage an engine does not have stays 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StageSeconds {
    /// Finding the candidate pairs: the reference engine's Verlet-list rebuilds; rapier's
    /// reading of its contact graph into the pair lists.
    pub neighbors: f64,
    /// The shared force pass ([`super::forces::force_pass`]).
    pub forces: f64,
    /// Moving the disks: the reference engine's velocity-Verlet kicks and drift.
    pub integration: f64,
    /// Inside a library's own step, where detection and integration cannot be told apart:
    /// rapier's `PhysicsPipeline::step` (broad phase, pair filter, bookkeeping, integration).
    pub library_step: f64,
    /// Moving forces in and states out of a library's bodies (rapier).
    pub transfer: f64,
}

impl StageSeconds {
    pub fn total(&self) -> f64 {
        self.neighbors + self.forces + self.integration + self.library_step + self.transfer
    }

    /// (stage name, seconds) for every stage, in a fixed order.
    pub fn named(&self) -> [(&'static str, f64); 5] {
        [
            ("neighbour search", self.neighbors),
            ("shared force pass", self.forces),
            ("integration", self.integration),
            (
                "library step (detection and integration)",
                self.library_step,
            ),
            ("state transfer", self.transfer),
        ]
    }
}

/// A stopwatch over the stages of a step: [`StageTimer::start`] at the top of the step, then
/// [`StageTimer::lap`] after each stage charges the time since the previous mark to it. (Cells,
/// so that turning it on needs no mutable access to the engine.)
#[derive(Clone, Debug, Default)]
pub struct StageTimer {
    seconds: Cell<Option<StageSeconds>>,
    last: Cell<Option<Instant>>,
}

impl StageTimer {
    pub fn enable(&self) {
        self.seconds.set(Some(StageSeconds::default()));
    }

    pub fn seconds(&self) -> Option<StageSeconds> {
        self.seconds.get()
    }

    #[inline]
    pub fn start(&self) {
        if self.seconds.get().is_some() {
            self.last.set(Some(Instant::now()));
        }
    }

    #[inline]
    pub fn lap(&self, stage: fn(&mut StageSeconds) -> &mut f64) {
        if let (Some(mut s), Some(last)) = (self.seconds.get(), self.last.get()) {
            let now = Instant::now();
            *stage(&mut s) += (now - last).as_secs_f64();
            self.seconds.set(Some(s));
            self.last.set(Some(now));
        }
    }
}

/// What a step leaves to report besides the disks' state: the contacts of the last force pass
/// and the stage times. Every engine keeps one; the [`super::Engine`] trait reads it.
#[derive(Clone, Debug, Default)]
pub struct StepReport {
    /// Disk–disk and disk–wall contacts with positive overlap at the last force pass.
    pub contacts: usize,
    pub timer: StageTimer,
    /// Each contact's force and branch vector, while a measurement asks for them.
    pub contact_log: super::forces::ContactLog,
}
