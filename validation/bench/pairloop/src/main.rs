// Synthetic pair loop: disks on a jittered triangular lattice in a strip 77 d tall, sorted by
// cells along the short side first (as the reference engine), half list j > i within 1.2 d.
// SoA (like Bodies) vs AoS (one 64-byte record per disk). ns per disk-step of the pair pass alone.
use std::time::Instant;
#[derive(Clone, Copy, Default)]
#[repr(C, align(64))]
struct Rec { x: f64, y: f64, vx: f64, vy: f64, w: f64, r: f64, m: f64, _p: f64 }
fn main() {
    let sizes: Vec<usize> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    for &n in &sizes {
        let rows: usize = std::env::var("ROWS").ok().and_then(|v| v.parse().ok()).unwrap_or(85); let cols = n / rows;
        let mut seed = 12345u64;
        let mut rnd = || { seed ^= seed << 13; seed ^= seed >> 7; seed ^= seed << 17; (seed % 1000) as f64 / 1000.0 };
        let mut p: Vec<(f64, f64)> = Vec::with_capacity(n);
        for c in 0..cols { for r in 0..rows {
            let x = c as f64 * 0.866 * 0.995; let y = r as f64 * 0.995 + if c % 2 == 1 { 0.5 } else { 0.0 };
            p.push((x + 0.01 * rnd(), y + 0.01 * rnd()));
        }}
        let n = p.len();
        let cell = 1.2f64;
        // short side first: y fastest
        let ny = (rows as f64 / cell).ceil() as usize + 1; let _ = ny;
        p.sort_by_key(|&(x, y)| ((x / cell) as usize) * ny + (y / cell) as usize);
        // pairs j>i within cutoff (brute force over a window)
        let mut pairs: Vec<(u32, u32, f64)> = Vec::new();
        for i in 0..n { for j in i + 1..(i + 400).min(n) {
            let (dx, dy) = (p[i].0 - p[j].0, p[i].1 - p[j].1);
            if dx * dx + dy * dy < 1.2 * 1.2 { pairs.push((i as u32, j as u32, 0.0)); }
        }}
        let (mut xs, mut ys, mut vx, mut vy, mut w, mut r, mut m) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.5; n], vec![1.0; n]);
        for i in 0..n { xs[i] = p[i].0; ys[i] = p[i].1; vx[i] = 0.001 * rnd(); vy[i] = 0.001 * rnd(); w[i] = 0.0; }
        let mut fx = vec![0.0; n]; let mut fy = vec![0.0; n]; let mut t = vec![0.0; n];
        let recs: Vec<Rec> = (0..n).map(|i| Rec { x: xs[i], y: ys[i], vx: vx[i], vy: vy[i], w: w[i], r: r[i], m: m[i], _p: 0.0 }).collect();
        let (mut kv, mut kw, mut kz) = (vec![0.0f64; n], vec![0.0f64; n], vec![0.0f64; 2 * n]);
        let steps = (4e7 / n as f64).max(20.0) as usize;
        let soa_arrays = pairbench::Soa { xs: xs.clone(), ys: ys.clone(), vx: vx.clone(), vy: vy.clone(), w: w.clone(), r: r.clone(), m: m.clone() };
        let soa = |pairs: &mut Vec<(u32, u32, f64)>, fx: &mut Vec<f64>, fy: &mut Vec<f64>, t: &mut Vec<f64>| {
            pairbench::pair_pass(&soa_arrays, pairs, fx, fy, t)
        };
        let (kn, g) = (1e5, 300.0);
        let aos = |pairs: &mut Vec<(u32, u32, f64)>, fx: &mut Vec<f64>, fy: &mut Vec<f64>, t: &mut Vec<f64>| {
            for q in pairs.iter_mut() {
                let (i, j) = (q.0 as usize, q.1 as usize);
                let (a, b) = (recs[i], recs[j]);
                let (dx, dy) = (a.x - b.x, a.y - b.y);
                let d2 = dx * dx + dy * dy; let reach = a.r + b.r;
                if d2 >= reach * reach { q.2 = 0.0; continue; }
                let d = d2.sqrt(); let (nx, ny) = (dx / d, dy / d);
                let ov = reach - d;
                let vn = (a.vx - b.vx) * nx + (a.vy - b.vy) * ny;
                let meff = a.m * b.m / (a.m + b.m);
                let f = (kn * ov - g * meff * vn).max(0.0);
                let vt = -(a.vx - b.vx) * ny + (a.vy - b.vy) * nx - a.w * a.r - b.w * b.r;
                q.2 += vt * 1e-4; let ft = (-66666.0 * q.2).clamp(-0.5 * f, 0.5 * f);
                fx[i] += f * nx - ft * ny; fy[i] += f * ny + ft * nx; fx[j] -= f * nx - ft * ny; fy[j] -= f * ny + ft * nx;
                t[i] += ft * a.r; t[j] += ft * b.r;
            }
        };
        let contacts = pairs.iter().filter(|q| { let (i, j) = (q.0 as usize, q.1 as usize); let (dx, dy) = (xs[i]-xs[j], ys[i]-ys[j]); dx*dx+dy*dy < 1.0 }).count();
        for (name, f) in [("soa", &soa as &dyn Fn(&mut Vec<(u32,u32,f64)>, &mut Vec<f64>, &mut Vec<f64>, &mut Vec<f64>)), ("aos", &aos)] {
            let mut best = f64::INFINITY;
            for _ in 0..3 {
                let s = Instant::now();
                for _ in 0..steps {
                    f(&mut pairs, &mut fx, &mut fy, &mut t);
                    if std::env::var_os("KICK").is_some() {
                        // a kick-like streaming pass over other arrays of the same size
                        for k in 0..n { kv[k] += fx[k] * 1e-4; kw[k] += t[k] * 1e-4; kz[k] = kz[k] * 0.999 + kv[k]; fx[k] = 0.0; fy[k] = 0.0; t[k] = 0.0; }
                    }
                }
                best = best.min(s.elapsed().as_secs_f64() / (steps * n) as f64 * 1e9);
            }
            println!("n {n} pairs/disk {:.2} contacts/disk {:.2} {name} {best:.2} ns/disk-step (checksum {:.3e})", pairs.len() as f64 / n as f64, contacts as f64 / n as f64, fx.iter().sum::<f64>());
        }
        let _ = (&mut r, &mut m, &mut w);
    }
}
