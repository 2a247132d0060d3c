//! The layering of docs/ARCHITECTURE.md, checked mechanically: which crate may depend on which,
//! and which crates may do I/O.

use appraise_tests::workspace_root;
use std::fs;
use std::path::Path;

/// The `appraise-*` crates a crate's Cargo.toml depends on (normal dependencies only).
fn appraise_deps(crate_dir: &str) -> Vec<String> {
    let text = fs::read_to_string(workspace_root().join(crate_dir).join("Cargo.toml")).unwrap();
    let mut in_deps = false;
    let mut out = Vec::new();
    for line in text.lines() {
        let l = line.trim();
        if l.starts_with('[') {
            in_deps = l == "[dependencies]";
            continue;
        }
        if in_deps && l.starts_with("appraise-") {
            out.push(l.split(['.', ' ', '=']).next().unwrap().to_string());
        }
    }
    out
}

#[test]
fn framework_crates_depend_only_on_lower_layers() {
    let allowed: &[(&str, &[&str])] = &[
        ("crates/logic", &[]),
        ("crates/idiom", &["appraise-logic"]),
        ("crates/svi", &["appraise-logic", "appraise-idiom"]),
        (
            "crates/affect",
            &["appraise-logic", "appraise-idiom", "appraise-svi"],
        ),
        ("crates/gridworld", &[]),
        (
            "crates/nav",
            &[
                "appraise-idiom",
                "appraise-svi",
                "appraise-affect",
                "appraise-gridworld",
            ],
        ),
    ];
    for (dir, ok) in allowed {
        for d in appraise_deps(dir) {
            assert!(
                ok.contains(&d.as_str()),
                "{dir} must not depend on {d} (docs/ARCHITECTURE.md)"
            );
        }
    }
    // The downstream examples use the framework, never the grid world.
    for example in [
        "crates/example-corridor",
        "crates/example-arm",
        "crates/example-heading",
        "crates/example-support",
    ] {
        assert!(
            !appraise_deps(example)
                .iter()
                .any(|d| d == "appraise-gridworld" || d == "appraise-nav"),
            "{example} must use the framework crates only"
        );
    }
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn framework_and_application_libraries_do_no_file_flag_or_terminal_io() {
    let forbidden = [
        "std::fs",
        "File::",
        "println!",
        "eprintln!",
        "print!(",
        "std::env",
        "std::io::stdout",
        "std::process",
    ];
    for dir in [
        "crates/logic/src",
        "crates/idiom/src",
        "crates/svi/src",
        "crates/affect/src",
        "crates/nav/src",
    ] {
        let mut files = Vec::new();
        rust_files(&workspace_root().join(dir), &mut files);
        assert!(!files.is_empty(), "{dir} has no sources");
        for f in files {
            let text = fs::read_to_string(&f).unwrap();
            for (i, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap();
                for tok in forbidden {
                    assert!(
                        !code.contains(tok),
                        "{}:{}: `{tok}` in a library that must not do I/O",
                        f.display(),
                        i + 1
                    );
                }
            }
        }
    }
}

#[test]
fn the_simulator_knows_nothing_of_appraisals() {
    let mut files = Vec::new();
    rust_files(&workspace_root().join("crates/gridworld/src"), &mut files);
    for f in files {
        let text = fs::read_to_string(&f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap();
            for word in [
                "appraise_idiom",
                "appraise_svi",
                "appraise_affect",
                "appraise_nav",
                "appraise_logic",
            ] {
                assert!(
                    !code.contains(word),
                    "{}:{}: the simulator uses `{word}`",
                    f.display(),
                    i + 1
                );
            }
        }
    }
}
