//! Crystalline order of a pack (a measurement, a "compute" in LAMMPS's terms): the hexatic
//! bond-orientational order parameter psi_6.
//!
//! For disk i with neighbours j at angles theta_ij, psi_6(i) = (1/n_i) sum_j exp(6 i theta_ij);
//! |psi_6(i)| is 1 for a disk in a perfect triangular lattice and small in a disordered pack.
//! The pack's value is the mean of |psi_6(i)| over its disks (the local order: a pack of
//! crystallites in several orientations still scores high, as its snapshots look ordered).
//! Neighbours are the disks whose surfaces are closer than [`NEIGHBOUR_GAP`] times the sum of
//! the radii (in a settled pack the contacts, plus near-contacts the gap lets in); a disk with
//! fewer than [`MIN_NEIGHBOURS`] (a rattler, or one on a wall) is left out: with one or two
//! bonds |psi_6| says nothing about a lattice.

use crate::physics::Vec2;
use std::collections::HashMap;

/// Two disks are neighbours when |x_i - x_j| < (1 + NEIGHBOUR_GAP) (r_i + r_j): far below the
/// triangular lattice's second shell (sqrt(3) = 1.73 diameters).
pub const NEIGHBOUR_GAP: f64 = 0.2;
/// Disks with fewer neighbours than this are not counted.
pub const MIN_NEIGHBOURS: usize = 3;

/// The mean |psi_6| over the disks (centres and radii [d]) that have at least
/// [`MIN_NEIGHBOURS`] neighbours, and how many those are; (0, 0) when none has.
pub fn psi_6(pos: &[Vec2], radius: &[f64]) -> (f64, usize) {
    let r_max = radius.iter().copied().fold(0.0, f64::max);
    let cell = 2.0 * r_max * (1.0 + NEIGHBOUR_GAP);
    if pos.is_empty() || cell <= 0.0 {
        return (0.0, 0);
    }
    let key = |p: Vec2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
    let mut grid: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in pos.iter().enumerate() {
        grid.entry(key(*p)).or_default().push(i);
    }
    let (mut sum, mut counted) = (0.0, 0);
    for (i, p) in pos.iter().enumerate() {
        let (cx, cy) = key(*p);
        let (mut re, mut im, mut n) = (0.0, 0.0, 0usize);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &j in grid.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                    let b = pos[j] - p;
                    let reach = (1.0 + NEIGHBOUR_GAP) * (radius[i] + radius[j]);
                    if j != i && b.norm_squared() < reach * reach {
                        let theta = 6.0 * b.y.atan2(b.x);
                        re += theta.cos();
                        im += theta.sin();
                        n += 1;
                    }
                }
            }
        }
        if n >= MIN_NEIGHBOURS {
            sum += re.hypot(im) / n as f64;
            counted += 1;
        }
    }
    if counted == 0 {
        (0.0, 0)
    } else {
        (sum / counted as f64, counted)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangular_lattice_has_psi_6_one_and_a_square_one_zero() {
        // Triangular: every bond at a multiple of 60 degrees, exp(6 i theta) = 1.
        let tri: Vec<Vec2> = (0..10)
            .flat_map(|r| (0..10).map(move |c| (r, c)))
            .map(|(r, c)| Vec2::new(c as f64 + 0.5 * (r % 2) as f64, r as f64 * 0.75f64.sqrt()))
            .collect();
        // Two corners of the 10 x 10 patch have only two neighbours and are not counted.
        let (p, n) = psi_6(&tri, &vec![0.5; tri.len()]);
        assert!((p - 1.0).abs() < 1e-12 && n == tri.len() - 2, "{p} {n}");
        // Square: four bonds at multiples of 90 degrees, exp(6 i theta) = +1, -1, +1, -1.
        let sq: Vec<Vec2> = (0..10)
            .flat_map(|r| (0..10).map(move |c| Vec2::new(c as f64, r as f64)))
            .collect();
        // Interior disks give 0, the 32 edge disks (three bonds: 1 - 1 + 1) 1/3 each, the four
        // corners (two bonds) are not counted.
        let (p, n) = psi_6(&sq, &vec![0.5; sq.len()]);
        assert!((p - 32.0 / 3.0 / 96.0).abs() < 1e-9 && n == 96, "{p} {n}");
    }
}
