//! `run` end to end: the JSON summary, the files under --out, and the continuous feed.

use crate::common;

use beltsim::engine::EngineKind;
use beltsim::protocol;
use beltsim::scenario::Scenario;

const SMALL: [&str; 10] = common::SMALL_RUN;

#[test]
fn json_summary_and_output_files_agree() {
    let dir = common::scratch("run-out");
    let mut args = vec![
        "run",
        "--engine",
        "reference",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend(SMALL);
    let out = common::bin().args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.lines().count(), 1, "--json prints one object");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "engine",
        "flow_rate",
        "flow_rate_err",
        "p_belt_velocity",
        "p_slower",
        "p_at",
        "p_faster",
        "exits",
        "steady_window",
        "steps",
        "wall_seconds",
        "particle_steps_per_second",
    ] {
        assert!(v.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(v["engine"], "reference");
    assert_eq!(v["exits"], 60);
    let p = v["p_slower"].as_f64().unwrap()
        + v["p_at"].as_f64().unwrap()
        + v["p_faster"].as_f64().unwrap();
    assert!(
        (p - 1.0).abs() < 1e-12,
        "the three speed classes cover every crossing"
    );
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(file["flow_rate"], v["flow_rate"]);
    let crossings = std::fs::read_to_string(dir.join("crossings.csv")).unwrap();
    assert!(crossings.starts_with("t,id,x,vx,vy,at_belt_velocity"));
    assert_eq!(crossings.lines().count(), 61);
    // Every crossing is inside the aperture (|x| <= A/2) and moving out (vy < 0).
    for row in crossings.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        let (x, vy): (f64, f64) = (f[2].parse().unwrap(), f[4].parse().unwrap());
        assert!(x.abs() <= 4.0 && vy < 0.0, "crossing {row}");
    }
    let flow = std::fs::read_to_string(dir.join("flow.csv")).unwrap();
    assert_eq!(flow.lines().last().unwrap().split(',').nth(1), Some("60"));
    let w = v["steady_window"].as_array().unwrap();
    let q = v["window_exits"].as_f64().unwrap() / (w[1].as_f64().unwrap() - w[0].as_f64().unwrap());
    assert!(
        (q - v["flow_rate"].as_f64().unwrap()).abs() < 1e-9,
        "Q is crossings in the window over its duration"
    );
}

#[test]
fn continuous_feed_keeps_the_pile_full() {
    // At a plateau speed, where the flow rate is highest: a feed that falls behind shows here.
    let (disks, crossings) = (300, 900);
    let sets: Vec<String> = [
        format!("disks.count={disks}"),
        "run.mode=continuous".into(),
        format!("run.max_crossings={crossings}"),
        "measure.transient_crossings=50".into(),
        "measure.min_pile=20".into(),
        "belt.velocity=6".into(),
    ]
    .to_vec();
    let s = Scenario::from_json_str("{}", "test", &sets).unwrap();
    let r = protocol::run(&s, EngineKind::Reference, Default::default()).unwrap();
    // More disks left than were ever in the frame: they must have been put back.
    assert_eq!(r.crossings.len(), crossings as usize);
    // The only disks missing from the pile are those past the counting line and not yet at the
    // removal line (run.removal_distance below it), about Q x removal_distance / exit speed of
    // them; the exit speed is at least half the plateau's centre speed sqrt(mu g lambda W) ~ 2.4
    // (validation/outflow_model), so at most Q x 5 / 1.2 ~ 4 Q. A feed that fell behind loses more at
    // every crossing (before it was fixed: 978 -> 677 disks at N = 1000 over 150 sqrt(d/g)).
    let q = r.measurement.as_ref().unwrap().flow_rate;
    let in_flight = 4.0 * q;
    let lowest = r.crossings[50..].iter().map(|c| c.pile).min().unwrap();
    assert!(
        lowest as f64 >= disks as f64 - in_flight,
        "the pile fell to {lowest} of {disks} disks (Q = {q:.1}: at most {in_flight:.0} in flight)"
    );
}
