//! The rapier engine: rapier's broad phase finds the candidate pairs and rapier's integrator
//! moves the bodies; the forces come only from the shared force pass ([`forces`]).
//!
//! Every disk is a dynamic rigid body with a ball collider of its own radius (mass m_i, inertia
//! m_i d_i^2 / 8, one density for all); every
//! wall segment is a fixed collider. The pair filter ([`hooks::NoResponse`]) refuses every pair,
//! so the narrow phase computes no manifold and the constraint solver applies nothing; the pairs
//! stay in the narrow phase's contact graph as candidates while their loosened bounding boxes
//! (prediction distance = `EngineParams::skin`) overlap.
//!
//! # One step, without lag
//! Inside `PhysicsPipeline::step` the collision detection runs on the positions x_n the step
//! starts from, then the velocities and positions are integrated (symplectic Euler:
//! v += F/m dt, x += v dt, with one solver substep). So the forces of the step must be known
//! before rapier's step starts, from x_n, not from the contact graph's view of them:
//! 1. read the candidate pairs from the contact graph (it reflects the positions at the last
//!    collision detection, x_{n-1});
//! 2. run the shared force pass on the engine's [`Bodies`], which hold the current x_n, v_n,
//!    omega_n read back from rapier after the previous step;
//! 3. hand the forces and torques to rapier as the bodies' user forces (reset first: they
//!    persist across steps) and call `PhysicsPipeline::step`;
//! 4. read the new positions, velocities and spins back into [`Bodies`].
//!
//! Every pair that overlaps at x_n is in the graph built at x_{n-1} as long as no two disks
//! closed their gap by more than the prediction distance in one step: the graph holds every
//! pair whose gap was below it. The engine checks that each step (twice the largest
//! displacement of a step against the prediction distance) and, when it fails, and after every
//! insertion, removal or change of walls, refreshes the graph at the current positions with a
//! zero-length rapier step (collision detection only) before the force pass.
//!
//! # Shear history
//! The shared force pass keeps each pair's shear displacement in its [`DiskPair`] /
//! [`WallPair`] and zeroes it whenever the pair is apart. The engine keeps the pair lists of
//! the previous step; before a force pass it files their non-zero histories in a compressed row
//! table keyed by disk index (no allocation once the buffers have grown), rebuilds the lists
//! from the contact graph and looks each pair's history up there. A pair that left the graph
//! loses its history; a pair that stays a candidate keeps it. Removal renumbers the disks, and
//! the lists are renumbered with them.

pub mod hooks;

use super::forces::{self, DiskPair, OverlapWatch, WallPair};
use super::state;
use super::StepReport;
use super::{Bodies, Engine, EngineKind, EngineParams, EngineState, NewDisk, SimError, StateError};
use crate::geometry::Wall;
use crate::physics::{units, Vec2};
use hooks::NoResponse;
use rapier2d_f64::dynamics::{
    CCDSolver, ImpulseJointSet, IntegrationParameters, IslandManager, MultibodyJointSet,
    RigidBodyBuilder, RigidBodyHandle, RigidBodySet, SoftBodySet,
};
use rapier2d_f64::geometry::{
    BroadPhaseBvh, ColliderBuilder, ColliderHandle, ColliderSet, NarrowPhase,
};
use rapier2d_f64::math::Vector as RVec;
use rapier2d_f64::pipeline::{ActiveHooks, PhysicsPipeline};

/// `owner` entry of a collider slot that holds nothing of ours.
const NONE: u32 = u32::MAX;
/// `owner` flag of a wall collider (the low bits are the wall index).
const WALL: u32 = 1 << 31;

/// Density that gives a ball of radius d/2 the mass m (and every disk a mass proportional to its
/// area, as [`units::mass_of`]).
fn disk_density() -> f64 {
    units::MASS / (std::f64::consts::PI * units::RADIUS * units::RADIUS)
}

#[inline(always)]
fn to_r(v: Vec2) -> RVec {
    RVec::new(v.x, v.y)
}

#[inline(always)]
fn from_r(v: RVec) -> Vec2 {
    Vec2::new(v.x, v.y)
}

/// How many contact pairs ahead `gather_pairs` prefetches.
const PREFETCH_AHEAD: usize = 8;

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

#[inline(always)]
fn slot(h: ColliderHandle) -> usize {
    h.into_raw_parts().0 as usize
}

/// How far the polyline standing for an arc may stray from it, as a fraction of the prediction
/// distance: the chords lie on the arc's concave side, so a disk touching the convex side is at
/// most this much further from the polyline's bounding box than from the arc's, and rapier's
/// candidate test (bounding boxes loosened by the prediction distance) still finds it.
const ARC_SAGITTA: f64 = 0.01;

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

/// Everything rapier needs to step.
struct World {
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad: BroadPhaseBvh,
    narrow: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
}

impl World {
    fn new() -> Self {
        World {
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad: BroadPhaseBvh::new(),
            narrow: NarrowPhase::new(),
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
        }
    }

    fn step(&mut self, ip: &IntegrationParameters) {
        self.pipeline.step(
            RVec::ZERO,
            ip,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &NoResponse,
            &(),
        );
    }
}

/// The shear histories of the previous pair list, in rows keyed by disk index.
#[derive(Debug, Default)]
struct History {
    /// Row k is `items[start[k]..start[k + 1]]`.
    start: Vec<u32>,
    /// (partner, zeta).
    items: Vec<(u32, f64)>,
}

impl History {
    /// Files the entries `f` yields (key, partner, zeta) for keys below `n`.
    fn build<T>(&mut self, n: usize, pairs: &[T], f: impl Fn(&T) -> Option<(u32, u32, f64)>) {
        self.start.clear();
        self.start.resize(n + 2, 0);
        let mut total = 0;
        for p in pairs {
            if let Some((k, _, _)) = f(p) {
                self.start[k as usize + 2] += 1;
                total += 1;
            }
        }
        for k in 2..n + 2 {
            self.start[k] += self.start[k - 1];
        }
        self.items.clear();
        self.items.resize(total, (0, 0.0));
        for p in pairs {
            if let Some((k, partner, zeta)) = f(p) {
                let at = &mut self.start[k as usize + 1];
                self.items[*at as usize] = (partner, zeta);
                *at += 1;
            }
        }
    }

    #[inline(always)]
    fn get(&self, key: u32, partner: u32) -> f64 {
        let k = key as usize;
        if k + 1 >= self.start.len() {
            return 0.0;
        }
        self.items[self.start[k] as usize..self.start[k + 1] as usize]
            .iter()
            .find(|(p, _)| *p == partner)
            .map_or(0.0, |(_, z)| *z)
    }
}

pub struct RapierEngine {
    params: EngineParams,
    /// The parameters of a real step, and of a zero-length one (collision detection only).
    ip: IntegrationParameters,
    ip_refresh: IntegrationParameters,
    world: World,
    bodies: Bodies,
    /// Rapier body and collider of each disk (by disk index).
    handles: Vec<RigidBodyHandle>,
    disk_colliders: Vec<ColliderHandle>,
    /// Disk index (or `WALL | wall index`, or `NONE`) of each collider slot.
    owner: Vec<u32>,
    walls: Vec<Wall>,
    wall_colliders: Vec<ColliderHandle>,
    disk_pairs: Vec<DiskPair>,
    wall_pairs: Vec<WallPair>,
    disk_history: History,
    wall_history: History,
    /// The contact graph may miss a touching pair: refresh it before the next force pass.
    graph_stale: bool,
    refreshes: u64,
    /// Sort the candidate pairs by disk index before the force pass (see
    /// [`Engine::set_canonical_pair_order`]); otherwise they come in the contact graph's order.
    canonical: bool,
    steps: u64,
    report: StepReport,
}

impl RapierEngine {
    pub fn new(params: EngineParams, walls: &[Wall], disks: &[NewDisk]) -> Self {
        let ip = IntegrationParameters {
            dt: params.dt,
            length_unit: 1.0,
            // The broad-phase boxes are loosened by half of it on each side: every pair closer
            // than this is a candidate.
            normalized_prediction_distance: params.skin,
            normalized_max_linear_velocity: f64::MAX,
            max_ccd_substeps: 0,
            num_solver_iterations: 1,
            num_internal_stabilization_iterations: 0,
            warmstart_coefficient: 0.0,
            contact_recycling: false,
            ..IntegrationParameters::default()
        };
        let ip_refresh = IntegrationParameters { dt: 0.0, ..ip };
        let mut e = RapierEngine {
            params,
            ip,
            ip_refresh,
            world: World::new(),
            bodies: Bodies::default(),
            handles: Vec::new(),
            disk_colliders: Vec::new(),
            owner: Vec::new(),
            walls: Vec::new(),
            wall_colliders: Vec::new(),
            disk_pairs: Vec::new(),
            wall_pairs: Vec::new(),
            disk_history: History::default(),
            wall_history: History::default(),
            graph_stale: true,
            refreshes: 0,
            canonical: false,
            steps: 0,
            report: StepReport::default(),
        };
        for d in disks {
            e.add_disk(*d);
        }
        e.replace_walls(walls);
        e
    }

    /// Zero-length rapier steps run to bring the contact graph up to date.
    pub fn graph_refreshes(&self) -> u64 {
        self.refreshes
    }

    /// Candidate pairs of the last force pass (disk–disk, disk–wall).
    pub fn candidate_counts(&self) -> (usize, usize) {
        (self.disk_pairs.len(), self.wall_pairs.len())
    }

    /// Mass and moment of inertia rapier gives disk `i`.
    pub fn rapier_mass_properties(&self, i: usize) -> (f64, f64) {
        let rb = &self.world.bodies[self.handles[i]];
        let m = rb.mass_properties().local_mprops;
        (m.mass(), m.principal_inertia())
    }

    fn set_owner(&mut self, h: ColliderHandle, value: u32) {
        let s = slot(h);
        if s >= self.owner.len() {
            self.owner.resize(s + 1, NONE);
        }
        self.owner[s] = value;
    }

    fn add_disk(&mut self, d: NewDisk) {
        let rb = RigidBodyBuilder::dynamic()
            .translation(to_r(d.pos))
            .linvel(to_r(d.vel))
            .angvel(d.omega)
            .can_sleep(false)
            .ccd_enabled(false)
            .build();
        let h = self.world.bodies.insert(rb);
        let co = ColliderBuilder::ball(d.radius)
            .density(disk_density())
            .friction(0.0)
            .restitution(0.0)
            .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS)
            .build();
        let ch = self
            .world
            .colliders
            .insert_with_parent(co, h, &mut self.world.bodies);
        let i = self.bodies.len() as u32;
        self.set_owner(ch, i);
        self.handles.push(h);
        self.disk_colliders.push(ch);
        self.bodies.push(d);
        self.graph_stale = true;
    }

    fn replace_walls(&mut self, walls: &[Wall]) {
        for h in self.wall_colliders.drain(..) {
            self.world.colliders.remove(
                h,
                &mut self.world.islands,
                &mut self.world.bodies,
                &mut self.world.soft_bodies,
                false,
            );
            self.owner[slot(h)] = NONE;
        }
        self.walls = walls.to_vec();
        for (w, wall) in walls.iter().enumerate() {
            let co = wall_collider(wall, self.ip.prediction_distance())
                .friction(0.0)
                .restitution(0.0)
                .active_hooks(ActiveHooks::FILTER_CONTACT_PAIRS)
                .build();
            let h = self.world.colliders.insert(co);
            self.set_owner(h, WALL | w as u32);
            self.wall_colliders.push(h);
        }
        // New walls: every wall contact starts a fresh history.
        self.wall_pairs.clear();
        self.graph_stale = true;
    }

    /// Brings the contact graph to the current positions (collision detection only).
    fn refresh_graph(&mut self) {
        self.world.step(&self.ip_refresh);
        self.refreshes += 1;
        self.graph_stale = false;
    }

    /// Rebuilds the candidate lists from the contact graph, carrying each pair's history.
    fn gather_pairs(&mut self) {
        let n = self.bodies.len();
        self.disk_history.build(n, &self.disk_pairs, |p| {
            (p.zeta != 0.0).then(|| (p.i.min(p.j), p.i.max(p.j), p.zeta))
        });
        self.wall_history.build(n, &self.wall_pairs, |p| {
            (p.zeta != 0.0).then_some((p.i, p.wall, p.zeta))
        });
        self.disk_pairs.clear();
        self.wall_pairs.clear();
        let owner = &self.owner;
        let of = |h: ColliderHandle| owner.get(slot(h)).copied().unwrap_or(NONE);
        // The pairs are large and the loop reads two handles from each: fetch ahead.
        let mut ahead = self.world.narrow.contact_pairs().skip(PREFETCH_AHEAD);
        for cp in self.world.narrow.contact_pairs() {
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
                    self.disk_pairs.push(DiskPair {
                        i,
                        j,
                        zeta: self.disk_history.get(i, j),
                    });
                }
                (false, true) | (true, false) => {
                    let (i, w) = if a & WALL == 0 {
                        (a, b & !WALL)
                    } else {
                        (b, a & !WALL)
                    };
                    self.wall_pairs.push(WallPair {
                        i,
                        wall: w,
                        zeta: self.wall_history.get(i, w),
                    });
                }
                (true, true) => {}
            }
        }
        if self.canonical {
            // The contact graph's order depends on its history (insertions, removals, refreshes);
            // the disk indices do not.
            self.disk_pairs.sort_unstable_by_key(|p| (p.i, p.j));
            self.wall_pairs.sort_unstable_by_key(|p| (p.i, p.wall));
        }
    }

    fn compute_forces(&mut self, dt: f64) -> OverlapWatch {
        let watch = forces::force_pass(
            &self.params,
            dt,
            &mut self.bodies,
            &self.walls,
            &mut self.disk_pairs,
            &mut self.wall_pairs,
            &mut self.report.contact_log,
        );
        self.report.contacts = watch.contacts;
        watch
    }

    /// Hands the forces of the force pass to rapier; returns false if one is not finite.
    fn push_forces(&mut self) -> bool {
        let mut sum = 0.0;
        let b = &self.bodies;
        for ((h, f), t) in self.handles.iter().zip(&b.force).zip(&b.torque) {
            let rb = &mut self.world.bodies[*h];
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force(to_r(*f), false);
            rb.add_torque(*t, false);
            sum += f.x + f.y + t;
        }
        sum.is_finite()
    }

    /// Reads the state back from rapier; returns the largest displacement of the step.
    fn pull_state(&mut self) -> f64 {
        let mut max2: f64 = 0.0;
        let b = &mut self.bodies;
        for (i, h) in self.handles.iter().enumerate() {
            let rb = &self.world.bodies[*h];
            let x = from_r(rb.translation());
            max2 = max2.max((x - b.pos[i]).norm_squared());
            b.pos[i] = x;
            b.vel[i] = from_r(rb.linvel());
            b.omega[i] = rb.angvel();
        }
        max2.sqrt()
    }

    fn non_finite(&self, i: usize) -> SimError {
        SimError::non_finite(&self.bodies, i, self.steps, self.params.dt)
    }
}

impl Engine for RapierEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Rapier
    }

    fn step(&mut self) -> Result<(), SimError> {
        let dt = self.params.dt;
        self.report.timer.start();
        if self.graph_stale {
            self.refresh_graph();
        }
        self.report.timer.lap(|s| &mut s.library_step);
        self.gather_pairs();
        self.report.timer.lap(|s| &mut s.neighbors);
        let watch = self.compute_forces(dt);
        self.report.timer.lap(|s| &mut s.forces);
        if !self.push_forces() {
            let b = &self.bodies;
            let i = (0..b.len())
                .find(|&i| {
                    !(b.force[i].x.is_finite()
                        && b.force[i].y.is_finite()
                        && b.torque[i].is_finite())
                })
                .or_else(|| b.first_non_finite())
                .unwrap_or(0);
            return Err(self.non_finite(i));
        }
        self.report.timer.lap(|s| &mut s.transfer);
        self.world.step(&self.ip);
        self.report.timer.lap(|s| &mut s.library_step);
        let max_disp = self.pull_state();
        // Two disks may have closed their gap by twice the largest displacement: beyond the
        // prediction distance, the graph could miss a pair at the next force pass (a NaN
        // displacement also refreshes it; the blow-up check below reports it anyway).
        let graph_safe = 2.0 * max_disp < self.ip.prediction_distance();
        self.graph_stale |= !graph_safe;
        self.steps += 1;
        self.report.timer.lap(|s| &mut s.transfer);
        if let Some(i) = self.bodies.first_non_finite_fast() {
            return Err(self.non_finite(i));
        }
        watch.check(
            self.params.max_overlap,
            &self.bodies,
            self.steps,
            self.steps as f64 * dt,
        )
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    fn remove(&mut self, ids: &[u32]) {
        let n_old = self.bodies.len();
        // cur_to_old[k]: the old index of the disk now at index k.
        let mut cur_to_old: Vec<u32> = (0..n_old as u32).collect();
        let mut removed = 0;
        let mut i = 0;
        while i < self.bodies.len() {
            if !ids.contains(&self.bodies.id[i]) {
                i += 1;
                continue;
            }
            let w = &mut self.world;
            w.bodies.remove(
                self.handles[i],
                &mut w.islands,
                &mut w.colliders,
                &mut w.impulse_joints,
                &mut w.multibody_joints,
                &mut w.soft_bodies,
                true,
            );
            self.owner[slot(self.disk_colliders[i])] = NONE;
            self.bodies.swap_remove(i);
            self.handles.swap_remove(i);
            self.disk_colliders.swap_remove(i);
            cur_to_old.swap_remove(i);
            if i < self.bodies.len() {
                let ch = self.disk_colliders[i];
                self.owner[slot(ch)] = i as u32;
            }
            removed += 1;
        }
        if removed == 0 {
            return;
        }
        let mut old_to_new = vec![NONE; n_old];
        for (new, &old) in cur_to_old.iter().enumerate() {
            old_to_new[old as usize] = new as u32;
        }
        self.disk_pairs.retain_mut(|p| {
            let (i, j) = (old_to_new[p.i as usize], old_to_new[p.j as usize]);
            (p.i, p.j) = (i.min(j), i.max(j));
            i != NONE && j != NONE
        });
        self.wall_pairs.retain_mut(|p| {
            p.i = old_to_new[p.i as usize];
            p.i != NONE
        });
        self.graph_stale = true;
    }

    fn insert(&mut self, disk: NewDisk) {
        self.add_disk(disk);
    }

    fn set_belt_velocity(&mut self, v: Vec2) {
        self.params.belt_velocity = v;
    }

    fn set_walls(&mut self, walls: &[Wall]) {
        self.replace_walls(walls);
    }

    /// The stage timer's `library_step` is the time in rapier's step (collision detection,
    /// rapier's bookkeeping and integration, graph refreshes included), `neighbors` reading the
    /// contact graph into the pair lists, `forces` the shared force pass, `transfer` handing the
    /// forces over and reading the state back.
    fn report(&self) -> &StepReport {
        &self.report
    }

    /// The pairs are those of the last force pass; the contact graph itself is not exported; the
    /// importing engine rebuilds it at the current positions before its first force pass, which
    /// finds every pair in contact (the graph-safety test of [`Engine::step`] guarantees it).
    fn export_state(&self) -> EngineState {
        let (disk_pairs, wall_pairs) =
            state::by_id(&self.bodies, &self.disk_pairs, &self.wall_pairs);
        EngineState {
            steps: self.steps,
            bodies: self.bodies.clone(),
            disk_pairs,
            wall_pairs,
            list_anchor: Vec::new(),
        }
    }

    fn import_state(&mut self, state: &EngineState) -> Result<(), StateError> {
        let index = state.index_of_ids(self.walls.len())?;
        if state.bodies.id != self.bodies.id {
            return Err(StateError::Lengths(
                "the engine was not built from the state's disks".into(),
            ));
        }
        self.bodies = state.bodies.clone();
        (self.disk_pairs, self.wall_pairs) = state::by_index(state, &index);
        self.steps = state.steps;
        self.graph_stale = true;
        Ok(())
    }

    fn set_canonical_pair_order(&mut self, on: bool) {
        self.canonical = on;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> EngineParams {
        let mut p = crate::protocol::engine_params(&crate::scenario::Scenario::default(), 0.0);
        p.max_overlap = 0.2;
        p
    }

    fn disk(id: u32, x: f64, y: f64) -> NewDisk {
        NewDisk::at_rest(id, Vec2::new(x, y))
    }

    #[test]
    fn a_disk_has_mass_m_and_inertia_m_d2_over_8() {
        let e = RapierEngine::new(params(), &[], &[disk(0, 0.0, 0.0)]);
        let (m, i) = e.rapier_mass_properties(0);
        assert!((m - units::MASS).abs() < 1e-12 * units::MASS, "mass {m}");
        assert!(
            (i - units::INERTIA).abs() < 1e-12 * units::INERTIA,
            "inertia {i}"
        );
    }

    #[test]
    fn a_larger_disk_has_the_mass_of_its_area_and_agrees_with_the_bodies() {
        // d = 1.4: the area, so the mass, is 1.96 times the unit disk's.
        let big = NewDisk {
            radius: 0.7,
            ..disk(0, 0.0, 0.0)
        };
        let e = RapierEngine::new(params(), &[], &[big]);
        let (m, i) = e.rapier_mass_properties(0);
        let b = e.bodies();
        assert!((m - 1.96 * units::MASS).abs() < 1e-12, "mass {m}");
        assert!((i - 1.96 * 1.96 / 8.0).abs() < 1e-12, "inertia {i}");
        assert!((b.mass[0] - m).abs() < 1e-12 && (b.inertia[0] - i).abs() < 1e-12);
    }

    #[test]
    fn rapier_integrates_a_constant_force_with_symplectic_euler() {
        // A free disk (no belt friction) pushed by a constant force through the belt law is
        // awkward; instead compare one rapier step with a known force directly.
        let mut e = RapierEngine::new(params(), &[], &[disk(0, 0.0, 0.0)]);
        let dt = e.params.dt;
        e.refresh_graph();
        let f = Vec2::new(3.0, -2.0);
        let t = 0.7;
        {
            let rb = &mut e.world.bodies[e.handles[0]];
            rb.add_force(to_r(f), false);
            rb.add_torque(t, false);
        }
        e.world.step(&e.ip);
        e.pull_state();
        let b = e.bodies();
        let v = f * dt / units::MASS;
        assert!((b.vel[0] - v).norm() < 1e-12, "{:?}", b.vel[0]);
        assert!((b.pos[0] - v * dt).norm() < 1e-15, "{:?}", b.pos[0]);
        assert!((b.omega[0] - t * dt / units::INERTIA).abs() < 1e-12);
    }

    #[test]
    fn history_rows_find_their_entries() {
        let pairs = [
            DiskPair {
                i: 3,
                j: 1,
                zeta: 0.5,
            },
            DiskPair {
                i: 0,
                j: 2,
                zeta: 0.0,
            },
            DiskPair {
                i: 1,
                j: 4,
                zeta: -0.25,
            },
        ];
        let mut h = History::default();
        h.build(5, &pairs, |p| {
            (p.zeta != 0.0).then(|| (p.i.min(p.j), p.i.max(p.j), p.zeta))
        });
        assert_eq!(h.get(1, 3), 0.5);
        assert_eq!(h.get(1, 4), -0.25);
        assert_eq!(h.get(0, 2), 0.0);
        assert_eq!(h.get(4, 1), 0.0);
        assert_eq!(h.get(9, 1), 0.0);
    }
}
