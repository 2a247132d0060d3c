//! Deliberate attention evaluation: how a mechanism's posterior and expected appraisals are
//! obtained ([`MechanismEvaluator`]: one [`evaluate`](MechanismEvaluator::evaluate), and the
//! model-side queries behind one accessor, [`ModelQueries`]), and the real one
//! ([`SviEvaluator`]).

use appraise_idiom::{
    AttentionMechanism, DecisionModel, DecisionRng, PerceptionModel, PlanningModel, StateSpace,
    information_gain,
};
use appraise_svi::{Evaluation, SviConfig, SviError};
use nalgebra::SVector;
use std::time::Instant;

/// What one evaluation is asked for: the mechanism, and how its inference starts and ends.
#[derive(Clone, Copy)]
pub struct EvaluationRequest<'a, const DS: usize> {
    /// The deliberate attention mechanism `x_A` to evaluate.
    pub mechanism: &'a dyn AttentionMechanism<DS>,
    /// The previous decision's fitted guide `φ` of the same mechanism and target
    /// ([`Evaluation::guide`]), for a warm start ([`SviConfig::warm_start`]); an evaluator may
    /// ignore it.
    pub warm: Option<&'a [f64]>,
    /// A wall-clock deadline for the inference ([`Controller::try_decide_within`]): stop then
    /// and evaluate the guide reached so far (anytime). `None`: the full budget.
    ///
    /// [`Controller::try_decide_within`]: crate::Controller::try_decide_within
    pub deadline: Option<Instant>,
}

impl<'a, const DS: usize> EvaluationRequest<'a, DS> {
    /// A request for `mechanism`, cold, without a deadline.
    pub fn new(mechanism: &'a dyn AttentionMechanism<DS>) -> Self {
        Self {
            mechanism,
            warm: None,
            deadline: None,
        }
    }
}

/// Evaluates one deliberate attention mechanism: infers its posterior over motor actions
/// `q_φ(Z_Mb) ≈ p(Z_Mb | x_A = 1)` (Eq. 3) and the expected appraisals of effectuating it.
///
/// A downstream implementor writes [`evaluate`](Self::evaluate); an evaluator that knows its
/// models also returns them from [`model`](Self::model) (the default knows nothing, which
/// turns off the options that ask the model, such as sighted or frontier backtracking).
///
/// The controller calls `evaluate` from several threads at once (one call per mechanism), each
/// call with its own random stream, so an implementation must be [`Sync`] and should draw every
/// random choice from `rng` only.
pub trait MechanismEvaluator<const DS: usize, const DA: usize>: Sync {
    /// Evaluate `request.mechanism` with the random stream `rng`.
    fn evaluate(
        &self,
        request: &EvaluationRequest<'_, DS>,
        rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA>;

    /// The model-side queries of the controller (goal coordinates, clear ways, information at
    /// a state, whether a mechanism can be evaluated). The default answers every query with
    /// its neutral default ([`ModelQueries`]).
    fn model(&self) -> &dyn ModelQueries<DS> {
        &NoModel
    }
}

/// What the controller asks of the decision's models beside evaluations; every method has a
/// neutral default, so an implementor writes only what its options need.
pub trait ModelQueries<const DS: usize> {
    /// Whether `mechanism` can be evaluated (e.g. every user appraisal it reads exists,
    /// [`DecisionModel::check`]); the controller asks before evaluating and reports a failure as
    /// an error. The default accepts every mechanism.
    fn check(&self, mechanism: &dyn AttentionMechanism<DS>) -> Result<(), String> {
        let _ = mechanism;
        Ok(())
    }

    /// The goal coordinates `g(state)` ([`PlanningModel::goal_coordinates`]): the baseline of
    /// targets on goal coordinates and, for backtracking towards goal coordinates, the visited
    /// states'. The default is the state itself.
    fn goal_coordinates(&self, state: &SVector<f64, DS>) -> SVector<f64, DS> {
        *state
    }

    /// The space of the goal coordinates ([`PlanningModel::goal_space`]), `None` when unknown
    /// (the default: then the state's own space is used).
    fn goal_space(&self) -> Option<StateSpace<DS>> {
        None
    }

    /// The planning model's distance from `state` to the goal
    /// ([`PlanningModel::goal_distance`]), if it has one: the baseline of a goal target that
    /// measures it ([`Target::on_goal_distance`](appraise_idiom::Target::on_goal_distance)).
    /// The default has none.
    fn goal_distance(&self, state: &SVector<f64, DS>) -> Option<f64> {
        let _ = state;
        None
    }

    /// Whether the straight way between two states is known to be clear
    /// ([`PerceptionModel::way_is_clear`]); used only by sighted backtracking
    /// ([`ResponseConfig::sighted_backtracking`](crate::ResponseConfig::sighted_backtracking)).
    /// The default answers `false`.
    fn way_is_clear(&self, from: &SVector<f64, DS>, to: &SVector<f64, DS>) -> bool {
        let _ = (from, to);
        false
    }

    /// The way from `from` to the nearest place where the memory offers information
    /// ([`PerceptionModel::way_to_information`]); used only by frontier backtracking
    /// ([`BacktrackingTarget::Frontier`](crate::BacktrackingTarget::Frontier)). The default
    /// knows of none.
    fn way_to_information(&self, from: &SVector<f64, DS>) -> Option<Vec<SVector<f64, DS>>> {
        let _ = from;
        None
    }

    /// The information gain `P(z_i = 1)` the current memory offers at state `state` itself (no
    /// inference: the appraisal of Eq. 3 at one point, over
    /// [`SviEvaluator::REAPPRAISAL_CONTEXTS`] times the usual number of contexts); used only by
    /// reappraised backtracking
    /// ([`BacktrackingTarget::Reappraised`](crate::BacktrackingTarget::Reappraised)). The
    /// default answers 0.
    fn information_at(&self, state: &SVector<f64, DS>, rng: &mut DecisionRng) -> f64 {
        let _ = (state, rng);
        0.0
    }
}

/// The model of an evaluator that knows none: every query's default.
struct NoModel;

impl<const DS: usize> ModelQueries<DS> for NoModel {}

/// Evaluations stopped at a wall-clock deadline ([`Controller::try_decide_within`]).
///
/// [`Controller::try_decide_within`]: crate::Controller::try_decide_within
pub(crate) struct WithDeadline<'e, const DS: usize, const DA: usize> {
    pub(crate) inner: &'e dyn MechanismEvaluator<DS, DA>,
    pub(crate) deadline: Instant,
}

impl<const DS: usize, const DA: usize> MechanismEvaluator<DS, DA> for WithDeadline<'_, DS, DA> {
    fn evaluate(
        &self,
        request: &EvaluationRequest<'_, DS>,
        rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA> {
        let deadline = request
            .deadline
            .map_or(self.deadline, |d| d.min(self.deadline));
        let request = EvaluationRequest {
            deadline: Some(deadline),
            ..*request
        };
        self.inner.evaluate(&request, rng)
    }

    fn model(&self) -> &dyn ModelQueries<DS> {
        self.inner.model()
    }
}

/// The real deliberate attention evaluation: SVI on one decision model
/// ([`appraise_svi::Svi`]).
///
/// A decision model is conditioned on the current state and memory, so build one evaluator per
/// decision.
pub struct SviEvaluator<'d, 'a, M, P, const DS: usize, const DA: usize> {
    decision: &'d DecisionModel<'a, M, P, DS, DA>,
    config: SviConfig,
}

impl<'d, 'a, M, P, const DS: usize, const DA: usize> SviEvaluator<'d, 'a, M, P, DS, DA>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    /// How many times the usual `information_gain_subsampling` contexts
    /// [`ModelQueries::information_at`] appraises: one point appraisal stands for the whole
    /// trajectory sample set of a mechanism.
    pub const REAPPRAISAL_CONTEXTS: usize = 10;

    /// An evaluator of `decision` with `config`, which is validated here (the only way SVI can
    /// fail).
    pub fn new(
        decision: &'d DecisionModel<'a, M, P, DS, DA>,
        config: SviConfig,
    ) -> Result<Self, SviError> {
        config.validate(DA)?;
        Ok(Self { decision, config })
    }

    /// The SVI configuration.
    pub fn config(&self) -> &SviConfig {
        &self.config
    }
}

impl<M, P, const DS: usize, const DA: usize> MechanismEvaluator<DS, DA>
    for SviEvaluator<'_, '_, M, P, DS, DA>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    fn evaluate(
        &self,
        request: &EvaluationRequest<'_, DS>,
        rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA> {
        let mut svi =
            appraise_svi::Svi::new(self.decision, request.mechanism).config(self.config.clone());
        if let Some(guide) = request.warm {
            svi = svi.warm_start_from(guide);
        }
        if let Some(deadline) = request.deadline {
            svi = svi.deadline(deadline);
        }
        svi.run(rng)
            .expect("the SVI configuration was validated in SviEvaluator::new")
    }

    fn model(&self) -> &dyn ModelQueries<DS> {
        self
    }
}

impl<M, P, const DS: usize, const DA: usize> ModelQueries<DS> for SviEvaluator<'_, '_, M, P, DS, DA>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    fn check(&self, mechanism: &dyn AttentionMechanism<DS>) -> Result<(), String> {
        self.decision.check(mechanism).map_err(|e| e.to_string())
    }

    fn goal_coordinates(&self, state: &SVector<f64, DS>) -> SVector<f64, DS> {
        self.decision.planning.goal_coordinates(state)
    }

    fn goal_space(&self) -> Option<StateSpace<DS>> {
        Some(self.decision.planning.goal_space())
    }

    fn goal_distance(&self, state: &SVector<f64, DS>) -> Option<f64> {
        self.decision.planning.goal_distance(state)
    }

    fn way_is_clear(&self, from: &SVector<f64, DS>, to: &SVector<f64, DS>) -> bool {
        self.decision.perception.way_is_clear(from, to)
    }

    fn way_to_information(&self, from: &SVector<f64, DS>) -> Option<Vec<SVector<f64, DS>>> {
        self.decision.perception.way_to_information(from)
    }

    fn information_at(&self, state: &SVector<f64, DS>, rng: &mut DecisionRng) -> f64 {
        let mut params = self.decision.params.clone();
        params.information_gain_subsampling *= Self::REAPPRAISAL_CONTEXTS;
        let mut contexts = Vec::new();
        information_gain::<f64, DS, P>(&params, self.decision.perception, state, rng, &mut contexts)
    }
}
