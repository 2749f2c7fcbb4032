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
/// [`RENAMED_KEYS`]), keeping each section's key order. A key given under both names is
/// refused: one of the two values would be dropped unseen.
fn rename_old_keys(root: &mut Value) -> Result<(), ConfigError> {
    for (old, new) in RENAMED_KEYS {
        let (section, leaf) = old.split_once('.').expect("dotted");
        if let Some(obj) = root.get_mut(section).and_then(Value::as_object_mut) {
            if obj.contains_key(leaf) {
                let new_leaf = current_key(old).split_once('.').expect("dotted").1;
                if obj.contains_key(new_leaf) {
                    return Err(ConfigError::Invalid {
                        key: new.into(),
                        reason: format!(
                            "given twice: under its name and under its old name `{old}`; keep one"
                        ),
                    });
                }
                rename_in_place(obj, leaf, new_leaf);
            }
        }
    }
    Ok(())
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

/// Whether a `--set` value is meant as JSON: an object, an array, a quoted string or a number.
/// Anything else is a bare word, taken as a string (`run.mode=continuous`).
fn looks_like_json(raw: &str) -> bool {
    raw.starts_with(['{', '[', '"', '-']) || raw.starts_with(|c: char| c.is_ascii_digit())
}

/// The value of a `--set` for `key`: its JSON, or the bare word as a string.
fn set_value(key: &str, raw: &str) -> Result<Value, ConfigError> {
    match parse_strict(raw, key) {
        Ok(v) => Ok(v),
        Err(Strict::Duplicate { key: dup, .. }) => Err(duplicate(dup, "in the --set value")),
        Err(Strict::Malformed(e)) if looks_like_json(raw) => Err(ConfigError::SetJson {
            key: key.into(),
            value: raw.into(),
            reason: e.to_string(),
        }),
        Err(Strict::Malformed(_)) => Ok(Value::String(raw.into())),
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
            obj.insert((*part).into(), set_value(key, raw.trim())?);
            return Ok(());
        }
        node = obj.get_mut(*part).unwrap();
    }
    unreachable!("split always yields at least one part")
}

/// Why a JSON text was not read: not JSON, or JSON with a key given twice in one object.
enum Strict {
    Malformed(serde_json::Error),
    Duplicate { key: String, line: usize },
}

/// A JSON value that refuses a key given twice in one object (serde_json keeps the last one
/// silently), naming it by its dotted path below `at`.
struct Unique<'a> {
    at: String,
    duplicate: &'a std::cell::RefCell<Option<String>>,
}

impl Unique<'_> {
    fn below(&self, at: String) -> Self {
        Unique {
            at,
            duplicate: self.duplicate,
        }
    }
}

impl<'de> serde::de::DeserializeSeed<'de> for Unique<'_> {
    type Value = Value;
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for Unique<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, b: bool) -> Result<Value, E> {
        Ok(Value::Bool(b))
    }
    fn visit_i64<E>(self, x: i64) -> Result<Value, E> {
        Ok(Value::from(x))
    }
    fn visit_u64<E>(self, x: u64) -> Result<Value, E> {
        Ok(Value::from(x))
    }
    fn visit_f64<E>(self, x: f64) -> Result<Value, E> {
        Ok(Value::from(x))
    }
    fn visit_str<E>(self, s: &str) -> Result<Value, E> {
        Ok(Value::String(s.into()))
    }
    fn visit_string<E>(self, s: String) -> Result<Value, E> {
        Ok(Value::String(s))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(v) =
            seq.next_element_seed(self.below(format!("{}[{}]", self.at, items.len())))?
        {
            items.push(v);
        }
        Ok(Value::Array(items))
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut obj = Map::new();
        while let Some(k) = map.next_key::<String>()? {
            let at = if self.at.is_empty() {
                k.clone()
            } else {
                format!("{}.{k}", self.at)
            };
            if obj.contains_key(&k) {
                *self.duplicate.borrow_mut() = Some(at);
                return Err(serde::de::Error::custom("a key given twice"));
            }
            let v = map.next_value_seed(self.below(at))?;
            obj.insert(k, v);
        }
        Ok(Value::Object(obj))
    }
}

/// Parses JSON `text` as serde_json does, but refuses a key given twice in one object; keys are
/// named by their dotted path below `at` ("" for a whole config).
fn parse_strict(text: &str, at: &str) -> Result<Value, Strict> {
    let duplicate = std::cell::RefCell::new(None);
    let mut de = serde_json::Deserializer::from_str(text);
    let seed = Unique {
        at: at.into(),
        duplicate: &duplicate,
    };
    let parsed = serde::de::DeserializeSeed::deserialize(seed, &mut de).and_then(|v| {
        de.end()?;
        Ok(v)
    });
    parsed.map_err(|e| match duplicate.take() {
        Some(key) => Strict::Duplicate {
            key,
            line: e.line(),
        },
        None => Strict::Malformed(e),
    })
}

fn duplicate(key: String, place: &str) -> ConfigError {
    ConfigError::Invalid {
        key,
        reason: format!("given twice ({place}); a key may appear only once"),
    }
}

/// A `disks.size` of kind `mono` with parameters: serde lets an internally tagged enum's unit
/// variant ignore the other keys, which `deny_unknown_fields` refuses everywhere else.
fn mono_with_parameters(root: &Value) -> Result<(), ConfigError> {
    let Some(size) = root["disks"]["size"].as_object() else {
        return Ok(());
    };
    match size.keys().find(|k| *k != "kind") {
        Some(k) if size.get("kind") == Some(&Value::from("mono")) => Err(ConfigError::Invalid {
            key: format!("disks.size.{k}"),
            reason: "unknown key: a disks.size of \"kind\": \"mono\" takes no parameters".into(),
        }),
        _ => Ok(()),
    }
}

impl Scenario {
    /// Reads a scenario: the embedded default, then `text` merged over it, then each `--set`.
    pub fn from_json_str(
        text: &str,
        source_name: &str,
        sets: &[String],
    ) -> Result<Self, ConfigError> {
        let mut root: Value = serde_json::from_str(PAPER_JSON).expect("embedded default parses");
        let patch = parse_strict(text, "").map_err(|e| match e {
            Strict::Duplicate { key, line } => {
                duplicate(key, &format!("again on line {line} of {source_name}"))
            }
            Strict::Malformed(e) => ConfigError::Malformed {
                source_name: source_name.into(),
                reason: e.to_string(),
            },
        })?;
        if !patch.is_object() {
            return Err(ConfigError::Malformed {
                source_name: source_name.into(),
                reason: "the top level must be a JSON object".into(),
            });
        }
        let mut patch = patch;
        rename_old_keys(&mut patch)?;
        merge(&mut root, patch);
        for s in sets {
            set_dotted(&mut root, s)?;
        }
        let scenario: Scenario = serde_path_to_error::deserialize(&root)
            .map_err(|e| super::messages::translate(&root, e))?;
        mono_with_parameters(&root)?;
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

    fn file(text: &str) -> String {
        Scenario::from_json_str(text, "a.json", &[])
            .unwrap_err()
            .to_string()
    }

    fn set(arg: &str) -> Result<Scenario, String> {
        Scenario::from_json_str("{}", "test", &[arg.into()]).map_err(|e| e.to_string())
    }

    #[test]
    fn a_key_given_twice_is_refused_by_its_path_and_line() {
        assert_eq!(
            file("{\"seed\": 1,\n \"seed\": 2}"),
            "config key `seed`: given twice (again on line 2 of a.json); a key may appear only once"
        );
        let e = file(
            r#"{"barrier": {"kind": "custom", "outlets": [{"name": "a", "from": [0, 0], "from": [1, 0], "to": [2, 0]}]}}"#,
        );
        assert!(
            e.starts_with("config key `barrier.outlets[0].from`: given twice"),
            "{e}"
        );
        let e = set(r#"disks.size={"kind": "mono", "kind": "uniform"}"#).unwrap_err();
        assert_eq!(e, "config key `disks.size.kind`: given twice (in the --set value); a key may appear only once");
        let e = file(r#"{"run": {"max_exits": 7, "max_crossings": 8}}"#);
        assert!(e.starts_with("config key `run.max_crossings`: given twice: under its name and under its old name `run.max_exits`"), "{e}");
        // The same key in two objects is two keys.
        assert!(Scenario::from_json_str(
            r#"{"belt": {"velocity": 2}, "settle": {"velocity": 2}}"#,
            "a.json",
            &[]
        )
        .is_ok());
    }

    #[test]
    fn a_set_value_that_starts_as_json_must_be_json() {
        for (arg, key, value) in [
            ("belt.velocity=[1,", "belt.velocity", "[1,"),
            (r#"disks.size={"kind":"#, "disks.size", r#"{"kind":"#),
            ("belt.velocity=1.5.2", "belt.velocity", "1.5.2"),
            ("belt.velocity=-x", "belt.velocity", "-x"),
            (r#"run.mode="continuous"#, "run.mode", r#""continuous"#),
        ] {
            let e = set(arg).unwrap_err();
            let head = format!("config key `{key}` = {value}: malformed JSON in --set (");
            assert!(e.starts_with(&head), "{arg}: {e}");
        }
        assert_eq!(
            set("run.mode=continuous").unwrap().run.mode,
            super::super::FeedMode::Continuous
        );
        assert_eq!(
            set(r#"run.mode="continuous""#).unwrap().run.mode,
            super::super::FeedMode::Continuous
        );
        assert_eq!(set("belt.velocity= 2 ").unwrap().belt.velocity, 2.0);
        let e = set("belt.velocity=fast").unwrap_err();
        assert_eq!(
            e,
            "config key `belt.velocity` = \"fast\": expected a number"
        );
        // An unknown key is named before its value is read.
        let e = set("belt.speed=[1,").unwrap_err();
        assert!(e.starts_with("config key `belt.speed`: unknown key"), "{e}");
    }

    #[test]
    fn mono_disks_take_no_parameters() {
        let e = set(r#"disks.size={"kind": "mono", "ratio": 3}"#).unwrap_err();
        assert!(
            e.starts_with("config key `disks.size.ratio`: unknown key"),
            "{e}"
        );
        let e = file(r#"{"disks": {"size": {"ratio": 3}}}"#);
        assert!(
            e.starts_with("config key `disks.size.ratio`: unknown key"),
            "{e}"
        );
        assert!(set(r#"disks.size={"kind": "mono"}"#).is_ok());
    }
}
