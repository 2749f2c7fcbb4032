//! Reading a config: the embedded default, the file merged over it key by key, each `--set`,
//! and the keys that were renamed read under their new names.

use super::{ConfigError, Scenario, PAPER_JSON};
use serde_json::{Map, Value};

/// Config keys that were renamed: (old dotted key, new dotted key). The old names are still
/// read, with a one-line notice naming the new key, so that existing configs and scripts keep
/// working. ("crossing": a disk passing the counting line; "outlet": an opening.)
pub const RENAMED_KEYS: [(&str, &str); 4] = [
    ("run.max_exits", "run.max_crossings"),
    ("run.exit_distance", "run.removal_distance"),
    ("measure.transient_exits", "measure.transient_crossings"),
    ("barrier.exits", "barrier.outlets"),
];

/// The current name of a dotted key (the key itself if it was not renamed), with a notice on
/// stderr the first time an old name is seen in this process.
fn current_key(key: &str) -> &str {
    let Some(&(old, new)) = RENAMED_KEYS
        .iter()
        .find(|(old, _)| key == *old || key.starts_with(&format!("{old}[")))
    else {
        return key;
    };
    static SEEN: std::sync::Mutex<Vec<&str>> = std::sync::Mutex::new(Vec::new());
    let mut seen = SEEN.lock().unwrap_or_else(|e| e.into_inner());
    if !seen.contains(&old) {
        seen.push(old);
        eprintln!("notice: config key `{old}` is now `{new}` (the old name still works)");
    }
    new
}

/// Renames the key `from` of a JSON object to `to`, in its place (a digest depends on the order).
pub(super) fn rename_in_place(obj: &mut Map<String, Value>, from: &str, to: &str) {
    if obj.contains_key(from) {
        *obj = std::mem::take(obj)
            .into_iter()
            .map(|(k, v)| {
                if k == from {
                    (to.to_string(), v)
                } else {
                    (k, v)
                }
            })
            .collect();
    }
}

/// Moves the values of renamed keys in a config object to their new names (see
/// [`RENAMED_KEYS`]), keeping each section's key order.
fn rename_old_keys(root: &mut Value) {
    for (old, _) in RENAMED_KEYS {
        let (section, leaf) = old.split_once('.').expect("dotted");
        if let Some(obj) = root.get_mut(section).and_then(Value::as_object_mut) {
            if obj.contains_key(leaf) {
                let new_leaf = current_key(old).split_once('.').expect("dotted").1;
                rename_in_place(obj, leaf, new_leaf);
            }
        }
    }
}

/// Deep-merges `patch` into `base`: objects key by key, anything else replaced.
fn merge(base: &mut Value, patch: Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// Sets the dotted `key` of `root` to `value` (parsed as JSON, else taken as a string).
fn set_dotted(root: &mut Value, arg: &str) -> Result<(), ConfigError> {
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| ConfigError::SetSyntax { arg: arg.into() })?;
    let key = current_key(key.trim());
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(ConfigError::SetSyntax { arg: arg.into() });
    }
    let value =
        serde_json::from_str(raw.trim()).unwrap_or_else(|_| Value::String(raw.trim().into()));
    let mut node = root;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let obj = node.as_object_mut().ok_or_else(|| ConfigError::Invalid {
            key: parts[..i].join("."),
            reason: "is not a section, so it has no sub-keys".into(),
        })?;
        if !obj.contains_key(*part) {
            return Err(ConfigError::Invalid {
                key: key.into(),
                reason: "unknown key (`beltsim-rapier config --keys` lists them)".into(),
            });
        }
        if i + 1 == parts.len() {
            obj.insert((*part).into(), value);
            return Ok(());
        }
        node = obj.get_mut(*part).unwrap();
    }
    unreachable!("split always yields at least one part")
}

impl Scenario {
    /// Reads a scenario: the embedded default, then `text` merged over it, then each `--set`.
    pub fn from_json_str(
        text: &str,
        source_name: &str,
        sets: &[String],
    ) -> Result<Self, ConfigError> {
        let mut root: Value = serde_json::from_str(PAPER_JSON).expect("embedded default parses");
        let patch: Value = serde_json::from_str(text).map_err(|e| ConfigError::Malformed {
            source_name: source_name.into(),
            reason: e.to_string(),
        })?;
        if !patch.is_object() {
            return Err(ConfigError::Malformed {
                source_name: source_name.into(),
                reason: "the top level must be a JSON object".into(),
            });
        }
        let mut patch = patch;
        rename_old_keys(&mut patch);
        merge(&mut root, patch);
        for s in sets {
            set_dotted(&mut root, s)?;
        }
        let scenario: Scenario = serde_path_to_error::deserialize(&root)
            .map_err(|e| super::messages::translate(&root, e))?;
        scenario.validate()?;
        Ok(scenario)
    }

    /// Reads a scenario from a file (or the embedded default when `path` is None).
    pub fn load(path: Option<&std::path::Path>, sets: &[String]) -> Result<Self, ConfigError> {
        match path {
            None => Self::from_json_str("{}", "embedded default", sets),
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|e| ConfigError::Read {
                    path: p.display().to_string(),
                    reason: e.to_string(),
                })?;
                Self::from_json_str(&text, &p.display().to_string(), sets)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn old_key_names_are_read_as_the_new_ones() {
        let old = Scenario::from_json_str(
            r#"{"run": {"max_exits": 7, "exit_distance": 4.0}}"#,
            "test",
            &["measure.transient_exits=3".into()],
        )
        .unwrap();
        let new = Scenario::from_json_str(
            r#"{"run": {"max_crossings": 7, "removal_distance": 4.0}}"#,
            "test",
            &["measure.transient_crossings=3".into()],
        )
        .unwrap();
        assert_eq!(old, new);
        assert_eq!(new.run.max_crossings, Some(7));
        assert_eq!(new.measure.transient_crossings, 3);
    }
}
