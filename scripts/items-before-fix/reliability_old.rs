//! Issue 13 items 04 and 12, copied from main's tests/reliability.rs to run on the code before the fix.
mod common;
use appraise_experiments::explore::{ExploreConfig, PlanSource, RunOptions, Shard, load_explore, merge, plan_list, run_study};
use common::repo;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
fn tmp(name: &str) -> PathBuf { let d = std::env::temp_dir().join(format!("appraise-old-{}-{name}", std::process::id())); let _ = std::fs::remove_dir_all(&d); std::fs::create_dir_all(&d).unwrap(); d }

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
    }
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
