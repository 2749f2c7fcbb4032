//! The figure of `bench --scaling`: particle-steps per second and memory per disk of each
//! (engine, threads) series against N, log-log, one panel a file.

use super::chart::{self, Fig, Pt, Ser};
use crate::bench::BenchResult;
use std::path::Path;

/// One panel: `value` of each (engine, threads) series against N, log-log.
pub fn panel(
    rows: &[BenchResult],
    name: &'static str,
    y_label: &str,
    value: fn(&BenchResult) -> Option<f64>,
) -> Fig {
    let mut labels: Vec<String> = rows.iter().map(BenchResult::label).collect();
    labels.dedup();
    labels.sort();
    labels.dedup();
    let series: Vec<Ser> = labels
        .iter()
        .enumerate()
        .map(|(k, label)| Ser {
            label: label.replace(" x", ", threads: "),
            color: chart::COLORS[k % chart::COLORS.len()],
            shape: k,
            pts: rows
                .iter()
                .filter(|r| &r.label() == label)
                .filter_map(|r| {
                    let y = value(r).filter(|y| *y > 0.0)?;
                    Some(Pt {
                        x: r.disks as f64,
                        y,
                        lo: y,
                        hi: y,
                    })
                })
                .collect(),
            connect: true,
        })
        .collect();
    let ys = series.iter().flat_map(|s| s.pts.iter().map(|p| p.y));
    let (lo, hi) = ys.fold((f64::MAX, 0.0f64), |(a, b), y| (a.min(y), b.max(y)));
    Fig {
        name: name.to_string(),
        title: format!("{y_label} against the number of disks"),
        x_label: "N [disks]".into(),
        y_label: y_label.into(),
        x_log: true,
        y_log: true,
        x_range: (300.0, 2e6),
        // Room above the highest series for the legend, which would hide a point below.
        y_range: (lo.min(hi) / 2.0, hi * 5.0),
        series,
        lines: Vec::new(),
        arrows: Vec::new(),
        legend: plotters::chart::SeriesLabelPosition::UpperRight,
    }
}

/// Writes DIR/scaling_rate.{png,svg} and DIR/scaling_memory.{png,svg}.
pub fn write_figures(dir: &Path, rows: &[BenchResult]) -> anyhow::Result<()> {
    let rate = |r: &BenchResult| Some(r.particle_steps_per_second);
    chart::write_figure(
        dir,
        &panel(
            rows,
            "scaling_rate",
            "particle-steps per second [1/s]",
            rate,
        ),
    )?;
    let bytes = |r: &BenchResult| r.bytes_per_disk;
    chart::write_figure(
        dir,
        &panel(rows, "scaling_memory", "memory per disk [bytes]", bytes),
    )?;
    Ok(())
}
