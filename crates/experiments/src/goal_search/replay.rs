//! `goal-search render`: one run replayed step by step and drawn (PNG frames, an animated PNG,
//! the step log), the same run as the study's (same seed).

use super::{RunRecord, check_logged_seed, run_seed};
use crate::config::{GoalSearchConfig, Origin, Scenario};
use crate::output::{check_foreign_results, read_jsonl, write_atomic};
use crate::recording::{
    Recorder, Replay, RunLabel, algorithm_names, decision_caption, decision_scene,
};
use anyhow::{Context, Result, bail};
use appraise_gridworld::World;
use appraise_gridworld::render::render_png;
use appraise_nav::run_episode;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// What `render` draws: PNG frames (into `frames`, or the default directory when
/// `Some(None)`), an animated PNG, both.
pub struct RenderOptions {
    /// PNG frames into this directory (the default one when `Some(None)`).
    pub frames: Option<Option<PathBuf>>,
    /// The animated PNG.
    pub animation: Option<PathBuf>,
    /// Milliseconds a frame of the animation.
    pub frame_ms: u16,
    /// Pixels per metre of the pictures.
    pub ppm: Option<f64>,
}

/// Replay run `run` of scenario `s` (same seed, so the same run) and draw every step: belief map,
/// the chosen mechanism's planned-trajectory samples, the trajectory so far and the mechanism,
/// as PNG frames and/or one animated PNG; with a recorder, record it too.
pub fn render_run(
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
