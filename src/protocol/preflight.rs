//! What is checked before a run places its first disk: that its steady window can open, that it
//! will not take days (unless forced), and that every place it will write can be written, so
//! that a run asked for in vain fails in a second, not at its end.

use super::duration::check_duration;
use crate::engine::EngineKind;
use crate::scenario::Scenario;
use std::path::PathBuf;

/// What a run is asked for, beside its scenario.
#[derive(Default)]
pub struct Preflight<'a> {
    /// Run even if it may take longer than [`super::duration::MAX_SECONDS`].
    pub force: bool,
    /// A resumed run has less left to do than its estimate: not estimated.
    pub resumed: bool,
    /// The folders the run will write into, each with the option that names it (`--out`).
    pub outputs: Vec<(&'a str, PathBuf)>,
}

/// Refuses a run of `s` on `kind` that cannot give its answer, with the reason.
pub fn check(s: &Scenario, kind: EngineKind, p: &Preflight) -> anyhow::Result<()> {
    s.check_window_can_open()?;
    if !p.force && !p.resumed {
        check_duration(s, kind)?;
    }
    for (option, dir) in &p.outputs {
        crate::files::check_writable_dir(option, dir).map_err(anyhow::Error::msg)?;
    }
    Ok(())
}
