//! The digest rule (src/scenario/digest.rs): a key added to the schema with its default must
//! leave every sweep id and pack key unchanged. Every committed results file was written by a
//! sweep of configs/; the ids and pack keys the code computes today from those configs must be
//! the ones the results lines recorded.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn files_under(dir: &Path, pred: &dyn Fn(&Path) -> bool, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            files_under(&p, pred, out);
        } else if pred(&p) {
            out.push(p);
        }
    }
}

#[test]
fn every_committed_sweep_keeps_its_id_and_pack_keys() {
    let mut configs = Vec::new();
    files_under(
        Path::new("configs"),
        &|p| p.extension().is_some_and(|x| x == "json"),
        &mut configs,
    );
    let sweeps: HashMap<String, beltsim::sweep::Sweep> = configs
        .iter()
        .filter_map(|p| beltsim::sweep::Sweep::load(p).ok())
        .map(|s| (s.id.clone(), s))
        .collect();
    assert!(
        sweeps.len() >= 20,
        "only {} sweep configs load",
        sweeps.len()
    );
    let mut results = Vec::new();
    let is_results = |p: &Path| {
        let name = p.file_name().unwrap().to_string_lossy();
        name.starts_with("results") && name.ends_with(".jsonl")
    };
    files_under(Path::new("validation"), &is_results, &mut results);
    let (mut lines, mut unknown) = (0, Vec::new());
    for file in &results {
        for line in std::fs::read_to_string(file).unwrap().lines() {
            let v: serde_json::Value = serde_json::from_str(line).unwrap();
            let id = v["sweep"].as_str().unwrap();
            let Some(sweep) = sweeps.get(id) else {
                unknown.push(format!("{}: sweep id {id}", file.display()));
                break;
            };
            let index = v["index"].as_u64().unwrap() as usize;
            let s = &sweep.points[index].scenario;
            // A line from before `settle.engine` was settled on its own engine (the sweep's
            // resume accepts it as such): its key is that engine's.
            let own: beltsim::engine::EngineKind =
                serde_json::from_value(v["summary"]["engine"].clone()).unwrap();
            let key = v["pack"]["key"].as_str().unwrap();
            assert!(
                key == beltsim::protocol::pack_key(s)
                    || key == beltsim::protocol::pack_key(&s.clone().settled_by(own)),
                "{}: point {index}'s pack key {key} is not what the code computes",
                file.display()
            );
            lines += 1;
        }
    }
    assert!(
        unknown.is_empty(),
        "results whose sweep id no config of configs/ gives any more (a new key serialized with \
         its default?):\n{}",
        unknown.join("\n")
    );
    assert!(lines > 300, "only {lines} results lines checked");
}
