//! Animated replays (`goal-search render --animation`, `explore --replay`) and Rerun recordings
//! (`--rerun`, cargo feature `rerun`): one frame, or one timeline entry, a decision.

mod common;

use common::repo;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn goal_search() -> Command {
    Command::new(common::exe(
        "goal-search",
        env!("CARGO_BIN_EXE_goal-search"),
    ))
}

fn explore() -> Command {
    Command::new(common::exe("explore", env!("CARGO_BIN_EXE_explore")))
}

fn ok(o: Output) -> String {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn lines(path: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The number of frames an animated PNG holds, counted by decoding every one of them, and the
/// picture size.
fn apng_frames(path: &Path) -> (usize, u32, u32) {
    let file = std::fs::File::open(path).unwrap();
    let mut dec = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let (w, h) = (dec.info().width, dec.info().height);
    let announced = dec
        .info()
        .animation_control
        .expect("an animated PNG")
        .num_frames;
    let mut buf = vec![0u8; dec.output_buffer_size().unwrap()];
    let mut n = 0;
    while n < announced as usize + 1 {
        match dec.next_frame(&mut buf) {
            Ok(_) => n += 1,
            Err(_) => break,
        }
    }
    assert_eq!(n, announced as usize, "frames decoded vs announced");
    (n, w, h)
}

/// The paper's goal-seeking config cut to V_shape, `runs` runs of at most `t_max` decisions.
fn tiny_goal_config(dir: &Path, runs: usize, t_max: usize) -> PathBuf {
    common::tiny_goal_config(dir, runs, t_max, |_| {})
}

#[test]
fn goal_search_render_writes_one_animation_frame_per_decision() {
    let dir = common::tmp("replay", "gs-animation");
    let cfg = tiny_goal_config(&dir, 1, 6);
    let out = dir.join("out");
    ok(goal_search()
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap());
    let steps = lines(&out.join("runs.jsonl"))[0]["steps"].as_u64().unwrap() as usize;
    assert!(steps > 0);
    let anim = dir.join("anim/V.png");
    let text = ok(goal_search()
        .args([
            "render",
            "--scenario",
            "V_shape",
            "--run",
            "0",
            "--no-frames",
        ])
        .args(["--ppm", "20", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--animation")
        .arg(&anim)
        .output()
        .unwrap());
    assert!(text.contains(&format!("{steps} frames in")), "{text}");
    let (frames, w, h) = apng_frames(&anim);
    assert_eq!(frames, steps);
    assert!(w > 100 && h > 100, "{w} x {h}");
    // --no-frames: no PNG frame directory.
    assert!(!out.join("frames").exists());
}

#[test]
fn explore_replay_writes_one_animation_frame_per_decision_of_the_logged_run() {
    let dir = common::tmp("replay", "explore");
    let cfg = repo().join("configs/exploration/smoke.json");
    let out = dir.join("out");
    let common_args = |c: &mut Command| {
        c.arg("--config")
            .arg(&cfg)
            .args([
                "--count",
                "1",
                "--set",
                "methods.*.settings.t_max=4",
                "--out",
            ])
            .arg(&out);
    };
    let mut study = explore();
    common_args(&mut study);
    ok(study.arg("--quiet").output().unwrap());
    let records = lines(&out.join("runs.jsonl"));
    let ar = records.iter().find(|r| r["method"] == "AR small").unwrap();
    let plan = ar["plan"].as_str().unwrap().to_string();
    let steps = ar["steps"].as_u64().unwrap() as usize;
    let mut replay = explore();
    common_args(&mut replay);
    let text = ok(replay
        .args(["--replay", &plan, "--method", "AR small", "--ppm", "15"])
        .output()
        .unwrap());
    // "AR small" is not a clean file name: the method's index keeps it apart from "AR_small".
    let anim = out.join("replays").join(format!("{plan}-AR_small-2.png"));
    assert!(text.contains(&anim.display().to_string()), "{text}");
    let (frames, _, _) = apng_frames(&anim);
    assert_eq!(frames, steps);
    // An unknown plan or method is refused, naming it.
    let mut bad = explore();
    common_args(&mut bad);
    let o = bad.args(["--replay", "no-such-plan"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--replay no-such-plan"));
    let mut bad = explore();
    common_args(&mut bad);
    let o = bad
        .args(["--replay", &plan, "--method", "ARX"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--method ARX"));
}

#[cfg(not(feature = "rerun"))]
#[test]
fn rerun_without_the_feature_is_a_clear_error_before_any_run() {
    let dir = common::tmp("replay", "no-rerun");
    let cfg = tiny_goal_config(&dir, 1, 3);
    let out = dir.join("out");
    let o = goal_search()
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--rerun")
        .arg(dir.join("x.rrd"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--features rerun"), "{err}");
    assert!(!out.exists(), "nothing is written before the refusal");
    assert!(!dir.join("x.rrd").exists());
}

/// Reads a recording back with Rerun's own reader (`rerun rrd print` of the Python SDK, the
/// version of the Rust crate: `pip install rerun-sdk==0.36.3`) and checks one entry a
/// decision on every path. Needs the feature and that SDK: `cargo test --release -p
/// appraise-experiments --features rerun --test replay -- --ignored`.
#[cfg(feature = "rerun")]
#[test]
#[ignore = "needs the rerun-sdk Python package (pip install rerun-sdk==0.36.3)"]
fn rerun_recording_holds_one_entry_per_decision_on_each_path() {
    let dir = common::tmp("replay", "rerun");
    let cfg = tiny_goal_config(&dir, 1, 12);
    let out = dir.join("out");
    let rrd = dir.join("run.rrd");
    ok(goal_search()
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .arg("--rerun")
        .arg(&rrd)
        .output()
        .unwrap());
    let steps = lines(&out.join("runs.jsonl"))[0]["steps"].as_u64().unwrap();
    let o = Command::new("python3")
        .arg(repo().join("scripts/rerun-entries.py"))
        .arg(&rrd)
        .output()
        .expect("python3");
    let text = ok(o);
    let counts: serde_json::Value = serde_json::from_str(&text).unwrap();
    let counts = counts.as_object().unwrap();
    let run = "/V_shape/run000";
    for path in [
        "map/belief",
        "map/robot",
        "map/trajectory",
        "algorithm",
        "impasses",
        "log",
        "decision_ms",
        // CA is evaluated at every decision of A1-A3; other mechanisms where proposed.
        "map/mechanisms/CA",
        "appraisals/CA/progress",
        "appraisals/CA/desirability",
        "appraisals/CA/constraint",
        "appraisals/CA/information_gain",
        "appraisals/CA/accumulated_constraints",
    ] {
        let key = format!("{run}/{path}");
        assert_eq!(
            counts.get(&key).and_then(|v| v.as_u64()),
            Some(steps),
            "{key}: {text}"
        );
    }
    let sr = counts[&format!("{run}/map/mechanisms/SR")]
        .as_u64()
        .unwrap();
    assert!(
        sr >= 1 && sr <= steps,
        "SR evaluated {sr} times in {steps} decisions"
    );
    assert_eq!(counts[&format!("{run}/map/truth")].as_u64(), Some(1));
}
