//! The model against sweep results, point by point, beside the paper's piecewise law
//! Q = min(A_eff v, C sqrt(mu g) (A - k d)^(3/2)): with the paper's constants (A_eff = A - k d,
//! C = 0.866, k = 3.23) and with the same law's constants fitted on every group of the results
//! (slope c (A - k_low d), Beverloo C and k from `analyze`), the strongest form of the baseline.
//!
//! Errors are |Q_law / Q_sim - 1| over the points with v <= 10 sqrt(d g), over all of them and
//! over the transition points 0.1 v_c < v < 2 v_c, v_c the group's measured v_c (`analyze`'s
//! criterion; the model's where none was measured). v_c agrees "within the grid" when the
//! model's v_c lies within one grid spacing (the width of the measured v_c's bracket) of it.

use super::stored::ModelFile;
use crate::analysis::global::GlobalFits;
use crate::analysis::paper::{PAPER_C, PAPER_K};
use crate::analysis::Analysis;
use serde::Serialize;

/// The largest velocity the targets cover, sqrt(d g).
pub const MAX_VELOCITY: f64 = 10.0;

/// Q = min(c (A - k_low) v, C sqrt(mu) (A - k)^(3/2)).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Piecewise {
    pub slope_c: f64,
    pub slope_k: f64,
    pub beverloo_c: f64,
    pub beverloo_k: f64,
}

impl Piecewise {
    pub const PAPER: Piecewise = Piecewise {
        slope_c: 1.0,
        slope_k: PAPER_K,
        beverloo_c: PAPER_C,
        beverloo_k: PAPER_K,
    };

    /// The piecewise law with `analyze`'s fits across groups, if it has them.
    pub fn fitted(f: &GlobalFits) -> Option<Piecewise> {
        let s = f.slope_vs_aperture.ok()?;
        let b = f.beverloo.ok()?;
        Some(Piecewise {
            slope_c: s.c.ours.value,
            slope_k: s.k_low.ours.value,
            beverloo_c: b.c.ours.value,
            beverloo_k: b.k.ours.value,
        })
    }

    pub fn flow_rate(&self, aperture: f64, friction: f64, v: f64) -> f64 {
        let low = self.slope_c * (aperture - self.slope_k) * v;
        let sat =
            self.beverloo_c * friction.sqrt() * (aperture - self.beverloo_k).max(0.0).powf(1.5);
        low.min(sat)
    }
}

/// One simulated point beside the laws.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub aperture: f64,
    pub friction: f64,
    pub v: f64,
    pub q: f64,
    pub q_err: f64,
    pub p: f64,
    pub q_model: f64,
    pub p_model: f64,
    pub q_paper: f64,
    pub q_fitted: Option<f64>,
    pub transition: bool,
}

/// Largest and mean relative error of Q, percent, and the worst point (A, mu, v).
#[derive(Clone, Debug, Serialize, Default)]
pub struct ErrorStats {
    pub points: usize,
    pub max_percent: f64,
    pub mean_percent: f64,
    pub worst: Option<[f64; 3]>,
}

#[derive(Clone, Debug, Serialize)]
pub struct LawErrors {
    pub all: ErrorStats,
    pub transition: ErrorStats,
}

/// Per (A, mu): v_c and the largest errors.
#[derive(Clone, Debug, Serialize)]
pub struct GroupCheck {
    pub aperture: f64,
    pub friction: f64,
    pub v_c_measured: Option<f64>,
    pub v_c_bracket: Option<[f64; 2]>,
    pub v_c_model: f64,
    pub v_c_within_grid: Option<bool>,
    pub q_max_percent: f64,
    pub p_max_abs_err: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub rows: Vec<Row>,
    pub model: LawErrors,
    pub paper: LawErrors,
    pub fitted: Option<LawErrors>,
    pub fitted_constants: Option<Piecewise>,
    pub groups: Vec<GroupCheck>,
    pub p_max_abs_err: f64,
}

fn stats<'a>(rows: impl Iterator<Item = (&'a Row, f64)>) -> ErrorStats {
    let mut s = ErrorStats::default();
    let mut sum = 0.0;
    for (r, q) in rows {
        let e = 100.0 * (q / r.q - 1.0).abs();
        s.points += 1;
        sum += e;
        if e > s.max_percent || s.worst.is_none() {
            s.max_percent = e;
            s.worst = Some([r.aperture, r.friction, r.v]);
        }
    }
    s.mean_percent = if s.points > 0 {
        sum / s.points as f64
    } else {
        0.0
    };
    s
}

fn law_errors(rows: &[Row], q: impl Fn(&Row) -> f64) -> LawErrors {
    LawErrors {
        all: stats(rows.iter().map(|r| (r, q(r)))),
        transition: stats(rows.iter().filter(|r| r.transition).map(|r| (r, q(r)))),
    }
}

/// The model (and the baselines) against every point with v <= 10 of the analysed results.
pub fn compare(model: &ModelFile, a: &Analysis) -> Comparison {
    let c = &model.constants;
    let fitted = Piecewise::fitted(&a.fits);
    let mut rows = Vec::new();
    let mut groups = Vec::new();
    for g in &a.groups {
        let (am, mu) = (g.aperture, g.friction);
        let vc_model = c.critical_velocity(am, mu);
        let vc = g.v_c.value().unwrap_or(vc_model);
        let first = rows.len();
        for p in g.points.iter().filter(|p| p.v <= MAX_VELOCITY && p.q > 0.0) {
            rows.push(Row {
                aperture: am,
                friction: mu,
                v: p.v,
                q: p.q,
                q_err: p.q_err,
                p: p.p,
                q_model: c.flow_rate(am, mu, p.v),
                p_model: c.p_belt_velocity(am, mu, p.v),
                q_paper: Piecewise::PAPER.flow_rate(am, mu, p.v),
                q_fitted: fitted.map(|f| f.flow_rate(am, mu, p.v)),
                transition: p.v > 0.1 * vc && p.v < 2.0 * vc,
            });
        }
        let mine = &rows[first..];
        groups.push(GroupCheck {
            aperture: am,
            friction: mu,
            v_c_measured: g.v_c.value(),
            v_c_bracket: g.v_c.bracket(),
            v_c_model: vc_model,
            v_c_within_grid: g
                .v_c
                .value()
                .zip(g.v_c.bracket())
                .map(|(m, [lo, hi])| (vc_model - m).abs() <= hi - lo),
            q_max_percent: stats(mine.iter().map(|r| (r, r.q_model))).max_percent,
            p_max_abs_err: mine
                .iter()
                .map(|r| (r.p_model - r.p).abs())
                .fold(0.0, f64::max),
        });
    }
    Comparison {
        model: law_errors(&rows, |r| r.q_model),
        paper: law_errors(&rows, |r| r.q_paper),
        fitted: fitted.map(|_| law_errors(&rows, |r| r.q_fitted.unwrap_or(f64::NAN))),
        fitted_constants: fitted,
        p_max_abs_err: groups.iter().map(|g| g.p_max_abs_err).fold(0.0, f64::max),
        groups,
        rows,
    }
}

fn stats_line(name: &str, e: &LawErrors) -> String {
    let worst = |s: &ErrorStats| {
        s.worst
            .map(|[a, m, v]| format!("A = {a} d, mu = {m}, v = {v}"))
            .unwrap_or_default()
    };
    format!(
        "| {name} | {:.1} ({}) | {:.1} | {:.1} ({}) | {:.1} |\n",
        e.all.max_percent,
        worst(&e.all),
        e.all.mean_percent,
        e.transition.max_percent,
        worst(&e.transition),
        e.transition.mean_percent
    )
}

/// The comparison as Markdown tables (summary, per group, per point).
pub fn markdown(c: &Comparison) -> String {
    let n_all = c.model.all.points;
    let n_tr = c.model.transition.points;
    let mut s = format!(
        "| law | largest error of Q over all {n_all} points [%] | mean [%] | largest over the {n_tr} transition points [%] | mean [%] |\n|---|---|---|---|---|\n"
    );
    s.push_str(&stats_line("arch-and-belt model", &c.model));
    s.push_str(&stats_line(
        "paper's piecewise law, paper's constants",
        &c.paper,
    ));
    if let (Some(f), Some(k)) = (&c.fitted, &c.fitted_constants) {
        let name = format!(
            "piecewise law fitted on every group ({:.3} (A - {:.2} d) v, {:.3} sqrt(mu g) (A - {:.2} d)^1.5)",
            k.slope_c, k.slope_k, k.beverloo_c, k.beverloo_k
        );
        s.push_str(&stats_line(&name, f));
    }
    s.push_str("\n| A [d] | mu | v_c measured [sqrt(d g)] | bracket | v_c model | within the grid | largest error of Q [%] | largest error of P |\n|---|---|---|---|---|---|---|---|\n");
    for g in &c.groups {
        let fmt = |x: Option<f64>| x.map_or("–".into(), |x| format!("{x:.3}"));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {:.3} | {} | {:.1} | {:.3} |\n",
            g.aperture,
            g.friction,
            fmt(g.v_c_measured),
            g.v_c_bracket
                .map_or("–".into(), |[a, b]| format!("[{a}, {b}]")),
            g.v_c_model,
            g.v_c_within_grid
                .map_or("–", |w| if w { "yes" } else { "no" }),
            g.q_max_percent,
            g.p_max_abs_err
        ));
    }
    s.push_str("\n| A [d] | mu | v [sqrt(d g)] | Q sim [disks/sqrt(d/g)] | Q model | error [%] | Q paper's law | error [%] | P sim | P model | transition |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &c.rows {
        s.push_str(&format!(
            "| {} | {} | {} | {:.3} ± {:.3} | {:.3} | {:+.1} | {:.3} | {:+.1} | {:.3} | {:.3} | {} |\n",
            r.aperture,
            r.friction,
            r.v,
            r.q,
            r.q_err,
            r.q_model,
            100.0 * (r.q_model / r.q - 1.0),
            r.q_paper,
            100.0 * (r.q_paper / r.q - 1.0),
            r.p,
            r.p_model,
            if r.transition { "yes" } else { "" }
        ));
    }
    s
}
