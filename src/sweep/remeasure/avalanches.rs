//! Where a run in `run.mode = "avalanches"` stops on its record, and the avalanches it has by
//! then.
//!
//! An avalanche run stopped earlier (fewer avalanches `clogging.avalanches`, an earlier
//! `run.max_time` or `run.max_crossings`) is, step for step, the start of the same run run
//! longer, as a discharge is. The protocol (`crate::protocol::unclog`) detects the clog ending an
//! avalanche at the first step n where n dt minus the quiet spell's start reaches the clog time;
//! the spell starts at the avalanche's last crossing (`t_clog`), or later when its stage began
//! later: the perturbation (a jet) or the belt turning forward again (a reversal). So each
//! recorded avalanche's detection step follows from its row of `avalanches.csv` with the same
//! floating-point operations the protocol did, and the variant stops at the first of: the
//! detection of its K-th avalanche after a perturbation, the step of its `run.max_crossings`-th
//! crossing, n dt >= `run.max_time`; checked in the protocol's order at one step.

use super::{first_step_at, step_of};
use crate::compute::avalanches::{Avalanche, Cause};
use crate::compute::sensor::Crossing;
use crate::protocol::StopReason;
use crate::scenario::Scenario;

/// The first step n with n dt - from >= span (the protocol's test, `t - from < span`, failing).
fn first_step_past(from: f64, span: f64, dt: f64) -> u64 {
    let mut n = (((from + span) / dt).floor() as u64).saturating_sub(2);
    while n > 0 && (n as f64) * dt - from >= span {
        n -= 1;
    }
    while (n as f64) * dt - from < span {
        n += 1;
    }
    n
}

/// The step at which the protocol recorded avalanche `a` (found its clog).
pub fn detection_step(s: &Scenario, a: &Avalanche) -> u64 {
    let dt = s.time.dt;
    // After a perturbation the clock waits for the disks to slide back (`return_time`).
    let back = s.clogging.return_time(s.belt.velocity, s.belt.friction);
    let since = match a.cause {
        Cause::Opening => 0.0,
        Cause::Jet => a.t_start + back,
        // The stage turns to flowing at the first step at or past the reversal's end.
        Cause::Reversal => {
            first_step_at(a.t_start + s.clogging.reversal_time, dt) as f64 * dt + back
        }
    };
    let quiet_from = a.t_clog.max(since);
    first_step_past(quiet_from, s.clogging.clog_time_at(s.belt.velocity), dt)
}

/// Where `s` stops on a record of `crossings` and `recorded` avalanches that covers
/// `record_steps` steps: the step, the reason and the avalanches recorded by then; None when
/// it would stop after the record ends.
pub fn stop_on_record(
    s: &Scenario,
    crossings: &[Crossing],
    recorded: &[Avalanche],
    record_steps: u64,
) -> Option<(u64, StopReason, Vec<Avalanche>)> {
    let dt = s.time.dt;
    let detected: Vec<u64> = recorded.iter().map(|a| detection_step(s, a)).collect();
    let k = s.clogging.avalanches as usize;
    let n_avalanches = recorded
        .iter()
        .zip(&detected)
        .filter(|(a, _)| a.cause != Cause::Opening)
        .nth(k.wrapping_sub(1))
        .map(|(_, &n)| n)
        .filter(|_| k > 0);
    let n_crossings = s
        .run
        .max_crossings
        .and_then(|m| crossings.get((m as usize).saturating_sub(1)))
        .map(|c| step_of(c.t, dt));
    let n_time = first_step_at(s.run.max_time, dt);
    // At one step the protocol records the clog before it checks the other stops.
    let (steps, stop) = [
        (n_avalanches, StopReason::Avalanches),
        (n_crossings, StopReason::MaxExits),
        (Some(n_time), StopReason::MaxTime),
    ]
    .into_iter()
    .filter_map(|(n, r)| n.map(|n| (n, r)))
    .min_by_key(|&(n, _)| n)?;
    if steps > record_steps {
        return None;
    }
    let list = recorded
        .iter()
        .zip(&detected)
        .filter(|(_, &n)| n <= steps)
        .map(|(a, _)| a.clone())
        .collect();
    Some((steps, stop, list))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_detection_step_is_the_first_past_the_clog_time() {
        // Counting up from the quiet spell's start gives the same step, on and between steps.
        for (from, span, dt) in [(12.3456, 5.0, 1e-4), (0.0, 11.111, 1e-4), (7.0, 0.3, 2e-5)] {
            let want = (0u64..).find(|&n| (n as f64) * dt - from >= span).unwrap();
            assert_eq!(first_step_past(from, span, dt), want);
        }
    }
}
