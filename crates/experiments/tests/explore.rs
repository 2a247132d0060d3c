//! The exploration study end to end on two tiny generated plans: shards, resume, merge,
//! thread-count independence, and the `explore` binary's error reporting.

use appraise_experiments::explore::{
    ExploreConfig, PlanSource, RunOptions, RunRecord, Shard, Summary, load_explore, merge,
    plan_list, run_study,
};
use appraise_experiments::output::read_jsonl;
use std::path::{Path, PathBuf};
use std::process::Command;

fn smoke_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/exploration/smoke.json")
}

fn tiny() -> ExploreConfig {
    let (mut cfg, _, _) = load_explore(Some(&smoke_path())).expect("smoke config");
    for m in &mut cfg.methods {
        m.settings.t_max = 3;
    }
    cfg.plans = PlanSource::Generate {
        count: 2,
        seed: 11,
        options: None,
    };
    cfg
}

fn opts(out: &Path, threads: usize, shard: Option<Shard>) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        threads,
        shard,
        quiet: true,
        recorder: None,
    }
}

/// The summary without the measured decision times.
fn strip(mut s: Summary) -> Summary {
    for m in &mut s.methods {
        m.decision_ms_median = None;
    }
    s
}

/// A record without its wall times.
fn strip_rec(mut r: RunRecord) -> RunRecord {
    r.wall_time_s = 0.0;
    r.decision_ms.iter_mut().for_each(|v| *v = 0.0);
    r
}

#[test]
fn shards_are_disjoint_and_cover_the_list() {
    let list: Vec<usize> = (0..23).collect();
    for n in 1..=7 {
        let mut seen = Vec::new();
        for k in 1..=n {
            let s = Shard::parse(&format!("{k}/{n}")).unwrap();
            seen.extend(s.select(&list));
        }
        seen.sort();
        assert_eq!(seen, list, "N = {n}");
    }
}

#[test]
fn bad_shards_are_refused_with_a_reason() {
    for (s, why) in [
        ("3/2", "1..=2"),
        ("0/2", "numbered from 1"),
        ("1/0", "N must"),
        ("a/2", "K is not"),
        ("2", "K/N"),
    ] {
        let e = Shard::parse(s).unwrap_err().to_string();
        assert!(e.contains("--shard") && e.contains(why), "{s}: {e}");
    }
}

#[test]
fn run_resumes_and_is_independent_of_threads() {
    let cfg = tiny();
    let plans = plan_list(&cfg, Path::new(".")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("one"), dir.path().join("two"));
    let ra = run_study(&cfg, &plans, &opts(&a, 1, None)).unwrap();
    assert_eq!((ra.ran, ra.resumed), (6, 0));
    assert!(a.join("summary.json").exists() && a.join("table.md").exists());
    assert!(a.join("figure5.png").exists() && a.join("figure5.svg").exists());
    let rb = run_study(&cfg, &plans, &opts(&b, 2, None)).unwrap();
    assert_eq!(strip(ra.summary.clone()), strip(rb.summary.clone()));
    let sa: Vec<RunRecord> = ra.records.into_iter().map(strip_rec).collect();
    let sb: Vec<RunRecord> = rb.records.into_iter().map(strip_rec).collect();
    assert_eq!(sa, sb);
    // Every method starts from the same place on a plan.
    assert_eq!(sa[0].start, sa[1].start);
    assert_eq!(sa[0].start, sa[2].start);

    // Resume: nothing to do.
    let again = run_study(&cfg, &plans, &opts(&a, 2, None)).unwrap();
    assert_eq!((again.ran, again.resumed), (0, 6));
    // Drop the last record and cut the one before in half (an interrupted write): one run is
    // redone... the cut-off line is dropped, so two are.
    let runs = a.join("runs.jsonl");
    let text = std::fs::read_to_string(&runs).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut cut = lines[..4].join("\n");
    cut.push('\n');
    cut.push_str(&lines[4][..lines[4].len() / 2]);
    std::fs::write(&runs, cut).unwrap();
    let redo = run_study(&cfg, &plans, &opts(&a, 2, None)).unwrap();
    assert_eq!((redo.ran, redo.resumed), (2, 4));
    assert_eq!(strip(redo.summary), strip(ra.summary.clone()));
    assert_eq!(read_jsonl::<RunRecord>(&runs).unwrap().len(), 6);

    // Another configuration in the same directory is refused.
    let mut other = cfg.clone();
    other.seed += 1;
    let e = run_study(&other, &plans, &opts(&a, 1, None))
        .unwrap_err()
        .to_string();
    assert!(e.contains("another configuration"), "{e}");
}

#[test]
fn shards_merge_to_the_whole_and_overlaps_are_refused() {
    let cfg = tiny();
    let plans = plan_list(&cfg, Path::new(".")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let whole = run_study(&cfg, &plans, &opts(&dir.path().join("whole"), 2, None)).unwrap();
    let s1 = dir.path().join("s1");
    let s2 = dir.path().join("s2");
    let r1 = run_study(&cfg, &plans, &opts(&s1, 1, Some(Shard { k: 1, n: 2 }))).unwrap();
    let r2 = run_study(&cfg, &plans, &opts(&s2, 1, Some(Shard { k: 2, n: 2 }))).unwrap();
    assert_eq!((r1.ran, r2.ran), (3, 3));
    let merged_dir = dir.path().join("merged");
    let (merged, missing) = merge(&[s1.clone(), s2.clone()], &merged_dir).unwrap();
    assert_eq!(missing, 0);
    assert_eq!(strip(merged), strip(whole.summary));
    assert!(merged_dir.join("table.md").exists() && merged_dir.join("figure5.png").exists());

    // Overlap: the same shard twice (a copy) is refused.
    let copy = dir.path().join("s1-copy");
    std::fs::create_dir_all(&copy).unwrap();
    for f in ["manifest.json", "runs.jsonl"] {
        std::fs::copy(s1.join(f), copy.join(f)).unwrap();
    }
    let e = merge(&[s1.clone(), copy], &dir.path().join("m2"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("overlapping"), "{e}");

    // Inconsistent: a shard of another configuration is refused.
    let mut other = cfg.clone();
    other.seed += 1;
    let s2b = dir.path().join("s2-other");
    run_study(&other, &plans, &opts(&s2b, 1, Some(Shard { k: 2, n: 2 }))).unwrap();
    let e = merge(&[s1, s2b], &dir.path().join("m3"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("different configurations"), "{e}");
}

#[test]
fn binary_runs_and_reports_bad_input() {
    let exe = env!("CARGO_BIN_EXE_explore");
    let dir = tempfile::tempdir().unwrap();
    let cfg_path = dir.path().join("tiny.json");
    std::fs::write(&cfg_path, serde_json::to_string_pretty(&tiny()).unwrap()).unwrap();
    let out = dir.path().join("out");
    let o = Command::new(exe)
        .args([
            "--config",
            cfg_path.to_str().unwrap(),
            "--count",
            "1",
            "--quiet",
            "--threads",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("| Mean explored |"), "{stdout}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["methods"].as_array().unwrap().len(), 3);
    for k in [
        "name",
        "maps",
        "not_fully_explored",
        "mean_explored",
        "maps_with_collisions",
        "collisions_per_timestep",
    ] {
        assert!(s["methods"][0].get(k).is_some(), "summary field {k}");
    }

    let o = Command::new(exe)
        .args([
            "--config",
            cfg_path.to_str().unwrap(),
            "--shard",
            "3/2",
            "--quiet",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--shard `3/2`"), "{e}");

    let bad = dir.path().join("bad.json");
    let text = std::fs::read_to_string(&cfg_path)
        .unwrap()
        .replace("\"meter2pixel\"", "\"meter2pixels\"");
    std::fs::write(&bad, text).unwrap();
    let o = Command::new(exe)
        .args(["--config", bad.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.json") && e.contains("meter2pixels"), "{e}");

    let o = Command::new(exe)
        .args([
            "--maps",
            dir.path().join("nope").to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no such file"));
}

#[test]
fn repeats_share_a_fixed_start_with_their_own_seeds_and_count_stuck_runs() {
    let mut cfg = tiny();
    cfg.plans = PlanSource::Generate {
        count: 1,
        seed: 11,
        options: None,
    };
    cfg.methods.truncate(1);
    let dir = tempfile::tempdir().unwrap();
    let plans = plan_list(&cfg, Path::new(".")).unwrap();
    let first = run_study(&cfg, &plans, &opts(&dir.path().join("one"), 1, None)).unwrap();
    let start = first.records[0].start;

    cfg.repeats = 3;
    cfg.start = Some(start);
    cfg.stuck_explored = Some(1.0);
    cfg.validate("test").unwrap();
    let plans = plan_list(&cfg, Path::new(".")).unwrap();
    let ids: Vec<&str> = plans.iter().map(|p| p.id.as_str()).collect();
    assert_eq!(ids, ["gen-0000#0", "gen-0000#1", "gen-0000#2"]);
    let rep = run_study(&cfg, &plans, &opts(&dir.path().join("rep"), 2, None)).unwrap();
    assert_eq!(rep.records.len(), 3);
    assert!(rep.records.iter().all(|r| r.start == start));
    let mut seeds: Vec<u64> = rep.records.iter().map(|r| r.seed).collect();
    seeds.dedup();
    assert_eq!(seeds.len(), 3, "each repeat has its own episode seed");
    let m = &rep.summary.methods[0];
    assert_eq!((m.maps, m.stuck), (3, Some(3)));
    assert!(m.std_error_explored.is_some());
    let table = std::fs::read_to_string(dir.path().join("rep/table.md")).unwrap();
    assert!(table.contains("Stuck (explored <= 100.0 %)"), "{table}");

    // No run explores nothing: none is stuck at 0.
    cfg.stuck_explored = Some(0.0);
    let s = appraise_experiments::explore::summarise(
        &cfg,
        &plans.iter().map(|p| p.id.clone()).collect::<Vec<_>>(),
        &rep.records,
    );
    assert_eq!(s.methods[0].stuck, Some(0));
}

#[test]
fn bad_repeats_starts_and_stuck_fractions_are_refused_by_field() {
    let cfg = tiny();
    for (edit, field) in [
        (
            Box::new(|c: &mut ExploreConfig| c.repeats = 0) as Box<dyn Fn(&mut ExploreConfig)>,
            "`repeats`",
        ),
        (
            Box::new(|c| c.stuck_explored = Some(1.5)),
            "`stuck_explored`",
        ),
        (Box::new(|c| c.start = Some([f64::NAN, 1.0])), "`start`"),
    ] {
        let mut c = cfg.clone();
        edit(&mut c);
        let e = c.validate("cfg.json").unwrap_err().to_string();
        assert!(e.contains("cfg.json") && e.contains(field), "{e}");
    }
    // A start outside the plan is refused before any run, naming the field and the plan.
    let mut c = cfg.clone();
    c.start = Some([-50.0, -50.0]);
    let plans = plan_list(&c, Path::new(".")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let e = run_study(&c, &plans, &opts(dir.path(), 1, None))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("field `start`") && e.contains("outside plan gen-0000"),
        "{e}"
    );
    assert!(
        !dir.path().join("manifest.json").exists(),
        "nothing is written before the start is checked"
    );
}

#[test]
fn binary_renders_repeats_with_an_overlay_and_names_a_bad_overlay() {
    let exe = env!("CARGO_BIN_EXE_explore");
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = tiny();
    cfg.repeats = 2;
    cfg.methods.truncate(2);
    let cfg_path = dir.path().join("tiny.json");
    std::fs::write(&cfg_path, serde_json::to_string_pretty(&cfg).unwrap()).unwrap();
    let run = |overlay: &Path, out: &Path| {
        Command::new(exe)
            .args(["--config", cfg_path.to_str().unwrap(), "--count", "1"])
            .args([
                "--quiet",
                "--render",
                "--overlay",
                overlay.to_str().unwrap(),
            ])
            .args(["--out", out.to_str().unwrap()])
            .output()
            .unwrap()
    };
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "decision,x,y\n0,1,2\n").unwrap();
    let o = run(&bad, &dir.path().join("none"));
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.csv") && e.contains("`x_m`"), "{e}");
    assert!(
        !dir.path().join("none").exists(),
        "nothing run with a bad overlay"
    );

    let good = dir.path().join("good.csv");
    std::fs::write(&good, "decision,x_m,y_m\n0,1.0,1.0\n1,1.5,1.2\n").unwrap();
    let out = dir.path().join("out");
    let o = run(&good, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut pictures: Vec<String> = std::fs::read_dir(out.join("trajectories"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    pictures.sort();
    let names: Vec<String> = cfg
        .methods
        .iter()
        .map(|m| format!("gen-0000-{}.png", m.name.replace(' ', "_")))
        .collect();
    assert_eq!(pictures, names, "one picture per plan and method");
}

/// The nearest-frontier baseline (`methods[].nearest_frontier`) runs beside the appraisal-driven
/// methods from their start, never collides, takes at most its step per decision (√2 m by
/// default, from `a_support` [2, 2]), and writes `table.md` with its column.
#[test]
fn the_nearest_frontier_baseline_shares_the_start_and_never_collides() {
    let mut cfg = tiny();
    let mut nf = cfg.methods[0].clone();
    nf.name = "nearest frontier".into();
    nf.settings.t_max = 60;
    nf.nearest_frontier = Some(Default::default());
    let mut nf06 = nf.clone();
    nf06.name = "nearest frontier 0.6".into();
    nf06.nearest_frontier = Some(appraise_gridworld::NearestFrontierConfig {
        step: Some(0.6),
        ..Default::default()
    });
    assert_eq!(nf.nearest_frontier_step(), Some(std::f64::consts::SQRT_2));
    assert_eq!(nf06.nearest_frontier_step(), Some(0.6));
    assert_eq!(cfg.methods[0].nearest_frontier_step(), None);
    cfg.methods.push(nf);
    cfg.methods.push(nf06);
    cfg.validate("test").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let plans = plan_list(&cfg, Path::new(".")).unwrap();
    let rep = run_study(&cfg, &plans, &opts(dir.path(), 2, None)).unwrap();
    for p in &plans {
        let runs: Vec<&RunRecord> = rep.records.iter().filter(|r| r.plan == p.id).collect();
        assert_eq!(runs.len(), cfg.methods.len());
        assert!(runs.iter().all(|r| r.start == runs[0].start), "{}", p.id);
        for r in runs
            .iter()
            .filter(|r| r.method.starts_with("nearest frontier"))
        {
            let step = if r.method.ends_with("0.6") {
                0.6
            } else {
                2f64.sqrt()
            };
            assert_eq!(r.collisions, 0, "{} {}", r.plan, r.method);
            assert_eq!(r.trajectory[0], r.start);
            assert_eq!(r.explored.len(), r.steps + 1);
            assert!(r.steps > 3 && r.steps <= 60);
            assert!(r.mechanisms.iter().all(|m| m == "NearestFrontier"));
            for w in r.trajectory.windows(2) {
                assert!((w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) <= step + 1e-9);
            }
            // It explores more than the first scan and never loses what it saw.
            assert!(
                r.final_explored() > r.explored[0] + 0.1,
                "{} {}",
                r.plan,
                r.method
            );
            assert!(r.explored.windows(2).all(|w| w[1] >= w[0]));
        }
    }
    let table = std::fs::read_to_string(dir.path().join("table.md")).unwrap();
    assert!(table.contains("nearest frontier (ours)"), "{table}");
    // A bad step is refused, naming the file, the field and the method.
    let mut bad = cfg.clone();
    bad.methods[1].nearest_frontier = Some(appraise_gridworld::NearestFrontierConfig {
        step: Some(-1.0),
        ..Default::default()
    });
    let e = bad.validate("cfg.json").unwrap_err().to_string();
    assert!(
        e.contains("cfg.json") && e.contains("methods[1].nearest_frontier.step"),
        "{e}"
    );
}
