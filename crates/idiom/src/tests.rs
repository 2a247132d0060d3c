use crate::toy::{Segment, SegmentWorld};
use crate::*;
use appraise_logic::GradExt;
use nalgebra::Vector2;
use proptest::prelude::*;

fn world() -> SegmentWorld {
    SegmentWorld::paper_like(vec![
        Segment {
            a: [1.0, -3.0],
            b: [1.0, 3.0],
            p: 1.0,
        },
        Segment {
            a: [-3.0, 1.5],
            b: [3.0, 1.5],
            p: 0.5,
        },
    ])
}

proptest! {
    /// Law: every appraisal is a probability with a finite gradient, wherever the state is.
    #[test]
    fn appraisals_are_probabilities_with_finite_gradients(x in -2.0..0.9f64, y in -2.0..1.4f64, seed in 0u64..1000) {
        let params = AppraisalParams::paper_goal_seeking();
        let w = world();
        let z = Vector2::new(Grad::<2>::variable(x, 0), Grad::<2>::variable(y, 1));
        let lp = IsoGaussian::new(Vector2::new(x, y), 0.2 / 3.0).log_prob(&z);
        let past = [IsoGaussian::new(Vector2::new(x - 0.3, y), 0.2 / 3.0), IsoGaussian::new(Vector2::new(x - 0.6, y), 0.2 / 3.0)];
        let target = Target::with_baseline(IsoGaussian::new(Vector2::new(0.0, 1.0), 0.5 / 3.0), 50.0);
        let mut rng = stream_rng(seed, 0);
        let mut ctx = Vec::new();
        let values = [
            constraint(&params, &w, &z, &mut rng, &mut ctx),
            information_gain(&params, &w, &z, &mut rng, &mut ctx),
            progress(&params, &z, lp, &past),
            desirability(&params, &z, lp, &target),
        ];
        for v in values {
            prop_assert!((0.0..=1.0).contains(&v.value()), "{}", v.value());
            prop_assert!(v.gradient().iter().all(|g| g.is_finite()));
        }
    }
}

#[test]
fn progress_is_low_near_remembered_states_and_one_without_memory() {
    let params = AppraisalParams::paper_goal_seeking();
    let here = Vector2::new(0.0, 0.0);
    let lp = IsoGaussian::new(here, 0.2 / 3.0).log_prob(&here);
    assert_eq!(progress(&params, &here, lp, &[]), 1.0);
    let near = [IsoGaussian::new(Vector2::new(0.01, 0.0), 0.2 / 3.0)];
    let far = [IsoGaussian::new(Vector2::new(2.0, 0.0), 0.2 / 3.0)];
    let p_near = progress(&params, &here, lp, &near);
    let p_far = progress(&params, &here, lp, &far);
    // Most recent past state: lambda_0 = 1 - (1 - 0.5) * 5/5 = 0.5, so staying put gives 0.5.
    assert!((p_near - 0.5).abs() < 1e-3, "{p_near}");
    assert!(p_far > 0.9 && p_far > p_near, "{p_far}");
}

#[test]
fn desirability_is_zero_beyond_the_baseline_and_grows_towards_the_target() {
    let params = AppraisalParams::paper_goal_seeking();
    let goal = IsoGaussian::new(Vector2::new(3.0, 0.0), 0.5 / 3.0);
    let current = IsoGaussian::new(Vector2::new(0.0, 0.0), 0.2 / 3.0);
    let target = Target::new(goal, &current, &Vector2::zeros());
    let at = |x: f64| {
        let z = Vector2::new(x, 0.0);
        desirability(
            &params,
            &z,
            IsoGaussian::new(z, 0.2 / 3.0).log_prob(&z),
            &target,
        )
    };
    assert_eq!(
        at(-0.5),
        0.0,
        "farther than the current state: not desirable"
    );
    assert!(at(1.0) < at(2.0) && at(2.0) < at(3.0));
    assert!(at(3.0) > 0.7);
}

#[test]
fn constraint_modes_and_accumulation_follow_the_logic() {
    let mut params = AppraisalParams::paper_goal_seeking();
    let w = world();
    let z = Vector2::new(0.7, 0.0); // 0.3 m from the known wall: inside the 0.35 m margin
    let mut ctx = Vec::new();
    let mut lowest = 1.0f64;
    for seed in 0..50 {
        lowest = lowest.min(constraint(
            &params,
            &w,
            &z,
            &mut stream_rng(seed, 1),
            &mut ctx,
        ));
    }
    assert!(lowest < 0.01, "some beam sees the wall: {lowest}");
    params.constraint_mode = ConstraintMode::Product;
    let p = constraint(
        &params,
        &w,
        &Vector2::new(-0.5, 0.0),
        &mut stream_rng(1, 1),
        &mut ctx,
    );
    assert!(p > 0.999, "{p}");
    assert_eq!(accumulated_constraints(&[0.5, 0.5, 1.0]), 0.25);
}

#[test]
fn information_gain_is_zero_in_known_space_and_positive_facing_the_unknown() {
    let params = AppraisalParams::paper_goal_seeking();
    let mut ctx = Vec::new();
    let known = SegmentWorld::paper_like(vec![
        Segment {
            a: [-9.0, 1.0],
            b: [9.0, 1.0],
            p: 1.0,
        },
        Segment {
            a: [-9.0, -1.0],
            b: [9.0, -1.0],
            p: 1.0,
        },
    ]);
    let unknown = SegmentWorld::paper_like(vec![
        Segment {
            a: [-9.0, 1.0],
            b: [9.0, 1.0],
            p: 0.5,
        },
        Segment {
            a: [-9.0, -1.0],
            b: [9.0, -1.0],
            p: 0.5,
        },
    ]);
    let z = Vector2::new(0.0, 0.0);
    let mut k = 0.0;
    let mut u = 0.0;
    for seed in 0..20 {
        k += information_gain(&params, &known, &z, &mut stream_rng(seed, 2), &mut ctx);
        u += information_gain(&params, &unknown, &z, &mut stream_rng(seed, 2), &mut ctx);
    }
    assert!(k < 1e-9, "{k}");
    assert!(u > 1e-3, "{u}");
}

#[test]
fn gating_replaces_the_last_formula_by_accumulated_constraints() {
    let params = AppraisalParams::paper_goal_seeking();
    assert!(gate_open(&params, 1.0));
    assert!(gate_open(&params, 1.0 - 1e-8));
    assert!(!gate_open(&params, 1.0 - 1e-7));
    let (i, l) = MechanismKind::StateReach.formulas();
    assert_eq!(i, Phi::AccumulatedConstraints);
    assert_eq!(l, Phi::gated(Phi::Desirability));
    assert!(
        MechanismKind::StateReachWithExplore
            .formulas()
            .1
            .uses_desirability()
    );
    assert!(!MechanismKind::Explore.formulas().1.uses_desirability());
    assert!(StandardMechanism::<2>::new(MechanismKind::StateReach, None).is_none());
}

#[test]
fn invalid_parameters_name_the_field() {
    let mut p = AppraisalParams::paper_goal_seeking();
    assert!(p.validate().is_ok());
    p.n = 0;
    assert_eq!(p.validate().unwrap_err().field, "n");
    let mut p = AppraisalParams::paper_goal_seeking();
    p.progress_scale_factor = f64::NAN;
    assert_eq!(p.validate().unwrap_err().field, "progress_scale_factor");
}

#[test]
fn derived_streams_are_distinct_and_stable() {
    assert_ne!(derive_seed(1, 0), derive_seed(1, 1));
    assert_ne!(derive_seed(1, 0), derive_seed(2, 0));
    assert_eq!(derive_seed(7, 3), derive_seed(7, 3));
    assert_eq!(name_stream("SR"), name_stream("SR"));
    assert_ne!(name_stream("SR"), name_stream("SRP"));
}

/// The bit set of `sample_distinct_indices` gives the indices, and leaves the random state, of
/// the search through the indices drawn so far (as first written), below and above its 1024
/// contexts.
#[test]
fn distinct_indices_are_those_of_the_plain_search() {
    use rand::RngExt;
    fn searched(count: usize, n: usize, rng: &mut DecisionRng, out: &mut Vec<u16>) {
        out.clear();
        let count = count.min(n);
        while out.len() < count {
            let b = rng.random_range(0..n) as u16;
            if !out.contains(&b) {
                out.push(b);
            }
        }
    }
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for n in [1, 5, 63, 64, 65, 360, 1023, 1024, 1025, 3000] {
        for count in [0, 1, 6, 8, 45, n / 2, n, n + 3] {
            for seed in 0..5 {
                let (mut ra, mut rb) = (stream_rng(seed, n as u64), stream_rng(seed, n as u64));
                sample_distinct_indices(count, n, &mut ra, &mut a);
                searched(count, n, &mut rb, &mut b);
                assert_eq!(a, b, "n {n} count {count} seed {seed}");
                assert_eq!(a.len(), count.min(n));
                assert_eq!(
                    ra.random::<u64>(),
                    rb.random::<u64>(),
                    "n {n} count {count}"
                );
            }
        }
    }
}

#[test]
fn constraint_midpoints_catch_a_step_across_a_thin_wall() {
    // A thin known wall at x = 1; one 2 m step from x = -0.05 to x = 1.95 (a_support 4 m)
    // ends 0.95 m beyond it: both end states are safe, the way between them is not.
    let robot = GaussianPointModel::from_three_sigma(
        Vector2::new(-0.05, 0.0),
        0.2,
        0.2,
        Vector2::new(4.0, 4.0),
    );
    let world = SegmentWorld::paper_like(vec![Segment {
        a: [1.0, -3.0],
        b: [1.0, 3.0],
        p: 1.0,
    }]);
    let ca = StandardMechanism::constraint_avoidance();
    let step = [Vector2::new(1.0, 0.5)];
    let eps = [Vector2::zeros()];
    let start = Vector2::new(-0.05, 0.0);
    let p_ac = |midpoints: usize, seed: u64| {
        let params = AppraisalParams {
            constraint_midpoints: midpoints,
            ..AppraisalParams::paper_goal_seeking()
        };
        let decision = DecisionModel {
            planning: &robot,
            perception: &world,
            params: &params,
            past_states: &[],
        };
        let mut rng = stream_rng(seed, 0);
        let traj = decision.appraise(&ca, &start, &step, &eps, &mut rng);
        assert_eq!(
            traj.states.len(),
            1,
            "midpoints are appraised, not returned"
        );
        traj.appraisals.accumulated_constraints
    };
    let mut caught = [0; 2];
    for seed in 0..20 {
        assert!(p_ac(0, seed) > 0.99, "seed {seed}: {}", p_ac(0, seed));
        // The midpoint lies 0.05 m from the wall: about half of the beams see it closer than
        // d_min = 0.35, so one of the 8 sub-sampled beams does in all but ~1 % of the draws;
        // three midpoints (0.55, 0.05 and 0.45 m from the wall) give more chances.
        caught[0] += usize::from(p_ac(1, seed) < 0.01);
        caught[1] += usize::from(p_ac(3, seed) < 0.01);
    }
    assert!(caught[0] >= 18, "{caught:?}");
    assert_eq!(caught[1], 20, "{caught:?}");
}

/// Issue 14, item 1: a state space with units and wrapping.
mod state_space {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn the_euclidean_space_keeps_the_old_arithmetic_bit_for_bit() {
        let g = IsoGaussian::new(Vector2::new(0.3, -1.2), 0.2 / 3.0);
        let z = Vector2::new(0.7, -0.4);
        let (inv, sd) = (1.0 / (g.sd * g.sd), g.sd);
        let sq = (z[0] - g.mean[0]) * (z[0] - g.mean[0]) + (z[1] - g.mean[1]) * (z[1] - g.mean[1]);
        let old = -0.5 * 2.0 * (2.0 * PI * sd * sd).ln() - sq * (0.5 * inv);
        assert_eq!(g.log_prob(&z).to_bits(), old.to_bits());
        let eps = Vector2::new(0.3, -2.0);
        assert_eq!(g.reparameterise(&eps), g.mean + eps * g.sd);
        let s = StateSpace::<2>::euclidean();
        assert_eq!(s.distance(&z, &g.mean), (z - g.mean).norm());
    }

    #[test]
    fn angles_wrap_and_units_scale() {
        let s = StateSpace::<2>::euclidean().with_angle(1);
        // θ = π − 0.1 and −π + 0.1 are 0.2 apart, not 2π − 0.2.
        let a = Vector2::new(0.0, PI - 0.1);
        let b = Vector2::new(0.0, -PI + 0.1);
        assert!((s.distance(&a, &b) - 0.2).abs() < 1e-12);
        assert!((StateSpace::<2>::euclidean().distance(&a, &b) - (2.0 * PI - 0.2)).abs() < 1e-12);
        // Heading in units of 0.5 rad: a difference of 0.5 rad counts as 1.
        let u = StateSpace::<2>::euclidean().with_unit(1, 0.5);
        assert!((u.distance(&Vector2::new(0.0, 0.5), &Vector2::zeros()) - 1.0).abs() < 1e-12);
        // The density on the wrapped space: the same at the mean and a full turn away.
        let g = IsoGaussian::new(Vector2::new(0.0, PI - 0.05), 0.1).in_space(s);
        let across = g.log_prob(&Vector2::new(0.0, -PI + 0.05));
        let near = g.log_prob(&Vector2::new(0.0, PI - 0.15));
        assert!((across - near).abs() < 1e-9, "{across} vs {near}");
        // Stepping towards a state across the wrap goes the short way.
        let mid = s.step_towards(&a, &b, 0.5);
        assert!(mid[1].abs() > PI - 1e-9, "{mid:?}");
    }

    #[test]
    fn gradients_through_the_wrap_match_finite_differences() {
        let g = IsoGaussian::new(Vector2::new(0.2, PI - 0.05), 0.1)
            .in_space(StateSpace::euclidean().with_angle(1).with_unit(0, 2.0));
        let at = Vector2::new(0.5, -PI + 0.02);
        let z = Vector2::new(Grad::<2>::variable(at[0], 0), Grad::<2>::variable(at[1], 1));
        let grad = g.log_prob(&z).gradient();
        for i in 0..2 {
            let h = 1e-6;
            let mut p = at;
            p[i] += h;
            let mut m = at;
            m[i] -= h;
            let fd = (g.log_prob(&p) - g.log_prob(&m)) / (2.0 * h);
            assert!(
                (fd - grad[i]).abs() < 1e-4 * fd.abs().max(1.0),
                "{i}: {fd} vs {}",
                grad[i]
            );
        }
    }

    #[test]
    fn remembered_states_keep_the_space_so_progress_wraps() {
        let params = AppraisalParams::paper_goal_seeking();
        let space = StateSpace::<1>::euclidean().with_angle(0);
        let here = nalgebra::Vector1::new(PI - 0.01);
        let lp = IsoGaussian::new(here, 0.02).in_space(space).log_prob(&here);
        // A remembered state just across the wrap is as near as one just before it.
        let across = [IsoGaussian::new(nalgebra::Vector1::new(-PI + 0.01), 0.02).in_space(space)];
        let before = [IsoGaussian::new(nalgebra::Vector1::new(PI - 0.03), 0.02).in_space(space)];
        let pa = progress(&params, &here, lp, &across);
        let pb = progress(&params, &here, lp, &before);
        assert!((pa - pb).abs() < 1e-9 && pa < 0.9, "{pa} {pb}");
    }
}

/// Issue 14, items 2 and 5: goals on goal coordinates, user appraisals in Φ.
mod downstream {
    use super::*;
    use nalgebra::SVector;

    /// A 2-D state (x, y) whose goal coordinates are (x + y, 0): a function of the state, not a
    /// sub-vector; a user appraisal "east" = σ(4 x).
    #[derive(Clone, Copy, Debug)]
    struct Projected(GaussianPointModel<2>);

    impl PlanningModel<2, 2> for Projected {
        fn current_state(&self) -> IsoGaussian<2> {
            self.0.current_state()
        }
        fn transform<S: Scalar>(&self, z_a: &SVector<S, 2>) -> SVector<S, 2> {
            self.0.transform(z_a)
        }
        fn transition<S: Scalar>(
            &self,
            p: &SVector<S, 2>,
            z_a: &SVector<S, 2>,
            e: &SVector<f64, 2>,
        ) -> SVector<S, 2> {
            self.0.transition(p, z_a, e)
        }
        fn transition_log_prob<S: Scalar>(
            &self,
            z: &SVector<S, 2>,
            p: &SVector<S, 2>,
            z_a: &SVector<S, 2>,
        ) -> S {
            self.0.transition_log_prob(z, p, z_a)
        }
        fn goal_coordinates<S: Scalar>(&self, z: &SVector<S, 2>) -> SVector<S, 2> {
            SVector::<S, 2>::new(z[0] + z[1], S::zero())
        }
        fn user_appraisal<S: Scalar>(
            &self,
            name: &str,
            z: &SVector<S, 2>,
            target: Option<&Target<2>>,
        ) -> Option<S> {
            match name {
                "east" => Some(appraise_logic::sigmoid(z[0] * S::from(4.0))),
                // East of the target's mean (0.5 without a target).
                "past target" => Some(match target {
                    Some(t) => appraise_logic::sigmoid(
                        (z[0] - S::from(t.distribution.mean[0])) * S::from(4.0),
                    ),
                    None => S::from(0.5),
                }),
                _ => None,
            }
        }
    }

    fn robot() -> Projected {
        Projected(GaussianPointModel::from_three_sigma(
            Vector2::zeros(),
            0.2,
            0.2,
            Vector2::new(2.0, 2.0),
        ))
    }

    fn free_world() -> SegmentWorld {
        SegmentWorld::paper_like(vec![])
    }

    #[test]
    fn a_goal_on_goal_coordinates_ignores_what_it_does_not_constrain() {
        let params = AppraisalParams::paper_goal_seeking();
        let (m, w) = (robot(), free_world());
        let decision = DecisionModel {
            planning: &m,
            perception: &w,
            params: &params,
            past_states: &[],
        };
        // Goal: x + y = 2, goal coordinate 1 ignored.
        let space = StateSpace::euclidean().ignoring(1);
        let goal = IsoGaussian::new(Vector2::new(2.0, 0.0), 0.1).in_space(space);
        let target = Target::on_goal_coordinates(goal, &m.goal_coordinates(&Vector2::zeros()));
        assert!((target.baseline - 0.5 * 4.0 / 0.01).abs() < 1e-9);
        let sr = StandardMechanism::state_reach(target);
        let eps = [Vector2::zeros(), Vector2::zeros()];
        let mut rng = stream_rng(1, 1);
        // Two plans ending at x + y = 2 with different splits: equally desirable.
        let d = |za: [f64; 2], rng: &mut DecisionRng| {
            let plan = [Vector2::new(za[0], za[1]); 2];
            decision
                .appraise(&sr, &Vector2::zeros(), &plan, &eps, rng)
                .appraisals
                .desirability
        };
        let a = d([1.0, 0.5], &mut rng); // (1, 0) per step
        let b = d([0.75, 0.75], &mut rng); // (0.5, 0.5) per step
        assert!(a > 0.99 && (a - b).abs() < 1e-12, "{a} {b}");
        // Halfway is less desirable.
        assert!(d([0.75, 0.5], &mut rng) < a);
    }

    #[test]
    fn user_appraisals_enter_phi_and_unknown_ones_are_an_error() {
        let params = AppraisalParams::paper_goal_seeking();
        let (m, w) = (robot(), free_world());
        let decision = DecisionModel {
            planning: &m,
            perception: &w,
            params: &params,
            past_states: &[],
        };
        let east = CustomMechanism::<2> {
            name: "EAST".into(),
            intermediate: Phi::AccumulatedConstraints,
            last: Phi::gated(Phi::And(vec![Phi::user("east"), Phi::Constraint])),
            target: None,
        };
        assert_eq!(decision.check(&east), Ok(()));
        let eps = [Vector2::zeros(), Vector2::zeros()];
        let mut rng = stream_rng(2, 2);
        let go = |x: f64, rng: &mut DecisionRng| {
            let plan = [Vector2::new(x, 0.5); 2];
            decision.log_attention::<f64>(&east, &Vector2::zeros(), &plan, &eps, rng)
        };
        // East scores higher than west, by the user appraisal alone.
        assert!(go(0.75, &mut rng) > go(0.25, &mut rng) + 1.0);
        let unknown = CustomMechanism::<2> {
            last: Phi::user("north"),
            ..east
        };
        let err = decision.check(&unknown).unwrap_err();
        assert_eq!(err.appraisal, "north");
        assert!(err.to_string().contains("EAST") && err.to_string().contains("north"));
    }

    /// `user_appraisal` sees the mechanism's target: "past target" is high east of it.
    #[test]
    fn a_user_appraisal_sees_the_mechanisms_target() {
        let params = AppraisalParams::paper_goal_seeking();
        let (m, w) = (robot(), free_world());
        let decision = DecisionModel {
            planning: &m,
            perception: &w,
            params: &params,
            past_states: &[],
        };
        let eps = [Vector2::zeros(), Vector2::zeros()];
        let score = |target_x: f64| {
            let target =
                Target::with_baseline(IsoGaussian::new(Vector2::new(target_x, 0.0), 0.1), 1.0);
            let past = CustomMechanism::<2> {
                name: "PAST".into(),
                intermediate: Phi::Constant(1.0),
                last: Phi::user("past target"),
                target: Some(target),
            };
            assert_eq!(decision.check(&past), Ok(()));
            let plan = [Vector2::new(0.5, 0.5); 2];
            let mut rng = stream_rng(2, 2);
            decision.log_attention::<f64>(&past, &Vector2::zeros(), &plan, &eps, &mut rng)
        };
        // The plan stays at x = 0: east of a target at x = -1, west of one at x = 1.
        assert!(
            score(-1.0) > score(1.0) + 1.0,
            "{} {}",
            score(-1.0),
            score(1.0)
        );
    }

    /// Per-coordinate standard deviations: the density is the product of the coordinates'
    /// normals (wrapped), whatever the space's weights; samples move each by its own sd.
    #[test]
    fn per_coordinate_standard_deviations_do_not_hinge_on_the_weights() {
        let sds = nalgebra::Vector3::new(0.1, 0.1, 0.05);
        let z = nalgebra::Vector3::new(0.05, -0.02, 3.1);
        let mean = nalgebra::Vector3::new(0.0, 0.0, -3.1);
        let lp = |unit: f64| {
            let space = StateSpace::euclidean().with_unit(2, unit).with_angle(2);
            IsoGaussian::new(mean, 0.1)
                .in_space(space)
                .with_coordinate_sd(sds)
        };
        let normal = |x: f64, s: f64| {
            -0.5 * (x / s).powi(2) - (s * (2.0 * std::f64::consts::PI).sqrt()).ln()
        };
        // The heading difference wraps: 3.1 − (−3.1) = 6.2 → 6.2 − 2π.
        let expected =
            normal(0.05, 0.1) + normal(-0.02, 0.1) + normal(6.2 - 2.0 * std::f64::consts::PI, 0.05);
        for unit in [0.5, 1.0, 3.0] {
            let g = lp(unit);
            assert!((g.log_prob(&z) - expected).abs() < 1e-9, "unit {unit}");
            let x = g.reparameterise(&nalgebra::Vector3::new(1.0, 0.0, 1.0));
            assert!((x - nalgebra::Vector3::new(0.1, 0.0, -3.05)).norm() < 1e-12);
        }
        // Without it: the isotropic density in standardised units, as before.
        let plain = IsoGaussian::new(mean, 0.1);
        assert_eq!(plain.coordinate_sd, None);
    }

    #[test]
    fn the_prelude_is_enough_for_a_downstream_crate() {
        use crate::prelude::*;
        let v: Vector2<f64> = crate::nalgebra::Vector2::new(1.0, 2.0);
        let mut rng: DecisionRng = SeedableRng::seed_from_u64(3);
        let x: f64 = RngExt::random(&mut rng);
        assert!((0.0..1.0).contains(&x) && v.x == 1.0);
    }
}

/// reference-notes.md Corrections 3: with `float32_clamp` a probability entering the loss is
/// clamped to float32's `[ε, 1 − ε]`, constant (zero gradient) outside; without it only the
/// `1e-300` floor applies.
#[test]
fn float32_clamp_holds_log_probabilities_within_float32_epsilon() {
    let paper = AppraisalParams::paper_goal_seeking();
    let clamped = AppraisalParams {
        float32_clamp: true,
        ..paper.clone()
    };
    let tiny = Grad::<1>::variable(1e-10, 0);
    assert!((paper.ln_prob(tiny).value() - 1e-10f64.ln()).abs() < 1e-9);
    assert_eq!(paper.ln_prob(tiny).gradient()[0], 1e10);
    assert_eq!(clamped.ln_prob(tiny).value(), FLOAT32_EPSILON.ln());
    assert_eq!(clamped.ln_prob(tiny).gradient()[0], 0.0);
    let near_one = Grad::<1>::variable(1.0 - 1e-9, 0);
    assert_eq!(clamped.ln_prob(near_one).gradient()[0], 0.0);
    assert!(paper.ln_prob(near_one).gradient()[0] > 0.99);
    let half = Grad::<1>::variable(0.5, 0);
    assert_eq!(clamped.ln_prob(half).value(), 0.5f64.ln());
    assert_eq!(clamped.ln_prob(half).gradient()[0], 2.0);
}

/// reference-notes.md Corrections 4: with `accumulate_to_horizon` the first step of a
/// two-step plan already carries the second step's constraint: CA's loss term becomes
/// `2 log P(z_Ac^T)` instead of `log P(z_c^1) + log P(z_Ac^T)`.
#[test]
fn accumulate_to_horizon_lets_the_last_constraint_count_at_every_step() {
    // A known wall at x = 1; the plan stays safe at step 1 (x = 0) and ends in the wall.
    let robot = GaussianPointModel::from_three_sigma(
        Vector2::new(0.0, 0.0),
        0.2,
        0.2,
        Vector2::new(2.0, 2.0),
    );
    let world = SegmentWorld::paper_like(vec![Segment {
        a: [1.0, -3.0],
        b: [1.0, 3.0],
        p: 1.0,
    }]);
    let ca = StandardMechanism::constraint_avoidance();
    let plan = [Vector2::new(0.5, 0.5), Vector2::new(0.95, 0.5)];
    let eps = [Vector2::zeros(), Vector2::zeros()];
    let start = Vector2::new(0.0, 0.0);
    let log_att = |to_horizon: bool| {
        let params = AppraisalParams {
            accumulate_to_horizon: to_horizon,
            ..AppraisalParams::paper_goal_seeking()
        };
        let decision = DecisionModel {
            planning: &robot,
            perception: &world,
            params: &params,
            past_states: &[],
        };
        let mut rng = stream_rng(3, 0);
        decision.log_attention::<f64>(&ca, &start, &plan, &eps, &mut rng)
    };
    let (per_step, to_horizon) = (log_att(false), log_att(true));
    // Step 1 is safe (log ≈ 0), the end state is 0.05 m from the wall (log ≪ 0).
    assert!(per_step < -10.0, "{per_step}");
    assert!(
        (to_horizon - 2.0 * per_step).abs() < 1e-6 * per_step.abs(),
        "{to_horizon} vs {per_step}"
    );
}

/// reference-notes.md Corrections 10: detaching the mean term leaves the information-gain value
/// as it is and changes its gradient.
#[test]
fn detached_information_mean_changes_the_gradient_not_the_value() {
    let w = world();
    let z = Vector2::new(Grad::<2>::variable(0.2, 0), Grad::<2>::variable(0.9, 1));
    let gain = |detached: bool| {
        let params = AppraisalParams {
            detached_information_mean: detached,
            info_gain_scale_factor: 1.0,
            information_gain_subsampling: 60,
            ..AppraisalParams::paper_goal_seeking()
        };
        let mut rng = stream_rng(11, 0);
        information_gain(&params, &w, &z, &mut rng, &mut Vec::new())
    };
    let (full, detached) = (gain(false), gain(true));
    assert!(full.value() > 0.0, "{}", full.value());
    assert_eq!(full.value(), detached.value());
    assert_ne!(full.gradient(), detached.gradient());
}

/// reference-notes.md Corrections 5: with `progress_available_weights` one remembered state has
/// `λ = 1` (staying put gives progress 0, not 0.5), and with all `L` states the most recent has
/// `Λ_p,min` and the oldest 1.
#[test]
fn progress_available_weights_weigh_the_states_there_are() {
    let paper = AppraisalParams::paper_goal_seeking();
    let reference = AppraisalParams {
        progress_available_weights: true,
        ..paper.clone()
    };
    let here = Vector2::new(0.0, 0.0);
    let lp = IsoGaussian::new(here, 0.2 / 3.0).log_prob(&here);
    let at = |x: f64| IsoGaussian::new(Vector2::new(x, 0.0), 0.2 / 3.0);
    let one = [at(0.0)];
    assert!((progress(&paper, &here, lp, &one) - 0.5).abs() < 1e-12);
    assert!(progress(&reference, &here, lp, &one).abs() < 1e-12);
    // Five states: the most recent right here, four far away (factors ~1): λ_0 = 0.5 both ways.
    let five = [at(0.0), at(50.0), at(60.0), at(70.0), at(80.0)];
    let (p, r) = (
        progress(&paper, &here, lp, &five),
        progress(&reference, &here, lp, &five),
    );
    assert!((p - 0.5).abs() < 1e-6 && (r - 0.5).abs() < 1e-6, "{p} {r}");
    // The oldest right here instead: λ_4 = 0.9 as printed, 1 in the reference.
    let oldest = [at(50.0), at(60.0), at(70.0), at(80.0), at(0.0)];
    assert!((progress(&paper, &here, lp, &oldest) - 0.1).abs() < 1e-6);
    assert!(progress(&reference, &here, lp, &oldest).abs() < 1e-6);
}

/// reference-notes.md Corrections 1: `table2_or` reads SRP, SRE and EP's gated conjunctions as
/// OR and leaves every other formula alone.
#[test]
fn table2_or_turns_the_gated_pairs_into_disjunctions() {
    use Phi::*;
    let last = |k: MechanismKind| k.formulas().1;
    assert_eq!(
        last(MechanismKind::StateReachWithProgress).table2_or(),
        Phi::gated(Or(vec![Desirability, Progress]))
    );
    assert_eq!(
        last(MechanismKind::StateReachWithExplore).table2_or(),
        Phi::gated(Or(vec![Desirability, InformationGain]))
    );
    assert_eq!(
        last(MechanismKind::ExploreWithProgress).table2_or(),
        Phi::gated(Or(vec![InformationGain, Progress]))
    );
    for k in [
        MechanismKind::ConstraintAvoidance,
        MechanismKind::StateReach,
        MechanismKind::Explore,
        MechanismKind::ActiveKnowledgeSearch,
    ] {
        assert_eq!(last(k).table2_or(), last(k));
    }
}

/// The two AKS-era and Table 2 readings change the loss the way the notes say: with no
/// information in reach EP's loss as printed is held at the log floor (`z_i = 0` in a
/// conjunction), as OR it is progress's; and AKS's constraint leaf reads `z_Ac` when asked.
#[test]
fn table2_or_and_aks_accumulated_constraints_change_the_attention_term() {
    let robot = GaussianPointModel::from_three_sigma(
        Vector2::new(0.0, 0.0),
        0.2,
        0.2,
        Vector2::new(2.0, 2.0),
    );
    // A known wall at x = 1 and nothing unknown: information gain is 0 everywhere.
    let world = SegmentWorld::paper_like(vec![Segment {
        a: [1.0, -3.0],
        b: [1.0, 3.0],
        p: 1.0,
    }]);
    let eps = [Vector2::zeros(), Vector2::zeros()];
    let start = Vector2::new(0.0, 0.0);
    let past = [IsoGaussian::new(Vector2::new(-1.0, 0.0), 0.2 / 3.0)];
    let log_att = |params: &AppraisalParams, m: &StandardMechanism<2>, plan: &[Vector2<f64>]| {
        let decision = DecisionModel {
            planning: &robot,
            perception: &world,
            params,
            past_states: &past,
        };
        let mut rng = stream_rng(5, 0);
        decision.log_attention::<f64>(m, &start, plan, &eps, &mut rng)
    };
    let paper = AppraisalParams::paper_goal_seeking();
    let or = AppraisalParams {
        table2_or: true,
        ..paper.clone()
    };
    let ep = StandardMechanism::explore_with_progress();
    // A safe plan away from the wall.
    let away = [Vector2::new(0.3, 0.5), Vector2::new(0.3, 0.5)];
    let (and_v, or_v) = (log_att(&paper, &ep, &away), log_att(&or, &ep, &away));
    assert!(and_v < -600.0, "{and_v}");
    assert!(or_v > -5.0, "{or_v}");

    // AKS: the first step ends 0.05 m from the wall, the second back in the open.
    let aks = StandardMechanism::active_knowledge_search();
    let aks_params = AppraisalParams {
        constraint_mode: ConstraintMode::Product,
        ..paper.clone()
    };
    let acc = AppraisalParams {
        aks_accumulated_constraints: true,
        ..aks_params.clone()
    };
    let touch = [Vector2::new(0.975, 0.5), Vector2::new(0.025, 0.5)];
    let (per_step, accumulated) = (
        log_att(&aks_params, &aks, &touch),
        log_att(&acc, &aks, &touch),
    );
    assert!(
        accumulated < per_step - 5.0,
        "{accumulated} vs {per_step}: the first step's constraint counts twice"
    );
}

/// `log p(r | d)` written out in one piece, as it was before the terms depending on `d` only
/// were shared between readings: the reference of the sharing test below.
fn log_likelihood_in_one_piece<S: Scalar>(l: &sensors::RangeLikelihood, r: f64, d: S) -> S {
    let sigma = S::from(l.sigma_hit);
    let z = (S::from(r) - d) / sigma;
    let norm =
        sensors::normal_cdf((S::from(l.range) - d) / sigma) - sensors::normal_cdf(-d / sigma);
    let norm = if norm.value() > 1e-300 {
        norm
    } else {
        S::from(1e-300)
    };
    let log_hit = S::from(-0.5 * (2.0 * std::f64::consts::PI).ln())
        - sigma.ln()
        - z * z * S::from(0.5)
        - norm.ln();
    if l.p_rand <= 0.0 {
        return S::from(l.p_hit.ln()) + log_hit;
    }
    let a = S::from(l.p_hit.ln()) + log_hit;
    let b = S::from((l.p_rand / l.range).ln());
    let m = if a.value() > b.value() { a } else { b };
    m + ((a - m).exp() + (b - m).exp()).ln()
}

/// The beam model's shared terms (`RangeLikelihood::at_distance`) give the value and gradient
/// of the one-piece formula to the last bit (the sign of a zero derivative aside), readings near and far from the distance (both
/// branches of the mixture), with and without the random floor, and where the truncation
/// normaliser is floored.
#[test]
fn shared_range_terms_give_the_one_piece_likelihood_bit_for_bit() {
    let bits = |g: &Grad<2>| {
        let mut v = vec![g.value().to_bits()];
        v.extend(g.gradient().iter().map(|x| (x + 0.0).to_bits()));
        v
    };
    let paper = sensors::RangeLikelihood {
        range: 2.0,
        sigma_hit: 0.1,
        p_hit: 0.99999,
        p_rand: 1e-5,
    };
    for l in [
        paper,
        sensors::RangeLikelihood {
            p_rand: 0.0,
            p_hit: 1.0,
            ..paper
        },
        sensors::RangeLikelihood {
            range: 4.0,
            sigma_hit: 0.1,
            p_hit: 0.99999,
            p_rand: 1e-5,
        },
    ] {
        for d in [0.0, 0.013, 0.5, 1.7, 2.0, 3.99, 60.0] {
            let dd =
                Grad::<2>::variable(d, 0) * Grad::<2>::from(1.5) - Grad::<2>::variable(0.5 * d, 1);
            let at = l.at_distance(dd);
            for r in [0.0, 0.01, 0.37, 1.0, 1.99, 3.5] {
                let shared = l.log_likelihood_at(r, &at);
                let one_piece = log_likelihood_in_one_piece(&l, r, dd);
                assert_eq!(bits(&shared), bits(&one_piece), "{l:?} d {d} r {r}");
                let plain: f64 = l.log_likelihood(r, d);
                assert_eq!(
                    plain.to_bits(),
                    log_likelihood_in_one_piece(&l, r, d).to_bits()
                );
            }
        }
    }
}

/// Scalars without derivatives (`f64`, `Grad<0>`) skip the saturated terms of the beam model
/// (a normaliser beyond 9 standard deviations on both sides; a mixture term below `e^{−40}` of
/// the other) and get the bits of the one-piece formula: a dense grid of distances and
/// readings around both thresholds, which takes each shortcut and each full path.
#[test]
fn plain_beam_likelihoods_skip_saturated_terms_to_the_same_bits() {
    let l = sensors::RangeLikelihood {
        range: 4.0,
        sigma_hit: 0.1,
        p_hit: 0.99999,
        p_rand: 1e-5,
    };
    let constants = l.log_constants();
    assert_eq!(l.at_distance(1.0).ln_norm, 0.0);
    let (mut saturated, mut full, mut negligible) = (0, 0, 0);
    for i in 0..=4400 {
        let d = -0.2 + i as f64 * 1e-3;
        let (upper, lower) = ((4.0 - d) / 0.1, -d / 0.1);
        if upper > 9.0 && lower < -9.0 {
            saturated += 1;
        } else {
            full += 1;
        }
        let at = l.at_distance_with(d, &constants);
        let at0 = l.at_distance_with(Grad::<0>::from(d), &constants);
        for j in 0..=80 {
            let r = j as f64 * 0.05;
            let z = (r - d) / 0.1;
            if 0.5 * z * z > 45.0 {
                negligible += 1;
            }
            let want: f64 = log_likelihood_in_one_piece(&l, r, d);
            let got = l.log_likelihood_at(r, &at);
            assert_eq!(got.to_bits(), want.to_bits(), "d {d} r {r}");
            let want0 = log_likelihood_in_one_piece(&l, r, Grad::<0>::from(d));
            let got0 = l.log_likelihood_at(r, &at0);
            assert_eq!(
                got0.value().to_bits(),
                want0.value().to_bits(),
                "d {d} r {r}"
            );
        }
    }
    assert!(saturated > 1000 && full > 1000, "{saturated} {full}");
    assert!(negligible > 10000, "{negligible}");
}

/// [`sensors::HIT_NOISE_BOUND`] bounds the ziggurat's draws: its largest tail value, from the
/// smallest `Open01` value `2^-53`, is below it; a million draws never reach it, and few of
/// them are tail values. `sample` takes the random branch with its probability, with the draws
/// of `sample_random_branch`.
#[test]
fn hit_noise_is_bounded_and_the_random_branch_is_samples() {
    use rand::RngExt;
    use rand_distr::{Distribution, StandardNormal};
    const ZIG_NORM_R: f64 = 3.654_152_885_361_009;
    let largest = ZIG_NORM_R - 2f64.powi(-53).ln() / ZIG_NORM_R;
    assert!(
        largest > 13.7 && largest < sensors::HIT_NOISE_BOUND,
        "{largest}"
    );
    let mut rng = stream_rng(11, 0);
    let mut beyond_r = 0;
    for _ in 0..1_000_000 {
        let e: f64 = StandardNormal.sample(&mut rng);
        assert!(e.abs() < sensors::HIT_NOISE_BOUND, "{e}");
        beyond_r += usize::from(e.abs() > ZIG_NORM_R);
    }
    assert!(beyond_r < 1000, "{beyond_r}");
    let l = sensors::RangeLikelihood {
        range: 2.0,
        sigma_hit: 0.1,
        p_hit: 0.75,
        p_rand: 0.25,
    };
    assert!((l.lowest_hit_reading(2.0) - 0.6).abs() < 1e-12);
    assert_eq!(l.lowest_hit_reading(0.5), 0.0);
    let mut random = 0;
    for seed in 0..2000 {
        let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
        let full: f64 = l.sample(1.0, &mut a);
        match l.sample_random_branch(&mut b) {
            Some(r) => {
                random += 1;
                assert_eq!(r.to_bits(), full.to_bits(), "seed {seed}");
                assert_eq!(a.random::<u64>(), b.random::<u64>(), "seed {seed}");
            }
            None => assert!(full >= l.lowest_hit_reading(1.0), "seed {seed}"),
        }
    }
    assert!((400..600).contains(&random), "{random}");
}

/// The constraint appraisal written as before the minimum was read on plain values: every
/// context with derivatives, combined by `min_by_value`; the reference of the test below.
fn constraint_all_with_derivatives<S: Scalar, P: PerceptionModel<2>>(
    params: &AppraisalParams,
    perception: &P,
    z: &nalgebra::SVector<S, 2>,
    rng: &mut DecisionRng,
) -> S {
    let mut contexts = Vec::new();
    perception.sample_contexts(params.constraint_subsampling, rng, &mut contexts);
    let zv = z.map(|x| x.value());
    let inv_g = S::from(1.0 / params.g as f64);
    let mut combined: Option<S> = None;
    for ctx in &contexts {
        let mut ic = S::zero();
        for _ in 0..params.g {
            let mem = perception.sample_constraint_memory(ctx, &zv, rng);
            let reading = perception.sample_reading(ctx, &mem, z, rng);
            ic += perception.constraint_indicator(reading);
        }
        let ic = ic * inv_g;
        combined = Some(match combined {
            None => ic,
            Some(c) => appraise_logic::min_by_value(c, ic),
        });
    }
    combined.unwrap_or_else(S::one)
}

/// `fast` and `reference`, each from its own copy of `rng`, give the same value to the bit, the
/// same gradient, and leave the random stream in the same place; returns `fast`'s result.
fn assert_same_bits_and_draws(
    tag: &str,
    rng: DecisionRng,
    fast: impl FnOnce(&mut DecisionRng) -> Grad<2>,
    reference: impl FnOnce(&mut DecisionRng) -> Grad<2>,
) -> Grad<2> {
    use rand::RngExt;
    let (mut a, mut b) = (rng.clone(), rng);
    let (f, r) = (fast(&mut a), reference(&mut b));
    assert_eq!(f.value().to_bits(), r.value().to_bits(), "{tag}");
    assert_eq!(f.gradient(), r.gradient(), "{tag}");
    assert_eq!(a.random::<u64>(), b.random::<u64>(), "{tag}");
    f
}

/// The minimum over contexts read on plain values, then the smallest context again with
/// derivatives, gives the value and gradient of appraising every context with derivatives, to
/// the last bit, and leaves the random stream in the same place; near walls and uncertain
/// segments, with one and with three samples per context.
#[test]
fn constraint_minimum_on_plain_values_is_the_minimum_with_derivatives() {
    let w = world();
    let mut tested_below_one = 0;
    for g in [1, 3] {
        let params = AppraisalParams {
            g,
            ..AppraisalParams::paper_goal_seeking()
        };
        for k in 0..200u64 {
            let (x, y) = (-1.0 + 0.0105 * k as f64, 1.2 - 0.004 * k as f64);
            let z = Vector2::new(Grad::<2>::variable(x, 0), Grad::<2>::variable(y, 1));
            let fast = assert_same_bits_and_draws(
                &format!("g {g} k {k}"),
                stream_rng(k, 9),
                |rng| constraint(&params, &w, &z, rng, &mut Vec::new()),
                |rng| constraint_all_with_derivatives(&params, &w, &z, rng),
            );
            if fast.value() < 0.999 {
                tested_below_one += 1;
            }
        }
    }
    assert!(tested_below_one > 50, "{tested_below_one}");
}

/// The information gain written as before the maximum was read on plain values: every context
/// with derivatives, the largest kept by value; the reference of the test below.
fn information_gain_all_with_derivatives<S: Scalar, P: PerceptionModel<2>>(
    params: &AppraisalParams,
    perception: &P,
    z: &nalgebra::SVector<S, 2>,
    rng: &mut DecisionRng,
) -> S {
    let mut contexts = Vec::new();
    perception.sample_information_contexts(params.information_gain_subsampling, rng, &mut contexts);
    let zv = z.map(|x| x.value());
    let (n, m) = (params.n, params.m);
    let mut best: Option<S> = None;
    for ctx in &contexts {
        let mut memories = Vec::new();
        let one_sample = perception.sample_memories(ctx, &zv, n, rng, &mut memories) && n > 0;
        let readings: Vec<f64> = (0..m)
            .map(|_| perception.sample_prior_reading(ctx, rng))
            .collect();
        let mut ll_by_memory = Vec::new();
        for j in 0..n {
            let mem = if one_sample {
                &memories[0]
            } else {
                &memories[j]
            };
            perception.reading_log_likelihoods(&readings, ctx, mem, z, &mut ll_by_memory);
        }
        let mut info = S::zero();
        for i in 0..m {
            let ll: Vec<S> = (0..n).map(|j| ll_by_memory[j * m + i]).collect();
            let mean = ll.iter().fold(S::zero(), |a, &x| a + x) / S::from(n as f64);
            info += appraise_logic::relu(
                appraise_logic::log_sum_exp(&ll) - S::from((n as f64).ln()) - mean,
            );
        }
        let info = info / S::from(m as f64);
        best = Some(match best {
            Some(b) if info.value() <= b.value() => b,
            _ => info,
        });
    }
    let best = best.unwrap_or_else(S::zero);
    S::one() - (-best * S::from(params.info_gain_scale_factor)).exp()
}

/// The maximum over contexts read on plain values, then the largest context again with
/// derivatives from its kept samples, gives the value and gradient of computing every context
/// with derivatives, to the last bit, and leaves the random stream in the same place; facing an
/// uncertain segment, with the paper's M, N and with others.
#[test]
fn information_gain_maximum_on_plain_values_is_the_maximum_with_derivatives() {
    let w = world();
    let mut positive = 0;
    for (m, n) in [(2, 3), (3, 1), (1, 4)] {
        let params = AppraisalParams {
            m,
            n,
            ..AppraisalParams::paper_goal_seeking()
        };
        for k in 0..200u64 {
            let (x, y) = (-1.0 + 0.0105 * k as f64, 1.2 - 0.013 * k as f64);
            let z = Vector2::new(Grad::<2>::variable(x, 0), Grad::<2>::variable(y, 1));
            let fast = assert_same_bits_and_draws(
                &format!("m {m} n {n} k {k}"),
                stream_rng(k, 11),
                |rng| information_gain(&params, &w, &z, rng, &mut Vec::new()),
                |rng| information_gain_all_with_derivatives(&params, &w, &z, rng),
            );
            if fast.value() > 0.0 && fast.gradient() != [0.0; 2] {
                positive += 1;
            }
        }
    }
    assert!(positive > 100, "{positive}");
}

/// One scratch shared by many rollouts (`log_attention_in`, `appraise_in`) gives every rollout
/// the value, gradient, appraisals and random stream of a rollout with fresh buffers: the
/// buffers keep nothing from one rollout to the next that a rollout reads. Near a wall and an
/// uncertain segment (so the constraint's and the information gain's draws decide), with every
/// standard mechanism, the same scratch across mechanisms and plans.
#[test]
fn a_shared_scratch_gives_every_rollout_its_fresh_result() {
    let robot = GaussianPointModel::from_three_sigma(
        Vector2::new(0.0, 0.0),
        0.2,
        0.2,
        Vector2::new(2.0, 2.0),
    );
    let w = world();
    let params = AppraisalParams {
        g: 2,
        ..AppraisalParams::paper_goal_seeking()
    };
    let past = [IsoGaussian::new(Vector2::new(-0.3, 0.0), 0.2 / 3.0)];
    let decision = DecisionModel {
        planning: &robot,
        perception: &w,
        params: &params,
        past_states: &past,
    };
    let target = Target::with_baseline(IsoGaussian::new(Vector2::new(0.5, 1.2), 0.5 / 3.0), 50.0);
    let mechanisms = [
        StandardMechanism::constraint_avoidance(),
        StandardMechanism::state_reach(target),
        StandardMechanism::state_reach_with_progress(target),
        StandardMechanism::state_reach_with_explore(target),
        StandardMechanism::explore(),
        StandardMechanism::explore_with_progress(),
    ];
    let mut grad_scratch = RolloutScratch::<Grad<2>, SegmentWorld, 2>::default();
    let mut plain_scratch = RolloutScratch::<f64, SegmentWorld, 2>::default();
    let (mut informative, mut constrained) = (0, 0);
    for round in 0..40u64 {
        let m = &mechanisms[round as usize % mechanisms.len()];
        let x = 0.5 + 0.01 * round as f64;
        let y = 0.6 + 0.005 * round as f64;
        let plan = [Vector2::new(x, y), Vector2::new(x + 0.05, y + 0.1)];
        let z_a: Vec<Vector2<Grad<2>>> = plan
            .iter()
            .enumerate()
            .map(|(k, a)| Vector2::new(Grad::<2>::variable(a.x, k), Grad::<2>::constant(a.y)))
            .collect();
        let eps = [Vector2::new(0.3, -0.2), Vector2::new(-0.1, 0.4)];
        let start = Vector2::new(0.0, 0.1 * (round % 3) as f64);
        let rng = stream_rng(round, 7);
        assert_same_bits_and_draws(
            &format!("log_attention {} round {round}", m.name()),
            rng.clone(),
            |r| decision.log_attention_in(m, &start, &z_a, &eps, r, &mut grad_scratch),
            |r| decision.log_attention(m, &start, &z_a, &eps, r),
        );
        let (mut a, mut b) = (rng.clone(), rng);
        let shared = decision.appraise_in(m, &start, &plan, &eps, &mut a, &mut plain_scratch);
        let fresh = decision.appraise(m, &start, &plan, &eps, &mut b);
        assert_eq!(
            shared.appraisals, fresh.appraisals,
            "appraise round {round}"
        );
        assert_eq!(shared.states, fresh.states, "appraise round {round}");
        assert_eq!(
            rand::RngExt::random::<u64>(&mut a),
            rand::RngExt::random::<u64>(&mut b)
        );
        informative += usize::from(fresh.appraisals.information_gain > 0.0);
        constrained += usize::from(fresh.appraisals.constraint < 1.0);
    }
    assert!(
        informative >= 5,
        "{informative} rounds with information gain"
    );
    assert!(
        constrained >= 5,
        "{constrained} rounds with a constraint below 1"
    );
}

/// A projection that is not a sub-vector: `π(z) = (2 z_0, 2 z_1)` of a 3-D state.
struct Doubled;

impl Projection<3, 2> for Doubled {
    fn project<S: Scalar>(&self, z: &nalgebra::SVector<S, 3>) -> Vector2<S> {
        Vector2::new(z[0] * S::from(2.0), z[1] * S::from(2.0))
    }
}

#[test]
fn a_projected_perception_is_the_inner_model_at_the_projection_draw_for_draw() {
    let params = AppraisalParams::paper_goal_seeking();
    let planar = world();
    let lifted = Projected::new(planar.clone(), Leading);
    for (seed, (x, y, th)) in [(0.2, -0.4, 2.9), (0.6, 0.9, -1.0), (-1.0, 0.0, 0.0)]
        .into_iter()
        .enumerate()
    {
        let seed = seed as u64;
        let (mut ctx2, mut ctx3) = (Vec::new(), Vec::new());
        let z2 = Vector2::new(x, y);
        let z3 = nalgebra::Vector3::new(x, y, th);
        let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
        let c2 = constraint(&params, &planar, &z2, &mut a, &mut ctx2);
        let c3 = constraint(&params, &lifted, &z3, &mut b, &mut ctx3);
        assert_eq!(c2.to_bits(), c3.to_bits());
        assert_eq!(ctx2, ctx3);
        let i2 = information_gain(&params, &planar, &z2, &mut a, &mut ctx2);
        let i3 = information_gain(&params, &lifted, &z3, &mut b, &mut ctx3);
        assert_eq!(i2.to_bits(), i3.to_bits());
        // The random streams are left at the same place.
        assert_eq!(a.random::<u64>(), b.random::<u64>());
        // The gradient reaches the position and not the heading.
        let g2 = Vector2::new(Grad::<2>::variable(x, 0), Grad::<2>::variable(y, 1));
        let g3 = nalgebra::Vector3::new(
            Grad::<3>::variable(x, 0),
            Grad::<3>::variable(y, 1),
            Grad::<3>::variable(th, 2),
        );
        let (mut a, mut b) = (stream_rng(seed, 2), stream_rng(seed, 2));
        let d2 = constraint(&params, &planar, &g2, &mut a, &mut ctx2).gradient();
        let d3 = constraint(&params, &lifted, &g3, &mut b, &mut ctx3).gradient();
        assert_eq!([d2[0], d2[1], 0.0], d3);
    }
}

#[test]
fn a_projection_carries_its_jacobian_into_the_gradient() {
    let params = AppraisalParams::paper_goal_seeking();
    // A soft indicator, so that the constraint has a gradient to carry.
    let mut planar = world();
    planar.indicator.scale = 5.0;
    let lifted = Projected::new(planar.clone(), Doubled);
    // Near the wall at x = 1, seen at 2z.
    let (x, y) = (0.33, 0.1);
    let (mut ctx2, mut ctx3) = (Vec::new(), Vec::new());
    let g2 = Vector2::new(
        Grad::<2>::variable(2.0 * x, 0),
        Grad::<2>::variable(2.0 * y, 1),
    );
    let g3 = nalgebra::Vector3::new(
        Grad::<3>::variable(x, 0),
        Grad::<3>::variable(y, 1),
        Grad::<3>::variable(0.7, 2),
    );
    let (mut a, mut b) = (stream_rng(5, 0), stream_rng(5, 0));
    let c2 = constraint(&params, &planar, &g2, &mut a, &mut ctx2);
    let c3 = constraint(&params, &lifted, &g3, &mut b, &mut ctx3);
    assert_eq!(c2.value(), c3.value());
    let (d2, d3) = (c2.gradient(), c3.gradient());
    assert!(d2[0].abs() > 1e-3, "the test needs a gradient: {d2:?}");
    assert!((d3[0] - 2.0 * d2[0]).abs() < 1e-9 * d2[0].abs().max(1.0));
    assert!((d3[1] - 2.0 * d2[1]).abs() < 1e-9 * d2[1].abs().max(1.0));
    assert_eq!(d3[2], 0.0);
}

#[test]
fn the_leading_projection_lifts_a_position_with_the_other_coordinates_kept() {
    let from = nalgebra::Vector3::new(1.0, 2.0, 0.5);
    let z = <Leading as Projection<3, 2>>::lift(&Leading, &Vector2::new(-3.0, 4.0), &from);
    assert_eq!(z, Some(nalgebra::Vector3::new(-3.0, 4.0, 0.5)));
    let p: Vector2<f64> = Leading.project(&from);
    assert_eq!(p, Vector2::new(1.0, 2.0));
    // A projection without a lift knows no way to information.
    assert!(
        Projected::new(world(), Doubled)
            .way_to_information(&from)
            .is_none()
    );
}

#[test]
fn segment_distances_measure_to_the_nearest_point_of_the_segment() {
    let (a, b) = ([0.0, 0.0], [2.0, 0.0]);
    assert_eq!(sdf::segment_distance(a, b, [1.0, 3.0]), 3.0);
    assert_eq!(sdf::segment_distance(a, b, [5.0, 4.0]), 5.0); // past the end point b
    assert_eq!(sdf::segment_distance(a, b, [-3.0, -4.0]), 5.0); // before a
    assert_eq!(sdf::segment_distance(a, a, [3.0, 4.0]), 5.0); // a point
    // On the segment: distance 0 with a gradient of 0, not NaN.
    let d = sdf::segment_distance(
        a,
        b,
        [Grad::<2>::variable(1.0, 0), Grad::<2>::variable(0.0, 1)],
    );
    assert_eq!((d.value(), d.gradient()), (0.0, [0.0, 0.0]));
    // Beside it the gradient points away.
    let d = sdf::segment_distance(
        a,
        b,
        [Grad::<2>::variable(1.0, 0), Grad::<2>::variable(-0.5, 1)],
    );
    assert_eq!(d.gradient(), [0.0, -1.0]);
    let walls = sdf::Segments(vec![[0.0, 0.0, 2.0, 0.0], [3.0, -1.0, 3.0, 1.0]]);
    use sdf::SignedDistance;
    assert_eq!(walls.signed_distance(&Vector2::new(2.5, 0.0)), 0.5);
    assert_eq!(walls.signed_distance(&Vector2::new(1.0, 0.25)), 0.25);
    assert!(
        sdf::Segments(vec![])
            .signed_distance(&Vector2::new(0.0, 0.0))
            .is_infinite()
    );
}

#[test]
fn the_sdf_constraint_is_the_indicator_of_the_clearance_and_gains_no_information() {
    use sdf::{Disc, SdfConstraint, SignedDistance};
    let params = AppraisalParams::paper_goal_seeking();
    let disc = Disc {
        centre: [1.0, 0.5],
        radius: 0.8,
    };
    let model = SdfConstraint::new(disc, 0.25, 50.0);
    let mut ctx = Vec::new();
    for (x, y) in [
        (2.0, 0.5),
        (2.1, 0.9),
        (1.0, -0.6),
        (-1.0, -1.0),
        (1.2, 0.5),
    ] {
        let p = Vector2::new(x, y);
        let clearance = ((x - 1.0f64).powi(2) + (y - 0.5f64).powi(2)).sqrt() - 0.8;
        assert!((disc.signed_distance(&p) - clearance).abs() < 1e-15);
        let expected = 1.0 / (1.0 + (-(50.0 * (clearance - 0.25))).exp());
        let mut rng = stream_rng(3, 0);
        let c = constraint(&params, &model, &p, &mut rng, &mut ctx);
        assert!((c - expected).abs() < 1e-12, "{c} vs {expected}");
        assert_eq!(ctx.len(), 1);
        let i = information_gain(&params, &model, &p, &mut rng, &mut ctx);
        assert!(i.abs() < 1e-12, "{i}");
        // The gradient is the indicator's slope along the outward normal.
        let g = Vector2::new(Grad::<2>::variable(x, 0), Grad::<2>::variable(y, 1));
        let dc = constraint(&params, &model, &g, &mut rng, &mut ctx).gradient();
        let h = 1e-6;
        let fd = |dx: f64, dy: f64| {
            let mut r = stream_rng(3, 0);
            let mut c = Vec::new();
            let up = constraint(
                &params,
                &model,
                &Vector2::new(x + dx, y + dy),
                &mut r,
                &mut c,
            );
            let down = constraint(
                &params,
                &model,
                &Vector2::new(x - dx, y - dy),
                &mut r,
                &mut c,
            );
            (up - down) / (2.0 * h)
        };
        assert!((dc[0] - fd(h, 0.0)).abs() < 1e-5, "{dc:?}");
        assert!((dc[1] - fd(0.0, h)).abs() < 1e-5, "{dc:?}");
    }
    // No context asked for: no constraint.
    let mut none = params.clone();
    none.constraint_subsampling = 0;
    let mut rng = stream_rng(3, 0);
    let c = constraint(&none, &model, &Vector2::new(1.0, 0.5), &mut rng, &mut ctx);
    assert_eq!(c, 1.0);
}

#[test]
fn a_unicycle_state_is_kept_off_the_walls_through_the_projected_sdf() {
    // A 3-D point model (x, y, heading) and walls in the plane: the trajectory into the wall at
    // x = 1 is infeasible, the one along it feasible, whatever the heading.
    let robot = GaussianPointModel::from_three_sigma(
        nalgebra::Vector3::zeros(),
        0.2,
        0.2,
        nalgebra::Vector3::new(2.0, 2.0, 2.0),
    );
    let walls = sdf::SdfConstraint::new(sdf::Segments(vec![[1.0, -2.0, 1.0, 2.0]]), 0.3, 100.0);
    let perception = Projected::new(walls, Leading);
    let params = AppraisalParams::paper_goal_seeking();
    let decision = DecisionModel {
        planning: &robot,
        perception: &perception,
        params: &params,
        past_states: &[],
    };
    let mut rng = stream_rng(7, 0);
    let ca = StandardMechanism::constraint_avoidance();
    let eps = [nalgebra::Vector3::zeros(); 2];
    for heading in [0.5, 0.9] {
        let right = [nalgebra::Vector3::new(0.75, 0.5, heading); 2];
        let up = [nalgebra::Vector3::new(0.5, 0.75, heading); 2];
        let into = decision.appraise(&ca, &nalgebra::Vector3::zeros(), &right, &eps, &mut rng);
        let along = decision.appraise(&ca, &nalgebra::Vector3::zeros(), &up, &eps, &mut rng);
        assert!(into.appraisals.accumulated_constraints < 0.01);
        assert!(along.appraisals.accumulated_constraints > 0.99);
    }
}
