//! The fields "compute": watches the discharge, samples every K steps inside the window, and
//! keeps the kernel sums on the grid (added over the samples) and on each outlet's counting
//! line (kept per sample, for batch errors).
//!
//! The contact stress needs each contact's force and branch vector: the sampler asks the engine
//! to record the contacts of the one step before each sample and to stop afterwards, so the
//! steps in between pay nothing and the trajectory is the same as without it.

use super::kernel::Kernel;
use super::probes::{Grid, Line};
use super::settings::FieldSettings;
use super::sums::{BeltFrame, Sums};
use crate::engine::Engine;
use crate::geometry::Geometry;
use crate::protocol::Moment;
use crate::scenario::{FeedMode, Scenario};

/// One outlet's counting line with a row of sums per sample.
pub struct OutletLine {
    pub exit: usize,
    pub line: Line,
    /// Sample times [sqrt(d/g)] and their sums.
    pub times: Vec<f64>,
    pub samples: Vec<Sums>,
}

pub struct FieldSampler {
    pub settings: FieldSettings,
    pub kernel: Kernel,
    pub grid: Grid,
    pub sums: Sums,
    pub lines: Vec<OutletLine>,
    pub belt: BeltFrame,
    transient: usize,
    min_pile: u32,
    drains: bool,
    /// Discharge times of the first and last sample [sqrt(d/g)].
    pub first: Option<f64>,
    pub last: f64,
}

impl FieldSampler {
    pub fn new(settings: FieldSettings, s: &Scenario, g: &Geometry) -> Self {
        let kernel = Kernel::new(settings.kernel, settings.width);
        let grid = Grid::covering(Grid::extent(g), settings.spacing);
        let lines = g
            .outlets
            .iter()
            .enumerate()
            .map(|(exit, e)| OutletLine {
                exit,
                line: Line::across(e.span.a, e.span.b, settings.spacing, kernel.cutoff),
                times: Vec::new(),
                samples: Vec::new(),
            })
            .collect();
        FieldSampler {
            kernel,
            sums: Sums::new(grid.nx * grid.ny),
            grid,
            lines,
            belt: BeltFrame {
                direction: g.belt_direction,
                speed: s.belt.velocity,
                tolerance: s.measure.belt_velocity_tolerance,
            },
            transient: s.measure.transient_crossings as usize,
            min_pile: s.measure.min_pile,
            drains: s.run.mode == FeedMode::Discharge,
            settings,
            first: None,
            last: 0.0,
        }
    }

    /// Inside the window: the given one, or the steady window (after the transient crossings,
    /// and while the pile is deep enough when it drains).
    fn in_window(&self, m: &Moment) -> bool {
        match self.settings.window {
            Some([t0, t1]) => m.t >= t0 && m.t <= t1,
            None => m.crossings.len() > self.transient && (!self.drains || m.pile >= self.min_pile),
        }
    }

    /// Called after every step of the discharge.
    pub fn observe(&mut self, m: &Moment, e: &mut dyn Engine) {
        let k = self.settings.every;
        let step = e.steps();
        if step.is_multiple_of(k) && self.in_window(m) {
            self.sample(m.t, e);
        }
        e.record_contacts((step + 1).is_multiple_of(k));
    }

    fn sample(&mut self, t: f64, e: &dyn Engine) {
        let b = e.bodies();
        let contacts = e.recorded_contacts();
        self.sums.add_disks(
            &self.grid,
            &self.kernel,
            &b.pos,
            &b.vel,
            &b.mass,
            &self.belt,
        );
        self.sums.add_contacts(&self.grid, &self.kernel, contacts);
        self.sums.samples += 1;
        for l in &mut self.lines {
            let mut s = Sums::new(l.line.s.len());
            s.add_disks(&l.line, &self.kernel, &b.pos, &b.vel, &b.mass, &self.belt);
            s.samples = 1;
            l.times.push(t);
            l.samples.push(s);
        }
        self.first.get_or_insert(t);
        self.last = t;
    }
}
