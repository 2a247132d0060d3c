//! A fresh clone must work alone (issue 13, item 0): no source, doc or config file refers to a
//! path outside the repository, and every repository file a text cites exists.

use appraise_tests::workspace_root;
use std::fs;
use std::path::{Path, PathBuf};

/// Directories that are not part of a clone (build output, results, fuzzing state).
const SKIP_DIRS: &[&str] = &[
    "target",
    "results",
    ".git",
    "corpus",
    "artifacts",
    "coverage",
];

/// Extensions of the text files checked.
const TEXT: &[&str] = &[
    "rs", "md", "toml", "json", "yaml", "yml", "sh", "txt", "py", "cfg",
];

fn text_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        if p.is_dir() {
            if !SKIP_DIRS.contains(&name.as_str()) && (!name.starts_with('.') || name == ".ci") {
                text_files(&p, out);
            }
        } else if p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| TEXT.contains(&e))
            || p.parent()
                .and_then(|d| d.file_name())
                .is_some_and(|n| n == ".ci")
        {
            out.push(p);
        }
    }
}

fn all_text_files() -> Vec<(PathBuf, String)> {
    let root = workspace_root();
    let mut files = Vec::new();
    text_files(&root, &mut files);
    files.sort();
    files
        .into_iter()
        .filter_map(|p| {
            let text = fs::read_to_string(&p).ok()?; // binary files are not cited from
            Some((p.strip_prefix(&root).unwrap().to_path_buf(), text))
        })
        .collect()
}

/// The patterns that reach outside a clone (built from pieces, so this file does not match).
fn outside_patterns() -> Vec<(String, &'static str)> {
    vec![
        (format!("..{}shared", '/'), "a sibling `shared` directory"),
        (
            format!("{}work{}", '/', '/'),
            "an absolute path of the development machine",
        ),
        (format!("{}home{}", '/', '/'), "an absolute home directory"),
        (
            format!("{}-{}", "REFERENCE", "NOTES"),
            "the reference notes outside the repository (cite docs/reference-notes.md)",
        ),
    ]
}

#[test]
fn item_00_no_file_refers_to_a_path_outside_the_repository() {
    let files = all_text_files();
    assert!(files.len() > 50, "found only {} files", files.len());
    let mut bad = Vec::new();
    for (path, text) in &files {
        for (i, line) in text.lines().enumerate() {
            for (pat, what) in outside_patterns() {
                if line.contains(&pat) {
                    bad.push(format!(
                        "{}:{}: {what}: {}",
                        path.display(),
                        i + 1,
                        line.trim()
                    ));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "files refer outside the repository:\n{}",
        bad.join("\n")
    );
}

/// Repository paths cited in `text`: tokens starting with a top-level directory of the
/// repository and ending in a file extension.
fn cited_paths(text: &str) -> Vec<String> {
    const TOP: &[&str] = &[
        "configs/",
        "docs/",
        "crates/",
        "scripts/",
        "tests/tests/",
        "fuzz/",
    ];
    const EXT: &[&str] = &[
        ".md", ".json", ".rs", ".toml", ".yaml", ".yml", ".sh", ".png", ".svg", ".pgm", ".csv",
    ];
    let mut out = Vec::new();
    let is_path_char = |c: char| c.is_ascii_alphanumeric() || "_./-".contains(c);
    let chars: Vec<(usize, char)> = text.char_indices().collect();
    let mut i = 0;
    while i < chars.len() {
        let (start, c) = chars[i];
        let prev_ok = i == 0 || !is_path_char(chars[i - 1].1);
        if prev_ok && is_path_char(c) {
            let mut j = i;
            while j < chars.len() && is_path_char(chars[j].1) {
                j += 1;
            }
            let end = chars.get(j).map(|c| c.0).unwrap_or(text.len());
            let tok = text[start..end].trim_end_matches(['.', '/']);
            if TOP.iter().any(|t| tok.starts_with(t))
                && EXT.iter().any(|e| tok.ends_with(e))
                && !tok.contains('*')
                && !tok.contains("..")
            {
                out.push(tok.to_string());
            }
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

#[test]
fn item_00_every_cited_repository_file_exists() {
    let root = workspace_root();
    let mut missing = Vec::new();
    for (path, text) in all_text_files() {
        let dir = root.join(&path).parent().unwrap().to_path_buf();
        // The crate directory of a file under crates/NAME/.
        let krate = path
            .strip_prefix("crates")
            .ok()
            .and_then(|p| p.components().next())
            .map(|c| root.join("crates").join(c.as_os_str()));
        for cited in cited_paths(&text) {
            let exists = root.join(&cited).exists()
                || dir.join(&cited).exists()
                || krate.as_ref().is_some_and(|k| k.join(&cited).exists());
            if !exists {
                missing.push(format!("{}: cites {cited}", path.display()));
            }
        }
    }
    missing.sort();
    missing.dedup();
    assert!(
        missing.is_empty(),
        "cited files that are not in the repository:\n{}",
        missing.join("\n")
    );
}

#[test]
fn cited_paths_are_found_in_text() {
    assert_eq!(
        cited_paths("see `docs/reference-notes.md`, and configs/goal_seeking/maps/C_shape.json."),
        [
            "docs/reference-notes.md",
            "configs/goal_seeking/maps/C_shape.json"
        ]
    );
    assert!(cited_paths("results/goal-search/x.json docs/").is_empty());
}
