//! Rapier's collision world: a ball collider per disk and a fixed collider per wall, without
//! parent bodies, searched by rapier's broad phase (a BVH of bounding boxes loosened by the
//! prediction distance) and registered in its narrow phase's contact graph, which the engine
//! reads into the candidate pair lists. It runs only when the engine asks for it: the disks'
//! colliders are moved to the disks' current positions, then `CollisionPipeline::step`.
//!
//! Parentless colliders count as fixed for rapier's pair filters, so the disks' colliders ask
//! for fixed–fixed pairs (`ActiveCollisionTypes::FIXED_FIXED`; a pair is kept when either side
//! asks, so wall–wall pairs stay out). The pair filter [`NoResponse`] refuses every pair: the
//! narrow phase computes no manifold, and the pair stays in the graph as a candidate while the
//! loosened boxes overlap.

use super::hooks::NoResponse;
use crate::engine::forces::{DiskPair, WallPair};
use crate::geometry::Wall;
use crate::physics::Vec2;
use rapier2d_f64::dynamics::{IslandManager, RigidBodySet, SoftBodySet};
use rapier2d_f64::geometry::{
    ActiveCollisionTypes, BroadPhaseBvh, ColliderBuilder, ColliderHandle, ColliderSet, NarrowPhase,
};
use rapier2d_f64::math::Vector as RVec;
use rapier2d_f64::pipeline::{ActiveHooks, CollisionPipeline};

/// `owner` entry of a collider slot that holds nothing of ours.
pub(super) const NONE: u32 = u32::MAX;
/// `owner` flag of a wall collider (the low bits are the wall index).
const WALL: u32 = 1 << 31;

/// How many contact pairs ahead `gather` prefetches.
const PREFETCH_AHEAD: usize = 8;

/// How far the polyline standing for an arc may stray from it, as a fraction of the prediction
/// distance: the chords lie on the arc's concave side, so a disk touching the convex side is at
/// most this much further from the polyline's bounding box than from the arc's, and rapier's
/// candidate test (bounding boxes loosened by the prediction distance) still finds it.
const ARC_SAGITTA: f64 = 0.01;

#[inline(always)]
pub(super) fn to_r(v: Vec2) -> RVec {
    RVec::new(v.x, v.y)
}

#[inline(always)]
fn slot(h: ColliderHandle) -> usize {
    h.into_raw_parts().0 as usize
}

#[inline(always)]
fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is only a hint; it never faults, whatever the address.
    #[allow(unused_unsafe)]
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(
            x as *const T as *const i8,
        );
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

/// The fixed collider of a wall: rapier only needs its bounding box to find the candidates; the
/// force uses the exact wall through [`Wall::closest_point`].
fn wall_collider(wall: &Wall, prediction: f64) -> ColliderBuilder {
    match wall {
        Wall::Segment(s) => ColliderBuilder::segment(to_r(s.a), to_r(s.b)),
        Wall::Arc(a) => ColliderBuilder::polyline(
            a.polyline(ARC_SAGITTA * prediction)
                .into_iter()
                .map(to_r)
                .collect(),
            None,
        ),
        Wall::Circle(c) => ColliderBuilder::ball(c.radius).translation(to_r(c.center)),
        Wall::Polygon(g) => {
            let pts: Vec<_> = g.points.iter().copied().map(to_r).collect();
            ColliderBuilder::convex_polyline(pts.clone()).unwrap_or_else(|| {
                let mut closed = pts;
                closed.push(closed[0]);
                ColliderBuilder::polyline(closed, None)
            })
        }
    }
}

pub(super) struct Detection {
    pipeline: CollisionPipeline,
    broad: BroadPhaseBvh,
    narrow: NarrowPhase,
    colliders: ColliderSet,
    /// Rapier's collision pipeline wants these; with parentless colliders they stay empty.
    islands: IslandManager,
    bodies: RigidBodySet,
    soft_bodies: SoftBodySet,
    /// The collider of each disk (by disk index).
    disks: Vec<ColliderHandle>,
    walls: Vec<ColliderHandle>,
    /// Disk index (or `WALL | wall index`, or `NONE`) of each collider slot.
    owner: Vec<u32>,
    /// Collision-detection passes run.
    pub(super) passes: u64,
}

impl Detection {
    pub(super) fn new() -> Self {
        Detection {
            pipeline: CollisionPipeline::new(),
            broad: BroadPhaseBvh::new(),
            narrow: NarrowPhase::new(),
            colliders: ColliderSet::new(),
            islands: IslandManager::new(),
            bodies: RigidBodySet::new(),
            soft_bodies: SoftBodySet::new(),
            disks: Vec::new(),
            walls: Vec::new(),
            owner: Vec::new(),
            passes: 0,
        }
    }

    fn set_owner(&mut self, h: ColliderHandle, value: u32) {
        let s = slot(h);
        if s >= self.owner.len() {
            self.owner.resize(s + 1, NONE);
        }
        self.owner[s] = value;
    }

    fn remove_collider(&mut self, h: ColliderHandle) {
        self.colliders.remove(
            h,
            &mut self.islands,
            &mut self.bodies,
            &mut self.soft_bodies,
            false,
        );
        self.owner[slot(h)] = NONE;
    }

    /// Adds the collider of a disk of radius `radius` at `pos`, as the last disk index.
    pub(super) fn add_disk(&mut self, pos: Vec2, radius: f64) {
        let co = ColliderBuilder::ball(radius)
            .translation(to_r(pos))
            .active_collision_types(ActiveCollisionTypes::FIXED_FIXED)
            .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS)
            .build();
        let h = self.colliders.insert(co);
        self.set_owner(h, self.disks.len() as u32);
        self.disks.push(h);
    }

    /// Removes the collider of disk `i`, moving the last disk's into its place.
    pub(super) fn swap_remove_disk(&mut self, i: usize) {
        self.remove_collider(self.disks[i]);
        self.disks.swap_remove(i);
        if let Some(&h) = self.disks.get(i) {
            self.owner[slot(h)] = i as u32;
        }
    }

    pub(super) fn replace_walls(&mut self, walls: &[Wall], prediction: f64) {
        for h in std::mem::take(&mut self.walls) {
            self.remove_collider(h);
        }
        for (w, wall) in walls.iter().enumerate() {
            let co = wall_collider(wall, prediction)
                .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS)
                .build();
            let h = self.colliders.insert(co);
            self.set_owner(h, WALL | w as u32);
            self.walls.push(h);
        }
    }

    /// Moves the disks' colliders to `pos` and runs rapier's collision detection: afterwards
    /// the contact graph holds every pair whose loosened boxes overlap at `pos`.
    pub(super) fn detect(&mut self, pos: &[Vec2], prediction: f64) {
        for (h, x) in self.disks.iter().zip(pos) {
            self.colliders[*h].set_translation(to_r(*x));
        }
        self.pipeline.step(
            prediction,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &NoResponse,
            &(),
        );
        self.passes += 1;
    }

    /// Fills the pair lists with the contact graph's pairs; `zeta` gives each its history.
    pub(super) fn gather(
        &self,
        disk_pairs: &mut Vec<DiskPair>,
        wall_pairs: &mut Vec<WallPair>,
        disk_zeta: impl Fn(u32, u32) -> f64,
        wall_zeta: impl Fn(u32, u32) -> f64,
    ) {
        disk_pairs.clear();
        wall_pairs.clear();
        let owner = &self.owner;
        let of = |h: ColliderHandle| owner.get(slot(h)).copied().unwrap_or(NONE);
        // The pairs are large and the loop reads two handles from each: fetch ahead.
        let mut ahead = self.narrow.contact_pairs().skip(PREFETCH_AHEAD);
        for cp in self.narrow.contact_pairs() {
            if let Some(next) = ahead.next() {
                prefetch(&next.collider1);
            }
            let (a, b) = (of(cp.collider1), of(cp.collider2));
            if a == NONE || b == NONE {
                continue;
            }
            match (a & WALL != 0, b & WALL != 0) {
                (false, false) => {
                    let (i, j) = (a.min(b), a.max(b));
                    let zeta = disk_zeta(i, j);
                    disk_pairs.push(DiskPair { i, j, zeta });
                }
                (false, true) | (true, false) => {
                    let (i, wall) = if a & WALL == 0 {
                        (a, b & !WALL)
                    } else {
                        (b, a & !WALL)
                    };
                    let zeta = wall_zeta(i, wall);
                    wall_pairs.push(WallPair { i, wall, zeta });
                }
                (true, true) => {}
            }
        }
    }
}
