//! The hand-written reference engine: Verlet lists over a cell grid and velocity Verlet with
//! rotation, as in the paper (and as LAMMPS's `fix nve/sphere`).
//!
//! One step: half kick v += F dt / 2m (and omega), drift x += v dt, forces at the new positions
//! with the half-step velocities (the velocity-dependent damping sees v(t + dt/2), as in LAMMPS),
//! second half kick. SPEC.md quantifies what that does to the restitution at the paper's dt.

pub mod neighbor;

use super::forces::{self, ContactLog, ContactRecord, OverlapWatch};
use super::{Bodies, Engine, EngineKind, EngineParams, NewDisk, SimError, StageSeconds};
use crate::geometry::Wall;
use crate::physics::{units, Vec2};
use neighbor::NeighborList;
use std::time::Instant;

pub struct ReferenceEngine {
    params: EngineParams,
    bodies: Bodies,
    walls: Vec<Wall>,
    list: NeighborList,
    steps: u64,
    contacts: usize,
    timing: Option<StageSeconds>,
    contact_log: ContactLog,
}

impl ReferenceEngine {
    pub fn new(params: EngineParams, walls: &[Wall], disks: &[NewDisk]) -> Self {
        let bodies = Bodies::new(disks);
        let mut list = NeighborList::new(params.skin);
        list.build(&bodies, walls, false);
        let mut e = ReferenceEngine {
            params,
            bodies,
            walls: walls.to_vec(),
            list,
            steps: 0,
            contacts: 0,
            timing: None,
            contact_log: ContactLog::default(),
        };
        // The first half kick needs the forces of the initial configuration. Computing them
        // advances no history: dt = 0 leaves every shear displacement where it is.
        let _ = e.compute_forces(0.0);
        e
    }

    /// Verlet-list rebuilds so far.
    pub fn neighbor_builds(&self) -> u64 {
        self.list.builds
    }

    fn compute_forces(&mut self, dt: f64) -> OverlapWatch {
        let p = &self.params;
        let b = &mut self.bodies;
        let mut watch = OverlapWatch::default();
        forces::clear(b);
        self.contact_log.start_pass();
        forces::disk_disk(
            &p.contact,
            dt,
            b,
            &mut self.list.disk_pairs,
            &mut watch,
            &mut self.contact_log,
        );
        forces::disk_wall(
            &p.contact,
            dt,
            b,
            &self.walls,
            &mut self.list.wall_pairs,
            &mut watch,
            &mut self.contact_log,
        );
        forces::belt(&p.belt, p.belt_velocity, dt, b);
        self.contacts = watch.contacts;
        watch
    }

    fn kick(&mut self, half_dt: f64) {
        let (kv, kw) = (half_dt / units::MASS, half_dt / units::INERTIA);
        let b = &mut self.bodies;
        for (v, f) in b.vel.iter_mut().zip(&b.force) {
            *v += f * kv;
        }
        for (w, t) in b.omega.iter_mut().zip(&b.torque) {
            *w += t * kw;
        }
    }

    fn drift(&mut self, dt: f64) {
        for (x, v) in self.bodies.pos.iter_mut().zip(&self.bodies.vel) {
            *x += v * dt;
        }
    }

    fn time_stage(&mut self, start: Instant, stage: fn(&mut StageSeconds) -> &mut f64) -> Instant {
        let now = Instant::now();
        if let Some(t) = self.timing.as_mut() {
            *stage(t) += (now - start).as_secs_f64();
        }
        now
    }
}

impl Engine for ReferenceEngine {
    fn kind(&self) -> EngineKind {
        EngineKind::Reference
    }

    fn step(&mut self) -> Result<(), SimError> {
        let dt = self.params.dt;
        let t0 = Instant::now();
        self.kick(0.5 * dt);
        self.drift(dt);
        let t1 = self.time_stage(t0, |s| &mut s.integration);
        if self.list.is_stale(&self.bodies.pos) {
            self.list.build(&self.bodies, &self.walls, true);
        }
        let t2 = self.time_stage(t1, |s| &mut s.neighbors);
        let watch = self.compute_forces(dt);
        let t3 = self.time_stage(t2, |s| &mut s.forces);
        self.kick(0.5 * dt);
        self.steps += 1;
        self.time_stage(t3, |s| &mut s.integration);
        let time = self.steps as f64 * dt;
        if let Some(i) = self.bodies.first_non_finite_fast() {
            let p = self.bodies.pos[i];
            return Err(SimError::NonFinite {
                step: self.steps,
                time,
                id: self.bodies.id[i],
                pos: (p.x, p.y),
            });
        }
        watch.check(self.params.max_overlap, &self.bodies, self.steps, time)
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn bodies(&self) -> &Bodies {
        &self.bodies
    }

    fn remove(&mut self, ids: &[u32]) {
        if self.bodies.remove_ids(ids) > 0 {
            self.list.build(&self.bodies, &self.walls, true);
        }
    }

    fn insert(&mut self, disk: NewDisk) {
        self.bodies.push(disk);
        self.list.build(&self.bodies, &self.walls, true);
    }

    fn set_belt_velocity(&mut self, v: Vec2) {
        self.params.belt_velocity = v;
    }

    fn set_walls(&mut self, walls: &[Wall]) {
        self.walls = walls.to_vec();
        self.list.build(&self.bodies, &self.walls, false);
    }

    fn contact_count(&self) -> usize {
        self.contacts
    }

    fn enable_timing(&mut self) {
        self.timing = Some(StageSeconds::default());
    }

    fn stage_seconds(&self) -> Option<StageSeconds> {
        self.timing
    }

    fn record_contacts(&mut self, on: bool) {
        self.contact_log.recording = on;
    }

    fn recorded_contacts(&self) -> &[ContactRecord] {
        &self.contact_log.contacts
    }
}
