//! Deliberate attention proposal: which mechanisms each algorithm evaluates.

use crate::tree::NodeId;
use appraise_idiom::{
    AttentionMechanism, IsoGaussian, MechanismKind, StandardMechanism, StateSpace, Target,
    name_stream, standard_normal, stream_rng,
};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The part of the controller that runs: the three affective responses of Appendix A, or the AKS
/// idiom's single fixed mechanism.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Algorithm {
    /// Algorithm A1, the affective response for state reach.
    A1,
    /// Algorithm A2, the affective response for explore.
    A2,
    /// Algorithm A3, the affective response for backtracking.
    A3,
    /// The AKS idiom (paper Eq. 2): one fixed mechanism, no response.
    #[serde(rename = "AKS")]
    Aks,
}

impl Algorithm {
    /// `"A1"`, `"A2"`, `"A3"` or `"AKS"`.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::A1 => "A1",
            Algorithm::A2 => "A2",
            Algorithm::A3 => "A3",
            Algorithm::Aks => "AKS",
        }
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a proposed mechanism is for; decides which algorithm the next decision starts in when it
/// produces the executed action (Figure 4, dotted lines).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Role {
    /// CA: the next decision starts in the algorithm that fell back to it.
    ConstraintAvoidance,
    /// SR, SRP or SRE towards the goal `Z_s^*`: next decision in A1.
    Goal,
    /// E or EP: next decision in A2.
    Explore,
    /// SR towards state-tree node `NodeId` of the backtracking path: next decision in A3.
    Backtrack(NodeId),
    /// The AKS mechanism.
    ActiveKnowledgeSearch,
}

impl Role {
    /// The algorithm the next decision starts in when this role produced the action chosen by
    /// `chosen_in`.
    pub fn next_algorithm(self, chosen_in: Algorithm) -> Algorithm {
        match self {
            Role::ConstraintAvoidance => chosen_in,
            Role::Goal => Algorithm::A1,
            Role::Explore => Algorithm::A2,
            Role::Backtrack(_) => Algorithm::A3,
            Role::ActiveKnowledgeSearch => Algorithm::Aks,
        }
    }
}

/// A mechanism proposed for evaluation: one of the paper's or any [`AttentionMechanism`] of the
/// user's (a [`CustomMechanism`](appraise_idiom::CustomMechanism) or an own type).
#[derive(Clone, Debug)]
pub struct ProposedMechanism<const DS: usize> {
    /// What it is for: A1-A3 read the mechanisms of each role (goal seeking, exploring,
    /// constraint avoiding, backtracking) by role, not by name.
    pub role: Role,
    /// The algorithm that proposed it.
    pub proposed_by: Algorithm,
    /// The mechanism, with a name unique within the decision.
    pub mechanism: Arc<dyn AttentionMechanism<DS>>,
    /// Which of the paper's mechanisms it is (`None` for a user's mechanism).
    pub kind: Option<MechanismKind>,
}

impl<const DS: usize> PartialEq for ProposedMechanism<DS> {
    fn eq(&self, other: &Self) -> bool {
        self.role == other.role
            && self.proposed_by == other.proposed_by
            && self.kind == other.kind
            && self.name() == other.name()
            && self.mechanism.intermediate() == other.mechanism.intermediate()
            && self.mechanism.last() == other.mechanism.last()
            && self.mechanism.target() == other.mechanism.target()
    }
}

impl<const DS: usize> ProposedMechanism<DS> {
    /// One of the paper's mechanisms.
    pub fn standard(role: Role, proposed_by: Algorithm, mechanism: StandardMechanism<DS>) -> Self {
        Self {
            role,
            proposed_by,
            kind: Some(mechanism.kind()),
            mechanism: Arc::new(mechanism),
        }
    }

    /// A user's mechanism.
    pub fn custom(
        role: Role,
        proposed_by: Algorithm,
        mechanism: impl AttentionMechanism<DS> + 'static,
    ) -> Self {
        Self {
            role,
            proposed_by,
            kind: None,
            mechanism: Arc::new(mechanism),
        }
    }

    /// A user's mechanism for the algorithm at hand: the [`AffectiveController`] sets
    /// [`proposed_by`](Self::proposed_by) to the algorithm whose proposal returned it, so a
    /// [`MechanismProposal`] need not repeat it (until then it reads [`Algorithm::A1`]).
    ///
    /// [`AffectiveController`]: crate::AffectiveController
    pub fn user(role: Role, mechanism: impl AttentionMechanism<DS> + 'static) -> Self {
        Self::custom(role, Algorithm::A1, mechanism)
    }

    /// Its name.
    pub fn name(&self) -> &str {
        self.mechanism.name()
    }
}

/// Deliberate attention proposal as an extension point: which mechanisms each algorithm
/// evaluates. [`PaperProposal`] is the paper's set (the default of [`AffectiveController`]);
/// a user's proposal may extend it (call [`PaperProposal::propose`] and push mechanisms of its
/// own with the role they play) or replace it. A1 reads the [`Role::Goal`] mechanisms (the first
/// one is the reference "SR" of its desirability rule), A2 and A3 the [`Role::Explore`] ones, A2
/// its first [`Role::Goal`] one (the SR rule), A3 the [`Role::Backtrack`] ones; every algorithm
/// needs one [`Role::ConstraintAvoidance`] mechanism, and A2 and A3 at least one explorer.
///
/// [`AffectiveController`]: crate::AffectiveController
pub trait MechanismProposal<const DS: usize>: Send + Sync + std::fmt::Debug {
    /// The mechanisms `algorithm` evaluates under `ctx`, names unique within the list.
    fn propose(
        &self,
        algorithm: Algorithm,
        ctx: &ProposalContext<'_, DS>,
    ) -> Vec<ProposedMechanism<DS>>;
}

/// The paper's proposal (`propose`), optionally with the goal and the backtracking targets on
/// the planning model's goal coordinates ([`Target::on_goal_coordinates`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PaperProposal {
    /// The goal `p(Z_s^*)` is over the goal coordinates `y = g(z_s)` (default `false`: the state).
    pub goal_on_goal_coordinates: bool,
    /// Backtracking targets are over the goal coordinates of the visited states (default
    /// `false`: the visited states themselves).
    pub backtracking_on_goal_coordinates: bool,
}

impl<const DS: usize> MechanismProposal<DS> for PaperProposal {
    fn propose(
        &self,
        algorithm: Algorithm,
        ctx: &ProposalContext<'_, DS>,
    ) -> Vec<ProposedMechanism<DS>> {
        propose_with(algorithm, ctx, self)
    }
}

impl PaperProposal {
    /// The name of ConstraintAvoidance.
    pub const CA: &'static str = CA;
    /// The name of StateReach towards the goal.
    pub const SR: &'static str = SR;
    /// The name of StateReachWithProgress towards the goal.
    pub const SRP: &'static str = SRP;
    /// The name of StateReachWithExplore towards the goal.
    pub const SRE: &'static str = SRE;
    /// The name of Explore.
    pub const E: &'static str = E;
    /// The name of ExploreWithProgress.
    pub const EP: &'static str = EP;
    /// The name of the AKS mechanism.
    pub const AKS: &'static str = AKS;

    /// The name of StateReach towards backtracking state `node`: `"SR[bt <node>]"`.
    pub fn backtracking_name(node: NodeId) -> String {
        backtracking_name(node)
    }
}

/// The name of ConstraintAvoidance.
pub(crate) const CA: &str = "CA";
/// The name of StateReach towards the goal.
pub(crate) const SR: &str = "SR";
/// The name of StateReachWithProgress towards the goal.
pub(crate) const SRP: &str = "SRP";
/// The name of StateReachWithExplore towards the goal.
pub(crate) const SRE: &str = "SRE";
/// The name of Explore.
pub(crate) const E: &str = "E";
/// The name of ExploreWithProgress.
pub(crate) const EP: &str = "EP";
/// The name of the AKS mechanism.
pub(crate) const AKS: &str = "AKS";

/// The name of StateReach towards backtracking state `node`: `"SR[bt <node>]"`.
pub(crate) fn backtracking_name(node: NodeId) -> String {
    format!("SR[bt {node}]")
}

/// What a proposal is conditioned on.
#[derive(Clone, Copy, Debug)]
pub struct ProposalContext<'a, const DS: usize> {
    /// `p(z_s^t)`, the current state distribution.
    pub state: &'a IsoGaussian<DS>,
    /// `p(Z_s^*)`, the goal, if known.
    pub goal: Option<&'a IsoGaussian<DS>>,
    /// The next states of the backtracking path `ℙ_BT` (nearest first) with their distributions:
    /// A3's StateReach targets.
    pub backtracking: &'a [(NodeId, IsoGaussian<DS>)],
    /// The decision seed (the targets' KL baselines draw from it).
    pub seed: u64,
    /// The goal coordinates `g(μ)` of the current state's mean (the baseline of targets on goal
    /// coordinates; `None` when unknown, then such targets use `μ` itself).
    pub goal_coordinates: Option<SVector<f64, DS>>,
    /// The goal coordinates of the means of [`backtracking`](Self::backtracking), in the same
    /// order (empty when unknown, then the means themselves are used).
    pub backtracking_goal_coordinates: &'a [SVector<f64, DS>],
    /// The space of the goal coordinates ([`PlanningModel::goal_space`]); backtracking targets
    /// on goal coordinates take it when no goal is given (`None`: the visited state's space).
    ///
    /// [`PlanningModel::goal_space`]: appraise_idiom::PlanningModel::goal_space
    pub goal_space: Option<StateSpace<DS>>,
    /// Beyond the paper: the planning model's distance from the current state's mean to the
    /// goal ([`PlanningModel::goal_distance`](appraise_idiom::PlanningModel::goal_distance)),
    /// if it has one; then the goal's target measures that distance
    /// ([`Target::on_goal_distance`]) whatever the proposal's options. `None`: the paper's.
    pub goal_distance: Option<f64>,
}

impl<const DS: usize> ProposalContext<'_, DS> {
    /// A target towards `distribution`: on the state (`decision_target`) or on the goal
    /// coordinates ([`Target::on_goal_coordinates`] from [`ProposalContext::goal_coordinates`]).
    pub fn target(
        &self,
        distribution: IsoGaussian<DS>,
        on_goal_coordinates: bool,
        key: &str,
    ) -> Target<DS> {
        if on_goal_coordinates {
            let y = self.goal_coordinates.unwrap_or(self.state.mean);
            Target::on_goal_coordinates(distribution, &y)
        } else {
            decision_target(distribution, self.state, self.seed, key)
        }
    }
}

/// A target for `distribution` with its KL baseline against the current state, computed once per
/// decision from the random stream `key` of the decision seed (so SR, SRP and SRE towards one goal
/// share one baseline, and the baseline does not depend on evaluation order).
pub(crate) fn decision_target<const DS: usize>(
    distribution: IsoGaussian<DS>,
    state: &IsoGaussian<DS>,
    seed: u64,
    key: &str,
) -> Target<DS> {
    let eps = standard_normal(&mut stream_rng(seed, name_stream(key)));
    Target::new(distribution, state, &eps)
}

/// Deliberate attention proposal for `algorithm` (Appendix A, "Require" lines):
///
/// * A1: CA, SR, SRP, SRE towards the goal (only CA without a goal);
/// * A2: CA, E, EP, and SR when a goal is known;
/// * A3: CA, E, EP, and SR towards each state of `ctx.backtracking` (goal = that past state's
///   distribution, baseline = KL of the current state against it), named by
///   [`backtracking_name`];
/// * AKS: the AKS mechanism alone.
pub(crate) fn propose<const DS: usize>(
    algorithm: Algorithm,
    ctx: &ProposalContext<'_, DS>,
) -> Vec<ProposedMechanism<DS>> {
    propose_with(algorithm, ctx, &PaperProposal::default())
}

fn propose_with<const DS: usize>(
    algorithm: Algorithm,
    ctx: &ProposalContext<'_, DS>,
    on: &PaperProposal,
) -> Vec<ProposedMechanism<DS>> {
    let item = |role, mechanism| ProposedMechanism::standard(role, algorithm, mechanism);
    let goal_target = || {
        ctx.goal.map(|g| match ctx.goal_distance {
            Some(d) => Target::on_goal_distance(*g, d),
            None => ctx.target(*g, on.goal_on_goal_coordinates, "target goal"),
        })
    };
    let ca = || {
        item(
            Role::ConstraintAvoidance,
            StandardMechanism::constraint_avoidance(),
        )
    };
    let explore = || {
        [
            item(Role::Explore, StandardMechanism::explore()),
            item(Role::Explore, StandardMechanism::explore_with_progress()),
        ]
    };
    let mut out = Vec::new();
    match algorithm {
        Algorithm::A1 => {
            out.push(ca());
            if let Some(t) = goal_target() {
                for kind in [
                    MechanismKind::StateReach,
                    MechanismKind::StateReachWithProgress,
                    MechanismKind::StateReachWithExplore,
                ] {
                    let m = StandardMechanism::new(kind, Some(t)).expect("a state-reach kind");
                    out.push(item(Role::Goal, m));
                }
            }
        }
        Algorithm::A2 => {
            out.push(ca());
            out.extend(explore());
            if let Some(t) = goal_target() {
                out.push(item(Role::Goal, StandardMechanism::state_reach(t)));
            }
        }
        Algorithm::A3 => {
            out.push(ca());
            out.extend(explore());
            for (k, &(node, mut dist)) in ctx.backtracking.iter().enumerate() {
                let name = backtracking_name(node);
                if on.backtracking_on_goal_coordinates {
                    // Towards the visited state's goal coordinates, with the goal's spread.
                    if let Some(&y) = ctx.backtracking_goal_coordinates.get(k) {
                        dist.mean = y;
                    }
                    if let Some(g) = ctx.goal {
                        dist.sd = g.sd;
                        dist.space = g.space;
                    } else if let Some(space) = ctx.goal_space {
                        dist.space = space;
                    }
                }
                let t = ctx.target(
                    dist,
                    on.backtracking_on_goal_coordinates,
                    &format!("target {name}"),
                );
                out.push(item(
                    Role::Backtrack(node),
                    StandardMechanism::state_reach(t).named(name),
                ));
            }
        }
        Algorithm::Aks => out.push(item(
            Role::ActiveKnowledgeSearch,
            StandardMechanism::active_knowledge_search(),
        )),
    }
    out
}
