//! LAMMPS as a third engine: the exported deck says what the scenario says, refuses what it
//! cannot express, and (where `lmp` is installed) discharges like our engines.
//!
//! The discharge comparison needs the system's LAMMPS. Without it the test prints that it was
//! skipped, unless BELTSIM_REQUIRE_LAMMPS=1 (which `.ci/run` sets): then it fails, so CI can
//! never pass by skipping.

use crate::common;

use beltsim::engine::EngineKind;
use beltsim::lammps::{self, deck};
use beltsim::physics::units;
use beltsim::protocol;
use beltsim::scenario::Scenario;
use beltsim::validate::lammps as vl;

fn scenario(sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_json_str("{}", "test", &sets).unwrap()
}

/// A fresh, empty directory for one LAMMPS case.
fn temp_dir(name: &str) -> std::path::PathBuf {
    common::scratch(&format!("lammps-{name}"))
}

#[test]
fn the_deck_carries_the_contact_law_with_damping_per_unit_effective_mass() {
    let s = scenario(&["belt.shear_spring=false", "disks.count=50"]);
    let dir = temp_dir("deck");
    let e = deck::export(&s, &dir).unwrap();
    let text = std::fs::read_to_string(&e.input).unwrap();
    let c = s.contact;
    // gran/hooke/history damps with m_eff gamma: our per-contact gamma over m_eff = m/2 between
    // disks, over m against a wall.
    let pair = format!(
        "pair_style      gran/hooke/history {} {} {} {} {} 1",
        c.kn,
        c.kt,
        c.gamma_n / (0.5 * units::MASS),
        c.gamma_t / (0.5 * units::MASS),
        c.friction
    );
    assert!(text.contains(&pair), "no `{pair}` in the deck");
    let wall = format!(
        "wall/gran/region hooke/history {} {} {} {} {} 1",
        c.kn, c.kt, c.gamma_n, c.gamma_t, c.friction
    );
    assert!(text.contains(&wall));
    for line in [
        "dimension       2",
        "atom_style      sphere",
        "units           lj",
        "fix             integrate all nve/sphere disc",
        "fix             2d all enforce2d",
        "comm_modify     vel yes",
        "set             type 1 mass 1.0",
    ] {
        assert!(text.contains(line), "no `{line}` in the deck");
    }
    assert!(text.contains(&format!("timestep        {}", s.time.dt)));
    // The paper's frame: 3 frame walls and the closing wall, then the barrier's two halves.
    assert_eq!(e.walls, 6);
    // The data file holds our placement: N atoms, ids from 1.
    let data = std::fs::read_to_string(dir.join(deck::DATA)).unwrap();
    assert!(data.contains(&format!("{} atoms", s.disks.count)));
    let rows = data.lines().skip_while(|l| !l.starts_with("Atoms")).skip(2);
    assert_eq!(rows.filter(|l| !l.trim().is_empty()).count(), 50);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn what_lammps_cannot_express_is_refused_by_name() {
    let dir = temp_dir("refused");
    let bidisperse = format!("disks.size={BIDISPERSE}");
    let cases: [(&[&str], &str); 7] = [
        (&[], "belt.shear_spring"),
        (
            &[
                "belt.shear_spring=false",
                &bidisperse,
                "contact.damping_mass=constant",
            ],
            "contact.damping_mass = \"constant\" with disks of several sizes",
        ),
        (
            &["belt.shear_spring=false", "run.mode=continuous"],
            "run.mode",
        ),
        (
            &["belt.shear_spring=false", "contact.tangential=paper_sign"],
            "contact.tangential",
        ),
        (
            &["belt.shear_spring=false", "contact.damping=limit_damping"],
            "contact.damping",
        ),
        (
            &["belt.shear_spring=false", "barrier.kind=slanted"],
            "slanted segment",
        ),
        (
            &["belt.shear_spring=false", "barrier.kind=funnel"],
            "slanted segment",
        ),
    ];
    for (sets, name) in cases {
        let e = deck::export(&scenario(sets), &dir).unwrap_err().to_string();
        assert!(e.contains(name), "{sets:?}: `{e}` does not name {name}");
    }
    // The obstacle builder is a circle: expressible.
    let s = scenario(&["belt.shear_spring=false", "barrier.kind=obstacle"]);
    let e = deck::export(&s, &dir).unwrap();
    let text = std::fs::read_to_string(e.input).unwrap();
    assert!(text.contains("cylinder z 0 6 2 -0.5 0.5 side out"));
    // A thick barrier's square blocks are block regions; its round-edged ones are polygons
    // LAMMPS has no region for; a disk-built barrier is cylinders.
    let s = scenario(&["belt.shear_spring=false", "barrier.thickness=1"]);
    let text = std::fs::read_to_string(deck::export(&s, &dir).unwrap().input).unwrap();
    assert!(
        text.contains("block 4 12.5 -1 0 -0.5 0.5 side out"),
        "{text}"
    );
    let s = scenario(&[
        "belt.shear_spring=false",
        "barrier.thickness=1",
        "barrier.edge=round",
    ]);
    let e = deck::export(&s, &dir).unwrap_err().to_string();
    assert!(e.contains("round edge") && e.contains("polygon"), "{e}");
    let s = scenario(&["belt.shear_spring=false", "barrier.kind=disks"]);
    let text = std::fs::read_to_string(deck::export(&s, &dir).unwrap().input).unwrap();
    assert!(
        text.contains("cylinder z 4.5 -0.5 0.5 -0.5 0.5 side out"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

const BIDISPERSE: &str = r#"{"kind": "bidisperse", "ratio": 1.4, "large_fraction": 0.5}"#;

#[test]
fn the_data_file_gives_each_disk_its_diameter_and_the_density_of_its_mass() {
    let size = format!("disks.size={BIDISPERSE}");
    let s = scenario(&["belt.shear_spring=false", "disks.count=60", &size]);
    let dir = temp_dir("sizes-deck");
    let e = deck::export(&s, &dir).unwrap();
    let data = std::fs::read_to_string(dir.join(deck::DATA)).unwrap();
    let rows: Vec<Vec<f64>> = data
        .lines()
        .skip_while(|l| !l.starts_with("Atoms"))
        .skip(2)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 60);
    let large = rows.iter().filter(|r| r[2] == 1.4).count();
    assert_eq!(large, 30, "half the disks are 1.4 d");
    for r in &rows {
        // LAMMPS's atom_style sphere: mass = density 4/3 pi (d/2)^3; ours (d/d_unit)^2 m.
        let (d, density) = (r[2], r[3]);
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * (0.5 * d).powi(3);
        assert!((mass - d * d).abs() < 1e-12, "d = {d}: mass {mass}");
    }
    let text = std::fs::read_to_string(&e.input).unwrap();
    assert!(!text.contains("set             type 1 mass"));
    // The belt's cap is mu m_i g: each disk's own mass in the atom-style variable.
    assert!(
        text.contains(&format!("({}*mass*1)", s.belt.friction)),
        "no per-disk cap"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// LAMMPS is there, or the test may skip (printing so), unless CI requires it.
fn lammps_or_skip() -> bool {
    if lammps::find_lmp().is_some() {
        return true;
    }
    if std::env::var("BELTSIM_REQUIRE_LAMMPS").as_deref() == Ok("1") {
        panic!("BELTSIM_REQUIRE_LAMMPS=1 but no LAMMPS binary was found (lmp, lmp_serial, lmp_stable, lmp_mpi or BELTSIM_LMP)");
    }
    eprintln!("SKIPPED: no LAMMPS binary found (install lammps, or set BELTSIM_LMP); set BELTSIM_REQUIRE_LAMMPS=1 to make this a failure");
    false
}

/// One seed's batch-means error underestimates the seed-to-seed scatter of Q and P (the batches
/// of one run are correlated through the pile they share): the scatter over seeds was measured at
/// about twice the batch-means error at high v in this project, so each run's error is multiplied
/// by this before the 3-sigma comparison of one seed per engine.
const SCATTER_PER_BATCH_ERROR: f64 = 2.0;

/// The floor of P's tolerance: P's binomial error sqrt(P (1 - P) / n) vanishes as P -> 0 (at
/// v = 6, above v_c), where a few crossings at the belt speed (2 % of the window) are chance.
const P_TOLERANCE_FLOOR: f64 = 0.02;

// The CI-sized `validate --lammps`: 250 disks, one seed, v = 1 and 6, LAMMPS against both
// engines (spring-free belt on all three).
#[test]
fn lammps_discharges_like_both_engines() {
    if !lammps_or_skip() {
        return;
    }
    let disks = 250;
    let work = temp_dir("discharge");
    // The two LAMMPS runs (the slow ones) side by side first, then ours.
    let jobs: Vec<(f64, &str)> = ["lammps", "reference", "rapier"]
        .iter()
        .flat_map(|&e| [6.0, 1.0].map(|v| (v, e)))
        .collect();
    let results: Vec<((f64, &str), beltsim::compute::sensor::FlowMeasurement)> =
        std::thread::scope(|sc| {
            // Two at a time (CI has two cores).
            let mut out = Vec::new();
            for pair in jobs.chunks(2) {
                let handles: Vec<_> = pair
                    .iter()
                    .map(|&(v, e)| {
                        let work = &work;
                        sc.spawn(move || {
                            let s = vl::scenario(disks, v, 1);
                            let m = match e {
                                "lammps" => {
                                    let imp = vl::run_lammps(&s, &work.join(format!("v{v}")), 1)
                                        .unwrap_or_else(|err| panic!("LAMMPS at v = {v}: {err}"));
                                    assert_eq!(
                                        imp.dump.unbracketed, 0,
                                        "crossings the dump missed"
                                    );
                                    imp.record
                                        .measurement
                                        .expect("a discharge has its steady window")
                                }
                                _ => {
                                    let kind = if e == "reference" {
                                        EngineKind::Reference
                                    } else {
                                        EngineKind::Rapier
                                    };
                                    protocol::run(&s.settled_by(kind), kind, Default::default())
                                        .unwrap()
                                        .measurement
                                        .expect("a discharge has its steady window")
                                }
                            };
                            ((v, e), m)
                        })
                    })
                    .collect();
                out.extend(handles.into_iter().map(|h| h.join().unwrap()));
            }
            out
        });
    let get = |v: f64, e: &str| {
        let m = &results.iter().find(|r| r.0 == (v, e)).unwrap().1;
        vl::q_and_p(m)
    };
    for r in &results {
        let ((q, qe), (p, _)) = vl::q_and_p(&r.1);
        eprintln!(
            "N = {disks}, v = {}: {:<9} Q = {q:.3} ± {qe:.3} disks/sqrt(d/g), P = {p:.3}",
            r.0 .0, r.0 .1
        );
    }
    for v in [1.0, 6.0] {
        let ((ql, ql_err), (pl, pl_err)) = get(v, "lammps");
        for e in ["reference", "rapier"] {
            let ((q, q_err), (p, p_err)) = get(v, e);
            let tol_q = 3.0 * SCATTER_PER_BATCH_ERROR * (q_err.powi(2) + ql_err.powi(2)).sqrt();
            assert!(
                (q - ql).abs() <= tol_q,
                "v = {v}: Q {e} {q:.3} ± {q_err:.3}, LAMMPS {ql:.3} ± {ql_err:.3}, allowed {tol_q:.3}"
            );
            let tol_p = (3.0 * SCATTER_PER_BATCH_ERROR * (p_err.powi(2) + pl_err.powi(2)).sqrt())
                .max(P_TOLERANCE_FLOOR);
            assert!(
                (p - pl).abs() <= tol_p,
                "v = {v}: P {e} {p:.3} ± {p_err:.3}, LAMMPS {pl:.3} ± {pl_err:.3}, allowed {tol_p:.3}"
            );
        }
    }
    // The physics on LAMMPS alone: at v = 6, above v_c = 1.3 sqrt(mu g A) = 2.6, no disk reaches
    // the belt speed in the aperture; the flow grows with v.
    let ((q1, _), (p1, _)) = get(1.0, "lammps");
    let ((q6, _), (p6, _)) = get(6.0, "lammps");
    assert!(p6 < 0.02, "P at v = 6 is {p6}");
    assert!(
        p1 > p6 + 0.1,
        "P at v = 1 ({p1}) not above P at v = 6 ({p6})"
    );
    assert!(q6 > q1, "Q at v = 6 ({q6}) not above Q at v = 1 ({q1})");
    let _ = std::fs::remove_dir_all(&work);
}

/// Steps `steps` times from `pack` in LAMMPS (the bench deck) and in our reference engine, and
/// returns, per disk, (our position, LAMMPS's position, our velocity, LAMMPS's velocity).
fn lammps_and_reference_after(
    s: &Scenario,
    pack: &[beltsim::engine::NewDisk],
    steps: u64,
    name: &str,
) -> Vec<([f64; 2], [f64; 2], [f64; 2], [f64; 2])> {
    use std::io::Write;
    let dir = temp_dir(name);
    let e = deck::export_bench(s, &dir, deck::Bench { pack, steps }).unwrap();
    let mut input = std::fs::OpenOptions::new()
        .append(true)
        .open(&e.input)
        .unwrap();
    writeln!(
        input,
        "write_dump      all custom final.txt id x y vx vy modify format float %.17g"
    )
    .unwrap();
    lammps::run_deck(&dir, 1).unwrap();
    let file = std::fs::File::open(dir.join("final.txt")).unwrap();
    let mut theirs = std::collections::HashMap::new();
    beltsim::lammps::import::read_dump(std::io::BufReader::new(file), |_, rows| {
        for r in rows {
            // LAMMPS ids are ours + 1.
            theirs.insert(r.id - 1, ([r.p.x, r.p.y], [r.v.x, r.v.y]));
        }
    })
    .unwrap();
    let mut ours = beltsim::bench::engine_on_pack(EngineKind::Reference, s, pack);
    for _ in 0..steps {
        ours.step().unwrap();
    }
    let b = ours.bodies();
    let _ = std::fs::remove_dir_all(&dir);
    (0..b.len())
        .map(|i| {
            let (x, v) = theirs[&b.id[i]];
            ([b.pos[i].x, b.pos[i].y], x, [b.vel[i].x, b.vel[i].y], v)
        })
        .collect()
}

// The strongest check of the translation: from the same start LAMMPS and our reference engine
// integrate the same trajectory, disk by disk, to rounding. A difference δF in any force (as a
// fraction of m g) moves a disk by δF t^2 / 2 after t = 1000 dt = 0.1 sqrt(d/g), i.e. 5e-3 δF d,
// so a bound of 1e-10 d there catches any difference in the contact, wall or belt law above
// about 2e-8 m g; rounding alone (1e-16 per step, amplified by the collisions' chaos) stays near
// 1e-13 d over that time. The disks start at rest: LAMMPS's `run` setup computes the first forces
// without history update, and gran/hooke/history then drops (rather than caps) a tangential force
// whose damping alone exceeds mu_p |F_n| on a contact with zero shear history, a one-off at setup
// that a settled pack with residual velocities would show (measured: up to 0.23 m g on a few
// contacts, then the trajectories diverge from that kick); at rest there is no tangential damping.
// The same for a bidisperse pack (ratio 1.4, half large): the diameters, masses (through the
// data file's densities), the damping per unit effective mass of unequal pairs and the belt's cap
// mu m_i g must all agree for the bound to hold.
#[test]
fn lammps_and_the_reference_engine_step_the_same_trajectory() {
    if !lammps_or_skip() {
        return;
    }
    let mono = beltsim::bench::scenario(300);
    let mut bidisperse = mono.clone();
    bidisperse.disks.size = serde_json::from_str(BIDISPERSE).unwrap();
    for (name, s) in [("mono", mono), ("bidisperse", bidisperse)] {
        same_trajectory(name, s);
    }
}

fn same_trajectory(name: &str, mut s: Scenario) {
    s.belt.shear_spring = false;
    let mut pack = beltsim::bench::settled_pack(&s).unwrap();
    for d in &mut pack {
        d.vel = beltsim::physics::Vec2::zeros();
        d.omega = 0.0;
    }
    let steps = 1000;
    let rows = lammps_and_reference_after(&s, &pack, steps, &format!("trajectory-{name}"));
    assert_eq!(rows.len(), pack.len(), "LAMMPS lost disks");
    let dx = rows
        .iter()
        .map(|(a, b, _, _)| (a[0] - b[0]).hypot(a[1] - b[1]))
        .fold(0.0, f64::max);
    let dv = rows
        .iter()
        .map(|(_, _, a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
        .fold(0.0, f64::max);
    // The disks did move (the belt drags them): the comparison is not of two frozen packs.
    let moved = rows
        .iter()
        .map(|(_, _, v, _)| v[0].hypot(v[1]))
        .fold(0.0, f64::max);
    eprintln!(
        "{name}: after {steps} steps: max |x_ours - x_lammps| = {dx:e} d, max |v_ours - v_lammps| = {dv:e} sqrt(d g), fastest disk {moved} sqrt(d g)"
    );
    assert!(moved > 1e-3, "{name}: no disk moved: {moved} sqrt(d g)");
    assert!(
        dx < 1e-10,
        "{name}: trajectories differ by {dx} d after {steps} steps"
    );
    assert!(
        dv < 1e-8,
        "{name}: velocities differ by {dv} sqrt(d g) after {steps} steps"
    );
}

// The unequal pair (masses m and 2m, `effective` damping) at the equal-disk tests' time steps:
// its discrete restitution lies 1.1 % (dt = 1e-5) and 12 % (dt = 1e-4) below the analytic value
// (validation::cases::head_on_unequal says why), so there it is held to what an established code
// gives for the same contact. Both integrate the same discrete scheme, so they may differ by
// rounding only: 1e-6 relative, where moving the onset by a step would change e by
// gamma_n dt / m_eff = 0.6 % to 6 %. The onsets are half a step and 0.3 of a step past a step
// boundary, where rounding cannot move them across one.
#[test]
fn lammps_and_both_engines_give_the_same_unequal_head_on_restitution() {
    if !lammps_or_skip() {
        return;
    }
    use beltsim::validate::{analytic, cases};
    let law = protocol::engine_params(&Scenario::default(), 0.0).contact;
    for (dt, _, _) in cases::HEAD_ON_STEPS {
        for phase in [0.5, 0.3] {
            // Closing speed 2 sqrt(d g): the gap closes 2 dt per step.
            let gap = 0.04 + 2.0 * phase * dt;
            let dir = temp_dir(&format!("head-on-{dt:e}-{phase}"));
            let lmp = vl::head_on_disks(&law, cases::UNEQUAL_RADII, gap, dt, &dir).unwrap();
            for kind in beltsim::validate::engines::ENGINES {
                let mut p = analytic::beltless_params(dt);
                p.contact = law;
                let ours =
                    analytic::head_on_disks_from(kind, p, cases::UNEQUAL_RADII, gap).restitution;
                eprintln!(
                    "dt {dt:e}, onset phase {phase}: LAMMPS e = {lmp}, {} e = {ours}",
                    kind.name()
                );
                assert!(
                    (ours / lmp - 1.0).abs() < 1e-6,
                    "dt {dt:e}, onset phase {phase}: {} e = {ours}, LAMMPS e = {lmp}",
                    kind.name()
                );
            }
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}
