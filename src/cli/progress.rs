//! The progress bar of `run` on stderr.

use crate::protocol::Progress;
use crate::scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(scenario: &Scenario) -> ProgressBar {
    let bar = ProgressBar::new(
        scenario
            .run
            .max_exits
            .map(u64::from)
            .unwrap_or(scenario.disks.count as u64),
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} exits  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

pub fn report(bar: &ProgressBar, p: Progress) {
    if p.settling {
        bar.set_message(format!(
            "settling t = {:.1} sqrt(d/g), {:.2e} particle-steps/s",
            p.time, p.particle_steps_per_second
        ));
    } else {
        bar.set_position(p.exits as u64);
        bar.set_message(format!(
            "t = {:.1} sqrt(d/g), {} disks left, {:.2e} particle-steps/s",
            p.time, p.pile, p.particle_steps_per_second
        ));
    }
}
