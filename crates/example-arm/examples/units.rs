//! Does the arm's reach rate hinge on the unit of one joint angle? `θ1` measured in units of
//! 0.5, 1, 2 and 3 rad, over seeds, with the paper's measures or (`--unit-free`) the measures
//! that do not hinge on it ([`Units::unit_free`]). Prints one table row per unit, and how many
//! runs are the same, configuration for configuration, as the first unit's.
//!
//! Run: `cargo run --release -p appraise-example-arm --example units -- [--seeds 20]
//! [--units 0.5,1,2,3] [--unit-free] [--max-steps N] [--threads 2]`

use appraise_example_arm::{ArmRun, Layout, MAX_STEPS, Units, run_with_units};
use appraise_example_support::{Flags, fail};
use rayon::prelude::*;

fn main() {
    let flags = Flags::from_env();
    let seeds: u64 = flags.parsed("--seeds", 20);
    let max_steps: usize = flags.parsed("--max-steps", MAX_STEPS);
    let threads: usize = flags.parsed("--threads", 2);
    let unit_free = flags.has("--unit-free");
    let units: Vec<f64> = flags
        .list("--units")
        .unwrap_or_else(|| vec![0.5, 1.0, 2.0, 3.0]);
    if let Some(u) = units.iter().find(|u| !(u.is_finite() && **u > 0.0)) {
        fail("--units", format!("{u} is not a positive unit"));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap_or_else(|e| fail("--threads", e));
    println!(
        "measures: {}",
        if unit_free { "unit-free" } else { "paper" }
    );
    println!(
        "| θ1 unit (rad) | reached | collisions | mean decisions | same runs as unit {} |",
        units[0]
    );
    println!("|---|---|---|---|---|");
    let mut first: Option<Vec<ArmRun>> = None;
    for unit in units {
        let u = Units {
            theta1: unit,
            unit_free,
        };
        let runs: Vec<ArmRun> = pool.install(|| {
            (0..seeds)
                .into_par_iter()
                .map(|seed| {
                    run_with_units(Layout::default(), u, seed, max_steps, |_, _| {})
                        .unwrap_or_else(|e| fail("run", e))
                })
                .collect()
        });
        let reached = runs.iter().filter(|r| r.reached_goal).count();
        let collisions: usize = runs.iter().map(|r| r.collisions).sum();
        let decisions: usize = runs.iter().map(|r| r.decisions).sum();
        let same = first.as_ref().map_or(runs.len(), |f| {
            f.iter()
                .zip(&runs)
                .filter(|(a, b)| a.configurations == b.configurations)
                .count()
        });
        println!(
            "| {unit} | {reached}/{seeds} | {collisions} | {:.1} | {same}/{seeds} |",
            decisions as f64 / seeds.max(1) as f64
        );
        first.get_or_insert(runs);
    }
}
