//! The coarse-grained fields against facts that hold whatever the code: a close-packed lattice's
//! area fraction, a rigid translation's velocity, the kernel's normalisation, mass conservation
//! through the outlet, and the momentum balance of a static pack on a sliding belt.

use crate::common;
use beltsim::compute::fields::kernel::{Kernel, KernelKind};
use beltsim::compute::fields::probes::{Grid, Line, Probes};
use beltsim::compute::fields::sums::{BeltFrame, Sums, CYY};
use beltsim::compute::fields::{table, FieldSampler, FieldSettings, Fields};
use beltsim::engine::{self, EngineKind};
use beltsim::geometry::Rect;
use beltsim::physics::Vec2;
use beltsim::protocol;
use beltsim::scenario::Scenario;

const BELT: BeltFrame = BeltFrame {
    direction: Vec2::new(0.0, -1.0),
    speed: 1.0,
    tolerance: 0.01,
};

/// A triangular lattice of touching disks (spacing d) filling [0, 30] x [0, 30].
fn lattice() -> Vec<Vec2> {
    lattice_of(1.0)
}

/// The same for touching disks of diameter `d` [d] (spacing d).
fn lattice_of(d: f64) -> Vec<Vec2> {
    let dy = d * 3f64.sqrt() / 2.0;
    let mut p = Vec::new();
    for j in 0..=(30.0 / dy) as usize {
        for i in 0..=(30.0 / d) as usize {
            let x = d * (i as f64 + if j % 2 == 1 { 0.5 } else { 0.0 });
            p.push(Vec2::new(x, j as f64 * dy));
        }
    }
    p
}

fn fields_of(pos: &[Vec2], vel: &[Vec2], k: &Kernel) -> (Grid, Vec<table::Node>) {
    fields_of_masses(pos, vel, &vec![1.0; pos.len()], k)
}

fn fields_of_masses(
    pos: &[Vec2],
    vel: &[Vec2],
    mass: &[f64],
    k: &Kernel,
) -> (Grid, Vec<table::Node>) {
    let r = Rect {
        min: Vec2::new(-3.0, -3.0),
        max: Vec2::new(33.0, 33.0),
    };
    let grid = Grid::covering(r, 0.25);
    let mut s = Sums::new(grid.len());
    s.add_disks(&grid, k, pos, vel, mass, &BELT);
    s.samples = 1;
    let nodes = table::nodes(&grid, &s);
    (grid, nodes)
}

/// Nodes at least a kernel range inside the lattice.
fn bulk(n: &table::Node, k: &Kernel) -> bool {
    let m = k.cutoff + 0.5;
    n.x > m && n.x < 30.0 - m && n.y > m && n.y < 25.0 - m
}

/// At the default width (d/2) the kernel still resolves the lattice: the field swings by about
/// 2 % from site to gap (six reciprocal-lattice waves of amplitude exp(-G^2 w^2 / 2), G =
/// 4 pi / (sqrt 3 d), and the sites crossing the cut-off), so the bulk mean is what equals
/// pi / (2 sqrt 3); from w = 0.75 d the waves are below 1e-6 and every bulk node does.
#[test]
fn a_close_packed_lattice_has_phi_pi_over_2_sqrt3_in_the_bulk() {
    let pos = lattice();
    let vel = vec![Vec2::zeros(); pos.len()];
    let exact = std::f64::consts::PI / (2.0 * 3f64.sqrt());
    for kind in [KernelKind::Gaussian, KernelKind::Lucy] {
        for (w, pointwise) in [(0.5, false), (0.75, true)] {
            let k = Kernel::new(kind, w);
            let (_, nodes) = fields_of(&pos, &vel, &k);
            let inside: Vec<_> = nodes.iter().filter(|n| bulk(n, &k)).collect();
            assert!(inside.len() > 1000);
            let mean = inside.iter().map(|n| n.phi).sum::<f64>() / inside.len() as f64;
            assert!(
                (mean / exact - 1.0).abs() < 0.01,
                "{kind:?}, w = {w}: mean phi {mean}"
            );
            if pointwise {
                let worst = inside
                    .iter()
                    .map(|n| (n.phi / exact - 1.0).abs())
                    .fold(0.0, f64::max);
                assert!(worst < 0.01, "{kind:?}, w = {w}: phi off by {worst:.4}");
            }
        }
    }
}

// The area fraction comes from each disk's own area (its mass, one material density): a close
// packing of disks of diameter 1.4 d is as dense as one of d, though it holds half the number.
// w = 0.75 (1.4 d): the lattice waves scale with the spacing, so the pointwise bound of the test
// above holds at that width.
#[test]
fn a_close_packed_lattice_of_large_disks_has_the_same_phi() {
    let d = 1.4;
    let pos = lattice_of(d);
    let vel = vec![Vec2::zeros(); pos.len()];
    let mass = vec![beltsim::physics::units::mass_of(d); pos.len()];
    let exact = std::f64::consts::PI / (2.0 * 3f64.sqrt());
    let k = Kernel::new(KernelKind::Gaussian, 0.75 * d);
    let (_, nodes) = fields_of_masses(&pos, &vel, &mass, &k);
    let inside: Vec<_> = nodes.iter().filter(|n| bulk(n, &k)).collect();
    assert!(inside.len() > 1000);
    for n in inside {
        assert!(
            (n.phi / exact - 1.0).abs() < 0.01,
            "phi {} at ({}, {})",
            n.phi,
            n.x,
            n.y
        );
        // The number density is the lattice's, 2 / (sqrt 3 d^2).
        let n_exact = 2.0 / (3f64.sqrt() * d * d);
        assert!(
            (n.n / n_exact - 1.0).abs() < 0.01,
            "n {} at ({}, {})",
            n.n,
            n.x,
            n.y
        );
    }
}

// Two interleaved lattices, small disks (m) moving at u_s and large ones (1.96 m) at u_l: the
// velocity field is the mass-weighted mean, MercuryCG's momentum over mass density.
#[test]
fn the_velocity_of_a_mixture_is_its_mass_weighted_mean() {
    let (m_s, m_l) = (1.0, beltsim::physics::units::mass_of(1.4));
    let (u_s, u_l) = (Vec2::new(0.0, -1.0), Vec2::new(0.5, -2.0));
    let small = lattice_of(2.0);
    let large: Vec<Vec2> = small.iter().map(|p| p + Vec2::new(1.0, 0.0)).collect();
    let pos: Vec<Vec2> = small.iter().chain(&large).copied().collect();
    let vel: Vec<Vec2> = small
        .iter()
        .map(|_| u_s)
        .chain(large.iter().map(|_| u_l))
        .collect();
    let mass: Vec<f64> = small
        .iter()
        .map(|_| m_s)
        .chain(large.iter().map(|_| m_l))
        .collect();
    let k = Kernel::new(KernelKind::Gaussian, 1.5);
    let (_, nodes) = fields_of_masses(&pos, &vel, &mass, &k);
    let expected = (u_s * m_s + u_l * m_l) / (m_s + m_l);
    let mut seen = 0;
    for n in nodes.iter().filter(|n| bulk(n, &k)) {
        let v = n.v.expect("mass in the bulk");
        assert!(
            (v - expected).norm() < 0.01 * expected.norm(),
            "v {v:?} at ({}, {})",
            n.x,
            n.y
        );
        seen += 1;
    }
    assert!(seen > 1000);
}

#[test]
fn a_rigid_translation_gives_its_velocity_wherever_there_is_mass() {
    let pos = lattice();
    let u = Vec2::new(0.3, -1.7);
    let vel = vec![u; pos.len()];
    let (_, nodes) = fields_of(&pos, &vel, &Kernel::new(KernelKind::Gaussian, 0.5));
    let mut seen = 0;
    for n in &nodes {
        if let Some(v) = n.v {
            assert!(
                (v - u).norm() < 1e-9 * u.norm(),
                "at ({}, {}): {v:?}",
                n.x,
                n.y
            );
            assert!(
                n.temperature.unwrap().abs() < 1e-9,
                "no fluctuation, no temperature"
            );
            seen += 1;
        }
    }
    assert!(seen > 10_000);
}

#[test]
fn the_density_integrates_to_the_number_of_disks() {
    // Disks anywhere at least a kernel range inside the grid (they may overlap: the density
    // integral does not care), in a pseudo-random pattern.
    let mut pos = Vec::new();
    let mut s = 0.5f64;
    for _ in 0..700 {
        s = (s * 9301.0 + 0.4929).fract();
        let x = 2.0 + 26.0 * s;
        s = (s * 4973.0 + 0.2113).fract();
        pos.push(Vec2::new(x, 2.0 + 26.0 * s));
    }
    let vel = vec![Vec2::zeros(); pos.len()];
    for kind in [KernelKind::Gaussian, KernelKind::Lucy] {
        let (grid, nodes) = fields_of(&pos, &vel, &Kernel::new(kind, 0.5));
        let total: f64 = nodes.iter().map(|n| n.n).sum::<f64>() * grid.spacing * grid.spacing;
        let err = total / pos.len() as f64 - 1.0;
        assert!(
            err.abs() < 0.005,
            "{kind:?}: integral {total} for {} disks",
            pos.len()
        );
    }
}

fn small(sets: &[&str]) -> Scenario {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_json_str("{}", "test", &sets).unwrap()
}

/// The flux through the counting line, integrated across it and over the window, is the
/// number of centres that crossed it: the kernel field obeys the continuity equation exactly.
#[test]
fn the_flux_across_the_outlet_is_the_sensors_flow_rate() {
    let s = small(&[
        "disks.count=300",
        "belt.velocity=2",
        "run.mode=continuous",
        "run.max_exits=null",
        "run.max_time=80",
    ]);
    let g = s.geometry();
    let settings = FieldSettings {
        every: 100,
        ..FieldSettings::default()
    };
    let mut sampler = FieldSampler::new(settings, &s, &g);
    let r = crate::common::run_observed(&s, EngineKind::Reference, &mut |m, e| {
        sampler.observe(m, e);
        Ok(())
    })
    .unwrap();
    let f = Fields::from_sampler(sampler, &g, 10, r.discharge_time).unwrap();
    let q_fields = f.profiles[0].flow_rate.value;
    let q = r.measurement.as_ref().unwrap().flow_rate;
    assert!(r.measurement.as_ref().unwrap().window_crossings > 400);
    eprintln!("flux across the outlet {q_fields:.4}, sensor {q:.4} disks/sqrt(d/g)");
    assert!(
        (q_fields / q - 1.0).abs() < 0.02,
        "fields {q_fields:.4} vs sensor {q:.4} disks/sqrt(d/g)"
    );
}

/// Aperture closed, belt sliding under a settled pack: the belt pushes each disk with mu m g
/// along -y, so the walls hold N mu m g; the contact stress integrated along a line between the
/// barrier and the first row of disks carries the barrier's share of it.
#[test]
fn the_contact_stress_across_the_barrier_carries_the_barriers_force() {
    let s = small(&["disks.count=150", "frame.width=12"]);
    let g = s.geometry();
    let pack = crate::common::settle(&s).unwrap();
    let params = protocol::engine_params(&s, s.settle.velocity);
    let mut e = engine::build(EngineKind::Reference, params, &g.closed, &pack.new_disks());
    // A narrow kernel, so the line at y = d/4 sees only the wall contacts' branches.
    let k = Kernel::new(KernelKind::Gaussian, 0.1);
    let half = 0.5 * s.frame.width;
    let line = Line::across(
        Vec2::new(-half, 0.25),
        Vec2::new(half, 0.25),
        0.02,
        k.cutoff,
    );
    let mut sums = Sums::new(line.len());
    let (mut walls_y, mut barrier_y, mut samples) = (0.0, 0.0, 0);
    for step in 1..=20_000u64 {
        let sampled = step > 10_000 && step % 1000 == 0;
        e.record_contacts(sampled);
        e.step().unwrap();
        if sampled {
            let c = e.recorded_contacts();
            sums.add_contacts(&line, &k, c);
            samples += 1;
            for w in c.iter().filter(|c| c.with_wall) {
                walls_y += w.force.y;
                if (w.pos - w.branch).y.abs() < 1e-9 {
                    barrier_y += w.force.y;
                }
            }
        }
    }
    sums.samples = samples;
    let n = s.disks.count as f64;
    let (walls_y, barrier_y) = (walls_y / samples as f64, barrier_y / samples as f64);
    let belt = n * s.belt.friction;
    assert!(
        (walls_y / belt - 1.0).abs() < 0.02,
        "walls hold {walls_y}, belt pushes {belt} m g"
    );
    let across: f64 = (0..line.len()).map(|q| sums.mean(q)[CYY]).sum::<f64>() * line.spacing;
    eprintln!("walls {walls_y:.3}, belt {belt:.3}, barrier {barrier_y:.3}, stress {across:.3} m g");
    assert!(
        (across / barrier_y - 1.0).abs() < 0.02,
        "stress across the line {across:.3} vs barrier {barrier_y:.3} m g"
    );
}

fn run_cli(args: &[&str]) -> std::process::Output {
    crate::common::bin()
        .args(["run", "--engine", "reference", "--set", "disks.count=100"])
        .args(["--set", "measure.min_pile=20"])
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn bad_fields_options_are_refused_by_name() {
    let dir = std::env::temp_dir().join(format!("beltsim-fields-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let d = dir.join("f").display().to_string();
    let under_file = file.join("sub").display().to_string();
    for (args, key) in [
        (
            vec!["--fields", &d, "--fields-spacing", "0"],
            "--fields-spacing",
        ),
        (vec!["--fields", &d, "--fields-width=-1"], "--fields-width"),
        (
            vec!["--fields", &d, "--fields-width", "1e6"],
            "--fields-width",
        ),
        (
            vec!["--fields", &d, "--fields-window", "5000:6000"],
            "--fields-window",
        ),
        (
            vec!["--fields", &d, "--fields-window", "abc"],
            "--fields-window",
        ),
        (vec!["--fields", &under_file], "--fields"),
    ] {
        let out = run_cli(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} accepted");
        assert!(err.contains(key), "{args:?}: {err}");
        assert!(!dir.join("f").join("fields.json").exists());
    }
}

/// The rapier engine, two outlets: one profile per outlet, and the fluxes across both lines add
/// up to the sensor's Q as on the reference engine (the same continuity argument, per line).
#[test]
fn run_fields_covers_two_outlets_on_the_rapier_engine() {
    let dir = std::env::temp_dir().join(format!("beltsim-fields-two-{}", std::process::id()));
    let out = crate::common::bin()
        .args([
            "run",
            "--engine",
            "rapier",
            "configs/geometries/double.json",
        ])
        .args([
            "--set",
            "disks.count=300",
            "--set",
            "belt.velocity=2",
            "--set",
            "measure.min_pile=100",
        ])
        .args([
            "--set",
            "run.mode=continuous",
            "--set",
            "run.max_crossings=null",
        ])
        .args([
            "--set",
            "run.max_time=60",
            "--fields-every",
            "100",
            "--fields",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("fields.json")).unwrap();
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    let outlets = j["outlets"].as_array().unwrap();
    assert_eq!(outlets.len(), 2);
    let sum = |k: &str| -> f64 {
        outlets
            .iter()
            .map(|o| o[k]["value"].as_f64().or(o[k].as_f64()).unwrap())
            .sum()
    };
    let (fields, sensor) = (sum("flow_rate_fields"), sum("flow_rate_sensor"));
    eprintln!("two outlets: fields {fields:.4}, sensor {sensor:.4} disks/sqrt(d/g)");
    assert!(
        (fields / sensor - 1.0).abs() < 0.02,
        "fields {fields} vs sensor {sensor}"
    );
    assert!(dir.join("profiles.csv").exists() && dir.join("fields.csv").exists());
}

/// A sweep point takes the same observer as `run`: `sweep --fields DIR` writes each point's
/// fields into DIR/point-INDEX/, the very fields `run --fields` writes for that point's scenario.
#[test]
fn a_sweep_point_records_the_fields_its_run_would() {
    let dir = common::scratch("sweep-fields");
    let file = dir.join("one.json");
    std::fs::write(
        &file,
        r#"{ "name": "fields_one", "engine": "reference",
  "set": { "disks.count": 200, "run.max_crossings": 60, "measure.transient_crossings": 5, "measure.min_pile": 20, "measure.batches": 4 },
  "grid": { "belt.velocity": [2] } }"#,
    )
    .unwrap();
    let (fields, out) = (dir.join("fields"), dir.join("sweep"));
    let opts = ["--fields-every", "200", "--fields-spacing", "0.5"];
    let mut args = vec!["sweep", file.to_str().unwrap(), "--jobs", "1"];
    args.extend([
        "--out",
        out.to_str().unwrap(),
        "--fields",
        fields.to_str().unwrap(),
    ]);
    args.extend(opts);
    let (ok, _, err) = common::run_bin(&args);
    assert!(ok, "{err}");
    let packs = dir.join("packs");
    let alone = dir.join("run");
    let mut run = vec![
        "run",
        "--engine",
        "reference",
        "--packs",
        packs.to_str().unwrap(),
    ];
    for s in [
        "disks.count=200",
        "run.max_crossings=60",
        "measure.transient_crossings=5",
        "measure.min_pile=20",
        "measure.batches=4",
        "belt.velocity=2",
    ] {
        run.extend(["--set", s]);
    }
    run.extend(["--fields", alone.to_str().unwrap()]);
    run.extend(opts);
    let (ok, _, err) = common::run_bin(&run);
    assert!(ok, "{err}");
    for f in ["fields.csv", "profiles.csv"] {
        let a = std::fs::read(fields.join("point-0").join(f)).expect("the point's fields");
        let b = std::fs::read(alone.join(f)).unwrap();
        assert!(
            a == b,
            "{f}: the sweep point's fields differ from its run's"
        );
    }
}
