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
        "/../../configs/goal_seeking/maps/"
    );
    let plan = load_floor_plan(format!("{root}{name}.json")).expect("map");
    let grid = plan.rasterize(&RasterOptions::default()).expect("raster");
    let mut settings = NavSettings::paper_goal_seeking();
    if let appraise_affect::ControllerSpec::AffectiveResponses(r) = &mut settings.controller {
        if std::env::var("INFORMATIVE").is_ok() {
            r.backtracking_target = appraise_affect::BacktrackingTarget::Informative;
        }
        if let Ok(v) = std::env::var("PZILIM") {
            r.p_z_i_lim = v.parse().unwrap();
        }
        if let Ok(v) = std::env::var("PMINBT") {
            r.p_min_backtracking = v.parse().unwrap();
        }
        if let Ok(v) = std::env::var("CONSUME") {
            r.path_consumption = serde_json::from_str(&format!("\"{v}\"")).unwrap();
        }
    }
    if std::env::var("PRODUCT_LOG").is_ok() {
        settings.appraisal.log_space_conjunctions = false;
    }
    if let Ok(v) = std::env::var("GATE") {
        settings.appraisal.gate_tolerance = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("EPOCHS") {
        settings.svi.epochs = v.parse().unwrap();
    }
    if let Ok(v) = std::env::var("LR") {
        settings.svi.initial_lr = v.parse().unwrap();
    }
    let mut world = World::new(grid, settings.world_config(), start, Some(goal), seed).unwrap();
    let mut controller = settings.controller.build::<2, 2>().unwrap();
    let out = run_episode(&mut world, &settings, controller.as_mut(), seed, |r| {
        if std::env::var("DEBUG_AT")
            .ok()
            .and_then(|v| v.parse::<usize>().ok())
            == Some(r.step)
        {
            let b = r.world.belief();
            for p in [
                [5.5, 11.0],
                [4.5, 10.5],
                [3.5, 10.0],
                [4.0, 12.5],
                [3.0, 12.5],
            ] {
                let mut n_unknown = 0;
                for k in 0..360 {
                    let mut seen = false;
                    appraise_gridworld::traverse_ray(
                        &b.spec,
                        p,
                        (k as f64).to_radians(),
                        4.0,
                        |ix, iy, _| {
                            let v = b.get_i64(ix, iy);
                            if v >= 1.0 {
                                return false;
                            }
                            if v > 0.0 {
                                seen = true;
                                return false;
                            }
                            true
                        },
                    );
                    n_unknown += usize::from(seen);
                }
                eprintln!("from {p:?}: {n_unknown}/360 beams reach unknown cells within 4 m");
            }
        }
        if std::env::var("VERBOSE").is_ok() {
            let rec = &r.decision.record;
            let ms: Vec<String> = rec
                .mechanisms
                .iter()
                .map(|m| {
                    format!(
                        "{}(ac {:.2} d {:.3} p {:.2} i {:.1e})",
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
    let scene = appraise_gridworld::render::Scene::new()
        .truth(world.truth())
        .belief(world.belief())
        .trajectory(world.trajectory())
        .start(start)
        .goal(goal, 0.5)
        .robot(world.position(), 0.35)
        .title(format!("{name} seed {seed}"));
    appraise_gridworld::render::render_png(&scene, format!("/tmp/{name}-{seed}.png")).unwrap();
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
