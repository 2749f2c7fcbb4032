//! What a finished study gives: `best.json` (the best design's config, ready for `run`,
//! `render` and the playground), `REPORT.md` (the best designs, how far the best is from the
//! second in errors, the infeasible ones and why, the time the runs took) and the figures
//! (objective.png, surrogate_KEY.png, best-1.png .. best-3.png).

use super::ego::Surrogate;
use super::evaluations::{Evaluation, Status};
use super::Study;
use crate::figures::design::{key_unit, quantity_unit};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The feasible designs, best first (lowest score; ties: the earlier), each once: a design
/// proposed again (the same values and seeds, so the same runs) is ranked at its first
/// evaluation.
pub fn ranked(lines: &[Evaluation]) -> Vec<&Evaluation> {
    let mut ok: Vec<&Evaluation> = distinct(lines)
        .into_iter()
        .filter(|l| l.status == Status::Ok && l.score.is_some())
        .collect();
    ok.sort_by(|a, b| {
        a.score
            .unwrap()
            .total_cmp(&b.score.unwrap())
            .then(a.index.cmp(&b.index))
    });
    ok
}

/// Each design's first evaluation, in order.
pub fn distinct(lines: &[Evaluation]) -> Vec<&Evaluation> {
    let mut seen: Vec<&Evaluation> = Vec::new();
    for l in lines {
        if !seen.iter().any(|e| e.is_design(&l.parameters, &l.seeds)) {
            seen.push(l);
        }
    }
    seen
}

/// How many combined errors separate the best design's quantity from the second's.
pub fn separation(study: &Study, best: &Evaluation, second: &Evaluation) -> Option<f64> {
    let q = &study.objective.quantity;
    let ((a, ea), (b, eb)) = (best.quantity(q)?, second.quantity(q)?);
    let e = (ea * ea + eb * eb).sqrt();
    (e > 0.0).then(|| (a - b).abs() / e)
}

/// Writes best.json, the figures and REPORT.md into `out`; returns best.json's path (None when
/// no design was feasible).
pub fn write(study: &Study, lines: &[Evaluation], out: &Path) -> anyhow::Result<Option<PathBuf>> {
    let ranked = ranked(lines);
    let mut figures = vec![figure(
        out,
        &crate::figures::design::objective(study, lines),
    )?];
    let Some(best) = ranked.first() else {
        write_report(study, lines, &ranked, &figures, out)?;
        return Ok(None);
    };
    let scenario = study.scenario(&best.parameters, study.seeds.first().copied())?;
    let best_path = out.join("best.json");
    let text = serde_json::to_string_pretty(&scenario)? + "\n";
    crate::files::write_atomic(&best_path, text.as_bytes())?;
    match slices(study, lines, best) {
        Ok(all) => {
            for (k, slice) in all.iter().enumerate() {
                let f = crate::figures::design::surrogate_slice(study, lines, k, slice);
                figures.push(figure(out, &f)?);
            }
        }
        Err(e) => eprintln!("note: no surrogate figure: {e}"),
    }
    for (rank, l) in ranked.iter().take(3).enumerate() {
        figures.push(drawing(study, l, rank + 1, out)?);
    }
    write_report(study, lines, &ranked, &figures, out)?;
    Ok(Some(best_path))
}

fn figure(out: &Path, f: &crate::figures::chart::Fig) -> anyhow::Result<String> {
    crate::figures::chart::write_figure(out, f)?;
    Ok(format!("{}.png", f.name))
}

/// The surrogate of the objective's quantity, along each parameter through the best design:
/// (value, mean, standard deviation) at 101 values per parameter.
fn slices(
    study: &Study,
    lines: &[Evaluation],
    best: &Evaluation,
) -> Result<Vec<Vec<(f64, f64, f64)>>, String> {
    let q = &study.objective.quantity;
    let data: Vec<(Vec<f64>, (f64, f64))> = distinct(lines)
        .into_iter()
        .filter(|l| l.status == Status::Ok)
        .filter_map(|l| Some((study.unit_of(&l.parameters), l.quantity(q)?)))
        .collect();
    let (units, values): (Vec<_>, Vec<_>) = data.into_iter().unzip();
    let gp = Surrogate::fit(&units, &values)?;
    let at = study.unit_of(&best.parameters);
    (0..study.parameters.len())
        .map(|k| {
            let p = &study.parameters[k].1;
            let pts: Vec<Vec<f64>> = (0..=100)
                .map(|i| {
                    let mut u = at.clone();
                    u[k] = i as f64 / 100.0;
                    u
                })
                .collect();
            let pred = gp.predict(&pts)?;
            Ok(pts
                .iter()
                .zip(pred)
                .map(|(u, (m, s))| (p.min + u[k] * (p.max - p.min), m, s))
                .collect())
        })
        .collect()
}

/// The picture of a ranked design (its geometry and initial placement), its quantity in the
/// title.
fn drawing(study: &Study, l: &Evaluation, rank: usize, out: &Path) -> anyhow::Result<String> {
    let s = study.scenario(&l.parameters, study.seeds.first().copied())?;
    let plan = s.geometry_plan();
    let mut scene = crate::draw::scene::initial_placement(&s, &plan)?;
    let q = &study.objective.quantity;
    let (v, e) = l.quantity(q).unwrap_or((f64::NAN, f64::NAN));
    scene.note = Some(format!(
        "rank {rank}: {}   {q} = {v:.4} ± {e:.4} [{}]",
        parameters_text(&l.parameters),
        quantity_unit(q)
    ));
    let name = format!("best-{rank}.png");
    crate::draw::scene::write_scene(&out.join(&name), &scene)?;
    Ok(name)
}

fn parameters_text(p: &serde_json::Map<String, serde_json::Value>) -> String {
    p.iter()
        .map(|(k, v)| format!("{k} = {v} {}", key_unit(k)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn write_report(
    study: &Study,
    lines: &[Evaluation],
    ranked: &[&Evaluation],
    figures: &[String],
    out: &Path,
) -> anyhow::Result<()> {
    let q = &study.objective.quantity;
    let unit = quantity_unit(q);
    let mut r = String::new();
    writeln!(r, "# Study `{}`\n", study.name)?;
    writeln!(
        r,
        "{}; method `{}`, batches of {}, {} seeds per design ({:?}), engine `{}`; study id `{}`.\n",
        study.objective.describe(),
        study.method.name(),
        study.batch,
        study.seeds.len(),
        study.seeds,
        study.engine.name(),
        study.id
    )?;
    let designs = distinct(lines);
    let run_seconds: f64 = lines.iter().map(|l| l.run_seconds).sum();
    writeln!(
        r,
        "{} of {} evaluations done, of {} distinct designs ({} proposed again: not run again, \
         the same seeds giving the same runs); {} feasible, {} infeasible; the runs took \
         {run_seconds:.1} s of wall-clock time in all (one thread each).\n",
        lines.len(),
        study.budget,
        designs.len(),
        lines.len() - designs.len(),
        ranked.len(),
        designs.len() - ranked.len()
    )?;
    writeln!(
        r,
        "## Best designs\n\n| rank | evaluation | parameters | {q} [{unit}] |"
    )?;
    writeln!(r, "| --- | --- | --- | --- |")?;
    for (i, l) in ranked.iter().take(5).enumerate() {
        let (v, e) = l.quantity(q).unwrap_or((f64::NAN, f64::NAN));
        let params = parameters_text(&l.parameters);
        writeln!(
            r,
            "| {} | {} | {params} | {v:.4} ± {e:.4} |",
            i + 1,
            l.index
        )?;
    }
    match ranked {
        [a, b, ..] => match separation(study, a, b) {
            Some(z) => writeln!(
                r,
                "\nThe best design is {z:.2} combined errors from the second best{}.",
                if z < 2.0 {
                    ": within the noise, the two are not told apart"
                } else {
                    ""
                }
            )?,
            None => writeln!(r, "\nThe runs give no error to compare the best two with.")?,
        },
        _ => writeln!(r, "\nFewer than two feasible designs: nothing to compare.")?,
    }
    if ranked.is_empty() {
        writeln!(r, "\nNo design was feasible: no best.json.")?;
    } else {
        writeln!(
            r,
            "\n`best.json` is the best design's config (its first seed)."
        )?;
    }
    let infeasible: Vec<_> = designs.iter().filter(|l| l.status != Status::Ok).collect();
    if !infeasible.is_empty() {
        writeln!(r, "\n## Infeasible designs\n")?;
        for l in infeasible {
            let why = l.reason.as_deref().unwrap_or("?");
            writeln!(
                r,
                "- evaluation {}: {}: {why}",
                l.index,
                parameters_text(&l.parameters)
            )?;
        }
    }
    writeln!(r, "\n## Figures\n")?;
    for f in figures {
        writeln!(r, "![{f}]({f})")?;
    }
    crate::files::write_atomic(&out.join("REPORT.md"), r.as_bytes())?;
    Ok(())
}
