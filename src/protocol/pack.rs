//! The settled pack every discharge starts from, and its key: what a pack depends on.

use crate::engine::NewDisk;
use crate::physics::Vec2;
use crate::scenario::Scenario;
use serde::Serialize;

/// A settled pack: the disks at rest against the closed barrier, ready to be opened.
///
/// Every discharge starts from a pack ([`super::run`]), whether the pack was just settled or
/// read from a cache, so a cached and an uncached run are the same run: the discharge engine is
/// built afresh from positions, velocities and spins, with fresh shear histories.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Pack {
    pub disks: Vec<PackedDisk>,
    /// Settling time [sqrt(d/g)].
    pub settle_time: f64,
    pub settle_steps: u64,
    /// Disk-steps spent settling.
    pub particle_steps: u64,
}

/// One disk of a pack (f64 values round-trip exactly through JSON).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct PackedDisk {
    pub id: u32,
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
    /// [d]; left out when it is d, so that a pack of equal disks reads and writes as before.
    #[serde(default = "unit_diameter", skip_serializing_if = "is_unit_diameter")]
    pub diameter: f64,
}

fn unit_diameter() -> f64 {
    crate::physics::units::DIAMETER
}

fn is_unit_diameter(d: &f64) -> bool {
    *d == crate::physics::units::DIAMETER
}

impl Pack {
    /// The pack's crystalline order, the mean |psi_6| ([`crate::compute::psi6::psi_6`]).
    pub fn psi_6(&self) -> f64 {
        let pos: Vec<Vec2> = self.disks.iter().map(|d| Vec2::new(d.x, d.y)).collect();
        let radius: Vec<f64> = self.disks.iter().map(|d| 0.5 * d.diameter).collect();
        crate::compute::psi6::psi_6(&pos, &radius).0
    }

    pub fn new_disks(&self) -> Vec<NewDisk> {
        self.disks
            .iter()
            .map(|d| NewDisk {
                id: d.id,
                pos: Vec2::new(d.x, d.y),
                vel: Vec2::new(d.vx, d.vy),
                omega: d.omega,
                radius: 0.5 * d.diameter,
            })
            .collect()
    }
}

/// What a pack depends on: the scenario without the keys that only matter once the aperture
/// opens (belt velocity, aperture, run and measurement settings), and the engine that settles it
/// (`settle.engine`, whatever engine then discharges it: a rapier run settled on the reference
/// engine shares the reference run's pack). The key is the one that engine's packs had before
/// `settle.engine` existed, so the packs kept by earlier sweeps are still found.
pub fn pack_key(s: &Scenario) -> String {
    let kind = s.settle.engine;
    let mut v = crate::scenario::json_for_digests(s);
    v["belt"]["velocity"] = serde_json::Value::Null;
    if s.barrier.is_plain_flat() {
        // The closed flat barrier does not depend on A; other barriers settle differently.
        v["barrier"] = serde_json::json!({ "aperture": null });
    }
    v["run"] = serde_json::Value::Null;
    v["measure"] = serde_json::Value::Null;
    v["engine"] = serde_json::Value::String(kind.name().into());
    let h = crate::files::digest(&v.to_string());
    format!("{}-n{}-s{}-{h}", kind.name(), s.disks.count, s.seed)
}
