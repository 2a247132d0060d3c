//! `timing`: where the time of one decision goes (paper Figure 7), on the goal-seeking (C_shape)
//! and exploration settings, plus decisions per second on one and on all threads.

use anyhow::{Context, Result, anyhow, bail};
use appraise_affect::Controller;
use appraise_affect::record::DecisionRecord;
use appraise_experiments::config::{load_goal_search, parse_json, read_config};
use appraise_experiments::explore::{load_explore, load_plan, plan_list, shared_start};
use appraise_experiments::output::{write_atomic, write_json_atomic};
use appraise_experiments::plot::{Bar, BarChart, PALETTE};
use appraise_experiments::stats::quantile;
use appraise_gridworld::{OccupancyGrid, World};
use appraise_idiom::{DecisionRng, PerceptionModel, Scalar, derive_seed};
use appraise_nav::{NavSettings, decide_with_perception};
use clap::Parser;
use nalgebra::SVector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

#[path = "timing/measure.rs"]
mod measure;
#[path = "timing/report.rs"]
mod report;
use measure::*;
use report::*;

/// The largest number of decisions per setting (`decisions`, `--decisions`).
const MAX_DECISIONS: usize = 100_000;

const EMBEDDED: &str = include_str!("../../../../configs/timing/paper.json");

#[derive(Parser, Debug)]
#[command(
    name = "timing",
    about = "Time split of one decision (paper Figure 7) and decisions per second."
)]
struct Cli {
    /// Timing configuration (JSON). Default: the embedded configs/timing/paper.json.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Decisions per setting (overrides the config; at most 100000).
    #[arg(long, allow_hyphen_values = true, value_parser = appraise_experiments::config::parse_count)]
    decisions: Option<usize>,
    /// Output directory (default: results/timing/NAME, NAME being the config name).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Threads of the "all threads" measurement (default: all cores).
    #[arg(long, allow_hyphen_values = true, value_parser = appraise_experiments::config::parse_count)]
    threads: Option<usize>,
    /// Goal-search config to time (default: the embedded paper config). Given twice, the two
    /// are timed side by side (their 1-thread decisions interleaved) and the table adds the
    /// per-phase ratio second / first.
    #[arg(long = "goal-search", value_name = "FILE")]
    goal_search: Vec<PathBuf>,
    /// Explore config to time, optionally with the method (`FILE:METHOD`, default the timing
    /// config's `exploration_method`), on its first plan. Given twice, as `--goal-search`.
    #[arg(long = "explore", value_name = "FILE[:METHOD]")]
    explore: Vec<String>,
}

/// `configs/timing/*.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TimingConfig {
    name: String,
    #[serde(default)]
    about: String,
    /// Decisions per setting.
    decisions: usize,
    seed: u64,
    /// Goal-seeking scenario of the embedded goal-search config.
    goal_seeking_scenario: String,
    /// Exploration method of the embedded explore config, run on its first plan.
    exploration_method: String,
}

/// `--explore FILE[:METHOD]`: an existing file as it is (a path with a colon), else split at
/// the last `:`; `FILE:` (an empty method) is an error.
fn explore_arg(a: &str, default_method: &str) -> Result<(PathBuf, String)> {
    if Path::new(a).is_file() {
        return Ok((PathBuf::from(a), default_method.to_string()));
    }
    match a.rsplit_once(':') {
        Some((_, "")) => bail!(
            "--explore {a}: no method after the `:` (give FILE:METHOD, or FILE alone for the timing config's exploration_method)"
        ),
        Some((f, m)) if Path::new(f).is_file() => Ok((PathBuf::from(f), m.to_string())),
        _ => Ok((PathBuf::from(a), default_method.to_string())),
    }
}

fn main() -> ExitCode {
    appraise_experiments::output::exit_code("timing", run())
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    let (mut cfg, source): (TimingConfig, String) = match &cli.config {
        Some(p) => (read_config(p)?, p.display().to_string()),
        None => {
            let n = "<embedded configs/timing/paper.json>".to_string();
            (parse_json(EMBEDDED, &n)?, n)
        }
    };
    if let Some(n) = cli.decisions {
        cfg.decisions = n;
    }
    appraise_experiments::config::validate_name(&cfg.name, &source)?;
    if cfg.decisions == 0 || cfg.decisions > MAX_DECISIONS {
        bail!(
            "{source}: field `decisions` (or --decisions): must be in 1..={MAX_DECISIONS}, got {}",
            cfg.decisions
        );
    }
    let threads = match cli.threads {
        Some(0) => bail!("--threads: must be at least 1"),
        Some(t) => t,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    let out = cli
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results/timing").join(&cfg.name));

    if cli.goal_search.len() > 2 || cli.explore.len() > 2 {
        bail!("--goal-search and --explore: at most two configs each (one, or two to compare)");
    }
    let mut settings = Vec::new();
    let goal_paths: Vec<Option<&Path>> = if cli.goal_search.is_empty() {
        vec![None]
    } else {
        cli.goal_search.iter().map(|p| Some(p.as_path())).collect()
    };
    for path in &goal_paths {
        let (gs, origin) = load_goal_search(*path)?;
        let si = gs.scenarios.iter().position(|s| s.name == cfg.goal_seeking_scenario).ok_or_else(|| {
            anyhow!("{source}: field `goal_seeking_scenario`: no scenario `{}` in the goal-search config {}", cfg.goal_seeking_scenario, origin.display())
        })?;
        let sc = &gs.scenarios[si];
        let name = if path.is_some() {
            format!("goal seeking ({}, {})", sc.name, gs.name)
        } else {
            format!("goal seeking ({})", sc.name)
        };
        let grid = origin
            .load_map(&sc.map, gs.meter2pixel)
            .with_context(|| format!("scenario {}", sc.name))?;
        // The checks goal-search makes: the start collision-free, the goal reachable.
        appraise_experiments::config::check_scenario_on_map(&gs, si, &grid, &origin.display())?;
        settings.push(Setting {
            name,
            grid,
            start: sc.start,
            goal: Some(sc.goal),
            settings: gs.scenario_settings(sc),
        });
    }
    let explore_args: Vec<Option<(PathBuf, String)>> = if cli.explore.is_empty() {
        vec![None]
    } else {
        cli.explore
            .iter()
            .map(|a| explore_arg(a, &cfg.exploration_method).map(Some))
            .collect::<Result<Vec<_>>>()?
    };
    for arg in &explore_args {
        let (path, method) = match arg {
            Some((p, m)) => (Some(p.as_path()), m.clone()),
            None => (None, cfg.exploration_method.clone()),
        };
        let (ex, base, _) = load_explore(path)?;
        let m = ex.methods.iter().find(|m| m.name == method).ok_or_else(|| {
            let known: Vec<&str> = ex.methods.iter().map(|m| m.name.as_str()).collect();
            match path {
                Some(p) => anyhow!(
                    "--explore {}: no method `{method}` (methods: {})",
                    p.display(),
                    known.join(", ")
                ),
                None => anyhow!(
                    "{source}: field `exploration_method`: no method `{method}` in the explore config"
                ),
            }
        })?;
        let plans = plan_list(&ex, &base)?;
        let plan = load_plan(&ex, &plans[0])?;
        let name = if path.is_some() {
            format!("exploration ({}, {}, {})", m.name, plan.id, ex.name)
        } else {
            format!("exploration ({}, {})", m.name, plan.id)
        };
        settings.push(Setting {
            name,
            start: shared_start(&ex, &plan)?,
            grid: plan.grid,
            goal: None,
            settings: m.settings.clone(),
        });
    }
    // The output directory is this process's, and holds no other program's results, before
    // anything is measured.
    if out.exists() && !out.is_dir() {
        bail!("--out {}: exists and is not a directory", out.display());
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let _lock = appraise_experiments::output::lock_dir(&out)?;
    appraise_experiments::output::check_foreign_results(&out, "timing.json")?;
    if out.join("timing.json").exists()
        && ["runs.jsonl", "config.json", "manifest.json", "summary.json"]
            .iter()
            .any(|f| std::fs::symlink_metadata(out.join(f)).is_ok())
    {
        bail!(
            "{}: holds timing.json beside results of goal-search or explore: use another --out",
            out.display()
        );
    }
    // Settings timed side by side: the two goal-seeking ones, the two exploration ones.
    let n_goal = goal_paths.len();
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for range in [0..n_goal, n_goal..settings.len()] {
        if range.len() == 2 {
            groups.push(range.collect());
        } else {
            groups.extend(range.map(|i| vec![i]));
        }
    }

    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let all = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let mut single: Vec<Option<SingleThread>> = settings.iter().map(|_| None).collect();
    for g in &groups {
        let members: Vec<&Setting> = g.iter().map(|&i| &settings[i]).collect();
        let names: Vec<&str> = members.iter().map(|s| s.name.as_str()).collect();
        eprintln!(
            "timing: {} ({} decisions each, 1 thread{})",
            names.join(" | "),
            cfg.decisions,
            if g.len() > 1 { ", interleaved" } else { "" }
        );
        let runs = one.install(|| run_interleaved(&members, cfg.decisions, cfg.seed))?;
        for (&i, r) in g.iter().zip(runs) {
            single[i] = Some(r);
        }
    }
    let mut reports = Vec::new();
    for (s, one_thread) in settings.iter().zip(single) {
        let SingleThread {
            timed: samples,
            plain,
            plain_wall: wall1,
        } = one_thread.expect("every setting is in a group");
        if let Some(i) = (0..samples.len()).find(|&i| {
            samples[i].action != plain[i].action || samples[i].algorithms != plain[i].algorithms
        }) {
            bail!(
                "{}: decision {i} differs between the timed and the plain run (the phase timers must not change a decision)",
                s.name
            );
        }
        eprintln!(
            "timing: {} ({} decisions, {threads} threads)",
            s.name, cfg.decisions
        );
        let wall_all = all.install(|| run_decisions(s, cfg.decisions, cfg.seed))?;
        let per = cfg.decisions.div_ceil(threads);
        let t0 = Instant::now();
        all.install(|| {
            (0..threads)
                .into_par_iter()
                .map(|k| run_decisions(s, per, derive_seed(cfg.seed, 1000 + k as u64)).map(|_| ()))
                .collect::<Result<Vec<()>>>()
        })?;
        let wall_par = t0.elapsed().as_secs_f64();
        let ms = |of: &[Sample], f: &dyn Fn(&Sample) -> f64| {
            of.iter().map(|x| 1e3 * f(x)).collect::<Vec<f64>>()
        };
        let col = |f: &dyn Fn(&Sample) -> f64| ms(&samples, f);
        let phase = |name: &str, v: Vec<f64>| Phase {
            name: name.into(),
            median_ms: quantile(&v, 0.5),
            p10_ms: quantile(&v, 0.1),
            p90_ms: quantile(&v, 0.9),
        };
        let phases = vec![
            phase(
                "deliberate attention proposal",
                col(&|x| x.record_timings.proposal_seconds),
            ),
            phase(
                "evaluation: inference (SVI), summed",
                col(&|x| x.record_timings.inference_seconds),
            ),
            phase(
                "evaluation: appraisal estimation, summed",
                col(&|x| x.record_timings.appraisal_seconds),
            ),
            phase(
                "evaluation: wall time",
                col(&|x| x.record_timings.evaluation_wall_seconds),
            ),
            phase(
                "affective response",
                col(&|x| x.record_timings.response_seconds),
            ),
            phase(
                "application: sample_memory (map along beams)",
                col(&|x| x.sample_memory_s),
            ),
            phase(
                "application: beam likelihood",
                col(&|x| x.beam_likelihood_s),
            ),
            phase(
                "whole decision, with the phase timers",
                col(&|x| x.record_timings.total_seconds),
            ),
            phase(
                "whole decision",
                ms(&plain, &|x| x.record_timings.total_seconds),
            ),
        ];
        let mut by_imp = Vec::new();
        for k in 0..=plain.iter().map(|x| x.impasses).max().unwrap_or(0) {
            let v: Vec<f64> = plain
                .iter()
                .filter(|x| x.impasses == k)
                .map(|x| 1e3 * x.record_timings.total_seconds)
                .collect();
            if !v.is_empty() {
                by_imp.push((k, v.len(), quantile(&v, 0.5)));
            }
        }
        reports.push(SettingReport {
            name: s.name.clone(),
            decisions: cfg.decisions,
            phases,
            total_ms_median_by_impasses: by_imp,
            decisions_per_second_single_thread: cfg.decisions as f64 / wall1,
            decisions_per_second_all_threads: cfg.decisions as f64 / wall_all,
            decisions_per_second_parallel_episodes: (per * threads) as f64 / wall_par,
            threads,
        });
    }
    let comparisons = groups
        .iter()
        .filter(|g| g.len() == 2)
        .map(|g| {
            let (a, b) = (&reports[g[0]], &reports[g[1]]);
            Comparison {
                first: a.name.clone(),
                second: b.name.clone(),
                phases: a
                    .phases
                    .iter()
                    .zip(&b.phases)
                    .map(|(p, q)| {
                        (
                            p.name.clone(),
                            p.median_ms,
                            q.median_ms,
                            ratio(q.median_ms, p.median_ms),
                        )
                    })
                    .collect(),
                decisions_per_second_ratio: ratio(
                    b.decisions_per_second_single_thread,
                    a.decisions_per_second_single_thread,
                ),
            }
        })
        .collect();
    let report = Report {
        config: cfg.name.clone(),
        notes: vec![
            "Phase times of the 1-thread run; median and p10/p90 over the decisions, milliseconds.".into(),
            "Inference and appraisal are summed over the evaluated mechanisms (CPU time); the evaluation wall time is what the decision waited.".into(),
            "Application methods (sample_memory, beam likelihood) are summed CPU time inside the inference and appraisal phases, measured by wrapping the perception model (timer overhead included). The phases come from decisions made with these timers; `whole decision` is the same decisions made again without them (what a run pays), `whole decision, with the phase timers` the timed ones.".into(),
            "total_ms_median_by_impasses: (impasses in the decision, decisions, median total ms).".into(),
            "decisions_per_second_all_threads: one episode, mechanisms evaluated in parallel; parallel_episodes: one episode per thread.".into(),
        ],
        paper: "Python reference: about 1.7 s (no impasse) to 5.3 s (two impasses) per decision; about 22 s median at C_shape on 2 cores serially.".into(),
        settings: reports,
        comparisons,
    };
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    write_json_atomic(&out.join("timing.json"), &report)?;
    let md = table(&report);
    write_atomic(&out.join("table.md"), md.as_bytes())?;
    write_chart(&report, &out)?;
    println!("{md}");
    println!("results in {}", out.display());
    Ok(ExitCode::SUCCESS)
}
