//! A run's values in SI, when its scenario states the physical units (`units`, see
//! [`crate::physics::units::PhysicalUnits`]): the summary's `si` object, each key naming its
//! unit. The reduced values stay what was simulated and measured; these are those times the
//! scale.

use crate::physics::units::{mass_of, Scale};
use crate::protocol::RunRecord;
use crate::scenario::Scenario;
use serde::Serialize;

/// The summary's numbers in SI (keys suffixed by their unit: `_m`, `_s`, `_m_per_s`,
/// `_disks_per_s`, `_kg_per_s`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SiValues {
    pub disk_diameter_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub disk_mass_kg: Option<f64>,
    pub g_m_per_s2: f64,
    pub belt_velocity_m_per_s: f64,
    pub aperture_m: f64,
    /// Q and its error, and the steady window: absent for an avalanche run that ended before
    /// its window filled.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flow_rate_disks_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flow_rate_err_disks_per_s: Option<f64>,
    /// Q times the mean mass of the disks that crossed in the steady window (m for disks of
    /// one size), when the mass is known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_flow_rate_kg_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass_flow_rate_err_kg_per_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady_window_s: Option<[f64; 2]>,
    pub settle_time_s: f64,
    pub discharge_time_s: f64,
}

/// The mean mass of the crossings inside the steady window [m] (1 for disks of diameter d).
fn mean_crossing_mass(r: &RunRecord, [t0, t1]: [f64; 2]) -> f64 {
    let (sum, n) = r
        .crossings
        .iter()
        .filter(|c| c.t >= t0 && c.t <= t1)
        .fold((0.0, 0usize), |(s, n), c| (s + mass_of(c.diameter), n + 1));
    if n == 0 {
        1.0
    } else {
        sum / n as f64
    }
}

/// The SI values of run `r` of scenario `s`, when `s` states its units.
pub fn si_values(s: &Scenario, r: &RunRecord) -> Option<SiValues> {
    let scale: Scale = s.units.scale().ok().flatten()?;
    let m = r.measurement.as_ref();
    let q = m.map(|m| m.flow_rate * scale.flow_rate());
    let q_err = m.map(|m| m.flow_rate_err * scale.flow_rate());
    let disk_mass = scale
        .mass
        .zip(m)
        .map(|(kg, m)| kg * mean_crossing_mass(r, m.steady_window));
    let time = scale.time();
    Some(SiValues {
        disk_diameter_m: scale.diameter,
        disk_mass_kg: scale.mass,
        g_m_per_s2: scale.g,
        belt_velocity_m_per_s: s.belt.velocity * scale.velocity(),
        aperture_m: s.barrier.aperture * scale.length(),
        flow_rate_disks_per_s: q,
        flow_rate_err_disks_per_s: q_err,
        mass_flow_rate_kg_per_s: disk_mass.zip(q).map(|(kg, q)| q * kg),
        mass_flow_rate_err_kg_per_s: disk_mass.zip(q_err).map(|(kg, e)| e * kg),
        steady_window_s: m.map(|m| m.steady_window.map(|t| t * time)),
        settle_time_s: r.settle_time * time,
        discharge_time_s: r.discharge_time * time,
    })
}

impl SiValues {
    /// The summary's line in SI, every number with its unit.
    pub fn text(&self) -> String {
        let mass = match (
            self.mass_flow_rate_kg_per_s,
            self.mass_flow_rate_err_kg_per_s,
        ) {
            (Some(q), Some(e)) => format!(", {q:.4e} ± {e:.2e} kg/s"),
            _ => String::new(),
        };
        let flow = match (self.flow_rate_disks_per_s, self.flow_rate_err_disks_per_s) {
            (Some(q), Some(e)) => format!("Q = {q:.4} ± {e:.4} disks/s{mass}"),
            _ => "no steady window".to_string(),
        };
        format!(
            "in SI             d = {} m, g = {} m/s^2: v = {:.4} m/s, A = {:.4} m, {flow}, discharge {:.3} s\n",
            self.disk_diameter_m,
            self.g_m_per_s2,
            self.belt_velocity_m_per_s,
            self.aperture_m,
            self.discharge_time_s
        )
    }
}
