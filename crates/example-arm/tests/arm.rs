//! The arm's claims, checked.

use appraise_affect::prelude::*;
use appraise_example_arm::*;

#[test]
fn the_straight_joint_space_path_runs_into_the_obstacle() {
    let layout = Layout::default();
    assert!(straight_path_collides(&layout));
    let goal = layout.inverse(layout.goal).expect("the goal is in reach");
    let ee = layout.forward(&Vector2::from(goal)).1;
    assert!((ee[0] - layout.goal[0]).abs() < 1e-9 && (ee[1] - layout.goal[1]).abs() < 1e-9);
    // The start and the goal configuration are free, and the upper arm never reaches the
    // obstacle.
    assert!(layout.clearance(&Vector2::from(layout.start)) > 0.5);
    assert!(layout.clearance(&Vector2::from(goal)) > 0.0);
    let c = layout.obstacle;
    assert!((c[0] * c[0] + c[1] * c[1]).sqrt() - layout.obstacle_radius > layout.l1);
}

#[test]
fn joint_angles_wrap_in_the_model() {
    let w = ArmWorld::new(Layout::default());
    let mut m = w.planning();
    m.theta = [std::f64::consts::PI - 0.05, 0.0];
    // A step of +0.2 rad across π lands at −π + 0.15.
    let z = m.transition(
        &Vector2::from(m.theta),
        &Vector2::new(0.5 + 0.1 / MAX_STEP, 0.5),
        &Vector2::zeros(),
    );
    assert!(
        (z[0] - (-std::f64::consts::PI + 0.15)).abs() < 1e-12,
        "{z:?}"
    );
    // Its density is that of the unwrapped step.
    let lp = m.transition_log_prob(
        &z,
        &Vector2::from(m.theta),
        &Vector2::new(0.5 + 0.1 / MAX_STEP, 0.5),
    );
    let at_mean = m.transition_log_prob(&z, &z, &Vector2::new(0.5, 0.5));
    assert!((lp - at_mean).abs() < 1e-9);
}

#[test]
fn the_joint_limit_is_a_constraint() {
    let layout = Layout::default();
    let w = ArmWorld::new(layout);
    let p = w.perception();
    let params = AppraisalParams::paper_goal_seeking();
    let mut rng = stream_rng(1, 1);
    let mut ctx = Vec::new();
    let c = |t2: f64, rng: &mut DecisionRng, ctx: &mut Vec<_>| {
        appraise_idiom::constraint(&params, &p, &Vector2::new(layout.start[0], t2), rng, ctx)
    };
    assert!(c(0.0, &mut rng, &mut ctx) > 0.99);
    assert!(c(layout.elbow_limit - 0.05, &mut rng, &mut ctx) < 0.01);
    assert!(c(-layout.elbow_limit + 0.05, &mut rng, &mut ctx) < 0.01);
}

#[test]
fn the_agent_loop_is_reproducible_on_any_number_of_threads() {
    let run_with = |threads: usize| {
        rayon_pool(threads).install(|| run(Layout::default(), 4, 6).expect("runs"))
    };
    let (one, two) = (run_with(1), run_with(2));
    assert_eq!(one.configurations, two.configurations);
    assert_eq!(one.decisions, 6);
    assert!(
        one.configurations.windows(2).any(|w| w[0] != w[1]),
        "the arm moves"
    );
}

fn rayon_pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
}

/// The claim: over 20 seeds the arm reaches the goal in at least 19, with no
/// collision. About 10 minutes on two busy cores; the example `arm` prints the same figures.
#[test]
#[ignore]
fn twenty_seeds_reach_the_goal_without_collision() {
    let runs: Vec<ArmRun> = (0..20)
        .map(|s| run(Layout::default(), s, MAX_STEPS).expect("runs"))
        .collect();
    let reached = runs.iter().filter(|r| r.reached_goal).count();
    let collisions: usize = runs.iter().map(|r| r.collisions).sum();
    assert!(reached >= 19, "reached {reached}/20");
    assert_eq!(collisions, 0);
}

#[test]
fn unit_free_measures_do_not_read_the_unit_of_theta1() {
    let mut w = ArmWorld::new(Layout::default());
    // The shipped arm: radians, one spread, the joint space as goal space.
    assert_eq!(w.units, Units::default());
    assert_eq!(w.planning().goal_space(), joint_space());
    let (a, b) = (Vector2::new(0.3, -0.2), Vector2::new(0.5, 0.1));
    let mut kl = Vec::new();
    for unit in [0.5, 1.0, 3.0] {
        w.units = Units {
            theta1: unit,
            unit_free: false,
        };
        // With the paper's measures a distance in the joint space hinges on the unit ...
        let paper = w.planning().current_state().space.distance(&a, &b);
        w.units.unit_free = true;
        let m = w.planning();
        assert_eq!(m.goal_space(), StateSpace::euclidean());
        // ... and with the unit-free ones the density of a state does not.
        let s = m.current_state();
        kl.push((paper, s.log_prob(&Vector2::from(w.theta).add_scalar(0.01))));
    }
    assert!((kl[0].0 - kl[2].0).abs() > 0.1, "{kl:?}");
    assert!(
        (kl[0].1 - kl[1].1).abs() < 1e-9 && (kl[1].1 - kl[2].1).abs() < 1e-9,
        "{kl:?}"
    );
    assert!(controller_for(Units::default()).is_ok());
}

/// Issue 36 item 2: with the unit-free measures the reach rate does not hinge on the unit of
/// θ1 (20 seeds each of 0.5, 1, 2, 3 rad within 2 of each other).
#[test]
#[ignore]
fn unit_free_reach_rate_does_not_hinge_on_the_unit_of_theta1() {
    let table: Vec<(f64, usize)> = [0.5, 1.0, 2.0, 3.0]
        .into_iter()
        .map(|theta1| {
            let units = Units {
                theta1,
                unit_free: true,
            };
            let reached = (0..20)
                .filter(|&s| {
                    run_with_units(Layout::default(), units, s, MAX_STEPS, |_, _| {})
                        .expect("runs")
                        .reached_goal
                })
                .count();
            (theta1, reached)
        })
        .collect();
    let max = table.iter().map(|t| t.1).max().unwrap();
    let min = table.iter().map(|t| t.1).min().unwrap();
    assert!(max - min <= 2 && min >= 18, "{table:?}");
}
