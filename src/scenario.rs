//! The scenario: every parameter of one run, read from JSON, overridden by `--set`, validated.
//!
//! The embedded default is the paper's system (`configs/paper.json` is the same file). A config
//! file need only name the keys it changes; unknown keys are refused with their dotted path.

use crate::output::number;
use crate::physics::{units, BeltLaw, BeltSpin, ContactLaw};
use crate::sizes::SizeDistribution;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// The paper's system, as embedded in the binary.
pub const PAPER_JSON: &str = include_str!("../configs/paper.json");

/// A config error: always names the key, the value and what is allowed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ConfigError {
    #[error("config: cannot read {path}: {reason}")]
    Read { path: String, reason: String },
    #[error("config: malformed JSON in {source_name}: {reason}")]
    Malformed { source_name: String, reason: String },
    #[error("config key `{key}`: {reason}")]
    Invalid { key: String, reason: String },
    #[error("config key `{key}` = {value}: out of range, allowed {allowed}")]
    OutOfRange {
        key: String,
        value: String,
        allowed: String,
    },
    #[error("--set `{arg}`: expected KEY=VALUE with a dotted key such as belt.velocity=2")]
    SetSyntax { arg: String },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Seed of the random placement.
    pub seed: u64,
    pub disks: Disks,
    pub belt: Belt,
    pub barrier: Barrier,
    pub frame: Frame,
    /// The contact law (disk–disk and disk–wall) with its options: the one struct the engines use.
    pub contact: ContactLaw,
    pub time: Time,
    pub settle: Settle,
    pub run: Run,
    pub measure: Measure,
    pub neighbor: Neighbor,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Disks {
    /// Number of disks N.
    pub count: u32,
    /// The size distribution (`crate::sizes`). Left out of the serialized scenario when it is
    /// `mono`, so that pack keys, sweep ids and summaries of equal disks stay what they were.
    #[serde(default, skip_serializing_if = "SizeDistribution::is_mono")]
    pub size: SizeDistribution,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Belt {
    /// Belt speed v during the discharge [sqrt(d g)].
    pub velocity: f64,
    /// Belt–disk dynamic friction coefficient mu.
    pub friction: f64,
    /// The model's per-disk belt shear spring (true), or the spring-free capped dashpot LAMMPS
    /// can express (false; see `physics::belt`). Left out of the serialized scenario when true,
    /// so that pack keys and sweep ids of configs that never name it stay what they were.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub shear_spring: bool,
    /// Whether the belt brakes the disks' spin (`free`: no torque, the paper's model; `braked`:
    /// see `physics::belt`). Left out of the serialized scenario when free, for the same reason.
    #[serde(default, skip_serializing_if = "BeltSpin::is_default")]
    pub spin: BeltSpin,
}

fn yes() -> bool {
    true
}

fn is_true(b: &bool) -> bool {
    *b
}

pub use crate::geometry::config::Barrier;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Frame {
    /// Inner width L between the side walls [d].
    pub width: f64,
    /// Distance from barrier to back wall [d]; null: chosen so that the disks fill the frame at
    /// `placement_fraction`.
    pub height: Option<f64>,
    /// Area fraction of the random initial placement when `height` is null.
    pub placement_fraction: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// Time step [sqrt(d/g)].
    pub dt: f64,
    /// Run even if dt resolves a contact in fewer than 20 steps.
    pub force_dt: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settle {
    /// Belt speed while the pack forms against the closed barrier [sqrt(d g)].
    pub velocity: f64,
    /// The pack is settled when the kinetic energy per disk falls below this [m g d].
    pub kinetic_energy: f64,
    /// Give up (with an error) if not settled after this long [sqrt(d/g)].
    pub max_time: f64,
    /// The engine that settles the pack; the discharge runs on the run's engine. Both integrate
    /// the one contact and belt law, so a pack at rest is a state of either; the reference engine
    /// settles several times faster (validation/settle_engine: the rapier engine's Q and P from
    /// its packs and from these agree). Left out of the serialized scenario when it is the
    /// default, so that pack keys, sweep ids and summaries stay what they were.
    #[serde(
        default = "settling_default",
        skip_serializing_if = "is_settling_default"
    )]
    pub engine: crate::engine::EngineKind,
}

fn settling_default() -> crate::engine::EngineKind {
    crate::engine::EngineKind::Reference
}

fn is_settling_default(kind: &crate::engine::EngineKind) -> bool {
    *kind == settling_default()
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeedMode {
    /// The paper's finite discharge: disks that leave are gone.
    Discharge,
    /// A disk that leaves is put back at the back of the frame, so N stays constant.
    Continuous,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// Stop the discharge after this long [sqrt(d/g)].
    pub max_time: f64,
    /// Stop after this many crossings; null: no limit.
    pub max_crossings: Option<u32>,
    /// `discharge` (paper) or `continuous` (re-insert leaving disks at the back).
    pub mode: FeedMode,
    /// Disks are removed once their centre is this far beyond the exit plane [d].
    pub removal_distance: f64,
    /// Stop with an error if any overlap exceeds this [d].
    pub max_overlap: f64,
    /// Stop when no disk has crossed for this long [sqrt(d/g)]: the outlet has clogged (a
    /// permanent arch, as 2-D silos form below a few diameters); null: wait to `max_time`.
    /// Absent from written configs while null, so that existing scenarios keep their keys.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clog_time: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measure {
    /// Crossings before the steady window opens (the start-up transient).
    pub transient_crossings: u32,
    /// The steady window closes when fewer disks than this remain in the frame.
    pub min_pile: u32,
    /// Number of equal-time batches for the error of Q (batch means).
    pub batches: u32,
    /// A disk has reached the belt velocity when its speed along the belt is >= (1 - eps) v.
    pub belt_velocity_tolerance: f64,
    /// `at_least` (>= (1 - eps) v, the default) or `within` (|u - v| <= eps v). Absent from
    /// written configs while the default, so that existing scenarios keep their keys.
    #[serde(default, skip_serializing_if = "is_default_criterion")]
    pub p_criterion: crate::sensor::PCriterion,
}

fn is_default_criterion(c: &crate::sensor::PCriterion) -> bool {
    *c == crate::sensor::PCriterion::AtLeast
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Neighbor {
    /// Verlet-list skin of the reference engine, and prediction distance of rapier's [d].
    pub skin: f64,
}

/// Config keys that were renamed: (old dotted key, new dotted key). The old names are still
/// read, with a one-line notice naming the new key, so that existing configs and scripts keep
/// working. ("crossing": a disk passing the counting line; "outlet": an opening.)
pub const RENAMED_KEYS: [(&str, &str); 4] = [
    ("run.max_exits", "run.max_crossings"),
    ("run.exit_distance", "run.removal_distance"),
    ("measure.transient_exits", "measure.transient_crossings"),
    ("barrier.exits", "barrier.outlets"),
];

/// The current name of a dotted key (the key itself if it was not renamed), with a notice on
/// stderr the first time an old name is seen in this process.
fn current_key(key: &str) -> &str {
    let Some(&(old, new)) = RENAMED_KEYS
        .iter()
        .find(|(old, _)| key == *old || key.starts_with(&format!("{old}[")))
    else {
        return key;
    };
    static SEEN: std::sync::Mutex<Vec<&str>> = std::sync::Mutex::new(Vec::new());
    let mut seen = SEEN.lock().unwrap_or_else(|e| e.into_inner());
    if !seen.contains(&old) {
        seen.push(old);
        eprintln!("notice: config key `{old}` is now `{new}` (the old name still works)");
    }
    new
}

/// Renames the key `from` of a JSON object to `to`, in its place (a digest depends on the order).
fn rename_in_place(obj: &mut Map<String, Value>, from: &str, to: &str) {
    if obj.contains_key(from) {
        *obj = std::mem::take(obj)
            .into_iter()
            .map(|(k, v)| {
                if k == from {
                    (to.to_string(), v)
                } else {
                    (k, v)
                }
            })
            .collect();
    }
}

/// Moves the values of renamed keys in a config object to their new names (see
/// [`RENAMED_KEYS`]), keeping each section's key order.
fn rename_old_keys(root: &mut Value) {
    for (old, _) in RENAMED_KEYS {
        let (section, leaf) = old.split_once('.').expect("dotted");
        if let Some(obj) = root.get_mut(section).and_then(Value::as_object_mut) {
            if obj.contains_key(leaf) {
                let new_leaf = current_key(old).split_once('.').expect("dotted").1;
                rename_in_place(obj, leaf, new_leaf);
            }
        }
    }
}

/// The scenario as sweep ids and pack keys digest it: under the keys' first names, so that
/// results files and packs written before a renaming keep their ids, and without
/// `settle.engine`, which a pack key names by its prefix and a sweep's resume checks line by
/// line (so a sweep or pack of the rapier engine from before that key keeps its id with
/// `settle.engine = "rapier"`).
pub fn json_for_digests(s: &Scenario) -> Value {
    let mut v = serde_json::to_value(s).expect("a scenario serializes");
    for (old, new) in RENAMED_KEYS {
        let (section, old_leaf) = old.split_once('.').expect("dotted");
        let new_leaf = new.split_once('.').expect("dotted").1;
        if let Some(obj) = v.get_mut(section).and_then(Value::as_object_mut) {
            rename_in_place(obj, new_leaf, old_leaf);
        }
    }
    if let Some(settle) = v["settle"].as_object_mut() {
        settle.remove("engine");
    }
    v
}

/// Deep-merges `patch` into `base`: objects key by key, anything else replaced.
fn merge(base: &mut Value, patch: Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// Sets the dotted `key` of `root` to `value` (parsed as JSON, else taken as a string).
fn set_dotted(root: &mut Value, arg: &str) -> Result<(), ConfigError> {
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| ConfigError::SetSyntax { arg: arg.into() })?;
    let key = current_key(key.trim());
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(ConfigError::SetSyntax { arg: arg.into() });
    }
    let value =
        serde_json::from_str(raw.trim()).unwrap_or_else(|_| Value::String(raw.trim().into()));
    let mut node = root;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let obj = node.as_object_mut().ok_or_else(|| ConfigError::Invalid {
            key: parts[..i].join("."),
            reason: "is not a section, so it has no sub-keys".into(),
        })?;
        if !obj.contains_key(*part) {
            return Err(ConfigError::Invalid {
                key: key.into(),
                reason: "unknown key (see README.md for the list of keys)".into(),
            });
        }
        if i + 1 == parts.len() {
            obj.insert((*part).into(), value);
            return Ok(());
        }
        node = obj.get_mut(*part).unwrap();
    }
    unreachable!("split always yields at least one part")
}

fn out_of_range(key: &str, value: impl ToString, allowed: &str) -> ConfigError {
    ConfigError::OutOfRange {
        key: key.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

/// Checks `lo < value < hi` (or <= where `inclusive`), finite.
fn check(key: &str, value: f64, lo: f64, hi: f64, inclusive: bool) -> Result<(), ConfigError> {
    let ok = value.is_finite()
        && if inclusive {
            value >= lo && value <= hi
        } else {
            value > lo && value < hi
        };
    if ok {
        Ok(())
    } else {
        let (l, r) = if inclusive { ('[', ']') } else { ('(', ')') };
        let (lo, hi) = (number(lo), number(hi));
        Err(out_of_range(
            key,
            number(value),
            &format!("{l}{lo}, {hi}{r}"),
        ))
    }
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario::from_json_str(PAPER_JSON, "embedded default", &[])
            .expect("embedded default is valid")
    }
}

impl Scenario {
    /// Reads a scenario: the embedded default, then `text` merged over it, then each `--set`.
    pub fn from_json_str(
        text: &str,
        source_name: &str,
        sets: &[String],
    ) -> Result<Self, ConfigError> {
        let mut root: Value = serde_json::from_str(PAPER_JSON).expect("embedded default parses");
        let patch: Value = serde_json::from_str(text).map_err(|e| ConfigError::Malformed {
            source_name: source_name.into(),
            reason: e.to_string(),
        })?;
        if !patch.is_object() {
            return Err(ConfigError::Malformed {
                source_name: source_name.into(),
                reason: "the top level must be a JSON object".into(),
            });
        }
        let mut patch = patch;
        rename_old_keys(&mut patch);
        merge(&mut root, patch);
        for s in sets {
            set_dotted(&mut root, s)?;
        }
        let scenario: Scenario = serde_path_to_error::deserialize(root).map_err(|e| {
            let path = e.path().to_string();
            ConfigError::Invalid {
                key: if path == "." {
                    "(top level)".into()
                } else {
                    path
                },
                reason: e.into_inner().to_string(),
            }
        })?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Reads a scenario from a file (or the embedded default when `path` is None).
    pub fn load(path: Option<&std::path::Path>, sets: &[String]) -> Result<Self, ConfigError> {
        match path {
            None => Self::from_json_str("{}", "embedded default", sets),
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|e| ConfigError::Read {
                    path: p.display().to_string(),
                    reason: e.to_string(),
                })?;
                Self::from_json_str(&text, &p.display().to_string(), sets)
            }
        }
    }

    /// Range-checks every value; each error names the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.disks.count == 0 {
            return Err(out_of_range("disks.count", 0, "[1, 4294967295]"));
        }
        self.disks
            .size
            .validate()
            .map_err(|e| out_of_range(&e.key, number(e.value), &e.allowed))?;
        let (d_min, d_max) = self.disks.size.bounds();
        check("belt.velocity", self.belt.velocity, 0.0, 1e3, false)?;
        check("belt.friction", self.belt.friction, 0.0, 100.0, false)?;
        check("frame.width", self.frame.width, d_max, 1e6, false)?;
        let w = self.frame.width;
        if !(self.barrier.aperture.is_finite()
            && self.barrier.aperture >= d_min
            && self.barrier.aperture < w)
        {
            return Err(out_of_range(
                "barrier.aperture",
                number(self.barrier.aperture),
                &format!(
                    "[{} (the smallest disk's diameter), frame.width = {}) d",
                    number(d_min),
                    number(w)
                ),
            ));
        }
        if let Some(h) = self.frame.height {
            check("frame.height", h, d_max, 1e7, false)?;
        }
        check(
            "frame.placement_fraction",
            self.frame.placement_fraction,
            0.0,
            0.5,
            false,
        )?;
        check("contact.kn", self.contact.kn, 0.0, 1e12, false)?;
        check("contact.gamma_n", self.contact.gamma_n, 0.0, 1e9, true)?;
        check("contact.kt", self.contact.kt, 0.0, 1e12, false)?;
        check("contact.gamma_t", self.contact.gamma_t, 0.0, 1e9, true)?;
        check("contact.friction", self.contact.friction, 0.0, 100.0, true)?;
        check("time.dt", self.time.dt, 0.0, 1.0, false)?;
        // The shortest contact is between the two smallest disks.
        let m_min = units::mass_of(d_min);
        let shortest = self
            .contact_law()
            .contact_time_scale(crate::physics::contact::effective_mass(m_min, m_min));
        let steps_per_contact = shortest / self.time.dt;
        if steps_per_contact < 20.0 && !self.time.force_dt {
            let pair = if self.disks.size.is_mono() {
                "disk–disk".to_string()
            } else {
                format!(
                    "disk–disk contact of the smallest disks ({} d)",
                    number(d_min)
                )
            };
            return Err(out_of_range(
                "time.dt",
                number(self.time.dt),
                &format!(
                    "at most {:.3e} sqrt(d/g): a {pair} contact lasts {shortest:.3e} and must span >= 20 steps \
                     (this dt gives {steps_per_contact:.1}); set time.force_dt=true to run anyway",
                    shortest / 20.0,
                ),
            ));
        }
        check("settle.velocity", self.settle.velocity, 0.0, 1e3, false)?;
        check(
            "settle.kinetic_energy",
            self.settle.kinetic_energy,
            0.0,
            1e3,
            false,
        )?;
        check("settle.max_time", self.settle.max_time, 0.0, 1e9, false)?;
        check("run.max_time", self.run.max_time, 0.0, 1e9, false)?;
        if let Some(c) = self.run.clog_time {
            check("run.clog_time", c, 0.0, 1e9, false)?;
        }
        if self.run.max_crossings == Some(0) {
            return Err(out_of_range(
                "run.max_crossings",
                0,
                "[1, 4294967295] or null (no limit)",
            ));
        }
        check(
            "run.removal_distance",
            self.run.removal_distance,
            units::RADIUS,
            1e6,
            true,
        )?;
        check(
            "run.max_overlap",
            self.run.max_overlap,
            0.0,
            0.5 * d_min,
            false,
        )?;
        if self.measure.batches < 2 {
            return Err(out_of_range(
                "measure.batches",
                self.measure.batches,
                "[2, 4294967295]",
            ));
        }
        check(
            "measure.belt_velocity_tolerance",
            self.measure.belt_velocity_tolerance,
            0.0,
            1.0,
            false,
        )?;
        check("neighbor.skin", self.neighbor.skin, 0.0, 10.0, false)?;
        self.validate_geometry()
    }

    /// The contact law of this scenario.
    pub fn contact_law(&self) -> ContactLaw {
        self.contact
    }

    /// The belt law of this scenario: the disk–belt shear contact has the contact's tangential
    /// stiffness and damping (paper Section 3: "the tangential force in Eq. (5)").
    pub fn belt_law(&self) -> BeltLaw {
        BeltLaw {
            kt: self.contact.kt,
            gamma_t: self.contact.gamma_t,
            friction: self.belt.friction,
            shear_spring: self.belt.shear_spring,
            spin: self.belt.spin,
        }
    }

    /// The frame height: given, or chosen so the placement has the asked area fraction (above
    /// the barrier's highest point, for barriers that are not flat).
    pub fn frame_height(&self) -> f64 {
        self.frame.height.unwrap_or_else(|| {
            let d_max = self.disks.size.bounds().1;
            let width = self.frame.width - d_max;
            let fill =
                (self.disk_area() / (self.frame.placement_fraction * width)).max(d_max) + d_max;
            let floor = crate::geometry::builders::floor(&self.barrier, self.frame.width);
            if floor > 0.0 {
                fill + floor
            } else {
                fill
            }
        })
    }

    /// This scenario with its pack settled by `kind` itself: a comparison of engines runs each
    /// on its own settling, so that the engines share no pack and the check stays independent.
    pub fn settled_by(mut self, kind: crate::engine::EngineKind) -> Self {
        self.settle.engine = kind;
        self
    }

    /// The diameters of the disks [d], drawn from the seed, largest first (the order of
    /// placement, so disk id k has the k-th).
    pub fn diameters(&self) -> Vec<f64> {
        let mut d = self
            .disks
            .size
            .diameters(self.disks.count as usize, self.seed);
        d.sort_by(|a, b| b.total_cmp(a));
        d
    }

    /// The disks' total area [d^2] (what the placement fraction is a fraction of).
    pub fn disk_area(&self) -> f64 {
        let disk = |d: f64| std::f64::consts::FRAC_PI_4 * d * d;
        if self.disks.size.is_mono() {
            self.disks.count as f64 * disk(units::DIAMETER)
        } else {
            self.diameters().into_iter().map(disk).sum()
        }
    }

    /// The geometry of this scenario, with the origin of each wall.
    pub fn geometry_plan(&self) -> crate::geometry::builders::Plan {
        crate::geometry::builders::plan(
            &self.barrier,
            self.frame.width,
            self.frame_height(),
            self.run.removal_distance,
        )
    }

    /// The geometry of this scenario.
    pub fn geometry(&self) -> crate::geometry::Geometry {
        if self.barrier.is_plain_flat() {
            return crate::geometry::flat::build(
                self.frame.width,
                self.barrier.aperture,
                self.frame_height(),
                self.run.removal_distance,
            );
        }
        self.geometry_plan().geometry
    }

    /// Checks the barrier section and the geometry it builds.
    fn validate_geometry(&self) -> Result<(), ConfigError> {
        use crate::geometry::check;
        let to_config = |e: check::GeometryError| ConfigError::Invalid {
            key: e.key,
            reason: e.reason,
        };
        check::check_barrier(&self.barrier, self.frame.width).map_err(to_config)?;
        let floor = crate::geometry::builders::floor(&self.barrier, self.frame.width);
        let h = self.frame_height();
        let (d_min, d_max) = self.disks.size.bounds();
        if h < floor + d_max {
            return Err(out_of_range(
                "frame.height",
                number(h),
                &format!(
                    "above {:.3} d: the barrier reaches {floor:.3} d, and the disks need room above it",
                    floor + d_max
                ),
            ));
        }
        check::check_plan(&self.geometry_plan(), d_min).map_err(to_config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn old_key_names_are_read_as_the_new_ones() {
        let old = Scenario::from_json_str(
            r#"{"run": {"max_exits": 7, "exit_distance": 4.0}}"#,
            "test",
            &["measure.transient_exits=3".into()],
        )
        .unwrap();
        let new = Scenario::from_json_str(
            r#"{"run": {"max_crossings": 7, "removal_distance": 4.0}}"#,
            "test",
            &["measure.transient_crossings=3".into()],
        )
        .unwrap();
        assert_eq!(old, new);
        assert_eq!(new.run.max_crossings, Some(7));
        assert_eq!(new.measure.transient_crossings, 3);
    }

    #[test]
    fn ids_digest_the_first_key_names_in_their_first_order() {
        let v = json_for_digests(&Scenario::default());
        let run: Vec<&str> = v["run"]
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(
            run,
            [
                "max_time",
                "max_exits",
                "mode",
                "exit_distance",
                "max_overlap"
            ]
        );
        assert!(v["measure"].get("transient_exits").is_some());
        assert!(v["barrier"].get("exits").is_some());
    }
}
