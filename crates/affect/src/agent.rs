//! The generic agent loop: observe → past states → decide → act, once for every application.
//!
//! An application implements [`Environment`] (Gymnasium-like: the models of the current state,
//! the goal, and [`step`](Environment::step) that executes an action); [`run_agent`] runs any
//! [`Controller`] on it. [`decide`] and [`past_states`] are the loop's parts, for applications
//! that drive the loop themselves.

use crate::config::ConfigError;
use crate::controller::{Controller, ControllerView, Decision, DecisionError, DecisionInput};
use crate::evaluator::SviEvaluator;
use crate::proposal::Algorithm;
use appraise_idiom::{
    AppraisalParams, DecisionModel, IsoGaussian, PerceptionModel, PlanningModel, derive_seed,
};
use appraise_svi::{SviConfig, SviError};
use nalgebra::SVector;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// The environment side of the agent loop: what the world tells the agent before a decision,
/// and what an action does.
pub trait Environment<const DS: usize, const DA: usize> {
    /// The planning model at the current state.
    type Planning: PlanningModel<DS, DA>;
    /// The perception model on the current memory (it may borrow the environment).
    type Perception<'a>: PerceptionModel<DS>
    where
        Self: 'a;

    /// The planning model at the current state (`p(z_s^t)` is its
    /// [`current_state`](PlanningModel::current_state)).
    fn planning(&self) -> Self::Planning;

    /// The perception model on the current memory.
    fn perception(&self) -> Self::Perception<'_>;

    /// `p(Z_s^*)`, the goal, if one is given.
    fn goal(&self) -> Option<IsoGaussian<DS>>;

    /// The remembered past states of a decision from the states decisions were made at
    /// (`history`, oldest first). Default: [`past_states`], the last `l`.
    fn past_states(
        &self,
        planning: &Self::Planning,
        history: &[SVector<f64, DS>],
        l: usize,
    ) -> Vec<IsoGaussian<DS>> {
        past_states(planning, history, l)
    }

    /// Whether the goal is reached (checked before the first decision; default `false`).
    fn reached_goal(&self) -> bool {
        false
    }

    /// Whether the episode is over for another reason before a decision (default `false`).
    fn is_done(&self) -> bool {
        false
    }

    /// Execute `action` (Gymnasium's `step`).
    fn step(&mut self, action: &SVector<f64, DA>) -> StepResult;

    /// Gymnasium's `reset(seed)`: back to the start of an episode, whatever randomness the
    /// environment has drawn from `seed`. [`run_agent`] does not call it (it runs the
    /// environment as given); a loop over episodes does. The default does nothing.
    fn reset(&mut self, seed: u64) {
        let _ = seed;
    }
}

/// What one action did (Gymnasium's `terminated` and `truncated` told apart).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepResult {
    /// The motion was stopped by a constraint (an obstacle).
    pub collided: bool,
    /// The goal is reached.
    pub reached_goal: bool,
    /// The episode ended in a terminal state of the task (the goal reached, a failure).
    pub terminated: bool,
    /// The episode was cut short for a reason outside the task (a time limit of the
    /// environment's own).
    pub truncated: bool,
}

impl StepResult {
    /// Whether the episode is over: `terminated || truncated`.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// The agent's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentConfig {
    /// Appraisal parameters.
    pub params: AppraisalParams,
    /// The inference configuration.
    pub svi: SviConfig,
    /// At most this many decisions.
    pub max_steps: usize,
}

/// A failed decision.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The inference configuration is invalid.
    #[error(transparent)]
    Svi(#[from] SviError),
    /// The controller could not decide.
    #[error(transparent)]
    Decision(#[from] DecisionError),
    /// The controller's configuration is invalid (building it, e.g.
    /// [`AffectiveController::new`](crate::AffectiveController::new), failed).
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// One step of the loop, as handed to the observer.
pub struct AgentStep<'a, const DS: usize, const DA: usize> {
    /// The decision step.
    pub step: usize,
    /// The mean of `p(z_s^t)` the decision was made at.
    pub state: SVector<f64, DS>,
    /// The decision.
    pub decision: &'a Decision<DS, DA>,
    /// What the action did.
    pub result: StepResult,
    /// Wall time of the decision (models, inference and response).
    pub decision_time: Duration,
    /// The controller after the decision, read-only: its state tree, backtracking path and
    /// the decision's targets ([`Controller::view`]).
    pub controller: ControllerView<'a, DS>,
}

/// The result of [`run_agent`].
#[derive(Clone, Debug, PartialEq)]
pub struct AgentOutcome<const DS: usize> {
    /// Whether the goal was reached.
    pub reached_goal: bool,
    /// Decisions taken.
    pub steps: usize,
    /// Steps whose action collided.
    pub collisions: usize,
    /// The state means decisions were made at, in order.
    pub history: Vec<SVector<f64, DS>>,
    /// Wall time of the whole loop.
    pub wall_time: Duration,
    /// Whether the loop stopped at `config.max_steps` decisions with the episode not over
    /// (Gymnasium's `truncated`), or the last step said so.
    pub truncated: bool,
    /// Impasses met, by algorithm and kind (`"A1 no-change"`: [`ImpasseRecord`]'s algorithm and
    /// [`Impasse`](crate::response::Impasse) in its `Debug` form).
    ///
    /// [`ImpasseRecord`]: crate::record::ImpasseRecord
    pub impasses: BTreeMap<String, usize>,
    /// Decisions whose action was a fallback to ConstraintAvoidance, by the algorithm that fell
    /// back.
    pub fallbacks: BTreeMap<Algorithm, usize>,
    /// Wall time of the decisions by the algorithm that produced their action (the last of
    /// [`DecisionRecord::algorithms`](crate::record::DecisionRecord::algorithms)), seconds.
    pub decision_seconds: BTreeMap<Algorithm, f64>,
}

/// The remembered past states of progress `Z_WM\b^{t−}`: the last `l` states of `history`
/// (oldest first), most recent first, as `planning`'s remembered-state distributions.
pub fn past_states<M: PlanningModel<DS, DA>, const DS: usize, const DA: usize>(
    planning: &M,
    history: &[SVector<f64, DS>],
    l: usize,
) -> Vec<IsoGaussian<DS>> {
    history
        .iter()
        .rev()
        .take(l)
        .map(|s| planning.remembered_state(s))
        .collect()
}

/// One decision: the decision model from the planning and perception models and the past
/// states of `history`, an [`SviEvaluator`] on it, and the controller's
/// [`try_decide`](Controller::try_decide).
#[allow(clippy::too_many_arguments)]
pub fn decide<M, P, const DS: usize, const DA: usize>(
    controller: &mut dyn Controller<DS, DA>,
    planning: &M,
    perception: &P,
    goal: Option<IsoGaussian<DS>>,
    history: &[SVector<f64, DS>],
    params: &AppraisalParams,
    svi: &SviConfig,
    seed: u64,
) -> Result<Decision<DS, DA>, AgentError>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    let past = past_states(planning, history, params.l);
    decide_with_past(
        controller, planning, perception, goal, &past, params, svi, seed,
    )
}

/// [`decide`] with the remembered past states given (most recent first).
#[allow(clippy::too_many_arguments)]
pub fn decide_with_past<M, P, const DS: usize, const DA: usize>(
    controller: &mut dyn Controller<DS, DA>,
    planning: &M,
    perception: &P,
    goal: Option<IsoGaussian<DS>>,
    past: &[IsoGaussian<DS>],
    params: &AppraisalParams,
    svi: &SviConfig,
    seed: u64,
) -> Result<Decision<DS, DA>, AgentError>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    let decision_model = DecisionModel {
        planning,
        perception,
        params,
        past_states: past,
    };
    let evaluator = SviEvaluator::new(&decision_model, svi.clone())?;
    let input = DecisionInput {
        state: planning.current_state(),
        goal,
        seed,
    };
    Ok(controller.try_decide(&input, &evaluator)?)
}

/// Run `controller` on `env` until the goal is reached, the environment is done or
/// `config.max_steps` decisions were taken, calling `observe` after every step.
///
/// Decision `t` uses the seed `derive_seed(seed, t)`, so a run is reproducible on any number of
/// threads.
pub fn run_agent<E, const DS: usize, const DA: usize>(
    env: &mut E,
    controller: &mut dyn Controller<DS, DA>,
    config: &AgentConfig,
    seed: u64,
    mut observe: impl FnMut(&E, &AgentStep<'_, DS, DA>),
) -> Result<AgentOutcome<DS>, AgentError>
where
    E: Environment<DS, DA>,
{
    let t0 = Instant::now();
    let mut history: Vec<SVector<f64, DS>> = Vec::new();
    let mut reached = env.reached_goal();
    let mut collisions = 0;
    let mut step = 0;
    let mut impasses = BTreeMap::new();
    let mut fallbacks = BTreeMap::new();
    let mut decision_seconds = BTreeMap::new();
    let mut truncated = false;
    while !reached && step < config.max_steps {
        if env.is_done() {
            break;
        }
        let t = Instant::now();
        let planning = env.planning();
        let state = planning.current_state().mean;
        let decision = {
            let perception = env.perception();
            let past = env.past_states(&planning, &history, config.params.l);
            decide_with_past(
                controller,
                &planning,
                &perception,
                env.goal(),
                &past,
                &config.params,
                &config.svi,
                derive_seed(seed, step as u64),
            )?
        };
        let decision_time = t.elapsed();
        history.push(state);
        let result = env.step(&decision.action);
        reached = result.reached_goal;
        collisions += usize::from(result.collided);
        let record = &decision.record;
        for i in &record.impasses {
            *impasses
                .entry(format!("{} {:?}", i.algorithm, i.impasse))
                .or_insert(0) += 1;
        }
        if let Some(&last) = record.algorithms.last() {
            if record.fallback {
                *fallbacks.entry(last).or_insert(0) += 1;
            }
            *decision_seconds.entry(last).or_insert(0.0) += decision_time.as_secs_f64();
        }
        truncated = result.truncated;
        observe(
            env,
            &AgentStep {
                step,
                state,
                decision: &decision,
                result,
                decision_time,
                controller: controller.view(),
            },
        );
        step += 1;
        if result.done() {
            break;
        }
    }
    let over = reached || env.is_done();
    Ok(AgentOutcome {
        reached_goal: reached,
        steps: step,
        collisions,
        history,
        wall_time: t0.elapsed(),
        truncated: truncated || (!over && step >= config.max_steps),
        impasses,
        fallbacks,
        decision_seconds,
    })
}
