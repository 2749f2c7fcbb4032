//! `render`: every example of configs/geometries renders to PNG and SVG, and a bad geometry or
//! output name is one error line. (How long a render takes is measured, not tested: 0.03 to
//! 0.04 s, validation/geometries/README.md.)

use crate::common;

use std::path::Path;

fn examples() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/geometries");
    let mut v: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_example_renders() {
    let out = common::scratch("render");
    let configs = examples();
    for kind in [
        "flat", "funnel", "slanted", "double", "obstacle", "polyline",
    ] {
        assert!(
            configs.iter().any(|p| p.file_stem().unwrap() == kind),
            "configs/geometries/{kind}.json missing"
        );
    }
    for config in &configs {
        for ext in ["png", "svg"] {
            let file = out.join(format!(
                "{}.{ext}",
                config.file_stem().unwrap().to_string_lossy()
            ));
            let r = common::bin()
                .args(["render", config.to_str().unwrap(), "--out"])
                .arg(&file)
                .output()
                .unwrap();
            assert!(
                r.status.success(),
                "{}: {}",
                config.display(),
                String::from_utf8_lossy(&r.stderr)
            );
            let bytes = std::fs::read(&file).unwrap();
            if ext == "png" {
                assert_eq!(&bytes[1..4], b"PNG");
            } else {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("<svg") && text.contains("outlet"));
            }
        }
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_bad_geometry_is_one_error_line_naming_the_primitive() {
    let flat = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/geometries/flat.json");
    let r = common::bin()
        .args(["render", flat.to_str().unwrap(), "--set"])
        .arg(r#"barrier.extra=[{"type":"circle","name":"post","center":[0,0],"radius":5}]"#)
        .output()
        .unwrap();
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error:") && err.contains("circle \"post\""),
        "{err}"
    );
    let r = common::bin()
        .args(["render", flat.to_str().unwrap(), "--out", "x.gif"])
        .output()
        .unwrap();
    assert!(!r.status.success());
    assert!(String::from_utf8_lossy(&r.stderr).contains(".png or .svg"));
}

#[test]
fn an_old_config_key_works_with_a_notice_naming_the_new_one() {
    let flat = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/geometries/flat.json");
    let out = common::scratch("render-old-key").join("flat.png");
    let r = common::bin()
        .args([
            "render",
            flat.to_str().unwrap(),
            "--set",
            "run.max_exits=10",
        ])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success(), "{err}");
    assert_eq!(
        err.trim(),
        "notice: config key `run.max_exits` is now `run.max_crossings` (the old name still works)"
    );
    assert!(out.exists());
}
