//! Settled packs kept between the playground's runs, in memory only. A pack depends only on what
//! [`protocol::pack_key`] keeps (not on the belt velocity, nor on the aperture of the flat
//! barrier), so trying another belt velocity starts from the same pack at once instead of
//! settling again; a run from a kept pack is the same run (see [`protocol::Pack`]).

use crate::protocol::Pack;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Packs kept at most; then the store starts over (a pack of 3000 disks is about 150 kB).
const KEPT: usize = 16;

#[derive(Default)]
pub struct Packs {
    kept: Mutex<HashMap<String, Arc<Pack>>>,
}

impl Packs {
    fn kept(&self) -> std::sync::MutexGuard<'_, HashMap<String, Arc<Pack>>> {
        self.kept.lock().unwrap_or_else(|e| e.into_inner())
    }

    pub fn get(&self, key: &str) -> Option<Arc<Pack>> {
        self.kept().get(key).cloned()
    }

    pub fn keep(&self, key: String, pack: Arc<Pack>) {
        let mut kept = self.kept();
        if kept.len() >= KEPT {
            kept.clear();
        }
        kept.insert(key, pack);
    }
}
