//! The controllers: the affective-response controller (Algorithms A1-A3, Figure 4) and the AKS
//! controller (one fixed mechanism, Eq. 2), behind one [`Controller`] trait.

use crate::config::{BacktrackingTarget, ConfigError, Metric, PathConsumption, ResponseConfig};
use crate::evaluator::{Evaluation, MechanismEvaluator};
use crate::proposal::{
    Algorithm, MechanismProposal, PaperProposal, ProposalContext, ProposedMechanism, Role,
    backtracking_name, propose,
};
use crate::record::{DecisionRecord, ImpasseRecord, MechanismRecord, Timings};
use crate::response::{
    Expected, Verdict, passes_constraints, respond_a1_reading, respond_a2_reading,
    respond_a3_reading,
};
use crate::tree::{NodeId, StateTree};
use appraise_idiom::{Appraisals, IsoGaussian, StateSpace, name_stream, stream_rng};
use nalgebra::SVector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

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
    /// The evaluator cannot evaluate a proposed mechanism ([`MechanismEvaluator::check`]).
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

/// A controller: turns the current state (and goal) into an action, one decision at a time.
pub trait Controller<const DS: usize, const DA: usize>: Send {
    /// A short name for logs (`"AR"`, `"AKS"`).
    fn name(&self) -> &'static str;

    /// Make one decision: propose, evaluate (with `evaluator`) and respond.
    ///
    /// # Panics
    ///
    /// When [`try_decide`](Self::try_decide) fails.
    fn decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Decision<DS, DA>;

    /// [`decide`](Self::decide), with a broken evaluator or proposal (an evaluation under
    /// another name, an unevaluable mechanism, a role missing) reported as an error. The default
    /// calls `decide`.
    fn try_decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Decision<DS, DA>, DecisionError> {
        Ok(self.decide(input, evaluator))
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

/// A mechanism's fitted guide of one decision, kept for a warm start of the same mechanism
/// with the same target in the next ([`appraise_svi::WarmStart`]).
#[derive(Clone, Debug, PartialEq)]
pub struct WarmGuide<const DS: usize> {
    /// The mechanism's target `p(Z_s^*)`, if it has one.
    pub target: Option<IsoGaussian<DS>>,
    /// The fitted guide ([`Evaluation::guide`]).
    pub guide: Vec<f64>,
}

/// The evaluations of one decision, by mechanism name: a reflective response that moves to
/// another algorithm reuses what was evaluated already.
#[derive(Debug)]
pub struct EvaluationCache<const DS: usize, const DA: usize> {
    seed: u64,
    /// The evaluations, in the order their mechanisms were first proposed (`seq`).
    entries: Vec<(ProposedMechanism<DS>, Evaluation<DS, DA>)>,
    seqs: Vec<usize>,
    index: BTreeMap<String, usize>,
    warm: BTreeMap<String, WarmGuide<DS>>,
    /// The proposals kept for evaluation on demand ([`ResponseConfig::lazy_evaluation`]), with
    /// their `seq`.
    deferred: Vec<(usize, ProposedMechanism<DS>)>,
    next_seq: usize,
}

/// What a state promises for backtracking ([`EvaluationCache::promise`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Promise {
    /// The largest expected information gain ([`EvaluationCache::max_information`]).
    pub information: f64,
    /// The obtainable information ([`EvaluationCache::obtainable_information`]).
    pub obtainable: f64,
}

impl<const DS: usize, const DA: usize> EvaluationCache<DS, DA> {
    /// An empty cache for the decision with seed `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            seed,
            entries: Vec::new(),
            seqs: Vec::new(),
            index: BTreeMap::new(),
            warm: BTreeMap::new(),
            deferred: Vec::new(),
            next_seq: 0,
        }
    }

    /// Keep `p` to evaluate only when asked ([`evaluate_named`](Self::evaluate_named),
    /// [`evaluate_deferred`](Self::evaluate_deferred)), unless a mechanism of its name was
    /// evaluated or deferred already ([`evaluate`](Self::evaluate) keeps the first too).
    pub fn defer(&mut self, p: ProposedMechanism<DS>) {
        if !self.index.contains_key(p.name()) && !self.is_deferred(p.name()) {
            self.deferred.push((self.next_seq, p));
            self.next_seq += 1;
        }
    }

    /// Whether a deferred proposal has this name.
    pub fn is_deferred(&self, name: &str) -> bool {
        self.deferred.iter().any(|(_, p)| p.name() == name)
    }

    /// Evaluate the deferred proposal `name`, if there is one, as [`evaluate`](Self::evaluate)
    /// would have (its own random stream); returns the wall time.
    pub fn evaluate_named(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        name: &str,
    ) -> Result<Duration, DecisionError> {
        let (now, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.deferred)
            .into_iter()
            .partition(|(_, p)| p.name() == name);
        self.deferred = later;
        self.evaluate_numbered(evaluator, now)
    }

    /// Evaluate every deferred proposal (in parallel); returns the wall time.
    pub fn evaluate_deferred(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Duration, DecisionError> {
        let now = std::mem::take(&mut self.deferred);
        self.evaluate_numbered(evaluator, now)
    }

    /// The previous decision's fitted guides by mechanism name: a mechanism evaluated here with
    /// the same target starts from its guide ([`MechanismEvaluator::evaluate_warm`]).
    pub fn with_warm_guides(mut self, guides: BTreeMap<String, WarmGuide<DS>>) -> Self {
        self.warm = guides;
        self
    }

    /// The fitted guides of this decision's evaluations, by mechanism name, for the next.
    pub fn warm_guides(&self) -> BTreeMap<String, WarmGuide<DS>> {
        self.entries
            .iter()
            .filter(|(_, e)| !e.guide.is_empty())
            .map(|(p, e)| {
                let w = WarmGuide {
                    target: p.mechanism.target().map(|t| t.distribution),
                    guide: e.guide.clone(),
                };
                (p.name().to_string(), w)
            })
            .collect()
    }

    /// Deliberate attention evaluation: evaluate every proposed mechanism not evaluated yet in
    /// this decision, in parallel (rayon), each with its own random stream
    /// `stream_rng(seed, name_stream(name))`, so the results depend on neither the thread count
    /// nor the order. Returns the wall time.
    ///
    /// Every mechanism is first [checked](MechanismEvaluator::check), and every evaluation must
    /// carry its mechanism's name: otherwise an error, and nothing is cached.
    pub fn evaluate(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        proposals: Vec<ProposedMechanism<DS>>,
    ) -> Result<Duration, DecisionError> {
        self.evaluate_deferring(evaluator, proposals, |_| false)
    }

    /// [`evaluate`](Self::evaluate), but the new proposals for which `later` holds are
    /// [deferred](Self::defer) instead (still numbered in proposal order, so that the
    /// evaluations and records keep the order `evaluate` gives them).
    pub fn evaluate_deferring(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        proposals: Vec<ProposedMechanism<DS>>,
        later: impl Fn(&ProposedMechanism<DS>) -> bool,
    ) -> Result<Duration, DecisionError> {
        let mut todo: Vec<(usize, ProposedMechanism<DS>)> = Vec::new();
        for p in proposals {
            if self.index.contains_key(p.name())
                || todo.iter().any(|(_, q)| q.name() == p.name())
                || (later(&p) && self.is_deferred(p.name()))
            {
                continue;
            }
            // A deferred proposal of this name was the first: it is the one evaluated.
            let numbered = match self.deferred.iter().position(|(_, q)| q.name() == p.name()) {
                Some(i) => self.deferred.remove(i),
                None => {
                    self.next_seq += 1;
                    (self.next_seq - 1, p)
                }
            };
            if later(&numbered.1) {
                self.deferred.push(numbered);
            } else {
                todo.push(numbered);
            }
        }
        self.evaluate_numbered(evaluator, todo)
    }

    /// Evaluate `todo` (new names, with their `seq`) in parallel and keep the evaluations in
    /// `seq` order.
    fn evaluate_numbered(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        todo: Vec<(usize, ProposedMechanism<DS>)>,
    ) -> Result<Duration, DecisionError> {
        let start = Instant::now();
        if todo.is_empty() {
            return Ok(start.elapsed());
        }
        let (seqs, todo): (Vec<usize>, Vec<ProposedMechanism<DS>>) = todo.into_iter().unzip();
        for p in &todo {
            evaluator
                .check(p.mechanism.as_ref())
                .map_err(|reason| DecisionError::Unevaluable {
                    mechanism: p.name().to_string(),
                    reason,
                })?;
        }
        let seed = self.seed;
        let warm = &self.warm;
        let results: Vec<Evaluation<DS, DA>> = todo
            .par_iter()
            .map(|p| {
                let mut rng = stream_rng(seed, name_stream(p.name()));
                let target = p.mechanism.target().map(|t| t.distribution);
                let guide = warm
                    .get(p.name())
                    .filter(|w| w.target == target)
                    .map(|w| w.guide.as_slice());
                evaluator.evaluate_warm(p.mechanism.as_ref(), guide, &mut rng)
            })
            .collect();
        if let Some((p, e)) = todo
            .iter()
            .zip(&results)
            .find(|(p, e)| e.mechanism != p.name())
        {
            return Err(DecisionError::MisnamedEvaluation {
                asked: p.name().to_string(),
                returned: e.mechanism.clone(),
            });
        }
        let mut all: Vec<(usize, (ProposedMechanism<DS>, Evaluation<DS, DA>))> =
            std::mem::take(&mut self.seqs)
                .into_iter()
                .zip(std::mem::take(&mut self.entries))
                .chain(seqs.into_iter().zip(todo.into_iter().zip(results)))
                .collect();
        all.sort_by_key(|(seq, _)| *seq);
        (self.seqs, self.entries) = all.into_iter().unzip();
        self.index = self
            .entries
            .iter()
            .enumerate()
            .map(|(i, (p, _))| (p.name().to_string(), i))
            .collect();
        Ok(start.elapsed())
    }

    /// The expected appraisals by name.
    pub fn expected(&self) -> Expected {
        self.entries
            .iter()
            .map(|(p, e)| (p.name().to_string(), e.expected))
            .collect()
    }

    /// The largest expected information gain `P(z_i = 1)` among the evaluations so far (0 when
    /// there are none).
    pub fn max_information(&self) -> f64 {
        self.entries
            .iter()
            .map(|(_, e)| e.expected.information_gain)
            .fold(0.0, f64::max)
    }

    /// The information the robot could actually obtain from here: the largest expected
    /// information gain `P(z_i = 1)` of an evaluated E, EP or goal-directed SR* whose expected
    /// progress exceeds `P_z_p_lim` and which passes the [constraint rule](passes_constraints)
    /// against CA (0 when there is none, or CA was not evaluated). This is the condition under
    /// which A2 would explore and A3 would open a new branch, so a state promising it is one
    /// "in which new information can be obtained".
    pub fn obtainable_information(&self, config: &ResponseConfig) -> f64 {
        let Some((_, ca)) = self
            .entries
            .iter()
            .find(|(p, _)| p.role == Role::ConstraintAvoidance)
        else {
            return 0.0;
        };
        self.obtainable_where(config, |a| passes_constraints(config, a, &ca.expected))
    }

    /// The largest information gain of an evaluated E, EP or goal-directed SR* with progress
    /// above `P_z_p_lim` that `passes` (0 when there is none).
    fn obtainable_where(
        &self,
        config: &ResponseConfig,
        passes: impl Fn(&Appraisals) -> bool,
    ) -> f64 {
        self.entries
            .iter()
            .filter(|(p, e)| {
                matches!(p.role, Role::Explore | Role::Goal)
                    && e.expected.progress > config.p_z_p_lim
                    && passes(&e.expected)
            })
            .map(|(_, e)| e.expected.information_gain)
            .fold(0.0, f64::max)
    }

    /// What the current state promises for backtracking: [`max_information`](Self::max_information)
    /// and [`obtainable_information`](Self::obtainable_information).
    ///
    /// With deferred mechanisms: the backtracking targets read each value only against
    /// `P_z_i_lim` (`information > P_z_i_lim`: [`StateTree::set_path_to_informative`];
    /// `obtainable > P_z_i_lim`: [`StateTree::set_path_to_obtainable`] and the reappraised
    /// target), and [`BacktrackingTarget::RandomLeaf`] reads neither, `Informative` only the
    /// first. So a value from the evaluated mechanisms is returned when it falls on the side of
    /// `P_z_i_lim` the full one does, or when `config`'s target does not read it; `None` when a
    /// value read depends on a deferred mechanism ([`evaluate_deferred`](Self::evaluate_deferred)
    /// settles it).
    pub fn promise(&self, config: &ResponseConfig) -> Option<Promise> {
        if self.deferred.is_empty() {
            return Some(self.full_promise(config));
        }
        let lim = config.p_z_i_lim;
        let information = self.max_information();
        let (reads_information, reads_obtainable) = match config.backtracking_target {
            BacktrackingTarget::RandomLeaf => (false, false),
            BacktrackingTarget::Informative => (true, false),
            BacktrackingTarget::Obtainable
            | BacktrackingTarget::Reappraised
            | BacktrackingTarget::Frontier => (true, true),
        };
        // The deferred ones can only raise the maximum.
        if reads_information && information <= lim {
            return None;
        }
        let first_ca = |seq: &usize, p: &ProposedMechanism<DS>| {
            (p.role == Role::ConstraintAvoidance).then_some(*seq)
        };
        let evaluated_ca = self
            .seqs
            .iter()
            .zip(&self.entries)
            .find_map(|(s, (p, _))| first_ca(s, p));
        let deferred_ca = self.deferred.iter().find_map(|(s, p)| first_ca(s, p));
        // The candidates at or above P_z_C_lim pass whatever CA is; at most every one passes.
        let sure =
            || self.obtainable_where(config, |a| a.accumulated_constraints >= config.p_z_c_lim);
        let obtainable = match (evaluated_ca, deferred_ca) {
            (Some(e), Some(d)) if d < e => None,
            (Some(_), _) => Some(self.obtainable_information(config)),
            (None, None) => Some(0.0),
            (None, Some(_)) => {
                let (sure, at_most) = (sure(), self.obtainable_where(config, |_| true));
                if sure > lim {
                    Some(sure)
                } else if at_most <= lim {
                    Some(at_most)
                } else {
                    None
                }
            }
        };
        let obtainable = match obtainable {
            Some(v) => v,
            None if !reads_obtainable => sure(),
            None => return None,
        };
        Some(Promise {
            information,
            obtainable,
        })
    }

    /// The promise over the evaluations made, deferred mechanisms left out.
    fn full_promise(&self, config: &ResponseConfig) -> Promise {
        Promise {
            information: self.max_information(),
            obtainable: self.obtainable_information(config),
        }
    }

    /// The proposal and evaluation of `name`.
    pub fn get(&self, name: &str) -> Option<&(ProposedMechanism<DS>, Evaluation<DS, DA>)> {
        self.index.get(name).map(|&i| &self.entries[i])
    }

    /// Records of every evaluation, in evaluation order.
    pub fn records(&self) -> Vec<MechanismRecord> {
        self.entries
            .iter()
            .map(|(p, e)| MechanismRecord {
                name: p.name().to_string(),
                kind: p.kind,
                role: p.role,
                proposed_by: p.proposed_by,
                target: p
                    .mechanism
                    .target()
                    .map(|t| t.distribution.mean.iter().copied().collect()),
                expected: e.expected,
                inference_seconds: e.inference_time.as_secs_f64(),
                appraisal_seconds: e.appraisal_time.as_secs_f64(),
            })
            .collect()
    }

    /// The evaluations, in evaluation order.
    pub fn into_evaluations(self) -> Vec<Evaluation<DS, DA>> {
        self.entries.into_iter().map(|(_, e)| e).collect()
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

/// The affective-response controller of Section 6.3 ("AR"): Algorithms A1-A3 with the
/// transitions of Figure 4 and the state tree.
///
/// Per decision:
///
/// 1. The starting algorithm: the first decision starts in A1 when a goal is given, else in A2;
///    every later one in the algorithm of the mechanism that produced the last action (SR, SRP,
///    SRE towards the goal → A1; E, EP → A2; SR towards a backtracking state → A3; CA → the
///    algorithm that fell back to it). A1 without a goal runs A2 instead.
/// 2. The current state is appended to the state tree, except while backtracking (starting in
///    A3 with a path left), when the robot retraces known states.
/// 3. Proposal, evaluation and response of the algorithm; a reflective response (A1 → A2,
///    A2 → A3) runs the next algorithm within the same decision, reusing the evaluations made so
///    far ([`EvaluationCache`]).
#[derive(Clone, Debug)]
pub struct AffectiveController<const DS: usize> {
    config: ResponseConfig,
    tree: StateTree<DS>,
    next: Option<Algorithm>,
    step: usize,
    warm: BTreeMap<String, WarmGuide<DS>>,
    proposal: Arc<dyn MechanismProposal<DS>>,
}

/// Equal when configuration, tree and position in Figure 4 are (the proposals are not compared).
impl<const DS: usize> PartialEq for AffectiveController<DS> {
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config
            && self.tree == other.tree
            && self.next == other.next
            && self.step == other.step
    }
}

impl<const DS: usize> AffectiveController<DS> {
    /// A controller with `config` (validated) and the paper's proposal ([`PaperProposal`]).
    pub fn new(config: ResponseConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Self {
            tree: StateTree::new().with_start_as_leaf(config.start_is_leaf),
            config,
            next: None,
            step: 0,
            warm: BTreeMap::new(),
            proposal: Arc::new(PaperProposal::default()),
        })
    }

    /// The controller with another deliberate attention proposal: the extension point through
    /// which a user adds mechanisms to the roles A1-A3 use, or replaces the paper's set.
    pub fn with_proposal(mut self, proposal: impl MechanismProposal<DS> + 'static) -> Self {
        self.proposal = Arc::new(proposal);
        self
    }

    /// The response thresholds.
    pub fn config(&self) -> &ResponseConfig {
        &self.config
    }

    /// The state tree.
    pub fn tree(&self) -> &StateTree<DS> {
        &self.tree
    }

    /// The algorithm the next decision starts in (`None` before the first decision).
    pub fn next_algorithm(&self) -> Option<Algorithm> {
        self.next
    }

    /// Make one decision with any evaluator (the [`Controller`] method, generic).
    ///
    /// # Panics
    ///
    /// When [`try_decide_with`](Self::try_decide_with) fails.
    pub fn decide_with<const DA: usize>(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Decision<DS, DA> {
        self.try_decide_with(input, evaluator)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`decide_with`](Self::decide_with), reporting a broken evaluator or proposal as an error
    /// ([`DecisionError`]).
    pub fn try_decide_with<const DA: usize>(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Decision<DS, DA>, DecisionError> {
        let mut rec = Recorder::new();
        let step = self.step;
        self.step += 1;
        let goal = input.goal.as_ref();
        let mut algorithm = match self.next {
            None if goal.is_some() => Algorithm::A1,
            None | Some(Algorithm::Aks) => Algorithm::A2,
            Some(Algorithm::A1) if goal.is_none() => Algorithm::A2,
            Some(a) => a,
        };

        let t = Instant::now();
        let backtracking = algorithm == Algorithm::A3 && !self.tree.path().is_empty();
        // The tree node standing for the current state: the visited one, or (while backtracking)
        // the last path state aimed for, where the robot now is or nearly is.
        let here = if backtracking {
            // Under sighted backtracking the robot may still be far from the state it aims
            // for: what it sees then says nothing about that state.
            self.tree.cursor().filter(|&c| {
                self.config.sighted_backtracking.is_none_or(|sight| {
                    self.distance(
                        evaluator,
                        &input.state.space,
                        &self.tree.node(c).state.mean,
                        &input.state.mean,
                    ) <= sight.step
                })
            })
        } else {
            Some(self.tree.visit(step, input.state))
        };
        rec.timings.response_seconds += t.elapsed().as_secs_f64();

        let mut path_rng = stream_rng(input.seed, name_stream("backtracking path"));
        let mut cache = EvaluationCache::<DS, DA>::new(input.seed)
            .with_warm_guides(std::mem::take(&mut self.warm));
        loop {
            rec.algorithms.push(algorithm);

            // Deliberate attention proposal.
            let t = Instant::now();
            // Time spent evaluating deferred mechanisms inside another phase.
            let mut waited = Duration::ZERO;
            if algorithm == Algorithm::A3 {
                self.consume_within_spread(&input.state, evaluator, 0);
            }
            if algorithm == Algorithm::A3 && self.tree.path().is_empty() {
                waited += self.new_backtracking_path(
                    here,
                    &input.state,
                    step,
                    &mut cache,
                    evaluator,
                    &mut path_rng,
                )?;
            }
            if algorithm == Algorithm::A3 {
                self.sight_along_path(&input.state.mean, evaluator);
            }
            let bt_states: Vec<_> = self
                .tree
                .next_path_states(self.config.max_backtracking_evaluations)
                .iter()
                .map(|&n| (n, self.backtracking_target(n, &input.state.mean, evaluator)))
                .collect();
            let bt_goal_coordinates: Vec<SVector<f64, DS>> = bt_states
                .iter()
                .map(|(_, d)| evaluator.goal_coordinates(&d.mean))
                .collect();
            let proposals = self.proposal.propose(
                algorithm,
                &ProposalContext {
                    state: &input.state,
                    goal,
                    backtracking: &bt_states,
                    seed: input.seed,
                    goal_coordinates: Some(evaluator.goal_coordinates(&input.state.mean)),
                    backtracking_goal_coordinates: &bt_goal_coordinates,
                    goal_space: evaluator.goal_space(),
                    goal_distance: goal.and(evaluator.goal_distance(&input.state.mean)),
                },
            );
            // Whatever a user's proposal wrote, its mechanisms are proposed by this algorithm.
            let proposals: Vec<ProposedMechanism<DS>> = proposals
                .into_iter()
                .map(|mut p| {
                    p.proposed_by = algorithm;
                    p
                })
                .collect();
            let roles = RoleNames::of(algorithm, &proposals)?;
            rec.timings.proposal_seconds += t.elapsed().saturating_sub(waited).as_secs_f64();
            rec.timings.evaluation_wall_seconds += waited.as_secs_f64();

            // Deliberate attention evaluation: under lazy evaluation CA and the backtracking
            // SRs wait until the response reads them.
            let lazy = self.config.lazy_evaluation;
            rec.timings.evaluation_wall_seconds += cache
                .evaluate_deferring(evaluator, proposals, |p| {
                    lazy && matches!(p.role, Role::ConstraintAvoidance | Role::Backtrack(_))
                })?
                .as_secs_f64();

            // Affective response.
            let t = Instant::now();
            waited = Duration::ZERO;
            let goal_names: Vec<&str> = roles.goal.iter().map(String::as_str).collect();
            let explore_names: Vec<&str> = roles.explore.iter().map(String::as_str).collect();
            let mut read = |name: &str| -> Result<Appraisals, DecisionError> {
                if cache.is_deferred(name) {
                    waited += cache.evaluate_named(evaluator, name)?;
                }
                Ok(cache
                    .get(name)
                    .map(|(_, e)| e.expected)
                    .unwrap_or_else(|| panic!("mechanism `{name}` was not evaluated")))
            };
            let config = &self.config;
            let response = match algorithm {
                Algorithm::A1 => respond_a1_reading(config, &mut read, &roles.ca, &goal_names),
                Algorithm::A2 => respond_a2_reading(
                    config,
                    &mut read,
                    &roles.ca,
                    &explore_names,
                    goal.and(goal_names.first().copied()),
                ),
                Algorithm::A3 => {
                    let names: Vec<String> = bt_states
                        .iter()
                        .map(|(n, _)| backtracking_name(*n))
                        .collect();
                    respond_a3_reading(config, &mut read, &roles.ca, &explore_names, &names)
                }
                Algorithm::Aks => unreachable!("the affective controller never runs AKS"),
            }?;
            rec.impasses.extend(
                response
                    .impasses
                    .iter()
                    .map(|&impasse| ImpasseRecord { algorithm, impasse }),
            );
            let mut new_branch = false;
            let (chosen, fallback) = match response.verdict {
                Verdict::Reflect(next) => {
                    // A2 -> A3 sets the backtracking path: the path is always empty here (the
                    // visit at the start of the decision cleared it), so A3's proposal sets it.
                    rec.timings.response_seconds +=
                        t.elapsed().saturating_sub(waited).as_secs_f64();
                    rec.timings.evaluation_wall_seconds += waited.as_secs_f64();
                    algorithm = next;
                    continue;
                }
                Verdict::Effectuate {
                    mechanism,
                    fallback,
                } => (mechanism, fallback),
                Verdict::NewBranch {
                    mechanism,
                    fallback,
                } => {
                    self.tree.open_branch();
                    if backtracking {
                        self.tree.visit(step, input.state);
                    }
                    new_branch = true;
                    (mechanism, fallback)
                }
                Verdict::Backtrack { index, mechanism } => {
                    let (node, target) = bt_states[index];
                    let used_up = if target.mean != self.tree.node(node).state.mean {
                        // Sighted backtracking aims part of the way only: the state stays the
                        // next target and the robot is not there yet.
                        self.tree.skip_path_to(index);
                        false
                    } else {
                        match self.config.path_consumption {
                            PathConsumption::Passed => self.tree.consume_passed(index),
                            PathConsumption::ChosenAndNearer => self.tree.consume(index),
                            PathConsumption::Considered => self.tree.consume_considered(
                                index,
                                self.config.max_backtracking_evaluations,
                            ),
                        }
                    };
                    if used_up {
                        waited += self.new_backtracking_path(
                            here,
                            &input.state,
                            step,
                            &mut cache,
                            evaluator,
                            &mut path_rng,
                        )?;
                    }
                    (mechanism, false)
                }
            };
            // A new branch has cleared the path already.
            if algorithm == Algorithm::A3 && fallback && self.config.replan_after_fallback {
                self.tree.clear_path();
            }
            let role = cache
                .get(&chosen)
                .map(|(p, _)| p.role)
                .expect("the chosen mechanism was evaluated");
            let next = role.next_algorithm(algorithm);
            self.next = Some(next);
            rec.timings.response_seconds += t.elapsed().saturating_sub(waited).as_secs_f64();
            rec.timings.evaluation_wall_seconds += waited.as_secs_f64();
            if let Some(n) = here {
                rec.timings.evaluation_wall_seconds +=
                    self.record_promise(n, &mut cache, evaluator)?.as_secs_f64();
            }
            self.warm = cache.warm_guides();
            let path = self.tree.path().to_vec();
            return Ok(rec.finish(step, cache, chosen, fallback, next, new_branch, path));
        }
    }
}

impl<const DS: usize> AffectiveController<DS> {
    /// Record at node `n` the information offered there, all of it and the obtainable part
    /// ([`EvaluationCache::promise`], evaluating the deferred mechanisms when it depends on
    /// them); returns the time waited for them.
    fn record_promise<const DA: usize>(
        &mut self,
        n: NodeId,
        cache: &mut EvaluationCache<DS, DA>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Duration, DecisionError> {
        let mut waited = Duration::ZERO;
        let promise = match cache.promise(&self.config) {
            Some(p) => p,
            None => {
                waited = cache.evaluate_deferred(evaluator)?;
                // Nothing is deferred now: the promise over every evaluation.
                cache.full_promise(&self.config)
            }
        };
        self.tree
            .set_information(n, promise.information, promise.obtainable);
        Ok(waited)
    }

    /// `set_path_to_backtrack()` under [`ResponseConfig::backtracking_target`]; returns the time
    /// waited for deferred mechanisms ([`record_promise`](Self::record_promise)).
    #[allow(clippy::too_many_arguments)]
    fn new_backtracking_path<const DA: usize>(
        &mut self,
        here: Option<NodeId>,
        current: &IsoGaussian<DS>,
        step: usize,
        cache: &mut EvaluationCache<DS, DA>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        rng: &mut appraise_idiom::DecisionRng,
    ) -> Result<Duration, DecisionError> {
        let target = self.config.backtracking_target;
        let mut waited = Duration::ZERO;
        if target != BacktrackingTarget::RandomLeaf
            && let Some(n) = here
        {
            // What the robot sees here now replaces the promise recorded for this state.
            waited = self.record_promise(n, cache, evaluator)?;
        }
        let lim = self.config.p_z_i_lim;
        let found = match target {
            BacktrackingTarget::RandomLeaf => false,
            BacktrackingTarget::Informative => self.tree.set_path_to_informative(lim).is_some(),
            BacktrackingTarget::Obtainable => {
                self.tree.set_path_to_obtainable(lim).is_some()
                    || self.tree.set_path_to_informative(lim).is_some()
            }
            BacktrackingTarget::Reappraised => self.set_path_reappraised(evaluator, rng),
            BacktrackingTarget::Frontier => match evaluator.way_to_information(&current.mean) {
                Some(way) if !way.is_empty() => {
                    let states: Vec<IsoGaussian<DS>> = way
                        .iter()
                        .map(|&mean| IsoGaussian { mean, ..*current })
                        .collect();
                    !self.tree.set_path_through(step, &states).is_empty()
                }
                _ => self.set_path_reappraised(evaluator, rng),
            },
        };
        if !found {
            self.tree.set_path_to_backtrack(rng);
        }
        match self.config.metric {
            Metric::State => {
                self.tree.shortcut_path(self.config.path_shortcut_radius);
            }
            Metric::GoalCoordinates => {
                let space = current.space;
                let radius = self.config.path_shortcut_radius;
                let mut tree = std::mem::take(&mut self.tree);
                tree.shortcut_path_by(radius, |a, b| self.distance(evaluator, &space, a, b));
                self.tree = tree;
            }
        }
        // The new path's first states may lie at the robot's feet too; its last one stays.
        self.consume_within_spread(current, evaluator, 1);
        Ok(waited)
    }

    /// The path of [`BacktrackingTarget::Reappraised`]; whether one was found.
    fn set_path_reappraised<const DA: usize>(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        rng: &mut appraise_idiom::DecisionRng,
    ) -> bool {
        let lim = self.config.p_z_i_lim;
        let mut info_rng = stream_rng(rand::RngExt::random(rng), name_stream("reappraisal"));
        self.tree
            .set_path_to_first(|n| {
                n.obtainable_information > lim
                    && evaluator.information_at(&n.state.mean, &mut info_rng) > lim
            })
            .is_some()
            || self.tree.set_path_to_obtainable(lim).is_some()
            || self.tree.set_path_to_informative(lim).is_some()
    }
}

impl<const DS: usize> AffectiveController<DS> {
    /// The distance of two state means under [`ResponseConfig::metric`]: in `space` (the states'
    /// own, exactly as before metrics existed) or on their goal coordinates in the goal space.
    fn distance<const DA: usize>(
        &self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        space: &StateSpace<DS>,
        a: &SVector<f64, DS>,
        b: &SVector<f64, DS>,
    ) -> f64 {
        match self.config.metric {
            Metric::State => space.distance(a, b),
            Metric::GoalCoordinates => evaluator.goal_space().unwrap_or(*space).distance(
                &evaluator.goal_coordinates(a),
                &evaluator.goal_coordinates(b),
            ),
        }
    }

    /// The spread of `state` under [`ResponseConfig::metric`]: the largest distance from its
    /// mean of the mean moved by one standard deviation along one state coordinate (its `sd` on
    /// the state's own space; on goal coordinates, how far that moves them).
    fn spread<const DA: usize>(
        &self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        state: &IsoGaussian<DS>,
    ) -> f64 {
        (0..DS)
            .filter(|&i| state.space.weights[i] > 0.0)
            .map(|i| {
                let moved = state.reparameterise(&SVector::from_fn(|j, _| f64::from(j == i)));
                self.distance(evaluator, &state.space, &state.mean, &moved)
            })
            .fold(0.0, f64::max)
    }

    /// The spread rule ([`ResponseConfig::consume_within_spread`]), keeping `keep` path states.
    fn consume_within_spread<const DA: usize>(
        &mut self,
        state: &IsoGaussian<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        keep: usize,
    ) {
        let Some(k) = self.config.consume_within_spread else {
            return;
        };
        let radius = k * self.spread(evaluator, state);
        let mut tree = std::mem::take(&mut self.tree);
        tree.consume_near(keep, |n| {
            self.distance(evaluator, &state.space, &n.state.mean, &state.mean) <= radius
        });
        self.tree = tree;
    }

    /// Sighted backtracking: cut the path to its farthest state within range whose way from
    /// `here` is clear.
    fn sight_along_path<const DA: usize>(
        &mut self,
        here: &SVector<f64, DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) {
        let Some(sight) = self.config.sighted_backtracking else {
            return;
        };
        let path = self.tree.path();
        let space = path
            .first()
            .map(|&n| self.tree.node(n).state.space)
            .unwrap_or_default();
        let farthest = (1..path.len()).rev().find(|&j| {
            let m = self.tree.node(path[j]).state.mean;
            self.distance(evaluator, &space, &m, here) <= sight.range
                && evaluator.way_is_clear(here, &m)
        });
        if let Some(j) = farthest {
            self.tree.skip_path_to(j);
        }
    }

    /// `p(Z_s^*)` of SR towards tree node `n`: the node's state, or under sighted backtracking a
    /// point at most `step` along the clear way towards it.
    fn backtracking_target<const DA: usize>(
        &self,
        n: NodeId,
        here: &SVector<f64, DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> IsoGaussian<DS> {
        let mut state = self.tree.node(n).state;
        if let Some(sight) = self.config.sighted_backtracking {
            let len = self.distance(evaluator, &state.space, &state.mean, here);
            if len > sight.step && evaluator.way_is_clear(here, &state.mean) {
                state.mean = state
                    .space
                    .step_towards(here, &state.mean, sight.step / len);
            }
        }
        state
    }
}

impl<const DS: usize, const DA: usize> Controller<DS, DA> for AffectiveController<DS> {
    fn name(&self) -> &'static str {
        "AR"
    }

    fn decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Decision<DS, DA> {
        self.decide_with(input, evaluator)
    }

    fn try_decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Decision<DS, DA>, DecisionError> {
        self.try_decide_with(input, evaluator)
    }
}

/// The controller of the earlier AKS idiom: the one fixed mechanism of Eq. 2,
/// `P(x_A) = (P_i ∨ P_p) ∧ P_c` at every step, evaluated and effectuated at every decision.
/// The goal is ignored.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AksController {
    step: usize,
    /// The previous decision's fitted guide of the AKS mechanism (it has no target).
    warm: BTreeMap<String, Vec<f64>>,
}

impl AksController {
    /// A new controller.
    pub fn new() -> Self {
        Self::default()
    }
}

impl<const DS: usize, const DA: usize> Controller<DS, DA> for AksController {
    fn name(&self) -> &'static str {
        "AKS"
    }

    fn decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Decision<DS, DA> {
        self.try_decide(input, evaluator)
            .unwrap_or_else(|e| panic!("{e}"))
    }

    fn try_decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Decision<DS, DA>, DecisionError> {
        let mut rec = Recorder::new();
        let step = self.step;
        self.step += 1;
        rec.algorithms.push(Algorithm::Aks);
        let t = Instant::now();
        let proposals = propose(
            Algorithm::Aks,
            &ProposalContext {
                state: &input.state,
                goal: None,
                backtracking: &[],
                seed: input.seed,
                goal_coordinates: None,
                backtracking_goal_coordinates: &[],
                goal_space: None,
                goal_distance: None,
            },
        );
        rec.timings.proposal_seconds = t.elapsed().as_secs_f64();
        let warm = std::mem::take(&mut self.warm)
            .into_iter()
            .map(|(name, guide)| {
                let target = None;
                (name, WarmGuide { target, guide })
            })
            .collect();
        let mut cache = EvaluationCache::<DS, DA>::new(input.seed).with_warm_guides(warm);
        rec.timings.evaluation_wall_seconds = cache.evaluate(evaluator, proposals)?.as_secs_f64();
        self.warm = cache
            .warm_guides()
            .into_iter()
            .filter(|(_, w)| w.target.is_none())
            .map(|(name, w)| (name, w.guide))
            .collect();
        let chosen = crate::proposal::AKS.to_string();
        Ok(rec.finish(
            step,
            cache,
            chosen,
            false,
            Algorithm::Aks,
            false,
            Vec::new(),
        ))
    }
}
