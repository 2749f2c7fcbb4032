//! The bench's large packs are copies of a settled pile side by side: they must be as settled as
//! the pile itself, or the bench times a pack collapsing (fewer contacts, another workload).

use beltsim::bench::{side_by_side, tiling};
use beltsim::engine::{self, EngineKind, NewDisk};
use beltsim::protocol::engine_params;
use beltsim::scenario::Scenario;

fn pile(disks: u32, width: f64) -> Scenario {
    let sets = [
        format!("disks.count={disks}"),
        format!("frame.width={width}"),
        "frame.placement_fraction=0.45".into(),
        "settle.velocity=5".into(),
    ];
    Scenario::from_json_str("{}", "test", &sets).unwrap()
}

/// Kinetic energy per disk [m g d] and contacts per disk after `steps` steps of `pack` against
/// the closed barrier, the belt running under it.
fn after(s: &Scenario, pack: &[NewDisk], steps: u32) -> (f64, f64) {
    let mut e = engine::build(
        EngineKind::Reference,
        engine_params(s, s.belt.velocity),
        &s.geometry().closed,
        pack,
    );
    for _ in 0..steps {
        e.step().unwrap();
    }
    let b = e.bodies();
    let ke: f64 = (0..b.len()).map(|i| 0.5 * b.vel[i].norm_squared()).sum();
    let n = b.len() as f64;
    (ke / n, e.contact_count() as f64 / n)
}

#[test]
fn copies_side_by_side_stay_as_settled_as_the_pile() {
    assert_eq!(tiling(1_000_000), (8000, 125));
    assert_eq!(tiling(20_000), (4000, 5));
    assert_eq!(tiling(4000), (4000, 1));
    assert_eq!(tiling(3000), (3000, 1));

    let (n, width, copies) = (400, 10.0, 3);
    let tile_scenario = pile(n, width);
    let tile = crate::common::settle(&tile_scenario).unwrap().new_disks();
    let wide = pile(n * copies, width * copies as f64);
    let pack = side_by_side(&tile, width, copies);
    assert_eq!(pack.len(), (n * copies) as usize);
    // 0.5 sqrt(d/g) of belt drive: long enough for a seam that does not hold to slide (the
    // unmirrored copies lost 44 % of their contacts by then, measured).
    let steps = 5000;
    let (ke_tile, z_tile) = after(&tile_scenario, &tile, steps);
    let (ke, z) = after(&wide, &pack, steps);
    eprintln!(
        "tile: ke {ke_tile:.2e} m g d, {z_tile:.3} contacts per disk; copies: ke {ke:.2e}, {z:.3}"
    );
    // A seam holds as the wall did, but without its friction, so the columns beside it settle a
    // little further: the copies keep most of the tile's contacts per disk (measured 88 % here,
    // 93 % with 2000-disk tiles; two thirds were lost unmirrored) and move far less than a pack
    // that is flowing: kinetic energy per disk below 1 % of a disk's at the belt speed,
    // 0.5 m v^2 (the unmirrored copies had 3 %).
    assert!(
        z > 0.85 * z_tile,
        "contacts per disk {z:.3} against the tile's {z_tile:.3}"
    );
    let belt = 0.5 * wide.belt.velocity.powi(2);
    assert!(
        ke < 0.01 * belt,
        "the copies stay packed: {ke:.2e} m g d per disk"
    );
}
