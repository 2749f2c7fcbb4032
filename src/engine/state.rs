//! The complete dynamic state of an engine in engine-neutral terms, for checkpoints: what an
//! engine exports after a step and imports to continue exactly where it stopped.
//!
//! Histories are keyed by disk ids, not indices, and the candidate pairs are kept in the order
//! of the engine's force pass: forces are sums, and a sum in another order differs in the last
//! bit, so an exact restart needs the same order.

use super::forces::{DiskPair, WallPair};
use super::Bodies;
use crate::physics::Vec2;
use std::collections::HashMap;

/// A disk–disk candidate pair by disk ids, with its shear displacement [d].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairHistory {
    pub a: u32,
    pub b: u32,
    pub zeta: f64,
}

/// A disk–wall candidate pair by disk id and wall index, with its shear displacement [d].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallHistory {
    pub id: u32,
    pub wall: u32,
    pub zeta: f64,
}

/// Everything an engine needs to take the next step exactly as it would have.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EngineState {
    /// Steps since the engine was built.
    pub steps: u64,
    /// Positions, velocities, spins, the forces of the last force pass (velocity Verlet kicks
    /// with them) and the belt shear histories, in the engine's order.
    pub bodies: Bodies,
    /// The candidate pairs of the last force pass, in its order.
    pub disk_pairs: Vec<PairHistory>,
    pub wall_pairs: Vec<WallHistory>,
    /// Positions the candidate lists were built from (their staleness test); empty for an
    /// engine without lists of its own.
    pub list_anchor: Vec<Vec2>,
}

/// An exported state that cannot be imported: names what is inconsistent.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StateError {
    #[error("the state's arrays have different lengths ({0})")]
    Lengths(String),
    #[error("the state names disk id {0}, which it does not hold")]
    UnknownId(u32),
    #[error("the state names wall {wall}, but the geometry has {walls} walls")]
    UnknownWall { wall: u32, walls: usize },
    #[error("the state holds disk id {0} twice")]
    DuplicateId(u32),
}

impl EngineState {
    /// The index of every id in [`EngineState::bodies`], after checking the state is whole.
    pub fn index_of_ids(
        &self,
        walls: usize,
    ) -> Result<std::collections::HashMap<u32, u32>, StateError> {
        let b = &self.bodies;
        let n = b.id.len();
        let lens = [
            b.pos.len(),
            b.vel.len(),
            b.omega.len(),
            b.force.len(),
            b.torque.len(),
            b.belt_zeta.len(),
        ];
        if lens.iter().any(|&l| l != n)
            || !(self.list_anchor.is_empty() || self.list_anchor.len() == n)
        {
            return Err(StateError::Lengths(format!(
                "{n} ids, {lens:?}, {} anchors",
                self.list_anchor.len()
            )));
        }
        let mut index = HashMap::with_capacity(n);
        for (i, &id) in b.id.iter().enumerate() {
            if index.insert(id, i as u32).is_some() {
                return Err(StateError::DuplicateId(id));
            }
        }
        for p in &self.disk_pairs {
            for id in [p.a, p.b] {
                if !index.contains_key(&id) {
                    return Err(StateError::UnknownId(id));
                }
            }
        }
        for p in &self.wall_pairs {
            if !index.contains_key(&p.id) {
                return Err(StateError::UnknownId(p.id));
            }
            if p.wall as usize >= walls {
                return Err(StateError::UnknownWall {
                    wall: p.wall,
                    walls,
                });
            }
        }
        Ok(index)
    }
}

/// An engine's candidate lists (by disk index) as histories by disk id, in the same order.
pub fn by_id(
    b: &Bodies,
    disk: &[DiskPair],
    wall: &[WallPair],
) -> (Vec<PairHistory>, Vec<WallHistory>) {
    let id = |i: u32| b.id[i as usize];
    (
        disk.iter()
            .map(|p| PairHistory {
                a: id(p.i),
                b: id(p.j),
                zeta: p.zeta,
            })
            .collect(),
        wall.iter()
            .map(|p| WallHistory {
                id: id(p.i),
                wall: p.wall,
                zeta: p.zeta,
            })
            .collect(),
    )
}

/// The state's histories as candidate lists by index (`index`: from
/// [`EngineState::index_of_ids`]), in the same order; each disk pair with i < j.
pub fn by_index(state: &EngineState, index: &HashMap<u32, u32>) -> (Vec<DiskPair>, Vec<WallPair>) {
    (
        state
            .disk_pairs
            .iter()
            .map(|p| {
                let (i, j) = (index[&p.a], index[&p.b]);
                DiskPair {
                    i: i.min(j),
                    j: i.max(j),
                    zeta: p.zeta,
                }
            })
            .collect(),
        state
            .wall_pairs
            .iter()
            .map(|p| WallPair {
                i: index[&p.id],
                wall: p.wall,
                zeta: p.zeta,
            })
            .collect(),
    )
}
