//! Sweeps: a base scenario and lists of values for any config keys, run as a grid of points.
//!
//! A sweep file:
//! ```json
//! { "name": "fig2a", "base": "../paper.json", "engine": "reference",
//!   "set": { "disks.count": 1000 },
//!   "grid": { "barrier.aperture": [6, 8], "belt.velocity": [0.1, 1, 6] } }
//! ```
//! `base` (optional) is a scenario file relative to the sweep file, `set` fixed overrides, and
//! `grid` the lists; points are their Cartesian product, the first key outermost. `grid` may also
//! be a list of such objects: the points of each product, one after the other (a different
//! velocity list for each aperture, say, when the velocities follow each group's v_c).

pub mod remeasure;
pub mod results;
pub mod run;
pub mod slurm;

use crate::engine::EngineKind;
use crate::scenario::{ConfigError, Scenario};
use serde::Deserialize;
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("sweep {path}: {reason}")]
    File { path: String, reason: String },
    #[error("sweep {path}: point {index} ({point}): {source}")]
    Point {
        path: String,
        index: usize,
        point: String,
        source: ConfigError,
    },
    #[error("--shard `{0}`: expected I/N with 0 <= I < N, e.g. --shard 0/4")]
    Shard(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: Option<String>,
    base: Option<PathBuf>,
    engine: Option<EngineKind>,
    #[serde(default)]
    set: Map<String, Value>,
    /// One grid (an object of lists) or a list of grids.
    grid: Value,
}

/// The axes of one grid: each key with its non-empty list of values, in file order.
type Axes = Vec<(String, Vec<Value>)>;

fn axes_of(grid: &Map<String, Value>, which: &str) -> Result<Axes, String> {
    if grid.is_empty() {
        return Err(format!(
            "{which} is empty: give at least one key with a list of values"
        ));
    }
    grid.iter()
        .map(|(k, v)| match v {
            Value::Array(vals) if !vals.is_empty() => Ok((k.clone(), vals.clone())),
            _ => Err(format!(
                "{which} key `{k}`: expected a non-empty list of values, got {v}"
            )),
        })
        .collect()
}

/// The grids of a sweep file: `grid` as one object, or each object of a list.
fn grids_of(grid: &Value) -> Result<Vec<Axes>, String> {
    match grid {
        Value::Object(g) => Ok(vec![axes_of(g, "the grid")?]),
        Value::Array(list) if !list.is_empty() => list
            .iter()
            .enumerate()
            .map(|(i, g)| match g {
                Value::Object(g) => axes_of(g, &format!("grid[{i}]")),
                other => Err(format!(
                    "grid[{i}]: expected an object of lists, got {other}"
                )),
            })
            .collect(),
        other => Err(format!(
            "the grid is empty or not an object of lists (or a list of them): {other}"
        )),
    }
}

/// The Cartesian product of one grid's axes: for each point, its values in axis order.
fn product(axes: &Axes) -> Vec<Map<String, Value>> {
    let total: usize = axes.iter().map(|(_, v)| v.len()).product();
    (0..total)
        .map(|index| {
            // Mixed-radix digits of the index, the first axis most significant.
            let mut rest = index;
            let mut digits = vec![0; axes.len()];
            for (a, (_, vals)) in axes.iter().enumerate().rev() {
                digits[a] = rest % vals.len();
                rest /= vals.len();
            }
            axes.iter()
                .enumerate()
                .map(|(a, (k, vals))| (k.clone(), vals[digits[a]].clone()))
                .collect()
        })
        .collect()
}

/// One point of a sweep: its index in the grid, the grid values, the full scenario.
#[derive(Clone, Debug)]
pub struct Point {
    pub index: usize,
    /// The grid keys and this point's values, in grid order.
    pub values: Map<String, Value>,
    pub scenario: Scenario,
}

impl Point {
    pub fn label(&self) -> String {
        self.values
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A sweep, read and expanded; every point already validated.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub name: String,
    pub path: PathBuf,
    pub engine: Option<EngineKind>,
    /// A digest of everything that defines the results, so a results file from another sweep
    /// is recognised.
    pub id: String,
    pub points: Vec<Point>,
}

/// A sweep's `name` names its default results folder (`sweeps/NAME`) and its Slurm job: letters,
/// digits, `.`, `_` and `-`, not starting with a dot, so that it stays one folder inside
/// `sweeps/` (no `../`, no `/`) and one word in a job script.
fn check_name(name: &str) -> Result<(), String> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-');
    if name.is_empty() || name.starts_with('.') || !name.chars().all(allowed) {
        return Err(
            "allowed: letters, digits, `.`, `_` and `-`, not starting with `.` (the \
                    name is a folder inside sweeps/)"
                .into(),
        );
    }
    Ok(())
}

fn as_set(key: &str, v: &Value) -> String {
    format!("{key}={v}")
}

impl Sweep {
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        let p = path.display().to_string();
        let err = |reason: String| SweepError::File {
            path: p.clone(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let file: SweepFile =
            serde_path_to_error::deserialize(&mut serde_json::Deserializer::from_str(&text))
                .map_err(|e| {
                    let at = e.path().to_string();
                    err(format!("key `{at}`: {}", e.into_inner()))
                })?;
        if let Some(name) = &file.name {
            check_name(name).map_err(|reason| err(format!("key `name` = {name:?}: {reason}")))?;
        }
        let base_text = match &file.base {
            None => "{}".to_string(),
            Some(b) => {
                let full = path.parent().unwrap_or(Path::new(".")).join(b);
                std::fs::read_to_string(&full)
                    .map_err(|e| err(format!("base `{}`: cannot read: {e}", full.display())))?
            }
        };
        let grids = grids_of(&file.grid).map_err(err)?;
        let fixed: Vec<String> = file.set.iter().map(|(k, v)| as_set(k, v)).collect();
        let mut points = Vec::new();
        for values in grids.iter().flat_map(product) {
            let index = points.len();
            let mut sets = fixed.clone();
            sets.extend(values.iter().map(|(k, v)| as_set(k, v)));
            let scenario = Scenario::from_json_str(&base_text, &p, &sets).map_err(|source| {
                SweepError::Point {
                    path: p.clone(),
                    index,
                    point: values
                        .iter()
                        .map(|(k, v)| format!("{k}={v}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    source,
                }
            })?;
            points.push(Point {
                index,
                values,
                scenario,
            });
        }
        let canonical = serde_json::json!({
            "engine": file.engine.map(|e| e.name()),
            "points": points.iter().map(|pt| crate::scenario::json_for_digests(&pt.scenario)).collect::<Vec<_>>(),
        });
        let id = format!(
            "{}-{}",
            file.name.clone().unwrap_or_else(|| "sweep".into()),
            crate::files::digest(&canonical.to_string())
        );
        Ok(Sweep {
            name: file.name.unwrap_or_else(|| {
                path.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default()
            }),
            path: path.to_path_buf(),
            engine: file.engine,
            id,
            points,
        })
    }
}

/// A shard I/N: the points whose index is I modulo N.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || SweepError::Shard(s.into());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    pub fn contains(&self, point: usize) -> bool {
        point % self.count == self.index
    }

    /// The results file name of this shard.
    pub fn results_name(&self) -> String {
        if self.count == 1 {
            "results.jsonl".into()
        } else {
            format!("results.shard-{}-of-{}.jsonl", self.index, self.count)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load_text(name: &str, text: &str) -> Result<Sweep, SweepError> {
        let dir = std::env::temp_dir().join(format!("beltsim-sweep-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("sweep.json");
        std::fs::write(&path, text).unwrap();
        Sweep::load(&path)
    }

    #[test]
    fn a_list_of_grids_runs_each_product_in_turn() {
        let s = load_text(
            "grids",
            r#"{"grid": [{"barrier.aperture": [6], "belt.velocity": [0.1, 2]},
                         {"barrier.aperture": [10, 13], "belt.velocity": [5]}]}"#,
        )
        .unwrap();
        let got: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| (p.scenario.barrier.aperture, p.scenario.belt.velocity))
            .collect();
        assert_eq!(got, [(6.0, 0.1), (6.0, 2.0), (10.0, 5.0), (13.0, 5.0)]);
        assert!(s.points.iter().enumerate().all(|(i, p)| p.index == i));
    }

    #[test]
    fn a_bad_grid_in_a_list_is_named() {
        let e = load_text(
            "bad",
            r#"{"grid": [{"belt.velocity": [1]}, {"belt.velocity": []}]}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("grid[1]") && e.contains("belt.velocity"), "{e}");
    }
}
