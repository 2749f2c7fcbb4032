//! `run`: one discharge through `protocol::run`, as `beltsim-rapier run` makes it (the same
//! preflight, pack cache and stop request), with the GIL released while it steps.

use crate::interrupt::Watch;
use crate::scenario::PyScenario;
use beltsim::checkpoint::{Control, Store};
use beltsim::engine::EngineKind;
use beltsim::output::summary::{self, Summary};
use beltsim::protocol::pack_cache::{user_cache, PackCache};
use beltsim::protocol::preflight::{self, Preflight};
use beltsim::protocol::{self, Moment, PackSource, Progress, RunOptions, RunRecord};
use beltsim::scenario::Scenario;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};
use std::path::PathBuf;
use std::sync::atomic::AtomicUsize;

/// The engine named `name`, or a ValueError naming it.
pub fn engine_kind(name: &str) -> PyResult<EngineKind> {
    [EngineKind::Rapier, EngineKind::Reference]
        .into_iter()
        .find(|k| k.name() == name)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "engine = {name:?}: expected \"rapier\" or \"reference\""
            ))
        })
}

/// Where the settled pack is kept: `packs` a folder, False for none, None for the user's
/// cache as `run` keeps it (none for a checkpointed run: its settling is checkpointed instead).
pub fn pack_dir(packs: Option<&Bound<'_, PyAny>>, checkpointed: bool) -> PyResult<Option<PathBuf>> {
    match packs {
        None => Ok((!checkpointed).then(user_cache).flatten()),
        Some(p) if p.is_none() => Ok((!checkpointed).then(user_cache).flatten()),
        Some(p) if p.is_instance_of::<PyBool>() => match p.extract::<bool>()? {
            false => Ok(None),
            true => Ok(user_cache()),
        },
        Some(p) => Ok(Some(p.extract()?)),
    }
}

/// The reference engine's pool of threads, sized once per process (as `--threads` sizes it for
/// one command): by the first run that steps, to `threads` or all cores.
static POOL: std::sync::OnceLock<usize> = std::sync::OnceLock::new();

fn threads_once(threads: Option<usize>) -> PyResult<()> {
    use beltsim::engine::reference::threads::{check_count, use_threads};
    if let Some(n) = threads {
        check_count("threads", n).map_err(PyValueError::new_err)?;
    }
    let mut first = Ok(());
    let pool = *POOL.get_or_init(|| match use_threads(threads) {
        Ok(n) => n,
        Err(e) => {
            first = Err(e);
            0
        }
    });
    first.map_err(PyValueError::new_err)?;
    match threads {
        Some(n) if n != pool => Err(PyValueError::new_err(format!(
            "threads = {n}: this process's thread pool has {pool} threads already (it is sized once, by the first run)"
        ))),
        _ => Ok(()),
    }
}

/// The checks `run` makes before placing the first disk.
pub fn preflight(
    s: &Scenario,
    kind: EngineKind,
    threads: Option<usize>,
    force: bool,
) -> PyResult<()> {
    threads_once(threads)?;
    let pre = Preflight {
        force,
        resumed: false,
        outputs: vec![],
    };
    preflight::check(s, kind, &pre).map_err(|e| crate::ConfigError::new_err(format!("{e:#}")))
}

/// The record of one run: `summary` (the dict `run --json` prints), `crossings` and `flow`
/// (dicts of numpy columns), and the library's CSV texts.
#[pyclass(name = "Run", module = "beltsim", frozen)]
pub struct PyRun {
    #[pyo3(get)]
    summary: Py<PyAny>,
    #[pyo3(get)]
    crossings: Py<PyDict>,
    #[pyo3(get)]
    flow: Py<PyDict>,
    /// In `run.mode = "avalanches"`: the avalanches as numpy columns; else None.
    #[pyo3(get)]
    avalanches: Option<Py<PyDict>>,
    #[pyo3(get)]
    scenario: Py<PyScenario>,
    record: RunRecord,
    summary_value: Summary,
}

impl PyRun {
    pub fn new(py: Python<'_>, s: &PyScenario, record: RunRecord) -> PyResult<Self> {
        let summary_value = Summary::new(&s.inner, &record);
        Ok(PyRun {
            summary: crate::to_py(py, &summary_value)?.unbind(),
            crossings: crate::records::crossings(py, &record.crossings)?.unbind(),
            flow: crate::records::flow(py, &record.crossings)?.unbind(),
            avalanches: match &record.avalanches {
                Some(list) => Some(crate::records::avalanches(py, list)?.unbind()),
                None => None,
            },
            scenario: Py::new(py, s.clone())?,
            record,
            summary_value,
        })
    }
}

#[pymethods]
impl PyRun {
    /// crossings.csv as `run --out` writes it (shortest round-trip numbers).
    fn crossings_csv(&self) -> String {
        summary::crossings_csv(&self.record.crossings)
    }

    /// avalanches.csv as `run --out` writes it (the arches' disks included); None outside
    /// `run.mode = "avalanches"`.
    fn avalanches_csv(&self) -> Option<String> {
        self.record
            .avalanches
            .as_deref()
            .map(beltsim::compute::avalanches::csv)
    }

    /// The crossings as a pandas DataFrame, one row per crossing (`what="flow"`: the flow;
    /// `what="avalanches"`: the avalanches); ImportError when pandas is not installed.
    #[pyo3(signature = (what="crossings"))]
    fn to_pandas<'py>(&self, py: Python<'py>, what: &str) -> PyResult<Bound<'py, PyAny>> {
        let columns = match (what, &self.avalanches) {
            ("crossings", _) => self.crossings.bind(py),
            ("flow", _) => self.flow.bind(py),
            ("avalanches", Some(a)) => a.bind(py),
            ("avalanches", None) => {
                return Err(PyValueError::new_err(
                    "what = \"avalanches\": this run has none (run.mode is not \"avalanches\")",
                ))
            }
            _ => {
                return Err(PyValueError::new_err(format!(
                    "what = {what:?}: expected \"crossings\", \"flow\" or \"avalanches\""
                )))
            }
        };
        py.import("pandas")?.call_method1("DataFrame", (columns,))
    }

    /// flow.csv as `run --out` writes it.
    fn flow_csv(&self) -> String {
        summary::flow_csv(&self.record.crossings)
    }

    /// The summary as `run --json` prints it (one line of JSON).
    fn summary_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.summary_value).map_err(crate::runtime_error)
    }

    /// The readable summary `run` prints, every number with its unit.
    fn __str__(&self) -> String {
        self.summary_value.to_text()
    }

    /// Writes crossings.csv, flow.csv (in avalanches mode avalanches.csv and arches.svg) and
    /// summary.json into `dir` (each atomically), as `run --out`.
    fn write(&self, py: Python<'_>, dir: PathBuf) -> PyResult<()> {
        let (r, s) = (&self.record, &self.summary_value);
        py.detach(|| {
            std::fs::create_dir_all(&dir)
                .map_err(anyhow::Error::from)
                .and_then(|_| summary::write_run(&dir, r, s))
        })
        .map_err(|e| crate::runtime_error(format!("{e:#}")))
    }

    fn __repr__(&self) -> String {
        match &self.record.measurement {
            Some(m) => format!(
                "Run(Q = {:.4} ± {:.4} disks per sqrt(d/g), P = {:.3}, {} crossings, stopped: {})",
                m.flow_rate, m.flow_rate_err, m.p_belt_velocity, m.crossings, self.record.stop
            ),
            None => format!(
                "Run(no steady window, {} crossings, stopped: {})",
                self.record.crossings.len(),
                self.record.stop
            ),
        }
    }
}

/// run(scenario, engine="rapier", threads=None, progress=False, checkpoint=None, packs=None,
/// force=False) -> Run: one discharge, as `beltsim-rapier run` makes it.
#[pyfunction]
#[pyo3(signature = (scenario, engine="rapier", threads=None, progress=false, checkpoint=None, packs=None, force=false))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    scenario: &PyScenario,
    engine: &str,
    threads: Option<usize>,
    progress: bool,
    checkpoint: Option<PathBuf>,
    packs: Option<&Bound<'_, PyAny>>,
    force: bool,
) -> PyResult<PyRun> {
    let kind = engine_kind(engine)?;
    let s = &scenario.inner;
    preflight(s, kind, threads, force)?;
    let store = checkpoint.map(Store::new);
    let cache = pack_dir(packs, store.is_some())?.map(|d| PackCache::new(Some(d)));
    let stop = AtomicUsize::new(0);
    let (record, raised) = py.detach(|| {
        let watch = Watch::new(&stop);
        let ctl = Control {
            store: store.as_ref(),
            every: None,
            interrupt: Some(&stop),
        };
        let mut report = |p: Progress| {
            watch.poll();
            if progress {
                eprint!("\r{}   ", p.message());
            }
        };
        let mut observe = |_: &Moment, _: &mut dyn beltsim::engine::Engine| {
            watch.poll();
            Ok(())
        };
        let opts = RunOptions {
            progress: Some(&mut report),
            observer: Some(&mut observe),
            control: Some(&ctl),
            pack: PackSource::of_run(None, cache.as_ref()),
        };
        let record = protocol::run(s, kind, opts);
        if progress {
            eprintln!();
        }
        (record, watch.raised())
    });
    if let Some(e) = raised {
        return Err(e);
    }
    let record =
        record.map_err(|e| crate::runtime_error(format!("{:#}", anyhow::Error::from(e))))?;
    PyRun::new(py, scenario, record)
}
