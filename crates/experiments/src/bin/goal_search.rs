//! `goal-search`: the paper's goal-seeking study (Table 4) from a JSON configuration.

use anyhow::{Context, Result, bail};
use appraise_experiments::config::{
    MAX_RUNS, Scenario, apply_overrides, check_scenario_on_map, load_goal_search, overridden_name,
    parse_seed,
};
use appraise_experiments::goal_search::{RenderOptions, RunOptions, render_run, run_study};
use appraise_experiments::recording::Recorder;
use appraise_gridworld::OccupancyGrid;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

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

    let report = run_study(
        &cfg,
        &source,
        &grids,
        RunOptions {
            out: &out,
            threads: cli.threads.unwrap_or(0),
            quiet: cli.quiet,
            recorder,
        },
    )?;
    println!("{}", report.table);
    println!("results in {}", out.display());
    Ok(ExitCode::SUCCESS)
}
