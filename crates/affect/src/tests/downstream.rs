//! Issue 14: the downstream API (items 2, 3, 4, 6, 7 on the controller's side).

use super::*;
use appraise_idiom::{AttentionMechanism, CustomMechanism, DecisionRng, Phi, StateSpace, Target};
use std::f64::consts::PI;

fn input(x: f64, goal: Option<f64>) -> DecisionInput<2> {
    DecisionInput {
        state: IsoGaussian::new(Vector2::new(x, 0.0), 0.2 / 3.0),
        goal: goal.map(|g| IsoGaussian::new(Vector2::new(g, 0.0), 0.5 / 3.0)),
        seed: 3,
    }
}

/// A1 with progress and the user's goal mechanism most desirable.
fn a1_script() -> ScriptedEvaluator<2, 2> {
    ScriptedEvaluator::<2, 2>::new()
        .with(CA, ap(1.0, 0.0, 0.9, 0.0), Vector2::new(0.0, 0.0))
        .with(SR, ap(1.0, 0.5, 0.9, 0.0), Vector2::new(1.0, 0.0))
        .with(SRP, ap(1.0, 0.4, 0.9, 0.0), Vector2::new(1.0, 0.1))
        .with(SRE, ap(1.0, 0.3, 0.9, 0.0), Vector2::new(1.0, 0.2))
        .with("ALIGN", ap(1.0, 0.8, 0.9, 0.0), Vector2::new(0.5, 0.5))
}

/// The paper's set plus a user's goal-seeking mechanism.
#[derive(Debug)]
struct WithAlign;
impl MechanismProposal<2> for WithAlign {
    fn propose(&self, a: Algorithm, ctx: &ProposalContext<'_, 2>) -> Vec<ProposedMechanism<2>> {
        let mut v = PaperProposal::default().propose(a, ctx);
        if a == Algorithm::A1
            && let Some(g) = ctx.goal
        {
            let target = ctx.target(*g, false, "target goal");
            v.push(ProposedMechanism::user(
                Role::Goal,
                CustomMechanism {
                    name: "ALIGN".into(),
                    intermediate: Phi::AccumulatedConstraints,
                    last: Phi::gated(Phi::And(vec![Phi::Desirability, Phi::user("align")])),
                    target: Some(target),
                },
            ));
        }
        v
    }
}

#[test]
fn a_users_mechanism_takes_part_in_a1_by_its_role() {
    let e = a1_script();
    let mut paper = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
    assert_eq!(paper.decide(&input(0.0, Some(5.0)), &e).record.chosen, SR);
    let mut ours = AffectiveController::<2>::new(ResponseConfig::paper())
        .unwrap()
        .with_proposal(WithAlign);
    let d = ours.decide(&input(0.0, Some(5.0)), &e);
    assert_eq!(d.record.chosen, "ALIGN");
    assert_eq!(d.action, Vector2::new(0.5, 0.5));
    assert_eq!(d.record.next_algorithm, Algorithm::A1); // a goal role
    let rec = d.record.mechanism("ALIGN").unwrap();
    assert_eq!(rec.kind, None);
    // `ProposedMechanism::user` left the algorithm to the controller.
    assert_eq!(rec.proposed_by, Algorithm::A1);
    assert_eq!(
        d.record.mechanism(SR).unwrap().kind,
        Some(appraise_idiom::MechanismKind::StateReach)
    );
}

/// A replaced set without constraint avoidance.
#[derive(Debug)]
struct NoCa;
impl MechanismProposal<2> for NoCa {
    fn propose(&self, a: Algorithm, ctx: &ProposalContext<'_, 2>) -> Vec<ProposedMechanism<2>> {
        PaperProposal::default()
            .propose(a, ctx)
            .into_iter()
            .filter(|p| p.role != Role::ConstraintAvoidance)
            .collect()
    }
}

#[test]
fn a_proposal_missing_a_role_is_an_error() {
    let mut c = AffectiveController::<2>::new(ResponseConfig::paper())
        .unwrap()
        .with_proposal(NoCa);
    let err = c
        .try_decide(&input(0.0, Some(5.0)), &a1_script())
        .unwrap_err();
    assert_eq!(
        err,
        DecisionError::MissingRole {
            algorithm: Algorithm::A1,
            role: "constraint-avoidance"
        }
    );
}

/// Answers every mechanism with the evaluation of "SR".
struct Misnaming(ScriptedEvaluator<2, 2>);
impl MechanismEvaluator<2, 2> for Misnaming {
    fn evaluate(&self, r: &EvaluationRequest<'_, 2>, rng: &mut DecisionRng) -> Evaluation<2, 2> {
        let mut e = self.0.evaluate(r, rng);
        if r.mechanism.name() == SRE {
            e.mechanism = SR.into();
        }
        e
    }
}

#[test]
fn an_evaluation_under_another_name_is_an_error_not_a_panic() {
    let mut c = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
    let err = c
        .try_decide(&input(0.0, Some(5.0)), &Misnaming(a1_script()))
        .unwrap_err();
    assert_eq!(
        err,
        DecisionError::MisnamedEvaluation {
            asked: SRE.into(),
            returned: SR.into()
        }
    );
    assert!(err.to_string().contains("SRE"));
    let mut aks = AksController::new();
    let e = Misnaming(ScriptedEvaluator::new());
    assert!(Controller::<2, 2>::try_decide(&mut aks, &input(0.0, None), &e).is_ok());
}

/// Refuses mechanisms reading user appraisals.
struct NoUserAppraisals(ScriptedEvaluator<2, 2>);
impl MechanismEvaluator<2, 2> for NoUserAppraisals {
    fn evaluate(&self, r: &EvaluationRequest<'_, 2>, rng: &mut DecisionRng) -> Evaluation<2, 2> {
        self.0.evaluate(r, rng)
    }
    fn model(&self) -> &dyn ModelQueries<2> {
        self
    }
}

impl ModelQueries<2> for NoUserAppraisals {
    fn check(&self, m: &dyn AttentionMechanism<2>) -> Result<(), String> {
        let mut user = false;
        m.last().visit_user(&mut |_| user = true);
        if user {
            Err("no user appraisals here".into())
        } else {
            Ok(())
        }
    }
}

#[test]
fn an_unevaluable_mechanism_is_an_error() {
    let mut c = AffectiveController::<2>::new(ResponseConfig::paper())
        .unwrap()
        .with_proposal(WithAlign);
    let err = c
        .try_decide(&input(0.0, Some(5.0)), &NoUserAppraisals(a1_script()))
        .unwrap_err();
    assert!(
        matches!(err, DecisionError::Unevaluable { ref mechanism, .. } if mechanism == "ALIGN"),
        "{err}"
    );
}

/// Goal coordinates: the first coordinate doubled.
struct Doubling(ScriptedEvaluator<2, 2>);
impl MechanismEvaluator<2, 2> for Doubling {
    fn evaluate(&self, r: &EvaluationRequest<'_, 2>, rng: &mut DecisionRng) -> Evaluation<2, 2> {
        self.0.evaluate(r, rng)
    }
    fn model(&self) -> &dyn ModelQueries<2> {
        self
    }
}

impl ModelQueries<2> for Doubling {
    fn goal_coordinates(&self, s: &SVector<f64, 2>) -> SVector<f64, 2> {
        Vector2::new(2.0 * s[0], 0.0)
    }
}

/// Records the targets of the mechanisms it evaluates.
#[test]
fn goals_on_goal_coordinates_take_their_baseline_from_the_projection() {
    let s = IsoGaussian::new(Vector2::new(1.0, 0.0), 0.1);
    let g = IsoGaussian::new(Vector2::new(4.0, 0.0), 0.1);
    let ctx = ProposalContext {
        state: &s,
        goal: Some(&g),
        backtracking: &[],
        seed: 1,
        goal_coordinates: Some(Doubling(ScriptedEvaluator::new()).goal_coordinates(&s.mean)),
        backtracking_goal_coordinates: &[],
        goal_space: None,
        goal_distance: None,
    };
    let on = PaperProposal {
        goal_on_goal_coordinates: true,
        backtracking_on_goal_coordinates: false,
    };
    let p = on.propose(Algorithm::A1, &ctx);
    let t: &Target<2> = p[1].mechanism.target().unwrap();
    assert!(t.on_goal_coordinates);
    // g(μ) = (2, 0): half the squared standardised distance to (4, 0) is 2² / (2 · 0.01).
    assert!((t.baseline - 200.0).abs() < 1e-9, "{}", t.baseline);
    let off = PaperProposal::default().propose(Algorithm::A1, &ctx);
    assert!(!off[1].mechanism.target().unwrap().on_goal_coordinates);
}

#[test]
fn path_shortcuts_measure_in_the_state_space() {
    let angles = StateSpace::euclidean().with_angle(0);
    let at = |x: f64| IsoGaussian::new(Vector2::new(x, 0.0), 0.1).in_space(angles);
    // A detour across the wrap: π − 0.05 → 1.0 → 0.0 → −π + 0.05 (0.1 from the start).
    let mut tree = StateTree::<2>::new();
    for (k, x) in [-PI + 0.05, 0.0, 1.0, PI - 0.05].into_iter().enumerate() {
        tree.visit(k, at(x));
    }
    let mut rng = appraise_idiom::stream_rng(1, 1);
    tree.set_path_to_backtrack(&mut rng);
    assert_eq!(tree.path(), &[2, 1, 0]);
    // On the wrapped space the start is 0.1 away: the shortcut jumps straight to it.
    let mut wrapped = tree.clone();
    assert_eq!(wrapped.shortcut_path(0.2), 2);
    assert_eq!(wrapped.path(), &[0]);
    // Euclidean, the same means are 2π − 0.1 apart: nothing to cut.
    let mut flat = StateTree::<2>::new();
    for (k, x) in [-PI + 0.05, 0.0, 1.0, PI - 0.05].into_iter().enumerate() {
        flat.visit(k, IsoGaussian::new(Vector2::new(x, 0.0), 0.1));
    }
    flat.set_path_to_backtrack(&mut rng);
    assert_eq!(flat.shortcut_path(0.2), 0);
}

#[test]
fn sighted_backtracking_measures_in_the_state_space() {
    // Backtracking from θ = π − 0.05 towards a state at −π + 0.45: 0.5 away on the circle.
    let angles = StateSpace::euclidean().with_angle(0);
    let at = |x: f64| IsoGaussian::new(Vector2::new(x, 0.0), 0.1).in_space(angles);
    let mut config = ResponseConfig::paper();
    config.sighted_backtracking = Some(SightedBacktracking {
        range: 1.0,
        step: 0.2,
    });
    let mut c = AffectiveController::<2>::new(config).unwrap();
    let mut e = ScriptedEvaluator::<2, 2>::new()
        .with(CA, ap(1.0, 0.0, 0.0, 0.0), Vector2::new(0.0, 0.0))
        .with(E, ap(1.0, 0.0, 0.9, 0.1), Vector2::new(0.1, 0.0))
        .with(EP, ap(1.0, 0.0, 0.9, 0.1), Vector2::new(0.1, 0.0));
    e.clear_to = vec![(-4.0, 4.0)];
    let go = |c: &mut AffectiveController<2>, e: &ScriptedEvaluator<2, 2>, x: f64| {
        c.decide(
            &DecisionInput {
                state: at(x),
                goal: None,
                seed: 1,
            },
            e,
        )
    };
    go(&mut c, &e, -PI + 0.45);
    go(&mut c, &e, PI - 0.05);
    // Nothing informative any more: A2 → A3, SR towards the backtracking states.
    e.set(E, ap(1.0, 0.0, 0.0, 0.0), vec![Vector2::zeros()]);
    e.set(EP, ap(1.0, 0.0, 0.0, 0.0), vec![Vector2::zeros()]);
    e.set(
        "SR[bt 0]",
        ap(1.0, 0.9, 0.0, 0.0),
        vec![Vector2::new(0.2, 0.0)],
    );
    let d = go(&mut c, &e, PI - 0.05);
    let t = d
        .record
        .mechanism("SR[bt 0]")
        .expect("backtracking towards the start")
        .target
        .clone()
        .unwrap()
        .mean;
    // A step of 0.2 the short way, across the wrap: from π − 0.05 to −π + 0.15.
    assert!((t[0] - (-PI + 0.15)).abs() < 1e-9, "{t:?}");
}
