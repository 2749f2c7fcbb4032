//! `import lammps`: the deck's band dump and log back into our crossings and summary.
//!
//! A crossing is the first dump frame in which a disk centre is beyond an outlet's line; its
//! time, position and velocity are interpolated linearly between that frame and the disk's last
//! frame inside. The dump interval K dt bounds the error: the time is exact for a disk moving
//! uniformly between the two frames and off by at most K dt otherwise (a collision between the
//! frames), and the velocity that decides "reached v" is read within K dt of the crossing
//! (see [`super::deck::dump_every`] for K). Then the crossings are cut at the protocol's stops
//! (`run.max_crossings`; the step at which fewer than `measure.min_pile` disks remain; `run.max_time`)
//! and measured by [`crate::compute::sensor::measure`], the same window rules as our runs.

use super::{deck, LammpsError};
use crate::compute::sensor::{self, Crossing, SpeedClass};
use crate::output::summary::Summary;
use crate::physics::Vec2;
use crate::protocol::{RunRecord, StopReason};
use crate::scenario::Scenario;
use serde::Serialize;
use std::collections::HashMap;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// What the log says about the run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LogInfo {
    /// Settling time [sqrt(d/g)] and steps.
    pub settle_time: f64,
    pub settle_steps: u64,
    /// Discharge time [sqrt(d/g)] and steps.
    pub discharge_time: f64,
    pub discharge_steps: u64,
    /// Sum of LAMMPS's "Loop time" over the runs [s].
    pub loop_seconds: f64,
    /// Sum over the runs of steps times atoms (atoms at the end of each run).
    pub particle_steps: u64,
    /// MPI processes.
    pub procs: u32,
}

/// How well the dump brackets the crossings.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DumpInfo {
    pub frames: usize,
    /// Steps between frames, and the same as a time [sqrt(d/g)]: the bound on the timing error.
    pub dump_every: u64,
    pub frame_interval: f64,
    /// Crossings whose disk had no earlier frame inside the band (taken at the first frame past
    /// the line, late by up to one frame interval).
    pub unbracketed: usize,
    /// Crossings interpolated across more than one frame interval.
    pub gapped: usize,
}

/// The imported run.
#[derive(Clone, Debug)]
pub struct Imported {
    pub scenario: Scenario,
    pub record: RunRecord,
    pub log: LogInfo,
    pub dump: DumpInfo,
}

fn import_err(msg: impl Into<String>) -> LammpsError {
    LammpsError::Import(msg.into())
}

fn io_err(path: &Path, e: std::io::Error) -> LammpsError {
    LammpsError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Reads the log's `beltsim:` lines and LAMMPS's loop timings.
pub fn parse_log(text: &str) -> Result<LogInfo, LammpsError> {
    let mut info = LogInfo::default();
    let (mut settled, mut done) = (false, false);
    let field = |line: &str, key: &str| -> Option<f64> {
        let mut it = line.split_whitespace();
        while let Some(w) = it.next() {
            if w == key {
                let next = if key == "t" { it.nth(1) } else { it.next() };
                return next.and_then(|x| x.parse().ok());
            }
        }
        None
    };
    for line in text.lines() {
        let l = line.trim();
        if l.starts_with("beltsim: NOT SETTLED") {
            return Err(import_err(format!("the LAMMPS run did not settle: {l}")));
        } else if l.starts_with("beltsim: settled") {
            info.settle_time = field(l, "t").unwrap_or(f64::NAN);
            info.settle_steps = field(l, "steps").unwrap_or(0.0) as u64;
            settled = true;
        } else if l.starts_with("beltsim: done") {
            info.discharge_time = field(l, "t").unwrap_or(f64::NAN);
            info.discharge_steps = field(l, "steps").unwrap_or(0.0) as u64;
            done = true;
        } else if let Some(rest) = l.strip_prefix("Loop time of ") {
            // "Loop time of T on P procs for S steps with N atoms"
            let w: Vec<&str> = rest.split_whitespace().collect();
            if w.len() >= 9 {
                let t: f64 = w[0].parse().unwrap_or(0.0);
                let p: u32 = w[2].parse().unwrap_or(1);
                let steps: u64 = w[5].parse().unwrap_or(0);
                let atoms: u64 = w[8].parse().unwrap_or(0);
                info.loop_seconds += t;
                info.particle_steps += steps * atoms;
                info.procs = p;
            }
        }
    }
    if !settled {
        return Err(import_err(
            "the log has no `beltsim: settled` line: the run did not get past settling (or this is not a beltsim deck's log)",
        ));
    }
    if !done {
        return Err(import_err(
            "the log has no `beltsim: done` line: the discharge did not finish (killed, or an error: see the end of the log)",
        ));
    }
    Ok(info)
}

/// One disk in one dump frame.
#[derive(Clone, Copy, Debug)]
struct Seen {
    frame: usize,
    t: f64,
    p: Vec2,
    v: Vec2,
    diameter: f64,
}

/// One atom row of a LAMMPS text dump with (at least) the columns `id x y vx vy`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DumpRow {
    /// LAMMPS's atom id (ours + 1 in an exported deck).
    pub id: u32,
    pub p: Vec2,
    pub v: Vec2,
    /// [d]; d when the dump has no `diameter` column.
    pub diameter: f64,
}

/// Reads a LAMMPS text dump (`dump custom` or `write_dump`, columns `id x y vx vy` and optionally
/// `diameter`, in any order)
/// frame by frame, calling `frame(step, rows)` for each in file order. Timesteps must increase.
/// Returns the smallest interval between two frames, in steps (0 for a single frame).
pub fn read_dump(
    reader: impl BufRead,
    mut frame: impl FnMut(u64, &[DumpRow]),
) -> Result<u64, LammpsError> {
    let mut lines = reader.lines().enumerate();
    let mut need = |what: &str| -> Result<(usize, String), LammpsError> {
        match lines.next() {
            Some((k, Ok(l))) => Ok((k + 1, l)),
            Some((k, Err(e))) => Err(import_err(format!("dump line {}: {e}", k + 1))),
            None => Err(import_err(format!("dump ends early, expected {what}"))),
        }
    };
    let mut prev_step: Option<u64> = None;
    let mut every = 0u64;
    let mut rows: Vec<DumpRow> = Vec::new();
    while let Ok((ln, head)) = need("ITEM: TIMESTEP") {
        if head.trim().is_empty() {
            continue;
        }
        if head.trim() != "ITEM: TIMESTEP" {
            return Err(import_err(format!(
                "dump line {ln}: expected `ITEM: TIMESTEP`, found `{head}`"
            )));
        }
        let (ln, step) = need("the timestep")?;
        let step: u64 = step
            .trim()
            .parse()
            .map_err(|_| import_err(format!("dump line {ln}: bad timestep `{step}`")))?;
        if let Some(p) = prev_step {
            if step <= p {
                return Err(import_err(format!(
                    "dump line {ln}: timestep {step} after {p} (two runs appended to one file?)"
                )));
            }
            every = if every == 0 {
                step - p
            } else {
                every.min(step - p)
            };
        }
        prev_step = Some(step);
        let _ = need("ITEM: NUMBER OF ATOMS")?;
        let (ln, count) = need("the number of atoms")?;
        let count: usize = count
            .trim()
            .parse()
            .map_err(|_| import_err(format!("dump line {ln}: bad atom count `{count}`")))?;
        for _ in 0..4 {
            let _ = need("the box bounds")?;
        }
        let (ln, cols) = need("ITEM: ATOMS")?;
        let names: Vec<&str> = cols
            .trim()
            .strip_prefix("ITEM: ATOMS")
            .ok_or_else(|| import_err(format!("dump line {ln}: expected `ITEM: ATOMS ...`")))?
            .split_whitespace()
            .collect();
        let col = |n: &str| {
            names.iter().position(|c| *c == n).ok_or_else(|| {
                import_err(format!(
                    "dump line {ln}: no `{n}` column (the deck dumps id x y vx vy)"
                ))
            })
        };
        let (ci, cx, cy, cvx, cvy) = (col("id")?, col("x")?, col("y")?, col("vx")?, col("vy")?);
        let cd = col("diameter").ok();
        rows.clear();
        for _ in 0..count {
            let (ln, row) = need("an atom row")?;
            let w: Vec<&str> = row.split_whitespace().collect();
            let num = |c: usize| -> Result<f64, LammpsError> {
                w.get(c)
                    .and_then(|x| x.parse().ok())
                    .ok_or_else(|| import_err(format!("dump line {ln}: bad row `{row}`")))
            };
            rows.push(DumpRow {
                id: num(ci)? as u32,
                p: Vec2::new(num(cx)?, num(cy)?),
                v: Vec2::new(num(cvx)?, num(cvy)?),
                diameter: match cd {
                    Some(c) => num(c)?,
                    None => crate::physics::units::DIAMETER,
                },
            });
        }
        frame(step, &rows);
    }
    Ok(every)
}

/// Reads the band dump and returns the crossings in time order, with `pile` set as our sensor
/// does (disks not yet across, in a discharge: N minus the crossings so far).
pub fn crossings_from_dump(
    reader: impl BufRead,
    s: &Scenario,
) -> Result<(Vec<Crossing>, DumpInfo), LammpsError> {
    let geo = s.geometry();
    let dt = s.time.dt;
    let mut info = DumpInfo::default();
    let mut last_inside: HashMap<u32, Seen> = HashMap::new();
    let mut crossed: std::collections::HashSet<u32> = std::collections::HashSet::new();
    let mut out: Vec<Crossing> = Vec::new();
    let mut frame = 0usize;
    info.dump_every = read_dump(reader, |step, rows| {
        let t = step as f64 * dt;
        for row in rows {
            let (id, seen) = (
                row.id,
                Seen {
                    frame,
                    t,
                    p: row.p,
                    v: row.v,
                    diameter: row.diameter,
                },
            );
            if crossed.contains(&id) {
                continue;
            }
            let Some(outlet) = geo.crossed_outlet(seen.p) else {
                last_inside.insert(id, seen);
                continue;
            };
            crossed.insert(id);
            let (t, p, v) = match last_inside.remove(&id) {
                Some(a) => {
                    if a.frame + 1 != frame {
                        info.gapped += 1;
                    }
                    let e = &geo.outlets[outlet];
                    let (s0, s1) = (e.side(a.p), e.side(seen.p));
                    let f = if s0 > s1 { s0 / (s0 - s1) } else { 1.0 };
                    (
                        a.t + f * (seen.t - a.t),
                        a.p + (seen.p - a.p) * f,
                        a.v + (seen.v - a.v) * f,
                    )
                }
                None => {
                    info.unbracketed += 1;
                    (seen.t, seen.p, seen.v)
                }
            };
            out.push(Crossing {
                t,
                // LAMMPS ids are ours + 1 (the data file's).
                id: id - 1,
                outlet,
                x: p.x,
                y: p.y,
                vx: v.x,
                vy: v.y,
                class: SpeedClass::of(
                    v.dot(&geo.belt_direction),
                    s.belt.velocity,
                    s.measure.belt_velocity_tolerance,
                ),
                pile: 0,
                diameter: seen.diameter,
            });
        }
        frame += 1;
    })?;
    info.frames = frame;
    info.frame_interval = info.dump_every as f64 * dt;
    out.sort_by(|a, b| a.t.total_cmp(&b.t));
    let n = s.disks.count as usize;
    for (k, c) in out.iter_mut().enumerate() {
        c.pile = n.saturating_sub(k + 1) as u32;
    }
    Ok((out, info))
}

/// Cuts the crossings where our protocol would have stopped, and says why it stopped.
pub fn apply_stops(s: &Scenario, crossings: &mut Vec<Crossing>) -> StopReason {
    crossings.retain(|c| c.t <= s.run.max_time);
    if let Some(m) = s.run.max_crossings {
        if crossings.len() >= m as usize {
            // Our protocol stops at the step of the m-th crossing: fewer than min_pile cannot
            // have come first unless it did at or before it, which the next cut catches.
            crossings.truncate(m as usize);
        }
    }
    if let Some(k) = crossings.iter().position(|c| c.pile < s.measure.min_pile) {
        let t = crossings[k].t;
        // Everything recorded in the same step as the crossing that emptied the pile counts.
        let end = crossings
            .iter()
            .rposition(|c| c.t <= t + 0.5 * s.time.dt)
            .unwrap_or(k);
        crossings.truncate(end + 1);
        if s.run
            .max_crossings
            .is_some_and(|m| crossings.len() >= m as usize)
        {
            return StopReason::MaxExits;
        }
        return StopReason::PileExhausted;
    }
    if s.run
        .max_crossings
        .is_some_and(|m| crossings.len() >= m as usize)
    {
        StopReason::MaxExits
    } else {
        StopReason::MaxTime
    }
}

/// psi_6 of the settled pack the deck wrote before opening ([`deck::SETTLED`]); None for a run
/// exported before the deck wrote it.
fn settled_psi_6(dir: &Path) -> Result<Option<f64>, LammpsError> {
    let path = dir.join(deck::SETTLED);
    let Ok(f) = std::fs::File::open(&path) else {
        return Ok(None);
    };
    let (mut pos, mut radius) = (Vec::new(), Vec::new());
    read_dump(std::io::BufReader::new(f), |_, rows| {
        pos = rows.iter().map(|r| r.p).collect();
        radius = rows.iter().map(|r| 0.5 * r.diameter).collect();
    })?;
    Ok(Some(crate::compute::psi6::psi_6(&pos, &radius).0))
}

/// The run directory and the dump of `path` (the directory itself, its dump, or its log).
fn locate(path: &Path) -> (PathBuf, PathBuf) {
    if path.is_dir() {
        return (path.to_path_buf(), path.join(deck::DUMP));
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let is_log = path
        .file_name()
        .is_some_and(|n| n.to_string_lossy().starts_with("log"));
    let dump = if is_log {
        dir.join(deck::DUMP)
    } else {
        path.to_path_buf()
    };
    (dir, dump)
}

/// Imports a finished LAMMPS run of an exported deck: `path` is its directory, its dump or its
/// log; `scenario.json` and `log.lammps` are read from the same directory.
pub fn import(path: &Path) -> Result<Imported, LammpsError> {
    let (dir, dump_path) = locate(path);
    let scen_path = dir.join(deck::SCENARIO);
    let scenario = Scenario::load(Some(&scen_path), &[]).map_err(|e| {
        import_err(format!(
            "{e} (an exported deck's directory holds {})",
            deck::SCENARIO
        ))
    })?;
    let log_path = dir.join(deck::LOG);
    let log_text = std::fs::read_to_string(&log_path).map_err(|e| io_err(&log_path, e))?;
    let log = parse_log(&log_text)?;
    let f = std::fs::File::open(&dump_path).map_err(|e| io_err(&dump_path, e))?;
    let (mut crossings, dump) = crossings_from_dump(std::io::BufReader::new(f), &scenario)?;
    let stop = apply_stops(&scenario, &mut crossings);
    let measurement = sensor::measure_with(&crossings, &scenario.measure)
        .map_err(|e| import_err(e.to_string()))?;
    let record = RunRecord {
        engine: crate::engine::Simulator::Lammps,
        measurement: Some(measurement),
        crossings,
        stop,
        settle_time: log.settle_time,
        discharge_time: log.discharge_time,
        steps: log.settle_steps + log.discharge_steps,
        particle_steps: log.particle_steps,
        wall_seconds: log.loop_seconds,
        timed_particle_steps: log.particle_steps,
        psi_6: settled_psi_6(&dir)?,
        avalanches: None,
    };
    Ok(Imported {
        scenario,
        record,
        log,
        dump,
    })
}

impl Imported {
    /// The summary, of the same shape as `run`'s, with a `lammps` section (log and dump facts).
    pub fn summary_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(Summary::new(&self.scenario, &self.record))
            .expect("a summary serializes");
        v["lammps"] = serde_json::json!({ "log": self.log, "dump": self.dump });
        v
    }

    /// Writes crossings.csv, flow.csv and summary.json (last) into `dir`, atomically.
    pub fn write(&self, dir: &Path) -> Result<(), LammpsError> {
        use crate::files::write_atomic;
        use crate::output::summary;
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        let put = |name: &str, bytes: &[u8]| {
            let p = dir.join(name);
            write_atomic(&p, bytes).map_err(|e| io_err(&p, e))
        };
        put(
            "crossings.csv",
            summary::crossings_csv(&self.record.crossings).as_bytes(),
        )?;
        put(
            "flow.csv",
            summary::flow_csv(&self.record.crossings).as_bytes(),
        )?;
        put(
            "summary.json",
            serde_json::to_string_pretty(&self.summary_json())
                .expect("json")
                .as_bytes(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario() -> Scenario {
        Scenario::from_json_str(
            "{}",
            "test",
            &[
                "disks.count=5".into(),
                "belt.velocity=1".into(),
                "measure.min_pile=2".into(),
            ],
        )
        .unwrap()
    }

    #[test]
    fn a_uniform_crossing_is_interpolated_to_the_exact_time_and_velocity() {
        // Disk 1 moves at vy = -1: y = 0.04 at t = 0.01 (step 100), y = -0.06 at t = 0.11.
        let dump = "ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff pp\n-13 13\n-8 50\n-0.5 0.5\nITEM: ATOMS id x y vx vy\n1 0.3 0.04 0 -1\n\
ITEM: TIMESTEP\n1100\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff pp\n-13 13\n-8 50\n-0.5 0.5\nITEM: ATOMS id x y vx vy\n1 0.3 -0.06 0 -1\n";
        let (c, info) = crossings_from_dump(dump.as_bytes(), &scenario()).unwrap();
        assert_eq!(c.len(), 1);
        // y = 0 is reached 0.04 after t = 0.01, at t = 0.05.
        assert!((c[0].t - 0.05).abs() < 1e-12, "{}", c[0].t);
        assert!(c[0].y.abs() < 1e-12 && c[0].id == 0 && c[0].pile == 4);
        assert_eq!(c[0].class, SpeedClass::At);
        assert_eq!(
            (info.frames, info.dump_every, info.unbracketed),
            (2, 1000, 0)
        );
    }

    #[test]
    fn a_log_without_its_end_is_an_error_naming_the_missing_line() {
        let e = parse_log("beltsim: settled t = 12.3 steps 123000 ke_per_disk 1e-7\n").unwrap_err();
        assert!(e.to_string().contains("beltsim: done"), "{e}");
        let ok = parse_log(
            "beltsim: settled t = 12.3 steps 123000 ke_per_disk 1e-7\n\
             Loop time of 2.5 on 1 procs for 1000 steps with 300 atoms\n\
             beltsim: done t = 4.5 steps 45000 pile 99 exits 201\n",
        )
        .unwrap();
        assert_eq!(
            (ok.settle_steps, ok.discharge_steps, ok.particle_steps),
            (123000, 45000, 300000)
        );
        assert!((ok.settle_time - 12.3).abs() < 1e-12 && (ok.loop_seconds - 2.5).abs() < 1e-12);
    }
}
