//! The state of the disks, stored as one array per quantity (the force pass streams them).

use super::NewDisk;
use crate::physics::Vec2;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bodies {
    /// Stable identity of each disk (its index at placement); indices change on removal.
    pub id: Vec<u32>,
    /// Centre position [d].
    pub pos: Vec<Vec2>,
    /// Velocity [sqrt(d g)].
    pub vel: Vec<Vec2>,
    /// Angular velocity, counter-clockwise [sqrt(g/d)].
    pub omega: Vec<f64>,
    /// Force of the last force pass [m g].
    pub force: Vec<Vec2>,
    /// Torque of the last force pass [m g d].
    pub torque: Vec<f64>,
    /// Shear displacement of each disk's belt contact [d].
    pub belt_zeta: Vec<Vec2>,
}

impl Bodies {
    pub fn new(disks: &[NewDisk]) -> Self {
        let mut b = Bodies::default();
        for d in disks {
            b.push(*d);
        }
        b
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    pub fn push(&mut self, d: NewDisk) {
        self.id.push(d.id);
        self.pos.push(d.pos);
        self.vel.push(d.vel);
        self.omega.push(d.omega);
        self.force.push(Vec2::zeros());
        self.torque.push(0.0);
        self.belt_zeta.push(Vec2::zeros());
    }

    /// Removes the disk at index `i`, moving the last disk into its place.
    pub fn swap_remove(&mut self, i: usize) {
        self.id.swap_remove(i);
        self.pos.swap_remove(i);
        self.vel.swap_remove(i);
        self.omega.swap_remove(i);
        self.force.swap_remove(i);
        self.torque.swap_remove(i);
        self.belt_zeta.swap_remove(i);
    }

    /// Puts the disks into the order `order` (new index k holds the disk at old index
    /// `order[k]`; a permutation of 0..len).
    pub fn permute(&mut self, order: &[u32]) {
        fn by<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            *v = order.iter().map(|&k| v[k as usize]).collect();
        }
        debug_assert_eq!(order.len(), self.len());
        by(&mut self.id, order);
        by(&mut self.pos, order);
        by(&mut self.vel, order);
        by(&mut self.omega, order);
        by(&mut self.force, order);
        by(&mut self.torque, order);
        by(&mut self.belt_zeta, order);
    }

    /// Removes every disk whose id is in `ids`; returns how many were removed.
    pub fn remove_ids(&mut self, ids: &[u32]) -> usize {
        let mut removed = 0;
        let mut i = 0;
        while i < self.len() {
            if ids.contains(&self.id[i]) {
                self.swap_remove(i);
                removed += 1;
            } else {
                i += 1;
            }
        }
        removed
    }

    /// Kinetic energy per disk, translational and rotational [m g d].
    pub fn kinetic_energy_per_disk(&self) -> f64 {
        use crate::physics::units::{INERTIA, MASS};
        if self.is_empty() {
            return 0.0;
        }
        let e: f64 = self
            .vel
            .iter()
            .zip(&self.omega)
            .map(|(v, w)| 0.5 * MASS * v.norm_squared() + 0.5 * INERTIA * w * w)
            .sum();
        e / self.len() as f64
    }

    /// The first disk with a non-finite position, velocity or spin, if any. A cheap sum is
    /// checked first, since NaN and infinity propagate through it.
    pub fn first_non_finite_fast(&self) -> Option<usize> {
        let sum: f64 = self
            .pos
            .iter()
            .chain(&self.vel)
            .map(|p| p.x + p.y)
            .sum::<f64>()
            + self.omega.iter().sum::<f64>();
        if sum.is_finite() {
            return None;
        }
        self.first_non_finite()
    }

    /// The first disk with a non-finite position, velocity or spin, if any.
    pub fn first_non_finite(&self) -> Option<usize> {
        (0..self.len()).find(|&i| {
            !(self.pos[i].x.is_finite()
                && self.pos[i].y.is_finite()
                && self.vel[i].x.is_finite()
                && self.vel[i].y.is_finite()
                && self.omega[i].is_finite())
        })
    }
}
