//! What watches a discharge for the run's records, beside the sensor: the coarse-grained fields'
//! sampler (`--fields`), the snapshots (`--frames`) and the trajectory dump (`--dump`). One
//! observer of `protocol::run` feeds them all; each is there only when asked for.

use crate::compute::fields::FieldSampler;
use crate::draw::snapshots::Snapshots;
use crate::engine::Engine;
use crate::output::xyz::Dump;
use crate::protocol::Moment;

#[derive(Default)]
pub struct Recorders {
    pub fields: Option<FieldSampler>,
    pub snapshots: Option<Snapshots>,
    pub dump: Option<Dump>,
}

impl Recorders {
    /// After a step of the discharge; a dump that cannot be written stops the run.
    pub fn observe(&mut self, m: &Moment, e: &mut dyn Engine) -> Result<(), String> {
        if let Some(f) = self.fields.as_mut() {
            f.observe(m, e);
        }
        if let Some(s) = self.snapshots.as_mut() {
            s.observe(m.t, e.bodies());
        }
        self.dump
            .as_mut()
            .map_or(Ok(()), |d| d.observe(m.t, e.bodies()))
    }
}
