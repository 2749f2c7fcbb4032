//! `run --dump` and `run --frames`: the extended XYZ dump reads back into exactly the positions
//! and velocities that were written, the snapshots are written, and `--gif` animates them.

use crate::common;

use beltsim::engine::EngineKind;
use beltsim::output::xyz;
use beltsim::scenario::Scenario;

const SMALL: [&str; 6] = [
    "disks.count=150",
    "belt.velocity=2",
    "run.max_crossings=60",
    "measure.transient_crossings=10",
    "measure.min_pile=40",
    "measure.batches=4",
];

#[test]
fn a_dump_parses_back_into_the_positions_written() {
    let sets: Vec<String> = SMALL.iter().map(|s| s.to_string()).collect();
    let s = Scenario::from_json_str("{}", "test", &sets).unwrap();
    let g = s.geometry();
    let mut text = Vec::new();
    let mut written = Vec::new();
    let mut step = 0u64;
    crate::common::run_observed(&s, EngineKind::Reference, &mut |m, e| {
        let (t, b) = (m.t, e.bodies());
        if step.is_multiple_of(500) {
            xyz::write_frame(&mut text, t, b, g.placement).map_err(|e| e.to_string())?;
            let disks: Vec<_> = (0..b.len())
                .map(|i| (b.id[i], b.pos[i].x, b.pos[i].y, b.vel[i].x, b.vel[i].y))
                .collect();
            written.push(xyz::Frame { time: t, disks });
        }
        step += 1;
        Ok(())
    })
    .unwrap();
    let read = xyz::read_frames(std::str::from_utf8(&text).unwrap()).unwrap();
    assert!(read.len() > 2);
    assert_eq!(read, written);
}

#[test]
fn run_writes_the_dump_and_the_snapshots() {
    let dir = common::scratch("dump");
    let dump = dir.join("traj.xyz");
    let mut cmd = common::bin();
    cmd.args([
        "run",
        "--engine",
        "reference",
        "--json",
        "--frames",
        "3",
        "--gif",
        "--dump-every",
        "2000",
    ]);
    for s in SMALL {
        cmd.args(["--set", s]);
    }
    let r = cmd
        .arg("--dump")
        .arg(&dump)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let frames = xyz::read_frames(&std::fs::read_to_string(&dump).unwrap()).unwrap();
    assert!(frames.len() > 2);
    // Frames are 2000 steps of dt = 1e-4 apart, and disks only ever leave.
    for w in frames.windows(2) {
        assert!((w[1].time - w[0].time - 0.2).abs() < 1e-9);
        assert!(w[1].disks.len() <= w[0].disks.len());
    }
    assert_eq!(frames[0].disks.len(), 150);
    for k in 1..=3 {
        let png = dir.join(format!("frames/frame_{k:04}.png"));
        assert_eq!(
            &std::fs::read(&png).unwrap()[1..4],
            b"PNG",
            "{}",
            png.display()
        );
    }
    // The animation holds the same three snapshots, each frame the size of a snapshot.
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(dir.join("frames/animation.gif")).unwrap())
        .unwrap();
    let (w, h) = (decoder.width(), decoder.height());
    let png = std::fs::read(dir.join("frames/frame_0001.png")).unwrap();
    let png_size = (
        u32::from_be_bytes(png[16..20].try_into().unwrap()),
        u32::from_be_bytes(png[20..24].try_into().unwrap()),
    );
    assert_eq!((w as u32, h as u32), png_size);
    let mut n = 0;
    while decoder.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, 3);
    std::fs::remove_dir_all(&dir).ok();
}
