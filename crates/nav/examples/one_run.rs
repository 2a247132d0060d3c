//! Run one goal-seeking episode on a map of the paper: `cargo run --release -p appraise-nav --example one_run -- C_shape 1`.
use appraise_gridworld::{RasterOptions, World, load_floor_plan};
use appraise_nav::{NavSettings, run_episode};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("C_shape");
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let (start, goal) = match name {
        "C_shape" => ([4.0, 12.0], [16.28, 7.04]),
        "double_U_shape" => ([11.0, 3.0], [11.04, 12.04]),
        _ => ([3.0, 6.0], [14.56, 7.04]),
    };
    let root = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/maps/goal_seeking/"
    );
    let plan = load_floor_plan(format!("{root}{name}.json")).expect("map");
    let grid = plan.rasterize(&RasterOptions::default()).expect("raster");
    let settings = NavSettings::paper_goal_seeking();
    let mut world = World::new(grid, settings.world_config(), start, Some(goal), seed).unwrap();
    let mut controller = settings.controller.build::<2, 2>().unwrap();
    let out = run_episode(&mut world, &settings, controller.as_mut(), seed, |r| {
        if std::env::var("VERBOSE").is_ok() {
            let rec = &r.decision.record;
            let ms: Vec<String> = rec
                .mechanisms
                .iter()
                .map(|m| {
                    format!(
                        "{}(ac {:.2} d {:.3} p {:.2} i {:.4})",
                        m.name,
                        m.expected.accumulated_constraints,
                        m.expected.desirability,
                        m.expected.progress,
                        m.expected.information_gain
                    )
                })
                .collect();
            eprintln!(
                "{} pos [{:.2},{:.2}] alg {:?} chosen {} act [{:.2},{:.2}] path {:?} imp {:?} | {}",
                r.step,
                r.position[0],
                r.position[1],
                rec.algorithms,
                rec.chosen,
                rec.action[0],
                rec.action[1],
                rec.backtracking_path,
                rec.impasses
                    .iter()
                    .map(|i| format!("{:?}", i))
                    .collect::<Vec<_>>(),
                ms.join(" ")
            );
        } else if r.step % 20 == 0 {
            eprintln!(
                "step {} pos {:?} {} {:?} {:.1} ms",
                r.step,
                r.position,
                r.decision.record.chosen,
                r.decision.record.algorithms,
                r.decision_time.as_secs_f64() * 1e3
            );
        }
    });
    let mut ms: Vec<f64> = out.trajectory.iter().map(|s| s.decision_ms).collect();
    ms.sort_by(f64::total_cmp);
    println!(
        "{name} seed {seed}: reached {} steps {} travelled {:.2} collisions {} median decision {:.1} ms wall {:.1}s",
        out.reached_goal,
        out.steps,
        out.travelled,
        out.collisions,
        ms.get(ms.len() / 2).copied().unwrap_or(0.0),
        out.wall_time_s
    );
}
