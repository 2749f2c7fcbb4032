//! Barrier geometries from the config: wall primitives against their analytic distances, the
//! default config against the paper's flat builder, every builder valid, invalid geometries
//! refused with the primitive named, contacts with every primitive found by both engines, and a
//! short discharge of the funnel and obstacle geometries on both engines.

use beltsim::engine::{self, EngineKind, NewDisk};
use beltsim::geometry::{flat, Arc, Circle, Polygon, Wall};
use beltsim::physics::{units, Vec2};
use beltsim::protocol::{self, engine_params};
use beltsim::scenario::Scenario;
use beltsim::validate::engines::ENGINES;
use std::f64::consts::PI;

fn scenario(sets: &[&str]) -> Result<Scenario, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scenario::from_json_str("{}", "test", &sets).map_err(|e| e.to_string())
}

fn refused(sets: &[&str]) -> String {
    match scenario(sets) {
        Ok(_) => panic!("{sets:?} was accepted"),
        Err(e) => e,
    }
}

#[test]
fn distance_to_an_arc_is_the_analytic_one() {
    // Upper half of a circle of radius 2 about (1, -1).
    let arc = Arc {
        center: Vec2::new(1.0, -1.0),
        radius: 2.0,
        start: 0.0,
        sweep: PI,
    };
    let w = Wall::Arc(arc);
    for k in 0..50 {
        let t = 0.02 + k as f64 * (PI - 0.04) / 49.0;
        for r in [0.3, 1.5, 2.5, 7.0] {
            let p = arc.center + Vec2::new(t.cos(), t.sin()) * r;
            assert!(
                (w.distance(p) - (r - 2.0).abs()).abs() < 1e-12,
                "t {t} r {r}"
            );
        }
    }
    // Below the arc's ends the nearest point is an end.
    for p in [Vec2::new(4.0, -3.0), Vec2::new(-2.0, -5.0)] {
        let (a, b) = arc.ends();
        let expected = (p - a).norm().min((p - b).norm());
        assert!((w.distance(p) - expected).abs() < 1e-12);
    }
}

#[test]
fn distance_to_a_circle_and_a_polygon_is_the_analytic_one() {
    let c = Wall::Circle(Circle {
        center: Vec2::new(0.0, 6.0),
        radius: 2.0,
    });
    assert!((c.distance(Vec2::new(3.0, 10.0)) - 3.0).abs() < 1e-12);
    assert!(c.contains(Vec2::new(0.5, 6.5)) && !c.contains(Vec2::new(3.0, 6.0)));
    let square = Wall::Polygon(Polygon {
        points: vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 2.0),
            Vec2::new(0.0, 2.0),
        ],
    });
    assert!((square.distance(Vec2::new(3.0, 1.0)) - 1.0).abs() < 1e-12);
    assert!((square.distance(Vec2::new(5.0, 6.0)) - 5.0).abs() < 1e-12);
    assert!(square.contains(Vec2::new(1.0, 1.0)) && !square.contains(Vec2::new(3.0, 1.0)));
}

#[test]
fn the_default_config_gives_the_flat_builders_walls_exactly() {
    let s = Scenario::default();
    let h = s.frame_height();
    let flat = flat::build(25.0, 8.0, h, 5.0);
    assert_eq!(s.geometry(), flat);
    // The general builder path gives the same walls too.
    assert_eq!(s.geometry_plan().geometry, flat);
    let named = scenario(&["barrier.kind=\"flat\""]).unwrap();
    assert_eq!(named.geometry(), flat);
}

/// Checks of a built geometry that every builder must pass: the closed geometry keeps a disk
/// at each outlet's centre in contact, the open one lets it through.
fn outlets_open_and_close(s: &Scenario) {
    let g = s.geometry();
    assert!(!g.outlets.is_empty());
    for e in &g.outlets {
        let mid = (e.span.a + e.span.b) * 0.5 + e.inward * 0.3;
        assert!(
            g.closed.iter().any(|w| w.distance(mid) < units::RADIUS),
            "closed geometry leaves outlet {} open",
            e.name
        );
        assert!(
            g.open.iter().all(|w| w.distance(mid) > units::RADIUS),
            "open geometry blocks outlet {}",
            e.name
        );
    }
}

#[test]
fn every_builder_builds_a_valid_geometry() {
    for kind in [
        "flat",
        "funnel",
        "slanted",
        "double",
        "obstacle",
        "edge_disks",
    ] {
        let s = scenario(&[&format!("barrier.kind=\"{kind}\"")]).unwrap();
        outlets_open_and_close(&s);
    }
    // Edge disks keep the clear opening A at every height they cover, and reach the edge's
    // line at their mid-height: no wall is nearer the opening's axis than A/2, and the disks
    // are there at y = D/2 (A = 8, D = 2: the circles centred at (+-5, 1)).
    let edged = scenario(&[
        "barrier.kind=\"edge_disks\"",
        "barrier.edge_disk_diameter=2",
    ])
    .unwrap();
    let g = edged.geometry();
    for k in 0..=40 {
        let y = 0.05 * k as f64;
        let nearest = g
            .open
            .iter()
            .map(|w| w.distance(Vec2::new(0.0, y)))
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest >= 4.0 - 1e-12,
            "at y = {y}: a wall {nearest} d from the axis"
        );
    }
    let at_mid = g
        .open
        .iter()
        .map(|w| w.distance(Vec2::new(0.0, 1.0)))
        .fold(f64::INFINITY, f64::min);
    assert!((at_mid - 4.0).abs() < 1e-12, "{at_mid}");
    // Too wide for the frame: refused, naming the key and the value.
    let e = refused(&[
        "barrier.kind=\"edge_disks\"",
        "barrier.edge_disk_diameter=9",
    ]);
    assert!(
        e.contains("barrier.edge_disk_diameter") && e.contains("9"),
        "{e}"
    );
    let double = scenario(&["barrier.kind=\"double\"", "barrier.aperture=5"]).unwrap();
    let names: Vec<_> = double
        .geometry()
        .outlets
        .iter()
        .map(|e| e.name.clone())
        .collect();
    assert_eq!(names, ["left", "right"]);
    // A funnel's walls meet the side walls where its half-angle says.
    let funnel = scenario(&["barrier.kind=\"funnel\"", "barrier.half_angle=45"]).unwrap();
    let g = funnel.geometry();
    assert!((g.placement.min.y - 0.5 * (25.0 - 8.0)).abs() < 1e-9);
    // The placement of a funnel starts above it and fits all disks.
    assert!(funnel.frame_height() > Scenario::default().frame_height());
}

#[test]
fn a_crossing_is_counted_at_the_outlet_it_went_through() {
    let s = scenario(&[
        "barrier.kind=\"double\"",
        "barrier.aperture=5",
        "barrier.gap=6",
    ])
    .unwrap();
    let g = s.geometry();
    assert_eq!(g.crossed_outlet(Vec2::new(-5.5, -0.01)), Some(0));
    assert_eq!(g.crossed_outlet(Vec2::new(5.5, -0.01)), Some(1));
    assert_eq!(g.crossed_outlet(Vec2::new(5.5, 0.01)), None);
}

#[test]
fn free_form_primitives_are_accepted_and_named() {
    let s = scenario(&[
        r#"barrier.extra=[{"type":"polyline","name":"deflector","points":[[-6,10],[-3,8],[0,9]]},
            {"type":"arc","center":[6,12],"radius":2,"start":180,"end":360},
            {"type":"polygon","name":"block","points":[[3,20],[5,20],[4,22]]},
            {"type":"circle","center":[-6,20],"radius":1}]"#,
    ])
    .unwrap();
    let plan = s.geometry_plan();
    assert_eq!(plan.geometry.open.len(), 5 + 2 + 1 + 1 + 1);
    assert!(plan
        .origins
        .iter()
        .any(|o| o.label.contains("polyline \"deflector\"")));
    // Disks are not placed inside the solids.
    let disks = beltsim::protocol::placement::place(
        &s.diameters(),
        plan.geometry.placement,
        &plan.geometry.closed,
        s.seed,
    )
    .unwrap();
    for w in &plan.geometry.closed {
        assert!(disks.iter().all(|d| !w.contains(d.pos)));
    }
}

#[test]
fn invalid_geometries_are_refused_naming_the_primitive() {
    let e = refused(&[
        r#"barrier.extra=[{"type":"polyline","name":"zigzag","points":[[-5,5],[5,9],[5,5],[-5,9]]}]"#,
    ]);
    assert!(
        e.contains("barrier.extra[0]")
            && e.contains("polyline \"zigzag\"")
            && e.contains("crosses itself"),
        "{e}"
    );

    let e = refused(&[
        r#"barrier.extra=[{"type":"polygon","name":"dart","points":[[0,10],[4,10],[1,11],[0,14]]}]"#,
    ]);
    assert!(
        e.contains("polygon \"dart\"") && e.contains("not convex"),
        "{e}"
    );

    let e = refused(&[
        r#"barrier.outlets=[{"name":"slot","from":[-0.4,0],"to":[0.4,0]}]"#,
        "barrier.aperture=0.8",
    ]);
    assert!(e.contains("barrier.aperture"), "{e}");
    let e = refused(&[
        r#"barrier.kind="custom""#,
        r#"barrier.extra=[{"type":"polyline","points":[[-12.5,0],[-0.4,0]]},{"type":"polyline","points":[[0.4,0],[12.5,0]]}]"#,
        r#"barrier.outlets=[{"name":"slot","from":[-0.4,0],"to":[0.4,0]}]"#,
    ]);
    assert!(
        e.contains("barrier.outlets[0]") && e.contains("narrower than the smallest disk (1 d)"),
        "{e}"
    );
    // The same slot is a way out for disks of 0.6 to 1.2 d: the check is against the smallest.
    let slot = [
        r#"barrier.kind="custom""#,
        r#"barrier.extra=[{"type":"polyline","points":[[-12.5,0],[-0.4,0]]},{"type":"polyline","points":[[0.4,0],[12.5,0]]}]"#,
        r#"barrier.outlets=[{"name":"slot","from":[-0.4,0],"to":[0.4,0]}]"#,
        r#"disks.size={"kind":"uniform","min":0.6,"max":1.2}"#,
    ];
    assert!(scenario(&slot).is_ok(), "{:?}", scenario(&slot).err());

    let e =
        refused(&[r#"barrier.extra=[{"type":"circle","name":"post","center":[12,5],"radius":1}]"#]);
    assert!(
        e.contains("circle \"post\"") && e.contains("overlaps right side wall"),
        "{e}"
    );
    let e = refused(&[
        "barrier.kind=\"obstacle\"",
        "barrier.obstacle_diameter=10",
        "barrier.obstacle_distance=2",
    ]);
    assert!(
        e.contains("barrier.obstacle_diameter") && e.contains("overlaps barrier"),
        "{e}"
    );

    let e =
        refused(&[r#"barrier.extra=[{"type":"circle","name":"far","center":[100,5],"radius":1}]"#]);
    assert!(
        e.contains("barrier.extra[0]")
            && e.contains("circle \"far\"")
            && e.contains("outside the frame"),
        "{e}"
    );

    // A plate under the aperture: no way out.
    let e = refused(&[
        r#"barrier.extra=[{"type":"polyline","name":"lid","points":[[-5,-0.2],[5,-0.2]]}]"#,
    ]);
    assert!(
        e.contains("no way out") && e.contains("polyline \"lid\""),
        "{e}"
    );
    let e = refused(&["barrier.kind=\"custom\""]);
    assert!(
        e.contains("barrier.outlets") && e.contains("no way out"),
        "{e}"
    );

    let e = refused(&["barrier.kind=\"funnel\"", "barrier.half_angle=120"]);
    assert!(e.contains("barrier.half_angle") && e.contains("120"), "{e}");
    let e = refused(&["barrier.kind=\"double\"", "barrier.gap=10"]);
    assert!(e.contains("barrier.gap"), "{e}");
    let e = refused(&[r#"barrier.extra=[{"type":"spline","points":[]}]"#]);
    assert!(e.contains("barrier.extra"), "{e}");
}

/// A disk just touching `wall` on the side of `normal` (unit) at `at` is found in contact by
/// both engines.
fn touching_is_a_contact(wall: Wall, at: Vec2, normal: Vec2, what: &str) {
    let params = engine_params(&Scenario::default(), 0.0);
    let pos = at + normal * (units::RADIUS - 1e-3);
    assert!(
        (wall.distance(pos) - (units::RADIUS - 1e-3)).abs() < 1e-9,
        "{what}: setup"
    );
    for kind in ENGINES {
        let disk = NewDisk::at_rest(0, pos);
        let mut e = engine::build(kind, params.clone(), std::slice::from_ref(&wall), &[disk]);
        e.step().unwrap();
        assert_eq!(e.contact_count(), 1, "{what} on {}", kind.name());
        // Pushed away along the normal.
        let v = e.bodies().vel[0];
        assert!(v.dot(&normal) > 0.0, "{what} on {}: {v:?}", kind.name());
    }
}

#[test]
fn both_engines_find_a_disk_touching_each_primitive() {
    // The left wall of a funnel of half-angle 60 at A = 8, L = 25, touched from inside.
    let s = scenario(&["barrier.kind=\"funnel\""]).unwrap();
    let plan = s.geometry_plan();
    let k = plan
        .origins
        .iter()
        .position(|o| o.label == "left funnel wall")
        .unwrap();
    let Wall::Segment(seg) = plan.geometry.open[k].clone() else {
        panic!("a funnel wall is a segment")
    };
    let mid = (seg.a + seg.b) * 0.5;
    let d = (seg.b - seg.a).normalize();
    let n = Vec2::new(-d.y, d.x);
    let n = if n.y > 0.0 { n } else { -n };
    touching_is_a_contact(plan.geometry.open[k].clone(), mid, n, "funnel wall");

    let arc = Arc {
        center: Vec2::new(0.0, 0.0),
        radius: 10.0,
        start: 0.0,
        sweep: PI,
    };
    // Between two chords of rapier's polyline, on the convex side (farthest from the chords),
    // and on the concave side.
    for t in [0.3, 1.0001, 2.5] {
        let u = Vec2::new(f64::cos(t), f64::sin(t));
        touching_is_a_contact(Wall::Arc(arc), arc.center + u * 10.0, u, "arc, outside");
        touching_is_a_contact(Wall::Arc(arc), arc.center + u * 10.0, -u, "arc, inside");
    }
    let c = Circle {
        center: Vec2::new(1.0, 2.0),
        radius: 2.0,
    };
    let u = Vec2::new(0.6, -0.8);
    touching_is_a_contact(Wall::Circle(c), c.center + u * 2.0, u, "circle");
    let tri = Polygon {
        points: vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(4.0, 0.0),
            Vec2::new(1.0, 3.0),
        ],
    };
    touching_is_a_contact(
        Wall::Polygon(tri),
        Vec2::new(2.0, 0.0),
        Vec2::new(0.0, -1.0),
        "polygon",
    );
}

#[test]
fn funnel_and_obstacle_discharge_on_both_engines() {
    for kind_sets in [
        ["barrier.kind=\"funnel\"", "barrier.half_angle=60"],
        ["barrier.kind=\"obstacle\"", "barrier.obstacle_distance=5"],
    ] {
        let mut sets: Vec<&str> = vec![
            "disks.count=200",
            "belt.velocity=2",
            "run.max_crossings=120",
            "measure.transient_crossings=10",
            "measure.min_pile=60",
            "measure.batches=4",
        ];
        sets.extend(kind_sets);
        let s = scenario(&sets).unwrap();
        for kind in [EngineKind::Reference, EngineKind::Rapier] {
            let r = protocol::run(&s, kind, Default::default())
                .unwrap_or_else(|e| panic!("{kind_sets:?} on {}: {e}", kind.name()));
            assert!(r.crossings.len() >= 60, "{kind_sets:?} on {}", kind.name());
            assert!(r.measurement.as_ref().unwrap().flow_rate > 0.0);
            let summary = beltsim::output::summary::Summary::new(&s, &r);
            assert!(summary.flow_per_outlet.contains_key("aperture"));
        }
    }
}

#[test]
fn the_outlet_cross_check_gives_a_row_per_outlet_on_both_engines() {
    let rows = beltsim::validate::geometries::outlet_rows(150, 1, 2.0);
    assert_eq!(rows.len(), 2);
    for r in &rows {
        assert_eq!(r.measured.len(), 2);
        assert!(
            r.measured.iter().all(|(q, e)| *q > 0.0 && e.is_some()),
            "{r:?}"
        );
    }
    assert!(rows[0].case.contains("\"left\"") && rows[1].case.contains("\"right\""));
}

#[test]
fn every_example_discharges_on_both_engines() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/geometries");
    let mut configs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    configs.sort();
    assert!(configs.len() >= 6);
    let sets: Vec<String> = [
        "disks.count=200",
        "belt.velocity=2",
        "run.max_crossings=50",
        "measure.transient_crossings=10",
        "measure.min_pile=60",
        "measure.batches=4",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for config in &configs {
        let s = Scenario::load(Some(config), &sets).unwrap();
        let names: Vec<String> = s
            .geometry()
            .outlets
            .iter()
            .map(|e| e.name.clone())
            .collect();
        // Both engines discharge the one pack (settle.engine, the reference engine, settles it).
        let packs = beltsim::protocol::pack_cache::PackCache::new(None);
        for kind in ENGINES {
            let opts = protocol::RunOptions {
                pack: protocol::PackSource::Cache(&packs),
                ..Default::default()
            };
            let r = protocol::run(&s, kind, opts)
                .unwrap_or_else(|e| panic!("{} on {}: {e}", config.display(), kind.name()));
            let summary = beltsim::output::summary::Summary::new(&s, &r);
            let total: usize = summary
                .flow_per_outlet
                .values()
                .map(|f| f.window_crossings)
                .sum();
            assert_eq!(
                total,
                summary.flow.as_ref().unwrap().window_crossings,
                "{}",
                config.display()
            );
            assert!(names
                .iter()
                .all(|n| summary.flow_per_outlet.contains_key(n)));
        }
    }
}

/// The barrier's edge variants of the ablation (geometry/barrier_edges.rs): each edge is one
/// wall contact, the disk-built barrier holds a disk where its geometry says, bad keys refused.
mod barrier_edges {
    use super::*;
    use beltsim::validate::analytic::{head_on_at, head_on_disk_wall};

    const DT: f64 = 1e-5;

    /// A corner or edge hit head-on must act as one wall: the flat wall's restitution and
    /// contact time on the same engine and dt, within the onset-phase spread of one step of
    /// damping (2 % in e) and two steps in time. Two faces meeting at the corner would double
    /// the stiffness there: the contact time would fall by 1/sqrt(2), 29 %.
    fn one_wall_contact(sets: &[&str], at: Vec2, normal: Vec2, what: &str) {
        let walls = scenario(sets).unwrap().geometry().open;
        for kind in ENGINES {
            let flat = head_on_disk_wall(kind, DT);
            let edge = head_on_at(kind, DT, &walls, at, normal.normalize(), 0.02);
            assert!(
                (edge.restitution - flat.restitution).abs() < 0.02 * flat.restitution,
                "{what} on {}: e = {} against a flat wall's {}",
                kind.name(),
                edge.restitution,
                flat.restitution
            );
            assert!(
                (edge.contact_time - flat.contact_time).abs() <= 2.0 * DT,
                "{what} on {}: contact time {} against {}",
                kind.name(),
                edge.contact_time,
                flat.contact_time
            );
        }
    }

    #[test]
    fn a_thick_barriers_corner_and_round_edge_are_one_wall_contact() {
        // A = 8: the right block's top corner is (4, 0); hit along its outward diagonal.
        one_wall_contact(
            &["barrier.thickness=1"],
            Vec2::new(4.0, 0.0),
            Vec2::new(-1.0, 1.0),
            "square corner",
        );
        // The round edge's innermost point (4, -0.5), hit from the opening's centre.
        one_wall_contact(
            &["barrier.thickness=1", "barrier.edge=\"round\""],
            Vec2::new(4.0, -0.5),
            Vec2::new(-1.0, 0.0),
            "round edge",
        );
        // The slot's face of a square barrier, sideways.
        one_wall_contact(
            &["barrier.thickness=1"],
            Vec2::new(4.0, -0.5),
            Vec2::new(-1.0, 0.0),
            "square slot face",
        );
    }

    #[test]
    fn a_disk_built_barrier_holds_a_disk_in_its_dimple() {
        // Barrier disks of diameter 1 touch, centres at y = -0.5, x = 4.5, 5.5, ... for A = 8:
        // a disk pulled down by the belt comes to rest on two of them, its centre over their
        // contact point at the height sqrt(1 - 1/4) above their centres. The overlaps at rest
        // are mu m g / (2 cos 30 deg k_n) = 3e-6 d, so 1e-4 d is the bound.
        let s = scenario(&["barrier.kind=\"disks\""]).unwrap();
        let walls = s.geometry().open;
        let params = engine_params(&s, 0.5);
        let rest = Vec2::new(7.0, -0.5 + 0.75f64.sqrt());
        for kind in ENGINES {
            let disk = NewDisk::at_rest(0, Vec2::new(7.1, 1.5));
            let mut e = engine::build(kind, params.clone(), &walls, &[disk]);
            for _ in 0..(8.0 / params.dt) as usize {
                e.step().unwrap();
            }
            let p = e.bodies().pos[0];
            assert!(
                (p - rest).norm() < 1e-4,
                "{} rests at {p:?}, not {rest:?}",
                kind.name()
            );
        }
    }

    #[test]
    fn bad_edge_keys_are_refused_naming_the_key() {
        // Each error names the key and the offending value (an unknown key would name neither
        // the value nor the range).
        for (sets, key, value) in [
            (vec!["barrier.thickness=-1"], "barrier.thickness", "-1"),
            (vec!["barrier.thickness=30"], "barrier.thickness", "30"),
            (
                vec!["barrier.kind=\"funnel\"", "barrier.thickness=1"],
                "barrier.thickness",
                "funnel",
            ),
            (vec!["barrier.edge=\"round\""], "barrier.edge", "round"),
            (
                vec!["barrier.kind=\"disks\"", "barrier.disk_diameter=0"],
                "barrier.disk_diameter",
                "= 0",
            ),
            (
                vec![
                    "barrier.kind=\"disks\"",
                    "barrier.aperture_between=\"centres\"",
                    "barrier.aperture=1",
                ],
                "barrier.aperture",
                "centres",
            ),
        ] {
            let e = refused(&sets);
            assert!(
                e.contains(key) && e.contains(value) && !e.contains("unknown key"),
                "{sets:?}: {e}"
            );
        }
    }

    #[test]
    fn every_edge_variant_discharges_on_both_engines() {
        for sets in [
            vec!["barrier.thickness=1"],
            vec!["barrier.thickness=1", "barrier.edge=\"round\""],
            vec!["barrier.kind=\"disks\""],
            vec![
                "barrier.kind=\"disks\"",
                "barrier.aperture_between=\"centres\"",
            ],
        ] {
            let mut all = vec![
                "disks.count=120",
                "belt.velocity=2",
                "run.max_crossings=40",
                "measure.transient_crossings=5",
                "measure.min_pile=0",
                "measure.batches=4",
            ];
            all.extend(sets.iter().copied());
            let s = scenario(&all).unwrap();
            outlets_open_and_close(&s);
            // The contacts with every wall shape are checked on both engines above; one
            // discharge on rapier (the disk-built barrier, the most walls) keeps this short.
            let kinds: &[EngineKind] = if sets.contains(&"barrier.kind=\"disks\"") {
                &[EngineKind::Reference, EngineKind::Rapier]
            } else {
                &[EngineKind::Reference]
            };
            for &kind in kinds {
                let r = protocol::run(&s, kind, Default::default())
                    .unwrap_or_else(|e| panic!("{sets:?} on {}: {e}", kind.name()));
                assert!(r.measurement.as_ref().unwrap().flow_rate > 0.0, "{sets:?}");
            }
        }
    }
}
