//! The documented config keys: one line each, with its meaning and unit. The defaults come from
//! the embedded default itself, so `beltsim-rapier config --keys` prints a table that cannot
//! drift from the code; the guide's table (docs/guide/configuration.md) is that output, and
//! `tests/integration/docs.rs` compares the two.

use serde_json::Value;

/// One documented key.
pub struct Key {
    /// The dotted path, e.g. `belt.velocity`.
    pub key: &'static str,
    pub meaning: &'static str,
    /// The unit, in reduced units (d, m, g), or `–` for a number without one or a name.
    pub unit: &'static str,
}

/// Every key of the embedded default, in its order.
pub const KEYS: &[Key] = &[
    Key {
        key: "seed",
        meaning: "seed of the random placement",
        unit: "–",
    },
    Key {
        key: "disks.count",
        meaning: "number of disks N",
        unit: "–",
    },
    Key {
        key: "disks.size",
        meaning: "size distribution: `{\"kind\": \"mono\"}`, `{\"kind\": \"bidisperse\", \"ratio\": R, \"large_fraction\": F}`, `{\"kind\": \"uniform\", \"min\": a, \"max\": b}`, `{\"kind\": \"lognormal\", \"mean\": m, \"sigma\": s, \"min\": a, \"max\": b}` (see *Disks of several sizes*)",
        unit: "d",
    },
    Key {
        key: "belt.velocity",
        meaning: "belt speed v during the discharge",
        unit: "sqrt(d g)",
    },
    Key {
        key: "belt.friction",
        meaning: "belt–disk dynamic friction μ",
        unit: "–",
    },
    Key {
        key: "belt.shear_spring",
        meaning: "`true`: the model's belt shear spring with per-disk history; `false`: the spring-free capped dashpot F = -u min(γ_s, μ m g/\\|u\\|) that LAMMPS can express (see LAMMPS below)",
        unit: "–",
    },
    Key {
        key: "belt.spin",
        meaning: "`free`: the belt exerts no torque (the paper's model); `braked`: the belt brakes each disk's spin, τ = -ω min(γ_s r²/2, (2/3) μ m g r/\\|ω\\|) (docs/model.md; not exportable to LAMMPS)",
        unit: "–",
    },
    Key {
        key: "barrier.aperture",
        meaning: "aperture width A, in [1, L)",
        unit: "d",
    },
    Key {
        key: "barrier.kind",
        meaning: "the builder: `flat` (the paper's line), `funnel`, `slanted`, `double`, `obstacle`, `custom`, `disks` (see the geometries chapter)",
        unit: "–",
    },
    Key {
        key: "barrier.half_angle",
        meaning: "`funnel`: angle of each funnel wall from the belt direction, in (0, 90] (90: flat)",
        unit: "degrees",
    },
    Key {
        key: "barrier.angle",
        meaning: "`slanted`: angle of the barrier from the x axis, in (-60, 60)",
        unit: "degrees",
    },
    Key {
        key: "barrier.gap",
        meaning: "`double`: length of barrier between the two apertures",
        unit: "d",
    },
    Key {
        key: "barrier.obstacle_diameter",
        meaning: "`obstacle`: diameter of the circle",
        unit: "d",
    },
    Key {
        key: "barrier.obstacle_distance",
        meaning: "`obstacle`: height of the circle's centre above the aperture's centre",
        unit: "d",
    },
    Key {
        key: "barrier.outlets",
        meaning: "the outlets the sensor counts on, `[{\"name\", \"from\": [x, y], \"to\": [x, y]}]`; null: the builder's",
        unit: "d",
    },
    Key {
        key: "barrier.extra",
        meaning: "free-form walls added to any builder: `segment`, `polyline`, `arc`, `circle`, `polygon` primitives",
        unit: "d, degrees",
    },
    Key {
        key: "barrier.thickness",
        meaning: "`flat`: the barrier's thickness along the belt; 0 is the paper's line",
        unit: "d",
    },
    Key {
        key: "barrier.edge",
        meaning: "`flat` with a thickness: `square` or `round` edges at the aperture",
        unit: "–",
    },
    Key {
        key: "barrier.disk_diameter",
        meaning: "`disks`: the diameter of the barrier's fixed disks",
        unit: "d",
    },
    Key {
        key: "barrier.aperture_between",
        meaning: "`disks`: A between the edge disks' `surfaces` or their `centres`",
        unit: "–",
    },
    Key {
        key: "barrier.edge_disk_diameter",
        meaning: "`edge_disks`: the diameter of the disk fixed on the barrier at each edge of the aperture",
        unit: "d",
    },
    Key {
        key: "frame.width",
        meaning: "inner width L",
        unit: "d",
    },
    Key {
        key: "frame.height",
        meaning: "barrier to back wall; null: from `placement_fraction`",
        unit: "d",
    },
    Key {
        key: "frame.placement_fraction",
        meaning: "area fraction of the initial placement, in (0, 0.5)",
        unit: "–",
    },
    Key {
        key: "contact.kn",
        meaning: "normal stiffness k_n",
        unit: "m g/d",
    },
    Key {
        key: "contact.gamma_n",
        meaning: "normal damping γ_n",
        unit: "m sqrt(g/d)",
    },
    Key {
        key: "contact.kt",
        meaning: "tangential stiffness k_s (also the belt's)",
        unit: "m g/d",
    },
    Key {
        key: "contact.gamma_t",
        meaning: "tangential damping γ_s (also the belt's)",
        unit: "m sqrt(g/d)",
    },
    Key {
        key: "contact.friction",
        meaning: "interparticle and disk–wall friction μ_p",
        unit: "–",
    },
    Key {
        key: "contact.damping",
        meaning: "`linear` (paper) or `limit_damping` (F_n clipped at 0)",
        unit: "–",
    },
    Key {
        key: "contact.tangential",
        meaning: "`rescale` (LAMMPS) or `paper_sign` (Eq. 5 literally, ζ not rescaled)",
        unit: "–",
    },
    Key {
        key: "contact.damping_mass",
        meaning: "between unequal disks: `effective` (LAMMPS's damping per unit effective mass, γ m_eff/(m/2)) or `constant` (the paper's γ for every pair), the same for equal disks; or `per_unit_mass` (γ read as a coefficient per unit effective mass, γ m_eff/m: for equal disks half the disk–disk damping, the same disk–wall damping; an ablation variant)",
        unit: "–",
    },
    Key {
        key: "time.dt",
        meaning: "time step; refused if a contact spans < 20 steps",
        unit: "sqrt(d/g)",
    },
    Key {
        key: "time.force_dt",
        meaning: "run with such a dt anyway",
        unit: "–",
    },
    Key {
        key: "settle.velocity",
        meaning: "belt speed while settling",
        unit: "sqrt(d g)",
    },
    Key {
        key: "settle.kinetic_energy",
        meaning: "settled below this kinetic energy per disk",
        unit: "m g d",
    },
    Key {
        key: "settle.max_time",
        meaning: "error if not settled by then",
        unit: "sqrt(d/g)",
    },
    Key {
        key: "settle.engine",
        meaning: "engine that settles the pack (`reference`, `rapier`); the run's `--engine` discharges it",
        unit: "–",
    },
    Key {
        key: "run.max_time",
        meaning: "longest discharge",
        unit: "sqrt(d/g)",
    },
    Key {
        key: "run.max_crossings",
        meaning: "stop after this many crossings; null: no limit",
        unit: "–",
    },
    Key {
        key: "run.mode",
        meaning: "`discharge`, `continuous` (a disk that leaves is put back at the back: N constant) or `avalanches` (the continuous feed with each clog recorded and undone: the `clogging` keys)",
        unit: "–",
    },
    Key {
        key: "run.removal_distance",
        meaning: "removal distance beyond each outlet's line",
        unit: "d",
    },
    Key {
        key: "run.max_overlap",
        meaning: "an overlap above this stops the run with an error",
        unit: "d",
    },
    Key {
        key: "run.clog_time",
        meaning: "stop once no disk has crossed for this long (the outlet clogged: a permanent arch; the run then reports it, and if too few crossings were recorded for a steady window, fails saying so); null: wait to `run.max_time`",
        unit: "sqrt(d/g)",
    },
    Key {
        key: "measure.transient_crossings",
        meaning: "crossings dropped as start-up transient",
        unit: "–",
    },
    Key {
        key: "measure.min_pile",
        meaning: "window closes when fewer disks remain (keep it above the dead zones beside the aperture: at L = 25, A = 8 the low-v flow falls to a third once under 200 disks remain)",
        unit: "–",
    },
    Key {
        key: "measure.batches",
        meaning: "batches for the error of Q",
        unit: "–",
    },
    Key {
        key: "measure.belt_velocity_tolerance",
        meaning: "ε of the \"reached v\" criterion",
        unit: "–",
    },
    Key {
        key: "measure.p_criterion",
        meaning: "`at_least` (P counts u >= (1 - ε) v) or `within` (\\|u - v\\| <= ε v)",
        unit: "–",
    },
    Key {
        key: "neighbor.skin",
        meaning: "Verlet-list skin",
        unit: "d",
    },
    Key {
        key: "clogging.avalanches",
        meaning: "with `run.mode = \"avalanches\"`: stop once this many avalanches after a perturbation are recorded (see docs/guide/clogging.md)",
        unit: "–",
    },
    Key {
        key: "clogging.clog_time",
        meaning: "no crossing for this long is a clog; null: 20 d / v, the time the belt takes to carry a disk 20 d",
        unit: "sqrt(d/g)",
    },
    Key {
        key: "clogging.perturbation",
        meaning: "how a clog is undone: `jet` (an impulse against the belt on the disks near the outlet) or `reversal` (the belt runs backwards for `clogging.reversal_time`)",
        unit: "–",
    },
    Key {
        key: "clogging.jet_impulse",
        meaning: "the jet's impulse on each disk, against the belt's direction",
        unit: "m sqrt(g d)",
    },
    Key {
        key: "clogging.jet_radius",
        meaning: "the jet reaches the disks within this distance of the outlet's centre; null: A/2 + 2 d",
        unit: "d",
    },
    Key {
        key: "clogging.reversal_time",
        meaning: "how long the belt runs backwards at -v",
        unit: "sqrt(d/g)",
    },
    Key {
        key: "clogging.max_retries",
        meaning: "after this many perturbations in a row let no disk through, the clog is permanent and the run stops (`stop = \"arrested\"`); null: perturb until `run.max_time`",
        unit: "–",
    },
    Key {
        key: "units.diameter",
        meaning: "the disk diameter d in SI; given, the summary adds SI values (`si`) beside the reduced ones, which stay what is simulated (see *Physical units*)",
        unit: "m",
    },
    Key {
        key: "units.mass",
        meaning: "the mass m of a disk of diameter d (for Q in kg/s); or `units.density` with `units.thickness`",
        unit: "kg",
    },
    Key {
        key: "units.density",
        meaning: "material density, a disk being a cylinder of diameter d and thickness `units.thickness`: m = density pi d^2 thickness / 4",
        unit: "kg/m^3",
    },
    Key {
        key: "units.thickness",
        meaning: "the disks' thickness, with `units.density`",
        unit: "m",
    },
    Key {
        key: "units.g",
        meaning: "gravity g (null: standard gravity, 9.80665 m/s^2)",
        unit: "m/s^2",
    },
];

fn default_json() -> Value {
    serde_json::from_str(super::PAPER_JSON).expect("embedded default parses")
}

/// The value of a dotted key in `root`.
fn value_at(root: &Value, key: &str) -> Option<Value> {
    key.split('.')
        .try_fold(root, |node, part| node.get(part))
        .cloned()
}

/// The value of a dotted key in the embedded default.
pub fn default_of(key: &str) -> Option<Value> {
    value_at(&default_json(), key)
}

/// The dotted keys of the embedded default (its sections' entries; a value that is itself an
/// object, such as `disks.size`, is one key), in their order.
pub fn default_keys() -> Vec<String> {
    let root = default_json();
    let mut keys = Vec::new();
    for (name, value) in root.as_object().expect("an object") {
        match value.as_object() {
            Some(section) => keys.extend(section.keys().map(|k| format!("{name}.{k}"))),
            _ => keys.push(name.clone()),
        }
    }
    keys
}

/// The key table in Markdown: key, meaning, unit, default (as JSON).
pub fn markdown() -> String {
    let mut t = String::from("| key | meaning | unit | default |\n| --- | --- | --- | --- |\n");
    let root = default_json();
    for k in KEYS {
        let default = value_at(&root, k.key).map_or_else(|| "–".into(), |v| v.to_string());
        t.push_str(&format!(
            "| `{}` | {} | {} | `{}` |\n",
            k.key, k.meaning, k.unit, default
        ));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_of_the_default_is_documented_once_and_in_order() {
        let documented: Vec<&str> = KEYS.iter().map(|k| k.key).collect();
        assert_eq!(
            documented,
            default_keys(),
            "KEYS and configs/paper.json disagree"
        );
    }

    #[test]
    fn every_documented_key_is_a_key_set_can_change() {
        for k in KEYS {
            let v = default_of(k.key).unwrap();
            let s = crate::scenario::Scenario::load(None, &[format!("{}={v}", k.key)]);
            assert!(s.is_ok(), "--set {}={v}: {:?}", k.key, s.err());
            assert!(!k.meaning.is_empty() && !k.unit.is_empty(), "{}", k.key);
        }
    }
}
