//! The cache of settled packs. A pack depends only on what [`protocol::pack_key`] keeps, not on
//! the belt velocity or the aperture, so the points of a sweep share it: it is settled once, kept
//! in memory for the workers, and written to `DIR/packs/` so that a resumed sweep reuses it too.

use crate::engine::EngineKind;
use crate::files::write_atomic;
use crate::protocol::{self, Pack};
use crate::scenario::Scenario;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

type Slot = Arc<OnceLock<Result<Arc<Pack>, String>>>;

pub struct PackCache {
    dir: Option<PathBuf>,
    slots: Mutex<HashMap<String, Slot>>,
    /// (packs settled here, wall seconds spent settling them)
    settled: Mutex<(usize, f64)>,
}

/// How a point got its pack.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Source {
    Settled,
    Reused,
}

impl Source {
    /// One line for the user: where the pack came from.
    pub fn said(&self, dir: &std::path::Path) -> String {
        match self {
            Source::Settled => format!("settled pack kept in {}", dir.display()),
            Source::Reused => format!(
                "settled pack read from {} (settling skipped)",
                dir.display()
            ),
        }
    }
}

impl PackCache {
    /// A cache that also keeps packs under `dir` (None: memory only).
    pub fn new(dir: Option<PathBuf>) -> Self {
        PackCache {
            dir,
            slots: Mutex::new(HashMap::new()),
            settled: Mutex::new((0, 0.0)),
        }
    }

    /// The pack of this scenario (settled on its `settle.engine`): from memory, from disk, or
    /// settled now (once, however many workers ask at the same time).
    pub fn get(
        &self,
        s: &Scenario,
        progress: &mut dyn FnMut(protocol::Progress),
    ) -> Result<(Arc<Pack>, Source), String> {
        let key = protocol::pack_key(s);
        let slot = self
            .slots
            .lock()
            .unwrap()
            .entry(key.clone())
            .or_default()
            .clone();
        let mut source = Source::Reused;
        let result = slot.get_or_init(|| {
            let file = self.dir.as_ref().map(|d| d.join(format!("{key}.json")));
            if let Some(pack) = file
                .as_ref()
                .and_then(|f| std::fs::read(f).ok())
                .and_then(|b| serde_json::from_slice::<Pack>(&b).ok())
            {
                return Ok(Arc::new(pack));
            }
            source = Source::Settled;
            let start = std::time::Instant::now();
            let pack = protocol::settle(s, progress).map_err(|e| e.to_string())?;
            {
                let mut st = self.settled.lock().unwrap();
                st.0 += 1;
                st.1 += start.elapsed().as_secs_f64();
            }
            if let (Some(dir), Some(file)) = (&self.dir, &file) {
                let _ = std::fs::create_dir_all(dir);
                write_atomic(
                    file,
                    serde_json::to_string(&pack)
                        .expect("a pack serializes")
                        .as_bytes(),
                )
                .map_err(|e| format!("cannot write pack cache {}: {e}", file.display()))?;
            }
            Ok(Arc::new(pack))
        });
        result.clone().map(|p| (p, source))
    }

    /// Packs settled by this cache and the wall seconds they took.
    pub fn settled(&self) -> (usize, f64) {
        *self.settled.lock().unwrap()
    }
}

/// The digest of the source this program was built from (`build.rs`): the user's pack cache is
/// kept per digest.
pub const SOURCE_DIGEST: &str = env!("BELTSIM_SOURCE_DIGEST");

/// Where `run` and `bench` keep settled packs unless told otherwise: the user's cache directory
/// (`$XDG_CACHE_HOME`, else `~/.cache`), one folder per build of the source
/// (`packs-VERSION-DIGEST`), since other code may settle the same key to another pack: the crate's
/// version alone stayed 0.1.0 while the settling changed, and an older pack was read back as this
/// code's. A directory the user names (`--packs`, a sweep's `packs/`) is read as it is.
pub fn user_cache_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .filter(|p| p.is_absolute())
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(base.join("beltsim-rapier").join(format!(
        "packs-{}-{SOURCE_DIGEST}",
        env!("CARGO_PKG_VERSION")
    )))
}

/// [`user_cache_dir`], with the packs of other builds removed the first time this build uses
/// it: nothing would read them again, and a pack takes about 140 bytes per disk.
pub fn user_cache() -> Option<PathBuf> {
    let dir = user_cache_dir()?;
    if !dir.exists() {
        if let Some(parent) = dir.parent() {
            for e in std::fs::read_dir(parent).into_iter().flatten().flatten() {
                let name = e.file_name();
                // `dir` does not exist yet, so every `packs-` folder here is another build's.
                if name.to_string_lossy().starts_with("packs-") {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
    }
    Some(dir)
}

/// One whole run of `s`, its settled pack from `dir` (settled and kept there on first use), so
/// that runs differing only in what happens after the opening skip the settling. The record
/// counts the pack's settling as [`protocol::run`] does, so it is the same record whether the
/// pack was settled now or read back (wall time aside).
pub fn run_from_cache(
    dir: &std::path::Path,
    s: &Scenario,
    kind: EngineKind,
    progress: &mut dyn FnMut(protocol::Progress),
    observe: &mut protocol::Observer,
) -> Result<(protocol::RunRecord, Source), protocol::RunError> {
    let start = std::time::Instant::now();
    let (pack, source) = PackCache::new(Some(dir.to_path_buf()))
        .get(s, progress)
        .map_err(protocol::RunError::Observer)?;
    let mut r = protocol::discharge_observed(s, kind, &pack, progress, observe)?;
    r.steps += pack.settle_steps;
    r.particle_steps += pack.particle_steps;
    r.wall_seconds = start.elapsed().as_secs_f64();
    Ok((r, source))
}
