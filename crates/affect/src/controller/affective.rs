//! The affective-response controller of Section 6.3: Figure 3's three steps (deliberate attention
//! proposal, deliberate attention evaluation, affective response) as
//! [`propose`](AffectiveController::propose), [`evaluate`](AffectiveController::evaluate) and
//! [`respond`](AffectiveController::respond), looped over the algorithms of Figure 4.

use super::{
    Controller, ControllerView, Decision, DecisionError, DecisionInput, EvaluationCache, Recorder,
    RoleNames, WarmGuide,
};
use crate::config::{ConfigError, PathConsumption, ResponseConfig};
use crate::evaluator::MechanismEvaluator;
use crate::proposal::{
    Algorithm, MechanismProposal, PaperProposal, ProposalContext, ProposedMechanism, Role,
    backtracking_name,
};
use crate::record::ImpasseRecord;
use crate::response::{Response, Verdict, respond_a1, respond_a2, respond_a3};
use crate::tree::{NodeId, StateTree};
use appraise_idiom::{Appraisals, DecisionRng, IsoGaussian, Target, name_stream, stream_rng};
use nalgebra::SVector;
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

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
/// 3. Proposal, evaluation and response of the algorithm (Figure 3); a reflective response
///    (A1 → A2, A2 → A3) runs the next algorithm within the same decision, reusing the
///    evaluations made so far.
#[derive(Clone, Debug)]
pub struct AffectiveController<const DS: usize> {
    pub(super) config: ResponseConfig,
    pub(super) tree: StateTree<DS>,
    next: Option<Algorithm>,
    step: usize,
    warm: BTreeMap<String, WarmGuide<DS>>,
    proposal: Arc<dyn MechanismProposal<DS>>,
    /// The targets of the last decision's evaluated mechanisms ([`ControllerView::targets`]).
    targets: Vec<(String, Target<DS>)>,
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

/// One decision in progress: what the steps of a decision ([`Controller::try_decide`]) share.
pub(super) struct Deciding<'e, const DS: usize, const DA: usize> {
    pub(super) input: &'e DecisionInput<DS>,
    pub(super) evaluator: &'e dyn MechanismEvaluator<DS, DA>,
    /// The decision step.
    pub(super) step: usize,
    /// Whether the decision started backtracking (in A3 with a path left).
    backtracking: bool,
    /// The tree node standing for the current state, if any.
    pub(super) here: Option<NodeId>,
    /// The evaluations so far.
    pub(super) cache: EvaluationCache<DS, DA>,
    /// The stream of random backtracking paths.
    pub(super) path_rng: DecisionRng,
    rec: Recorder,
}

/// One algorithm's deliberate attention proposal.
struct Proposal<const DS: usize> {
    /// The mechanisms, in proposal order.
    mechanisms: Vec<ProposedMechanism<DS>>,
    /// Their names by role.
    roles: RoleNames,
    /// A3: the next path states of `ℙ_BT` (nearest first) with their targets `p(Z_s^*)`.
    backtracking: Vec<(NodeId, IsoGaussian<DS>)>,
}

/// What the affective response of one algorithm leads to.
enum Outcome {
    /// A reflective response: run this algorithm next, in the same decision.
    Reflect(Algorithm),
    /// Effectuate a mechanism.
    Effectuate {
        /// Its name.
        chosen: String,
        /// Whether it is the constraint-avoidance backup.
        fallback: bool,
        /// Whether A3 opened a new branch.
        new_branch: bool,
    },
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
            targets: Vec::new(),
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

    /// The starting algorithm of a decision (Figure 4) and the decision's state: the current
    /// state visited in the state tree unless backtracking.
    fn start<'e, const DA: usize>(
        &mut self,
        input: &'e DecisionInput<DS>,
        evaluator: &'e dyn MechanismEvaluator<DS, DA>,
    ) -> (Algorithm, Deciding<'e, DS, DA>) {
        let mut rec = Recorder::new();
        let step = self.step;
        self.step += 1;
        let algorithm = match self.next {
            None if input.goal.is_some() => Algorithm::A1,
            None | Some(Algorithm::Aks) => Algorithm::A2,
            Some(Algorithm::A1) if input.goal.is_none() => Algorithm::A2,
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

        let d = Deciding {
            input,
            evaluator,
            step,
            backtracking,
            here,
            cache: EvaluationCache::<DS, DA>::new(input.seed)
                .with_warm_guides(std::mem::take(&mut self.warm)),
            path_rng: stream_rng(input.seed, name_stream("backtracking path")),
            rec,
        };
        (algorithm, d)
    }

    /// Figure 3, step 1, deliberate attention proposal: which mechanisms `algorithm` evaluates
    /// ([`MechanismProposal::propose`]). For A3 the backtracking path `ℙ_BT` is set first when
    /// there is none (`set_path_to_backtrack()`), and SR is proposed towards each of its next
    /// states.
    fn propose<const DA: usize>(
        &mut self,
        d: &mut Deciding<'_, DS, DA>,
        algorithm: Algorithm,
    ) -> Result<Proposal<DS>, DecisionError> {
        let t = Instant::now();
        // Time spent evaluating deferred mechanisms inside the proposal.
        let mut waited = Duration::ZERO;
        let (state, evaluator) = (&d.input.state, d.evaluator);
        if algorithm == Algorithm::A3 {
            self.consume_within_spread(state, evaluator, 0);
        }
        if algorithm == Algorithm::A3 && self.tree.path().is_empty() {
            waited += self.new_backtracking_path(d)?;
        }
        if algorithm == Algorithm::A3 {
            self.sight_along_path(&state.mean, evaluator);
        }
        let backtracking: Vec<_> = self
            .tree
            .next_path_states(self.config.max_backtracking_evaluations)
            .iter()
            .map(|&n| (n, self.backtracking_target(n, &state.mean, evaluator)))
            .collect();
        let bt_goal_coordinates: Vec<SVector<f64, DS>> = backtracking
            .iter()
            .map(|(_, p)| evaluator.model().goal_coordinates(&p.mean))
            .collect();
        let goal = d.input.goal.as_ref();
        let proposals = self.proposal.propose(
            algorithm,
            &ProposalContext {
                state,
                goal,
                backtracking: &backtracking,
                seed: d.input.seed,
                goal_coordinates: Some(evaluator.model().goal_coordinates(&state.mean)),
                backtracking_goal_coordinates: &bt_goal_coordinates,
                goal_space: evaluator.model().goal_space(),
                goal_distance: goal.and(evaluator.model().goal_distance(&state.mean)),
            },
        );
        // Whatever a user's proposal wrote, its mechanisms are proposed by this algorithm.
        let mechanisms: Vec<ProposedMechanism<DS>> = proposals
            .into_iter()
            .map(|mut p| {
                p.proposed_by = algorithm;
                p
            })
            .collect();
        let roles = RoleNames::of(algorithm, &mechanisms)?;
        d.rec.timings.proposal_seconds += t.elapsed().saturating_sub(waited).as_secs_f64();
        d.rec.timings.evaluation_wall_seconds += waited.as_secs_f64();
        Ok(Proposal {
            mechanisms,
            roles,
            backtracking,
        })
    }

    /// Figure 3, step 2, deliberate attention evaluation: the posterior `q_φ(Z_Mb)` and the
    /// expected appraisals of every proposed mechanism not evaluated yet in this decision
    /// (Eq. 3, in parallel). Under [`ResponseConfig::lazy_evaluation`] CA and the backtracking
    /// SRs wait until the response reads them.
    fn evaluate<const DA: usize>(
        &self,
        d: &mut Deciding<'_, DS, DA>,
        mechanisms: Vec<ProposedMechanism<DS>>,
    ) -> Result<(), DecisionError> {
        let lazy = self.config.lazy_evaluation;
        d.rec.timings.evaluation_wall_seconds += d
            .cache
            .evaluate_deferring(d.evaluator, mechanisms, |p| {
                lazy && matches!(p.role, Role::ConstraintAvoidance | Role::Backtrack(_))
            })?
            .as_secs_f64();
        Ok(())
    }

    /// Figure 3, step 3, affective response: Algorithm A1, A2 or A3 over the expected
    /// appraisals ([`respond_a1`](crate::response::respond_a1) …), then what its verdict does to the
    /// state tree (a new branch, a consumed path state, a new path).
    fn respond<const DA: usize>(
        &mut self,
        d: &mut Deciding<'_, DS, DA>,
        algorithm: Algorithm,
        roles: &RoleNames,
        backtracking: &[(NodeId, IsoGaussian<DS>)],
    ) -> Result<Outcome, DecisionError> {
        let t = Instant::now();
        // Time spent evaluating deferred mechanisms inside the response.
        let mut waited = Duration::ZERO;
        let response = self.response(d, algorithm, roles, backtracking, &mut waited)?;
        d.rec.impasses.extend(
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
                d.rec.timings.response_seconds += t.elapsed().saturating_sub(waited).as_secs_f64();
                d.rec.timings.evaluation_wall_seconds += waited.as_secs_f64();
                return Ok(Outcome::Reflect(next));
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
                if d.backtracking {
                    self.tree.visit(d.step, d.input.state);
                }
                new_branch = true;
                (mechanism, fallback)
            }
            Verdict::Backtrack { index, mechanism } => {
                let (node, target) = backtracking[index];
                let used_up = if target.mean != self.tree.node(node).state.mean {
                    // Sighted backtracking aims part of the way only: the state stays the
                    // next target and the robot is not there yet.
                    self.tree.skip_path_to(index);
                    false
                } else {
                    match self.config.path_consumption {
                        PathConsumption::Passed => self.tree.consume_passed(index),
                        PathConsumption::ChosenAndNearer => self.tree.consume(index),
                        PathConsumption::Considered => self
                            .tree
                            .consume_considered(index, self.config.max_backtracking_evaluations),
                    }
                };
                if used_up {
                    waited += self.new_backtracking_path(d)?;
                }
                (mechanism, false)
            }
        };
        // A new branch has cleared the path already.
        if algorithm == Algorithm::A3 && fallback && self.config.replan_after_fallback {
            self.tree.clear_path();
        }
        d.rec.timings.response_seconds += t.elapsed().saturating_sub(waited).as_secs_f64();
        d.rec.timings.evaluation_wall_seconds += waited.as_secs_f64();
        Ok(Outcome::Effectuate {
            chosen,
            fallback,
            new_branch,
        })
    }

    /// The response of `algorithm` ([`respond_a1`](crate::response::respond_a1),
    /// [`respond_a2`](crate::response::respond_a2), [`respond_a3`](crate::response::respond_a3)), evaluating a
    /// deferred mechanism when it is read; the time waited for them is added to `waited`.
    fn response<const DA: usize>(
        &self,
        d: &mut Deciding<'_, DS, DA>,
        algorithm: Algorithm,
        roles: &RoleNames,
        backtracking: &[(NodeId, IsoGaussian<DS>)],
        waited: &mut Duration,
    ) -> Result<Response, DecisionError> {
        let (cache, evaluator) = (&mut d.cache, d.evaluator);
        let goal_names: Vec<&str> = roles.goal.iter().map(String::as_str).collect();
        let explore_names: Vec<&str> = roles.explore.iter().map(String::as_str).collect();
        let mut read = |name: &str| -> Result<Appraisals, DecisionError> {
            if cache.is_deferred(name) {
                *waited += cache.evaluate_named(evaluator, name)?;
            }
            Ok(cache
                .get(name)
                .map(|(_, e)| e.expected)
                .unwrap_or_else(|| panic!("mechanism `{name}` was not evaluated")))
        };
        let config = &self.config;
        match algorithm {
            Algorithm::A1 => respond_a1(config, &mut read, &roles.ca, &goal_names),
            Algorithm::A2 => respond_a2(
                config,
                &mut read,
                &roles.ca,
                &explore_names,
                d.input.goal.and(goal_names.first().copied()),
            ),
            Algorithm::A3 => {
                let names: Vec<String> = backtracking
                    .iter()
                    .map(|(n, _)| backtracking_name(*n))
                    .collect();
                respond_a3(config, &mut read, &roles.ca, &explore_names, &names)
            }
            Algorithm::Aks => unreachable!("the affective controller never runs AKS"),
        }
    }

    /// The end of a decision: the next starting algorithm (Figure 4), the promise of the current
    /// state's node, the warm guides for the next decision and the record.
    fn finish<const DA: usize>(
        &mut self,
        mut d: Deciding<'_, DS, DA>,
        algorithm: Algorithm,
        chosen: String,
        fallback: bool,
        new_branch: bool,
    ) -> Result<Decision<DS, DA>, DecisionError> {
        let role = d
            .cache
            .get(&chosen)
            .map(|(p, _)| p.role)
            .expect("the chosen mechanism was evaluated");
        let next = role.next_algorithm(algorithm);
        self.next = Some(next);
        if let Some(n) = d.here {
            d.rec.timings.evaluation_wall_seconds += self
                .record_promise(n, &mut d.cache, d.evaluator)?
                .as_secs_f64();
        }
        self.warm = d.cache.warm_guides();
        self.targets = d.cache.targets();
        let path = self.tree.path().to_vec();
        Ok(d.rec
            .finish(d.step, d.cache, chosen, fallback, next, new_branch, path))
    }
}

impl<const DS: usize, const DA: usize> Controller<DS, DA> for AffectiveController<DS> {
    fn name(&self) -> &'static str {
        "AR"
    }

    fn view(&self) -> ControllerView<'_, DS> {
        ControllerView {
            tree: Some(&self.tree),
            path: self.tree.path(),
            targets: &self.targets,
            next_algorithm: self.next,
        }
    }

    /// Figure 3 for each algorithm run: `propose`,
    /// `evaluate`, `respond`, until a response effectuates
    /// a mechanism.
    fn try_decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Decision<DS, DA>, DecisionError> {
        let (mut algorithm, mut d) = self.start(input, evaluator);
        loop {
            d.rec.algorithms.push(algorithm);
            let proposal = self.propose(&mut d, algorithm)?;
            let roles = proposal.roles;
            let backtracking = proposal.backtracking;
            self.evaluate(&mut d, proposal.mechanisms)?;
            match self.respond(&mut d, algorithm, &roles, &backtracking)? {
                Outcome::Reflect(next) => algorithm = next,
                Outcome::Effectuate {
                    chosen,
                    fallback,
                    new_branch,
                } => return self.finish(d, algorithm, chosen, fallback, new_branch),
            }
        }
    }
}
