//! Whole fits: exact gradients of the attention loss, goal reaching, walls, reproducibility,
//! configuration errors and warm starts.

use crate::*;
use appraise_idiom::toy::{Segment, SegmentWorld};
use appraise_idiom::{
    AppraisalParams, AttentionMechanism, DecisionModel, GaussianPointModel, IsoGaussian,
    StandardMechanism, Target, stream_rng, target_for,
};
use nalgebra::Vector2;

fn robot_at(x: f64, y: f64) -> GaussianPointModel<2> {
    GaussianPointModel::from_three_sigma(Vector2::new(x, y), 0.2, 0.2, Vector2::new(2.0, 2.0))
}

/// Goal seeking in open space, as in the crate example: the robot at the origin, no walls.
struct OpenSpace {
    robot: GaussianPointModel<2>,
    world: SegmentWorld,
    params: AppraisalParams,
}

impl OpenSpace {
    fn new() -> Self {
        Self {
            robot: robot_at(0.0, 0.0),
            world: SegmentWorld::paper_like(vec![]),
            params: AppraisalParams::paper_goal_seeking(),
        }
    }

    /// The decision model at the start, without past states.
    fn decision(&self) -> DecisionModel<'_, GaussianPointModel<2>, SegmentWorld, 2, 2> {
        DecisionModel {
            planning: &self.robot,
            perception: &self.world,
            params: &self.params,
            past_states: &[],
        }
    }
}

/// The largest first-step displacement 30 clipped-Adam steps can reach from Beta(500, 500).
fn max_paper_step() -> f64 {
    let lrd = 0.2f64.powf(1.0 / 30.0);
    let s: f64 = (0..30).map(|t| 0.05 * lrd.powi(t)).sum();
    s.tanh()
}

/// Exact forward-mode gradients of the attention loss against central differences, for each
/// mechanism, near a known wall and an unknown one (so constraints and information gain vary).
#[test]
fn attention_gradients_match_central_finite_differences() {
    let robot = robot_at(0.0, 0.0);
    let world = SegmentWorld::paper_like(vec![
        Segment {
            a: [1.2, -3.0],
            b: [1.2, 3.0],
            p: 1.0,
        },
        Segment {
            a: [-3.0, 2.5],
            b: [3.0, 2.5],
            p: 0.5,
        },
    ]);
    let params = AppraisalParams::paper_goal_seeking();
    let past = [
        IsoGaussian::new(Vector2::new(-0.5, 0.0), 0.2 / 3.0),
        IsoGaussian::new(Vector2::new(-1.0, 0.1), 0.2 / 3.0),
    ];
    let decision = DecisionModel {
        planning: &robot,
        perception: &world,
        params: &params,
        past_states: &past,
    };
    let target = Target::with_baseline(IsoGaussian::new(Vector2::new(0.0, 2.0), 0.5 / 3.0), 150.0);
    let mechs: Vec<Box<dyn AttentionMechanism<2>>> = vec![
        Box::new(StandardMechanism::constraint_avoidance()),
        Box::new(StandardMechanism::state_reach(target)),
        Box::new(StandardMechanism::state_reach_with_progress(target)),
        Box::new(StandardMechanism::explore()),
        Box::new(StandardMechanism::explore_with_progress()),
        Box::new(StandardMechanism::active_knowledge_search()),
    ];
    let start = Vector2::new(0.01, -0.02);
    let eps = [Vector2::new(0.3, -0.2), Vector2::new(-0.1, 0.4)];
    // Plans: one ending near the wall (constraints active), one in the open (gate open).
    let plans = [
        [Vector2::new(0.72, 0.55), Vector2::new(0.7, 0.5)],
        [Vector2::new(0.45, 0.8), Vector2::new(0.5, 0.78)],
    ];
    let mut checked = 0;
    for mech in &mechs {
        for plan in &plans {
            let rng0 = stream_rng(42, 7);
            let (loss, grad) = attention_loss_gradient(
                &decision,
                mech.as_ref(),
                &start,
                plan,
                &eps,
                &mut rng0.clone(),
            )
            .unwrap();
            assert!(loss.is_finite());
            let h = 1e-6;
            for j in 0..4 {
                let mut p = *plan;
                p[j / 2][j % 2] += h;
                let (lp, _) = attention_loss_gradient(
                    &decision,
                    mech.as_ref(),
                    &start,
                    &p,
                    &eps,
                    &mut rng0.clone(),
                )
                .unwrap();
                let mut m = *plan;
                m[j / 2][j % 2] -= h;
                let (lm, _) = attention_loss_gradient(
                    &decision,
                    mech.as_ref(),
                    &start,
                    &m,
                    &eps,
                    &mut rng0.clone(),
                )
                .unwrap();
                let fd = (lp - lm) / (2.0 * h);
                assert!(
                    (grad[j] - fd).abs() <= 1e-4 * fd.abs().max(1.0),
                    "{} plan {plan:?} dim {j}: exact {} vs fd {fd}",
                    mech.name(),
                    grad[j]
                );
                if grad[j].abs() > 1e-3 {
                    checked += 1;
                }
            }
        }
    }
    assert!(
        checked > 10,
        "too few non-trivial gradients were checked ({checked})"
    );
}

#[test]
fn state_reach_moves_towards_a_free_goal_by_close_to_the_maximum_step() {
    let space = OpenSpace::new();
    let decision = space.decision();
    for (seed, goal) in [
        (1u64, Vector2::new(4.0, 0.0)),
        (2, Vector2::new(-3.0, -3.0)),
        (3, Vector2::new(0.0, 5.0)),
    ] {
        let mut rng = stream_rng(seed, 0);
        let target = target_for(&space.robot, IsoGaussian::new(goal, 0.5 / 3.0), &mut rng);
        let eval = Svi::new(&decision, &StandardMechanism::state_reach(target))
            .config(SviConfig::paper())
            .run(&mut rng)
            .unwrap();
        let a = eval.action_plan[0];
        let dir = goal.normalize();
        let along = a.dot(&dir);
        let across = (a - dir * along).norm();
        // Per axis the reachable maximum is max_paper_step(); towards a diagonal goal both axes move.
        let max_along = max_paper_step()
            * if goal.x != 0.0 && goal.y != 0.0 {
                2f64.sqrt()
            } else {
                1.0
            };
        assert!(
            along > 0.75 * max_along,
            "goal {goal:?}: step {a:?} (max {max_along})"
        );
        assert!(across < 0.15, "goal {goal:?}: step {a:?} strays sideways");
        assert!(eval.expected.accumulated_constraints > 0.99);
    }
}

#[test]
fn state_reach_stops_short_of_a_wall_on_the_direct_way() {
    // The goal is 3 m to the right behind a known wall at x = 0.9; the robot (radius 0.35)
    // must not plan into it.
    let robot = robot_at(0.0, 0.0);
    let params = AppraisalParams::paper_goal_seeking();
    // StateReach towards (3, 0) in `world`, with the same seed: the evaluation and the mean
    // final x of its posterior trajectories.
    let reach_right = |world: &SegmentWorld| {
        let decision = DecisionModel {
            planning: &robot,
            perception: world,
            params: &params,
            past_states: &[],
        };
        let mut rng = stream_rng(5, 0);
        let target = target_for(
            &robot,
            IsoGaussian::new(Vector2::new(3.0, 0.0), 0.5 / 3.0),
            &mut rng,
        );
        let eval = Svi::new(&decision, &StandardMechanism::state_reach(target))
            .config(SviConfig::paper())
            .run(&mut rng)
            .unwrap();
        let final_x = eval
            .trajectories
            .iter()
            .map(|t| t.last().unwrap().x)
            .sum::<f64>()
            / eval.trajectories.len() as f64;
        (eval, final_x)
    };
    let wall = SegmentWorld::paper_like(vec![Segment {
        a: [0.9, -4.0],
        b: [0.9, 4.0],
        p: 1.0,
    }]);
    let (eval, final_x) = reach_right(&wall);
    assert!(
        final_x < 0.9 - 0.35,
        "planned into the wall: mean final x {final_x}"
    );
    // It ends at the safety margin, where the noisy readings of a few beams dip below d_min:
    // a plan through the wall would have P(z_Ac = 1) near 0.
    assert!(
        eval.expected.accumulated_constraints > 0.5,
        "{:?}",
        eval.expected
    );
    // ... and it still moves towards the goal rather than away.
    assert!(eval.action_plan[0].x > 0.0, "{:?}", eval.action_plan[0]);
    // Without the wall the same plan goes further.
    let (_, free_x) = reach_right(&SegmentWorld::paper_like(vec![]));
    assert!(
        free_x > final_x + 0.2,
        "wall made no difference: {free_x} vs {final_x}"
    );
}

#[test]
fn loss_decreases_and_runs_are_reproducible_for_every_guide_and_mixtures() {
    let space = OpenSpace::new();
    let decision = space.decision();
    let target = Target::with_baseline(IsoGaussian::new(Vector2::new(3.0, 1.0), 0.5 / 3.0), 400.0);
    let sr = StandardMechanism::state_reach(target);
    for (guide, k) in [
        (GuideFamily::paper(), 1),
        (
            GuideFamily::LogitNormal {
                init_concentration: 500.0,
            },
            1,
        ),
        (GuideFamily::paper(), 3),
    ] {
        let cfg = SviConfig {
            guide,
            mixture_components: k,
            ..SviConfig::paper()
        };
        let run = || {
            let mut trace = LossTrace::default();
            let e = Svi::new(&decision, &sr)
                .config(cfg.clone())
                .observe(&mut trace)
                .run(&mut stream_rng(8, 8))
                .unwrap();
            (e, trace)
        };
        let (a, trace) = run();
        let (b, _) = run();
        assert_eq!(a.action_plan, b.action_plan, "same seed, same plan");
        assert_eq!(a.expected, b.expected);
        let first: f64 = trace.losses[..5].iter().sum::<f64>() / 5.0;
        let last: f64 = trace.losses[25..].iter().sum::<f64>() / 5.0;
        assert!(
            last < first,
            "{guide:?} k={k}: loss did not decrease ({first} -> {last})"
        );
        assert_eq!(a.component_weights.len(), k);
        assert!((a.component_weights.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(
            a.action_plan[0].x > 0.3,
            "{guide:?} k={k}: {:?}",
            a.action_plan[0]
        );
    }
}

#[test]
fn invalid_configuration_is_an_error_naming_the_field() {
    let space = OpenSpace::new();
    let decision = space.decision();
    let ca = StandardMechanism::constraint_avoidance();
    let cfg = SviConfig {
        horizon: 9,
        ..SviConfig::paper()
    };
    let err = Svi::new(&decision, &ca)
        .config(cfg)
        .run(&mut stream_rng(0, 0))
        .unwrap_err();
    assert!(err.to_string().contains("horizon"), "{err}");
    let cfg = SviConfig {
        posterior_samples: 0,
        ..SviConfig::paper()
    };
    assert!(
        Svi::new(&decision, &ca)
            .config(cfg)
            .run(&mut stream_rng(0, 0))
            .unwrap_err()
            .to_string()
            .contains("posterior_samples")
    );
}

#[test]
fn warm_start_shifts_the_previous_guide_by_one_step_and_runs_its_own_epochs() {
    let space = OpenSpace::new();
    let decision = space.decision();
    let mut rng = stream_rng(1, 0);
    let goal = target_for(
        &space.robot,
        IsoGaussian::new(Vector2::new(3.0, 0.0), 0.5 / 3.0),
        &mut rng,
    );
    let sr = StandardMechanism::state_reach(goal);
    let cold = Svi::new(&decision, &sr).run(&mut stream_rng(2, 2)).unwrap();
    assert!(!cold.warm_started);
    assert_eq!(cold.guide.len(), 2 * 2 * 2 + 1);
    // A previous guide whose two steps differ: step 0 = (a, b), step 1 = (c, d) per dimension.
    let prev: Vec<f64> = vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 0.0];
    // Without the option the previous guide is ignored: the same fit as a cold start.
    let ignored = Svi::new(&decision, &sr)
        .warm_start_from(&prev)
        .run(&mut stream_rng(2, 2))
        .unwrap();
    assert!(!ignored.warm_started);
    assert_eq!(ignored.guide, cold.guide);
    // With it and 0 warm epochs the fit is the shifted guide itself: step 0 <- step 1,
    // step 1 <- step 1.
    let warm0 = SviConfig {
        warm_start: Some(WarmStart {
            epochs: 0,
            reset_concentration: false,
        }),
        ..SviConfig::paper()
    };
    let e = Svi::new(&decision, &sr)
        .config(warm0.clone())
        .warm_start_from(&prev)
        .run(&mut stream_rng(2, 2))
        .unwrap();
    assert!(e.warm_started);
    assert_eq!(e.guide, vec![5.0, 6.0, 7.0, 8.0, 5.0, 6.0, 7.0, 8.0, 0.0]);
    // A guide of another layout starts cold (with the configuration's own epochs).
    let mut trace = LossTrace::default();
    let other = Svi::new(&decision, &sr)
        .config(warm0)
        .warm_start_from(&prev[..4])
        .observe(&mut trace)
        .run(&mut stream_rng(2, 2))
        .unwrap();
    assert!(!other.warm_started);
    assert_eq!(trace.losses.len(), 30);
    // A warm start from the cold fit runs the warm epochs and moves on towards the goal.
    let warm = SviConfig {
        warm_start: Some(WarmStart {
            epochs: 12,
            reset_concentration: false,
        }),
        ..SviConfig::paper()
    };
    let mut trace = LossTrace::default();
    let next = Svi::new(&decision, &sr)
        .config(warm)
        .warm_start_from(&cold.guide)
        .observe(&mut trace)
        .run(&mut stream_rng(3, 3))
        .unwrap();
    assert!(next.warm_started);
    assert_eq!(trace.losses.len(), 12);
    assert!(
        next.action_plan[0].x > cold.action_plan[0].x,
        "{:?} after {:?}",
        next.action_plan[0],
        cold.action_plan[0]
    );
}

#[test]
fn warm_start_with_reset_concentration_keeps_the_mean_at_the_initial_concentration() {
    let space = OpenSpace::new();
    let decision = space.decision();
    let ca = StandardMechanism::constraint_avoidance();
    // Step 1 of the previous guide: Beta(3000, 1000) in x, Beta(20, 60) in y.
    let prev: Vec<f64> = [1.0, 1.0, 1.0, 1.0, 3000.0, 1000.0, 20.0, 60.0]
        .iter()
        .map(|v: &f64| v.ln())
        .chain([0.0])
        .collect();
    for (reset, expect) in [
        (false, [3000.0, 1000.0, 20.0, 60.0]),
        (true, [750.0, 250.0, 250.0, 750.0]),
    ] {
        let cfg = SviConfig {
            warm_start: Some(WarmStart {
                epochs: 0,
                reset_concentration: reset,
            }),
            ..SviConfig::paper()
        };
        let e = Svi::new(&decision, &ca)
            .config(cfg)
            .warm_start_from(&prev)
            .run(&mut stream_rng(4, 4))
            .unwrap();
        for h in 0..2 {
            for (k, want) in expect.iter().enumerate() {
                let got = e.guide[4 * h + k].exp();
                assert!(
                    (got - want).abs() < 1e-9 * want,
                    "reset {reset}: {got} vs {want}"
                );
            }
        }
    }
    // The logit-normal keeps its location and resets its scale.
    let ln = GuideFamily::LogitNormal {
        init_concentration: 500.0,
    };
    let init = LogitNormalFamily {
        init_concentration: 500.0,
    }
    .init();
    assert_eq!(ln.recentred([0.7, 3.0]), [0.7, init[1]]);
}

/// Anytime inference: a deadline already passed runs no epoch and evaluates the initial guide
/// (as a fit of 0 epochs does, same random stream); a deadline never reached changes nothing, bit
/// for bit.
#[test]
fn a_deadline_stops_the_fit_and_one_never_reached_changes_nothing() {
    use std::time::{Duration, Instant};
    let space = OpenSpace::new();
    let decision = space.decision();
    let mut rng = stream_rng(7, 0);
    let target = target_for(
        &space.robot,
        IsoGaussian::new(Vector2::new(4.0, 0.0), 0.5 / 3.0),
        &mut rng,
    );
    let sr = StandardMechanism::state_reach(target);
    let run = |deadline: Option<Instant>, epochs: usize, trace: &mut LossTrace| {
        let mut rng = stream_rng(8, 0);
        let svi = Svi::new(&decision, &sr).epochs(epochs).observe(trace);
        match deadline {
            Some(d) => svi.deadline(d),
            None => svi,
        }
        .run(&mut rng)
        .unwrap()
    };
    let (mut full_trace, mut late_trace, mut tiny_trace) = Default::default();
    let full = run(None, 30, &mut full_trace);
    let late = run(
        Some(Instant::now() + Duration::from_secs(3600)),
        30,
        &mut late_trace,
    );
    assert_eq!(full_trace.losses.len(), 30);
    assert_eq!(late_trace, full_trace);
    assert_eq!(late.guide, full.guide);
    assert_eq!(late.action_plan, full.action_plan);
    assert_eq!(late.expected, full.expected);
    assert_eq!(late.final_loss.to_bits(), full.final_loss.to_bits());

    let tiny = run(Some(Instant::now()), 30, &mut tiny_trace);
    assert!(tiny_trace.losses.is_empty(), "{:?}", tiny_trace.losses);
    assert!(tiny.final_loss.is_nan());
    let none = run(None, 0, &mut LossTrace::default());
    assert_eq!(tiny.guide, none.guide);
    assert_eq!(tiny.action_plan, none.action_plan);
    assert_eq!(tiny.expected, none.expected);
    // The initial guide does not move: the full fit's first step is far longer.
    assert!(full.action_plan[0].x > tiny.action_plan[0].x + 0.3);
}
