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
        let arrays = pairbench::Soa { xs, ys, vx, vy, w, r, m };
        let contacts = pairs.iter().filter(|q| { let (i, j) = (q.0 as usize, q.1 as usize); let (dx, dy) = (arrays.xs[i] - arrays.xs[j], arrays.ys[i] - arrays.ys[j]); let rr = arrays.r[i] + arrays.r[j]; dx * dx + dy * dy < rr * rr }).count();
        let mut fx = vec![0.0; n]; let mut fy = vec![0.0; n]; let mut t = vec![0.0; n];
        let steps = (4e7 / n as f64).max(20.0) as usize;
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let s = Instant::now();
            for _ in 0..steps {
                pairbench::pair_pass(&arrays, &mut pairs, &mut fx, &mut fy, &mut t);
            }
            best = best.min(s.elapsed().as_secs_f64() / (steps * n) as f64 * 1e9);
        }
        println!("{path}: n {n} pairs/disk {:.2} contacts/disk {:.2} soa {best:.2} ns/disk-step ({:e})", np as f64 / n as f64, contacts as f64 / n as f64, fx.iter().sum::<f64>());
    }
}
