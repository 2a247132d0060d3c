//! Running (or resuming) the goal-seeking study in an output directory ([`crate::study`]):
//! `config.json`, `runs.jsonl`, `summary.json`, `table.md` and one picture per scenario.

use super::{RunRecord, Summary, median_opt, summarise, table_md};
use crate::config::{GoalSearchConfig, Scenario};
use crate::freespace::run_freespace;
use crate::output::{write_atomic, write_json_atomic};
use crate::recording::{Recorder, RunLabel};
use crate::study::Study;
use anyhow::{Context, Result, bail};
use appraise_gridworld::render::{Scene, render_png};
use appraise_gridworld::{OccupancyGrid, World};
use appraise_idiom::{derive_seed, name_stream};
use appraise_nav::run_episode;
use std::path::Path;
use std::sync::Mutex;

/// Episode seed of run `run` of `scenario`.
pub fn run_seed(cfg: &GoalSearchConfig, scenario: &str, run: usize) -> u64 {
    derive_seed(derive_seed(cfg.seed, name_stream(scenario)), run as u64)
}

/// An error when the logged run `r` (in `runs_path`) was made with another seed than `cfg` gives
/// it; `remedy` tells the user what to do.
pub fn check_logged_seed(
    cfg: &GoalSearchConfig,
    r: &RunRecord,
    runs_path: &Path,
    remedy: &str,
) -> Result<()> {
    let expected = run_seed(cfg, &r.scenario, r.run);
    if r.seed != expected {
        bail!(
            "{}: run {} of {} was made with seed {} but this config gives {expected}: {remedy}",
            runs_path.display(),
            r.run,
            r.scenario,
            r.seed
        );
    }
    Ok(())
}

/// Options of one study run.
pub struct RunOptions<'a> {
    /// Output directory.
    pub out: &'a Path,
    /// Worker threads (0: all cores).
    pub threads: usize,
    /// No progress bar.
    pub quiet: bool,
    /// Record every decision of the runs made (not of those resumed).
    pub recorder: Option<Recorder>,
}

/// What a study run wrote.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The summary (`summary.json`).
    pub summary: Summary,
    /// `table.md`.
    pub table: String,
}

/// Run (or resume) the runs `0..cfg.runs` of the scenarios `grids` (each with its map, checked)
/// in `opts.out`. Resuming is only sound with the same configuration: a directory holding runs
/// of another one is refused (the number of runs may grow or shrink: run k's seed does not
/// depend on it). `source` names the configuration in errors.
pub fn run_study(
    cfg: &GoalSearchConfig,
    source: &str,
    grids: &[(Scenario, OccupancyGrid)],
    opts: RunOptions<'_>,
) -> Result<RunReport> {
    let out = opts.out;
    let study = Study::<RunRecord>::open(out, "config.json")?;
    let stored = study.marker_path();
    // Compared as configurations, not as text: a field added later with its default (an
    // option that is off) reads back from an older config.json as that default. A config.json
    // without a single record (left by a run that failed before its first result) holds no
    // results: the corrected rerun replaces it.
    study.check_marker(cfg, |before, now| {
        let mut before = before.clone();
        before.runs = now.runs;
        (before != *now).then(|| {
            format!(
                "{}: this output directory holds runs of a different configuration; use another --out or remove it",
                stored.display()
            )
        })
    })?;
    let done = study.read_done(
        |r| (r.scenario.clone(), r.run),
        |r| format!("run {} of {}", r.run, r.scenario),
    )?;
    for r in &done.contents.records {
        check_logged_seed(cfg, r, study.runs_path(), "use another --out")?;
    }
    // Everything checked: now write (config.json too: `runs` may have changed).
    study.begin(Some(cfg), &done)?;

    let jobs: Vec<(usize, usize)> = (0..grids.len())
        .flat_map(|i| (0..cfg.runs).map(move |k| (i, k)))
        .filter(|(i, k)| !done.keys.contains(&(grids[*i].0.name.clone(), *k)))
        .collect();
    let tally = Mutex::new((0usize, 0usize));
    study.run(
        &jobs,
        opts.threads,
        jobs.len(),
        ("runs", opts.quiet),
        |&(i, k), sink| {
            let (s, grid) = &grids[i];
            let rec = run_one(cfg, source, s, grid, k, opts.recorder.as_ref())?;
            sink.write(&rec)?;
            let mut t = tally.lock().expect("tally");
            t.0 += 1;
            t.1 += usize::from(rec.reached);
            sink.progress(format!("reached {}/{}", t.1, t.0));
            Ok(())
        },
    )?;
    if let Some(r) = opts.recorder {
        r.finish()?;
    }

    let all = study.records()?;
    let scenarios: Vec<Scenario> = grids.iter().map(|(s, _)| s.clone()).collect();
    let summary = summarise(cfg, &scenarios, &all);
    write_json_atomic(&out.join("summary.json"), &summary)?;
    let table = table_md(cfg, &summary);
    write_atomic(&out.join("table.md"), table.as_bytes())?;
    for (s, grid) in grids {
        let runs: Vec<&RunRecord> = all.iter().filter(|r| r.scenario == s.name).collect();
        draw_trajectories(grid, s, &runs, &out.join(format!("{}.png", s.name)))?;
    }
    Ok(RunReport { summary, table })
}

/// Run `k` of scenario `s` on its map `grid`: the configured planner, or else the controller.
fn run_one(
    cfg: &GoalSearchConfig,
    source: &str,
    s: &Scenario,
    grid: &OccupancyGrid,
    k: usize,
    recorder: Option<&Recorder>,
) -> Result<RunRecord> {
    let settings = cfg.scenario_settings(s);
    let seed = run_seed(cfg, &s.name, k);
    let mut world = World::new(
        grid.clone(),
        settings.world_config(),
        s.start,
        Some(s.goal),
        seed,
    )
    .with_context(|| format!("{source}: scenario {} (map `{}`)", s.name, s.map))?;
    if let Some(planner) = &cfg.planner {
        let out = run_freespace(&mut world, &settings, planner);
        return Ok(RunRecord {
            scenario: s.name.clone(),
            run: k,
            seed,
            reached: out.reached_goal,
            steps: out.steps,
            distance: out.travelled,
            collisions: out.collisions,
            wall_time_s: out.wall_time_s,
            decision_ms_median: median_opt(&out.decision_ms),
            start: world.start(),
            trajectory: world.trajectory().to_vec(),
            mechanisms: out.mechanisms,
        });
    }
    let mut controller = settings.controller.build::<2, 2>()?;
    // Each run's decisions run on this worker; nested parallelism stays in the pool.
    let label = RunLabel {
        name: format!("{}/run{k:03}", s.name),
        robot_radius: settings.robot.radius,
        start: s.start,
        goal: Some((s.goal, settings.goal_radius)),
    };
    let outcome = run_episode(&mut world, &settings, controller.as_mut(), seed, |r| {
        if let Some(rec) = recorder {
            rec.step(&label, r);
        }
    });
    let ms: Vec<f64> = outcome.trajectory.iter().map(|t| t.decision_ms).collect();
    Ok(RunRecord {
        scenario: s.name.clone(),
        run: k,
        seed,
        reached: outcome.reached_goal,
        steps: outcome.steps,
        distance: outcome.travelled,
        collisions: outcome.collisions,
        wall_time_s: outcome.wall_time_s,
        decision_ms_median: median_opt(&ms),
        start: outcome.start,
        trajectory: world.trajectory().to_vec(),
        mechanisms: outcome
            .trajectory
            .iter()
            .map(|t| t.mechanism.clone())
            .collect(),
    })
}

/// One picture of a scenario: the map, start, goal and every run's trajectory.
fn draw_trajectories(
    grid: &OccupancyGrid,
    s: &Scenario,
    runs: &[&RunRecord],
    path: &Path,
) -> Result<()> {
    let reached = runs.iter().filter(|r| r.reached).count();
    let scene = Scene::new()
        .truth(grid)
        .trajectories(runs.iter().map(|r| r.trajectory.as_slice()))
        .color_by_length(true)
        .start(s.start)
        .goal(s.goal, 0.5)
        .title(format!(
            "{}: {} runs, {} reached the goal (colour: travelled length)",
            s.name,
            runs.len(),
            reached
        ));
    render_png(&scene, path).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
