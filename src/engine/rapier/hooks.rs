//! The physics hooks that keep rapier's contact computation out of the dynamics.
//!
//! Rapier's broad phase still finds the candidate pairs and registers them in the narrow phase's
//! contact graph, but the pair filter refuses every pair: the narrow phase then computes no
//! contact manifold, so no solver could apply an impulse (and the disks' bodies, in a world of
//! their own, have no colliders for one to act on). The pair itself stays in the contact graph
//! for as long as the broad phase keeps it (its loosened bounding boxes overlap), which is all the
//! engine reads. The contact forces come from the shared force pass instead.

use rapier2d_f64::prelude::{PairFilterContext, PhysicsHooks, SolverFlags};

/// Refuses every contact pair (only set on colliders with `ActiveHooks::FILTER_CONTACT_PAIRS`).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoResponse;

impl PhysicsHooks for NoResponse {
    fn filter_contact_pair(&self, _context: &PairFilterContext) -> Option<SolverFlags> {
        None
    }

    fn filter_intersection_pair(&self, _context: &PairFilterContext) -> bool {
        false
    }
}
