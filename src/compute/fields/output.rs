//! Writes a coarse-graining into a directory: `fields.csv` (one row per grid node),
//! `profiles.csv` (the outlet profiles), `detachment.csv` and, last, `fields.json` (settings,
//! window, flux check and fits): a directory without `fields.json` holds no finished fields.

use super::Fields;
use crate::compute::sensor::FlowMeasurement;
use crate::files::write_atomic;
use crate::scenario::Scenario;
use anyhow::Context;
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

pub const FIELDS_CSV: &str = "fields.csv";
pub const PROFILES_CSV: &str = "profiles.csv";
pub const DETACHMENT_CSV: &str = "detachment.csv";
pub const FIELDS_JSON: &str = "fields.json";

/// Creates `dir` and removes a finished marker left there, before the run: an unwritable
/// directory is refused before any time is spent, and a failed run leaves nothing finished.
pub fn prepare(dir: &Path) -> anyhow::Result<()> {
    crate::files::check_writable_dir("--fields", dir).map_err(anyhow::Error::msg)?;
    match std::fs::remove_file(dir.join(FIELDS_JSON)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e)
            .with_context(|| format!("--fields {}: cannot replace fields.json", dir.display())),
        _ => Ok(()),
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.6}")).unwrap_or_default()
}

/// One row per node: position [d], n [1/d^2], phi, v and v - v_belt [sqrt(d g)], T [d g],
/// total, kinetic and contact stress [m g / d], p_at.
pub fn fields_csv(f: &Fields, s: &Scenario) -> String {
    let belt = s.geometry().belt_direction * s.belt.velocity;
    let mut out = String::from(
        "x,y,n,phi,vx,vy,vrx,vry,T,sxx,sxy,syx,syy,kxx,kxy,kyy,cxx,cxy,cyx,cyy,p_at\n",
    );
    for n in &f.nodes {
        let st = n.stress();
        let (vx, vy) = (n.v.map(|v| v.x), n.v.map(|v| v.y));
        let _ = write!(
            out,
            "{:.4},{:.4},{:.6},{:.6},{},{},{},{},{}",
            n.x,
            n.y,
            n.n,
            n.phi,
            opt(vx),
            opt(vy),
            opt(vx.map(|v| v - belt.x)),
            opt(vy.map(|v| v - belt.y)),
            opt(n.temperature)
        );
        for x in st.iter().chain(&n.kinetic).chain(&n.contact) {
            let _ = write!(out, ",{x:.6}");
        }
        let _ = writeln!(out, ",{}", opt(n.p_at));
    }
    out
}

/// The outlet profiles: one row per outlet and line point, each quantity with its batch error.
pub fn profiles_csv(f: &Fields) -> String {
    let mut out = String::from(
        "outlet,s,n,n_err,phi,phi_err,v_along,v_along_err,rel_speed,rel_speed_err,flux,flux_err\n",
    );
    for p in &f.profiles {
        for q in 0..p.s.len() {
            let _ = write!(out, "{},{:.4}", p.exit, p.s[q]);
            for e in [p.n[q], p.phi[q], p.v_along[q], p.rel[q], p.flux[q]] {
                let _ = write!(out, ",{:.6},{:.6}", e.value, e.err);
            }
            out.push('\n');
        }
    }
    out
}

pub fn detachment_csv(f: &Fields) -> String {
    let mut out = String::from("outlet,s,h\n");
    for (k, c) in f.detachment.iter().enumerate() {
        for p in c {
            let _ = writeln!(out, "{k},{:.4},{}", p.s, opt(p.h));
        }
    }
    out
}

/// Settings, window, and per outlet the flux check against the sensor and the fits.
pub fn summary_json(
    f: &Fields,
    s: &Scenario,
    engine: &str,
    m: Option<&FlowMeasurement>,
) -> serde_json::Value {
    let v = s.belt.velocity;
    let outlets: Vec<_> = f
        .profiles
        .iter()
        .map(|p| {
            let sensor = m.and_then(|m| m.per_outlet.get(p.exit));
            let q = sensor.map(|e| e.flow_rate);
            json!({
                "outlet": p.exit,
                "name": p.name,
                "aperture": p.aperture,
                "samples": p.samples,
                "flow_rate_fields": p.flow_rate,
                "flow_rate_sensor": q,
                "flow_rate_sensor_err": sensor.map(|e| e.flow_rate_err),
                "fields_over_sensor": q.map(|q| p.flow_rate.value / q),
                "v_fit": p.v_fit,
                "v0_over_v": p.v_fit.map(|f| f.y0.value / v),
                "phi_fit": p.phi_fit,
            })
        })
        .collect();
    json!({
        "engine": engine,
        "belt_velocity": v,
        "settings": f.settings,
        "kernel_cutoff": super::kernel::Kernel::new(f.settings.kernel, f.settings.width).cutoff,
        "grid": { "origin": [f.grid.origin.x, f.grid.origin.y], "spacing": f.grid.spacing, "nx": f.grid.nx, "ny": f.grid.ny },
        "window": f.window,
        "steady_window": m.map(|m| m.steady_window),
        "outlets": outlets,
        "scenario": s,
    })
}

/// Writes the four files, `fields.json` last.
pub fn write(
    dir: &Path,
    f: &Fields,
    s: &Scenario,
    engine: &str,
    m: Option<&FlowMeasurement>,
) -> anyhow::Result<()> {
    let put = |name: &str, text: String| {
        write_atomic(&dir.join(name), text.as_bytes())
            .with_context(|| format!("--fields {}: cannot write {name}", dir.display()))
    };
    put(FIELDS_CSV, fields_csv(f, s))?;
    put(PROFILES_CSV, profiles_csv(f))?;
    put(DETACHMENT_CSV, detachment_csv(f))?;
    put(
        FIELDS_JSON,
        serde_json::to_string_pretty(&summary_json(f, s, engine, m))?,
    )
}
