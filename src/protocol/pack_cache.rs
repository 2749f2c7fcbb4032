//! The caches of settled packs, for `run`, `sweep` and `serve` alike. A pack depends only on what
//! [`pack_key`] keeps, not on the belt velocity or the aperture, so runs that differ only after
//! the opening share it: it is settled once (however many workers ask at the same time), kept in
//! memory, and written to a directory when the cache has one (a sweep's `DIR/packs/`, the user's
//! cache of `run`), so that a resumed sweep or a second run reuses it too. The playground's cache
//! is memory only and bounded.

use super::pack::{pack_key, Pack};
use super::{settle, Progress, RunError};
use crate::checkpoint::{Control, StopError};
use crate::engine::EngineKind;
use crate::files::write_atomic;
use crate::scenario::Scenario;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::atomic::AtomicUsize;
use std::sync::{Arc, Mutex};

/// A key's pack, once settled, or why its settling failed (kept, so that the other points of a
/// sweep do not settle it again only to fail the same way). A settling stopped by a request is
/// not kept: the next run settles afresh.
type Slot = Arc<Mutex<Option<Result<Arc<Pack>, String>>>>;

pub struct PackCache {
    dir: Option<PathBuf>,
    slots: Mutex<HashMap<String, Slot>>,
    /// The most packs kept in memory; past it the cache starts over (None: no bound).
    max_kept: Option<usize>,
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
            max_kept: None,
            settled: Mutex::new((0, 0.0)),
        }
    }

    /// A cache in memory only that keeps at most `max_kept` packs (the playground's: a pack of
    /// 3000 disks is about 150 kB).
    pub fn bounded(max_kept: usize) -> Self {
        PackCache {
            max_kept: Some(max_kept),
            ..PackCache::new(None)
        }
    }

    /// The pack of this key, if it is in memory now.
    pub fn kept(&self, s: &Scenario) -> Option<Arc<Pack>> {
        let slot = self
            .slots
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(&pack_key(s))
            .cloned()?;
        let held = slot.lock().unwrap_or_else(|e| e.into_inner());
        held.as_ref().and_then(|r| r.as_ref().ok()).cloned()
    }

    fn slot(&self, key: &str) -> Slot {
        let mut slots = self.slots.lock().unwrap_or_else(|e| e.into_inner());
        if !slots.contains_key(key) && self.max_kept.is_some_and(|m| slots.len() >= m) {
            slots.clear();
        }
        slots.entry(key.to_string()).or_default().clone()
    }

    /// The pack of this scenario (settled on its `settle.engine`): from memory, from disk, or
    /// settled now (once, however many workers ask at the same time). `run_engine` discharges it
    /// next (its memory is checked with the settling's); `stop` is the stop request the settling
    /// polls (a signal, the server's DELETE).
    pub fn get(
        &self,
        s: &Scenario,
        run_engine: EngineKind,
        progress: &mut dyn FnMut(Progress),
        stop: Option<&AtomicUsize>,
    ) -> Result<(Arc<Pack>, Source), RunError> {
        let key = pack_key(s);
        let slot = self.slot(&key);
        let mut held = slot.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(kept) = held.as_ref() {
            return kept
                .clone()
                .map(|p| (p, Source::Reused))
                .map_err(RunError::Cached);
        }
        let file = self.dir.as_ref().map(|d| d.join(format!("{key}.json")));
        if let Some(pack) = file
            .as_ref()
            .and_then(|f| std::fs::read(f).ok())
            .and_then(|b| serde_json::from_slice::<Pack>(&b).ok())
        {
            let pack = Arc::new(pack);
            *held = Some(Ok(pack.clone()));
            return Ok((pack, Source::Reused));
        }
        let start = std::time::Instant::now();
        let ctl = Control {
            interrupt: stop,
            ..Control::default()
        };
        let pack = match settle(s, run_engine, progress, &ctl, None) {
            Ok(pack) => pack,
            Err(e @ RunError::Stopped(StopError::Interrupted(_))) => return Err(e),
            Err(e) => {
                *held = Some(Err(e.to_string()));
                return Err(e);
            }
        };
        {
            let mut st = self.settled.lock().unwrap_or_else(|e| e.into_inner());
            st.0 += 1;
            st.1 += start.elapsed().as_secs_f64();
        }
        if let (Some(dir), Some(file)) = (&self.dir, &file) {
            // The cache only saves time: a directory that cannot take the pack is a warning, and
            // the run goes on with the pack in memory.
            let text = serde_json::to_string(&pack).expect("a pack serializes");
            let kept =
                std::fs::create_dir_all(dir).and_then(|_| write_atomic(file, text.as_bytes()));
            if let Err(e) = kept {
                eprintln!(
                    "warning: cannot keep the settled pack in {}: {e}; going on without the cache",
                    dir.display()
                );
            }
        }
        let pack = Arc::new(pack);
        *held = Some(Ok(pack.clone()));
        Ok((pack, Source::Settled))
    }

    /// How this cache's packs came: settled here if any was, else read back.
    pub fn source(&self) -> Source {
        match self.settled().0 {
            0 => Source::Reused,
            _ => Source::Settled,
        }
    }

    /// Packs settled by this cache and the wall seconds they took.
    pub fn settled(&self) -> (usize, f64) {
        *self.settled.lock().unwrap_or_else(|e| e.into_inner())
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
