// 4K-aliasing test: the synthetic SoA pair loop on the engine's 2e4 data, with the arrays placed
// at chosen offsets within their pages: as the engine had them (pos 432, vel 2368, omega 2912,
// force 3328, torque 2896, radius 3168, mass 3184) or spread (k * 448).
use std::time::Instant;
fn rd(b: &[u8], o: &mut usize) -> f64 { let v = f64::from_le_bytes(b[*o..*o + 8].try_into().unwrap()); *o += 8; v }
unsafe fn carve(base: *mut u8, slot: usize, slot_bytes: usize, offset: usize, len: usize) -> &'static mut [f64] {
    std::slice::from_raw_parts_mut(base.add(slot * slot_bytes + offset) as *mut f64, len)
}
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let b = std::fs::read(&path).unwrap();
    let mut o = 0;
    let n = u64::from_le_bytes(b[0..8].try_into().unwrap()) as usize; o += 8;
    let mut st = vec![[0.0f64; 7]; n];
    for i in 0..n { for k in 0..7 { st[i][k] = rd(&b, &mut o); } }
    let np = u64::from_le_bytes(b[o..o + 8].try_into().unwrap()) as usize; o += 8;
    let mut pairs = Vec::with_capacity(np);
    for _ in 0..np { let i = u32::from_le_bytes(b[o..o + 4].try_into().unwrap()); let j = u32::from_le_bytes(b[o + 4..o + 8].try_into().unwrap()); o += 8; let z = rd(&b, &mut o); pairs.push((i, j, z)); }
    let slot_bytes = ((2 * n * 8 + 8192) / 4096 + 1) * 4096;
    let layout = std::alloc::Layout::from_size_align(slot_bytes * 12, 4096).unwrap();
    let base = unsafe { std::alloc::alloc_zeroed(layout) };
    // slots: 0 pos(2n) 1 vel(2n) 2 omega 3 force(2n) 4 torque 5 radius 6 mass
    for (name, offs) in [("engine-like", [432usize, 2368, 2912, 3328, 2896, 3168, 3184]), ("spread", [0, 448, 896, 1344, 1792, 2240, 2688]), ("all-zero", [0; 7])] {
        let (pos, vel, om, force, tq, rad, mass) = unsafe { (
            carve(base, 0, slot_bytes, offs[0], 2 * n), carve(base, 1, slot_bytes, offs[1], 2 * n), carve(base, 2, slot_bytes, offs[2], n),
            carve(base, 3, slot_bytes, offs[3], 2 * n), carve(base, 4, slot_bytes, offs[4], n), carve(base, 5, slot_bytes, offs[5], n), carve(base, 6, slot_bytes, offs[6], n)) };
        for i in 0..n { pos[2*i] = st[i][0]; pos[2*i+1] = st[i][1]; vel[2*i] = st[i][2]; vel[2*i+1] = st[i][3]; om[i] = st[i][4]; rad[i] = st[i][5]; mass[i] = st[i][6]; force[2*i] = 0.0; force[2*i+1] = 0.0; tq[i] = 0.0; }
        let steps = (4e7 / n as f64).max(20.0) as usize;
        let kn = 1e5; let g = 300.0;
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let s = Instant::now();
            for _ in 0..steps {
                for q in pairs.iter_mut() {
                    let (i, j) = (q.0 as usize, q.1 as usize);
                    let (dx, dy) = (pos[2*i] - pos[2*j], pos[2*i+1] - pos[2*j+1]);
                    let d2 = dx * dx + dy * dy; let reach = rad[i] + rad[j];
                    if d2 >= reach * reach { q.2 = 0.0; continue; }
                    let d = d2.sqrt(); let (nx, ny) = (dx / d, dy / d);
                    let ov = reach - d;
                    let (rvx, rvy) = (vel[2*i] - vel[2*j], vel[2*i+1] - vel[2*j+1]);
                    let vn = rvx * nx + rvy * ny;
                    let meff = mass[i] * mass[j] / (mass[i] + mass[j]);
                    let f = (kn * ov - g * meff * vn).max(0.0);
                    let vt = -rvx * ny + rvy * nx - om[i] * rad[i] - om[j] * rad[j];
                    q.2 += vt * 1e-4; let ft = (-66666.0 * q.2).clamp(-0.5 * f, 0.5 * f);
                    let (fxx, fyy) = (f * nx - ft * ny, f * ny + ft * nx);
                    force[2*i] += fxx; force[2*i+1] += fyy; force[2*j] -= fxx; force[2*j+1] -= fyy;
                    tq[i] += ft * rad[i]; tq[j] += ft * rad[j];
                }
            }
            best = best.min(s.elapsed().as_secs_f64() / (steps * n) as f64 * 1e9);
        }
        println!("{path} n {n} {name}: {best:.2} ns/disk-step ({:e})", force.iter().sum::<f64>());
    }
}
