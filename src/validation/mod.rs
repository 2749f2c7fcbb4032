//! Checks of the engines against analytic results and against each other.

pub mod analytic;
pub mod engines;
pub mod geometries;
pub mod lammps;
