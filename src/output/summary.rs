//! The summary of one run (what `--json` prints and `summary.json` holds) and its CSV records.

use crate::compute::avalanches::{self, AvalancheSummary};
use crate::compute::sensor::Crossing;
use crate::compute::sensor::{ClassFlow, FlowMeasurement, OutletFlow};
use crate::engine::Simulator;
use crate::protocol::{RunRecord, StopReason};
use crate::scenario::Scenario;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The units of every quantity in the summary.
#[derive(Clone, Debug, Serialize)]
pub struct Units {
    pub length: &'static str,
    pub time: &'static str,
    pub velocity: &'static str,
    pub flow_rate: &'static str,
}

const UNITS: Units = Units {
    length: "d",
    time: "sqrt(d/g)",
    velocity: "sqrt(d g)",
    flow_rate: "disks per sqrt(d/g)",
};

/// The system a run simulated, in the summary's words (what the analysis groups by).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct System {
    pub disks: u32,
    /// [sqrt(d g)]
    pub belt_velocity: f64,
    pub belt_friction: f64,
    /// [d]
    pub aperture: f64,
    pub seed: u64,
}

/// The summary of one run: what `run --json` prints, `summary.json` holds and each results line
/// of a sweep carries. One record from the sensor on: the measurement is flattened into it.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub engine: Simulator,
    /// Absent (its keys left out) only for an avalanche run that ended before its steady
    /// window filled.
    #[serde(flatten)]
    pub flow: Option<FlowMeasurement>,
    /// Q ± error of each outlet, by the outlet's name (empty without a steady window).
    pub flow_per_outlet: BTreeMap<String, OutletFlow>,
    /// Q ± error and P of each size class (`small`, `large`) of a bidisperse run.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub size_classes: BTreeMap<String, ClassFlow>,
    /// The crystalline order of the settled pack, the mean |psi_6| (1: triangular lattice; see
    /// `crate::compute::psi6`), when known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub psi_6: Option<f64>,
    /// The avalanches' statistics, in `run.mode = "avalanches"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub avalanches: Option<AvalancheSummary>,
    pub stop: StopReason,
    /// The engine that settled the pack (`settle.engine`; LAMMPS for an imported run).
    pub settle_engine: Simulator,
    pub settle_time: f64,
    pub discharge_time: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
    #[serde(flatten)]
    pub system: System,
    pub units: Units,
    /// The numbers in SI when the scenario states its physical units (`units`), else absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub si: Option<super::si::SiValues>,
    pub scenario: Scenario,
}

impl Summary {
    pub fn new(s: &Scenario, r: &RunRecord) -> Self {
        let flow_per_outlet = match &r.measurement {
            Some(m) => s
                .geometry()
                .outlets
                .iter()
                .enumerate()
                .map(|(k, e)| {
                    (
                        e.name.clone(),
                        m.per_outlet.get(k).cloned().unwrap_or_default(),
                    )
                })
                .collect(),
            None => BTreeMap::new(),
        };
        let size_classes = crate::compute::sensor::measure_classes(&r.crossings, &s.measure, |d| {
            s.disks.size.class_of(d)
        });
        Summary {
            engine: r.engine,
            flow: r.measurement.clone(),
            flow_per_outlet,
            size_classes,
            psi_6: r.psi_6,
            avalanches: r.avalanches.as_deref().map(avalanches::summarize),
            stop: r.stop,
            settle_engine: match r.engine {
                Simulator::Lammps => Simulator::Lammps,
                _ => s.settle.engine.into(),
            },
            settle_time: r.settle_time,
            discharge_time: r.discharge_time,
            steps: r.steps,
            wall_seconds: r.wall_seconds,
            particle_steps_per_second: r.timed_particle_steps as f64 / r.wall_seconds.max(1e-9),
            system: System {
                disks: s.disks.count,
                belt_velocity: s.belt.velocity,
                belt_friction: s.belt.friction,
                aperture: s.barrier.aperture,
                seed: s.seed,
            },
            units: UNITS,
            si: super::si::si_values(s, r),
            scenario: s.clone(),
        }
    }

    /// A readable summary, every number with its unit.
    pub fn to_text(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(o, "engine            {}", self.engine);
        let y = &self.system;
        let _ = writeln!(
            o,
            "system            N = {} disks, A = {} d, mu = {}, v = {} sqrt(d g), seed {}",
            y.disks, y.aperture, y.belt_friction, y.belt_velocity, y.seed
        );
        match &self.flow {
            Some(m) => o.push_str(&self.flow_text(m)),
            None => o.push_str(
                "flow rate Q       none: the run ended before its steady window filled\n",
            ),
        }
        if let Some(p) = self.psi_6 {
            let _ = writeln!(
                o,
                "pack order        psi_6 = {p:.3} (1: triangular lattice)"
            );
        }
        if let Some(a) = &self.avalanches {
            o.push_str(&avalanche_text(a));
        }
        let _ = match &self.flow {
            Some(m) => writeln!(
                o,
                "crossings         {} (stopped: {})",
                m.crossings, self.stop
            ),
            None => writeln!(o, "stopped           {}", self.stop),
        };
        let _ = writeln!(
            o,
            "settling          {:.2} sqrt(d/g) on the {} engine; discharge {:.2} sqrt(d/g)",
            self.settle_time, self.settle_engine, self.discharge_time
        );
        let _ = writeln!(
            o,
            "cost              {} steps in {:.2} s wall, {:.3e} particle-steps/s",
            self.steps, self.wall_seconds, self.particle_steps_per_second
        );
        if let Some(si) = &self.si {
            o.push_str(&si.text());
        }
        o
    }

    /// The lines of Q, P and the steady window.
    fn flow_text(&self, m: &FlowMeasurement) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "flow rate Q       {:.4} ± {:.4} disks per sqrt(d/g)",
            m.flow_rate, m.flow_rate_err
        );
        if self.flow_per_outlet.len() > 1 {
            for (name, f) in &self.flow_per_outlet {
                let _ = writeln!(
                    o,
                    "  outlet {name:<10} {:.4} ± {:.4} disks per sqrt(d/g)",
                    f.flow_rate, f.flow_rate_err
                );
            }
        }
        let _ = writeln!(
            o,
            "P (reached v)     {:.3}   (slower {:.3}, at {:.3}, faster {:.3})",
            m.p_belt_velocity, m.p_slower, m.p_at, m.p_faster
        );
        for (name, c) in &self.size_classes {
            let _ = writeln!(
                o,
                "  {name:<5} disks     d = {} d: Q {:.4} ± {:.4} disks per sqrt(d/g), P {:.3}",
                c.diameter, c.flow_rate, c.flow_rate_err, c.p_belt_velocity
            );
        }
        let _ = writeln!(
            o,
            "steady window     t = {:.2} .. {:.2} sqrt(d/g), {} crossings, pile {} -> {} disks",
            m.steady_window[0],
            m.steady_window[1],
            m.window_crossings,
            m.pile_window[0],
            m.pile_window[1]
        );
        o
    }
}

/// The avalanches' lines of the readable summary.
fn avalanche_text(a: &AvalancheSummary) -> String {
    let num = |x: Option<f64>, digits: usize| x.map_or("–".into(), |v| format!("{v:.digits$}"));
    format!(
        "avalanches        {} after a perturbation ({} retries): <s> = {} ± {} disks, std {} disks\n\
         tail              λ = {} ± {} per disk (sizes >= {}); clog probability {} per disk\n\
         arches            {} found, {} disks on average, span {} d, height {} d\n",
        a.count,
        a.retries,
        num(a.mean_size, 2),
        num(a.mean_size_err, 2),
        num(a.std_size, 2),
        num(a.tail_rate, 4),
        num(a.tail_rate_err, 4),
        a.tail_threshold.map_or("–".into(), |t| t.to_string()),
        num(a.clog_probability, 4),
        a.arches,
        num(a.mean_arch_disks, 2),
        num(a.mean_arch_span, 2),
        num(a.mean_arch_height, 2),
    )
}

/// `crossings.csv`: one row per crossing, every number in its shortest round-trip form (equal
/// text is equal bits, so [`parse_crossings_csv`] gives back the very record). `outlet` and `y`
/// came last, after the file had its first columns.
pub fn crossings_csv(crossings: &[Crossing]) -> String {
    let mut o = String::from("t,id,x,vx,vy,at_belt_velocity,class,pile,diameter,outlet,y\n");
    for c in crossings {
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{},{},{},{}",
            c.t,
            c.id,
            c.x,
            c.vx,
            c.vy,
            c.class.reached_belt_velocity() as u8,
            c.class.name(),
            c.pile,
            c.diameter,
            c.outlet,
            c.y
        );
    }
    o
}

/// Reads a `crossings.csv` back (columns found by name; `at_belt_velocity` is implied by
/// `class`). An error names the line and the column.
pub fn parse_crossings_csv(text: &str) -> Result<Vec<Crossing>, String> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or("empty file: no header line")?
        .split(',')
        .collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("no column `{name}` (written before it existed?)"))
    };
    let [t, id, outlet, x, y, vx, vy, class, pile, diameter] = [
        "t", "id", "outlet", "x", "y", "vx", "vy", "class", "pile", "diameter",
    ]
    .map(col);
    let (t, id, outlet, x, y) = (t?, id?, outlet?, x?, y?);
    let (vx, vy, class, pile, diameter) = (vx?, vy?, class?, pile?, diameter?);
    lines
        .enumerate()
        .map(|(n, line)| {
            let f: Vec<&str> = line.split(',').collect();
            let at = |k: usize, name: &str| {
                f.get(k)
                    .copied()
                    .ok_or_else(|| format!("line {}: no `{name}` field", n + 2))
            };
            fn num<T: std::str::FromStr>(s: &str, n: usize, name: &str) -> Result<T, String> {
                s.parse()
                    .map_err(|_| format!("line {}: `{name}` = `{s}` is not a number", n + 2))
            }
            let cls = at(class, "class")?;
            Ok(Crossing {
                t: num(at(t, "t")?, n, "t")?,
                id: num(at(id, "id")?, n, "id")?,
                outlet: num(at(outlet, "outlet")?, n, "outlet")?,
                x: num(at(x, "x")?, n, "x")?,
                y: num(at(y, "y")?, n, "y")?,
                vx: num(at(vx, "vx")?, n, "vx")?,
                vy: num(at(vy, "vy")?, n, "vy")?,
                class: crate::compute::sensor::SpeedClass::from_name(cls).ok_or_else(|| {
                    format!(
                        "line {}: `class` = `{cls}`: expected slower, at or faster",
                        n + 2
                    )
                })?,
                pile: num(at(pile, "pile")?, n, "pile")?,
                diameter: num(at(diameter, "diameter")?, n, "diameter")?,
            })
        })
        .collect()
}

/// `flow.csv`: cumulative crossings against time (the column keeps its name, `exits`).
pub fn flow_csv(crossings: &[Crossing]) -> String {
    let mut o = String::from("t,exits\n");
    for (k, c) in crossings.iter().enumerate() {
        let _ = writeln!(o, "{},{}", c.t, k + 1);
    }
    o
}

/// Writes a run's records into `dir`: `crossings.csv`, `flow.csv`, in avalanches mode
/// `avalanches.csv` and the arches' picture `arches.svg`, then `summary.json` (each atomically,
/// the summary last: a directory without it holds no finished run).
pub fn write_run(
    dir: &std::path::Path,
    record: &RunRecord,
    summary: &Summary,
) -> anyhow::Result<()> {
    use crate::files::write_atomic;
    let crossings = &record.crossings;
    write_atomic(
        &dir.join("crossings.csv"),
        crossings_csv(crossings).as_bytes(),
    )?;
    if let Some(list) = &record.avalanches {
        write_atomic(
            &dir.join("avalanches.csv"),
            avalanches::csv(list).as_bytes(),
        )?;
        let svg = crate::draw::arches::gallery_svg(&summary.scenario, list)?;
        write_atomic(&dir.join("arches.svg"), svg.as_bytes())?;
    }
    write_atomic(&dir.join("flow.csv"), flow_csv(crossings).as_bytes())?;
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(summary)?.as_bytes(),
    )?;
    Ok(())
}

/// The end of a run: its records written into `out` (when given), its summary printed on
/// stdout, as text or as one JSON object.
pub fn report(
    s: &Scenario,
    record: &RunRecord,
    out: Option<&std::path::Path>,
    json: bool,
) -> anyhow::Result<()> {
    use anyhow::Context;
    let summary = Summary::new(s, record);
    if let Some(dir) = out {
        write_run(dir, record, &summary)
            .with_context(|| format!("cannot write the results into --out {}", dir.display()))?;
    }
    if json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        print!("{}", summary.to_text());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(stop: StopReason) -> RunRecord {
        let measurement = serde_json::from_value(serde_json::json!({
            "flow_rate": 2.0, "flow_rate_err": 0.1, "p_belt_velocity": 0.8, "p_slower": 0.2,
            "p_at": 0.7, "p_faster": 0.1, "exits": 600, "window_exits": 550,
            "steady_window": [10.0, 100.0], "pile_window": [950, 400]
        }))
        .unwrap();
        RunRecord {
            engine: Simulator::Reference,
            measurement,
            crossings: Vec::new(),
            stop,
            settle_time: 1.0,
            discharge_time: 2.0,
            steps: 3,
            particle_steps: 4,
            wall_seconds: 5.0,
            timed_particle_steps: 4,
            psi_6: None,
            avalanches: None,
        }
    }

    #[test]
    fn the_text_names_the_stop_as_the_json_does() {
        let s = Scenario::default();
        for stop in [
            StopReason::MaxExits,
            StopReason::MaxTime,
            StopReason::PileExhausted,
            StopReason::Clogged,
        ] {
            let summary = Summary::new(&s, &record(stop));
            let json = serde_json::to_value(&summary).unwrap();
            let name = json["stop"].as_str().unwrap().to_string();
            assert_eq!(stop.to_string(), name);
            let text = summary.to_text();
            assert!(text.contains(&format!("(stopped: {name})")), "{text}");
            assert!(!text.contains(&format!("{stop:?}")), "{text}");
        }
    }
}
