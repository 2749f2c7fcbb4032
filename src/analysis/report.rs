//! The analysis as text: a table per (A, mu) and the global fits beside the paper's values,
//! every quantity with its unit (what `analyze` prints).

use super::fits::Estimate;
use super::global::{Compared, GlobalFits};
use super::regimes::{CriticalVelocity, Outcome};
use super::Analysis;
use std::fmt::Write as _;

fn est<T>(o: &Outcome<T>, f: impl Fn(&T) -> Estimate, digits: usize) -> String {
    match o.ok() {
        Some(t) => f(t).fmt(digits),
        None => "–".into(),
    }
}

fn vc_text(v: &CriticalVelocity) -> String {
    match v {
        CriticalVelocity::Interpolated { value, bracket } => {
            format!("{value:.3} in [{:.3}, {:.3}]", bracket[0], bracket[1])
        }
        CriticalVelocity::FirstZero { value, bracket } => {
            format!("{value:.3} in [{:.3}, {:.3}]*", bracket[0], bracket[1])
        }
        CriticalVelocity::BelowRange { smallest_v } => format!("< {smallest_v} (P = 0 at all v)"),
        CriticalVelocity::AboveRange { largest_v } => format!("> {largest_v} (P > 0 at all v)"),
    }
}

fn compared_row(o: &mut String, name: &str, c: &Compared, digits: usize) {
    let sig = c
        .sigmas
        .map(|s| format!(", {s:+.1} sigma"))
        .unwrap_or_default();
    let _ = writeln!(
        o,
        "  {name:<36} {:>20}   {:>8}   {:+.*} ({:+.1} %{sig})",
        c.ours.fmt(digits),
        format!("{:.*}", digits, c.paper),
        digits,
        c.difference,
        c.relative_difference_percent
    );
}

fn not_fitted(o: &mut String, name: &str, reason: &str) {
    let _ = writeln!(o, "  {name:<36} not fitted: {reason}");
}

fn outcome_rows<T>(o: &mut String, name: &str, x: &Outcome<T>, rows: impl Fn(&mut String, &T)) {
    match x {
        Outcome::Ok(t) => rows(o, t),
        Outcome::NotAvailable { reason } => not_fitted(o, name, reason),
    }
}

fn quality_text(q: &super::global::FitQuality) -> String {
    format!(
        "{} groups, {} dof, {}{}",
        q.groups,
        q.dof,
        if q.weighted { "weighted" } else { "unweighted" },
        q.chi2_red
            .map(|c| format!(", chi2/dof = {c:.2}"))
            .unwrap_or_default()
    )
}

/// The report: a table per (A, mu) and the global fits beside the paper's values.
pub fn report(a: &Analysis) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{} runs in {} (A, mu) groups from {}",
        a.runs,
        a.groups.len(),
        a.inputs.join(", ")
    );
    let _ = writeln!(
        o,
        "units: A in d, v and v_c in sqrt(d g), Q_sat in disks per sqrt(d/g), slope in disks per d (Q = slope v)\n"
    );
    let _ = writeln!(
        o,
        "{:>6} {:>5} {:>4}  {:>18} {:>3}  {:>18} {:>3}  {:>15}  v_c",
        "A", "mu", "v's", "low-v slope", "n", "Q_sat", "n", "P at low v"
    );
    for g in &a.groups {
        let n = |x: Option<usize>| x.map(|n| n.to_string()).unwrap_or_else(|| "–".into());
        let _ = writeln!(
            o,
            "{:>6.2} {:>5.2} {:>4}  {:>18} {:>3}  {:>18} {:>3}  {:>15}  {}",
            g.aperture,
            g.friction,
            g.points.len(),
            est(&g.slope, |s| s.value, 3),
            n(g.slope.ok().map(|s| s.points)),
            est(&g.q_sat, |s| s.fit.value, 3),
            n(g.q_sat.ok().map(|s| s.fit.points)),
            est(&g.p_low, |s| s.value, 3),
            vc_text(&g.v_c),
        );
    }
    let _ = writeln!(
        o,
        "\nlow v: v <= 0.1 v_c; plateau: v >= max(2 v_c, 4); v_c: zero of the line through the last two P > 0 points (* one P > 0 point: the first P = 0 velocity)"
    );
    for g in &a.groups {
        if g.v_c.value().is_none() {
            let _ = writeln!(
                o,
                "  A = {}, mu = {}: v_c for the criteria = {:.3} ({})",
                g.aperture, g.friction, g.v_c_reference, g.v_c_reference_source
            );
        }
        if let Some(q) = g.q_sat.ok() {
            if q.fit.criterion.starts_with("fallback") {
                let _ = writeln!(
                    o,
                    "  A = {}, mu = {}: Q_sat from the fastest point alone (no point at v >= max(2 v_c, 4))",
                    g.aperture, g.friction
                );
            }
        }
    }
    o.push_str(&fits_report(&a.fits));
    o
}

fn fits_report(f: &GlobalFits) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "\nfits across groups                        {:>20}   {:>8}   difference (ours - paper)",
        "ours", "paper"
    );
    plateau_rows(&mut o, f);
    critical_velocity_rows(&mut o, f);
    low_v_rows(&mut o, f);
    o
}

/// The plateau's laws: Beverloo and the free exponents.
fn plateau_rows(o: &mut String, f: &GlobalFits) {
    outcome_rows(
        o,
        "Beverloo Q_sat = C sqrt(mu)(A-k)^1.5",
        &f.beverloo,
        |o, b| {
            compared_row(o, "Beverloo C", &b.c, 3);
            compared_row(o, "Beverloo k (d)", &b.k, 3);
            let _ = writeln!(
                o,
                "  {:<36} {}{}",
                "",
                quality_text(&b.quality),
                b.correlation_c_k
                    .map(|r| format!(", corr(C, k) = {r:.2}"))
                    .unwrap_or_default()
            );
        },
    );
    outcome_rows(o, "Q_sat = C mu^a (A-k)^b", &f.free_exponents, |o, fe| {
        match &fe.a {
            Outcome::Ok(c) => compared_row(o, "free fit: exponent a of mu", c, 3),
            Outcome::NotAvailable { reason } => not_fitted(o, "free fit: a", reason),
        }
        match &fe.b {
            Outcome::Ok(c) => compared_row(o, "free fit: exponent b of A - k", c, 3),
            Outcome::NotAvailable { reason } => not_fitted(o, "free fit: b", reason),
        }
        if let Some(k) = fe.k.ok() {
            let _ = writeln!(o, "  {:<36} {:>20}", "free fit: k (d)", k.fmt(3));
        }
        let _ = writeln!(o, "  {:<36} {:>20}", "free fit: C", fe.c.fmt(3));
        let _ = writeln!(o, "  {:<36} {}", "", quality_text(&fe.quality));
    });
}

/// The critical velocity's laws.
fn critical_velocity_rows(o: &mut String, f: &GlobalFits) {
    outcome_rows(o, "v_c = C_c sqrt(mu A)", &f.critical_velocity, |o, c| {
        compared_row(o, "v_c = C_c sqrt(mu A): C_c", &c.c_c, 3);
        let _ = writeln!(o, "  {:<36} {}", "", quality_text(&c.quality));
    });
    outcome_rows(
        o,
        "v_c = C mu^alpha A^beta",
        &f.critical_power_law,
        |o, c| {
            if let Some(x) = c.alpha.ok() {
                compared_row(o, "v_c power law: exponent of mu", x, 3);
            }
            if let Some(x) = c.beta.ok() {
                compared_row(o, "v_c power law: exponent of A", x, 3);
            }
        },
    );
    outcome_rows(o, "v_c = C (mu A)^gamma", &f.critical_exponent, |o, c| {
        compared_row(o, "v_c = C (mu A)^gamma: gamma", &c.exponent, 3);
        let _ = writeln!(o, "  {:<36} {:>20}", "v_c = C (mu A)^gamma: C", c.c.fmt(3));
        let _ = writeln!(o, "  {:<36} {}", "", quality_text(&c.quality));
    });
}

/// The low-v regime: P, the slope's spread over mu and its dependence on A.
fn low_v_rows(o: &mut String, f: &GlobalFits) {
    outcome_rows(o, "P at low v", &f.p_low, |o, p| {
        let _ = writeln!(
            o,
            "  {:<36} {:>20}   {:>8}   {:+.3}   (range {:.3} .. {:.3} over {} groups)",
            "P at low v (mean over groups)",
            format!("{:.3}", p.mean),
            format!("{:.3}", p.paper),
            p.difference_of_mean,
            p.min,
            p.max,
            p.groups
        );
    });
    outcome_rows(
        o,
        "low-v slope spread over mu",
        &f.slope_spread_over_mu,
        |o, s| {
            let _ = writeln!(
                o,
                "  {:<36} {:>20}   {:>8}   (max - min)/mean over mu = {}; sd/mean {:.1} %",
                format!("low-v slope spread at A = {}", s.aperture),
                format!("{:.1} %", s.spread_percent),
                "0 %",
                s.frictions
                    .iter()
                    .zip(&s.slopes)
                    .map(|(m, x)| format!("{x:.3} at mu {m}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                s.relative_sd_percent
            );
        },
    );
    outcome_rows(
        o,
        "low-v slope = c (A - k_low)",
        &f.slope_vs_aperture,
        |o, s| {
            compared_row(
                o,
                &format!("low-v slope = c (A - k_low), mu {}: c", s.friction),
                &s.c,
                3,
            );
            compared_row(o, "  k_low (d) (paper: Q = A_eff v)", &s.k_low, 3);
        },
    );
}
