//! `explore`: the paper's exploration study (Table 3, Figure 5) from a JSON configuration, on
//! generated floor plans or a directory of HouseExpo / ROS maps, sharded and merged for clusters.

use anyhow::{Context, Result, bail};
use appraise_experiments::explore::{
    MAX_PLANS, PlanRef, PlanSource, ReplayRequest, RunOptions, Shard, load_explore, merge,
    plan_list, read_overlay, render_all, render_repeats, replay_plan, run_study, table_md,
};
use appraise_experiments::recording::Recorder;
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

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
