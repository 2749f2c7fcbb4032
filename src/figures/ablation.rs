//! The ablation's figure: the plateau flow rate Q_sat against the aperture at mu = 0.5 for each
//! variant (each one sweep's results), with the paper's Beverloo law and each variant's fit.

use super::chart::{Fig, Line, Pt, Ser, COLORS, GREY};
use crate::analysis::paper::{PAPER_C, PAPER_K};
use crate::analysis::Analysis;
use plotters::prelude::SeriesLabelPosition;

/// The friction the comparison is drawn at (the reduced grid's aperture family).
pub const FRICTION: f64 = 0.5;

/// Q_sat against A at mu = [`FRICTION`], one series and one fitted curve per named variant,
/// and the paper's law; an error if no variant has two apertures with a plateau.
pub fn qsat_of_aperture(variants: &[(String, Analysis)]) -> Result<Fig, String> {
    let beverloo = |c: f64, k: f64, lo: f64, hi: f64| -> Vec<(f64, f64)> {
        (0..200)
            .map(|i| lo.max(k) + (hi - lo.max(k)) * i as f64 / 199.0)
            .map(|a| (a, c * FRICTION.sqrt() * (a - k).max(0.0).powf(1.5)))
            .collect()
    };
    let mut series = Vec::new();
    let mut lines = Vec::new();
    let (mut a_max, mut q_max) = (0.0f64, 0.0f64);
    for (k, (name, a)) in variants.iter().enumerate() {
        let pts: Vec<Pt> = a
            .groups
            .iter()
            .filter(|g| (g.friction - FRICTION).abs() < 1e-9)
            .filter_map(|g| {
                let q = g.q_sat.ok()?.fit.value;
                let e = q.err.unwrap_or(0.0);
                Some(Pt {
                    x: g.aperture,
                    y: q.value,
                    lo: q.value - e,
                    hi: q.value + e,
                })
            })
            .collect();
        if pts.len() < 2 {
            continue;
        }
        a_max = pts.iter().map(|p| p.x).fold(a_max, f64::max);
        q_max = pts.iter().map(|p| p.hi).fold(q_max, f64::max);
        let color = COLORS[k % COLORS.len()];
        if let Some(b) = a.fits.beverloo.ok() {
            lines.push(Line {
                label: Some(format!(
                    "{name}: C = {}, k = {} d",
                    b.c.ours.fmt(3),
                    b.k.ours.fmt(2)
                )),
                color,
                dashed: false,
                width: 1,
                pts: beverloo(b.c.ours.value, b.k.ours.value, 0.0, a_max.max(14.0)),
            });
        }
        series.push(Ser {
            label: name.clone(),
            color,
            shape: k,
            pts,
            connect: false,
        });
    }
    if series.is_empty() {
        return Err(format!(
            "no variant has Q_sat at two apertures at mu = {FRICTION}"
        ));
    }
    let hi = a_max.max(14.0) + 1.0;
    lines.push(Line {
        label: Some(format!("paper: C = {PAPER_C}, k = {PAPER_K} d")),
        color: GREY,
        dashed: true,
        width: 2,
        pts: beverloo(PAPER_C, PAPER_K, 0.0, hi),
    });
    Ok(Fig {
        name: "ablation_qsat".into(),
        title: format!("Plateau flow rate against the aperture, mu = {FRICTION}, by variant"),
        x_label: "A [d]".into(),
        y_label: "Q_sat [disks per √(d/g)]".into(),
        x_log: false,
        y_log: false,
        x_range: (0.0, hi),
        y_range: (0.0, q_max * 1.15),
        series,
        lines,
        arrows: Vec::new(),
        legend: SeriesLabelPosition::UpperLeft,
    })
}
