//! Diagnostic: one exploration episode on generated plan `k` with settings from a JSON file
//! (a `NavSettings` object): `cargo run --release -p appraise-nav --example explore_one -- SETTINGS.json K [VERBOSE]`.
use appraise_gridworld::{RasterOptions, World, generate_plan_set};
use appraise_nav::{NavSettings, run_episode};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let settings: NavSettings =
        serde_json::from_str(&std::fs::read_to_string(&args[1]).unwrap()).unwrap();
    let k: usize = args[2].parse().unwrap();
    let verbose = args.len() > 3;
    let plan = generate_plan_set(k + 1, 2023).pop().unwrap();
    let grid = plan.rasterize(&RasterOptions::default()).unwrap();
    let mut world = World::new(grid, settings.world_config(), [-1e9, -1e9], None, 5).unwrap();
    let mut controller = settings.controller.build::<2, 2>().unwrap();
    let out = run_episode(&mut world, &settings, controller.as_mut(), 5, |r| {
        if verbose {
            let rec = &r.decision.record;
            let ms: Vec<String> = rec
                .mechanisms
                .iter()
                .map(|m| {
                    format!(
                        "{}(ac {:.2} p {:.2} i {:.1e})",
                        m.name,
                        m.expected.accumulated_constraints,
                        m.expected.progress,
                        m.expected.information_gain
                    )
                })
                .collect();
            eprintln!(
                "{} [{:.2},{:.2}] {:?} {} act [{:.2},{:.2}] | {}",
                r.step,
                r.position[0],
                r.position[1],
                rec.algorithms,
                rec.chosen,
                rec.action[0],
                rec.action[1],
                ms.join(" ")
            );
        }
    });
    println!(
        "explored {:.1} % in {} steps, {} collisions",
        100.0 * out.explored,
        out.steps,
        out.collisions
    );
}
