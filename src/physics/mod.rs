//! The force laws of the model, written once and called by every engine.
//!
//! Everything here is a pure function of the state it is given: the engines differ only in how
//! they find neighbours and integrate, never in the physics.

pub mod belt;
pub mod contact;
pub mod real;
pub mod units;

pub use belt::{BeltLaw, BeltSpin};
pub use contact::{
    ContactForce, ContactKinematics, ContactLaw, DampingMass, NormalDamping, TangentialModel,
};

/// The vector type of the whole crate: 2-D, f64 (f32 cannot resolve v·dt = 1e-6 at |x| = 25).
pub type Vec2 = nalgebra::Vector2<f64>;
