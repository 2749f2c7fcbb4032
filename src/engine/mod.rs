//! What the protocol needs from an engine, and nothing more.
//!
//! An engine owns the disks and advances them by one time step under the shared force laws
//! (`crate::physics`) applied by the shared force pass ([`forces`]). Engines differ only in how
//! they find the pairs in contact and how they integrate.

pub mod bodies;
pub mod forces;
pub mod rapier;
pub mod reference;

use crate::geometry::Wall;
use crate::physics::{BeltLaw, ContactLaw, Vec2};
pub use bodies::Bodies;
pub use forces::ContactRecord;
use serde::{Deserialize, Serialize};

/// The engines this build offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// Hand-written DEM: Verlet list over a cell grid, velocity Verlet.
    Reference,
    /// Rapier's broad phase and integrator (symplectic Euler), the shared force laws.
    Rapier,
}

impl EngineKind {
    pub fn name(self) -> &'static str {
        match self {
            EngineKind::Reference => "reference",
            EngineKind::Rapier => "rapier",
        }
    }
}

/// The parameters every engine is built from.
#[derive(Clone, Debug, PartialEq)]
pub struct EngineParams {
    pub contact: ContactLaw,
    pub belt: BeltLaw,
    /// Belt velocity (a vector along the belt) [sqrt(d g)].
    pub belt_velocity: Vec2,
    /// Time step [sqrt(d/g)].
    pub dt: f64,
    /// Neighbour skin [d].
    pub skin: f64,
    /// An overlap above this stops the run [d].
    pub max_overlap: f64,
}

/// One disk handed to an engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewDisk {
    pub id: u32,
    pub pos: Vec2,
    pub vel: Vec2,
    pub omega: f64,
}

/// A run that blew up: says where and when.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    #[error("simulation blew up at step {step} (t = {time:.6} sqrt(d/g)): disk {id} has a non-finite state (position {pos:?})")]
    NonFinite {
        step: u64,
        time: f64,
        id: u32,
        pos: (f64, f64),
    },
    #[error("simulation blew up at step {step} (t = {time:.6} sqrt(d/g)): disk {id} overlaps {partner} by {overlap:.4e} d, above run.max_overlap = {bound} d")]
    Overlap {
        step: u64,
        time: f64,
        id: u32,
        partner: String,
        overlap: f64,
        bound: f64,
    },
}

/// Time spent per stage of a step, where an engine can tell [s].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StageSeconds {
    pub neighbors: f64,
    pub forces: f64,
    pub integration: f64,
}

/// A DEM engine as the protocol sees it.
pub trait Engine {
    fn kind(&self) -> EngineKind;
    /// Advances all disks by one time step.
    fn step(&mut self) -> Result<(), SimError>;
    /// Steps taken since the engine was built.
    fn steps(&self) -> u64;
    /// The disks, in the engine's current order.
    fn bodies(&self) -> &Bodies;
    /// Removes the disks with these ids.
    fn remove(&mut self, ids: &[u32]);
    /// Adds a disk.
    fn insert(&mut self, disk: NewDisk);
    /// Changes the belt velocity (the belt shear history of each disk is kept).
    fn set_belt_velocity(&mut self, v: Vec2);
    /// Replaces the walls (opening the aperture). Wall contacts start a fresh shear history.
    fn set_walls(&mut self, walls: &[Wall]);
    /// Number of disk–disk and disk–wall contacts with positive overlap at the last force pass.
    fn contact_count(&self) -> usize;
    /// Turns on per-stage timers, where the engine has them (they cost clock reads per step).
    fn enable_timing(&mut self) {}
    /// Cumulative time per stage, where the engine measures it.
    fn stage_seconds(&self) -> Option<StageSeconds> {
        None
    }
    /// Keeps (or stops keeping) each contact's force and branch vector at the next force
    /// passes, for a measurement such as the contact stress; off by default, and the forces are
    /// the same either way.
    fn record_contacts(&mut self, _on: bool) {}
    /// The contacts of the last force pass while recording was on (empty otherwise).
    fn recorded_contacts(&self) -> &[ContactRecord] {
        &[]
    }
}

/// Builds the engine of the given kind.
pub fn build(
    kind: EngineKind,
    params: EngineParams,
    walls: &[Wall],
    disks: &[NewDisk],
) -> Box<dyn Engine> {
    match kind {
        EngineKind::Reference => Box::new(reference::ReferenceEngine::new(params, walls, disks)),
        EngineKind::Rapier => Box::new(rapier::RapierEngine::new(params, walls, disks)),
    }
}
