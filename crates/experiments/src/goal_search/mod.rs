//! The goal-seeking study (paper Table 4): one record per run (`runs.jsonl`), the summary
//! (`summary.json`) and the Table 4 layout (`table.md`). The binary `goal-search` runs the
//! episodes; the tests drive these functions.
//!
//! Every value written reads back: a 0-step run (a goal within `goal_radius` of the start) has
//! no decision time (`null`), a scenario without successful runs no distance, and tables print
//! `-` for what is missing, never `NaN`.

mod replay;
mod study;

pub use replay::{RenderOptions, render_run};
pub use study::{RunOptions, RunReport, check_logged_seed, run_seed, run_study};

use crate::config::{GoalSearchConfig, Scenario};
use crate::stats::mean_opt;
pub use crate::stats::median_opt;
use serde::{Deserialize, Serialize};

/// One line of `runs.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// Scenario name.
    pub scenario: String,
    /// Run index `k` (0-based).
    pub run: usize,
    /// Episode seed.
    pub seed: u64,
    /// Whether the robot reached the goal.
    pub reached: bool,
    /// Decisions taken (0 when the start is already within `goal_radius` of the goal).
    pub steps: usize,
    /// Travelled distance, metres.
    pub distance: f64,
    /// Steps whose motion collided.
    pub collisions: usize,
    /// Wall time of the episode, s.
    pub wall_time_s: f64,
    /// Median decision wall time, ms (`None` for a run without decisions).
    pub decision_ms_median: Option<f64>,
    /// The start.
    pub start: [f64; 2],
    /// Positions after reset and after every step.
    pub trajectory: Vec<[f64; 2]>,
    /// Chosen mechanism per step.
    pub mechanisms: Vec<String>,
}

/// One scenario's row of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSummary {
    /// Scenario name.
    pub name: String,
    /// Runs summarised.
    pub runs: usize,
    /// Runs that reached the goal.
    pub reached: usize,
    /// `reached / runs` (0 without runs).
    pub success_rate: f64,
    /// Mean travelled distance of the runs that reached the goal (`None` if none did).
    pub distance_mean: Option<f64>,
    /// Their minimum.
    pub distance_min: Option<f64>,
    /// Their maximum.
    pub distance_max: Option<f64>,
    /// Mean steps over all runs (`None` without runs).
    pub steps_mean: Option<f64>,
    /// Collisions over all runs.
    pub collisions: usize,
    /// Median of the runs' median decision times, ms (`None` if no run took a decision).
    pub decision_ms_median: Option<f64>,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Summary {
    /// Configuration name.
    pub config: String,
    /// One row per scenario.
    pub scenarios: Vec<ScenarioSummary>,
}

/// Summarise the runs `all` of the scenarios `scenarios` (runs `0..cfg.runs`).
pub fn summarise(cfg: &GoalSearchConfig, scenarios: &[Scenario], all: &[RunRecord]) -> Summary {
    let mut out = Vec::new();
    for s in scenarios {
        let runs: Vec<&RunRecord> = all
            .iter()
            .filter(|r| r.scenario == s.name && r.run < cfg.runs)
            .collect();
        let reached: Vec<&&RunRecord> = runs.iter().filter(|r| r.reached).collect();
        let d: Vec<f64> = reached.iter().map(|r| r.distance).collect();
        let n = runs.len();
        let steps: Vec<f64> = runs.iter().map(|r| r.steps as f64).collect();
        let ms: Vec<f64> = runs.iter().filter_map(|r| r.decision_ms_median).collect();
        out.push(ScenarioSummary {
            name: s.name.clone(),
            runs: n,
            reached: reached.len(),
            success_rate: if n > 0 {
                reached.len() as f64 / n as f64
            } else {
                0.0
            },
            distance_mean: mean_opt(&d),
            distance_min: d.iter().copied().reduce(f64::min),
            distance_max: d.iter().copied().reduce(f64::max),
            steps_mean: mean_opt(&steps),
            collisions: runs.iter().map(|r| r.collisions).sum(),
            decision_ms_median: median_opt(&ms),
        });
    }
    Summary {
        config: cfg.name.clone(),
        scenarios: out,
    }
}

fn ms(v: Option<f64>) -> String {
    v.map(|v| format!("{v:.2}")).unwrap_or_else(|| "-".into())
}

fn fmt_dist(mean: Option<f64>, min: Option<f64>, max: Option<f64>) -> String {
    match (mean, min, max) {
        (Some(mean), Some(min), Some(max)) if mean.is_finite() => {
            format!("{mean:.2} [{min:.2} - {max:.2}]")
        }
        _ => "-".to_string(),
    }
}

/// `table.md`: the Table 4 layout, ours beside the paper's and the comparison methods'.
pub fn table_md(cfg: &GoalSearchConfig, summary: &Summary) -> String {
    let mut t = String::new();
    t.push_str(&format!("# goal-search: {}\n\n", cfg.name));
    t.push_str("Travelled distance (m) of the runs that reached the goal: mean [min - max]; success rate over all runs.\n\n");
    t.push_str("| scenario | runs | ours: distance | ours: success | paper AR: distance | paper AR: success |");
    for m in &cfg.comparison_methods {
        t.push_str(&format!(" {m} |"));
    }
    t.push_str("\n|---|---|---|---|---|---|");
    for _ in &cfg.comparison_methods {
        t.push_str("---|");
    }
    t.push('\n');
    for s in &summary.scenarios {
        let spec = cfg.scenarios.iter().find(|c| c.name == s.name);
        let paper = spec
            .and_then(|c| c.paper.as_ref())
            .map(|p| {
                (
                    fmt_dist(Some(p.mean), Some(p.min), Some(p.max)),
                    "100 %".to_string(),
                )
            })
            .unwrap_or(("-".into(), "-".into()));
        t.push_str(&format!(
            "| {} | {} | {} | {:.0} % ({}/{}) | {} | {} |",
            s.name,
            s.runs,
            fmt_dist(s.distance_mean, s.distance_min, s.distance_max),
            100.0 * s.success_rate,
            s.reached,
            s.runs,
            paper.0,
            paper.1
        ));
        let cmp = spec.and_then(|c| c.comparison.clone()).unwrap_or_default();
        for i in 0..cfg.comparison_methods.len() {
            t.push_str(&format!(
                " {} |",
                cmp.get(i)
                    .map(|v| format!("{v}"))
                    .unwrap_or_else(|| "-".into())
            ));
        }
        t.push('\n');
    }
    t.push_str(&format!(
        "\nMedian decision time: {} ms (per scenario: {}).\n",
        ms(median_opt(
            &summary
                .scenarios
                .iter()
                .filter_map(|s| s.decision_ms_median)
                .collect::<Vec<_>>()
        )),
        summary
            .scenarios
            .iter()
            .map(|s| format!("{} {}", s.name, ms(s.decision_ms_median)))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    t
}
