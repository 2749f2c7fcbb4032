//! Checks of the engines against analytic results and against each other.

pub mod analytic;
pub mod cases;
pub mod engines;
pub mod geometries;
pub mod lammps;
