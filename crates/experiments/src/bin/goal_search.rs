//! `goal-search`: the paper's goal-seeking study (Table 4) from a JSON configuration.

use anyhow::{Context, Result, bail};
use appraise_experiments::config::{
    GoalSearchConfig, MAX_RUNS, Origin, Scenario, apply_overrides, check_scenario_on_map,
    load_goal_search, overridden_name, parse_seed,
};
use appraise_experiments::freespace::run_freespace;
use appraise_experiments::goal_search::{RunRecord, median_opt, summarise, table_md};
use appraise_experiments::output::{
    JsonlWriter, check_foreign_results, drop_cut_off_line, lock_dir, read_jsonl, read_jsonl_file,
    write_atomic, write_json_atomic,
};
use appraise_experiments::progress;
use appraise_experiments::recording::{
    Recorder, Replay, RunLabel, algorithm_names, decision_caption, decision_scene,
};
use appraise_gridworld::render::{Scene, render_png};
use appraise_gridworld::{OccupancyGrid, World};
use appraise_idiom::{derive_seed, name_stream};
use appraise_nav::run_episode;
use clap::{Parser, Subcommand};
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Mutex;

#[derive(Parser, Debug)]
#[command(
    name = "goal-search",
    about = "Goal seeking with appraisal-driven responses (paper Table 4)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Experiment configuration (JSON). Default: the embedded configs/goal_seeking/paper.json.
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// Runs per scenario (overrides the config; at most 100000).
    #[arg(long, allow_hyphen_values = true, value_parser = appraise_experiments::config::parse_count)]
    runs: Option<usize>,
    /// Base seed, 0 ..= 2^64-1 (overrides the config; `render` needs the seed the run was made
    /// with).
    #[arg(long, global = true, allow_hyphen_values = true, value_parser = parse_seed)]
    seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long, allow_hyphen_values = true, value_parser = appraise_experiments::config::parse_count)]
    threads: Option<usize>,
    /// Output directory (default: results/goal-search/NAME, NAME being the config name).
    #[arg(long, global = true)]
    out: Option<PathBuf>,
    /// Only this scenario (repeatable).
    #[arg(long, global = true)]
    scenario: Vec<String>,
    /// Override one configuration field, e.g. `--set settings.svi.epochs=200` (repeatable; the
    /// value is JSON or a bare string). The default output directory becomes
    /// `results/goal-search/NAME+OVERRIDES`.
    #[arg(long = "set", value_name = "PATH=VALUE", global = true)]
    set: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Record every decision of the runs made to this Rerun file (`.rrd`; open it with `rerun
    /// FILE`): maps, robot, every mechanism's posterior samples and appraisals, algorithms,
    /// impasses. Needs a build with `--features rerun`.
    #[arg(long, global = true, value_name = "FILE")]
    rerun: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Replay one run step by step and draw it to PNG frames.
    Render {
        /// The run index.
        #[arg(long)]
        run: usize,
        /// Frames directory (default: OUT/frames/SCENARIO-RUN).
        #[arg(long)]
        frames: Option<PathBuf>,
        /// Also write the run as one animated PNG (one frame a decision) to this file.
        #[arg(long, value_name = "FILE.png")]
        animation: Option<PathBuf>,
        /// Only the animation: no PNG frame per step (needs --animation).
        #[arg(long, requires = "animation")]
        no_frames: bool,
        /// Milliseconds a frame of the animation, 10 ..= 10000.
        #[arg(long, default_value_t = 120, value_parser = clap::value_parser!(u16).range(10..=10000))]
        frame_ms: u16,
        /// Pixels per metre of the pictures (default: the pictures' own scale).
        #[arg(long, value_parser = appraise_experiments::recording::parse_ppm)]
        ppm: Option<f64>,
    },
}

fn main() -> ExitCode {
    appraise_experiments::output::exit_code("goal-search", run())
}

fn run_seed(cfg: &GoalSearchConfig, scenario: &str, run: usize) -> u64 {
    derive_seed(derive_seed(cfg.seed, name_stream(scenario)), run as u64)
}

/// An error when the logged run `r` (in `runs_path`) was made with another seed than `cfg` gives
/// it; `remedy` tells the user what to do.
fn check_logged_seed(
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

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    let (mut cfg, origin) = load_goal_search(cli.config.as_deref())?;
    let source = origin.display();
    if !cli.set.is_empty() {
        cfg = apply_overrides(&cfg, &cli.set, &source)?;
        cfg.validate(&source)?;
        cfg.name = overridden_name(&cfg.name, &cli.set);
    }
    if let Some(r) = cli.runs {
        if r == 0 || r > MAX_RUNS {
            bail!("--runs: must be in 1..={MAX_RUNS}, got {r}");
        }
        cfg.runs = r;
    }
    if let Some(s) = cli.seed {
        cfg.seed = s;
    }
    for s in &cli.scenario {
        if !cfg.scenarios.iter().any(|c| &c.name == s) {
            bail!(
                "--scenario {s}: no such scenario in {} (have: {})",
                source,
                cfg.scenarios
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    let selected: Vec<usize> = (0..cfg.scenarios.len())
        .filter(|&i| cli.scenario.is_empty() || cli.scenario.contains(&cfg.scenarios[i].name))
        .collect();
    let scenarios: Vec<Scenario> = selected.iter().map(|&i| cfg.scenarios[i].clone()).collect();
    let out = cli
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("results/goal-search").join(&cfg.name));
    if let Some(t) = cli.threads
        && t == 0
    {
        bail!("--threads: must be at least 1");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(cli.threads.unwrap_or(0))
        .build()?;

    // Load the maps once and check every start and goal on them, before anything is written.
    let mut grids: Vec<(Scenario, OccupancyGrid)> = Vec::new();
    for &i in &selected {
        let s = &cfg.scenarios[i];
        let grid = origin
            .load_map(&s.map, cfg.meter2pixel)
            .with_context(|| format!("scenario {}", s.name))?;
        check_scenario_on_map(&cfg, i, &grid, &source)?;
        grids.push((s.clone(), grid));
    }

    let recorder = Recorder::create(cli.rerun.as_deref(), "--rerun", "appraise goal-search")?;
    if let Some(Command::Render {
        run,
        frames,
        animation,
        no_frames,
        frame_ms,
        ppm,
    }) = &cli.command
    {
        if scenarios.len() != 1 {
            bail!("render: name exactly one --scenario");
        }
        if cfg.planner.is_some() {
            bail!(
                "render: {source} drives with a planner (field `planner`), which has no decisions to draw"
            );
        }
        let pictures = RenderOptions {
            frames: (!no_frames).then(|| frames.clone()),
            animation: animation.clone(),
            frame_ms: *frame_ms,
            ppm: *ppm,
        };
        let code = render_run(
            &cfg,
            &origin,
            &scenarios[0],
            *run,
            &pictures,
            recorder.as_ref(),
            &out,
        )?;
        if let Some(r) = recorder {
            r.finish()?;
        }
        return Ok(code);
    }

    if out.exists() && !out.is_dir() {
        bail!("--out {}: exists and is not a directory", out.display());
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    // One process per output directory: a second one would run every run again.
    let _lock = lock_dir(&out)?;
    check_foreign_results(&out, "config.json")?;
    // Resuming is only sound with the same configuration: refuse to mix runs of another one
    // (the number of runs may grow or shrink: run k's seed does not depend on it).
    let stored = out.join("config.json");
    if stored.exists() {
        // Compared as configurations, not as text: a field added later with its default (an
        // option that is off) reads back from an older config.json as that default. The
        // current one goes through JSON text too (floats as written).
        let mut before: appraise_experiments::config::GoalSearchConfig =
            appraise_experiments::config::read_json(&stored)?;
        let now: appraise_experiments::config::GoalSearchConfig =
            serde_json::from_str(&serde_json::to_string(&cfg)?)?;
        before.runs = now.runs;
        // A config.json without a single record (left by a run that failed before its first
        // result) holds no results: the corrected rerun replaces it.
        let no_runs = read_jsonl_file::<RunRecord>(&out.join("runs.jsonl"))
            .map(|c| c.records.is_empty())
            .unwrap_or(false)
            && !out.join("summary.json").exists();
        if before != now && !no_runs {
            bail!(
                "{}: this output directory holds runs of a different configuration; use another --out or remove it",
                stored.display()
            );
        }
    }
    let runs_path = out.join("runs.jsonl");
    let contents = read_jsonl_file::<RunRecord>(&runs_path)?;
    let done = &contents.records;
    for r in done {
        check_logged_seed(&cfg, r, &runs_path, "use another --out")?;
    }
    let mut done_keys: BTreeSet<(String, usize)> = BTreeSet::new();
    for r in done {
        if !done_keys.insert((r.scenario.clone(), r.run)) {
            bail!(
                "{}: run {} of {} appears twice: the file is damaged; use another --out",
                runs_path.display(),
                r.run,
                r.scenario
            );
        }
    }
    // Everything checked: now write.
    write_json_atomic(&stored, &cfg)?;
    drop_cut_off_line(&runs_path, &contents)?;

    let jobs: Vec<(usize, usize)> = (0..grids.len())
        .flat_map(|i| (0..cfg.runs).map(move |k| (i, k)))
        .filter(|(i, k)| !done_keys.contains(&(grids[*i].0.name.clone(), *k)))
        .collect();
    let pb = progress::bar(jobs.len() as u64, cli.quiet, "runs");
    let writer = Mutex::new(JsonlWriter::append(&runs_path)?);
    let tally = Mutex::new((0usize, 0usize));
    let results: Vec<Result<()>> = pool.install(|| {
        jobs.par_iter()
            .map(|&(i, k)| -> Result<()> {
                let (s, grid) = &grids[i];
                let settings = cfg.scenario_settings(s);
                let seed = run_seed(&cfg, &s.name, k);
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
                    let rec = RunRecord {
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
                    };
                    writer.lock().expect("writer").write(&rec)?;
                    let mut t = tally.lock().expect("tally");
                    t.0 += 1;
                    t.1 += usize::from(rec.reached);
                    pb.set_message(format!("reached {}/{}", t.1, t.0));
                    pb.inc(1);
                    return Ok(());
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
                    if let Some(rec) = &recorder {
                        rec.step(&label, r);
                    }
                });
                let ms: Vec<f64> = outcome.trajectory.iter().map(|t| t.decision_ms).collect();
                let rec = RunRecord {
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
                };
                writer.lock().expect("writer").write(&rec)?;
                let mut t = tally.lock().expect("tally");
                t.0 += 1;
                t.1 += usize::from(rec.reached);
                pb.set_message(format!("reached {}/{}", t.1, t.0));
                pb.inc(1);
                Ok(())
            })
            .collect()
    });
    pb.finish_and_clear();
    for r in results {
        r?;
    }
    if let Some(r) = recorder {
        r.finish()?;
    }

    let all: Vec<RunRecord> = read_jsonl(&runs_path)?;
    let summary = summarise(&cfg, &scenarios, &all);
    write_json_atomic(&out.join("summary.json"), &summary)?;
    let table = table_md(&cfg, &summary);
    write_atomic(&out.join("table.md"), table.as_bytes())?;
    for (s, grid) in &grids {
        let runs: Vec<&RunRecord> = all.iter().filter(|r| r.scenario == s.name).collect();
        draw_trajectories(grid, s, &runs, &out.join(format!("{}.png", s.name)))?;
    }
    println!("{table}");
    println!("results in {}", out.display());
    Ok(ExitCode::SUCCESS)
}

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

/// What `render` draws: PNG frames (into `frames`, or the default directory when
/// `Some(None)`), an animated PNG, both.
struct RenderOptions {
    frames: Option<Option<PathBuf>>,
    animation: Option<PathBuf>,
    frame_ms: u16,
    ppm: Option<f64>,
}

/// Replay run `run` of scenario `s` (same seed, so the same run) and draw every step: belief map,
/// the chosen mechanism's planned-trajectory samples, the trajectory so far and the mechanism,
/// as PNG frames and/or one animated PNG; with a recorder, record it too.
fn render_run(
    cfg: &GoalSearchConfig,
    origin: &Origin,
    s: &Scenario,
    run: usize,
    pictures: &RenderOptions,
    recorder: Option<&Recorder>,
    out: &Path,
) -> Result<ExitCode> {
    if run >= cfg.runs {
        bail!("render --run {run}: the config has runs 0..{}", cfg.runs);
    }
    let dir = pictures.frames.as_ref().map(|f| {
        f.clone()
            .unwrap_or_else(|| out.join("frames").join(format!("{}-{run:03}", s.name)))
    });
    // Everything is checked before the frames directory is made: --out holds no other
    // program's results, and its logged run (if any) is the one replayed.
    if out.is_dir() {
        check_foreign_results(out, "config.json")?;
    }
    let grid = origin.load_map(&s.map, cfg.meter2pixel)?;
    let settings = cfg.scenario_settings(s);
    let seed = run_seed(cfg, &s.name, run);
    // A logged run made with another seed (another --seed or config) would not be the one
    // replayed: say so instead of drawing a different run.
    let runs_path = out.join("runs.jsonl");
    if runs_path.exists() {
        let done: Vec<RunRecord> = read_jsonl(&runs_path)?;
        if let Some(r) = done.iter().find(|r| r.scenario == s.name && r.run == run) {
            check_logged_seed(
                cfg,
                r,
                &runs_path,
                "pass the --seed (or --config, --set) it was run with",
            )?;
        }
    }
    let new_world = || {
        World::new(
            grid.clone(),
            settings.world_config(),
            s.start,
            Some(s.goal),
            seed,
        )
    };
    // An animated PNG announces its number of frames: a first replay counts the decisions.
    let mut replay = match &pictures.animation {
        Some(path) => {
            let mut world = new_world()?;
            let mut controller = settings.controller.build::<2, 2>()?;
            let n = run_episode(&mut world, &settings, controller.as_mut(), seed, |_| {}).steps;
            Some(Replay::new(path, n, pictures.frame_ms, pictures.ppm)?)
        }
        None => None,
    };
    let label = RunLabel {
        name: format!("{}/run{run:03}", s.name),
        robot_radius: settings.robot.radius,
        start: s.start,
        goal: Some((s.goal, settings.goal_radius)),
    };
    let mut world = new_world()?;
    let mut controller = settings.controller.build::<2, 2>()?;
    if let Some(dir) = &dir {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let mut failure: Option<anyhow::Error> = None;
    let mut log = String::from("step,x,y,algorithms,mechanism,collided,decision_ms\n");
    let mut decisions = String::new();
    let outcome = run_episode(&mut world, &settings, controller.as_mut(), seed, |r| {
        if let Some(rec) = recorder {
            rec.step(&label, r);
        }
        if let Some(replay) = replay.as_mut() {
            replay.step(r, &label);
        }
        if failure.is_some() {
            return;
        }
        if let Some(dir) = &dir {
            let title = format!(
                "{} run {run} step {}: {}",
                s.name,
                r.step,
                decision_caption(r)
            );
            let mut scene = decision_scene(r, &label, title);
            if let Some(ppm) = pictures.ppm {
                scene = scene.pixels_per_metre(ppm);
            }
            let path = dir.join(format!("step-{:04}.png", r.step));
            if let Err(e) = render_png(&scene, &path) {
                failure =
                    Some(anyhow::Error::new(e).context(format!("writing {}", path.display())));
            }
        }
        match serde_json::to_string(&r.decision.record) {
            Ok(line) => {
                decisions.push_str(&line);
                decisions.push('\n');
            }
            Err(e) => failure = Some(anyhow::Error::new(e).context("serialising a decision")),
        }
        let algorithms = algorithm_names(r);
        log.push_str(&format!(
            "{},{:.3},{:.3},{},{},{},{:.2}\n",
            r.step,
            r.world.position()[0],
            r.world.position()[1],
            algorithms.join(">"),
            r.decision.record.chosen,
            r.collided,
            r.decision_time.as_secs_f64() * 1e3
        ));
    });
    if let Some(e) = failure {
        return Err(e);
    }
    if let Some(replay) = replay {
        replay.finish()?;
    }
    let mut wrote = Vec::new();
    if let Some(dir) = &dir {
        write_atomic(&dir.join("steps.csv"), log.as_bytes())?;
        write_atomic(&dir.join("decisions.jsonl"), decisions.as_bytes())?;
        wrote.push(format!("{} frames in {}", outcome.steps, dir.display()));
    }
    if let Some(a) = &pictures.animation {
        wrote.push(format!("{} frames in {}", outcome.steps, a.display()));
    }
    println!(
        "{} run {run}: reached {} after {} steps, {:.2} m; {}",
        s.name,
        outcome.reached_goal,
        outcome.steps,
        outcome.travelled,
        wrote.join("; ")
    );
    Ok(ExitCode::SUCCESS)
}
