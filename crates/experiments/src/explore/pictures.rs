//! The pictures of the exploration study: every plan's trajectories (`--render`) and the
//! replay of one plan's runs as animated PNGs (`--replay`).

use super::config::{ExploreConfig, MethodConfig, method_file_slug};
use super::plans::{PlanRef, load_plan, repeated_plan};
use super::run::{RunRecord, run_one_observed, shared_start};
use crate::plot::PALETTE;
use crate::recording::{Recorder, Replay, RunLabel};
use anyhow::{Context, Result, bail};
use appraise_gridworld::{Rgb, Scene, render_png, render_svg};
use std::path::Path;

/// What `--replay` draws.
pub struct ReplayRequest<'a> {
    /// The plan id.
    pub plan: &'a str,
    /// Only this method.
    pub method: Option<&'a str>,
    /// Milliseconds a frame.
    pub frame_ms: u16,
    /// Pixels per metre of the frames.
    pub ppm: Option<f64>,
}

/// `--replay PLAN`: run the plan's methods again with the study's seeds and start, and write
/// each run as an animated PNG (and into the recording).
pub fn replay_plan(
    cfg: &ExploreConfig,
    plans: &[PlanRef],
    req: &ReplayRequest<'_>,
    recorder: Option<&Recorder>,
    out: &Path,
) -> Result<()> {
    let Some(p) = plans.iter().find(|p| p.id == req.plan) else {
        let some: Vec<&str> = plans.iter().take(5).map(|p| p.id.as_str()).collect();
        bail!(
            "--replay {}: no such plan in the plan list ({} plans, e.g. {})",
            req.plan,
            plans.len(),
            some.join(", ")
        );
    };
    let methods: Vec<(usize, &MethodConfig)> = cfg
        .methods
        .iter()
        .enumerate()
        .filter(|(_, m)| req.method.is_none_or(|n| m.name == n))
        .collect();
    if methods.is_empty() {
        let names: Vec<&str> = cfg.methods.iter().map(|m| m.name.as_str()).collect();
        bail!(
            "--method {}: no such method (have: {})",
            req.method.unwrap_or_default(),
            names.join(", ")
        );
    }
    let plan = load_plan(cfg, p)?;
    let start = shared_start(cfg, &plan)?;
    let dir = out.join("replays");
    for (i, m) in methods {
        let label = RunLabel {
            name: format!("{}/{}", plan.id, m.name),
            robot_radius: m.settings.robot.radius,
            start,
            goal: None,
        };
        // The animation announces its number of frames: a first run counts the decisions.
        let steps = run_one_observed(cfg, &plan, m, start, |_| {})?.steps;
        let path = dir.join(format!("{}-{}", plan.id, method_file_name(i, &m.name)));
        let mut replay = Replay::new(&path, steps, req.frame_ms, req.ppm)?;
        let rec = run_one_observed(cfg, &plan, m, start, |r| {
            if let Some(recorder) = recorder {
                recorder.step(&label, r);
            }
            replay.step(r, &label);
        })?;
        replay.finish()?;
        println!(
            "{} {}: {:.1} % explored after {} decisions; {} frames in {}",
            plan.id,
            m.name,
            100.0 * rec.final_explored(),
            rec.steps,
            rec.steps,
            path.display()
        );
    }
    Ok(())
}

/// The file name of method `i`'s replay: its name with every character but letters, digits,
/// `-` and `_` as `_`, and its index where that makes two names alike (`AR small` and
/// `AR_small`).
fn method_file_name(i: usize, name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean == name {
        format!("{clean}.png")
    } else {
        format!("{clean}-{i}.png")
    }
}

/// One picture per plan: the true map, the shared start and every method's trajectory.
pub fn render_all(
    cfg: &ExploreConfig,
    plans: &[PlanRef],
    records: &[RunRecord],
    dir: &Path,
    overlay: Option<&[[f64; 2]]>,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    for p in plans {
        let runs: Vec<&RunRecord> = records.iter().filter(|r| r.plan == p.id).collect();
        if runs.is_empty() {
            continue;
        }
        let plan = load_plan(cfg, p)?;
        let legend: Vec<String> = cfg
            .methods
            .iter()
            .enumerate()
            .filter_map(|(i, m)| {
                runs.iter().find(|r| r.method == m.name).map(|r| {
                    format!(
                        "{} ({}) {:.0} %",
                        m.name,
                        ["red", "blue", "green", "orange", "purple", "brown"][i % 6],
                        100.0 * r.final_explored()
                    )
                })
            })
            .collect();
        let mut scene = Scene::new()
            .truth(&plan.grid)
            .start(runs[0].start)
            .title(format!(
                "{}: {}",
                p.id.get(..8).unwrap_or(&p.id),
                legend.join(", ")
            ));
        for (i, m) in cfg.methods.iter().enumerate() {
            if let Some(r) = runs.iter().find(|r| r.method == m.name) {
                let c = PALETTE[i % PALETTE.len()];
                scene = scene.trajectory_colored(&r.trajectory, c);
            }
        }
        if let Some(o) = overlay {
            scene = scene.trajectory_colored(o, Rgb(0, 0, 0));
        }
        render_png(&scene, dir.join(format!("{}.png", p.id)))
            .with_context(|| format!("rendering plan {}", p.id))?;
        render_svg(&scene, dir.join(format!("{}.svg", p.id)))
            .with_context(|| format!("rendering plan {}", p.id))?;
    }
    Ok(())
}

/// Read a trajectory CSV with a header naming the columns `x_m` and `y_m`.
pub fn read_overlay(path: &Path) -> Result<Vec<[f64; 2]>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("--overlay {}: cannot read the file", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .with_context(|| format!("--overlay {}: the file is empty", path.display()))?
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).with_context(|| {
            format!(
                "--overlay {}: the header has no column `{name}` (it has {})",
                path.display(),
                header.join(", ")
            )
        })
    };
    let (xi, yi) = (col("x_m")?, col("y_m")?);
    let mut out = Vec::new();
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let num = |i: usize, name: &str| -> Result<f64> {
            cells
                .get(i)
                .and_then(|c| c.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .with_context(|| {
                    format!(
                        "--overlay {}: line {}: column `{name}` is not a finite number",
                        path.display(),
                        n + 2
                    )
                })
        };
        out.push([num(xi, "x_m")?, num(yi, "y_m")?]);
    }
    if out.is_empty() {
        bail!("--overlay {}: the file has no positions", path.display());
    }
    Ok(out)
}

/// With repeats: one picture per plan and method, with the runs at the 10th, 50th and 90th
/// percentile of final explored area (and the overlay, in red).
pub fn render_repeats(
    cfg: &ExploreConfig,
    plans: &[PlanRef],
    records: &[RunRecord],
    dir: &Path,
    overlay: Option<&[[f64; 2]]>,
) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut bases: Vec<(&str, &PlanRef)> = Vec::new();
    for p in plans {
        let base = repeated_plan(cfg, &p.id);
        if !bases.iter().any(|(b, _)| *b == base) {
            bases.push((base, p));
        }
    }
    for (base, p) in bases {
        let plan = load_plan(cfg, p)?;
        for m in &cfg.methods {
            let mut runs: Vec<&RunRecord> = records
                .iter()
                .filter(|r| r.method == m.name)
                .filter(|r| repeated_plan(cfg, &r.plan) == base)
                .collect();
            if runs.is_empty() {
                continue;
            }
            runs.sort_by(|a, b| a.final_explored().total_cmp(&b.final_explored()));
            let pick: Vec<&RunRecord> = [0.1, 0.5, 0.9]
                .iter()
                .map(|q| runs[((runs.len() - 1) as f64 * q).round() as usize])
                .collect();
            let legend: Vec<String> = pick
                .iter()
                .zip(["blue", "orange", "green"])
                .map(|(r, c)| format!("{c} {:.0} %", 100.0 * r.final_explored()))
                .collect();
            let mut scene = Scene::new()
                .truth(&plan.grid)
                .start(pick[0].start)
                .title(format!(
                    "{}, {} runs, 10/50/90th pct: {}{}",
                    m.name,
                    runs.len(),
                    legend.join(", "),
                    if overlay.is_some() {
                        "; red: overlay"
                    } else {
                        ""
                    }
                ));
            if let Some(o) = overlay {
                let c = PALETTE[0];
                scene = scene.trajectory_colored(o, c);
            }
            for (i, r) in pick.iter().enumerate() {
                let c = PALETTE[(i + 1) % PALETTE.len()];
                scene = scene.trajectory_colored(&r.trajectory, c);
            }
            let file = method_file_slug(&format!("{base}-{}", m.name));
            render_png(&scene, dir.join(format!("{file}.png")))
                .with_context(|| format!("rendering plan {base}, method {}", m.name))?;
        }
    }
    Ok(())
}
