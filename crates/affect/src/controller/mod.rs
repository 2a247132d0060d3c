//! The controllers: the affective-response controller (Algorithms A1-A3, Figure 4) and the AKS
//! controller (one fixed mechanism, Eq. 2), behind one [`Controller`] trait.
//!
//! | file | what |
//! |---|---|
//! | `mod.rs` | the [`Controller`] trait, its input, output and error, [`ControllerSpec`] |
//! | `cache.rs` | the evaluations of one decision ([`EvaluationCache`]) and warm guides |
//! | `lazy.rs` | lazy evaluation: deferred mechanisms and what a state promises ([`Promise`]) |
//! | `affective.rs` | [`AffectiveController`]: Figure 3's steps (propose, evaluate, respond) |
//! | `backtracking.rs` | A3's backtracking paths, metrics and sighted backtracking |
//! | `aks.rs` | [`AksController`] |

mod affective;
mod aks;
mod backtracking;
mod cache;
mod lazy;

pub use affective::AffectiveController;
pub use aks::AksController;
pub(crate) use cache::{EvaluationCache, WarmGuide};

use crate::config::ConfigError;
use crate::config::ResponseConfig;
use crate::evaluator::{MechanismEvaluator, WithDeadline};
use crate::proposal::{Algorithm, ProposedMechanism, Role};
use crate::record::{DecisionRecord, ImpasseRecord, Timings};
use crate::tree::{NodeId, StateTree};
use appraise_idiom::{IsoGaussian, Target};
use appraise_svi::Evaluation;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Why a decision could not be made: the evaluator or the proposal broke its contract.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DecisionError {
    /// The evaluator returned an evaluation under another name than the mechanism's.
    #[error(
        "the evaluator was asked for mechanism `{asked}` but returned an evaluation named `{returned}`"
    )]
    MisnamedEvaluation {
        /// The mechanism evaluated.
        asked: String,
        /// The name on the evaluation.
        returned: String,
    },
    /// The evaluator cannot evaluate a proposed mechanism ([`ModelQueries::check`](crate::ModelQueries::check)).
    #[error("mechanism `{mechanism}` cannot be evaluated: {reason}")]
    Unevaluable {
        /// The mechanism.
        mechanism: String,
        /// Why.
        reason: String,
    },
    /// A proposal lacks a mechanism of a role its algorithm needs.
    #[error("the proposal of {algorithm} has no {role} mechanism")]
    MissingRole {
        /// The algorithm.
        algorithm: Algorithm,
        /// The role, in words.
        role: &'static str,
    },
    /// Two proposed mechanisms share a name.
    #[error("the proposal of {algorithm} names two mechanisms `{name}`")]
    DuplicateName {
        /// The algorithm.
        algorithm: Algorithm,
        /// The name.
        name: String,
    },
}

/// The mechanism names of one algorithm's proposal by role, in proposal order.
struct RoleNames {
    ca: String,
    goal: Vec<String>,
    explore: Vec<String>,
}

impl RoleNames {
    fn of<const DS: usize>(
        algorithm: Algorithm,
        proposals: &[ProposedMechanism<DS>],
    ) -> Result<Self, DecisionError> {
        for (i, p) in proposals.iter().enumerate() {
            if proposals[..i].iter().any(|q| q.name() == p.name()) {
                return Err(DecisionError::DuplicateName {
                    algorithm,
                    name: p.name().to_string(),
                });
            }
        }
        let of = |role: fn(&Role) -> bool| -> Vec<String> {
            proposals
                .iter()
                .filter(|p| role(&p.role))
                .map(|p| p.name().to_string())
                .collect()
        };
        let ca = of(|r| *r == Role::ConstraintAvoidance);
        let explore = of(|r| *r == Role::Explore);
        let missing = |role| DecisionError::MissingRole { algorithm, role };
        let ca = match algorithm {
            Algorithm::Aks => String::new(),
            _ => ca
                .into_iter()
                .next()
                .ok_or(missing("constraint-avoidance"))?,
        };
        if matches!(algorithm, Algorithm::A2 | Algorithm::A3) && explore.is_empty() {
            return Err(missing("explore"));
        }
        Ok(Self {
            ca,
            goal: of(|r| *r == Role::Goal),
            explore,
        })
    }
}

/// What one decision is conditioned on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecisionInput<const DS: usize> {
    /// `p(z_s^t)`, the current state distribution.
    pub state: IsoGaussian<DS>,
    /// `p(Z_s^*)`, the goal, if one is given.
    pub goal: Option<IsoGaussian<DS>>,
    /// The decision seed: every random stream of the decision derives from it.
    pub seed: u64,
}

/// The outcome of one decision.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision<const DS: usize, const DA: usize> {
    /// The record (serialisable).
    pub record: DecisionRecord,
    /// The action to execute: the first step of the chosen mechanism's action plan.
    pub action: SVector<f64, DA>,
    /// Every evaluation of the decision, in the order of [`DecisionRecord::mechanisms`].
    pub evaluations: Vec<Evaluation<DS, DA>>,
}

impl<const DS: usize, const DA: usize> Decision<DS, DA> {
    /// The evaluation of the chosen mechanism (always there: a controller checks that every
    /// evaluation carries its mechanism's name, [`DecisionError::MisnamedEvaluation`]).
    pub fn chosen(&self) -> &Evaluation<DS, DA> {
        self.evaluations
            .iter()
            .find(|e| e.mechanism == self.record.chosen)
            .expect("the chosen mechanism was evaluated")
    }
}

/// A read-only view of a controller after a decision, for observers ([`Controller::view`],
/// [`AgentStep::controller`](crate::agent::AgentStep::controller)).
#[derive(Clone, Copy, Debug, Default)]
pub struct ControllerView<'a, const DS: usize> {
    /// The state tree (`None` for a controller without one, such as AKS).
    pub tree: Option<&'a StateTree<DS>>,
    /// The backtracking path `ℙ_BT` as tree nodes, nearest state first (empty when not
    /// backtracking).
    pub path: &'a [NodeId],
    /// The targets `p(Z_s^*)` of the last decision's evaluated mechanisms, by mechanism name,
    /// in evaluation order.
    pub targets: &'a [(String, Target<DS>)],
    /// The algorithm the next decision starts in (`None` before the first decision).
    pub next_algorithm: Option<Algorithm>,
}

/// A controller: turns the current state (and goal) into an action, one decision at a time.
pub trait Controller<const DS: usize, const DA: usize>: Send {
    /// A short name for logs (`"AR"`, `"AKS"`).
    fn name(&self) -> &'static str;

    /// Make one decision: propose, evaluate (with `evaluator`) and respond. A broken evaluator
    /// or proposal (an evaluation under another name, an unevaluable mechanism, a role missing)
    /// is an error, never a panic.
    fn try_decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Decision<DS, DA>, DecisionError>;

    /// [`try_decide`](Self::try_decide) with every evaluation's inference stopped at the
    /// wall-clock `deadline` (anytime: each SVI evaluates the guide it reached,
    /// [`EvaluationRequest::deadline`](crate::EvaluationRequest::deadline)); an evaluation
    /// started after the deadline runs no optimisation step. The decision overruns `deadline` by
    /// the posterior appraisals and the responses. A deadline that is never reached gives the
    /// decision [`try_decide`](Self::try_decide) gives.
    fn try_decide_within(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        deadline: Instant,
    ) -> Result<Decision<DS, DA>, DecisionError> {
        let evaluator = WithDeadline {
            inner: evaluator,
            deadline,
        };
        self.try_decide(input, &evaluator)
    }

    /// What an observer may see of the controller: its state tree, backtracking path and the
    /// last decision's targets. The default shows nothing.
    fn view(&self) -> ControllerView<'_, DS> {
        ControllerView::default()
    }

    /// [`try_decide`](Self::try_decide) for callers that treat a broken evaluator or proposal
    /// as a bug.
    ///
    /// # Panics
    ///
    /// When [`try_decide`](Self::try_decide) fails.
    fn decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Decision<DS, DA> {
        self.try_decide(input, evaluator)
            .unwrap_or_else(|e| panic!("{e}"))
    }
}

/// Which controller to run, as configuration (externally tagged:
/// `{"affective_responses": {...}}` or `"active_knowledge_search"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// The affective-response controller ("AR").
    AffectiveResponses(ResponseConfig),
    /// The AKS idiom ("AKS").
    ActiveKnowledgeSearch,
}

impl ControllerSpec {
    /// Build the controller (validating its configuration).
    pub fn build<const DS: usize, const DA: usize>(
        &self,
    ) -> Result<Box<dyn Controller<DS, DA>>, ConfigError> {
        Ok(match self {
            ControllerSpec::AffectiveResponses(c) => {
                Box::new(AffectiveController::<DS>::new(c.clone())?)
            }
            ControllerSpec::ActiveKnowledgeSearch => Box::new(AksController::new()),
        })
    }
}

/// Accumulates the parts of a decision into its record.
struct Recorder {
    start: Instant,
    timings: Timings,
    algorithms: Vec<Algorithm>,
    impasses: Vec<ImpasseRecord>,
}

impl Recorder {
    fn new() -> Self {
        Self {
            start: Instant::now(),
            timings: Timings::default(),
            algorithms: Vec::new(),
            impasses: Vec::new(),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn finish<const DS: usize, const DA: usize>(
        mut self,
        step: usize,
        cache: EvaluationCache<DS, DA>,
        chosen: String,
        fallback: bool,
        next_algorithm: Algorithm,
        new_branch: bool,
        backtracking_path: Vec<usize>,
    ) -> Decision<DS, DA> {
        let mechanisms = cache.records();
        self.timings.inference_seconds = mechanisms.iter().map(|m| m.inference_seconds).sum();
        self.timings.appraisal_seconds = mechanisms.iter().map(|m| m.appraisal_seconds).sum();
        let action = cache
            .get(&chosen)
            .and_then(|(_, e)| e.action_plan.first().copied())
            .unwrap_or_else(SVector::zeros);
        self.timings.total_seconds = self.start.elapsed().as_secs_f64();
        Decision {
            record: DecisionRecord {
                step,
                algorithms: self.algorithms,
                mechanisms,
                impasses: self.impasses,
                chosen,
                fallback,
                action: action.iter().copied().collect(),
                next_algorithm,
                new_branch,
                backtracking_path,
                timings: self.timings,
            },
            action,
            evaluations: cache.into_evaluations(),
        }
    }
}
