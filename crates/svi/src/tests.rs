use super::*;
use appraise_idiom::toy::{Segment, SegmentWorld};
use appraise_idiom::{
    AppraisalParams, AttentionMechanism, DecisionModel, GaussianPointModel, IsoGaussian,
    StandardMechanism, Target, stream_rng, target_for,
};
use nalgebra::Vector2;
use statrs::function::beta::beta_reg;

fn robot_at(x: f64, y: f64) -> GaussianPointModel<2> {
    GaussianPointModel::from_three_sigma(Vector2::new(x, y), 0.2, 0.2, Vector2::new(2.0, 2.0))
}

/// The largest first-step displacement 30 clipped-Adam steps can reach from Beta(500, 500).
fn max_paper_step() -> f64 {
    let lrd = 0.2f64.powf(1.0 / 30.0);
    let s: f64 = (0..30).map(|t| 0.05 * lrd.powi(t)).sum();
    s.tanh()
}

#[test]
fn beta_shape_derivative_quadrature_matches_central_differences_of_the_cdf() {
    for &(a, b) in &[
        (500.0f64, 500.0f64),
        (120.0, 900.0),
        (40.0, 15.0),
        (9.0, 30.0),
    ] {
        let m = a / (a + b);
        let sd = (a * b / ((a + b) * (a + b) * (a + b + 1.0))).sqrt();
        for k in [-3.0, -1.0, -0.2, 0.0, 0.4, 1.5, 3.0] {
            let z: f64 = (m + k * sd).clamp(1e-6, 1.0 - 1e-6);
            let [da, db] = BetaFamily::cdf_shape_derivatives(a, b, z);
            let h = 1e-4 * a;
            let fa = (beta_reg(a + h, b, z) - beta_reg(a - h, b, z)) / (2.0 * h);
            let h = 1e-4 * b;
            let fb = (beta_reg(a, b + h, z) - beta_reg(a, b - h, z)) / (2.0 * h);
            let scale = fa.abs().max(fb.abs()).max(1e-6);
            assert!(
                (da - fa).abs() < 1e-5 * scale + 1e-9,
                "a={a} b={b} z={z}: {da} vs {fa}"
            );
            assert!(
                (db - fb).abs() < 1e-5 * scale + 1e-9,
                "a={a} b={b} z={z}: {db} vs {fb}"
            );
        }
    }
}

/// Inverse CDF by bisection.
fn beta_quantile(a: f64, b: f64, u: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if beta_reg(a, b, mid) < u {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn beta_implicit_reparameterisation_matches_the_inverse_cdf_derivative() {
    let fam = BetaFamily::new(500.0);
    let mut rng = stream_rng(3, 3);
    for theta in [[500f64.ln(), 500f64.ln()], [300f64.ln(), 700f64.ln()]] {
        for _ in 0..5 {
            let s = fam.sample(theta, &mut rng);
            let (a, b) = (theta[0].exp(), theta[1].exp());
            let u = beta_reg(a, b, s.z);
            let h = 1e-4;
            let za = (beta_quantile((theta[0] + h).exp(), b, u)
                - beta_quantile((theta[0] - h).exp(), b, u))
                / (2.0 * h);
            let zb = (beta_quantile(a, (theta[1] + h).exp(), u)
                - beta_quantile(a, (theta[1] - h).exp(), u))
                / (2.0 * h);
            assert!((s.dz[0] - za).abs() < 1e-5, "{} vs {za}", s.dz[0]);
            assert!((s.dz[1] - zb).abs() < 1e-5, "{} vs {zb}", s.dz[1]);
        }
    }
}

fn check_log_prob_derivatives(fam: &dyn UnitFamily, theta: [f64; 2], z: f64) {
    let lp = fam.log_prob(theta, z);
    let h = 1e-6;
    for p in 0..2 {
        let mut tp = theta;
        let mut tm = theta;
        tp[p] += h;
        tm[p] -= h;
        let fd = (fam.log_prob(tp, z).value - fam.log_prob(tm, z).value) / (2.0 * h);
        assert!(
            (lp.d_theta[p] - fd).abs() < 1e-4 * fd.abs().max(1.0),
            "θ{p}: {} vs {fd}",
            lp.d_theta[p]
        );
    }
    let hz = 1e-8;
    let fd = (fam.log_prob(theta, z + hz).value - fam.log_prob(theta, z - hz).value) / (2.0 * hz);
    assert!(
        (lp.d_z - fd).abs() < 1e-4 * fd.abs().max(1.0),
        "z: {} vs {fd}",
        lp.d_z
    );
}

#[test]
fn guide_log_density_derivatives_match_finite_differences() {
    let beta = BetaFamily::new(500.0);
    let ln = LogitNormalFamily {
        init_concentration: 500.0,
    };
    for z in [0.47, 0.5, 0.53] {
        check_log_prob_derivatives(&beta, [6.0, 6.3], z);
        check_log_prob_derivatives(&ln, [0.1, -2.5], z);
    }
}

#[test]
fn logit_normal_pathwise_derivative_matches_finite_differences() {
    let fam = LogitNormalFamily {
        init_concentration: 500.0,
    };
    let theta = [0.2, -2.0];
    let rng0 = stream_rng(9, 1);
    let s = fam.sample(theta, &mut rng0.clone());
    let h = 1e-6;
    for p in 0..2 {
        let mut tp = theta;
        let mut tm = theta;
        tp[p] += h;
        tm[p] -= h;
        let fd =
            (fam.sample(tp, &mut rng0.clone()).z - fam.sample(tm, &mut rng0.clone()).z) / (2.0 * h);
        assert!((s.dz[p] - fd).abs() < 1e-6, "{} vs {fd}", s.dz[p]);
    }
    // Initial spread matches Beta(500, 500) (sd 0.0158) to a few percent.
    let init = fam.init();
    let mut rng = stream_rng(1, 2);
    let zs: Vec<f64> = (0..4000).map(|_| fam.sample(init, &mut rng).z).collect();
    let mean = zs.iter().sum::<f64>() / zs.len() as f64;
    let sd = (zs.iter().map(|z| (z - mean).powi(2)).sum::<f64>() / zs.len() as f64).sqrt();
    assert!(
        (mean - 0.5).abs() < 2e-3 && (sd - 0.0158).abs() < 1.5e-3,
        "mean {mean} sd {sd}"
    );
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
    let robot = robot_at(0.0, 0.0);
    let world = SegmentWorld::paper_like(vec![]);
    let params = AppraisalParams::paper_goal_seeking();
    let decision = DecisionModel {
        planning: &robot,
        perception: &world,
        params: &params,
        past_states: &[],
    };
    for (seed, goal) in [
        (1u64, Vector2::new(4.0, 0.0)),
        (2, Vector2::new(-3.0, -3.0)),
        (3, Vector2::new(0.0, 5.0)),
    ] {
        let mut rng = stream_rng(seed, 0);
        let target = target_for(&robot, IsoGaussian::new(goal, 0.5 / 3.0), &mut rng);
        let eval = evaluate(
            &decision,
            &StandardMechanism::state_reach(target),
            &SviConfig::paper(),
            &mut rng,
        )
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
        let eval = evaluate(
            &decision,
            &StandardMechanism::state_reach(target),
            &SviConfig::paper(),
            &mut rng,
        )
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
    let robot = robot_at(0.0, 0.0);
    let world = SegmentWorld::paper_like(vec![]);
    let params = AppraisalParams::paper_goal_seeking();
    let decision = DecisionModel {
        planning: &robot,
        perception: &world,
        params: &params,
        past_states: &[],
    };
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
    let robot = robot_at(0.0, 0.0);
    let world = SegmentWorld::paper_like(vec![]);
    let params = AppraisalParams::paper_goal_seeking();
    let decision = DecisionModel {
        planning: &robot,
        perception: &world,
        params: &params,
        past_states: &[],
    };
    let ca = StandardMechanism::constraint_avoidance();
    let cfg = SviConfig {
        horizon: 9,
        ..SviConfig::paper()
    };
    let err = evaluate(&decision, &ca, &cfg, &mut stream_rng(0, 0)).unwrap_err();
    assert!(err.to_string().contains("horizon"), "{err}");
    let cfg = SviConfig {
        posterior_samples: 0,
        ..SviConfig::paper()
    };
    assert!(
        evaluate(&decision, &ca, &cfg, &mut stream_rng(0, 0))
            .unwrap_err()
            .to_string()
            .contains("posterior_samples")
    );
}

/// A goal-seeking SR decision in open space, as in the crate example.
fn open_space_sr() -> (GaussianPointModel<2>, SegmentWorld, AppraisalParams) {
    (
        robot_at(0.0, 0.0),
        SegmentWorld::paper_like(vec![]),
        AppraisalParams::paper_goal_seeking(),
    )
}

#[test]
fn warm_start_shifts_the_previous_guide_by_one_step_and_runs_its_own_epochs() {
    let (robot, world, params) = open_space_sr();
    let decision = DecisionModel {
        planning: &robot,
        perception: &world,
        params: &params,
        past_states: &[],
    };
    let mut rng = stream_rng(1, 0);
    let goal = target_for(
        &robot,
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
    let (robot, world, params) = open_space_sr();
    let decision = DecisionModel {
        planning: &robot,
        perception: &world,
        params: &params,
        past_states: &[],
    };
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
        let e = evaluate_warm(&decision, &ca, &cfg, Some(&prev), &mut stream_rng(4, 4)).unwrap();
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

#[test]
fn joint_sample_and_log_prob_equal_separate_calls() {
    use crate::guide::UnitFamily;
    let beta = BetaFamily::new(500.0);
    for theta in [[6.2, 6.2], [8.0, 3.0], [1.5, 2.5], [2.0, 0.5]] {
        let mut a = stream_rng(7, 1);
        let mut b = a.clone();
        let mut c = a.clone();
        let (s, lq) = beta.sample_with_log_prob(theta, &mut a);
        let s2 = beta.sample(theta, &mut b);
        assert_eq!(s, s2);
        assert_eq!(lq, beta.log_prob(theta, s.z));
        assert_eq!(beta.sample_z(theta, &mut c), s.z);
        assert_eq!(rand::Rng::next_u64(&mut a), rand::Rng::next_u64(&mut c));
    }
}

/// The 16-node quadrature (`guide.quadrature_nodes` 16) gives the 32-node derivatives of the
/// Beta CDF to about 1e-6 of their scale, over the shapes a fit visits and the whole range of
/// samples; and a configuration with another node count is refused, naming the field.
#[test]
fn sixteen_node_beta_quadrature_is_close_to_thirty_two() {
    let mut worst: f64 = 0.0;
    for (a, b) in [
        (8.5f64, 8.5f64),
        (20.0, 300.0),
        (500.0, 500.0),
        (80.0, 2000.0),
        (4000.0, 900.0),
        (30000.0, 30000.0),
    ] {
        let mean = a / (a + b);
        let sd = (a * b / ((a + b) * (a + b) * (a + b + 1.0))).sqrt();
        for k in -40..=40 {
            let z = (mean + 0.1 * k as f64 * sd).clamp(1e-9, 1.0 - 1e-9);
            let g32 = BetaFamily::cdf_shape_derivatives(a, b, z);
            let g16 = BetaFamily::cdf_shape_derivatives_16(a, b, z);
            // The scale of ∂F/∂α: the density at the mean times the spread of ln t, ~1/(a + b)
            // in units of sd.
            let scale = g32[0].abs().max(g32[1].abs()).max(1e-3 / (a + b));
            for i in 0..2 {
                worst = worst.max((g16[i] - g32[i]).abs() / scale);
            }
        }
    }
    assert!(worst < 1e-5, "worst relative difference {worst:e}");
    let mut cfg = SviConfig::paper();
    cfg.guide = GuideFamily::Beta {
        init_concentration: 500.0,
        quadrature_nodes: 24,
        asymptotic_derivatives: false,
        asymptotic_min_shape: ASYMPTOTIC_MIN_SHAPE,
    };
    let err = cfg.validate(2).unwrap_err().to_string();
    assert!(err.contains("guide.quadrature_nodes"), "{err}");
}

/// `(∂z/∂α, ∂z/∂β) = −(∂F/∂α, ∂F/∂β) / q(z)` from the 32-node quadrature: the reference of the
/// asymptotic derivatives' tests.
fn quadrature_reparam(a: f64, b: f64, z: f64) -> [f64; 2] {
    let c = BetaFamily::cdf_shape_derivatives(a, b, z);
    let ln_q =
        (a - 1.0) * z.ln() + (b - 1.0) * (1.0 - z).ln() - statrs::function::beta::ln_beta(a, b);
    let q = ln_q.exp();
    [-c[0] / q, -c[1] / q]
}

/// The uniform asymptotic expansion (`guide.asymptotic_derivatives`) gives the reparameterisation
/// derivatives `∂z/∂α = −(∂F/∂α) / q(z)` of the 32-node quadrature to within `0.05 / min(α, β)²`
/// of their size (2e-5 at 50, 8e-7 at 200), over shapes from [`ASYMPTOTIC_MIN_SHAPE`] to 30000
/// (even and skewed) and samples within ±5 standard deviations, including the interpolated band
/// around the mean and its edges.
#[test]
fn asymptotic_beta_derivatives_match_the_quadrature() {
    let mut worst: f64 = 0.0;
    for (a, b) in [
        (ASYMPTOTIC_MIN_SHAPE, ASYMPTOTIC_MIN_SHAPE),
        (ASYMPTOTIC_MIN_SHAPE, 2000.0),
        (60.0, 200.0),
        (200.0, 200.0),
        (500.0, 500.0),
        (200.0, 4000.0),
        (900.0, 300.0),
        (4000.0, 2500.0),
        (30000.0, 20000.0),
    ] {
        let mean = a / (a + b);
        let sd = (a * b / ((a + b) * (a + b) * (a + b + 1.0))).sqrt();
        let offsets = (-50..=50)
            .map(|k| 0.1 * k as f64)
            .chain([-2.1e-3, -1.9e-3, -1e-6, 0.0, 1e-6, 1.9e-3, 2.1e-3, 0.013]);
        for k in offsets {
            let z = mean + k * sd;
            let exact = quadrature_reparam(a, b, z);
            let approx = BetaFamily::reparam_derivatives_asymptotic(a, b, z);
            for i in 0..2 {
                assert!(approx[i].is_finite(), "({a}, {b}) at {k} sd");
                // Relative error, in units of the bound 0.05 / min(α, β)².
                let bound = 0.05 / (a.min(b) * a.min(b));
                worst = worst.max((approx[i] - exact[i]).abs() / exact[i].abs() / bound);
            }
        }
    }
    assert!(worst < 1.0, "worst error {worst} times the bound");
    // Finite over the whole clamped range of samples, even far out in the tails.
    for (a, b) in [(50.0, 50.0), (50.0, 30000.0), (30000.0, 50.0), (1e6, 1e6)] {
        for z in [
            1e-12,
            1e-6,
            0.01,
            0.3,
            0.5,
            0.7,
            0.99,
            1.0 - 1e-6,
            1.0 - 1e-12,
        ] {
            let d = BetaFamily::reparam_derivatives_asymptotic(a, b, z);
            assert!(
                d[0].is_finite() && d[1].is_finite(),
                "({a}, {b}) at {z}: {d:?}"
            );
        }
    }
}

/// With `asymptotic_derivatives` the guide takes the same random draws and gives the same sample
/// and `log q`; the derivatives come from the expansion when both shapes are at least
/// [`ASYMPTOTIC_MIN_SHAPE`], and are the quadrature's bit for bit below it.
#[test]
fn asymptotic_beta_derivatives_only_change_the_derivatives_of_large_shapes() {
    let exact = BetaFamily::new(500.0);
    let fast = BetaFamily {
        asymptotic_derivatives: true,
        ..exact
    };
    for (theta, large) in [
        ([6.2, 6.2], true),
        ([7.0, 5.5], true),
        ([4.0, 6.0], true),
        ([3.9, 3.8], false),
        ([2.0, 0.5], false),
    ] {
        let mut a = stream_rng(11, 2);
        let mut b = a.clone();
        let (s, lq) = exact.sample_with_log_prob(theta, &mut a);
        let (f, flq) = fast.sample_with_log_prob(theta, &mut b);
        assert_eq!(s.z, f.z);
        assert_eq!((lq.d_theta, lq.d_z), (flq.d_theta, flq.d_z));
        // `ln B(α, β)` from Stirling's series on the asymptotic path: `log q` to rounding.
        assert!((lq.value - flq.value).abs() <= 1e-12 * lq.value.abs().max(1.0));
        assert_eq!(rand::Rng::next_u64(&mut a), rand::Rng::next_u64(&mut b));
        if large {
            assert_ne!(s.dz, f.dz, "{theta:?}");
            for i in 0..2 {
                assert!(
                    (s.dz[i] - f.dz[i]).abs() <= 2e-5 * s.dz[i].abs(),
                    "{theta:?}"
                );
            }
        } else {
            assert_eq!(s.dz, f.dz, "{theta:?}");
        }
    }
    // The configuration's family is this one.
    let mut cfg = SviConfig::paper();
    cfg.guide = GuideFamily::Beta {
        init_concentration: 500.0,
        quadrature_nodes: 32,
        asymptotic_derivatives: true,
        asymptotic_min_shape: ASYMPTOTIC_MIN_SHAPE,
    };
    cfg.validate(2).unwrap();
    let from_cfg = cfg.guide.family().sample([6.2, 6.2], &mut stream_rng(1, 1));
    assert_eq!(from_cfg, fast.sample([6.2, 6.2], &mut stream_rng(1, 1)));
    assert_ne!(from_cfg, exact.sample([6.2, 6.2], &mut stream_rng(1, 1)));
    // `asymptotic_min_shape` moves the threshold: shapes 12.2 and 20.1 take the expansion from
    // 10 on, not at the default 50.
    let theta = [12.2f64.ln(), 20.1f64.ln()];
    let from10 = BetaFamily {
        asymptotic_min_shape: 10.0,
        ..fast
    };
    let plain = exact.sample(theta, &mut stream_rng(3, 1));
    assert_eq!(fast.sample(theta, &mut stream_rng(3, 1)), plain);
    let moved = from10.sample(theta, &mut stream_rng(3, 1));
    assert_eq!(moved.z, plain.z);
    assert_ne!(moved.dz, plain.dz);
    for i in 0..2 {
        assert!((moved.dz[i] - plain.dz[i]).abs() <= 7e-4 * plain.dz[i].abs());
    }
    // Below 8 the expansion is not checked, so a configuration may not ask for it.
    for bad in [7.9, f64::NAN, f64::INFINITY] {
        cfg.guide = GuideFamily::Beta {
            init_concentration: 500.0,
            quadrature_nodes: 32,
            asymptotic_derivatives: true,
            asymptotic_min_shape: bad,
        };
        let err = cfg.validate(2).unwrap_err().to_string();
        assert!(err.contains("guide.asymptotic_min_shape"), "{err}");
    }
}

/// From shape 8 on (the smallest `guide.asymptotic_min_shape`) the expansion's relative error is
/// below `0.07 / min(α, β)²` (9e-4 at 8, 5e-4 at 10, 2e-4 at 20), over even and skewed shapes and
/// samples within ±4 standard deviations; from 50 on the tighter `0.05 / min²` of the test above
/// holds.
#[test]
fn asymptotic_beta_derivatives_hold_from_shape_eight() {
    let mut worst: f64 = 0.0;
    for (a, b) in [
        (8.0f64, 8.0f64),
        (8.0, 40.0),
        (8.0, 400.0),
        (30.0, 8.0),
        (10.0, 10.0),
        (12.0, 3000.0),
        (20.0, 20.0),
        (20.0, 90.0),
        (35.0, 500.0),
    ] {
        let mean = a / (a + b);
        let sd = (a * b / ((a + b) * (a + b) * (a + b + 1.0))).sqrt();
        for k in (-40..=40)
            .map(|k| 0.1 * k as f64)
            .chain([-1e-6, 1e-6, 0.0021])
        {
            let z = mean + k * sd;
            if !(1e-9..=1.0 - 1e-9).contains(&z) {
                continue;
            }
            let exact = quadrature_reparam(a, b, z);
            let approx = BetaFamily::reparam_derivatives_asymptotic(a, b, z);
            let bound = 0.07 / (a.min(b) * a.min(b));
            for i in 0..2 {
                assert!(approx[i].is_finite(), "({a}, {b}) at {k} sd");
                worst = worst.max((approx[i] - exact[i]).abs() / exact[i].abs() / bound);
            }
        }
    }
    assert!(worst < 1.0, "worst error {worst} times the bound");
}

/// Stirling's `ln B(α, β)` (the asymptotic path's `log q`) agrees with statrs' `ln_beta` to
/// rounding from shape 8 on, even and skewed shapes up to 1e6.
#[test]
fn stirling_ln_beta_agrees_with_statrs() {
    use rand::RngExt;
    let mut rng = stream_rng(8, 8);
    let span = (1e6f64 / 8.0).ln();
    let mut worst: f64 = 0.0;
    for i in 0..20000 {
        let (a, b) = if i == 0 {
            (8.0, 8.0)
        } else {
            (
                8.0 * (rng.random::<f64>() * span).exp(),
                8.0 * (rng.random::<f64>() * span).exp(),
            )
        };
        let exact = statrs::function::beta::ln_beta(a, b);
        let fast = crate::guide::ln_beta_stirling(a, b);
        // Both lose about 1e-16 of the largest term, (α + β) ln(α + β).
        let scale = (a + b) * (a + b).ln();
        worst = worst.max((fast - exact).abs() / scale);
    }
    assert!(
        worst < 1e-14,
        "worst difference {worst:e} of (α + β) ln(α + β)"
    );
}

/// The same bound over random shapes (log-uniform in 50-1e5 each) and samples drawn from the
/// Beta itself, 20000 draws; past the bound's reach (huge shapes) the quadrature's own error,
/// about 1e-10 relative, is the floor.
#[test]
fn asymptotic_beta_derivatives_hold_over_random_shapes_and_draws() {
    use rand::RngExt;
    let mut rng = stream_rng(5, 5);
    let span = (1e5f64 / ASYMPTOTIC_MIN_SHAPE).ln();
    for _ in 0..20000 {
        let a = (rng.random::<f64>() * span).exp() * ASYMPTOTIC_MIN_SHAPE;
        let b = (rng.random::<f64>() * span).exp() * ASYMPTOTIC_MIN_SHAPE;
        let dist = rand_distr::Beta::new(a, b).unwrap();
        let z: f64 = rand_distr::Distribution::sample(&dist, &mut rng);
        let z = z.clamp(1e-12, 1.0 - 1e-12);
        let exact = quadrature_reparam(a, b, z);
        let approx = BetaFamily::reparam_derivatives_asymptotic(a, b, z);
        let bound = (0.05 / (a.min(b) * a.min(b))).max(1e-9);
        for i in 0..2 {
            let rel = (approx[i] - exact[i]).abs() / exact[i].abs();
            assert!(rel < bound, "({a}, {b}) at {z}: {rel:e} against {bound:e}");
        }
    }
}
