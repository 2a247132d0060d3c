//! The report of `timing`: its serialised form, the Markdown table and Figure 7.

use super::*;

#[derive(Debug, Serialize)]
pub(super) struct Phase {
    pub(super) name: String,
    pub(super) median_ms: f64,
    pub(super) p10_ms: f64,
    pub(super) p90_ms: f64,
}

#[derive(Debug, Serialize)]
pub(super) struct SettingReport {
    pub(super) name: String,
    pub(super) decisions: usize,
    pub(super) phases: Vec<Phase>,
    /// Median total decision time by number of impasses in the decision.
    pub(super) total_ms_median_by_impasses: Vec<(usize, usize, f64)>,
    pub(super) decisions_per_second_single_thread: f64,
    pub(super) decisions_per_second_all_threads: f64,
    pub(super) decisions_per_second_parallel_episodes: f64,
    pub(super) threads: usize,
}

#[derive(Debug, Serialize)]
pub(super) struct Report {
    pub(super) config: String,
    pub(super) notes: Vec<String>,
    pub(super) paper: String,
    pub(super) settings: Vec<SettingReport>,
    /// Settings timed side by side: per-phase ratio of the medians, second / first.
    pub(super) comparisons: Vec<Comparison>,
}

#[derive(Debug, Serialize)]
pub(super) struct Comparison {
    pub(super) first: String,
    pub(super) second: String,
    /// (phase, first median ms, second median ms, second / first: a string, `n/a` when the
    /// first is 0, e.g. a phase neither setting has).
    pub(super) phases: Vec<(String, f64, f64, String)>,
    /// Decisions per second on one thread, second / first (as the phases' ratios).
    pub(super) decisions_per_second_ratio: String,
}

/// `a / b` to 3 decimals, or `n/a` when it is not a finite number (`b` is 0).
pub(super) fn ratio(a: f64, b: f64) -> String {
    let r = a / b;
    if r.is_finite() {
        format!("{r:.3}")
    } else {
        "n/a".to_string()
    }
}

pub(super) fn table(r: &Report) -> String {
    let mut t = format!(
        "# timing: {}\n\nMedian [p10 - p90] ms per decision (1 thread). Paper: {}\n\n| phase |",
        r.config, r.paper
    );
    for s in &r.settings {
        t.push_str(&format!(" {} |", s.name));
    }
    t.push_str("\n|---|");
    for _ in &r.settings {
        t.push_str("---|");
    }
    t.push('\n');
    let n = r.settings.first().map(|s| s.phases.len()).unwrap_or(0);
    for i in 0..n {
        t.push_str(&format!("| {} |", r.settings[0].phases[i].name));
        for s in &r.settings {
            let p = &s.phases[i];
            t.push_str(&format!(
                " {:.2} [{:.2} - {:.2}] |",
                p.median_ms, p.p10_ms, p.p90_ms
            ));
        }
        t.push('\n');
    }
    for (label, f) in [
        (
            "decisions/s, 1 thread",
            (|s: &SettingReport| s.decisions_per_second_single_thread) as fn(&SettingReport) -> f64,
        ),
        ("decisions/s, all threads (one episode)", |s| {
            s.decisions_per_second_all_threads
        }),
        ("decisions/s, all threads (episode per thread)", |s| {
            s.decisions_per_second_parallel_episodes
        }),
    ] {
        t.push_str(&format!("| {label} |"));
        for s in &r.settings {
            t.push_str(&format!(" {:.1} |", f(s)));
        }
        t.push('\n');
    }
    t.push_str(&format!(
        "\nThreads: {}.\n",
        r.settings.first().map(|s| s.threads).unwrap_or(1)
    ));
    for s in &r.settings {
        t.push_str(&format!(
            "\n{}: median total by impasses: {}.",
            s.name,
            s.total_ms_median_by_impasses
                .iter()
                .map(|(k, n, m)| format!("{k} impasse(s): {m:.1} ms (n={n})"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    t.push('\n');
    for c in &r.comparisons {
        t.push_str(&format!(
            "\nSide by side (1-thread decisions interleaved), median ms:\n\n| phase | {} | {} | ratio |\n|---|---|---|---|\n",
            c.first, c.second
        ));
        for (name, a, b, ratio) in &c.phases {
            t.push_str(&format!("| {name} | {a:.2} | {b:.2} | {ratio} |\n"));
        }
        t.push_str(&format!(
            "| decisions/s, 1 thread (ratio) | | | {} |\n",
            c.decisions_per_second_ratio
        ));
    }
    t
}

pub(super) fn write_chart(r: &Report, out: &Path) -> Result<()> {
    let mut bars = Vec::new();
    for (si, s) in r.settings.iter().enumerate() {
        for p in &s.phases {
            bars.push(Bar {
                label: if r.settings.len() <= 2 {
                    format!("{}: {}", if si == 0 { "goal" } else { "explore" }, p.name)
                } else {
                    format!("{}: {}", s.name, p.name)
                },
                value: p.median_ms,
                lo: p.p10_ms,
                hi: p.p90_ms,
                colour: PALETTE[si % PALETTE.len()],
            });
        }
    }
    let chart = BarChart {
        title: "Time per decision by phase (median, p10-p90 whiskers)".into(),
        x_label: "milliseconds".into(),
        bars,
    };
    write_atomic(&out.join("figure7.svg"), chart.to_svg().as_bytes())?;
    write_atomic(&out.join("figure7.png"), &chart.to_png()?)?;
    Ok(())
}
