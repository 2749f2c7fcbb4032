//! The `clogging` section of the config: the avalanche protocol's settings (the protocol is
//! `protocol::unclog`). A file of its own so that the schema (`crate::scenario`) names it without
//! importing the protocol.

use crate::physics::units;
use serde::{Deserialize, Serialize};

/// How a clog is undone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Perturbation {
    #[default]
    Jet,
    Reversal,
}

/// The `clogging` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Clogging {
    /// Avalanches K to record after a perturbation.
    pub avalanches: u32,
    /// No crossing for this long is a clog [sqrt(d/g)]; null: [`Clogging::DEFAULT_CLOG_DISTANCE`]
    /// over the belt speed.
    pub clog_time: Option<f64>,
    pub perturbation: Perturbation,
    /// The jet's impulse on each disk [m sqrt(g d)].
    pub jet_impulse: f64,
    /// The jet reaches the disks within this distance of the outlet's centre [d]; null: half
    /// the aperture plus 2 d.
    pub jet_radius: Option<f64>,
    /// How long the belt runs backwards [sqrt(d/g)].
    pub reversal_time: f64,
    /// After this many perturbations in a row that let no disk through, the clog is taken as
    /// permanent and the run stops (`stop = "arrested"`); null: perturb until `run.max_time`.
    /// Left out of the written config when null, so configs written before it read the same.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_retries: Option<u32>,
}

impl Default for Clogging {
    fn default() -> Self {
        Clogging {
            avalanches: 100,
            clog_time: None,
            perturbation: Perturbation::Jet,
            jet_impulse: 1.0,
            jet_radius: None,
            reversal_time: 2.0,
            max_retries: None,
        }
    }
}

impl Clogging {
    /// The default clog time is the time the belt takes to carry a disk this far [d]. While the
    /// outlet flows a disk crosses every 1/Q, and Q grows as v (Q ≈ 2 disks per sqrt(d/g) at
    /// A = 4 d, v = 1: `predict`), so a pause of 20 d / v is some 40 mean intervals: a clog, not
    /// a fluctuation of the flow.
    pub const DEFAULT_CLOG_DISTANCE: f64 = 20.0 * units::DIAMETER;

    pub fn is_default(&self) -> bool {
        *self == Clogging::default()
    }

    /// The clog time at belt speed `v` [sqrt(d/g)].
    pub fn clog_time_at(&self, v: f64) -> f64 {
        self.clog_time
            .unwrap_or(Clogging::DEFAULT_CLOG_DISTANCE / v)
    }

    /// The jet's radius for an aperture `a` [d].
    pub fn jet_radius_for(&self, a: f64) -> f64 {
        self.jet_radius.unwrap_or(0.5 * a + 2.0 * units::DIAMETER)
    }

    /// How long after the perturbation's end a disk it set moving, from rest at the barrier,
    /// needs to slide back there on the belt at speed `v` with friction `mu` [sqrt(d/g)]: the
    /// flow cannot resume before, so the clog clock starts then. A jet leaves the disk at
    /// -J/m; a reversal at the speed and distance behind that the belt's friction gave it
    /// while running backwards. The disks around it only slow its return: the estimate is the
    /// shortest return.
    pub fn return_time(&self, v: f64, mu: f64) -> f64 {
        let a = mu * units::GRAVITY;
        let (speed, behind) = match self.perturbation {
            Perturbation::Jet => (self.jet_impulse / units::MASS, 0.0),
            Perturbation::Reversal => {
                let t = self.reversal_time;
                if t <= v / a {
                    (a * t, 0.5 * a * t * t)
                } else {
                    (v, 0.5 * v * v / a + v * (t - v / a))
                }
            }
        };
        slide_back(v, a, speed, behind)
    }
}

/// The time a disk `behind` [d] upstream of its place, moving upstream at `speed`, takes to
/// come back to it on a belt running downstream at `v`, which accelerates it at `a` while it
/// slides (the friction's cap) and carries it at `v` once it rolls with it.
fn slide_back(v: f64, a: f64, speed: f64, behind: f64) -> f64 {
    let stop = speed / a;
    let far = behind + 0.5 * speed * speed / a;
    let to_belt = 0.5 * v * v / a;
    let back = if far <= to_belt {
        (2.0 * far / a).sqrt()
    } else {
        v / a + (far - to_belt) / v
    };
    stop + back
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form against the disk's motion integrated step by step (dx/dt = u,
    /// du/dt = a while u < v, u = v after): the same return time, to the integration's step.
    #[test]
    fn the_return_time_is_that_of_a_disk_sliding_back_on_the_belt() {
        let integrate = |v: f64, a: f64, u0: f64, x0: f64| {
            let (dt, mut t, mut x, mut u) = (1e-5, 0.0, -x0, -u0);
            loop {
                u = (u + a * dt).min(v);
                x += u * dt;
                t += dt;
                if x >= 0.0 {
                    return t;
                }
            }
        };
        for (v, mu) in [(0.5, 0.5), (1.8, 0.5), (4.0, 0.5), (1.0, 0.2)] {
            for impulse in [0.5, 1.0, 3.0] {
                let c = Clogging {
                    jet_impulse: impulse,
                    ..Clogging::default()
                };
                let want = integrate(v, mu, impulse, 0.0);
                let got = c.return_time(v, mu);
                assert!(
                    (got - want).abs() < 1e-3,
                    "jet {impulse} at v = {v}: {got} against {want}"
                );
            }
            for reversal_time in [0.5, 2.0, 10.0] {
                let c = Clogging {
                    perturbation: Perturbation::Reversal,
                    reversal_time,
                    ..Clogging::default()
                };
                // The reversal itself, integrated: from rest, the belt at -v.
                let (dt, mut x, mut u) = (1e-5, 0.0f64, 0.0f64);
                for _ in 0..(reversal_time / dt).round() as usize {
                    u = (u - mu * dt).max(-v);
                    x += u * dt;
                }
                let want = integrate(v, mu, -u, -x);
                let got = c.return_time(v, mu);
                assert!(
                    (got - want).abs() < 1e-3,
                    "reversal {reversal_time} at v = {v}: {got} against {want}"
                );
            }
        }
    }
}
