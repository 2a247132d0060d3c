//! Issue 13: the experiment binaries never lose, duplicate or misreport a result, whatever the
//! input. One test per numbered item of the issue (`item_NN_...`); each failed before its fix.

mod common;

use appraise_experiments::explore::{
    ExploreConfig, PlanSource, RunOptions, Shard, load_explore, merge, plan_list, run_study,
};
use appraise_experiments::output::{JsonlWriter, lock_dir};
use common::repo;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    common::tmp("rel", name)
}

fn gs() -> Command {
    Command::new(common::exe(
        "goal-search",
        env!("CARGO_BIN_EXE_goal-search"),
    ))
}

fn ex() -> Command {
    Command::new(common::exe("explore", env!("CARGO_BIN_EXE_explore")))
}

fn maps() -> Command {
    Command::new(common::exe("maps", env!("CARGO_BIN_EXE_maps")))
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// The paper config cut down to V_shape, `runs` runs of `t_max` steps, with `edit` applied to
/// the JSON, written beside a copy of the map.
fn gs_config(
    dir: &Path,
    runs: usize,
    t_max: usize,
    edit: impl Fn(&mut serde_json::Value),
) -> PathBuf {
    common::tiny_goal_config(dir, runs, t_max, edit)
}

fn run_gs(cfg: &Path, out: &Path, extra: &[&str]) -> Output {
    gs().arg("--quiet")
        .args(extra)
        .arg("--config")
        .arg(cfg)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn fails_with(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(
        o.status.code(),
        Some(2),
        "expected an error, got {:?}: {e}",
        o.status
    );
    for n in needles {
        assert!(e.contains(n), "stderr lacks {n:?}: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

fn tiny_explore() -> ExploreConfig {
    let (mut cfg, _, _) =
        load_explore(Some(&repo().join("configs/exploration/smoke.json"))).expect("smoke config");
    for m in &mut cfg.methods {
        m.settings.t_max = 2;
    }
    cfg.plans = PlanSource::Generate {
        count: 3,
        seed: 11,
        options: None,
    };
    cfg
}

fn ex_opts(out: &Path, shard: Option<Shard>) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        threads: 1,
        shard,
        quiet: true,
        recorder: None,
    }
}

fn lines(p: &Path) -> usize {
    std::fs::read_to_string(p).unwrap().lines().count()
}

#[test]
fn item_01_two_processes_same_out_refused() {
    let dir = tmp("item01");
    let cfg = gs_config(&dir, 1, 2, |_| {});
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    // This test process holds the directory as a running goal-search would.
    let lock = lock_dir(&out).unwrap();
    let o = run_gs(&cfg, &out, &[]);
    fails_with(&o, &[out.to_str().unwrap(), "another process"]);
    assert!(!out.join("runs.jsonl").exists(), "nothing run twice");

    // explore and explore merge too.
    let cfg_path = dir.join("ex.json");
    std::fs::write(&cfg_path, serde_json::to_string(&tiny_explore()).unwrap()).unwrap();
    let o = ex()
        .args(["--quiet", "--config", cfg_path.to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    fails_with(&o, &["another process"]);
    let plans = plan_list(&tiny_explore(), Path::new(".")).unwrap();
    let shard = dir.join("shard");
    run_study(&tiny_explore(), &plans, &ex_opts(&shard, None)).unwrap();
    let o = ex()
        .arg("merge")
        .arg(&shard)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    fails_with(&o, &["another process"]);

    // Released: the run goes ahead, once.
    drop(lock);
    let o = run_gs(&cfg, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(lines(&out.join("runs.jsonl")), 1);
}

#[test]
fn item_02_zero_step_run_is_kept_and_reads_back() {
    let dir = tmp("item02");
    // The goal is the start: every run ends before its first decision.
    let cfg = gs_config(&dir, 1, 5, |v| {
        let start = v["scenarios"][0]["start"].clone();
        v["scenarios"][0]["goal"] = start;
    });
    for runs in ["1", "2"] {
        let out = dir.join(format!("out{runs}"));
        let o = run_gs(&cfg, &out, &["--runs", runs]);
        assert!(o.status.success(), "--runs {runs}: {}", stderr(&o));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["scenarios"][0]["runs"].to_string(), runs);
        assert_eq!(summary["scenarios"][0]["reached"].to_string(), runs);
        let table = std::fs::read_to_string(out.join("table.md")).unwrap();
        assert!(!table.contains("NaN") && !table.contains("inf"), "{table}");
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(!stdout.contains("NaN"), "{stdout}");
        // A rerun reads every record back and adds nothing.
        let o = run_gs(&cfg, &out, &["--runs", runs]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(lines(&out.join("runs.jsonl")).to_string(), runs);
    }
}

#[test]
fn item_03_only_a_cut_off_last_line_is_dropped() {
    let dir = tmp("item03");
    let cfg = gs_config(&dir, 2, 2, |_| {});
    let out = dir.join("out");
    assert!(run_gs(&cfg, &out, &[]).status.success());
    let runs = out.join("runs.jsonl");
    let good = std::fs::read_to_string(&runs).unwrap();

    // A complete, newline-terminated but invalid last line is an error, and stays.
    let bad = format!("{good}{{\"scenario\": \"V_shape\", \"run\": 1}}\n");
    std::fs::write(&runs, &bad).unwrap();
    fails_with(&run_gs(&cfg, &out, &[]), &["runs.jsonl", "line 3"]);
    assert_eq!(std::fs::read_to_string(&runs).unwrap(), bad);

    // A line cut off by an interruption (no newline) is dropped and its run redone.
    let first = good.lines().next().unwrap();
    std::fs::write(&runs, format!("{first}\n{}", &first[..first.len() / 2])).unwrap();
    let o = run_gs(&cfg, &out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(lines(&runs), 2);

    // A foreign runs.jsonl in a directory without config.json is refused, not overwritten.
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("runs.jsonl"), "{\"mine\": 1}\n").unwrap();
    fails_with(
        &run_gs(&cfg, &foreign, &[]),
        &["runs.jsonl", "no config.json"],
    );
    assert_eq!(
        std::fs::read_to_string(foreign.join("runs.jsonl")).unwrap(),
        "{\"mine\": 1}\n"
    );
    // explore likewise (no manifest.json).
    let e = run_study(
        &tiny_explore(),
        &plan_list(&tiny_explore(), Path::new(".")).unwrap(),
        &ex_opts(&foreign, None),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no manifest.json"), "{e}");
}

#[test]
fn item_04_merge_refuses_other_results_and_mixed_splits() {
    let dir = tmp("item04");
    let cfg = tiny_explore();
    let plans = plan_list(&cfg, Path::new(".")).unwrap();
    let s12 = dir.join("s1of2");
    let s23 = dir.join("s2of3");
    run_study(&cfg, &plans, &ex_opts(&s12, Some(Shard { k: 1, n: 2 }))).unwrap();
    run_study(&cfg, &plans, &ex_opts(&s23, Some(Shard { k: 2, n: 3 }))).unwrap();
    let e = merge(&[s12.clone(), s23], &dir.join("m"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("different ways"), "{e}");
    assert!(!dir.join("m").join("manifest.json").exists());

    // Another experiment's results in --out are not replaced.
    let mut other = cfg.clone();
    other.seed += 1;
    let theirs = dir.join("theirs");
    run_study(&other, &plans, &ex_opts(&theirs, None)).unwrap();
    let before = std::fs::read_to_string(theirs.join("runs.jsonl")).unwrap();
    let e = merge(std::slice::from_ref(&s12), &theirs)
        .unwrap_err()
        .to_string();
    assert!(e.contains("another study"), "{e}");
    assert_eq!(
        std::fs::read_to_string(theirs.join("runs.jsonl")).unwrap(),
        before
    );
    // ... nor results without a manifest.
    let loose = dir.join("loose");
    std::fs::create_dir_all(&loose).unwrap();
    std::fs::write(loose.join("summary.json"), "{}").unwrap();
    let e = merge(std::slice::from_ref(&s12), &loose)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no manifest.json"), "{e}");
    // Merging again into an earlier merge of the same study is fine.
    let s22 = dir.join("s2of2");
    run_study(&cfg, &plans, &ex_opts(&s22, Some(Shard { k: 2, n: 2 }))).unwrap();
    let m = dir.join("merged");
    merge(&[s12.clone(), s22.clone()], &m).unwrap();
    let (_, missing) = merge(&[s12, s22], &m).unwrap();
    assert_eq!(missing, 0);
}

#[test]
fn item_05_a_refused_run_writes_nothing() {
    let dir = tmp("item05");
    let cfg = gs_config(&dir, 1, 2, |_| {});
    let foreign = dir.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("runs.jsonl"), "not json\n").unwrap();
    assert!(!run_gs(&cfg, &foreign, &[]).status.success());
    let names: Vec<String> = std::fs::read_dir(&foreign)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(names, ["runs.jsonl"], "only the foreign file is there");
    let e = run_study(
        &tiny_explore(),
        &plan_list(&tiny_explore(), Path::new(".")).unwrap(),
        &ex_opts(&foreign, None),
    );
    assert!(e.is_err());
    assert!(!foreign.join("manifest.json").exists());

    // A damaged record in our own directory: config.json is not rewritten either.
    let out = dir.join("out");
    assert!(run_gs(&cfg, &out, &[]).status.success());
    std::fs::write(out.join("runs.jsonl"), "{\"broken\": true}\n").unwrap();
    std::fs::remove_file(out.join("config.json")).unwrap();
    assert!(!run_gs(&cfg, &out, &[]).status.success());
    assert!(!out.join("config.json").exists());
}

#[test]
fn item_06_explicit_start_in_a_wall_or_outside_is_an_error() {
    let dir = tmp("item06");
    for (start, why) in [
        ([-5.0, 3.0], "outside the map"),
        ([0.05, 0.05], "not collision-free"),
    ] {
        let cfg = gs_config(&dir, 1, 2, |v| {
            v["scenarios"][0]["start"] = serde_json::json!(start);
        });
        let o = run_gs(&cfg, &dir.join("out6"), &[]);
        fails_with(&o, &["tiny.json", "scenarios[0].start", "V_shape", why]);
    }
    assert!(
        !dir.join("out6").exists(),
        "refused before the output is made"
    );
}

#[test]
fn item_07_goal_in_a_wall_outside_or_unreachable_is_refused() {
    let dir = tmp("item07");
    // Two rooms joined by a 0.3 m corridor: the robot (radius 0.35 m) cannot pass.
    let rooms = dir.join("rooms.json");
    std::fs::write(
        &rooms,
        r#"{"verts": [[0,0],[5,0],[5,2.35],[7,2.35],[7,0],[12,0],[12,5],[7,5],[7,2.65],[5,2.65],[5,5],[0,5]]}"#,
    )
    .unwrap();
    for (goal, map, why) in [
        ([50.0, 3.0], None, "outside the map"),
        ([-0.3, 5.0], None, "in a wall"),
        ([9.5, 2.5], Some("rooms.json"), "cannot reach"),
    ] {
        let cfg = gs_config(&dir, 1, 2, |v| {
            v["scenarios"][0]["goal"] = serde_json::json!(goal);
            if let Some(m) = map {
                v["scenarios"][0]["map"] = m.into();
                v["scenarios"][0]["start"] = serde_json::json!([2.0, 2.0]);
            }
        });
        let o = run_gs(&cfg, &dir.join("out7"), &[]);
        fails_with(&o, &["scenarios[0].goal", "V_shape", why]);
    }
    assert!(!dir.join("out7").exists());
}

#[test]
fn item_08_probabilities_epochs_and_3d_vertices_are_refused() {
    let dir = tmp("item08");
    let cfg = gs_config(&dir, 1, 2, |_| {});
    for (set, field) in [
        ("settings.lidar.p_hit=2.0", "lidar.p_hit"),
        ("settings.lidar.p_rand=5", "lidar.p_rand"),
        ("settings.svi.epochs=0", "svi.epochs"),
        (
            "settings.lidar.constraint_reach_sd=0",
            "lidar.constraint_reach_sd",
        ),
        (
            "settings.lidar.constraint_reach_sd=-6",
            "lidar.constraint_reach_sd",
        ),
    ] {
        let o = run_gs(&cfg, &dir.join("out8"), &["--set", set]);
        fails_with(&o, &[field]);
    }
    let three = dir.join("three.json");
    std::fs::write(&three, r#"{"verts": [[0,0,1],[4,0,1],[4,4,1],[0,4,1]]}"#).unwrap();
    let o = maps().arg("check").arg(&three).output().unwrap();
    fails_with(&o, &["three.json", "verts[0]", "2 numbers"]);
}

#[test]
fn item_09_config_names_are_one_safe_path_component() {
    let dir = tmp("item09");
    let cfg = gs_config(&dir, 1, 2, |_| {});
    for name in ["../../../x", "/tmp/abs", "", ".", "..", "a/b", "a b"] {
        let o = gs()
            .current_dir(&dir)
            .args(["--quiet", "--config"])
            .arg(&cfg)
            .arg("--set")
            .arg(format!("name={}", serde_json::Value::from(name)))
            .output()
            .unwrap();
        fails_with(&o, &["field `name`"]);
    }
    assert!(!dir.join("results").exists(), "nothing written");
    // explore and timing too.
    let mut ec = tiny_explore();
    ec.name = "../up".into();
    assert!(
        ec.validate("x.json")
            .unwrap_err()
            .to_string()
            .contains("field `name`")
    );
}

#[test]
fn item_10_huge_counts_are_refused_before_allocating() {
    let t = Instant::now();
    let o = gs()
        .args(["--runs", "4294967296", "--quiet"])
        .output()
        .unwrap();
    fails_with(&o, &["--runs", "100000"]);
    let o = ex()
        .args(["--count", "99999999999", "--quiet"])
        .output()
        .unwrap();
    fails_with(&o, &["--count", "100000"]);
    let o = maps()
        .args(["generate", "--count", "99999999999", "--out"])
        .arg(tmp("item10"))
        .output()
        .unwrap();
    fails_with(&o, &["--count"]);
    assert!(t.elapsed() < Duration::from_secs(20));
}

/// Run `cmd`, killing it after `secs`: a hang is a failure, not a stuck test.
fn output_within(mut cmd: Command, secs: u64) -> Output {
    let child = cmd
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let id = child.id();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || tx.send(child.wait_with_output().unwrap()).ok());
    match rx.recv_timeout(Duration::from_secs(secs)) {
        Ok(o) => o,
        Err(_) => {
            let _ = Command::new("kill").arg("-9").arg(id.to_string()).status();
            panic!("the command did not finish within {secs} s");
        }
    }
}

#[test]
fn item_11_runs_jsonl_on_a_device_is_refused() {
    let dir = tmp("item11");
    let cfg = gs_config(&dir, 1, 2, |_| {});
    let out = dir.join("out");
    assert!(run_gs(&cfg, &out, &[]).status.success());
    for dev in ["/dev/zero", "/dev/full"] {
        let runs = out.join("runs.jsonl");
        let _ = std::fs::remove_file(&runs);
        std::os::unix::fs::symlink(dev, &runs).unwrap();
        let mut cmd = gs();
        cmd.arg("--quiet")
            .arg("--config")
            .arg(&cfg)
            .arg("--out")
            .arg(&out);
        let o = output_within(cmd, 30);
        fails_with(&o, &["runs.jsonl", "not a regular file"]);
    }
}

#[test]
fn item_12_oversized_pgm_is_refused_from_its_header() {
    let dir = tmp("item12");
    std::fs::write(
        dir.join("big.yaml"),
        "image: big.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    // A 20000 x 20000 P5 image, sparse on disk.
    let header = b"P5\n20000 20000\n255\n";
    let f = std::fs::File::create(dir.join("big.pgm")).unwrap();
    std::io::Write::write_all(&mut &f, header).unwrap();
    f.set_len(header.len() as u64 + 20000 * 20000).unwrap();
    let t = Instant::now();
    let e = appraise_gridworld::load_ros_map(dir.join("big.yaml"), 25.0, 16_000_000).unwrap_err();
    assert!(
        matches!(e, appraise_gridworld::GridError::TooLarge { .. }),
        "{e}"
    );
    assert!(e.to_string().contains("big.yaml"), "{e}");
    assert!(t.elapsed() < Duration::from_secs(2), "{:?}", t.elapsed());
}

#[test]
fn item_13_messages_name_the_config_scenario_map_and_file() {
    let dir = tmp("item13");
    // Radius 9.5 (100 until issue 35 bounded radii at 10 m): the explicit start is named, no
    // "random draws".
    let cfg = gs_config(&dir, 1, 2, |v| {
        v["scenarios"][0]["robot_radius"] = 9.5.into();
    });
    let o = run_gs(&cfg, &dir.join("o1"), &[]);
    fails_with(&o, &["tiny.json", "V_shape", "start"]);
    assert!(!stderr(&o).contains("random draws"), "{}", stderr(&o));

    // A zero-area plan in explore: the plan is named.
    let flat = dir.join("plans");
    std::fs::create_dir_all(&flat).unwrap();
    std::fs::write(
        flat.join("flat.json"),
        r#"{"verts": [[0,0],[5,0],[5,0.01],[0,0.01]]}"#,
    )
    .unwrap();
    let ecfg = dir.join("ex.json");
    std::fs::write(&ecfg, serde_json::to_string(&tiny_explore()).unwrap()).unwrap();
    let o = ex()
        .args(["--quiet", "--config", ecfg.to_str().unwrap(), "--maps"])
        .arg(&flat)
        .arg("--out")
        .arg(dir.join("o2"))
        .output()
        .unwrap();
    fails_with(&o, &["flat", "start"]);

    // I/O errors name the file.
    let mut w = JsonlWriter::append(Path::new("/dev/full")).unwrap();
    let e = w.write(&1).unwrap_err();
    assert!(format!("{e:#}").contains("/dev/full"), "{e:#}");

    // A missing ROS image names the YAML that points to it.
    std::fs::write(
        dir.join("m.yaml"),
        "image: gone.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    let o = maps()
        .arg("check")
        .arg(dir.join("m.yaml"))
        .output()
        .unwrap();
    fails_with(&o, &["m.yaml", "image", "gone.pgm"]);

    // A top-level array; a 3-number start; a .pgm as a scenario map.
    std::fs::write(dir.join("arr.json"), "[1, 2]").unwrap();
    let o = run_gs(&dir.join("arr.json"), &dir.join("o3"), &[]);
    fails_with(&o, &["arr.json", "JSON object", "array"]);
    let c3 = gs_config(&dir, 1, 2, |v| {
        v["scenarios"][0]["start"] = serde_json::json!([1.0, 2.0, 3.0]);
    });
    let o = run_gs(&c3, &dir.join("o3"), &[]);
    fails_with(&o, &["scenarios[0].start", "2 numbers"]);
    std::fs::write(dir.join("maps/img.pgm"), b"P5\n2 2\n255\n\xff\xff\xff\xff").unwrap();
    let cp = gs_config(&dir, 1, 2, |v| {
        v["scenarios"][0]["map"] = "maps/img.pgm".into();
    });
    let o = run_gs(&cp, &dir.join("o3"), &[]);
    fails_with(&o, &["img.pgm", ".yaml"]);
    assert!(!stderr(&o).contains("UTF-8"), "{}", stderr(&o));

    // A duplicate plan name: no Rust debug text.
    let dup = dir.join("dup");
    std::fs::create_dir_all(dup.join("a")).unwrap();
    std::fs::create_dir_all(dup.join("b")).unwrap();
    for d in ["a", "b"] {
        std::fs::copy(
            repo().join("configs/goal_seeking/maps/U_shape.json"),
            dup.join(d).join("p.json"),
        )
        .unwrap();
    }
    let o = ex()
        .args(["--quiet", "--config", ecfg.to_str().unwrap(), "--maps"])
        .arg(format!(
            "{},{}",
            dup.join("a").display(),
            dup.join("b").display()
        ))
        .output()
        .unwrap();
    fails_with(&o, &["appears twice"]);
    assert!(
        !stderr(&o).contains("File(") && !stderr(&o).contains("\"/"),
        "{}",
        stderr(&o)
    );

    // --seed -1 says what a seed is.
    let o = gs().args(["--seed", "-1"]).output().unwrap();
    let e = stderr(&o);
    assert!(!o.status.success() && e.contains("not a seed"), "{e}");
    assert!(!e.contains("unexpected argument"), "{e}");

    // maps render refuses an extension it does not write.
    let o = maps()
        .arg("render")
        .arg(repo().join("configs/goal_seeking/maps/U_shape.json"))
        .arg("--out")
        .arg(dir.join("x.bmp"))
        .output()
        .unwrap();
    fails_with(&o, &["x.bmp", ".png or .svg"]);
    assert!(!dir.join("x.bmp").exists());

    // Coordinates of 1e300: no saturated integer.
    std::fs::write(
        dir.join("huge.json"),
        r#"{"verts": [[0,0],[1e300,0],[1e300,1e300],[0,1e300]]}"#,
    )
    .unwrap();
    let o = maps()
        .arg("check")
        .arg(dir.join("huge.json"))
        .output()
        .unwrap();
    fails_with(&o, &["huge.json", "exceeds the limit"]);
    assert!(
        !stderr(&o).contains("18446744073709551615"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn item_14_every_shipped_map_passes_maps_check() {
    let mut files = Vec::new();
    // The goal-seeking environments (the HouseExpo plans under configs/exploration/maps are the
    // data set's as published: one of them has a closet the robot cannot enter).
    for d in ["configs/goal_seeking/maps"] {
        let mut stack = vec![repo().join(d)];
        while let Some(p) = stack.pop() {
            for e in std::fs::read_dir(&p).unwrap() {
                let f = e.unwrap().path();
                if f.is_dir() {
                    stack.push(f);
                } else if matches!(f.extension().and_then(|e| e.to_str()), Some("yaml" | "yml"))
                    || (f.extension().is_some_and(|e| e == "json")
                        && std::fs::read_to_string(&f).unwrap().contains("\"verts\""))
                {
                    files.push(f);
                }
            }
        }
    }
    assert!(files.len() >= 4, "{files:?}");
    let o = maps().arg("check").args(&files).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && !out.contains("PROBLEM"),
        "{out}{}",
        stderr(&o)
    );
}

/// Issue 35: no input that passes validation can panic, abort or hang; merge, timing and
/// picture names never lose or misplace a file. One test per numbered item (`item_NN_...`),
/// each failing on the code before its fix (scripts/items-before-fix.sh). They start the
/// binaries (their behaviour is what the items are about), so they also run against an older
/// revision's binaries (`APPRAISE_BIN_DIR`).
mod issue35 {
    use super::*;
    use appraise_gridworld::GeneratorOptions;

    fn timing() -> Command {
        Command::new(common::exe("timing", env!("CARGO_BIN_EXE_timing")))
    }

    /// `tiny_explore()` with `edit` applied to its JSON, written to `dir/ex.json`.
    fn ex_config(dir: &Path, edit: impl Fn(&mut serde_json::Value)) -> PathBuf {
        let mut v = serde_json::to_value(tiny_explore()).unwrap();
        edit(&mut v);
        let p = dir.join("ex.json");
        std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        p
    }

    fn run_ex(cfg: &Path, out: &Path, extra: &[&str]) -> Output {
        let mut c = ex();
        c.args(["--quiet", "--threads", "1", "--config"])
            .arg(cfg)
            .arg("--out")
            .arg(out)
            .args(extra);
        output_within(c, 300)
    }

    fn options(edit: impl Fn(&mut serde_json::Value)) -> serde_json::Value {
        let mut o = serde_json::to_value(GeneratorOptions::default()).unwrap();
        edit(&mut o);
        o
    }

    fn maps_check(files: &[&Path], extra: &[&str]) -> Output {
        let mut c = maps();
        c.arg("check").args(files).args(extra);
        output_within(c, 30)
    }

    fn ros_yaml(dir: &Path, name: &str, body: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        p
    }

    const SQUARE_PGM: &[u8] =
        b"P5\n4 4\n255\n\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff";

    #[test]
    fn item_01_merge_never_drops_records_in_out() {
        let dir = tmp("i35-01");
        let cfg = tiny_explore();
        let plans = plan_list(&cfg, Path::new(".")).unwrap();
        let study = dir.join("study");
        run_study(&cfg, &plans, &ex_opts(&study, None)).unwrap();
        let shard = study.join("shard-1-of-2");
        run_study(&cfg, &plans, &ex_opts(&shard, Some(Shard { k: 1, n: 2 }))).unwrap();
        let before = std::fs::read_to_string(study.join("runs.jsonl")).unwrap();
        // The default --out (the shard's parent) and an explicit one naming it.
        for explicit in [false, true] {
            let mut c = ex();
            c.arg("merge").arg(&shard);
            if explicit {
                c.arg("--out").arg(&study);
            }
            let o = output_within(c, 120);
            fails_with(&o, &["study", "drop"]);
            assert_eq!(
                std::fs::read_to_string(study.join("runs.jsonl")).unwrap(),
                before,
                "no record dropped"
            );
        }
    }

    #[test]
    fn item_02_svi_settings_and_room_sizes_that_panicked_are_refused() {
        let dir = tmp("i35-02");
        let cfg = gs_config(&dir, 1, 3, |_| {});
        for (set, field) in [
            ("settings.svi.initial_lr=10", "svi.initial_lr"),
            ("settings.svi.initial_lr=1e6", "svi.initial_lr"),
            (
                "settings.svi.guide.init_concentration=1e-6",
                "init_concentration",
            ),
            ("settings.svi.beta2=0", "svi.beta2"),
        ] {
            let o = output_within(
                {
                    let mut c = gs();
                    c.args(["--quiet", "--set", set, "--config"])
                        .arg(&cfg)
                        .arg("--out")
                        .arg(dir.join("o"));
                    c
                },
                120,
            );
            fails_with(&o, &[field]);
            // timing too.
            let o = output_within(
                {
                    let mut c = timing();
                    c.arg("--goal-search")
                        .arg(dir.join("set.json"))
                        .args(["--decisions", "1", "--out"])
                        .arg(dir.join("t"));
                    let mut v: serde_json::Value =
                        serde_json::from_str(&std::fs::read_to_string(&cfg).unwrap()).unwrap();
                    let (path, value) = set.split_once('=').unwrap();
                    let mut at = &mut v;
                    for k in path.split('.') {
                        at = &mut at[k];
                    }
                    *at = serde_json::from_str(value).unwrap();
                    std::fs::write(dir.join("set.json"), v.to_string()).unwrap();
                    c
                },
                120,
            );
            fails_with(&o, &[field]);
        }
        // explore, and the plan generator's room sizes.
        let o = run_ex(
            &ex_config(&dir, |v| {
                v["methods"][0]["settings"]["svi"]["initial_lr"] = 10.0.into();
            }),
            &dir.join("e1"),
            &[],
        );
        fails_with(&o, &["methods[0].settings.svi.initial_lr"]);
        let o = run_ex(
            &ex_config(&dir, |v| {
                v["plans"]["generate"]["options"] =
                    options(|o| o["room_size_m"] = serde_json::json!([1e300, 1e300]));
            }),
            &dir.join("e2"),
            &[],
        );
        fails_with(&o, &["room_size_m", "1e300"]);
    }

    #[test]
    fn item_03_scenario_names_are_checked_before_anything_runs() {
        let dir = tmp("i35-03");
        let long = "s".repeat(300);
        for name in ["../../../../x", "a/b", long.as_str(), "a b"] {
            let cfg = gs_config(&dir, 1, 2, |v| {
                v["scenarios"][0]["name"] = name.into();
            });
            let out = dir.join("deep/er/out");
            let o = run_gs(&cfg, &out, &[]);
            fails_with(&o, &["scenarios[0].name"]);
            assert!(!out.exists(), "nothing run or written for {name:?}");
        }
        assert!(!dir.join("x.png").exists() && !dir.join("deep/x.png").exists());
    }

    #[test]
    fn item_04_huge_values_are_refused_not_aborted_on() {
        let dir = tmp("i35-04");
        let cfg = gs_config(&dir, 1, 2, |_| {});
        for (set, field) in [
            (
                "settings.svi.posterior_samples=1000000000",
                "svi.posterior_samples",
            ),
            ("settings.appraisal.n=1000000000", "appraisal.n"),
            ("settings.appraisal.m=1000000000", "appraisal.m"),
            ("settings.appraisal.g=1000000000", "appraisal.g"),
        ] {
            let mut c = gs();
            c.args(["--quiet", "--set", set, "--config"])
                .arg(&cfg)
                .arg("--out")
                .arg(dir.join("o"));
            fails_with(&output_within(c, 60), &[field]);
        }
        for (key, value) in [
            ("width_m", serde_json::json!([1e6, 1e6])),
            ("height_m", serde_json::json!([1e6, 1e6])),
            ("min_area_m2", serde_json::json!(1e9)),
            (
                "max_attempts",
                serde_json::json!(1_000_000_000_000_000_000u64),
            ),
            ("check_robot_radius", serde_json::json!(1e300)),
        ] {
            let o = run_ex(
                &ex_config(&dir, |v| {
                    v["plans"]["generate"]["options"] = options(|o| o[key] = value.clone());
                }),
                &dir.join("e"),
                &[],
            );
            fails_with(&o, &["plans.generate.options", key]);
        }
    }

    #[test]
    fn item_05_nested_yaml_brackets_are_refused_fast() {
        let dir = tmp("i35-05");
        let text = format!("image: {}\n", "[".repeat(50_000));
        let y = ros_yaml(&dir, "deep.yaml", &text);
        let t = Instant::now();
        let o = maps_check(&[&y], &[]);
        // Before the fix: 7.8 s for these 50 KB (quadratic in the depth), then the parser's
        // "recursion limit exceeded".
        assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
        fails_with(&o, &["deep.yaml", "nest"]);
    }

    #[test]
    fn item_06_frontier_target_without_frontier_section_is_refused() {
        let dir = tmp("i35-06");
        let cfg = gs_config(&dir, 1, 2, |_| {});
        let o = run_gs(
            &cfg,
            &dir.join("o"),
            &[
                "--set",
                "settings.controller.affective_responses.backtracking_target=frontier",
            ],
        );
        fails_with(&o, &["backtracking_target", "`frontier` section"]);
        assert!(!dir.join("o").exists());
    }

    #[test]
    fn item_07_values_that_make_unbounded_work_are_refused() {
        let dir = tmp("i35-07");
        let plan = repo().join("configs/goal_seeking/maps/U_shape.json");
        for r in ["100", "1e300"] {
            let o = maps_check(&[&plan], &["--robot-radius", r]);
            fails_with(&o, &["--robot-radius", "at most"]);
        }
        let cfg = gs_config(&dir, 1, 2, |_| {});
        for (set, field) in [
            ("settings.lidar.resolution_deg=1e-9", "lidar.resolution_deg"),
            (
                "settings.svi.mixture_components=1000000",
                "svi.mixture_components",
            ),
            ("settings.svi.epochs=1000000000000", "svi.epochs"),
            ("settings.t_max=1000000000000", "t_max"),
        ] {
            let mut c = gs();
            c.args(["--quiet", "--set", set, "--config"])
                .arg(&cfg)
                .arg("--out")
                .arg(dir.join("o"));
            fails_with(&output_within(c, 30), &[field]);
        }
    }

    fn crc32(data: &[u8]) -> u32 {
        let mut c = 0xffff_ffffu32;
        for &b in data {
            c ^= b as u32;
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }

    #[test]
    fn item_08_huge_png_is_refused_before_decoding() {
        let dir = tmp("i35-08");
        // A PNG of 32000 x 32000 grey pixels (1 GB decoded): its header and the start of its
        // pixel data (the decoder reads the header up to the first IDAT chunk).
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        let mut chunk = |kind_and_data: Vec<u8>| {
            png.extend_from_slice(&(kind_and_data.len() as u32 - 4).to_be_bytes());
            png.extend_from_slice(&kind_and_data);
            png.extend_from_slice(&crc32(&kind_and_data).to_be_bytes());
        };
        let mut ihdr = b"IHDR".to_vec();
        ihdr.extend_from_slice(&32000u32.to_be_bytes());
        ihdr.extend_from_slice(&32000u32.to_be_bytes());
        ihdr.extend_from_slice(&[8, 0, 0, 0, 0]);
        chunk(ihdr);
        chunk(b"IDAT\x78\x9c\x00\x00\x00".to_vec());
        std::fs::write(dir.join("big.png"), &png).unwrap();
        // 1 mm pixels: 32 m, 800 x 800 cells at 25 cells/m.
        let y = ros_yaml(
            &dir,
            "big.yaml",
            "image: big.png\nresolution: 0.001\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        );
        let o = maps_check(&[&y], &[]);
        fails_with(&o, &["big.png", "too large"]);
    }

    #[test]
    fn item_09_a_run_failing_at_run_time_does_not_block_the_corrected_rerun() {
        let dir = tmp("i35-09");
        let cfg = ex_config(&dir, |_| {});
        let bad = dir.join("bad");
        let good = dir.join("good");
        std::fs::create_dir_all(&bad).unwrap();
        std::fs::create_dir_all(&good).unwrap();
        let plan = repo().join("configs/goal_seeking/maps/U_shape.json");
        std::fs::copy(&plan, good.join("u.json")).unwrap();
        // A plan that only fails when it is loaded (at run time): too few vertices.
        std::fs::write(bad.join("a.json"), r#"{"verts": [[0,0],[1,0]]}"#).unwrap();
        std::fs::copy(&plan, bad.join("u.json")).unwrap();
        let out = dir.join("out");
        let o = run_ex(&cfg, &out, &["--maps", bad.to_str().unwrap()]);
        assert!(!o.status.success(), "the bad plan fails the run");
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        let o = run_ex(&cfg, &out, &["--maps", good.to_str().unwrap()]);
        assert!(o.status.success(), "the corrected rerun: {}", stderr(&o));
        assert_eq!(lines(&out.join("runs.jsonl")), tiny_explore().methods.len());
    }

    #[test]
    fn item_10_timing_refuses_a_directory_of_other_results() {
        let dir = tmp("i35-10");
        let cfg = gs_config(&dir, 1, 2, |_| {});
        let out = dir.join("gs");
        assert!(run_gs(&cfg, &out, &[]).status.success());
        let table = std::fs::read_to_string(out.join("table.md")).unwrap();
        let mut c = timing();
        c.args(["--decisions", "1", "--threads", "1", "--out"])
            .arg(&out);
        let o = output_within(c, 300);
        fails_with(&o, &["gs", "timing.json"]);
        assert_eq!(
            std::fs::read_to_string(out.join("table.md")).unwrap(),
            table
        );
        // A held lock is refused too.
        let free = dir.join("t");
        std::fs::create_dir_all(&free).unwrap();
        let lock = lock_dir(&free).unwrap();
        let mut c = timing();
        c.args(["--decisions", "1", "--threads", "1", "--out"])
            .arg(&free);
        fails_with(&output_within(c, 300), &["another process"]);
        drop(lock);
    }

    #[test]
    fn item_11_unknown_keys_and_duplicate_verts_are_refused() {
        let dir = tmp("i35-11");
        std::fs::write(dir.join("sq.pgm"), SQUARE_PGM).unwrap();
        let y = ros_yaml(
            &dir,
            "extra.yaml",
            "image: sq.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nfree_tresh: 0.2\n",
        );
        fails_with(&maps_check(&[&y], &[]), &["extra.yaml", "free_tresh"]);
        let j = dir.join("extra.json");
        std::fs::write(
            &j,
            r#"{"verts": [[0,0],[10,0],[10,10],[0,10]], "vertz": []}"#,
        )
        .unwrap();
        fails_with(&maps_check(&[&j], &[]), &["extra.json", "vertz"]);
        let d = dir.join("dup.json");
        std::fs::write(
            &d,
            r#"{"verts": [[0,0],[10,0],[10,10],[0,10]], "verts": [[0,0],[20,0],[20,20],[0,20]]}"#,
        )
        .unwrap();
        fails_with(&maps_check(&[&d], &[]), &["dup.json", "verts", "twice"]);
        let o = run_ex(
            &ex_config(&dir, |v| {
                v["plans"]["generate"]["options"] = options(|o| o["room_sise_m"] = 3.0.into());
            }),
            &dir.join("e"),
            &[],
        );
        fails_with(&o, &["plans.generate.options", "room_sise_m"]);
    }

    #[test]
    fn item_12_timing_refuses_what_goal_search_refuses() {
        let dir = tmp("i35-12");
        std::fs::write(
            dir.join("t.json"),
            r#"{"name": "t", "decisions": 1, "seed": 1, "goal_seeking_scenario": "V_shape", "exploration_method": "AR"}"#,
        )
        .unwrap();
        for (field, at, why) in [
            ("start", [0.05, 0.05], "not collision-free"),
            ("goal", [50.0, 3.0], "outside the map"),
        ] {
            let cfg = gs_config(&dir, 1, 2, |v| {
                v["scenarios"][0][field] = serde_json::json!(at);
            });
            let mut c = timing();
            c.arg("--config")
                .arg(dir.join("t.json"))
                .arg("--goal-search")
                .arg(&cfg)
                .args(["--threads", "1", "--out"])
                .arg(dir.join("out"));
            let o = output_within(c, 300);
            fails_with(&o, &[&format!("scenarios[0].{field}"), why]);
        }
    }

    #[test]
    fn item_13_coordinates_beyond_what_f64_resolves_are_refused() {
        let dir = tmp("i35-13");
        let j = dir.join("far.json");
        std::fs::write(
            &j,
            r#"{"verts": [[1e15,0],[1.00000000000001e15,0],[1.00000000000001e15,10],[1e15,10]]}"#,
        )
        .unwrap();
        fails_with(
            &maps_check(&[&j], &[]),
            &["far.json", "verts[0][0]", "exceeds the limit"],
        );
        std::fs::write(dir.join("sq.pgm"), SQUARE_PGM).unwrap();
        for v in ["1e15", "1e300"] {
            let y = ros_yaml(
                &dir,
                "far.yaml",
                &format!(
                    "image: sq.pgm\nresolution: 0.5\norigin: [{v}, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
                ),
            );
            fails_with(
                &maps_check(&[&y], &[]),
                &["far.yaml", "origin[0]", "exceeds the limit"],
            );
        }
    }

    #[test]
    fn item_14_convert_never_overwrites_its_input_or_another_file() {
        let dir = tmp("i35-14");
        let plan = dir.join("u.json");
        std::fs::copy(repo().join("configs/goal_seeking/maps/U_shape.json"), &plan).unwrap();
        let y = dir.join("u.yaml");
        let o = maps().arg("convert").arg(&plan).arg(&y).output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read(&y).unwrap();
        let o = maps().arg("convert").arg(&y).arg(&y).output().unwrap();
        fails_with(&o, &["u.yaml"]);
        assert_eq!(std::fs::read(&y).unwrap(), text, "the source is intact");
        // An unrelated .pgm of the output's name.
        std::fs::write(dir.join("v.pgm"), b"mine").unwrap();
        let o = maps()
            .arg("convert")
            .arg(&plan)
            .arg(dir.join("v.yaml"))
            .output()
            .unwrap();
        fails_with(&o, &["v.pgm", "exists"]);
        assert_eq!(std::fs::read(dir.join("v.pgm")).unwrap(), b"mine");
    }

    #[test]
    fn item_15_method_names_giving_one_picture_file_are_refused() {
        let dir = tmp("i35-15");
        let cfg = ex_config(&dir, |v| {
            let m = v["methods"][0].clone();
            let mut a = m.clone();
            a["name"] = "AR small".into();
            let mut b = m;
            b["name"] = "AR_small".into();
            v["methods"] = serde_json::json!([a, b]);
            v["repeats"] = 2.into();
            v["plans"]["generate"]["count"] = 1.into();
        });
        let o = run_ex(&cfg, &dir.join("o"), &["--render"]);
        fails_with(&o, &["methods[1].name", "AR_small", "same picture file"]);
    }

    #[test]
    fn item_16_a_refused_render_creates_no_frames_directory() {
        let dir = tmp("i35-16");
        let cfg = gs_config(&dir, 1, 2, |_| {});
        let foreign = dir.join("foreign");
        std::fs::create_dir_all(&foreign).unwrap();
        std::fs::write(foreign.join("runs.jsonl"), "not ours\n").unwrap();
        let o = gs()
            .arg("--config")
            .arg(&cfg)
            .arg("--out")
            .arg(&foreign)
            .args(["--scenario", "V_shape", "render", "--run", "0"])
            .output()
            .unwrap();
        fails_with(&o, &["foreign"]);
        assert!(!foreign.join("frames").exists(), "no frames/ made");
    }

    #[test]
    fn item_17_timing_explore_argument_splits_at_the_last_colon() {
        let dir = tmp("i35-17");
        let colon = dir.join("a:b");
        std::fs::create_dir_all(&colon).unwrap();
        let cfg = ex_config(&colon, |_| {});
        let o = timing()
            .arg("--explore")
            .arg(format!("{}:NoSuchMethod", cfg.display()))
            .args(["--decisions", "1", "--out"])
            .arg(dir.join("t"))
            .output()
            .unwrap();
        fails_with(&o, &["no method `NoSuchMethod`"]);
        let o = timing()
            .arg("--explore")
            .arg(format!("{}:", cfg.display()))
            .args(["--decisions", "1", "--out"])
            .arg(dir.join("t"))
            .output()
            .unwrap();
        fails_with(&o, &["no method after the `:`"]);
    }

    #[test]
    fn item_18_no_nan_inf_or_301_digit_numbers_in_outputs_and_errors() {
        let dir = tmp("i35-18");
        let plan = repo().join("configs/goal_seeking/maps/U_shape.json");
        let o = maps_check(&[&plan], &["--resolution", "1e-300"]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(!out.contains("NaN") && !out.contains("inf"), "{out}");
        fails_with(&o, &["--resolution"]);
        let cfg = gs_config(&dir, 1, 2, |_| {});
        let o = run_gs(
            &cfg,
            &dir.join("o"),
            &["--set", "settings.lidar.range=1e300"],
        );
        fails_with(&o, &["lidar.range", "1e300"]);
        assert!(!stderr(&o).contains("0000000000"), "{}", stderr(&o));
    }

    #[test]
    fn item_19_messages_say_what_happened() {
        let dir = tmp("i35-19");
        // No start given: the message does not speak of one.
        let cfg = ex_config(&dir, |v| {
            for m in v["methods"].as_array_mut().unwrap() {
                m["settings"]["robot"]["radius"] = 9.0.into();
            }
        });
        let o = run_ex(&cfg, &dir.join("e"), &[]);
        assert!(!o.status.success());
        assert!(!stderr(&o).contains("the start given"), "{}", stderr(&o));
        // beta2 is named as beta2.
        let gcfg = gs_config(&dir, 1, 2, |_| {});
        let o = run_gs(&gcfg, &dir.join("o"), &["--set", "settings.svi.beta2=1"]);
        fails_with(&o, &["svi.beta2"]);
        // A map file name that is not UTF-8 cannot be a plan id.
        use std::os::unix::ffi::OsStrExt;
        let odd = dir.join("odd");
        std::fs::create_dir_all(&odd).unwrap();
        std::fs::copy(
            repo().join("configs/goal_seeking/maps/U_shape.json"),
            odd.join(std::ffi::OsStr::from_bytes(b"\xff.json")),
        )
        .unwrap();
        let o = run_ex(&cfg, &dir.join("e2"), &["--maps", odd.to_str().unwrap()]);
        fails_with(&o, &["UTF-8"]);
        // Negative counts are named as such.
        for (mut c, flag) in [
            (gs(), "--runs"),
            (ex(), "--count"),
            (gs(), "--threads"),
            (timing(), "--decisions"),
            (maps(), "--count"),
        ] {
            if flag == "--count" && c.get_program().to_string_lossy().ends_with("maps") {
                c.arg("generate");
            }
            let o = c.args([flag, "-1"]).output().unwrap();
            let e = stderr(&o);
            assert!(
                !o.status.success() && e.contains("not a count"),
                "{flag}: {e}"
            );
            assert!(!e.contains("unexpected argument"), "{flag}: {e}");
        }
    }

    #[test]
    fn item_20_names_have_a_length_bound() {
        let dir = tmp("i35-20");
        let big = "n".repeat(1 << 20);
        let cfg = gs_config(&dir, 1, 2, |v| v["name"] = big.clone().into());
        let o = run_gs(&cfg, &dir.join("o"), &[]);
        fails_with(&o, &["field `name`", "too long"]);
        assert!(stderr(&o).len() < 2000, "{} bytes", stderr(&o).len());
        let ecfg = ex_config(&dir, |v| v["methods"][0]["name"] = big.clone().into());
        let o = run_ex(&ecfg, &dir.join("e"), &[]);
        fails_with(&o, &["methods[0].name", "too long"]);
        assert!(stderr(&o).len() < 2000, "{} bytes", stderr(&o).len());
    }
}
