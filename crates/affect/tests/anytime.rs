//! Issue 36, items 4 and 5 on the controller's side: anytime decisions
//! (`Controller::try_decide_within`), the observer's read-only view of the controller
//! (`AgentStep::controller`) and typed mechanism targets (`MechanismRecord::target`).

use appraise_affect::agent::{AgentConfig, Environment, StepResult, run_agent};
use appraise_affect::record::{DecisionRecord, Timings};
use appraise_affect::{
    AffectiveController, Controller, Decision, DecisionInput, ResponseConfig, SviEvaluator,
};
use appraise_idiom::{
    AppraisalParams, DecisionModel, GaussianPointModel, IsoGaussian, PlanningModel,
    toy::{Segment, SegmentWorld},
};
use appraise_svi::SviConfig;
use nalgebra::{SVector, Vector2};
use std::time::{Duration, Instant};

fn world() -> SegmentWorld {
    SegmentWorld::paper_like(vec![Segment {
        a: [1.2, -0.5],
        b: [1.2, 2.0],
        p: 1.0,
    }])
}

fn robot(position: Vector2<f64>) -> GaussianPointModel<2> {
    GaussianPointModel::from_three_sigma(position, 0.2, 0.2, Vector2::new(2.0, 2.0))
}

/// One decision at the origin, goal behind the wall, with `deadline` or without.
fn decide_once(deadline: Option<Instant>) -> Decision<2, 2> {
    let (world, robot) = (world(), robot(Vector2::zeros()));
    let params = AppraisalParams::paper_goal_seeking();
    let decision = DecisionModel {
        planning: &robot,
        perception: &world,
        params: &params,
        past_states: &[],
    };
    let evaluator = SviEvaluator::new(&decision, SviConfig::paper()).unwrap();
    let input = DecisionInput {
        state: robot.current_state(),
        goal: Some(IsoGaussian::new(Vector2::new(3.0, 0.5), 0.5 / 3.0)),
        seed: 11,
    };
    let mut controller = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
    match deadline {
        Some(d) => controller.try_decide_within(&input, &evaluator, d),
        None => controller.try_decide(&input, &evaluator),
    }
    .unwrap()
}

fn without_timings(mut r: DecisionRecord) -> DecisionRecord {
    r.timings = Timings::default();
    for m in &mut r.mechanisms {
        m.inference_seconds = 0.0;
        m.appraisal_seconds = 0.0;
    }
    r
}

#[test]
fn a_tiny_deadline_stops_every_inference_and_still_decides() {
    let d = decide_once(Some(Instant::now()));
    assert!(!d.evaluations.is_empty());
    // No optimisation step ran: every evaluation is of the initial guide.
    for e in &d.evaluations {
        assert!(e.final_loss.is_nan(), "{}: {}", e.mechanism, e.final_loss);
        assert!(e.expected.accumulated_constraints.is_finite());
    }
    assert!(d.action.iter().all(|x| x.is_finite()));
    let full = decide_once(None);
    assert!(full.evaluations.iter().all(|e| e.final_loss.is_finite()));
    assert_ne!(
        d.evaluations[0].action_plan, full.evaluations[0].action_plan,
        "the stopped fit is not the full one"
    );
}

#[test]
fn a_deadline_never_reached_gives_the_decision_without_one() {
    let late = decide_once(Some(Instant::now() + Duration::from_secs(3600)));
    let full = decide_once(None);
    assert_eq!(late.action, full.action);
    assert_eq!(without_timings(late.record), without_timings(full.record));
    for (a, b) in late.evaluations.iter().zip(&full.evaluations) {
        assert_eq!(a.guide, b.guide);
        assert_eq!(a.action_plan, b.action_plan);
    }
}

/// A point robot stepping by its actions, goal behind the wall.
struct PointWorld {
    position: Vector2<f64>,
    world: SegmentWorld,
}

impl Environment<2, 2> for PointWorld {
    type Planning = GaussianPointModel<2>;
    type Perception<'a> = SegmentWorld;

    fn planning(&self) -> Self::Planning {
        robot(self.position)
    }

    fn perception(&self) -> SegmentWorld {
        self.world.clone()
    }

    fn goal(&self) -> Option<IsoGaussian<2>> {
        Some(IsoGaussian::new(Vector2::new(3.0, 0.5), 0.5 / 3.0))
    }

    fn step(&mut self, action: &SVector<f64, 2>) -> StepResult {
        self.position += action;
        StepResult::default()
    }
}

#[test]
fn the_observer_sees_the_tree_the_path_and_the_targets_of_each_decision() {
    let mut env = PointWorld {
        position: Vector2::zeros(),
        world: world(),
    };
    let mut controller = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
    let config = AgentConfig {
        params: AppraisalParams::paper_goal_seeking(),
        svi: SviConfig::paper(),
        max_steps: 4,
    };
    let mut seen = 0;
    run_agent(&mut env, &mut controller, &config, 3, |_, step| {
        let view = &step.controller;
        let record = &step.decision.record;
        let tree = view
            .tree
            .expect("the affective controller has a state tree");
        assert!(
            tree.nodes().len() > step.step,
            "one node per decision at least"
        );
        assert_eq!(view.path, record.backtracking_path.as_slice());
        assert_eq!(view.next_algorithm, Some(record.next_algorithm));
        // The typed targets of the view are those of the record, mechanism by mechanism.
        let with_target: Vec<_> = record
            .mechanisms
            .iter()
            .filter_map(|m| m.target.as_ref().map(|t| (m.name.as_str(), t)))
            .collect();
        assert_eq!(view.targets.len(), with_target.len());
        assert!(!with_target.is_empty(), "SR towards the goal has a target");
        for ((name, target), (rec_name, rec)) in view.targets.iter().zip(&with_target) {
            assert_eq!(name, rec_name);
            let mean: Vec<f64> = target.distribution.mean.iter().copied().collect();
            assert_eq!(mean, rec.mean);
            assert_eq!(target.distribution.sd, rec.sd);
            assert_eq!(target.baseline, rec.baseline);
        }
        seen += 1;
    })
    .unwrap();
    assert_eq!(seen, 4);
}
