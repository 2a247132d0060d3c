//! End-to-end tests of the `goal-search` binary on tiny configurations.

mod common;

use common::repo;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(common::exe(
        "goal-search",
        env!("CARGO_BIN_EXE_goal-search"),
    ))
}

fn tmp(name: &str) -> PathBuf {
    common::tmp("gs", name)
}

/// The paper config cut down to the V_shape scenario, `runs` runs and `t_max` steps, written
/// next to a copy of the maps.
fn tiny_config(dir: &Path, runs: usize, t_max: usize) -> PathBuf {
    common::tiny_goal_config(dir, runs, t_max, |_| {})
}

/// Run goal-search quietly with `cfg` into `out`, plus `extra` flags.
fn run(cfg: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    bin()
        .arg("--quiet")
        .args(extra)
        .arg("--config")
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn strip_times(mut v: serde_json::Value) -> serde_json::Value {
    v.as_object_mut().unwrap().remove("wall_time_s");
    v.as_object_mut().unwrap().remove("decision_ms_median");
    v
}

#[test]
fn runs_resume_and_do_not_depend_on_the_thread_count() {
    let dir = tmp("resume");
    let cfg = tiny_config(&dir, 3, 6);
    let out1 = dir.join("out1");
    let st = run(&cfg, &out1, &["--threads", "1"]).status;
    assert!(st.success());
    let first = lines(&out1.join("runs.jsonl"));
    assert_eq!(first.len(), 3);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out1.join("summary.json")).unwrap()).unwrap();
    let s = &summary["scenarios"][0];
    for key in [
        "name",
        "runs",
        "reached",
        "success_rate",
        "distance_mean",
        "distance_min",
        "distance_max",
        "steps_mean",
        "collisions",
        "decision_ms_median",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(s["runs"], 3);
    assert!(out1.join("table.md").exists() && out1.join("V_shape.png").exists());

    // Interrupt: cut the file in the middle of the last line; a rerun redoes only that run.
    let text = std::fs::read_to_string(out1.join("runs.jsonl")).unwrap();
    let cut = text.len() - text.lines().last().unwrap().len() / 2 - 1;
    std::fs::write(out1.join("runs.jsonl"), &text[..cut]).unwrap();
    let st = run(&cfg, &out1, &[]).status;
    assert!(st.success());
    let resumed = lines(&out1.join("runs.jsonl"));
    assert_eq!(resumed.len(), 3);
    let key = |v: &serde_json::Value| (v["run"].as_u64().unwrap(), strip_times(v.clone()));
    let mut a: Vec<_> = first.iter().map(key).collect();
    let mut b: Vec<_> = resumed.iter().map(key).collect();
    a.sort_by_key(|x| x.0);
    b.sort_by_key(|x| x.0);
    assert_eq!(a, b, "the redone run is identical");

    // A complete output: a rerun adds nothing.
    let st = run(&cfg, &out1, &[]).status;
    assert!(st.success());
    assert_eq!(lines(&out1.join("runs.jsonl")).len(), 3);

    // More runs into the same directory extend it.
    let st = run(&cfg, &out1, &["--runs", "4"]).status;
    assert!(st.success());
    assert_eq!(lines(&out1.join("runs.jsonl")).len(), 4);

    // A config.json written before an option existed (here `safe_steps`, off by default) is
    // the same configuration: the rerun resumes instead of refusing the directory.
    let stored = out1.join("config.json");
    let mut old: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&stored).unwrap()).unwrap();
    assert!(
        old["settings"]
            .as_object_mut()
            .unwrap()
            .remove("safe_steps")
            .is_some()
    );
    std::fs::write(&stored, serde_json::to_string_pretty(&old).unwrap()).unwrap();
    let o = run(&cfg, &out1, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(lines(&out1.join("runs.jsonl")).len(), 4);

    // Another configuration into the same directory is refused, not mixed in.
    let other = tiny_config(&dir.join("other"), 3, 7);
    let out = run(&other, &out1, &[]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("different configuration"));

    // Two threads: the same runs.
    let out2 = dir.join("out2");
    let st = run(&cfg, &out2, &["--threads", "2"]).status;
    assert!(st.success());
    let mut c: Vec<_> = lines(&out2.join("runs.jsonl")).iter().map(key).collect();
    c.sort_by_key(|x| x.0);
    assert_eq!(a, c);
}

fn expect_error(args: &[&str], cfg: Option<&Path>, needles: &[&str]) {
    let mut cmd = bin();
    cmd.arg("--quiet")
        .args(args)
        .arg("--out")
        .arg(std::env::temp_dir().join(format!("appraise-gs-{}-err", std::process::id())));
    if let Some(c) = cfg {
        cmd.arg("--config").arg(c);
    }
    let out = cmd.output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_configs_and_flags_are_errors_naming_file_field_and_reason() {
    let dir = tmp("bad");
    let cfg = tiny_config(&dir, 1, 2);
    let text = std::fs::read_to_string(&cfg).unwrap();
    let write = |name: &str, f: &dyn Fn(&mut serde_json::Value)| {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        f(&mut v);
        let p = dir.join(name);
        std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
        p
    };
    let unknown = write("unknown.json", &|v| {
        v["settings"]["robot"]["radius_m"] = 0.3.into()
    });
    expect_error(
        &[],
        Some(&unknown),
        &["unknown.json", "unknown field `radius_m`"],
    );
    let missing = write("missing.json", &|v| {
        v["settings"]["lidar"]
            .as_object_mut()
            .unwrap()
            .remove("sigma_hit");
    });
    expect_error(
        &[],
        Some(&missing),
        &["missing.json", "missing field `sigma_hit`"],
    );
    let bad = write("bad.json", &|v| {
        v["settings"]["robot"]["radius"] = (-1.0).into()
    });
    expect_error(
        &[],
        Some(&bad),
        &["bad.json", "settings.robot.radius", "must be"],
    );
    let nomap = write("nomap.json", &|v| {
        v["scenarios"][0]["map"] = "maps/nothing.json".into()
    });
    expect_error(&[], Some(&nomap), &["nomap.json", "nothing.json"]);
    std::fs::write(dir.join("broken.json"), "{ \"name\": ").unwrap();
    expect_error(
        &[],
        Some(&dir.join("broken.json")),
        &["broken.json", "line 1"],
    );
    expect_error(
        &[],
        Some(&dir.join("absent.json")),
        &["absent.json", "cannot read"],
    );
    expect_error(
        &["--scenario", "Z_shape"],
        Some(&cfg),
        &["--scenario Z_shape", "V_shape"],
    );
    expect_error(&["--runs", "0"], Some(&cfg), &["--runs"]);
    expect_error(&["--threads", "0"], Some(&cfg), &["--threads"]);
    expect_error(&["--runs", "many"], Some(&cfg), &["--runs"]);
}

#[test]
fn the_embedded_default_parses_and_matches_the_file_in_the_repo() {
    let (text, _) = appraise_experiments::config::embedded_goal_search();
    let file = std::fs::read_to_string(repo().join("configs/goal_seeking/paper.json")).unwrap();
    assert_eq!(text, file);
    let (cfg, _) = appraise_experiments::config::load_goal_search(None).unwrap();
    assert_eq!(cfg.runs, 100);
    assert_eq!(
        cfg.scenarios
            .iter()
            .map(|s| s.name.as_str())
            .collect::<Vec<_>>(),
        ["C_shape", "double_U_shape", "V_shape"]
    );
    assert_eq!(
        cfg.settings,
        appraise_nav::NavSettings::paper_goal_seeking()
    );
}

#[test]
fn render_replays_a_run_with_frames_steps_and_decision_records() {
    let dir = tmp("render");
    let cfg = tiny_config(&dir, 2, 4);
    let out = dir.join("out");
    assert!(run(&cfg, &out, &[]).status.success());
    let frames = dir.join("frames");
    let o = bin()
        .args(["render", "--scenario", "V_shape", "--run", "1", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--frames")
        .arg(&frames)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run1 = lines(&out.join("runs.jsonl"))
        .into_iter()
        .find(|r| r["run"] == 1)
        .unwrap();
    let steps = run1["steps"].as_u64().unwrap() as usize;
    let pngs = std::fs::read_dir(&frames)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count();
    assert_eq!(pngs, steps);
    // The replay is the same run: its decisions choose the logged mechanisms.
    let decisions = lines(&frames.join("decisions.jsonl"));
    assert_eq!(decisions.len(), steps);
    let chosen: Vec<&serde_json::Value> = decisions.iter().map(|d| &d["chosen"]).collect();
    let logged: Vec<&serde_json::Value> = run1["mechanisms"].as_array().unwrap().iter().collect();
    assert_eq!(chosen, logged);
    assert!(
        decisions
            .iter()
            .all(|d| !d["mechanisms"].as_array().unwrap().is_empty())
    );
    let csv = std::fs::read_to_string(frames.join("steps.csv")).unwrap();
    assert_eq!(csv.lines().count(), steps + 1);
    // Another seed would replay another run: refused, naming the logged seed.
    let o = bin()
        .args([
            "render",
            "--scenario",
            "V_shape",
            "--run",
            "1",
            "--seed",
            "99",
        ])
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("runs.jsonl") && err.contains(&run1["seed"].to_string()),
        "{err}"
    );
}

#[test]
fn set_overrides_a_field_and_a_different_override_refuses_to_resume() {
    let dir = tmp("set");
    let cfg = tiny_config(&dir, 1, 6);
    let out = dir.join("out");
    let o = run(&cfg, &out, &["--set", "settings.t_max=3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stored: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("config.json")).unwrap()).unwrap();
    assert_eq!(stored["settings"]["t_max"], 3);
    assert_eq!(stored["name"], "tiny+settings.t_max=3");
    let runs = lines(&out.join("runs.jsonl"));
    assert!(runs.iter().all(|r| r["steps"].as_u64().unwrap() <= 3));
    // Another override into the same directory would mix configurations: refused.
    let o = run(&cfg, &out, &["--set", "settings.t_max=4"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("different configuration"));
    // A bad path names the field and exits with 2.
    let o = run(&cfg, &dir.join("bad"), &["--set", "settings.tmax=4"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no field `tmax`") && err.contains("t_max"),
        "{err}"
    );
}

/// `lazy_evaluation` (on in `paper-lazy.json` and the approximate configs) leaves the runs the
/// same, end to end: the paper's parameters in the V_shape trap, long enough for impasses.
#[test]
fn lazy_evaluation_gives_the_same_runs() {
    let dir = tmp("lazy");
    let cfg = tiny_config(&dir, 3, 30);
    let (eager, lazy) = (dir.join("eager"), dir.join("lazy"));
    let o = run(&cfg, &eager, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let flag = "settings.controller.affective_responses.lazy_evaluation=true";
    let o = run(&cfg, &lazy, &["--set", flag]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let key = |v: &serde_json::Value| (v["run"].as_u64().unwrap(), strip_times(v.clone()));
    let mut a: Vec<_> = lines(&eager.join("runs.jsonl")).iter().map(key).collect();
    let mut b: Vec<_> = lines(&lazy.join("runs.jsonl")).iter().map(key).collect();
    a.sort_by_key(|x| x.0);
    b.sort_by_key(|x| x.0);
    assert_eq!(a.len(), 3);
    assert_eq!(a, b);
    // The runs left the goal-seeking algorithm, so more than A1 was decided lazily.
    assert!(
        a.iter().any(|(_, r)| r["mechanisms"]
            .as_array()
            .unwrap()
            .iter()
            .any(|m| m != "SR" && m != "SRP" && m != "SRE")),
        "{a:?}"
    );
}
