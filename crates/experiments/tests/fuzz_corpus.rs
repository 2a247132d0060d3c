//! Item 15 of issue 13: a bounded corpus run of every parser a user feeds, in the normal test
//! suite (the long runs are the `cargo fuzz` targets in `fuzz/`, same harnesses). Inputs are
//! arbitrary bytes and structured mutations (byte flips, cuts, insertions, splices) of valid
//! files; each harness must return, without a panic and within a time bound, with an error or
//! a valid value. Also the round trip of item 2: every record and summary the binaries write
//! reads back, including 0-step runs, 0 successes and empty scenarios.

mod common;

use appraise_experiments::config::load_goal_search;
use appraise_experiments::fuzzing;
use appraise_experiments::goal_search::{RunRecord, Summary, summarise, table_md};
use appraise_experiments::output::parse_jsonl;
use common::repo;
use proptest::prelude::*;
use std::time::{Duration, Instant};

/// Valid seeds of each input kind.
fn seeds(kind: &str) -> Vec<Vec<u8>> {
    let read = |p: &str| std::fs::read(repo().join(p)).unwrap();
    match kind {
        "config" => vec![
            read("configs/goal_seeking/paper.json"),
            read("configs/exploration/smoke.json"),
        ],
        "plan" => vec![
            read("configs/goal_seeking/maps/U_shape.json"),
            br#"{"verts": [[0,0],[2,0],[2,2],[0,2]], "room_category": {"a": [[0,0,1,1]]}}"#
                .to_vec(),
        ],
        "ros" => {
            let mut v = b"image: m.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\0P5\n4 3\n255\n".to_vec();
            v.extend([254u8; 12]);
            let mut p = b"image: m.png\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\0".to_vec();
            p.extend(tiny_png());
            vec![v, p]
        }
        "jsonl" => vec![sample_jsonl().into_bytes()],
        "shard" => vec![b"1/4".to_vec(), b" 3 / 7".to_vec()],
        "set" => vec![
            b"settings.svi.epochs=200\nscenarios.1.start=[10.5, 3.0]".to_vec(),
            b"settings.controller.affective_responses.backtracking_target=informative".to_vec(),
        ],
        _ => unreachable!(),
    }
}

fn tiny_png() -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, 3, 2);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        w.write_image_data(&[254, 0, 254, 254, 205, 254]).unwrap();
    }
    out
}

fn record(steps: usize, reached: bool) -> RunRecord {
    RunRecord {
        scenario: "V_shape".into(),
        run: steps,
        seed: 42,
        reached,
        steps,
        distance: 0.1 * steps as f64,
        collisions: 0,
        wall_time_s: 0.01,
        decision_ms_median: (steps > 0).then_some(1.5),
        start: [1.0, 2.0],
        trajectory: vec![[1.0, 2.0]; steps + 1],
        mechanisms: vec!["deliberate".into(); steps],
    }
}

fn sample_jsonl() -> String {
    [record(0, true), record(3, false)]
        .iter()
        .map(|r| serde_json::to_string(r).unwrap() + "\n")
        .collect()
}

/// Structured mutations of a valid input.
fn mutated(kind: &'static str) -> impl Strategy<Value = Vec<u8>> {
    let base = seeds(kind);
    (
        0..base.len(),
        prop::collection::vec((any::<usize>(), any::<u8>(), 0u8..5), 0..6),
    )
        .prop_map(move |(i, edits)| {
            let mut v = base[i].clone();
            for (at, byte, op) in edits {
                let n = v.len().max(1);
                let at = at % n;
                match op {
                    0 if !v.is_empty() => v[at] = byte,
                    1 => v.truncate(at),
                    2 => v.insert(at.min(v.len()), byte),
                    3 if !v.is_empty() => {
                        // Duplicate a slice (repeats fields, lines, digits).
                        let end = (at + 1 + byte as usize).min(v.len());
                        let piece = v[at..end].to_vec();
                        v.splice(at..at, piece);
                    }
                    _ => {
                        let digits = b"1e308-0.5e-9999999";
                        v.splice(at.min(v.len())..at.min(v.len()), digits.iter().copied());
                    }
                }
            }
            v
        })
}

fn inputs(kind: &'static str) -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        1 => prop::collection::vec(any::<u8>(), 0..256),
        4 => mutated(kind),
    ]
}

/// Run `f` on `data`; a panic fails the case (proptest reports the input), so does a slow one.
fn bounded(f: fn(&[u8]), data: &[u8]) -> Result<(), TestCaseError> {
    let t = Instant::now();
    f(data);
    let took = t.elapsed();
    prop_assert!(took < Duration::from_secs(5), "took {took:?}");
    Ok(())
}

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(400))]

    #[test]
    fn item_15_corpus_config_json(data in inputs("config")) {
        bounded(fuzzing::config_json, &data)?;
    }

    #[test]
    fn item_15_corpus_set_overrides(data in inputs("set")) {
        bounded(fuzzing::set_overrides, &data)?;
    }

    #[test]
    fn item_15_corpus_houseexpo_json(data in inputs("plan")) {
        bounded(fuzzing::houseexpo_json, &data)?;
    }

    #[test]
    fn item_15_corpus_ros_map(data in inputs("ros")) {
        bounded(fuzzing::ros_map, &data)?;
    }

    #[test]
    fn item_15_corpus_runs_jsonl(data in inputs("jsonl")) {
        bounded(fuzzing::runs_jsonl, &data)?;
    }

    #[test]
    fn item_15_corpus_shard_spec(data in inputs("shard")) {
        bounded(fuzzing::shard_spec, &data)?;
    }
}

proptest! {
    #![proptest_config(config(64))]

    /// Item 2: records with 0 steps, summaries with 0 successes or no runs at all, read back
    /// exactly, and their table has no NaN.
    #[test]
    fn item_02_records_and_summaries_round_trip(
        runs in prop::collection::vec((0usize..4, any::<bool>(), 0.0f64..100.0), 0..6),
        scenarios in 0usize..3,
    ) {
        let (mut cfg, _) = load_goal_search(None).unwrap();
        cfg.scenarios.truncate(scenarios.max(1));
        cfg.runs = 10;
        let recs: Vec<RunRecord> = runs
            .iter()
            .enumerate()
            .map(|(k, &(steps, reached, ms))| RunRecord {
                scenario: cfg.scenarios[k % cfg.scenarios.len()].name.clone(),
                run: k,
                decision_ms_median: (steps > 0).then_some(ms),
                ..record(steps, reached)
            })
            .collect();
        let text: String = recs
            .iter()
            .map(|r| serde_json::to_string(r).unwrap() + "\n")
            .collect();
        let back = parse_jsonl::<RunRecord>(text.as_bytes(), "runs.jsonl").unwrap();
        prop_assert_eq!(&back.records, &recs);
        let shown = &cfg.scenarios[..scenarios.min(cfg.scenarios.len())];
        let summary = summarise(&cfg, shown, &recs);
        let json = serde_json::to_string_pretty(&summary).unwrap();
        let again: Summary = serde_json::from_str(&json).unwrap();
        prop_assert_eq!(&again, &summary);
        let table = table_md(&cfg, &summary);
        prop_assert!(!table.contains("NaN") && !table.contains("inf"), "{}", table);
    }

    /// Item 2 for explore: summaries of no runs (or runs without decisions) read back.
    #[test]
    fn item_02_explore_summaries_round_trip(plans in 0usize..3) {
        use appraise_experiments::explore::{Summary as ExSummary, load_explore, summarise as ex_summarise, table_md as ex_table};
        let (cfg, _, _) = load_explore(None).unwrap();
        let ids: Vec<String> = (0..plans).map(|i| format!("gen-{i:04}")).collect();
        let s = ex_summarise(&cfg, &ids, &[]);
        let again: ExSummary = serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        prop_assert_eq!(&again, &s);
        prop_assert!(!ex_table(&cfg, &s).contains("NaN"));
    }
}
