//! The study file: a base scenario, the parameters searched with their bounds, the objective,
//! constraints, seeds, budget and method. Every error names the key and the value.
//!
//! ```json
//! { "name": "funnel", "base": "../geometries/funnel.json", "engine": "reference",
//!   "set": { "disks.count": 300 },
//!   "parameters": { "barrier.half_angle": { "min": 20, "max": 90, "step": 1 } },
//!   "objective": { "maximise": "flow_rate" },
//!   "constraints": [ { "quantity": "p_belt_velocity", "max": 0.9 } ],
//!   "seeds": 2, "budget": 12, "method": "ego", "batch": 2 }
//! ```

use super::objective::{Constraint, Objective, ObjectiveFile};
pub use super::parameter::Parameter;
use super::synthetic::Synthetic;
use crate::engine::EngineKind;
use crate::scenario::Scenario;
use serde::Deserialize;
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[error("study {path}: {reason}")]
pub struct StudyError {
    pub path: String,
    pub reason: String,
}

/// The method that proposes the points.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum MethodKind {
    /// Bayesian optimisation on a Gaussian-process surrogate (egobox-ego): expensive, noisy runs.
    #[default]
    Ego,
    /// CMA-ES (the cmaes crate): a population method for cheap objectives.
    Cmaes,
}

impl MethodKind {
    pub fn name(self) -> &'static str {
        match self {
            MethodKind::Ego => "ego",
            MethodKind::Cmaes => "cmaes",
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    name: Option<String>,
    /// A scenario file relative to the study file.
    base: Option<PathBuf>,
    /// The scenario inline (instead of `base`).
    scenario: Option<Value>,
    engine: Option<EngineKind>,
    #[serde(default)]
    set: Map<String, Value>,
    parameters: BTreeMap<String, Parameter>,
    objective: ObjectiveFile,
    #[serde(default)]
    constraints: Vec<Constraint>,
    /// A count (seeds base.seed, base.seed + 1, ...) or the list.
    seeds: Option<Value>,
    budget: usize,
    #[serde(default)]
    method: MethodKind,
    batch: Option<usize>,
    /// Evaluations of the initial design (ego; default 2 d + 2, at least one batch).
    initial: Option<usize>,
    /// The optimiser's own seed (its initial design and its random choices).
    #[serde(default)]
    optimiser_seed: u64,
    synthetic: Option<Synthetic>,
    /// Simulated time between two checkpoints of each running DEM run [sqrt(d/g)].
    checkpoint_every: Option<f64>,
}

/// A study, read and checked.
#[derive(Clone, Debug)]
pub struct Study {
    pub name: String,
    pub path: PathBuf,
    pub engine: EngineKind,
    /// The base scenario's text and the fixed `--set` overrides.
    base_text: String,
    fixed: Vec<String>,
    pub parameters: Vec<(String, Parameter)>,
    pub objective: Objective,
    pub constraints: Vec<Constraint>,
    pub seeds: Vec<u64>,
    pub budget: usize,
    pub method: MethodKind,
    pub batch: usize,
    pub initial: usize,
    pub optimiser_seed: u64,
    pub synthetic: Option<Synthetic>,
    /// Simulated time between two checkpoints of each running DEM run [sqrt(d/g)] (None: none):
    /// a study killed mid-batch continues each run from its last checkpoint instead of from the
    /// start. Checkpointed runs sum their pair forces in canonical order, so this is part of
    /// what decides the results (and of the id).
    pub checkpoint_every: Option<f64>,
    /// A digest of everything that decides the points and their results.
    pub id: String,
}

fn as_set(key: &str, v: &Value) -> String {
    format!("{key}={v}")
}

/// The number at dotted `key` in `root`, if there is one.
pub fn number_at(root: &Value, key: &str) -> Option<f64> {
    key.split('.').try_fold(root, |v, k| v.get(k))?.as_f64()
}

impl Study {
    pub fn load(path: &Path) -> Result<Study, StudyError> {
        let p = path.display().to_string();
        let err = |reason: String| StudyError {
            path: p.clone(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read: {e}")))?;
        let file: StudyFile =
            serde_path_to_error::deserialize(&mut serde_json::Deserializer::from_str(&text))
                .map_err(|e| {
                    let at = e.path().to_string();
                    err(format!("key `{at}`: {}", e.into_inner()))
                })?;
        let base_text = match (&file.base, &file.scenario) {
            (Some(_), Some(_)) => return Err(err("give `base` or `scenario`, not both".into())),
            (None, None) => "{}".to_string(),
            (None, Some(s)) => s.to_string(),
            (Some(b), None) => {
                let full = path.parent().unwrap_or(Path::new(".")).join(b);
                std::fs::read_to_string(&full)
                    .map_err(|e| err(format!("base `{}`: cannot read: {e}", full.display())))?
            }
        };
        let fixed: Vec<String> = file.set.iter().map(|(k, v)| as_set(k, v)).collect();
        let base = Scenario::from_json_str(&base_text, &p, &fixed)
            .map_err(|e| err(format!("the base scenario: {e}")))?;
        let objective = Objective::from_file(&file.objective).map_err(&err)?;
        let seeds = seeds_of(file.seeds.as_ref(), base.seed).map_err(&err)?;
        let parameters: Vec<(String, Parameter)> = file.parameters.into_iter().collect();
        check_parameters(&parameters, &base, &base_text, &fixed, &p).map_err(&err)?;
        for (i, c) in file.constraints.iter().enumerate() {
            c.check()
                .map_err(|r| err(format!("key `constraints[{i}]`: {r}")))?;
        }
        let d = parameters.len();
        let batch = file.batch.unwrap_or(1);
        if batch == 0 {
            return Err(err("key `batch` = 0: out of range, allowed [1, ...]".into()));
        }
        if file.budget == 0 {
            return Err(err(
                "key `budget` = 0: out of range, allowed [1, ...] evaluations".into(),
            ));
        }
        let initial = file.initial.unwrap_or(2 * d + 2).max(1);
        crate::checkpoint::control::check_every(file.checkpoint_every)
            .map_err(|r| err(r.replacen("--checkpoint-every", "key `checkpoint_every`", 1)))?;
        if let Some(s) = &file.synthetic {
            s.check(&parameters)
                .map_err(|r| err(format!("key `synthetic`: {r}")))?;
        }
        let name = file.name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "study".into())
        });
        let engine = file.engine.unwrap_or(EngineKind::Rapier);
        let mut canonical = serde_json::json!({
            "engine": engine.name(),
            "base": crate::scenario::json_for_digests(&base),
            "parameters": parameters.iter().map(|(k, p)| (k.clone(), serde_json::json!([p.min, p.max, p.step_size()]))).collect::<Map<_, _>>(),
            "objective": format!("{objective:?}"), "constraints": format!("{:?}", file.constraints),
            "seeds": seeds, "budget": file.budget, "method": file.method.name(), "batch": batch,
            "initial": initial, "optimiser_seed": file.optimiser_seed,
            "synthetic": format!("{:?}", file.synthetic),
        });
        if let Some(t) = file.checkpoint_every {
            // Only when given: the ids of studies without it stay what they were.
            canonical["checkpoint_every"] = serde_json::json!(t);
        }
        let id = format!("{name}-{}", crate::files::digest(&canonical.to_string()));
        Ok(Study {
            name,
            path: path.to_path_buf(),
            engine,
            base_text,
            fixed,
            parameters,
            objective,
            constraints: file.constraints,
            seeds,
            budget: file.budget,
            method: file.method,
            batch,
            initial,
            optimiser_seed: file.optimiser_seed,
            synthetic: file.synthetic,
            checkpoint_every: file.checkpoint_every,
            id,
        })
    }

    /// The `--set` overrides of a design: the fixed ones, then its parameters and seed.
    pub fn sets(&self, values: &Map<String, Value>, seed: Option<u64>) -> Vec<String> {
        let mut sets = self.fixed.clone();
        sets.extend(values.iter().map(|(k, v)| as_set(k, v)));
        if let Some(s) = seed {
            sets.push(format!("seed={s}"));
        }
        sets
    }

    /// The scenario of a design with one seed (a range or geometry error: the design is
    /// infeasible, and the error says why).
    pub fn scenario(
        &self,
        values: &Map<String, Value>,
        seed: Option<u64>,
    ) -> Result<Scenario, crate::scenario::ConfigError> {
        Scenario::from_json_str(
            &self.base_text,
            &self.path.display().to_string(),
            &self.sets(values, seed),
        )
    }

    /// A point of the unit cube as the parameters' values (on their steps).
    pub fn values_at(&self, unit: &[f64]) -> Map<String, Value> {
        self.parameters
            .iter()
            .zip(unit)
            .map(|((k, p), &u)| (k.clone(), Value::from(p.value_at(u))))
            .collect()
    }

    /// The parameters' values as a point of the unit cube.
    pub fn unit_of(&self, values: &Map<String, Value>) -> Vec<f64> {
        self.parameters
            .iter()
            .map(|(k, p)| p.unit_of(values.get(k).and_then(Value::as_f64).unwrap_or(p.min)))
            .collect()
    }
}

fn seeds_of(v: Option<&Value>, base_seed: u64) -> Result<Vec<u64>, String> {
    let bad = |v: &Value| {
        format!(
            "key `seeds` = {v}: expected a count of seeds (1 or more) or a non-empty list of seeds"
        )
    };
    match v {
        None => Ok(vec![base_seed]),
        Some(Value::Number(n)) => match n.as_u64() {
            Some(c) if (1..=1000).contains(&c) => Ok((0..c).map(|k| base_seed + k).collect()),
            _ => Err(bad(v.unwrap())),
        },
        Some(Value::Array(list)) if !list.is_empty() => {
            let seeds: Option<Vec<u64>> = list.iter().map(Value::as_u64).collect();
            let seeds = seeds.ok_or_else(|| bad(v.unwrap()))?;
            let unique: std::collections::BTreeSet<_> = seeds.iter().collect();
            if unique.len() != seeds.len() {
                return Err(format!(
                    "key `seeds` = {}: a seed is listed twice",
                    v.unwrap()
                ));
            }
            Ok(seeds)
        }
        Some(other) => Err(bad(other)),
    }
}

/// Bounds finite and ordered, the step inside the range, and each key a number of the config.
fn check_parameters(
    params: &[(String, Parameter)],
    base: &Scenario,
    base_text: &str,
    fixed: &[String],
    source: &str,
) -> Result<(), String> {
    if params.is_empty() {
        return Err(
            "key `parameters` is empty: give at least one config key with its bounds".into(),
        );
    }
    let root = serde_json::to_value(base).expect("a scenario serialises");
    for (k, p) in params {
        let at = format!("key `parameters.{k}`");
        if !p.min.is_finite() || !p.max.is_finite() || p.min >= p.max {
            return Err(format!(
                "{at}: min = {} and max = {}: out of range, allowed finite bounds with min < max",
                p.min, p.max
            ));
        }
        if let Some(s) = p.step_size() {
            if !(s > 0.0 && s <= p.max - p.min) {
                return Err(format!(
                    "{at}: step = {s}: out of range, allowed (0, max - min = {}]",
                    p.max - p.min
                ));
            }
        }
        if k == "seed" {
            return Err(format!(
                "{at}: the seed is not a design parameter (give `seeds`)"
            ));
        }
        // A key left out of the serialised config at its default is still a config key when
        // the config reads it back.
        if number_at(&root, k).is_none() {
            let mut sets = fixed.to_vec();
            sets.push(format!("{k}={}", 0.5 * (p.min + p.max)));
            if let Err(e) = Scenario::from_json_str(base_text, source, &sets) {
                return Err(format!(
                    "{at}: not a numeric config key of the base scenario ({e})"
                ));
            }
        }
    }
    Ok(())
}
