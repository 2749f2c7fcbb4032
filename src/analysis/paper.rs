//! The paper's published constants, which every report compares against: Beverloo's C and k,
//! the critical-velocity constant C_c, P at low velocity, and the exponents a and b of its
//! transition law (lengths in d, velocities in sqrt(d g)).

pub const PAPER_C: f64 = 0.866;
/// [d]
pub const PAPER_K: f64 = 3.23;
pub const PAPER_CC: f64 = 1.3;
pub const PAPER_P_LOW: f64 = 0.8;
pub const PAPER_A: f64 = 0.5;
pub const PAPER_B: f64 = 1.5;
