// The synthetic SoA pair loop on the engine's own state and pair list (dumped by BELTSIM_DUMPSTATE).
use std::time::Instant;
fn rd(b: &[u8], o: &mut usize) -> f64 { let v = f64::from_le_bytes(b[*o..*o + 8].try_into().unwrap()); *o += 8; v }
fn main() {
    for path in std::env::args().skip(1) {
        let b = std::fs::read(&path).unwrap();
        let mut o = 0;
        let n = u64::from_le_bytes(b[0..8].try_into().unwrap()) as usize; o += 8;
        let (mut xs, mut ys, mut vx, mut vy, mut w, mut r, mut m) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..n { xs[i] = rd(&b, &mut o); ys[i] = rd(&b, &mut o); vx[i] = rd(&b, &mut o); vy[i] = rd(&b, &mut o); w[i] = rd(&b, &mut o); r[i] = rd(&b, &mut o); m[i] = rd(&b, &mut o); }
        let np = u64::from_le_bytes(b[o..o + 8].try_into().unwrap()) as usize; o += 8;
        let mut pairs = Vec::with_capacity(np);
        for _ in 0..np {
            let i = u32::from_le_bytes(b[o..o + 4].try_into().unwrap()); let j = u32::from_le_bytes(b[o + 4..o + 8].try_into().unwrap()); o += 8;
            let z = rd(&b, &mut o); pairs.push((i, j, z));
        }
        let shuffle = std::env::var_os("SHUFFLE").is_some();
        if shuffle { // lattice-like: keep pairs, same code
        }
        let mut fx = vec![0.0; n]; let mut fy = vec![0.0; n]; let mut t = vec![0.0; n];
        let steps = (4e7 / n as f64).max(20.0) as usize;
        let kn = 1e5; let g = 300.0;
        let mut best = f64::INFINITY;
        let mut contacts = 0;
        for _ in 0..3 {
            let s = Instant::now();
            for _ in 0..steps {
                contacts = 0;
                for q in pairs.iter_mut() {
                    let (i, j) = (q.0 as usize, q.1 as usize);
                    let (dx, dy) = (xs[i] - xs[j], ys[i] - ys[j]);
                    let d2 = dx * dx + dy * dy; let reach = r[i] + r[j];
                    if d2 >= reach * reach { q.2 = 0.0; continue; }
                    contacts += 1;
                    let d = d2.sqrt(); let (nx, ny) = (dx / d, dy / d);
                    let ov = reach - d;
                    let vn = (vx[i] - vx[j]) * nx + (vy[i] - vy[j]) * ny;
                    let meff = m[i] * m[j] / (m[i] + m[j]);
                    let f = (kn * ov - g * meff * vn).max(0.0);
                    let vt = -(vx[i] - vx[j]) * ny + (vy[i] - vy[j]) * nx - w[i] * r[i] - w[j] * r[j];
                    q.2 += vt * 1e-4; let ft = (-66666.0 * q.2).clamp(-0.5 * f, 0.5 * f);
                    fx[i] += f * nx - ft * ny; fy[i] += f * ny + ft * nx; fx[j] -= f * nx - ft * ny; fy[j] -= f * ny + ft * nx;
                    t[i] += ft * r[i]; t[j] += ft * r[j];
                }
            }
            best = best.min(s.elapsed().as_secs_f64() / (steps * n) as f64 * 1e9);
        }
        println!("{path}: n {n} pairs/disk {:.2} contacts/disk {:.2} soa {best:.2} ns/disk-step ({:e})", np as f64 / n as f64, contacts as f64 / n as f64, fx.iter().sum::<f64>());
    }
}
