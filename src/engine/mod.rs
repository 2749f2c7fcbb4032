//! What the protocol needs from an engine, and nothing more.
//!
//! An engine owns the disks and advances them by one time step under the shared force laws
//! (`crate::physics`) applied by the shared force pass ([`forces`]). Engines differ only in how
//! they find the pairs in contact and how they integrate.

pub mod bodies;
pub mod forces;
pub mod isa;
pub mod lanes;
pub mod pairs;
pub mod rapier;
pub mod reference;
pub mod state;
pub mod timing;

use crate::geometry::Wall;
use crate::physics::{BeltLaw, ContactLaw, Vec2};
pub use bodies::Bodies;
pub use forces::ContactRecord;
use serde::{Deserialize, Serialize};
pub use state::{EngineState, StateError};
pub use timing::{StageSeconds, StageTimer, StepReport};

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

/// Every engine a result can come from: ours, and LAMMPS (run through the exported deck and
/// read back by `import lammps`). Only ours can be built here ([`EngineKind`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Simulator {
    Reference,
    Rapier,
    Lammps,
}

impl Simulator {
    pub fn name(self) -> &'static str {
        match self {
            Simulator::Reference => "reference",
            Simulator::Rapier => "rapier",
            Simulator::Lammps => "lammps",
        }
    }
}

impl std::fmt::Display for Simulator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl From<EngineKind> for Simulator {
    fn from(k: EngineKind) -> Self {
        match k {
            EngineKind::Reference => Simulator::Reference,
            EngineKind::Rapier => Simulator::Rapier,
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
    /// Radius [d]; the mass and the moment of inertia follow from it ([`crate::physics::units`]).
    pub radius: f64,
}

impl NewDisk {
    /// A disk of diameter d at rest.
    pub fn at_rest(id: u32, pos: Vec2) -> Self {
        NewDisk {
            id,
            pos,
            vel: Vec2::zeros(),
            omega: 0.0,
            radius: crate::physics::units::RADIUS,
        }
    }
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

impl SimError {
    /// Disk `i` of `bodies` has a non-finite state after `step` steps of `dt`.
    pub fn non_finite(bodies: &Bodies, i: usize, step: u64, dt: f64) -> Self {
        let p = bodies.pos[i];
        SimError::NonFinite {
            step,
            time: step as f64 * dt,
            id: bodies.id[i],
            pos: (p.x, p.y),
        }
    }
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
    /// Gives each listed disk an impulse J at once, between two steps (its velocity changes by
    /// J/m), as an air jet does; ids not present are ignored.
    fn apply_impulses(&mut self, impulses: &[(u32, Vec2)]);
    /// Replaces the walls (opening the aperture). Wall contacts start a fresh shear history.
    fn set_walls(&mut self, walls: &[Wall]);
    /// The contacts of the last force pass and the stage timer.
    fn report(&self) -> &StepReport;
    /// Number of disk–disk and disk–wall contacts with positive overlap at the last force pass.
    fn contact_count(&self) -> usize {
        self.report().contacts
    }
    /// Turns on the per-stage timers (they cost clock reads per step).
    fn enable_timing(&mut self) {
        self.report().timer.enable()
    }
    /// Cumulative time per stage, once the timers are on.
    fn stage_seconds(&self) -> Option<StageSeconds> {
        self.report().timer.seconds()
    }
    /// Keeps (or stops keeping) each contact's force and branch vector at the next force
    /// passes, for a measurement such as the contact stress; off by default, and the forces are
    /// the same either way.
    fn record_contacts(&mut self, on: bool) {
        self.report().contact_log.recording.set(on)
    }
    /// The contacts of the last force pass while recording was on (empty otherwise).
    fn recorded_contacts(&self) -> &[ContactRecord] {
        &self.report().contact_log.contacts
    }
    /// The complete dynamic state after the last step (a checkpoint's engine part).
    fn export_state(&self) -> EngineState;
    /// Continues from an exported state: the engine was built with the same parameters and
    /// walls, and from the state's disks.
    fn import_state(&mut self, state: &EngineState) -> Result<(), StateError>;
    /// Sums the pair forces in an order fixed by the disk indices rather than by the engine's
    /// internal bookkeeping, so that a run restarted from [`Engine::export_state`] repeats the
    /// uninterrupted run bit for bit (an engine whose order is already fixed ignores it).
    fn set_canonical_pair_order(&mut self, _on: bool) {}
}

/// Builds the engine of the given kind from an exported state (see [`Engine::import_state`]).
pub fn restore(
    kind: EngineKind,
    params: EngineParams,
    walls: &[Wall],
    state: &EngineState,
) -> Result<Box<dyn Engine>, StateError> {
    state.index_of_ids(walls.len())?;
    let b = &state.bodies;
    let disks: Vec<NewDisk> = (0..b.len())
        .map(|i| NewDisk {
            id: b.id[i],
            pos: b.pos[i],
            vel: b.vel[i],
            omega: b.omega[i],
            radius: b.radius[i],
        })
        .collect();
    let mut engine = build(kind, params, walls, &disks);
    engine.import_state(state)?;
    Ok(engine)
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
