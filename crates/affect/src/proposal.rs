//! Deliberate attention proposal: which mechanisms each algorithm evaluates.

use crate::tree::NodeId;
use appraise_idiom::{
    IsoGaussian, MechanismKind, StandardMechanism, Target, name_stream, standard_normal, stream_rng,
};
use serde::{Deserialize, Serialize};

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

/// A mechanism proposed for evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct ProposedMechanism<const DS: usize> {
    /// What it is for.
    pub role: Role,
    /// The algorithm that proposed it.
    pub proposed_by: Algorithm,
    /// The mechanism, with a name unique within the decision.
    pub mechanism: StandardMechanism<DS>,
}

impl<const DS: usize> ProposedMechanism<DS> {
    /// Its name.
    pub fn name(&self) -> &str {
        appraise_idiom::AttentionMechanism::name(&self.mechanism)
    }
}

/// The name of ConstraintAvoidance.
pub const CA: &str = "CA";
/// The name of StateReach towards the goal.
pub const SR: &str = "SR";
/// The name of StateReachWithProgress towards the goal.
pub const SRP: &str = "SRP";
/// The name of StateReachWithExplore towards the goal.
pub const SRE: &str = "SRE";
/// The name of Explore.
pub const E: &str = "E";
/// The name of ExploreWithProgress.
pub const EP: &str = "EP";
/// The name of the AKS mechanism.
pub const AKS: &str = "AKS";

/// The name of StateReach towards backtracking state `node`: `"SR[bt <node>]"`.
pub fn backtracking_name(node: NodeId) -> String {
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
}

/// A target for `distribution` with its KL baseline against the current state, computed once per
/// decision from the random stream `key` of the decision seed (so SR, SRP and SRE towards one goal
/// share one baseline, and the baseline does not depend on evaluation order).
pub fn decision_target<const DS: usize>(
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
pub fn propose<const DS: usize>(
    algorithm: Algorithm,
    ctx: &ProposalContext<'_, DS>,
) -> Vec<ProposedMechanism<DS>> {
    let item = |role, mechanism| ProposedMechanism {
        role,
        proposed_by: algorithm,
        mechanism,
    };
    let goal_target = || {
        ctx.goal
            .map(|g| decision_target(*g, ctx.state, ctx.seed, "target goal"))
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
            for &(node, dist) in ctx.backtracking {
                let name = backtracking_name(node);
                let t = decision_target(dist, ctx.state, ctx.seed, &format!("target {name}"));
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
