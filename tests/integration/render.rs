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

/// The stderr of a `render` that must fail, with its one error line.
fn render_fails(args: &[&str]) -> String {
    let r = common::bin().arg("render").args(args).output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr).into_owned();
    assert!(!r.status.success(), "{args:?} was accepted");
    assert!(r.stdout.is_empty(), "{args:?} printed a result");
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}

#[test]
fn an_image_that_cannot_be_written_says_why_in_words_once() {
    let flat = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/geometries/flat.json");
    let flat = flat.to_str().unwrap();
    let dir = common::scratch("render-unwritable");
    let missing = dir.join("no-such-dir");
    // A file where a directory should be: a write fails however privileged the user.
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    for ext in ["png", "svg"] {
        let out = missing.join(format!("x.{ext}"));
        let err = render_fails(&[flat, "--out", out.to_str().unwrap()]);
        let want = format!(
            "error: cannot write {}: the directory {} does not exist",
            out.display(),
            missing.display()
        );
        assert_eq!(err.trim(), want);
        let out = file.join(format!("x.{ext}"));
        let err = render_fails(&[flat, "--out", out.to_str().unwrap()]);
        let want = format!("error: cannot write {}: not a directory", out.display());
        assert_eq!(err.trim(), want);
    }
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().flatten().collect();
    assert_eq!(names.len(), 1, "a temporary file was left: {names:?}");
}

/// The title names the whole system however long it is: N = 1000 in full, and every outlet of
/// a custom geometry.
#[test]
fn the_title_is_never_clipped() {
    let polyline = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/geometries/polyline.json");
    let svg = common::scratch("render-title").join("t.svg");
    let long = r#"barrier.outlets=[{"name":"a-rather-long-outlet-name","from":[-4,0],"to":[0,0]},{"name":"and-another-one-beside-it","from":[0,0],"to":[4,0]}]"#;
    for sets in [vec![], vec!["--set", long]] {
        let r = common::bin()
            .args(["render", polyline.to_str().unwrap(), "--out"])
            .arg(&svg)
            .args(&sets)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("N = 1000"), "{sets:?}: the title lost N");
        if !sets.is_empty() {
            for name in ["a-rather-long-outlet-name", "and-another-one-beside-it"] {
                assert!(text.contains(&format!("{name} 4.000 d")), "{name} is cut");
            }
        }
    }
}
