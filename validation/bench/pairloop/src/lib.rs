//! The simplified contact law and the SoA pair pass shared by the stand-alone loops (see README.md).

/// One array per quantity, as the engine's `Bodies`.
pub struct Soa {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub w: Vec<f64>,
    pub r: Vec<f64>,
    pub m: Vec<f64>,
}

/// A normal spring–dashpot and a tangential spring capped at half the normal force, over the
/// half list `pairs` (i, j, shear history), into the sums `fx`, `fy`, `t`.
pub fn pair_pass(s: &Soa, pairs: &mut [(u32, u32, f64)], fx: &mut [f64], fy: &mut [f64], t: &mut [f64]) {
    let (kn, g) = (1e5, 300.0);
    for q in pairs.iter_mut() {
        let (i, j) = (q.0 as usize, q.1 as usize);
        let (dx, dy) = (s.xs[i] - s.xs[j], s.ys[i] - s.ys[j]);
        let d2 = dx * dx + dy * dy;
        let reach = s.r[i] + s.r[j];
        if d2 >= reach * reach {
            q.2 = 0.0;
            continue;
        }
        let d = d2.sqrt();
        let (nx, ny) = (dx / d, dy / d);
        let ov = reach - d;
        let vn = (s.vx[i] - s.vx[j]) * nx + (s.vy[i] - s.vy[j]) * ny;
        let meff = s.m[i] * s.m[j] / (s.m[i] + s.m[j]);
        let f = (kn * ov - g * meff * vn).max(0.0);
        let vt = -(s.vx[i] - s.vx[j]) * ny + (s.vy[i] - s.vy[j]) * nx - s.w[i] * s.r[i] - s.w[j] * s.r[j];
        q.2 += vt * 1e-4;
        let ft = (-66666.0 * q.2).clamp(-0.5 * f, 0.5 * f);
        fx[i] += f * nx - ft * ny;
        fy[i] += f * ny + ft * nx;
        fx[j] -= f * nx - ft * ny;
        fy[j] -= f * ny + ft * nx;
        t[i] += ft * s.r[i];
        t[j] += ft * s.r[j];
    }
}
