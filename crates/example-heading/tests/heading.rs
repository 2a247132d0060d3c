//! The unicycle's claims, checked.

use appraise_affect::prelude::*;
use appraise_example_heading::*;

#[test]
fn the_goal_coordinates_are_the_position_whatever_the_heading_unit() {
    for unit in [0.5, 1.0, 3.0] {
        let w = HeadingWorld::new(Layout::default(), unit);
        let m = w.planning();
        let (a, b) = (Vector3::new(1.0, 2.0, 0.3), Vector3::new(1.0, 2.0, -2.9));
        let gs = m.goal_space();
        assert_eq!(
            gs.distance(&m.goal_coordinates(&a), &m.goal_coordinates(&b)),
            0.0
        );
        // On the state the two headings are 3.2 rad apart, wrapped: 2π − 3.2 = 3.08 rad.
        let d = m.current_state().space.distance(&a, &b);
        assert!(
            (d - (std::f64::consts::TAU - 3.2) / unit).abs() < 1e-9,
            "{d}"
        );
    }
}

#[test]
fn the_unicycle_drives_along_its_heading_and_turns() {
    let w = HeadingWorld::new(Layout::default(), 1.0);
    let m = w.planning();
    // Full speed ahead, no turn: 1 m along +x.
    let z = m.transition(
        &Vector3::new(0.0, 0.0, 0.0),
        &Vector2::new(1.0, 0.5),
        &Vector3::zeros(),
    );
    assert!(
        (z - Vector3::new(MAX_SPEED, 0.0, 0.0)).norm() < 1e-12,
        "{z:?}"
    );
    // Facing +y, turning left by the full turn: the heading grows by MAX_TURN.
    let h = std::f64::consts::FRAC_PI_2;
    let z = m.transition(
        &Vector3::new(0.0, 0.0, h),
        &Vector2::new(0.5, 1.0),
        &Vector3::zeros(),
    );
    assert!((z[2] - (h + MAX_TURN)).abs() < 1e-12);
    assert!(z[0].abs() < 1e-12 && z[1].abs() < 1e-12);
}

#[test]
fn the_walls_stop_the_robot_and_the_sensor_maps_them() {
    let mut w = HeadingWorld::new(Layout::default(), 1.0);
    // Straight at the U's bottom (x = 3, radius 0.35): stopped before x = 2.65.
    for _ in 0..5 {
        w.step(&Vector2::new(MAX_SPEED, 0.0));
    }
    assert!(w.state[0] < 2.65 && w.state[0] > 2.4, "{:?}", w.state);
    assert!(w.collisions > 0);
    // The bottom wall ahead is mapped as occupied.
    let p = range_perception(&w.map, w.layout.radius);
    let mut rng = stream_rng(1, 1);
    let hit = p.sample_memory(&0, &Vector3::from(w.state), &mut rng);
    let hit = hit.expect("the wall ahead is known");
    assert!((hit[0] - 3.0).abs() < 0.2, "{hit:?}");
}

#[test]
fn a_bad_response_config_is_an_error_not_a_panic() {
    let bad = ResponseConfig {
        consume_within_spread: Some(-1.0),
        ..response_config()
    };
    match controller_with(bad) {
        Err(AgentError::Config(e)) => assert_eq!(e.field, "consume_within_spread"),
        other => panic!("expected a config error, got {:?}", other.map(|_| ())),
    }
}

#[test]
fn a_short_run_moves_without_collision_and_is_reproducible() {
    let a = run(1.0, 3, 8).expect("runs");
    let b = run(1.0, 3, 8).expect("runs");
    assert_eq!(a.states, b.states);
    assert_eq!(a.decisions, 8);
    assert_eq!(a.collisions, 0);
    let first = a.states[0];
    let moved = a
        .states
        .iter()
        .map(|s| (s[0] - first[0]).hypot(s[1] - first[1]))
        .fold(0.0, f64::max);
    assert!(moved > 0.5, "the robot drives: {moved} m");
}

fn reached(unit: f64, seeds: u64) -> usize {
    (0..seeds)
        .filter(|&s| run(unit, s, MAX_STEPS).expect("runs").reached_goal)
        .count()
}

/// The target: at least 19 of 20 seeds reach the goal for every heading unit in
/// 0.5-3. Not met yet (README.md has the measured table); about 20 minutes on two cores.
#[test]
#[ignore]
fn nineteen_of_twenty_seeds_reach_the_goal_for_every_heading_unit() {
    let table: Vec<(f64, usize)> = [0.5, 1.0, 1.5, 2.0, 3.0]
        .into_iter()
        .map(|u| (u, reached(u, 20)))
        .collect();
    assert!(table.iter().all(|&(_, r)| r >= 19), "{table:?}");
}

/// Item 3 of issue 36: the reach rate does not hinge on the heading's unit (the largest and
/// smallest of 20 seeds within 2 of each other over units 0.5, 1, 2, 3).
#[test]
#[ignore]
fn reach_rate_does_not_hinge_on_the_heading_unit() {
    let table: Vec<(f64, usize)> = [0.5, 1.0, 2.0, 3.0]
        .into_iter()
        .map(|u| (u, reached(u, 20)))
        .collect();
    let max = table.iter().map(|t| t.1).max().unwrap();
    let min = table.iter().map(|t| t.1).min().unwrap();
    assert!(max - min <= 2, "{table:?}");
}

#[test]
fn the_agent_loop_reports_truncation_impasses_and_time_per_algorithm() {
    let mut world = HeadingWorld::new(Layout::default(), 1.0);
    let mut ctrl = controller_with(response_config()).expect("a valid config");
    let out = run_agent(&mut world, &mut ctrl, &agent_config(6), 5, |_, _| {}).expect("runs");
    // Six decisions and no goal: cut short by the budget (Gymnasium's `truncated`).
    assert_eq!(out.steps, 6);
    assert!(out.truncated && !out.reached_goal);
    let timed: f64 = out.decision_seconds.values().sum();
    assert!(timed > 0.0 && timed <= out.wall_time.as_secs_f64());
    let counted: usize = out.impasses.values().sum();
    assert!(counted <= 6 * 2, "{:?}", out.impasses);
    // Environment::reset(seed) puts the robot back at the start.
    Environment::reset(&mut world, 9);
    assert_eq!(world.state, Layout::default().start);
}

#[test]
fn the_geodesic_goal_distance_goes_around_the_u() {
    let mut w = HeadingWorld::new(Layout::default(), 1.0);
    // Off by default: the paper's desirability.
    assert!(
        w.planning()
            .goal_distance(&Vector3::<f64>::zeros())
            .is_none()
    );
    w.geodesic = true;
    let m = w.planning();
    // From the start the line to the goal is 6 m; the way runs out of the U's mouth at x = −1
    // and round a side at y = ±2.5, 0.45 m clear of the walls: the taut string is
    // √(1² + 2.95²) + 4.45 + √(2.55² + 2.95²) ≈ 11.5 m.
    let d = m.goal_distance(&Vector3::new(0.0, 0.0, 0.0)).unwrap();
    assert!(d > 11.4 && d < 14.0, "{d}");
    // Towards the mouth the way gets shorter, towards the bottom longer, whatever the heading.
    let mouth = m.goal_distance(&Vector3::new(-0.5, 0.0, 2.0)).unwrap();
    let bottom = m.goal_distance(&Vector3::new(1.5, 0.0, -1.0)).unwrap();
    assert!(mouth < d && bottom > d, "{mouth} {d} {bottom}");
}

fn reached_geodesic(unit: f64, seeds: u64) -> usize {
    (0..seeds)
        .filter(|&s| {
            let mut world = HeadingWorld::new(Layout::default(), unit);
            world.geodesic = true;
            run_in(world, response_config(), s, MAX_STEPS)
                .expect("runs")
                .reached_goal
        })
        .count()
}

/// Issue 36's target with the geodesic goal distance (`HeadingWorld::geodesic`): at least 19
/// of 20 seeds reach the goal for every heading unit of 0.5, 1, 2 and 3.
#[test]
#[ignore]
fn with_the_way_around_the_walls_nineteen_of_twenty_reach_the_goal_for_every_unit() {
    let table: Vec<(f64, usize)> = [0.5, 1.0, 2.0, 3.0]
        .into_iter()
        .map(|u| (u, reached_geodesic(u, 20)))
        .collect();
    assert!(table.iter().all(|&(_, r)| r >= 19), "{table:?}");
}
