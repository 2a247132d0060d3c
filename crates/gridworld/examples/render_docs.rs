//! Writes the pictures of `docs/gridworld/`: each goal-seeking map with start and goal, a
//! generated floor plan, and a scripted exploration tour of it (belief over truth).
//!
//! Run with `cargo run -p appraise-gridworld --example render_docs`.

use std::path::PathBuf;

use appraise_gridworld::{
    ConfigSpace, GeneratorOptions, RasterOptions, Scene, World, WorldConfig, generate_floor_plan,
    load_floor_plan, render_png, render_svg,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let maps = root.join("configs/goal_seeking/maps");
    let out = root.join("docs/gridworld");
    std::fs::create_dir_all(&out)?;
    let sc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(maps.join("scenarios.json"))?)?;
    let common_r = sc["common"]["robot_radius"].as_f64().unwrap_or(0.35);
    let goal_r = sc["common"]["goal_radius"].as_f64().unwrap_or(0.5);
    for key in ["scenarios", "extra_scenarios"] {
        for s in sc[key].as_array().into_iter().flatten() {
            let name = s["name"].as_str().unwrap_or("map");
            let p = |k: &str| {
                [
                    s[k][0].as_f64().unwrap_or(0.0),
                    s[k][1].as_f64().unwrap_or(0.0),
                ]
            };
            let r = s["robot_radius"].as_f64().unwrap_or(common_r);
            let plan = load_floor_plan(maps.join(s["map"].as_str().unwrap_or("")))?;
            let truth = plan.rasterize(&RasterOptions::default())?;
            let scene = Scene::new()
                .truth(&truth)
                .robot(p("start"), r)
                .start(p("start"))
                .goal(p("goal"), goal_r)
                .title(format!("{name}: start and goal (robot radius {r} m)"));
            render_png(&scene, out.join(format!("{name}.png")))?;
        }
    }
    // A generated plan.
    let plan = generate_floor_plan(&GeneratorOptions::default(), 7);
    let truth = plan.rasterize(&RasterOptions::default())?;
    let title = format!(
        "generated plan (seed 7): {} rooms, {:.0} m^2",
        plan.room_num,
        plan.vertex_bbox().area()
    );
    let scene = Scene::new().truth(&truth).title(&title);
    render_png(&scene, out.join("generated_plan.png"))?;
    render_svg(&scene, out.join("generated_plan.svg"))?;
    // A scripted tour of every room, drawn over the belief map.
    let cs = ConfigSpace::new(&truth, 0.26);
    let centres: Vec<[f64; 2]> = plan
        .rooms()
        .iter()
        .map(|(_, b)| [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0])
        .collect();
    let start = cs
        .snap(centres[0])
        .map(|(x, y)| cs.spec.cell_center(x, y))
        .unwrap_or(centres[0]);
    let cfg = WorldConfig {
        max_steps: 100_000,
        ..WorldConfig::exploration()
    };
    let mut world = World::new(truth.clone(), cfg, start, None, 0)?;
    let mut planned = Vec::new();
    for c in &centres[1..] {
        if let Some(path) = cs.shortest_path(world.position(), *c) {
            for chunk in path.chunks(6).skip(1) {
                let p = world.position();
                world.step([chunk[0][0] - p[0], chunk[0][1] - p[1]]);
            }
            planned.push(path);
        }
    }
    let title = format!(
        "scripted tour: {} steps, {:.1} m, explored {:.1} % (lidar 2 m)",
        world.steps(),
        world.total_travelled(),
        100.0 * world.explored_fraction()
    );
    let scene = Scene::new()
        .truth(&truth)
        .belief(world.belief())
        .planned(planned.iter().take(2))
        .trajectory(world.trajectory())
        .start(world.start())
        .robot(world.position(), 0.2)
        .title(title);
    render_png(&scene, out.join("generated_plan_tour.png"))?;
    Ok(())
}
