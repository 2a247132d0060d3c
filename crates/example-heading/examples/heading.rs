//! The unicycle over seeds and heading units: how many runs reach the goal, collisions, mean
//! decisions, A3 fallbacks to CA.
//!
//! Run: `cargo run --release -p appraise-example-heading --example heading -- [--seeds 20]
//! [--units 0.5,1,1.5,2,3] [--max-steps N] [--paper-metric] [--geodesic]` (`--paper-metric`: the
//! distances on the state and no spread rule, for comparison; `--geodesic`: the goal's
//! desirability on the way around the known walls, [`HeadingWorld::geodesic`]).

use appraise_affect::prelude::*;
use appraise_affect::{BacktrackingTarget, Metric};
use appraise_example_heading::{HeadingWorld, Layout, MAX_STEPS, response_config, run_in};
use appraise_example_support::{Flags, fail, mechanism_summary};

fn main() {
    let flags = Flags::from_env();
    let seeds: u64 = flags.parsed("--seeds", 20);
    let max_steps: usize = flags.parsed("--max-steps", MAX_STEPS);
    let units: Vec<f64> = flags
        .list("--units")
        .unwrap_or_else(|| vec![0.5, 1.0, 1.5, 2.0, 3.0]);
    let geodesic = flags.has("--geodesic");
    let mut config = if flags.has("--paper-metric") {
        ResponseConfig {
            metric: Metric::State,
            consume_within_spread: None,
            ..response_config()
        }
    } else {
        response_config()
    };
    if let Some(t) = flags.value("--target") {
        config.backtracking_target = match t {
            "random_leaf" => BacktrackingTarget::RandomLeaf,
            "informative" => BacktrackingTarget::Informative,
            "obtainable" => BacktrackingTarget::Obtainable,
            "reappraised" => BacktrackingTarget::Reappraised,
            other => fail("--target", format!("unknown backtracking target `{other}`")),
        };
    }
    if let Some(k) = flags.value("--spread") {
        config.consume_within_spread = match k {
            "off" => None,
            k => Some(
                k.parse()
                    .unwrap_or_else(|e| fail("--spread", format!("{e}"))),
            ),
        };
    }
    if flags.has("--verbose") {
        let unit = units[0];
        let mut world = appraise_example_heading::HeadingWorld::new(Layout::default(), unit);
        let mut ctrl = appraise_example_heading::controller_with(config.clone())
            .unwrap_or_else(|e| fail("controller", e.to_string()));
        let out = run_agent(
            &mut world,
            &mut ctrl,
            &appraise_example_heading::agent_config(max_steps),
            0,
            |w, s| {
                let r = &s.decision.record;
                println!(
                    "{} at ({:.2},{:.2},{:.2}) {:?} -> {} a=({:.2},{:.2}) path {:?} {}",
                    s.step,
                    w.state[0],
                    w.state[1],
                    w.state[2],
                    r.algorithms,
                    r.chosen,
                    s.decision.action[0],
                    s.decision.action[1],
                    r.backtracking_path,
                    mechanism_summary(r)
                );
            },
        )
        .unwrap_or_else(|e| fail("run", e.to_string()));
        println!("reached {}", out.reached_goal);
        return;
    }
    println!("| heading unit (rad) | reached | collisions | mean decisions | A3 fallbacks |");
    println!("|---|---|---|---|---|");
    for unit in units {
        let mut reached = 0;
        let (mut collisions, mut decisions, mut fallbacks) = (0, 0, 0);
        for seed in 0..seeds {
            let mut world = HeadingWorld::new(Layout::default(), unit);
            world.geodesic = geodesic;
            let r = run_in(world, config.clone(), seed, max_steps)
                .unwrap_or_else(|e| fail("run", e.to_string()));
            reached += usize::from(r.reached_goal);
            collisions += r.collisions;
            decisions += r.decisions;
            fallbacks += r.a3_fallbacks;
        }
        println!(
            "| {unit} | {reached}/{seeds} | {collisions} | {:.1} | {fallbacks} |",
            decisions as f64 / seeds as f64
        );
    }
}
