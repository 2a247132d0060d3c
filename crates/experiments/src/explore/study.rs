//! Running (or resuming) a study in an output directory and merging shard directories.

use super::config::ExploreConfig;
use super::plans::{PlanRef, load_plan, repeated_plan};
use super::run::{RunRecord, run_one_observed, shared_start};
use super::summary::{Summary, figure5, summarise, table_md};
use crate::config::read_json;
use crate::output::{check_foreign_results, lock_dir, read_jsonl, write_atomic, write_json_atomic};
use crate::study::{Marker, Shard, Study};
use anyhow::{Context, Result, bail};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// What an output directory was made from: checked on resume and by [`merge`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The effective configuration (flags applied).
    pub config: ExploreConfig,
    /// The whole plan list (ids), before sharding.
    pub plans: Vec<String>,
    /// The shard of this directory, if any.
    pub shard: Option<Shard>,
}

/// Options of one study run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// Only this shard of the plan list.
    pub shard: Option<Shard>,
    /// Progress bar.
    pub quiet: bool,
    /// Record every decision of the runs made (not of those resumed).
    pub recorder: Option<std::sync::Arc<crate::recording::Recorder>>,
}

/// What a study run did.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// Runs made now.
    pub ran: usize,
    /// Runs found done in the output directory.
    pub resumed: usize,
    /// The summary written.
    pub summary: Summary,
    /// Every record of this directory, in plan-list then method order.
    pub records: Vec<RunRecord>,
}

/// Run (or resume) a study in `opts.out`: `manifest.json`, `runs.jsonl` (one line per
/// (plan, method), appended and flushed as runs finish), `summary.json` and `table.md`.
/// A directory holding results of another configuration, plan list or shard is refused.
pub fn run_study(cfg: &ExploreConfig, plans: &[PlanRef], opts: &RunOptions) -> Result<RunReport> {
    let manifest = Manifest {
        config: cfg.clone(),
        plans: plans.iter().map(|p| p.id.clone()).collect(),
        shard: opts.shard,
    };
    let study = Study::<RunRecord>::open(&opts.out, "manifest.json")?;
    let marker = study.check_marker(&manifest, |old, now| {
        let what = if old == now {
            return None;
        } else if old.config != now.config {
            "another configuration (or --seed/--count/--maps)"
        } else if old.plans != now.plans {
            "another plan list"
        } else {
            "another --shard"
        };
        // A manifest without a single record is what a run that failed before its first
        // result (a bad plan, a failed start) leaves: it holds no results, so the corrected
        // rerun replaces it.
        Some(format!(
            "{}: the directory holds results of {what}: use another --out or remove it",
            opts.out.display()
        ))
    })?;
    let done = study.read_done(
        |r| (r.plan.clone(), r.method.clone()),
        |r| format!("plan {} / method {}", r.plan, r.method),
    )?;
    // A configured start must suit every plan: check it before anything is written.
    if cfg.start.is_some() {
        let mut checked = BTreeSet::new();
        for p in plans {
            if checked.insert(repeated_plan(cfg, &p.id)) {
                shared_start(cfg, &load_plan(cfg, p)?)?;
            }
        }
    }
    // Everything checked: now write.
    study.begin((marker != Marker::Same).then_some(&manifest), &done)?;
    let mine: Vec<PlanRef> = match opts.shard {
        Some(s) => s.select(plans),
        None => plans.to_vec(),
    };
    // Jobs grouped by plan (one load and one start per plan), methods inside in parallel.
    let todo: Vec<(PlanRef, Vec<usize>)> = mine
        .iter()
        .map(|p| {
            (
                p.clone(),
                (0..cfg.methods.len())
                    .filter(|&m| {
                        !done
                            .keys
                            .contains(&(p.id.clone(), cfg.methods[m].name.clone()))
                    })
                    .collect::<Vec<_>>(),
            )
        })
        .filter(|(_, ms)| !ms.is_empty())
        .collect();
    let total: usize = todo.iter().map(|(_, m)| m.len()).sum();
    study.run(
        &todo,
        opts.threads,
        total,
        ("explore", opts.quiet),
        |(p, ms), sink| {
            let plan = load_plan(cfg, p)?;
            let start = shared_start(cfg, &plan)?;
            ms.par_iter().try_for_each(|&mi| -> Result<()> {
                let m = &cfg.methods[mi];
                let label = crate::recording::RunLabel {
                    name: format!("{}/{}", plan.id, m.name),
                    robot_radius: m.settings.robot.radius,
                    start,
                    goal: None,
                };
                let rec = run_one_observed(cfg, &plan, m, start, |r| {
                    if let Some(recorder) = &opts.recorder {
                        recorder.step(&label, r);
                    }
                })?;
                sink.write(&rec)?;
                sink.progress(format!(
                    "{} {} {:.0} %",
                    rec.plan,
                    rec.method,
                    100.0 * rec.final_explored()
                ));
                Ok(())
            })
        },
    )?;
    let all = study.records()?;
    let records = ordered(
        cfg,
        &mine.iter().map(|p| p.id.clone()).collect::<Vec<_>>(),
        &all,
    );
    let summary = summarise(cfg, &manifest.plans, &records);
    write_outputs(cfg, &opts.out, &summary, &records)?;
    Ok(RunReport {
        ran: total,
        resumed: done.keys.len(),
        summary,
        records,
    })
}

/// The records of `plans` x methods, in that order (missing ones skipped).
pub fn ordered(cfg: &ExploreConfig, plans: &[String], all: &[RunRecord]) -> Vec<RunRecord> {
    let by_key: BTreeMap<(&str, &str), &RunRecord> = all
        .iter()
        .map(|r| ((r.plan.as_str(), r.method.as_str()), r))
        .collect();
    plans
        .iter()
        .flat_map(|p| {
            cfg.methods.iter().filter_map(|m| {
                by_key
                    .get(&(p.as_str(), m.name.as_str()))
                    .map(|r| (*r).clone())
            })
        })
        .collect()
}

/// Write `summary.json`, `table.md` and the Figure 5 plot (`figure5.svg`, `figure5.png`).
pub fn write_outputs(
    cfg: &ExploreConfig,
    out: &Path,
    summary: &Summary,
    records: &[RunRecord],
) -> Result<()> {
    write_json_atomic(&out.join("summary.json"), summary)?;
    write_atomic(&out.join("table.md"), table_md(cfg, summary).as_bytes())?;
    let chart = figure5(cfg, records);
    write_atomic(&out.join("figure5.svg"), chart.to_svg().as_bytes())?;
    write_atomic(&out.join("figure5.png"), &chart.to_png()?)?;
    Ok(())
}

/// Combine shard directories into `out`: the manifests must agree on the configuration and the
/// plan list, the shards must be slices `K/N` of one split (the same `N`, each `K` once; an
/// unsharded directory merges alone), and no (plan, method) may appear in two of them. `out`
/// may be new, empty or an earlier merge of the same study; a directory holding other results
/// is refused. Everything is checked before anything is written. Writes `manifest.json` (no
/// shard), the combined `runs.jsonl`, `summary.json`, `table.md` and the Figure 5 plot.
/// Returns the summary and the number of (plan, method) runs still missing.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(Summary, usize)> {
    if dirs.is_empty() {
        bail!("merge: name at least one shard directory");
    }
    let mut first: Option<(PathBuf, Manifest)> = None;
    let mut owner: BTreeMap<(String, String), PathBuf> = BTreeMap::new();
    let mut shards: BTreeMap<usize, PathBuf> = BTreeMap::new();
    let mut all = Vec::new();
    for d in dirs {
        let mpath = d.join("manifest.json");
        if !mpath.exists() {
            bail!(
                "{}: no manifest.json: not an explore output directory",
                d.display()
            );
        }
        let m: Manifest = read_json(&mpath)?;
        if let Some((fd, fm)) = &first {
            if fm.config != m.config {
                bail!(
                    "{} and {}: the shards were made with different configurations",
                    fd.display(),
                    d.display()
                );
            }
            if fm.plans != m.plans {
                bail!(
                    "{} and {}: the shards were made from different plan lists",
                    fd.display(),
                    d.display()
                );
            }
            match (fm.shard, m.shard) {
                (Some(a), Some(b)) if a.n != b.n => bail!(
                    "{} (--shard {a}) and {} (--shard {b}): the shards split the plan list different ways; merge shards of one split K/{}",
                    fd.display(),
                    d.display(),
                    a.n
                ),
                (Some(_), Some(_)) => {}
                _ => bail!(
                    "{} and {}: an unsharded directory holds every plan already: it cannot be merged with others",
                    fd.display(),
                    d.display()
                ),
            }
        } else {
            first = Some((d.clone(), m.clone()));
        }
        if let Some(sh) = m.shard
            && let Some(prev) = shards.insert(sh.k, d.clone())
        {
            bail!(
                "{} and {}: both are shard {sh}: overlapping shards cannot be merged (each shard once)",
                prev.display(),
                d.display()
            );
        }
        let recs: Vec<RunRecord> = read_jsonl(&d.join("runs.jsonl"))?;
        for r in recs {
            if let Some(sh) = m.shard
                && !m
                    .plans
                    .iter()
                    .position(|p| *p == r.plan)
                    .is_some_and(|i| sh.contains(i))
            {
                bail!(
                    "{}: plan {} is not in shard {sh} of the plan list: the directory is damaged",
                    d.display(),
                    r.plan
                );
            }
            if let Some(prev) = owner.insert((r.plan.clone(), r.method.clone()), d.clone()) {
                bail!(
                    "plan {} / method {} is in {} and in {}: overlapping shards cannot be merged",
                    r.plan,
                    r.method,
                    prev.display(),
                    d.display()
                );
            }
            all.push(r);
        }
    }
    let (_, m) = first.expect("at least one dir");
    let cfg = m.config.clone();
    let merged = Manifest {
        shard: None,
        ..m.clone()
    };
    if out.exists() && !out.is_dir() {
        bail!("--out {}: exists and is not a directory", out.display());
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let _lock = lock_dir(out)?;
    check_foreign_results(out, "manifest.json")?;
    let mpath = out.join("manifest.json");
    if mpath.exists() {
        let old: Manifest = read_json(&mpath)?;
        let merged: Manifest = serde_json::from_str(&serde_json::to_string(&merged)?)?;
        if old != merged {
            bail!(
                "{}: holds results of another study (its manifest.json differs from the shards'): use another --out or remove it",
                out.display()
            );
        }
        // Records already there (an unsharded run of the same study, an earlier merge of more
        // shards) are never dropped: the merge would replace runs.jsonl with the shards' records.
        let rpath = out.join("runs.jsonl");
        if rpath.exists() {
            let have: Vec<RunRecord> = read_jsonl(&rpath)?;
            let lost = have
                .iter()
                .filter(|r| !owner.contains_key(&(r.plan.clone(), r.method.clone())))
                .count();
            if lost > 0 {
                bail!(
                    "{}: holds {lost} of its {} records in runs.jsonl that the shards given do not have: merging there would drop them; choose another --out (an empty or new directory)",
                    out.display(),
                    have.len()
                );
            }
        }
    }
    let records = ordered(&cfg, &m.plans, &all);
    let missing = m.plans.len() * cfg.methods.len() - records.len();
    write_json_atomic(&mpath, &merged)?;
    let mut text = String::new();
    for r in &records {
        text.push_str(&serde_json::to_string(r)?);
        text.push('\n');
    }
    write_atomic(&out.join("runs.jsonl"), text.as_bytes())?;
    let summary = summarise(&cfg, &m.plans, &records);
    write_outputs(&cfg, out, &summary, &records)?;
    Ok((summary, missing))
}
