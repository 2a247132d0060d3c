//! Deliberate attention evaluation: how a mechanism's posterior and expected appraisals are
//! obtained ([`MechanismEvaluator`]), the real one ([`SviEvaluator`]) and a scripted one for tests
//! ([`ScriptedEvaluator`]).

use appraise_idiom::{
    Appraisals, AttentionMechanism, DecisionModel, DecisionRng, PerceptionModel, PlanningModel,
    StateSpace, information_gain,
};
pub use appraise_svi::Evaluation;
use appraise_svi::{SviConfig, SviError};
use nalgebra::SVector;
use std::collections::BTreeMap;
use std::sync::Mutex;
use std::time::Duration;

/// Evaluates one deliberate attention mechanism: infers its posterior over motor actions and the
/// expected appraisals of effectuating it.
///
/// The controller calls it from several threads at once (one call per mechanism), each call with
/// its own random stream, so an implementation must be [`Sync`] and should draw every random
/// choice from `rng` only.
pub trait MechanismEvaluator<const DS: usize, const DA: usize>: Sync {
    /// Evaluate `mechanism` with the random stream `rng`.
    fn evaluate(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA>;

    /// [`evaluate`](Self::evaluate) starting from `warm`, the previous decision's fitted guide of
    /// the same mechanism and target ([`Evaluation::guide`]), for a warm start
    /// ([`SviConfig::warm_start`]). The default ignores `warm`.
    fn evaluate_warm(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        warm: Option<&[f64]>,
        rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA> {
        let _ = warm;
        self.evaluate(mechanism, rng)
    }

    /// Whether the straight way between two states is known to be clear
    /// ([`PerceptionModel::way_is_clear`]); used only by sighted backtracking
    /// ([`ResponseConfig::sighted_backtracking`](crate::ResponseConfig::sighted_backtracking)).
    /// The default answers `false`.
    fn way_is_clear(&self, from: &SVector<f64, DS>, to: &SVector<f64, DS>) -> bool {
        let _ = (from, to);
        false
    }

    /// The information gain `P(z_i = 1)` the current memory offers at state `state` itself (no
    /// inference: the appraisal of Eq. 3 at one point, over [`REAPPRAISAL_CONTEXTS`] times the
    /// usual number of contexts); used only by reappraised backtracking
    /// ([`BacktrackingTarget::Reappraised`](crate::BacktrackingTarget::Reappraised)). The
    /// default answers 0.
    fn information_at(&self, state: &SVector<f64, DS>, rng: &mut DecisionRng) -> f64 {
        let _ = (state, rng);
        0.0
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

    /// Whether `mechanism` can be evaluated (e.g. every user appraisal it reads exists,
    /// [`DecisionModel::check`]); the controller asks before evaluating and reports a failure as
    /// an error. The default accepts every mechanism.
    fn check(&self, mechanism: &dyn AttentionMechanism<DS>) -> Result<(), String> {
        let _ = mechanism;
        Ok(())
    }

    /// The way from `from` to the nearest place where the memory offers information
    /// ([`PerceptionModel::way_to_information`]); used only by frontier backtracking
    /// ([`BacktrackingTarget::Frontier`](crate::BacktrackingTarget::Frontier)). The default
    /// knows of none.
    fn way_to_information(&self, from: &SVector<f64, DS>) -> Option<Vec<SVector<f64, DS>>> {
        let _ = from;
        None
    }
}

/// How many times the usual `information_gain_subsampling` contexts
/// [`MechanismEvaluator::information_at`] appraises: one point appraisal stands for the whole
/// trajectory sample set of a mechanism.
pub const REAPPRAISAL_CONTEXTS: usize = 10;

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
        mechanism: &dyn AttentionMechanism<DS>,
        rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA> {
        appraise_svi::Svi::new(self.decision, mechanism)
            .config(self.config.clone())
            .run(rng)
            .expect("the SVI configuration was validated in SviEvaluator::new")
    }

    fn evaluate_warm(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        warm: Option<&[f64]>,
        rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA> {
        let svi = appraise_svi::Svi::new(self.decision, mechanism).config(self.config.clone());
        match warm {
            Some(guide) => svi.warm_start_from(guide),
            None => svi,
        }
        .run(rng)
        .expect("the SVI configuration was validated in SviEvaluator::new")
    }

    fn way_is_clear(&self, from: &SVector<f64, DS>, to: &SVector<f64, DS>) -> bool {
        self.decision.perception.way_is_clear(from, to)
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

    fn check(&self, mechanism: &dyn AttentionMechanism<DS>) -> Result<(), String> {
        self.decision.check(mechanism).map_err(|e| e.to_string())
    }

    fn way_to_information(&self, from: &SVector<f64, DS>) -> Option<Vec<SVector<f64, DS>>> {
        self.decision.perception.way_to_information(from)
    }

    fn information_at(&self, state: &SVector<f64, DS>, rng: &mut DecisionRng) -> f64 {
        let mut params = self.decision.params.clone();
        params.information_gain_subsampling *= REAPPRAISAL_CONTEXTS;
        let mut contexts = Vec::new();
        information_gain::<f64, DS, P>(&params, self.decision.perception, state, rng, &mut contexts)
    }
}

/// What a [`ScriptedEvaluator`] returns for one mechanism name.
#[derive(Clone, Debug, PartialEq)]
pub struct Script<const DA: usize> {
    /// The expected appraisals.
    pub expected: Appraisals,
    /// The action plan (`[0]` is executed).
    pub action_plan: Vec<SVector<f64, DA>>,
}

/// A stub [`MechanismEvaluator`] that returns scripted expected appraisals and plans per
/// mechanism name, and logs the names it was asked for: for table-driven tests of the responses.
///
/// A name without a script gets [`ScriptedEvaluator::fallback`] appraisals and a zero plan.
#[derive(Debug, Default)]
pub struct ScriptedEvaluator<const DS: usize, const DA: usize> {
    scripts: BTreeMap<String, Script<DA>>,
    /// The appraisals of mechanisms without a script (all zero by default).
    pub fallback: Appraisals,
    /// [`MechanismEvaluator::way_is_clear`] answers `true` when the destination's first
    /// coordinate lies in one of these closed intervals.
    pub clear_to: Vec<(f64, f64)>,
    /// [`MechanismEvaluator::information_at`] answers 0.5 for states whose first coordinate lies
    /// in one of these closed intervals, 0 elsewhere.
    pub informative_at: Vec<(f64, f64)>,
    /// What [`MechanismEvaluator::way_to_information`] answers, from any state.
    pub way_to_information: Option<Vec<SVector<f64, DS>>>,
    calls: Mutex<Vec<String>>,
}

impl<const DS: usize, const DA: usize> ScriptedEvaluator<DS, DA> {
    /// An evaluator without scripts.
    pub fn new() -> Self {
        Self::default()
    }

    /// Script `name` to return `expected` and a one-step plan of `action`.
    pub fn with(
        mut self,
        name: impl Into<String>,
        expected: Appraisals,
        action: SVector<f64, DA>,
    ) -> Self {
        self.set(name, expected, vec![action]);
        self
    }

    /// Script `name` to return `expected` and `action_plan`.
    pub fn set(
        &mut self,
        name: impl Into<String>,
        expected: Appraisals,
        action_plan: Vec<SVector<f64, DA>>,
    ) {
        self.scripts.insert(
            name.into(),
            Script {
                expected,
                action_plan,
            },
        );
    }

    /// Every name evaluated so far, in call order (parallel calls in arbitrary order).
    pub fn calls(&self) -> Vec<String> {
        self.calls.lock().expect("not poisoned").clone()
    }

    /// Forget the logged calls.
    pub fn clear_calls(&self) {
        self.calls.lock().expect("not poisoned").clear();
    }
}

impl<const DS: usize, const DA: usize> MechanismEvaluator<DS, DA> for ScriptedEvaluator<DS, DA> {
    fn evaluate(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        _rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA> {
        let name = mechanism.name().to_string();
        self.calls.lock().expect("not poisoned").push(name.clone());
        let (expected, action_plan) = match self.scripts.get(&name) {
            Some(s) => (s.expected, s.action_plan.clone()),
            None => (self.fallback, vec![SVector::zeros()]),
        };
        Evaluation {
            mechanism: name,
            expected,
            motor_plan: action_plan.clone(),
            action_plan,
            trajectories: Vec::new(),
            samples: vec![expected],
            component_weights: vec![1.0],
            final_loss: 0.0,
            inference_time: Duration::ZERO,
            appraisal_time: Duration::ZERO,
            guide: Vec::new(),
            warm_started: false,
        }
    }

    fn way_is_clear(&self, _from: &SVector<f64, DS>, to: &SVector<f64, DS>) -> bool {
        first_coordinate_in(&self.clear_to, to)
    }

    fn way_to_information(&self, _from: &SVector<f64, DS>) -> Option<Vec<SVector<f64, DS>>> {
        self.way_to_information.clone()
    }

    fn information_at(&self, state: &SVector<f64, DS>, _rng: &mut DecisionRng) -> f64 {
        if first_coordinate_in(&self.informative_at, state) {
            0.5
        } else {
            0.0
        }
    }
}

/// Whether `state`'s first coordinate lies in one of the closed `intervals`.
fn first_coordinate_in<const DS: usize>(
    intervals: &[(f64, f64)],
    state: &SVector<f64, DS>,
) -> bool {
    intervals.iter().any(|&(a, b)| (a..=b).contains(&state[0]))
}
