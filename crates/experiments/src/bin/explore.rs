//! `explore`: the paper's exploration study (Table 3, Figure 5) from a JSON configuration, on
//! generated floor plans or a directory of HouseExpo / ROS maps, sharded and merged for clusters.

use anyhow::{Context, Result, bail};
use appraise_experiments::explore::{
    ExploreConfig, MAX_PLANS, PlanRef, PlanSource, RunOptions, RunRecord, Shard, load_explore,
    load_plan, merge, plan_list, repeated_plan, run_one_observed, run_study, shared_start,
    table_md,
};
use appraise_experiments::plot::PALETTE;
use appraise_experiments::recording::{Recorder, Replay, RunLabel};
use appraise_gridworld::{Rgb, Scene, render_png, render_svg};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

#[derive(Parser, Debug)]
#[command(
    name = "explore",
    about = "Exploration with appraisal-driven responses vs AKS (paper Table 3, Figure 5).",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Experiment configuration (JSON). Default: the embedded configs/exploration/paper.json.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Floor plans instead of the config's: a directory or a comma-separated list of HouseExpo
    /// JSON / ROS map YAML files and directories.
    #[arg(long)]
    maps: Option<String>,
    /// Number of plans: generated plans to make, or the first N files (at most 100000).
    #[arg(long, allow_hyphen_values = true, value_parser = appraise_experiments::config::parse_count)]
    count: Option<usize>,
    /// Base seed of the starts and episodes, 0 ..= 2^64-1 (overrides the config).
    #[arg(long, allow_hyphen_values = true, value_parser = appraise_experiments::config::parse_seed)]
    seed: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long, allow_hyphen_values = true, value_parser = appraise_experiments::config::parse_count)]
    threads: Option<usize>,
    /// Output directory (default: results/explore/NAME[/shard-K-of-N], NAME being the config name).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Run only the K-th of N disjoint slices of the plan list (1-based: 1/4 .. 4/4; plan i,
    /// counted from 0, is in shard i mod N + 1).
    #[arg(long)]
    shard: Option<String>,
    /// Also draw every plan's trajectories (PNG and SVG under OUT/trajectories/). With more than
    /// one repeat: one picture per plan and method, with the runs at the 10th, 50th and 90th
    /// percentile of explored area (blue, orange, green).
    #[arg(long)]
    render: bool,
    /// With --render: draw this trajectory too, in black (red in the pictures of repeats; a CSV file with columns `x_m` and `y_m`,
    /// such as `configs/exploration/maps/reference-run/trajectory.csv`).
    #[arg(long, value_name = "CSV", requires = "render")]
    overlay: Option<PathBuf>,
    /// Override one configuration field, e.g. `--set methods.*.settings.svi.epochs=200`
    /// (repeatable; a number indexes a list, `*` means every element; the value is JSON or a bare
    /// string). The default output directory becomes `results/explore/NAME+OVERRIDES`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Record every decision of the runs made to this Rerun file (`.rrd`; open it with `rerun
    /// FILE`): maps, robot, every mechanism's posterior samples and appraisals, algorithms,
    /// impasses. Needs a build with `--features rerun`.
    #[arg(long, value_name = "FILE")]
    rerun: Option<PathBuf>,
    /// Instead of the study: replay the runs of this plan (its id, as in runs.jsonl: a file
    /// stem or `gen-0003`) with the study's seeds and write each as an animated PNG, one frame
    /// a decision, to OUT/replays/PLAN-METHOD.png (and to --rerun).
    #[arg(long, value_name = "PLAN")]
    replay: Option<String>,
    /// With --replay: only this method.
    #[arg(long, requires = "replay")]
    method: Option<String>,
    /// With --replay: milliseconds a frame, 10 ..= 10000.
    #[arg(long, requires = "replay", default_value_t = 120, value_parser = clap::value_parser!(u16).range(10..=10000))]
    frame_ms: u16,
    /// With --replay: pixels per metre of the frames, 1 ..= 200 (default: the pictures' own).
    #[arg(long, requires = "replay", value_parser = appraise_experiments::recording::parse_ppm)]
    ppm: Option<f64>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Combine shard output directories into one summary.json / table.md / Figure 5.
    Merge {
        /// The shard output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory (default: the parent of the first shard directory).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    appraise_experiments::output::exit_code("explore", run())
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    if let Some(Command::Merge { dirs, out }) = &cli.command {
        let out = match out {
            Some(o) => o.clone(),
            None => dirs[0]
                .parent()
                .map(Path::to_path_buf)
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or_else(|| PathBuf::from(".")),
        };
        for d in dirs {
            if same_dir(d, &out) {
                bail!(
                    "merge: --out {} is one of the shard directories: choose another",
                    out.display()
                );
            }
        }
        let (summary, missing) = merge(dirs, &out)?;
        let cfg: appraise_experiments::explore::Manifest =
            appraise_experiments::config::read_json(&out.join("manifest.json"))?;
        println!("{}", table_md(&cfg.config, &summary));
        if missing > 0 {
            eprintln!(
                "explore merge: warning: {missing} (plan, method) runs are missing from the shards given"
            );
        }
        println!(
            "merged {} shard directories into {}",
            dirs.len(),
            out.display()
        );
        return Ok(ExitCode::SUCCESS);
    }

    let (mut cfg, mut base, source) = load_explore(cli.config.as_deref())?;
    if !cli.set.is_empty() {
        cfg = appraise_experiments::config::apply_overrides(&cfg, &cli.set, &source)?;
    }
    if let Some(maps) = &cli.maps {
        let list: Vec<String> = maps
            .split(',')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        if list.is_empty() {
            bail!("--maps `{maps}`: no file or directory given");
        }
        cfg.plans = PlanSource::Files(list);
        base = PathBuf::from(".");
    }
    if let Some(s) = cli.seed {
        cfg.seed = s;
    }
    if let Some(n) = cli.count {
        if n == 0 || n > MAX_PLANS {
            bail!("--count: must be in 1..={MAX_PLANS}, got {n}");
        }
        if let PlanSource::Generate { count, .. } = &mut cfg.plans {
            *count = n;
        }
    }
    cfg.validate(&source)?;
    if !cli.set.is_empty() {
        cfg.name = appraise_experiments::config::overridden_name(&cfg.name, &cli.set);
    }
    let mut plans: Vec<PlanRef> =
        plan_list(&cfg, &base).with_context(|| format!("{source}: field `plans`"))?;
    if let (Some(n), PlanSource::Files(_)) = (cli.count, &cfg.plans) {
        plans.truncate(n);
    }
    let shard = cli.shard.as_deref().map(Shard::parse).transpose()?;
    if let Some(t) = cli.threads
        && t == 0
    {
        bail!("--threads: must be at least 1");
    }
    let out = cli.out.clone().unwrap_or_else(|| {
        let d = PathBuf::from("results/explore").join(&cfg.name);
        match shard {
            Some(s) => d.join(format!("shard-{}-of-{}", s.k, s.n)),
            None => d,
        }
    });
    let recorder = Recorder::create(cli.rerun.as_deref(), "--rerun", "appraise explore")?;
    if let Some(plan) = &cli.replay {
        let replay = ReplayRequest {
            plan,
            method: cli.method.as_deref(),
            frame_ms: cli.frame_ms,
            ppm: cli.ppm,
        };
        replay_plan(&cfg, &plans, &replay, recorder.as_ref(), &out)?;
        if let Some(r) = recorder {
            r.finish()?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    let recorder = recorder.map(Arc::new);
    let opts = RunOptions {
        out: out.clone(),
        threads: cli.threads.unwrap_or(0),
        shard,
        quiet: cli.quiet,
        recorder: recorder.clone(),
    };
    let overlay = cli.overlay.as_deref().map(read_overlay).transpose()?;
    let report = run_study(&cfg, &plans, &opts)?;
    drop(opts);
    if let Some(r) = recorder.and_then(Arc::into_inner) {
        r.finish()?;
    }
    if cli.render {
        let dir = out.join("trajectories");
        if cfg.repeats > 1 {
            render_repeats(&cfg, &plans, &report.records, &dir, overlay.as_deref())?;
        } else {
            render_all(&cfg, &plans, &report.records, &dir, overlay.as_deref())?;
        }
    }
    println!("{}", table_md(&cfg, &report.summary));
    println!(
        "{} runs now, {} resumed{}; results in {}",
        report.ran,
        report.resumed,
        shard.map(|s| format!(", shard {s}")).unwrap_or_default(),
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// What `--replay` draws.
struct ReplayRequest<'a> {
    plan: &'a str,
    method: Option<&'a str>,
    frame_ms: u16,
    ppm: Option<f64>,
}

/// `--replay PLAN`: run the plan's methods again with the study's seeds and start, and write
/// each run as an animated PNG (and into the recording).
fn replay_plan(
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
    let methods: Vec<(usize, &appraise_experiments::explore::MethodConfig)> = cfg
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

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

/// One picture per plan: the true map, the shared start and every method's trajectory.
fn render_all(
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
                scene = scene.trajectory_colored(&r.trajectory, Rgb(c.0, c.1, c.2));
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
fn read_overlay(path: &Path) -> Result<Vec<[f64; 2]>> {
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
fn render_repeats(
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
                scene = scene.trajectory_colored(o, Rgb(c.0, c.1, c.2));
            }
            for (i, r) in pick.iter().enumerate() {
                let c = PALETTE[(i + 1) % PALETTE.len()];
                scene = scene.trajectory_colored(&r.trajectory, Rgb(c.0, c.1, c.2));
            }
            let file =
                appraise_experiments::explore::method_file_slug(&format!("{base}-{}", m.name));
            render_png(&scene, dir.join(format!("{file}.png")))
                .with_context(|| format!("rendering plan {base}, method {}", m.name))?;
        }
    }
    Ok(())
}
