//! The freespace-replanning baseline (issue 33) on the paper's three traps: it reaches the goal
//! and never collides, at both steps; `maps shortest`'s omniscient length is below its distance.

use appraise_experiments::config::load_goal_search;
use appraise_experiments::freespace::run_freespace;
use appraise_gridworld::{World, shortest_path_length};
use std::path::PathBuf;

#[test]
fn freespace_planner_reaches_the_goal_on_the_three_traps_without_collisions() {
    for name in ["freespace-0.5.json", "freespace.json"] {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../configs/goal_seeking")
            .join(name);
        let (cfg, origin) = load_goal_search(Some(&path)).expect("config");
        let planner = cfg.planner.clone().expect("a planner config");
        for s in &cfg.scenarios {
            let grid = origin.load_map(&s.map, cfg.meter2pixel).expect("map");
            let settings = cfg.scenario_settings(s);
            let shortest =
                shortest_path_length(&grid, s.start, s.goal, settings.robot.radius).expect("a way");
            let mut world =
                World::new(grid, settings.world_config(), s.start, Some(s.goal), 1).expect("world");
            let out = run_freespace(&mut world, &settings, &planner);
            assert!(out.reached_goal, "{name} {}: not reached", s.name);
            assert_eq!(out.collisions, 0, "{name} {}", s.name);
            assert!(out.steps < settings.t_max);
            // The omniscient path is shorter (to the goal itself, not its zone's edge).
            assert!(
                shortest - settings.goal_radius <= out.travelled + 1e-9,
                "{name} {}: {shortest} vs {}",
                s.name,
                out.travelled
            );
        }
    }
}
