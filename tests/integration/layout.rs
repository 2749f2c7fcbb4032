//! The house rules of src/, checked on the source itself: no import cycle between files, no
//! function longer than 100 lines, at most three loose files beside lib.rs and main.rs.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every .rs file under src/, by module path (`protocol::pack` for src/protocol/pack.rs).
fn modules() -> BTreeMap<Vec<String>, PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(Path::new("src"), &mut files);
    let mut mods = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix("src").unwrap().with_extension("");
        let mut path: Vec<String> = rel.iter().map(|c| c.to_string_lossy().into()).collect();
        if path.last().is_some_and(|l| l == "mod" || l == "lib") {
            path.pop();
        }
        if path != ["main"] {
            mods.insert(path, f);
        }
    }
    mods
}

/// The source without comments and without its `#[cfg(test)]` module (tests may look upward).
fn code_of(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap();
    text.lines()
        .map(|l| l.split("//").next().unwrap())
        .collect::<Vec<_>>()
        .join("\n")
}

/// The paths a file names: `use` trees expanded (`a::{b, c::d}`) and inline `crate::`/`super::`
/// paths, each as segments.
fn referenced_paths(code: &str) -> Vec<Vec<String>> {
    fn expand(prefix: &[String], tree: &str, out: &mut Vec<Vec<String>>) {
        let (mut depth, mut cur, mut items) = (0, String::new(), Vec::new());
        for c in tree.chars() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    items.push(std::mem::take(&mut cur));
                    continue;
                }
                _ => {}
            }
            cur.push(c);
        }
        items.push(cur);
        for item in items.iter().map(|i| i.trim()).filter(|i| !i.is_empty()) {
            if let Some(open) = item.find('{') {
                let mut p = prefix.to_vec();
                p.extend(segments(item[..open].trim_end_matches(':')));
                expand(&p, &item[open + 1..item.len() - 1], out);
            } else {
                let mut p = prefix.to_vec();
                p.extend(segments(item.split(" as ").next().unwrap()));
                out.push(p);
            }
        }
    }
    fn segments(s: &str) -> Vec<String> {
        s.split("::")
            .map(|x| x.trim().to_string())
            .filter(|x| !x.is_empty())
            .collect()
    }
    let mut out = Vec::new();
    for stmt in code.split("use ").skip(1) {
        if let Some(end) = stmt.find(';') {
            expand(&[], &stmt[..end], &mut out);
        }
    }
    for word in code.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':')) {
        if word.starts_with("crate::") || word.starts_with("super::") {
            out.push(segments(word));
        }
    }
    out
}

/// The file each file imports from (the longest module prefix of each path it names).
fn imports(mods: &BTreeMap<Vec<String>, PathBuf>) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut graph = BTreeMap::new();
    for (m, file) in mods {
        let is_dir_module = file.ends_with("mod.rs") || file.ends_with("lib.rs");
        let mut edges = BTreeSet::new();
        for r in referenced_paths(&code_of(file)) {
            let mut base: Vec<String> = match r.first().map(String::as_str) {
                Some("crate") => Vec::new(),
                Some("super") => {
                    let mut b = m.clone();
                    if !is_dir_module || b.len() > 0 {
                        b.pop();
                    }
                    b
                }
                Some("self") => m.clone(),
                _ => continue,
            };
            let rest = r.iter().skip(1).skip_while(|s| *s == "super");
            let supers = r.iter().skip(1).take_while(|s| *s == "super").count();
            for _ in 0..supers {
                base.pop();
            }
            base.extend(rest.cloned());
            let target = (0..=base.len())
                .rev()
                .map(|k| base[..k].to_vec())
                .find(|p| mods.contains_key(p));
            if let Some(t) = target.filter(|t| t != m) {
                edges.insert(t);
            }
        }
        graph.insert(m.clone(), edges);
    }
    graph
}

#[test]
fn no_two_files_import_each_other_even_through_others() {
    let graph = imports(&modules());
    // A cycle exists iff some file reaches itself; report each file on one.
    let mut on_cycle = Vec::new();
    for start in graph.keys() {
        let (mut seen, mut stack) = (BTreeSet::new(), vec![start.clone()]);
        while let Some(n) = stack.pop() {
            for next in &graph[&n] {
                if next == start {
                    on_cycle.push(start.join("::"));
                }
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
    }
    on_cycle.dedup();
    assert!(
        on_cycle.is_empty(),
        "files on an import cycle: {on_cycle:?}"
    );
    // The check sees imports at all: the run pipeline imports the engines.
    assert!(graph[&vec!["protocol".to_string(), "settle".to_string()]]
        .contains(&vec!["engine".to_string()]));
}

#[test]
fn no_function_is_longer_than_100_lines() {
    let mut long = Vec::new();
    for file in modules().values() {
        let lines: Vec<String> = std::fs::read_to_string(file)
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        for (i, l) in lines.iter().enumerate() {
            let t = l.trim_start();
            let is_fn = [
                "fn ",
                "pub fn ",
                "pub(crate) fn ",
                "pub(super) fn ",
                "unsafe fn ",
                "pub unsafe fn ",
            ]
            .iter()
            .any(|p| t.starts_with(p));
            if !is_fn || t.ends_with(';') {
                continue;
            }
            let indent = l.len() - t.len();
            let end = lines[i..]
                .iter()
                .position(|x| {
                    x.len() > indent && x.starts_with(&format!("{}}}", " ".repeat(indent)))
                })
                .map_or(0, |k| k + 1);
            if end > 100 {
                long.push(format!("{}:{} ({end} lines)", file.display(), i + 1));
            }
        }
    }
    assert!(long.is_empty(), "functions over 100 lines: {long:?}");
}

#[test]
fn src_has_at_most_three_loose_files_beside_lib_and_main() {
    let loose: Vec<String> = std::fs::read_dir("src")
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".rs") && n != "lib.rs" && n != "main.rs")
        .collect();
    assert!(loose.len() <= 3, "loose files in src/: {loose:?}");
}
