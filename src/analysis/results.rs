//! Reading sweep results: JSON lines, one finished point per line,
//! `{"sweep": ..., "index": ..., "point": {...}, "summary": <Summary>}`.

use crate::compute::sensor::FlowMeasurement;
use crate::engine::Simulator;
use crate::output::summary::System;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The part of a run's [`Summary`](crate::output::summary::Summary) the analysis reads back:
/// the same types the summary is made of (the other fields are ignored).
#[derive(Clone, Debug, Deserialize)]
pub struct RunResult {
    pub engine: Simulator,
    #[serde(flatten)]
    pub flow: FlowMeasurement,
    #[serde(flatten)]
    pub system: System,
}

/// A results line ([`crate::sweep::results::ResultLine`]) as read back: only its summary matters here.
#[derive(Clone, Debug, Deserialize)]
struct Line {
    summary: RunResult,
}

/// One result line with where it came from.
#[derive(Clone, Debug)]
pub struct Record {
    pub file: PathBuf,
    pub line: usize,
    pub result: RunResult,
}

#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The reason is the operating system's message alone: as the error's source too it would
    /// be printed twice in a chain of causes.
    #[error("cannot read {file}: {reason}")]
    Io { file: PathBuf, reason: String },
    #[error("{file}:{line}: {what}")]
    Line {
        file: PathBuf,
        line: usize,
        what: String,
    },
}

/// Parses one results file's text; `file` only names it in errors.
pub fn parse_results(file: &Path, text: &str) -> Result<Vec<Record>, ReadError> {
    let mut out = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let err = |what: String| ReadError::Line {
            file: file.to_path_buf(),
            line,
            what,
        };
        if raw.trim().is_empty() {
            return Err(err("blank line (expected one JSON object per line)".into()));
        }
        let parsed: Line = serde_json::from_str(raw).map_err(|e| {
            let no_window = raw.contains("\"avalanches\":") && !raw.contains("\"flow_rate\":");
            err(match no_window {
                true => "an avalanche run that ended before its steady window filled has no flow rate: read its avalanches with analyze --avalanches".into(),
                false => format!("not a results line ({e})"),
            })
        })?;
        let (r, m) = (&parsed.summary.system, &parsed.summary.flow);
        for (name, x) in [
            ("aperture", r.aperture),
            ("belt_friction", r.belt_friction),
            ("belt_velocity", r.belt_velocity),
            ("flow_rate", m.flow_rate),
            ("flow_rate_err", m.flow_rate_err),
            ("p_belt_velocity", m.p_belt_velocity),
        ] {
            if !x.is_finite() {
                return Err(err(format!("summary.{name} is not a finite number")));
            }
        }
        if r.belt_velocity <= 0.0 || r.aperture <= 0.0 || r.belt_friction <= 0.0 {
            return Err(err(
                "summary.belt_velocity, aperture and belt_friction must be positive".into(),
            ));
        }
        // No run writes these: a window's Q counts crossings over a time, its error is a spread
        // of batch rates (0 would weigh the point infinitely in a fit), P is a fraction.
        let corrupt = |name: &str, x: f64, allowed: &str| {
            err(format!(
                "summary.{name} = {}: {allowed} (a results file that was edited or damaged?)",
                crate::files::number(x)
            ))
        };
        if m.flow_rate < 0.0 {
            return Err(corrupt(
                "flow_rate",
                m.flow_rate,
                "a flow rate is at least 0",
            ));
        }
        if m.flow_rate_err <= 0.0 {
            return Err(corrupt(
                "flow_rate_err",
                m.flow_rate_err,
                "an error of Q is above 0",
            ));
        }
        if !(0.0..=1.0).contains(&m.p_belt_velocity) {
            return Err(corrupt(
                "p_belt_velocity",
                m.p_belt_velocity,
                "a fraction is in [0, 1]",
            ));
        }
        out.push(Record {
            file: file.to_path_buf(),
            line,
            result: parsed.summary,
        });
    }
    Ok(out)
}

/// Reads every results file, in order.
pub fn read_results(files: &[PathBuf]) -> Result<Vec<Record>, ReadError> {
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(f).map_err(|e| ReadError::Io {
            file: f.clone(),
            reason: match e.kind() {
                std::io::ErrorKind::NotFound => "no such file".into(),
                _ => crate::draw::os_words(&e.to_string()),
            },
        })?;
        out.extend(parse_results(f, &text)?);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"{"sweep":"s","index":0,"point":{"belt.velocity":0.5},"summary":{"engine":"reference","flow_rate":2.0,"flow_rate_err":0.1,"p_belt_velocity":0.8,"p_slower":0.2,"p_at":0.7,"p_faster":0.1,"exits":600,"window_exits":550,"steady_window":[10.0,100.0],"pile_window":[950,400],"disks":1000,"belt_velocity":0.5,"belt_friction":0.5,"aperture":8.0,"seed":1,"extra":{"ignored":true}}}"#;

    #[test]
    fn parses_a_line_and_names_bad_lines() {
        let r = parse_results(Path::new("a.jsonl"), GOOD).unwrap();
        assert_eq!(r.len(), 1);
        assert_eq!(r[0].result.flow.flow_rate, 2.0);
        let text = format!("{GOOD}\n\n{GOOD}\n");
        let e = parse_results(Path::new("a.jsonl"), &text).unwrap_err();
        assert!(e.to_string().starts_with("a.jsonl:2: blank line"), "{e}");
        let text = format!("{GOOD}\n{GOOD}\n{{\"sweep\":\"s\",\"ind");
        let e = parse_results(Path::new("b.jsonl"), &text).unwrap_err();
        assert!(
            e.to_string().starts_with("b.jsonl:3: not a results line"),
            "{e}"
        );
    }

    #[test]
    fn values_no_run_writes_are_refused_by_file_line_and_field() {
        for (field, bad) in [
            ("\"flow_rate\":2.0", "\"flow_rate\":-2.0"),
            ("\"flow_rate_err\":0.1", "\"flow_rate_err\":0"),
            ("\"flow_rate_err\":0.1", "\"flow_rate_err\":-0.1"),
            ("\"p_belt_velocity\":0.8", "\"p_belt_velocity\":1.5"),
        ] {
            let line = GOOD.replace(field, bad);
            assert_ne!(line, GOOD);
            let text = format!("{GOOD}\n{line}\n");
            let e = parse_results(Path::new("c.jsonl"), &text)
                .unwrap_err()
                .to_string();
            let name = bad.split('"').nth(1).unwrap();
            let value = bad.rsplit(':').next().unwrap().trim_end_matches(".0");
            let head = format!("c.jsonl:2: summary.{name} = {value}:");
            assert!(e.starts_with(&head), "{e} (wanted {head})");
        }
        let zero_q = GOOD.replace("\"flow_rate\":2.0", "\"flow_rate\":0.0");
        assert!(parse_results(Path::new("c.jsonl"), &zero_q).is_ok());
    }
}
