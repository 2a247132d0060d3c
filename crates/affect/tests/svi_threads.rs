//! A full decision with the real SVI engine is identical for 1 and 4 threads with the same seed.

use appraise_affect::record::{DecisionRecord, Timings};
use appraise_affect::{
    AffectiveController, Controller, DecisionInput, ResponseConfig, SviEvaluator,
};
use appraise_idiom::{
    AppraisalParams, DecisionModel, GaussianPointModel, IsoGaussian, PlanningModel, derive_seed,
    toy::{Segment, SegmentWorld},
};
use appraise_svi::SviConfig;
use nalgebra::{SVector, Vector2};

type Plans = Vec<Vec<SVector<f64, 2>>>;

/// Three decisions of a point robot near a wall and a partly unknown wall, with or without a
/// goal behind the wall.
fn run(threads: usize, with_goal: bool) -> Vec<(DecisionRecord, SVector<f64, 2>, Plans)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let world = SegmentWorld::paper_like(vec![
            Segment {
                a: [1.2, -0.5],
                b: [1.2, 2.0],
                p: 1.0,
            },
            Segment {
                a: [-1.0, 1.5],
                b: [0.5, 1.5],
                p: 0.5,
            },
        ]);
        let params = AppraisalParams::paper_goal_seeking();
        let config = SviConfig::paper();
        let goal = IsoGaussian::new(Vector2::new(3.0, 0.5), 0.5 / 3.0);
        let mut controller = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
        let mut position = Vector2::new(0.0, 0.0);
        let mut past: Vec<IsoGaussian<2>> = Vec::new();
        let mut out = Vec::new();
        for step in 0..3u64 {
            let robot =
                GaussianPointModel::from_three_sigma(position, 0.2, 0.2, Vector2::new(2.0, 2.0));
            let decision = DecisionModel {
                planning: &robot,
                perception: &world,
                params: &params,
                past_states: &past,
            };
            let evaluator = SviEvaluator::new(&decision, config.clone()).unwrap();
            let input = DecisionInput {
                state: robot.current_state(),
                goal: with_goal.then_some(goal),
                seed: derive_seed(2024, step),
            };
            let d = Controller::<2, 2>::decide(&mut controller, &input, &evaluator);
            let plans = d
                .evaluations
                .iter()
                .map(|e| e.action_plan.clone())
                .collect();
            let mut record = d.record;
            record.timings = Timings::default();
            for m in &mut record.mechanisms {
                m.inference_seconds = 0.0;
                m.appraisal_seconds = 0.0;
            }
            past.insert(0, robot.remembered_state(&position));
            position += d.action;
            out.push((record, d.action, plans));
        }
        out
    })
}

#[test]
fn decisions_are_identical_for_1_and_4_threads() {
    for with_goal in [true, false] {
        let one = run(1, with_goal);
        let four = run(4, with_goal);
        assert_eq!(one.len(), 3);
        for (step, (a, b)) in one.iter().zip(&four).enumerate() {
            assert_eq!(a.0, b.0, "record of decision {step} (goal: {with_goal})");
            assert_eq!(a.1, b.1, "action of decision {step}");
            assert_eq!(a.2, b.2, "plans of decision {step}");
            assert!(a.0.mechanisms.len() >= 3);
            assert!(a.1.iter().all(|x| x.is_finite()));
        }
        // Same seed, same thread count: identical again (no hidden global state).
        let again = run(4, with_goal);
        for (a, b) in four.iter().zip(&again) {
            assert_eq!(a.0, b.0);
        }
    }
}
