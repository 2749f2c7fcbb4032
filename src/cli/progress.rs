//! The progress bar of `run` on stderr.

use crate::protocol::Progress;
use crate::scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(scenario: &Scenario) -> ProgressBar {
    let bar = ProgressBar::new(
        scenario
            .run
            .max_crossings
            .map(u64::from)
            .unwrap_or(scenario.disks.count as u64),
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} crossings  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

pub fn report(bar: &ProgressBar, p: Progress) {
    if !p.settling {
        bar.set_position(p.crossings as u64);
    }
    bar.set_message(p.message());
}
