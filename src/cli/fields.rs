//! The `run --fields` options, and `plot-fields DIR...`.

/// `plot-fields DIR...`: the maps of each directory (written there) and the profiles and
/// detachment curves, of each or of all together (into --out).
#[derive(clap::Args, Debug)]
pub struct PlotFieldsArgs {
    /// Directories written by `run --fields`.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Where the joint profiles go when several directories are given.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn plot(args: PlotFieldsArgs) -> anyhow::Result<()> {
    crate::draw::font::register_fonts()?;
    let runs = args
        .dirs
        .iter()
        .map(|d| plot::Loaded::read(d))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut written = Vec::new();
    for l in &runs {
        written.extend(plot::maps(l)?);
        written.extend(plot::profiles(std::slice::from_ref(l), &l.dir)?);
    }
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out)?;
        written.extend(plot::profiles(&runs, out)?);
    }
    for p in written {
        println!("{}", p.display());
    }
    Ok(())
}

use crate::compute::fields::kernel::KernelKind;
use crate::compute::fields::{output, FieldSampler, FieldSettings, Fields};
use crate::figures::fields as plot;
use crate::protocol::RunRecord;
use crate::scenario::Scenario;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct FieldsArgs {
    /// Coarse-grain the discharge's steady window into DIR (fields.csv, profiles.csv,
    /// detachment.csv, fields.json).
    #[arg(long, value_name = "DIR")]
    pub fields: Option<PathBuf>,
    /// Grid spacing of the fields [d].
    #[arg(long, value_name = "H", default_value_t = 0.25, requires = "fields")]
    pub fields_spacing: f64,
    /// Kernel width (standard deviation per axis) [d].
    #[arg(long, value_name = "W", default_value_t = 0.5, requires = "fields")]
    pub fields_width: f64,
    /// Kernel shape.
    #[arg(long, value_enum, default_value = "gaussian", requires = "fields")]
    pub fields_kernel: KernelKind,
    /// Steps between two samples.
    #[arg(long, value_name = "K", default_value_t = 500, requires = "fields")]
    pub fields_every: u64,
    /// Sample the discharge times T0:T1 [sqrt(d/g)] instead of the steady window.
    #[arg(long, value_name = "T0:T1", requires = "fields")]
    pub fields_window: Option<String>,
    /// Detachment line: where |v - v_belt| / v first exceeds this above an outlet.
    #[arg(long, value_name = "F", default_value_t = 0.5, requires = "fields")]
    pub fields_detachment: f64,
}

impl FieldsArgs {
    fn settings(&self) -> anyhow::Result<FieldSettings> {
        let window = match &self.fields_window {
            None => None,
            Some(w) => {
                let parsed = w
                    .split_once(':')
                    .and_then(|(a, b)| Some([a.trim().parse().ok()?, b.trim().parse().ok()?]));
                Some(parsed.ok_or_else(|| {
                    anyhow::anyhow!(
                        "fields option `--fields-window` = {w}: expected T0:T1, e.g. 100:400"
                    )
                })?)
            }
        };
        Ok(FieldSettings {
            spacing: self.fields_spacing,
            width: self.fields_width,
            kernel: self.fields_kernel,
            every: self.fields_every,
            window,
            detachment: self.fields_detachment,
        })
    }

    /// The sampler, when asked for: settings checked, directory ready.
    pub fn sampler(&self, s: &Scenario) -> anyhow::Result<Option<FieldSampler>> {
        let Some(dir) = &self.fields else {
            return Ok(None);
        };
        let settings = self.settings_for(s)?;
        output::prepare(dir)?;
        Ok(Some(FieldSampler::new(settings, s, &s.geometry())))
    }

    /// The settings, checked against the extent and the duration of `s`'s runs.
    fn settings_for(&self, s: &Scenario) -> anyhow::Result<FieldSettings> {
        let settings = self.settings()?;
        let r = crate::compute::fields::probes::Grid::extent(&s.geometry());
        let size = r.max - r.min;
        settings.check((size.x, size.y), s.run.max_time)?;
        Ok(settings)
    }

    /// The settings and directory of a sweep's fields, when asked for (checked on its first
    /// point; each point writes into DIR/point-INDEX/).
    pub fn for_sweep(
        &self,
        sweep: &crate::sweep::Sweep,
    ) -> anyhow::Result<Option<(FieldSettings, PathBuf)>> {
        let (Some(dir), Some(first)) = (&self.fields, sweep.points.first()) else {
            return Ok(None);
        };
        let settings = self.settings_for(&first.scenario)?;
        crate::files::check_writable_dir("--fields", dir).map_err(anyhow::Error::msg)?;
        Ok(Some((settings, dir.clone())))
    }

    /// Writes the fields of a finished run.
    pub fn finish(
        &self,
        sampler: Option<FieldSampler>,
        s: &Scenario,
        r: &RunRecord,
    ) -> anyhow::Result<()> {
        let (Some(dir), Some(sampler)) = (&self.fields, sampler) else {
            return Ok(());
        };
        let g = s.geometry();
        let f = Fields::from_sampler(sampler, &g, s.measure.batches as usize, r.discharge_time)?;
        output::write(dir, &f, s, r.engine.name(), r.measurement.as_ref())?;
        eprintln!("fields ({} samples) in {}", f.window.samples, dir.display());
        Ok(())
    }
}
