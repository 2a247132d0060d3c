//! Configurations built from others: a file that `extends` a base and `set`s fields
//! ([`read_config`]), and the `--set PATH=VALUE` overrides of the binaries
//! ([`apply_overrides`]); both change fields by the same dotted paths.

use super::parse_json;
use anyhow::{Context, Result, anyhow, bail};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize};
use std::path::{Path, PathBuf};

/// How many configuration files one `extends` chain may hold: 16.
pub const MAX_EXTENDS_DEPTH: usize = 16;

/// Read a configuration file that may build on another one.
///
/// A plain file is [`read_json`](super::read_json). A file whose top level has `extends` is a
/// base file plus changes: `{"extends": "beyond.json", "set": {"name": "geodesic",
/// "settings.geodesic.margin": 0.1}}`. The base (a path relative to this file's directory) is
/// read the same way, so chains work; then each `set` entry, in the file's order, replaces one
/// field of the base's effective configuration, with the paths
/// and values of `--set` ([`apply_overrides`]: dotted fields, array indices, `*`; fields at their
/// defaults are reachable). The result is parsed again, so an unknown field or a wrong type is
/// an error naming the file and the field. `extends` and `set` are the only fields such a file
/// may have. Relative paths of the result (maps, plans) resolve against the extending file's
/// directory, as for any file: a file that extends one in another directory sets them again.
/// A cycle, a missing base or a chain longer than [`MAX_EXTENDS_DEPTH`] is an error
/// naming the files.
pub fn read_config<T: Serialize + DeserializeOwned>(path: &Path) -> Result<T> {
    read_config_chain(path, &mut Vec::new())
}

/// The `extends` form of a configuration file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Extending {
    extends: String,
    #[serde(default)]
    set: OrderedFields,
}

/// A JSON object's entries in the order the file gives them.
#[derive(Default)]
struct OrderedFields(Vec<(String, serde_json::Value)>);

impl<'de> Deserialize<'de> for OrderedFields {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = OrderedFields;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("an object of field paths and their values")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<OrderedFields, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = map.next_entry::<String, serde_json::Value>()? {
                    out.push(entry);
                }
                Ok(OrderedFields(out))
            }
        }
        d.deserialize_map(Visitor)
    }
}

fn read_config_chain<T: Serialize + DeserializeOwned>(
    path: &Path,
    chain: &mut Vec<PathBuf>,
) -> Result<T> {
    let source = path.display().to_string();
    let text = crate::output::read_text_bounded(path, crate::output::MAX_JSON_BYTES)?;
    let top: serde_json::Value = parse_json(&text, &source)?;
    if top.get("extends").is_none() {
        return parse_json(&text, &source);
    }
    let ext: Extending = parse_json(&text, &source)?;
    if ext.extends.is_empty() || Path::new(&ext.extends).is_absolute() {
        bail!(
            "{source}: field `extends`: `{}` is not a file name relative to this file's directory",
            ext.extends
        );
    }
    let here = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    chain.push(here);
    if chain.len() > MAX_EXTENDS_DEPTH {
        bail!("{source}: field `extends`: a chain of more than {MAX_EXTENDS_DEPTH} files");
    }
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&ext.extends);
    if let Ok(b) = std::fs::canonicalize(&base_path)
        && chain.contains(&b)
    {
        let names: Vec<String> = chain
            .iter()
            .chain(std::iter::once(&b))
            .map(|p| {
                p.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            })
            .collect();
        bail!(
            "{source}: field `extends`: a cycle ({})",
            names.join(" extends ")
        );
    }
    let base: T = read_config_chain(&base_path, chain)
        .with_context(|| format!("{source}: field `extends`: base `{}`", ext.extends))?;
    chain.pop();
    let mut value = serde_json::to_value(&base)?;
    for (field, v) in &ext.set.0 {
        set_dotted(&mut value, field, v, true)
            .map_err(|e| anyhow!("{source}: field `set.{field}`: {e}"))?;
    }
    serde_path_to_error::deserialize(value).map_err(|e| {
        anyhow!(
            "{source} (extends `{}`): field `{}`: {}",
            ext.extends,
            e.path(),
            e.inner()
        )
    })
}

/// Apply `--set PATH=VALUE` overrides to a parsed configuration and parse it again.
///
/// `PATH` is dotted through the configuration's JSON form (`settings.svi.epochs`); a number
/// indexes an array (`methods.1.settings.svi.epochs`) and `*` stands for every element or field
/// (`methods.*.settings.svi.epochs`). `VALUE` is JSON (`200`, `true`, `"informative"`), or a
/// bare string when it does not parse as JSON (`informative`). A path that names no field is an
/// error naming the override, the missing field and the fields there are; so is a value of the
/// wrong type. The caller validates the result as it validates a file.
pub fn apply_overrides<T: Serialize + DeserializeOwned>(
    cfg: &T,
    sets: &[String],
    source: &str,
) -> Result<T> {
    let mut v = serde_json::to_value(cfg)?;
    for set in sets {
        let (path, value) = set
            .split_once('=')
            .ok_or_else(|| anyhow!("--set `{set}`: expected PATH=VALUE"))?;
        let value: serde_json::Value = serde_json::from_str(value)
            .unwrap_or_else(|_| serde_json::Value::String(value.to_string()));
        set_dotted(&mut v, path, &value, false).map_err(|e| anyhow!("--set `{set}`: {e}"))?;
    }
    serde_path_to_error::deserialize(v).map_err(|e| {
        anyhow!(
            "{source} with --set {}: field `{}`: {}",
            sets.join(" "),
            e.path(),
            e.inner()
        )
    })
}

/// Set the field at the dotted `path` (`settings.svi.epochs`, `methods.*.name`) under `v` to
/// `value` ([`set_path`]); an empty field name in it is an error.
fn set_dotted(
    v: &mut serde_json::Value,
    path: &str,
    value: &serde_json::Value,
    create: bool,
) -> std::result::Result<(), String> {
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(format!("empty field name in `{path}`"));
    }
    set_path(v, &keys, value, "", create)
}

/// Set the field at `keys` under `v` (at path `at`) to `value`. With `create`, a last field that
/// the object lacks is added (an option left out of the serialised form when unset, such as
/// `planner`); the parse that follows refuses it when it is no field of the type.
fn set_path(
    v: &mut serde_json::Value,
    keys: &[&str],
    value: &serde_json::Value,
    at: &str,
    create: bool,
) -> std::result::Result<(), String> {
    let Some((&key, rest)) = keys.split_first() else {
        *v = value.clone();
        return Ok(());
    };
    let join = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    let here = join(key);
    let place = if at.is_empty() { "the top level" } else { at };
    match v {
        serde_json::Value::Object(map) if key == "*" => {
            for (k, child) in map.iter_mut() {
                set_path(child, rest, value, &join(k), create)?;
            }
            Ok(())
        }
        serde_json::Value::Object(map) => match map.get_mut(key) {
            Some(child) => set_path(child, rest, value, &here, create),
            None if create && rest.is_empty() => {
                map.insert(key.to_string(), value.clone());
                Ok(())
            }
            None => Err(format!(
                "no field `{key}` in {place} (fields: {})",
                map.keys().cloned().collect::<Vec<_>>().join(", ")
            )),
        },
        serde_json::Value::Array(items) if key == "*" => {
            for (i, child) in items.iter_mut().enumerate() {
                set_path(child, rest, value, &join(&i.to_string()), create)?;
            }
            Ok(())
        }
        serde_json::Value::Array(items) => {
            let n = items.len();
            let i: usize = key
                .parse()
                .map_err(|_| format!("{place} is a list: index it with 0..{n} or *"))?;
            let child = items
                .get_mut(i)
                .ok_or_else(|| format!("{place} has {n} elements, no index {i}"))?;
            set_path(child, rest, value, &here, create)
        }
        _ => Err(format!(
            "{place} is a value, not an object: no field `{key}`"
        )),
    }
}

/// The configuration name with its `--set` overrides appended (`paper+settings.svi.epochs=200`),
/// the default output directory name of an overridden run; characters other than letters,
/// digits and `.=+,_-` become `_`. An override of `name` itself is taken as it is.
pub fn overridden_name(name: &str, sets: &[String]) -> String {
    if sets.is_empty() || sets.iter().any(|s| s.starts_with("name=")) {
        return name.to_string();
    }
    let tail: String = sets
        .join(",")
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || ".=+,_-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{name}+{tail}")
}

#[cfg(test)]
mod override_tests {
    use super::*;
    use crate::config::load_goal_search;
    use crate::explore::{ExploreConfig, load_explore};
    use appraise_affect::{BacktrackingTarget, ControllerSpec};

    fn sets(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn overrides_reach_nested_fields_lists_and_bare_strings() {
        let (paper, _) = load_goal_search(None).unwrap();
        let cfg = apply_overrides(
            &paper,
            &sets(&[
                "settings.svi.epochs=200",
                "settings.controller.affective_responses.backtracking_target=informative",
                "scenarios.1.start=[10.5, 3.0]",
            ]),
            "paper",
        )
        .unwrap();
        assert_eq!(cfg.settings.svi.epochs, 200);
        let ControllerSpec::AffectiveResponses(r) = &cfg.settings.controller else {
            panic!("not AR")
        };
        assert_eq!(r.backtracking_target, BacktrackingTarget::Informative);
        assert_eq!(cfg.scenarios[1].start, [10.5, 3.0]);
        assert_eq!(cfg.scenarios[0], paper.scenarios[0]);
        assert_eq!(cfg.settings.appraisal, paper.settings.appraisal);

        let (explore, _, _) = load_explore(None).unwrap();
        let all: ExploreConfig =
            apply_overrides(&explore, &sets(&["methods.*.settings.svi.epochs=60"]), "x").unwrap();
        assert!(all.methods.iter().all(|m| m.settings.svi.epochs == 60));
        assert_eq!(all.methods.len(), explore.methods.len());
    }

    /// Options at their defaults are serialised too, so `--set` reaches them (a field left out of
    /// the serialised form reads as "no field" to an override).
    #[test]
    fn overrides_reach_the_options_at_their_defaults() {
        let (paper, _) = load_goal_search(None).unwrap();
        let cfg = apply_overrides(
            &paper,
            &sets(&[
                "settings.svi.guide.asymptotic_derivatives=true",
                "settings.svi.guide.quadrature_nodes=16",
                "settings.svi.guide.asymptotic_min_shape=12.5",
                "settings.svi.warm_start={\"epochs\": 40, \"reset_concentration\": true}",
                "settings.lidar.truncate_constraint_beams=true",
                "settings.controller.affective_responses.replan_after_fallback=true",
            ]),
            "paper",
        )
        .unwrap();
        assert_eq!(
            cfg.settings.svi.guide,
            appraise_svi::GuideFamily::Beta {
                init_concentration: 500.0,
                quadrature_nodes: 16,
                asymptotic_derivatives: true,
                asymptotic_min_shape: 12.5,
            }
        );
        assert_eq!(cfg.settings.svi.warm_start.map(|w| w.epochs), Some(40));
        assert!(cfg.settings.lidar.truncate_constraint_beams);
        let ControllerSpec::AffectiveResponses(r) = &cfg.settings.controller else {
            panic!("not AR")
        };
        assert!(r.replan_after_fallback);

        let frontier = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs/exploration/frontier.json");
        let (explore, _, _) = load_explore(Some(&frontier)).unwrap();
        let cfg: ExploreConfig = apply_overrides(
            &explore,
            &sets(&["methods.1.settings.frontier.unobservable_within=1.0"]),
            "frontier.json",
        )
        .unwrap();
        let f = cfg.methods[1].settings.frontier.as_ref().unwrap();
        assert_eq!(f.unobservable_within, 1.0);
    }

    #[test]
    fn bad_overrides_name_the_override_and_the_reason() {
        let (paper, _) = load_goal_search(None).unwrap();
        let err = |s: &str| {
            apply_overrides(&paper, &sets(&[s]), "paper.json")
                .map(|_| ())
                .unwrap_err()
                .to_string()
        };
        let e = err("settings.svi.epoch=200");
        assert!(
            e.contains("settings.svi.epoch=200") && e.contains("no field `epoch`"),
            "{e}"
        );
        assert!(e.contains("epochs"), "lists the fields: {e}");
        assert!(err("scenarios.7.start=[0,0]").contains("3 elements, no index 7"));
        assert!(err("scenarios.first.start=[0,0]").contains("is a list"));
        assert!(err("runs.x=1").contains("is a value, not an object"));
        assert!(err("settings.svi.epochs").contains("expected PATH=VALUE"));
        assert!(err("settings..epochs=1").contains("empty field name"));
        let e = err("settings.svi.epochs=many");
        assert!(
            e.contains("paper.json") && e.contains("invalid type"),
            "{e}"
        );
    }

    #[test]
    fn overridden_names_say_what_was_changed() {
        assert_eq!(overridden_name("paper", &[]), "paper");
        assert_eq!(
            overridden_name("paper", &sets(&["settings.svi.epochs=200", "a.b=\"x y\""])),
            "paper+settings.svi.epochs=200,a.b=_x_y_"
        );
        assert_eq!(overridden_name("paper", &sets(&["name=mine"])), "paper");
    }
}
