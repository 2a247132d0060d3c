//! End-to-end tests of the `maps` and `timing` binaries.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    common::tmp("mt", name)
}

fn maps(args: &[&Path]) -> Output {
    Command::new(common::exe("maps", env!("CARGO_BIN_EXE_maps")))
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn maps_generate_check_render_and_convert_round_trip() {
    let d = tmp("maps");
    let gen_dir = d.join("gen");
    let p = Path::new;
    ok(&maps(&[
        p("generate"),
        p("--count"),
        p("2"),
        p("--seed"),
        p("5"),
        p("--out"),
        &gen_dir,
    ]));
    let plan = gen_dir.join("gen-0001.json");
    let report = ok(&maps(&[p("check"), &gen_dir.join("gen-0000.json"), &plan]));
    assert_eq!(report.matches("  ok").count(), 2, "{report}");
    assert!(
        report.contains("reachable from each other at radius 0.2 m"),
        "{report}"
    );

    let png = d.join("plan.png");
    ok(&maps(&[p("render"), &plan, p("--out"), &png]));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));

    // HouseExpo -> ROS -> HouseExpo keeps the free area within the boundary-tracing error.
    let yaml = d.join("plan.yaml");
    let back = d.join("back.json");
    ok(&maps(&[p("convert"), &plan, &yaml]));
    ok(&maps(&[p("convert"), &yaml, &back]));
    let free = |text: &str| -> f64 {
        let line = text.lines().find(|l| l.contains(" free (")).unwrap();
        let inner = line.split(" free (").nth(1).unwrap();
        inner.split(" m^2").next().unwrap().parse().unwrap()
    };
    let a = free(&ok(&maps(&[p("check"), &plan])));
    let b = free(&ok(&maps(&[p("check"), &yaml])));
    let c = free(&ok(&maps(&[p("check"), &back])));
    assert_eq!(a, b, "the ROS map is the same raster");
    assert!((a - c).abs() / a < 0.03, "{a} vs {c}");

    // A missing file is an error naming it, not a panic.
    let missing = d.join("missing.json");
    let o = maps(&[p("check"), &missing]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("missing.json") && err.contains("cannot access file"),
        "{err}"
    );
    assert_eq!(
        err.matches("os error 2").count(),
        1,
        "cause printed once: {err}"
    );
}

#[test]
fn timing_writes_the_figure_7_split_as_json_table_and_chart() {
    let d = tmp("timing");
    let o = Command::new(common::exe("timing", env!("CARGO_BIN_EXE_timing")))
        .args(["--decisions", "3", "--threads", "2", "--out"])
        .arg(&d)
        .output()
        .unwrap();
    ok(&o);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("timing.json")).unwrap()).unwrap();
    let settings = json["settings"].as_array().unwrap();
    assert_eq!(settings.len(), 2, "goal seeking and exploration");
    for s in settings {
        assert_eq!(s["decisions"], 3);
        let phases = s["phases"].as_array().unwrap();
        let names: Vec<&str> = phases.iter().map(|p| p["name"].as_str().unwrap()).collect();
        for want in [
            "deliberate attention proposal",
            "evaluation: inference (SVI), summed",
            "evaluation: appraisal estimation, summed",
            "affective response",
            "whole decision",
            "whole decision, with the phase timers",
        ] {
            assert!(names.contains(&want), "{names:?}");
        }
        for p in phases {
            let (lo, med, hi) = (
                p["p10_ms"].as_f64().unwrap(),
                p["median_ms"].as_f64().unwrap(),
                p["p90_ms"].as_f64().unwrap(),
            );
            assert!(lo >= 0.0 && lo <= med && med <= hi, "{p}");
        }
    }
    let table = std::fs::read_to_string(d.join("table.md")).unwrap();
    assert!(table.contains("whole decision") && table.contains("decisions/s"));
    assert!(
        std::fs::read(d.join("figure7.png"))
            .unwrap()
            .starts_with(b"\x89PNG")
    );
}

/// `timing` makes each decision with and without its phase timers and stops when the two differ,
/// so its timing wrapper must forward every method of the perception model. `best.json`'s
/// frontier method backtracks along `PerceptionModel::way_to_information` (first at decision 21
/// on the first generated plan): with that method not forwarded, the timed run took the default
/// (no way) and `timing` stopped there.
#[test]
fn timing_times_a_frontier_method_on_the_decisions_it_makes_untimed() {
    let d = tmp("timing-frontier");
    let method = format!(
        "{}:AR frontier safe",
        common::repo()
            .join("configs/exploration/best.json")
            .display()
    );
    let o = Command::new(common::exe("timing", env!("CARGO_BIN_EXE_timing")))
        .args([
            "--decisions",
            "25",
            "--threads",
            "1",
            "--explore",
            &method,
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    let out = ok(&o);
    assert!(out.contains("AR frontier safe"), "{out}");
    assert!(
        out.contains("1 impasse(s)"),
        "the run reaches a backtracking decision: {out}"
    );
}
