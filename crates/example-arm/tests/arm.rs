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
