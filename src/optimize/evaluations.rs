//! `DIR/evaluations.jsonl`: one JSON line per evaluated design, appended whole and synced (the
//! sweep's `Appender`). The study's whole state: the optimiser re-derives its next points from
//! these lines alone, so a killed study resumes to the points it would have proposed.
//!
//! On reading, a last line cut short by a killed writer is reported and truncated away (its
//! design is evaluated again); any other unreadable line, a line of another study or an index
//! out of sequence is an error.

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::path::Path;

/// One evaluated design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// The study's id.
    pub study: String,
    /// Its place in the sequence of evaluations, from 0.
    pub index: usize,
    /// The batch that proposed it, and that batch's size.
    pub batch: usize,
    pub batch_size: usize,
    /// Config key -> value.
    pub parameters: Map<String, Value>,
    pub seeds: Vec<u64>,
    /// `ok`, or `infeasible` (the design cannot be built or run, or breaks a constraint).
    pub status: Status,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// The objective's quantity and each constraint's, mean over the seeds, each with its error
    /// at `NAME_err`; empty when the design could not be built.
    pub summary: Map<String, Value>,
    /// The objective as the method minimises it (None: infeasible).
    pub score: Option<f64>,
    /// The runs' wall-clock time summed over the seeds [s] (one thread each); 0 for a repeat.
    pub run_seconds: f64,
    /// The evaluation this one repeats (a design proposed again with the same seeds: the same
    /// runs, so not run again, and the same line but for this and its place).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repeat_of: Option<usize>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Infeasible,
}

impl Evaluation {
    /// The objective quantity's mean and error, when evaluated.
    pub fn quantity(&self, path: &str) -> Option<(f64, f64)> {
        let v = self.summary.get(path)?.as_f64()?;
        let e = self
            .summary
            .get(&format!("{path}_err"))
            .and_then(Value::as_f64)
            .unwrap_or(0.0);
        Some((v, e))
    }

    /// Whether this is the design of `parameters` run on `seeds`: the same runs, so the same
    /// line (what makes a design proposed again a repeat, and one design in a ranking).
    pub fn is_design(&self, parameters: &Map<String, Value>, seeds: &[u64]) -> bool {
        self.parameters == *parameters && self.seeds == seeds
    }
}

#[derive(Debug, thiserror::Error)]
#[error("evaluations file {path}: {reason}")]
pub struct EvaluationsError {
    pub path: String,
    pub reason: String,
}

/// Reads `path` (none yet: no lines) for study `id`, truncating a last line cut short.
pub fn read(path: &Path, id: &str) -> Result<Vec<Evaluation>, EvaluationsError> {
    read_lines(path, id, true)
}

/// Reads the whole lines of `path` without repairing it: what a shard that does not write the
/// file sees while the writer may be in the middle of a line.
pub fn read_whole_lines(path: &Path, id: &str) -> Result<Vec<Evaluation>, EvaluationsError> {
    read_lines(path, id, false)
}

fn read_lines(path: &Path, id: &str, repair: bool) -> Result<Vec<Evaluation>, EvaluationsError> {
    let p = path.display().to_string();
    let bad = |reason: String| EvaluationsError {
        path: p.clone(),
        reason,
    };
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(bad(e.to_string())),
    };
    let mut out = Vec::new();
    let mut good_end = 0;
    let lines: Vec<&[u8]> = bytes.split_inclusive(|&b| b == b'\n').collect();
    for (n, raw) in lines.iter().enumerate() {
        let parsed: Option<Evaluation> = std::str::from_utf8(raw)
            .ok()
            .and_then(|s| serde_json::from_str(s.trim()).ok());
        match parsed {
            Some(e) if raw.ends_with(b"\n") => {
                if e.study != id {
                    return Err(bad(format!(
                        "line {} belongs to study `{}`, not to this study `{id}` (the study file \
                         changed?): give another --out directory",
                        n + 1,
                        e.study
                    )));
                }
                if e.index != out.len() {
                    return Err(bad(format!(
                        "line {} has index {}, expected {}: the file is damaged",
                        n + 1,
                        e.index,
                        out.len()
                    )));
                }
                out.push(e);
                good_end += raw.len();
            }
            _ if n + 1 == lines.len() && !repair => {}
            _ if n + 1 == lines.len() => {
                eprintln!(
                    "warning: evaluations file {p}: the last line ({}) is incomplete, as a killed \
                     writer leaves it; it was removed and its design will be evaluated again",
                    n + 1
                );
                let f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(|e| bad(e.to_string()))?;
                f.set_len(good_end as u64).map_err(|e| bad(e.to_string()))?;
                f.sync_all().map_err(|e| bad(e.to_string()))?;
            }
            _ => {
                return Err(bad(format!(
                    "line {} is not a complete evaluation line; the file is damaged",
                    n + 1
                )))
            }
        }
    }
    Ok(out)
}

/// The evaluation lines, appended one synced line each.
pub fn appender(path: &Path) -> anyhow::Result<crate::sweep::results::Appender> {
    Ok(crate::sweep::results::Appender::open(path)?)
}
