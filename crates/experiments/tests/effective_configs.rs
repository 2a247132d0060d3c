//! The effective settings of every shipped configuration, pinned.
//!
//! Configuration files may build on each other (`extends` and `set`, see
//! `appraise_experiments::config::read_config`). Rewriting a file that way must not change what
//! it runs: this test resolves every shipped configuration and compares its effective settings,
//! as a flat list of the fields where it differs from its study's `paper.json`, with
//! `tests/data/effective-configs.json`, written from the files as they were before they were
//! rewritten. Because only differences from `paper.json` are pinned, an option added later with
//! today's behaviour as its default changes no entry.
//!
//! A change of a configuration that is meant to change what it runs updates the snapshot:
//! `cargo test -p appraise-experiments --test effective_configs -- --ignored` rewrites it; the
//! diff of the snapshot then shows every field that changed.
use appraise_experiments::config::load_goal_search;
use appraise_experiments::explore::load_explore;
use serde_json::Value;
use std::collections::BTreeMap;

mod common;
use common::{json_files, repo};

const SNAPSHOT: &str = "crates/experiments/tests/data/effective-configs.json";

/// Marks a field the configuration lacks where its `paper.json` has it.
const ABSENT: &str = "<absent>";

/// The fields of `v` that differ from `base`, by dotted path. Objects are compared field by
/// field, arrays element by element (an element beyond the base's last against its last, with
/// the length as `PATH.#len` when it differs); anything else as a whole.
fn delta(base: &Value, v: &Value, at: &str, out: &mut BTreeMap<String, Value>) {
    let join = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    match (base, v) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, x) in o {
                match b.get(k) {
                    Some(y) => delta(y, x, &join(k), out),
                    None => flatten(x, &join(k), out),
                }
            }
            for k in b.keys().filter(|k| !o.contains_key(*k)) {
                out.insert(join(k), Value::String(ABSENT.into()));
            }
        }
        (Value::Array(b), Value::Array(o)) if !b.is_empty() => {
            if b.len() != o.len() {
                out.insert(join("#len"), Value::from(o.len()));
            }
            for (i, x) in o.iter().enumerate() {
                delta(&b[i.min(b.len() - 1)], x, &join(&i.to_string()), out);
            }
            if b.len() != o.len() && o.is_empty() {
                out.insert(at.to_string(), v.clone());
            }
        }
        _ if base != v => {
            out.insert(at.to_string(), v.clone());
        }
        _ => {}
    }
}

/// Every leaf field of `v` (a field the base lacks), by dotted path: a field added to it later
/// then shows as one new line.
fn flatten(v: &Value, at: &str, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(o) if !o.is_empty() => {
            for (k, x) in o {
                flatten(x, &format!("{at}.{k}"), out);
            }
        }
        _ => {
            out.insert(at.to_string(), v.clone());
        }
    }
}

/// The study directories of the shipped configurations, each with its study's `paper.json`.
const STUDIES: [(&str, &str); 3] = [
    ("configs/goal_seeking", "configs/goal_seeking/paper.json"),
    (
        "configs/goal_seeking/variants",
        "configs/goal_seeking/paper.json",
    ),
    ("configs/exploration", "configs/exploration/paper.json"),
];

/// The effective settings (the loaded configuration, serialised) of the file at `path` of the
/// repository.
fn effective(path: &str) -> Value {
    let p = repo().join(path);
    if path.starts_with("configs/exploration/") {
        serde_json::to_value(load_explore(Some(&p)).unwrap_or_else(|e| panic!("{e:#}")).0)
    } else {
        serde_json::to_value(
            load_goal_search(Some(&p))
                .unwrap_or_else(|e| panic!("{e:#}"))
                .0,
        )
    }
    .unwrap()
}

/// Every shipped configuration by its path in the repository, with the `paper.json` of its study.
fn shipped() -> Vec<(String, &'static str)> {
    let root = &repo();
    STUDIES
        .iter()
        .flat_map(|&(dir, paper)| {
            json_files(&root.join(dir)).into_iter().map(move |p| {
                let name = p.strip_prefix(root).unwrap().display().to_string();
                (name, paper)
            })
        })
        .collect()
}

/// Every shipped configuration's differences from its study's `paper.json`, by its path in the
/// repository.
fn effective_deltas() -> BTreeMap<String, BTreeMap<String, Value>> {
    let papers: BTreeMap<&str, Value> = STUDIES.iter().map(|&(_, p)| (p, effective(p))).collect();
    shipped()
        .into_iter()
        .map(|(file, paper)| {
            let mut d = BTreeMap::new();
            delta(&papers[paper], &effective(&file), "", &mut d);
            (file, d)
        })
        .collect()
}

#[test]
fn every_shipped_config_has_its_pinned_effective_settings() {
    let path = repo().join(SNAPSHOT);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{SNAPSHOT}: {e}"));
    let pinned: BTreeMap<String, BTreeMap<String, Value>> = serde_json::from_str(&text).unwrap();
    let now = effective_deltas();
    let mut problems = Vec::new();
    for (file, d) in &now {
        match pinned.get(file) {
            None => problems.push(format!("{file}: not in the snapshot")),
            Some(p) => {
                for (field, v) in d {
                    match p.get(field) {
                        None => {
                            problems.push(format!("{file}: `{field}` = {v}, pinned as paper's"))
                        }
                        Some(w) if w != v => {
                            problems.push(format!("{file}: `{field}` = {v}, pinned {w}"))
                        }
                        _ => {}
                    }
                }
                for (field, w) in p.iter().filter(|(f, _)| !d.contains_key(*f)) {
                    problems.push(format!("{file}: `{field}` is paper's, pinned {w}"));
                }
            }
        }
    }
    for file in pinned.keys().filter(|f| !now.contains_key(*f)) {
        problems.push(format!("{file}: pinned but not shipped"));
    }
    assert!(
        problems.is_empty(),
        "effective settings changed ({} differences; if meant, rewrite the snapshot with \
         `cargo test -p appraise-experiments --test effective_configs -- --ignored`):\n{}",
        problems.len(),
        problems.join("\n")
    );
}

/// The delta function sees a change anywhere, and only there.
#[test]
fn the_delta_names_every_changed_field_and_no_other() {
    let base: Value = serde_json::json!({"a": 1, "b": {"c": [1, 2], "d": "x"}, "e": [1]});
    let v: Value = serde_json::json!({"a": 1, "b": {"c": [1, 3], "f": true}, "e": [1, 2]});
    let mut d = BTreeMap::new();
    delta(&base, &v, "", &mut d);
    let keys: Vec<&str> = d.keys().map(String::as_str).collect();
    assert_eq!(keys, ["b.c.1", "b.d", "b.f", "e.#len", "e.1"]);
    assert_eq!(d["b.d"], Value::String(ABSENT.into()));
    assert_eq!(d["e.1"], serde_json::json!(2));
}

/// Rewrites the snapshot from the shipped files (run by hand when a change is meant).
#[test]
#[ignore]
fn write_the_effective_settings_snapshot() {
    let path = repo().join(SNAPSHOT);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    // One line per field, so that a diff of the snapshot names the fields that changed.
    let mut text = String::from("{\n");
    let all = effective_deltas();
    for (i, (file, d)) in all.iter().enumerate() {
        text += &format!("  {}: {{", Value::from(file.as_str()));
        for (j, (field, v)) in d.iter().enumerate() {
            let sep = if j + 1 < d.len() { "," } else { "" };
            text += &format!("\n    {}: {v}{sep}", Value::from(field.as_str()));
        }
        let close = if d.is_empty() { "}" } else { "\n  }" };
        let sep = if i + 1 < all.len() { "," } else { "" };
        text += &format!("{close}{sep}\n");
    }
    text.push_str("}\n");
    std::fs::write(&path, text).unwrap();
}

/// `extends` with `set` gives the base with those fields changed, in the file's order, and the
/// result is what `--set` on the base gives.
#[test]
fn an_extending_file_is_its_base_with_the_set_fields() {
    let dir = common::tmp("effective", "extends");
    common::tiny_goal_config(&dir, 2, 30, |_| {});
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    write(
        "child.json",
        r#"{"extends": "tiny.json", "set": {"name": "child", "settings.svi.epochs": 50,
            "scenarios.*.start": [1.5, 2.5], "scenarios.0.start": [2.0, 2.0]}}"#,
    );
    write(
        "grandchild.json",
        r#"{"extends": "child.json", "set": {"runs": 3}}"#,
    );
    let (base, _) = load_goal_search(Some(&dir.join("tiny.json"))).unwrap();
    let (child, _) = load_goal_search(Some(&dir.join("child.json"))).unwrap();
    assert_eq!(child.name, "child");
    assert_eq!(child.settings.svi.epochs, 50);
    assert_eq!(child.scenarios[0].start, [2.0, 2.0], "later entries win");
    let sets: Vec<String> = [
        "name=child",
        "settings.svi.epochs=50",
        "scenarios.*.start=[1.5,2.5]",
        "scenarios.0.start=[2.0,2.0]",
    ]
    .map(String::from)
    .to_vec();
    let by_flag = appraise_experiments::config::apply_overrides(&base, &sets, "tiny").unwrap();
    assert_eq!(
        serde_json::to_value(&child).unwrap(),
        serde_json::to_value(&by_flag).unwrap()
    );
    let (grand, _) = load_goal_search(Some(&dir.join("grandchild.json"))).unwrap();
    assert_eq!((grand.runs, grand.settings.svi.epochs), (3, 50));
}

/// Every way an extending file can be wrong is an error naming the file, the field and why.
#[test]
fn bad_extending_files_are_errors_naming_file_field_and_reason() {
    let dir = common::tmp("effective", "bad-extends");
    common::tiny_goal_config(&dir, 2, 30, |_| {});
    std::fs::write(dir.join("e.json"), r#"{"extends": "f.json"}"#).unwrap();
    let tiny = |set: &str| format!(r#"{{"extends": "tiny.json", "set": {{{set}}}}}"#);
    let cases: [(&str, String, &[&str]); 11] = [
        (
            "a.json",
            tiny(r#""settings.svi.epoch": 5"#),
            &["settings.svi.epoch`", "unknown field"],
        ),
        (
            "b.json",
            tiny(r#""settings.svi.epochs": "many""#),
            &["settings.svi.epochs", "invalid type"],
        ),
        (
            "c.json",
            r#"{"extends": "missing.json"}"#.into(),
            &["missing.json"],
        ),
        (
            "d.json",
            r#"{"extends": "tiny.json", "runs": 4}"#.into(),
            &["unknown field `runs`"],
        ),
        (
            "f.json",
            r#"{"extends": "e.json"}"#.into(),
            &["cycle", "f.json extends e.json extends f.json"],
        ),
        (
            "g.json",
            r#"{"extends": "/etc/passwd"}"#.into(),
            &["field `extends`"],
        ),
        (
            "h.json",
            tiny(r#""settings..epochs": 5"#),
            &["empty field name"],
        ),
        // Validated as a file is.
        ("i.json", tiny(r#""settings.svi.epochs": 0"#), &["epochs"]),
        ("k.json", tiny(r#""settings.svi.epochz": 5"#), &["epochz"]),
        (
            "l.json",
            tiny(r#""plannr": {"kind": "freespace"}"#),
            &["unknown field `plannr`"],
        ),
        ("j.json", r#"{"extends": "j.json"}"#.into(), &["cycle"]),
    ];
    for (name, text, needles) in cases {
        std::fs::write(dir.join(name), text).unwrap();
        let e = format!(
            "{:#}",
            load_goal_search(Some(&dir.join(name)))
                .map(|_| ())
                .unwrap_err()
        );
        assert!(e.contains(name), "{name}: the error names the file: {e}");
        for n in needles {
            assert!(e.contains(n), "{name}: `{n}` missing in: {e}");
        }
    }
}

/// Writes every shipped configuration's effective settings to `target/effective-configs/`
/// (run by hand, e.g. to see what a file that `extends` another resolves to).
#[test]
#[ignore]
fn write_the_effective_settings_of_every_config() {
    let out = repo().join("target/effective-configs");
    for (file, _) in shipped() {
        let dest = out.join(&file);
        std::fs::create_dir_all(dest.parent().unwrap()).unwrap();
        let text = serde_json::to_string_pretty(&effective(&file)).unwrap();
        std::fs::write(dest, text).unwrap();
    }
}
