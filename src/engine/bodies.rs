//! The state of the disks, stored as one array per quantity (the force pass streams them).

use super::NewDisk;
use crate::physics::{units, Vec2};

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
    /// Radius [d], mass [m] (proportional to the area) and moment of inertia m d^2 / 8 [m d^2].
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inertia: Vec<f64>,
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
        let (mass, inertia) = Self::mass_properties(d.radius);
        self.radius.push(d.radius);
        self.mass.push(mass);
        self.inertia.push(inertia);
    }

    /// Mass [m] and moment of inertia [m d^2] of a disk of radius `radius` [d].
    pub fn mass_properties(radius: f64) -> (f64, f64) {
        let diameter = 2.0 * radius;
        let mass = units::mass_of(diameter);
        (mass, units::inertia_of(mass, diameter))
    }

    /// Sets the radii (and with them masses and moments of inertia), one per disk.
    pub fn set_radii(&mut self, radius: Vec<f64>) {
        (self.mass, self.inertia) = radius.iter().map(|&r| Self::mass_properties(r)).unzip();
        self.radius = radius;
    }

    /// The largest radius [d] (0 without disks): the reach of the largest pair sizes the
    /// neighbour search.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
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
        self.radius.swap_remove(i);
        self.mass.swap_remove(i);
        self.inertia.swap_remove(i);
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
        by(&mut self.radius, order);
        by(&mut self.mass, order);
        by(&mut self.inertia, order);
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
        if self.is_empty() {
            return 0.0;
        }
        let e: f64 = (0..self.len())
            .map(|i| {
                let (v, w) = (self.vel[i], self.omega[i]);
                0.5 * self.mass[i] * v.norm_squared() + 0.5 * self.inertia[i] * w * w
            })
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
