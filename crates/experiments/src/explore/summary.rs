//! `summary.json`, the Table 3 layout (`table.md`) and Figure 5.

use super::config::{ExploreConfig, PaperTable3, PlanSource};
use super::run::RunRecord;
use crate::stats::{mean_opt, median_opt, std_error};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One method's row of `summary.json` (percentages in percent).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodSummary {
    /// Method name.
    pub name: String,
    /// Plans run.
    pub maps: usize,
    /// Plans not explored beyond the done fraction (95 %).
    pub not_fully_explored: usize,
    /// Mean final explored area, percent (null without plans).
    pub mean_explored: Option<f64>,
    /// Mean final explored area of the unfinished plans, percent (null if none).
    pub mean_explored_unfinished: Option<f64>,
    /// Plans with at least one collision.
    pub maps_with_collisions: usize,
    /// Collisions over all plans.
    pub collisions: usize,
    /// Collisions per decision step (a fraction).
    pub collisions_per_timestep: f64,
    /// Median decision wall time over all decisions, ms (a measurement: varies run to run;
    /// null without decisions).
    pub decision_ms_median: Option<f64>,
    /// Standard error of `mean_explored`, percent points (null with fewer than 2 plans).
    #[serde(default)]
    pub std_error_explored: Option<f64>,
    /// Runs whose final explored fraction is at most the configuration's `stuck_explored`
    /// (null if it sets none).
    #[serde(default)]
    pub stuck: Option<usize>,
}

/// `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Configuration name.
    pub config: String,
    /// Plans in the list (all shards).
    pub plans: usize,
    /// One row per method, in config order.
    pub methods: Vec<MethodSummary>,
}

/// Summarise the records of the methods of `cfg` over the plans `plans` (in that order).
pub fn summarise(cfg: &ExploreConfig, plans: &[String], records: &[RunRecord]) -> Summary {
    let by_key: BTreeMap<(&str, &str), &RunRecord> = records
        .iter()
        .map(|r| ((r.plan.as_str(), r.method.as_str()), r))
        .collect();
    let methods = cfg
        .methods
        .iter()
        .map(|m| {
            let runs: Vec<&RunRecord> = plans
                .iter()
                .filter_map(|p| by_key.get(&(p.as_str(), m.name.as_str())).copied())
                .collect();
            let n = runs.len();
            let unfinished: Vec<f64> = runs
                .iter()
                .filter(|r| !r.finished)
                .map(|r| 100.0 * r.final_explored())
                .collect();
            let steps: usize = runs.iter().map(|r| r.steps).sum();
            let collisions: usize = runs.iter().map(|r| r.collisions).sum();
            let ms: Vec<f64> = runs
                .iter()
                .flat_map(|r| r.decision_ms.iter().copied())
                .collect();
            let explored: Vec<f64> = runs.iter().map(|r| 100.0 * r.final_explored()).collect();
            MethodSummary {
                name: m.name.clone(),
                maps: n,
                not_fully_explored: unfinished.len(),
                mean_explored: mean_opt(&explored),
                mean_explored_unfinished: mean_opt(&unfinished),
                maps_with_collisions: runs.iter().filter(|r| r.collisions > 0).count(),
                collisions,
                collisions_per_timestep: if steps > 0 {
                    collisions as f64 / steps as f64
                } else {
                    0.0
                },
                decision_ms_median: median_opt(&ms),
                std_error_explored: std_error(&explored),
                stuck: cfg
                    .stuck_explored
                    .map(|f| runs.iter().filter(|r| r.final_explored() <= f).count()),
            }
        })
        .collect();
    Summary {
        config: cfg.name.clone(),
        plans: plans.len(),
        methods,
    }
}

fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.1} %")
    } else {
        "-".into()
    }
}

/// `table.md`: the paper's Table 3 layout (rows: measures; columns: methods, ours beside the
/// paper's).
pub fn table_md(cfg: &ExploreConfig, s: &Summary) -> String {
    let mut t = format!("# explore: {}\n\n", cfg.name);
    let runs = s.methods.first().map(|m| m.maps).unwrap_or(0);
    let what = match &cfg.plans {
        PlanSource::Generate { .. } => "generated floor plans",
        PlanSource::Files(_) => "floor-plan files",
    };
    let ours = if cfg.repeats > 1 {
        format!(
            "{runs} runs ({} seeds on each of {} {what}; every run counts as a plan below)",
            cfg.repeats,
            s.plans / cfg.repeats
        )
    } else {
        format!("{runs} plans ({what})")
    };
    let start = match cfg.start {
        Some(st) => format!(", start ({:.2}, {:.2}) m", st[0], st[1]),
        None => String::new(),
    };
    t.push_str(&format!(
        "Table 3 layout. Ours: {ours}{start}, t_max per method as configured; paper: HouseExpo subset of 784 plans.\n\n"
    ));
    t.push_str("| |");
    for m in &s.methods {
        t.push_str(&format!(" {} (ours) | {} (paper) |", m.name, m.name));
    }
    t.push_str("\n|---|");
    for _ in &s.methods {
        t.push_str("---|---|");
    }
    t.push('\n');
    let paper = |name: &str| {
        cfg.methods
            .iter()
            .find(|m| m.name == name)
            .and_then(|m| m.paper.clone())
    };
    type Row<'a> = (
        &'a str,
        Box<dyn Fn(&MethodSummary) -> String>,
        Box<dyn Fn(&PaperTable3) -> String>,
    );
    let mut rows: Vec<Row> = vec![
        (
            "Floor plans",
            Box::new(|m| m.maps.to_string()),
            Box::new(|p| p.maps.to_string()),
        ),
        (
            "Not fully explored",
            Box::new(|m| m.not_fully_explored.to_string()),
            Box::new(|p| p.not_fully_explored.to_string()),
        ),
        (
            "Mean explored",
            Box::new(|m| m.mean_explored.map(pct).unwrap_or_else(|| "-".into())),
            Box::new(|p| pct(p.mean_explored)),
        ),
        (
            "Standard error of mean explored",
            Box::new(|m| {
                m.std_error_explored
                    .map(|v| format!("{v:.1}"))
                    .unwrap_or_else(|| "-".into())
            }),
            Box::new(|_| "-".into()),
        ),
        (
            "Mean explored of unfinished",
            Box::new(|m| {
                m.mean_explored_unfinished
                    .map(pct)
                    .unwrap_or_else(|| "-".into())
            }),
            Box::new(|p| pct(p.mean_explored_unfinished)),
        ),
        (
            "Plans with collisions",
            Box::new(|m| m.maps_with_collisions.to_string()),
            Box::new(|p| p.maps_with_collisions.to_string()),
        ),
        (
            "Collisions",
            Box::new(|m| m.collisions.to_string()),
            Box::new(|p| p.collisions.to_string()),
        ),
        (
            "Collisions per time step",
            Box::new(|m| format!("{:.2} ‰", 1e3 * m.collisions_per_timestep)),
            Box::new(|p| format!("{:.2} ‰", 1e3 * p.collisions_per_timestep)),
        ),
        (
            "Median decision time",
            Box::new(|m| match m.decision_ms_median {
                Some(v) if v.is_finite() => format!("{v:.0} ms"),
                _ => "-".into(),
            }),
            Box::new(|_| "1.7-5.3 s".into()),
        ),
    ];
    let stuck_label = cfg
        .stuck_explored
        .map(|f| format!("Stuck (explored <= {:.1} %)", 100.0 * f));
    if let Some(label) = &stuck_label {
        rows.push((
            label.as_str(),
            Box::new(|m| m.stuck.map(|n| n.to_string()).unwrap_or_else(|| "-".into())),
            Box::new(|_| "-".into()),
        ));
    }
    for (label, ours, theirs) in &rows {
        t.push_str(&format!("| {label} |"));
        for m in &s.methods {
            let p = paper(&m.name)
                .map(|p| theirs(&p))
                .unwrap_or_else(|| "-".into());
            t.push_str(&format!(" {} | {} |", ours(m), p));
        }
        t.push('\n');
    }
    t
}

/// Moving average of `values` over a centred window of `window` (shrunk at the ends).
pub fn moving_average(values: &[f64], window: usize) -> Vec<f64> {
    let n = values.len();
    let w = window.max(1);
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(w / 2);
            let hi = (lo + w).min(n);
            let lo = hi.saturating_sub(w);
            values[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
        })
        .collect()
}

/// Figure 5: final explored area per plan (plans sorted by true free area) and its moving
/// average (window 100 plans, or the number of plans if fewer), one colour per method.
pub fn figure5(cfg: &ExploreConfig, records: &[RunRecord]) -> crate::plot::Chart {
    let mut areas: BTreeMap<&str, f64> = BTreeMap::new();
    for r in records {
        areas.insert(&r.plan, r.free_area_m2);
    }
    let mut order: Vec<(&str, f64)> = areas.into_iter().collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(b.0)));
    let rank: BTreeMap<&str, usize> = order
        .iter()
        .enumerate()
        .map(|(i, (p, _))| (*p, i))
        .collect();
    let window = order.len().clamp(1, 100);
    let mut chart = crate::plot::Chart::new(
        "Explored area per floor plan (sorted by true free area)",
        "floor plans sorted by free area",
        "explored area [%]",
    );
    chart.y_range = Some((0.0, 100.0));
    chart.x_integer = true;
    for (mi, m) in cfg.methods.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = records
            .iter()
            .filter(|r| r.method == m.name)
            .filter_map(|r| {
                rank.get(r.plan.as_str())
                    .map(|&i| (i as f64, 100.0 * r.final_explored()))
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let avg = moving_average(&ys, window);
        let colour = crate::plot::PALETTE[mi % crate::plot::PALETTE.len()];
        chart.scatter(&m.name, colour, pts.clone());
        chart.line(
            &format!("{} (moving average, {window})", m.name),
            colour,
            pts.iter().zip(avg).map(|(p, a)| (p.0, a)).collect(),
        );
    }
    chart
}
