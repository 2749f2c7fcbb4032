//! Reduced units: disk diameter d = 1, disk mass m = 1, gravity g = 1.
//! Time is in sqrt(d/g), velocity in sqrt(d g), stiffness in m g / d, damping in m sqrt(g/d).

/// Disk diameter d (the unit of length).
pub const DIAMETER: f64 = 1.0;
/// Disk radius d/2.
pub const RADIUS: f64 = 0.5 * DIAMETER;
/// Disk mass m (the unit of mass).
pub const MASS: f64 = 1.0;
/// Moment of inertia of a uniform disk, m d^2 / 8.
pub const INERTIA: f64 = MASS * DIAMETER * DIAMETER / 8.0;
/// Gravity g (the unit of acceleration); it only sets the belt's normal load m g.
pub const GRAVITY: f64 = 1.0;

/// Mass of a disk of diameter `diameter` [m]: one material density for every disk, so the mass
/// is proportional to the area (a disk of diameter d has the mass m).
#[inline]
pub fn mass_of(diameter: f64) -> f64 {
    let s = diameter / DIAMETER;
    MASS * (s * s)
}

/// Moment of inertia of a uniform disk of this mass and diameter, m_i d_i^2 / 8 [m d^2].
#[inline]
pub fn inertia_of(mass: f64, diameter: f64) -> f64 {
    mass * diameter * diameter / 8.0
}
