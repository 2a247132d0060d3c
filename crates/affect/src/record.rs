//! The decision record: what one decision did, for the experiment logs (and Figure 7).

use crate::proposal::{Algorithm, Role};
use crate::response::Impasse;
use crate::tree::NodeId;
use appraise_idiom::{Appraisals, MechanismKind, Target};
use serde::{Deserialize, Serialize};

/// One evaluated mechanism.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MechanismRecord {
    /// Its name (unique within the decision).
    pub name: String,
    /// Which of the paper's mechanisms it is (`None`, serialised `null`, for a user's
    /// mechanism).
    pub kind: Option<MechanismKind>,
    /// What it was proposed for.
    pub role: Role,
    /// The algorithm that proposed it first.
    pub proposed_by: Algorithm,
    /// Its target `p(Z_s^*)`, for state-reach mechanisms.
    pub target: Option<TargetRecord>,
    /// Its expected appraisals.
    pub expected: Appraisals,
    /// Wall time of its inference (SVI), seconds.
    pub inference_seconds: f64,
    /// Wall time of its posterior appraisal, seconds.
    pub appraisal_seconds: f64,
}

/// The target `p(Z_s^*)` of a state-reach mechanism ([`Target`]), serialisable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetRecord {
    /// The mean of `p(Z_s^*)` (over the state, or the goal coordinates `y = g(z_s)` when
    /// [`on_goal_coordinates`](Self::on_goal_coordinates)).
    pub mean: Vec<f64>,
    /// Its standard deviation `σ`.
    pub sd: f64,
    /// The KL baseline of the current state against it.
    pub baseline: f64,
    /// Whether it is over the goal coordinates.
    pub on_goal_coordinates: bool,
    /// Whether its desirability measures the planning model's goal distance.
    pub on_goal_distance: bool,
}

impl<const DS: usize> From<&Target<DS>> for TargetRecord {
    fn from(t: &Target<DS>) -> Self {
        Self {
            mean: t.distribution.mean.iter().copied().collect(),
            sd: t.distribution.sd,
            baseline: t.baseline,
            on_goal_coordinates: t.on_goal_coordinates,
            on_goal_distance: t.on_goal_distance,
        }
    }
}

/// An impasse and the algorithm that detected it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImpasseRecord {
    /// The algorithm.
    pub algorithm: Algorithm,
    /// The impasse.
    pub impasse: Impasse,
}

/// Wall times of one decision, seconds (the split of the paper's Figure 7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timings {
    /// Deliberate attention proposal (building mechanisms, targets and backtracking paths).
    pub proposal_seconds: f64,
    /// Inference (SVI), summed over the evaluated mechanisms.
    pub inference_seconds: f64,
    /// Posterior appraisal, summed over the evaluated mechanisms.
    pub appraisal_seconds: f64,
    /// Wall time of the (parallel) evaluation phases.
    pub evaluation_wall_seconds: f64,
    /// The affective responses themselves (decisions and state-tree updates).
    pub response_seconds: f64,
    /// The whole decision.
    pub total_seconds: f64,
}

/// What one decision did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecisionRecord {
    /// The decision step (0 for the first decision of the controller).
    pub step: usize,
    /// The algorithms run, in order (e.g. `["A1", "A2"]` after a no-change impasse in A1).
    pub algorithms: Vec<Algorithm>,
    /// Every evaluated mechanism, in evaluation order.
    pub mechanisms: Vec<MechanismRecord>,
    /// The impasses detected.
    pub impasses: Vec<ImpasseRecord>,
    /// The name of the mechanism whose action is executed.
    pub chosen: String,
    /// Whether the chosen mechanism is the constraint-avoidance backup.
    pub fallback: bool,
    /// The executed action (the first step of the chosen plan, transformed).
    pub action: Vec<f64>,
    /// The algorithm the next decision starts in.
    pub next_algorithm: Algorithm,
    /// Whether A3 opened a new state-tree branch.
    pub new_branch: bool,
    /// The backtracking path after the decision, nearest state first (empty when not
    /// backtracking).
    pub backtracking_path: Vec<NodeId>,
    /// Wall times.
    pub timings: Timings,
}

impl DecisionRecord {
    /// The record of mechanism `name`, if it was evaluated.
    pub fn mechanism(&self, name: &str) -> Option<&MechanismRecord> {
        self.mechanisms.iter().find(|m| m.name == name)
    }

    /// Whether `impasse` was detected (by any algorithm).
    pub fn has_impasse(&self, impasse: Impasse) -> bool {
        self.impasses.iter().any(|i| i.impasse == impasse)
    }
}
