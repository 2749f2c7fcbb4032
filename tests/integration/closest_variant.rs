//! The configuration that reproduces the ablation's closest combination
//! (`configs/bidisperse_1_4_disk_barrier.json`, validation/ablation/REPORT.md) is the physics the
//! ablation ran: every point of the combination's sweep is this configuration at that point's
//! aperture, friction and belt velocity, with the ablation's reduced system and stopping rule.

use beltsim::scenario::Scenario;
use beltsim::sweep::Sweep;
use std::path::Path;

#[test]
fn the_closest_combination_config_is_what_the_ablation_ran() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sweep = Sweep::load(&root.join("configs/ablation/bidisperse_1_4_disks_centres.json"))
        .expect("the combination's sweep loads");
    assert_eq!(sweep.points.len(), 36);
    for point in &sweep.points {
        let ran = &point.scenario;
        let sets = [
            format!("barrier.aperture={}", ran.barrier.aperture),
            format!("belt.friction={}", ran.belt.friction),
            format!("belt.velocity={}", ran.belt.velocity),
            format!("disks.count={}", ran.disks.count),
            "run.max_crossings=null".to_string(),
            format!("run.max_time={}", ran.run.max_time),
        ];
        let config = Scenario::load(
            Some(&root.join("configs/bidisperse_1_4_disk_barrier.json")),
            &sets,
        )
        .expect("the config loads");
        assert_eq!(&config, ran, "point {}", point.label());
    }
}
