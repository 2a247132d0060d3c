//! # appraise-affect
//!
//! The single-layer control structure of the paper (Sections 5 and 6.3, Figure 4, Appendix A):
//! each decision is a **deliberate attention proposal** (which mechanisms to evaluate), a
//! **deliberate attention evaluation** (SVI per mechanism, giving its posterior plan and expected
//! appraisals) and an **affective response** (Algorithms A1-A3) that effectuates one plan or
//! reflectively runs another algorithm. The earlier AKS idiom (one fixed mechanism, Eq. 2) sits
//! behind the same [`Controller`] trait, so experiments swap controllers by configuration
//! ([`ControllerSpec`]).
//!
//! Layering: on top of [`appraise_idiom`] (mechanisms, appraisals, random streams) and
//! [`appraise_svi`] (the [`Evaluation`](appraise_svi::Evaluation) of one mechanism); generic over the state and action
//! dimensions `DS`, `DA`. It knows nothing of grids, lidars, files or terminals; the experiment
//! binaries log the serialisable [`record::DecisionRecord`].
//!
//! | paper | item |
//! |---|---|
//! | Figure 3, deliberate attention proposal | [`ProposedMechanism`], [`PaperProposal`], [`ProposalContext`] |
//! | Figure 3, deliberate attention evaluation | [`MechanismEvaluator`] (one `evaluate`, the model-side [`ModelQueries`]), [`SviEvaluator`] |
//! | Figure 3, affective response: Algorithms A1, A2, A3 | [`response::respond_a1`], [`response::respond_a2`], [`response::respond_a3`] |
//! | `P_z_p_lim`, `P_z_i_lim`, `P_z_i_Δ`, `P_z_C_lim`, `P_min_backtracking`, `T_BT` | [`ResponseConfig`] |
//! | Figure 4 transitions | [`AffectiveController`], [`Role::next_algorithm`] |
//! | state tree, `ℙ_BT`, `set_path_to_backtrack()`, `create_new_state_branch()` | [`tree::StateTree`] |
//! | the AKS idiom (Eq. 2) | [`AksController`] |
//! | (beyond the paper) proposal as an extension point | [`MechanismProposal`], [`AffectiveController::with_proposal`] |
//! | (beyond the paper) the generic agent loop | [`agent`]: [`agent::Environment`], [`agent::run_agent`] |
//! | (beyond the paper) distances on the goal coordinates, no A3 stall on states at the robot's feet | [`Metric`], [`ResponseConfig::metric`], [`ResponseConfig::consume_within_spread`], [`ModelQueries::goal_space`] |
//! | (beyond the paper) lazy evaluation, exact: CA and the backtracking SRs only when read | [`ResponseConfig::lazy_evaluation`]; the responses read on demand ([`response::respond_a1`]) |
//! | (beyond the paper) anytime decisions: SVI stopped at a wall-clock deadline | [`Controller::try_decide_within`], [`EvaluationRequest::deadline`] |
//!
//! ## Example
//!
//! A downstream evaluator writes one method. This one stands in for SVI with scripted
//! appraisals: state reach offers no progress (a no-change impasse in A1), so A2 runs in the
//! same decision, reusing CA's evaluation, and takes Explore.
//!
//! ```
//! use appraise_affect::{
//!     AffectiveController, Algorithm, Controller, DecisionInput, EvaluationRequest,
//!     MechanismEvaluator, ResponseConfig, response::Impasse,
//! };
//! use appraise_idiom::{Appraisals, DecisionRng, IsoGaussian};
//! use appraise_svi::Evaluation;
//! use nalgebra::Vector2;
//!
//! struct Scripted;
//!
//! impl MechanismEvaluator<2, 2> for Scripted {
//!     fn evaluate(&self, request: &EvaluationRequest<'_, 2>, _: &mut DecisionRng) -> Evaluation<2, 2> {
//!         let p = |ac: f64, d: f64, progress: f64, i: f64| Appraisals {
//!             accumulated_constraints: ac, constraint: ac, desirability: d, progress, information_gain: i,
//!         };
//!         let name = request.mechanism.name();
//!         let (expected, action) = match name {
//!             "CA" => (p(0.9, 0.0, 0.0, 0.0), Vector2::new(0.0, 0.0)),
//!             "SR" => (p(1.0, 0.8, 0.1, 0.0), Vector2::new(1.0, 0.0)),
//!             "SRP" => (p(1.0, 0.7, 0.2, 0.0), Vector2::new(1.0, 0.1)),
//!             "SRE" => (p(1.0, 0.6, 0.3, 0.0), Vector2::new(1.0, 0.2)),
//!             "E" => (p(1.0, 0.0, 0.9, 0.4), Vector2::new(0.0, 1.0)),
//!             _ => (p(1.0, 0.0, 0.9, 0.2), Vector2::new(0.0, 0.5)),
//!         };
//!         Evaluation::without_inference(name, expected, vec![action])
//!     }
//! }
//!
//! let mut controller = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
//! let input = DecisionInput {
//!     state: IsoGaussian::new(Vector2::zeros(), 0.2 / 3.0),
//!     goal: Some(IsoGaussian::new(Vector2::new(5.0, 0.0), 0.5 / 3.0)),
//!     seed: 42,
//! };
//! let decision = controller.try_decide(&input, &Scripted).unwrap();
//! let record = &decision.record;
//! assert_eq!(record.algorithms, vec![Algorithm::A1, Algorithm::A2]);
//! assert!(record.has_impasse(Impasse::NoChange));
//! assert_eq!(record.chosen, "E");
//! assert_eq!(decision.action, Vector2::new(0.0, 1.0));
//! assert_eq!(record.next_algorithm, Algorithm::A2); // E produced the action
//! assert_eq!(record.mechanisms.len(), 6); // CA evaluated once for both algorithms
//! ```
//!
//! With the real engine, build an [`SviEvaluator`] from the decision's
//! [`DecisionModel`](appraise_idiom::DecisionModel) and an [`SviConfig`](appraise_svi::SviConfig)
//! at every step and pass it instead.
//!
//! ## Determinism
//!
//! Every random choice of a decision derives from [`DecisionInput::seed`]: each mechanism is
//! evaluated with `stream_rng(seed, name_stream(name))` (names are unique within a decision), the
//! KL baseline of a target with the stream of `"target goal"` or `"target SR[bt n]"`, random
//! backtracking paths with the stream of `"backtracking path"`. Mechanisms are evaluated in
//! parallel with rayon, but the records and actions depend on neither the thread count nor the
//! order.
//!
//! ## Choices where the paper and docs/reference-notes.md are silent
//!
//! * **Ties** in "most desirable" / "most informative" keep the proposal order (SR, SRP, SRE;
//!   E, EP).
//! * **A2's SR rule when SR then fails the constraint rule**: the candidate E/EP is dropped and
//!   the next one is tried (again with the SR rule); after all, CA. The pseudo-code's
//!   `until DAMS ≠ ∅` is read as `until DAMS = ∅`.
//! * **A3 when no path state qualifies** (or the path is empty): CA. The pseudo-code's line 19
//!   would re-test the loop variable (the nearest state) by the constraint rule alone; we use
//!   the "else CA" of the notes. When E/EP qualifies for a new branch but fails the constraint
//!   rule (line 19), the branch is still opened and CA is effectuated; CA keeps A3.
//! * **Path consumption**: taking SR towards path state `k` drops states `0..=k` (the reached
//!   one and every nearer one), not the pseudo-code's `ℙ_BT \ DAMS` (which would drop the farther
//!   ones). The cursor of the tree moves to state `k`.
//! * **Backtracking targets** are `p(Z_s^*) =` the state distribution recorded at that step (the
//!   notes' `N(past position, s0² I)`), with the KL baseline of the current state against it.
//! * **Goal baseline**: one per decision, shared by SR, SRP and SRE (the notes: "computed once per
//!   decision").
//! * **State tree**: the current state is appended at the start of every decision except while
//!   backtracking (starting in A3 with a path left): the robot then retraces known states.
//!   A3's new branch grows from the last backtracking state reached (splitting its branch when it
//!   is in the middle) and the current state becomes its first node; when the robot is still at
//!   the end of the current branch, that branch simply continues. Opening a branch clears the
//!   path; the next A3 builds a new one.
//! * **Paths**: the first path of a run leads back to the start; later ones lead to a leaf chosen
//!   uniformly among the leaves outside the cursor's branch (in node order, so reproducible from
//!   the seed); without such a leaf, back to the start. A3 entered with no path (after a new
//!   branch fell back to CA) builds one first.
//! * **Goal lost**: when the next algorithm is A1 but no goal is given, A2 runs.
//! * **AKS → affective**: a controller never switches kinds; `Algorithm::Aks` is only the AKS
//!   controller's.
//! * **Action**: the first step of the chosen plan; a zero action if the plan is empty.
#![deny(missing_docs)]

pub mod agent;
mod config;
mod controller;
mod evaluator;
mod proposal;
pub mod record;
pub mod response;
#[cfg(any(test, feature = "test-utils"))]
pub mod test_utils;
pub mod tree;

pub use config::{
    BacktrackingTarget, ConfigError, Metric, PathConsumption, ResponseConfig, SightedBacktracking,
};
pub use controller::{
    AffectiveController, AksController, Controller, ControllerSpec, ControllerView, Decision,
    DecisionError, DecisionInput,
};
pub use evaluator::{EvaluationRequest, MechanismEvaluator, ModelQueries, SviEvaluator};
pub use proposal::{
    Algorithm, MechanismProposal, PaperProposal, ProposalContext, ProposedMechanism, Role,
};

/// What a downstream application needs, in one `use`: the idiom's prelude (traits, nalgebra,
/// rand), the inference configuration and the controllers with the agent loop.
pub mod prelude {
    pub use crate::agent::{
        AgentConfig, AgentError, AgentOutcome, AgentStep, Environment, StepResult, run_agent,
    };
    pub use crate::{
        AffectiveController, Algorithm, Controller, ControllerSpec, ControllerView, Decision,
        DecisionError, DecisionInput, EvaluationRequest, MechanismEvaluator, MechanismProposal,
        ModelQueries, PaperProposal, ProposalContext, ProposedMechanism, ResponseConfig, Role,
        SviEvaluator,
    };
    pub use appraise_idiom::prelude::*;
    pub use appraise_svi::{Evaluation, SviConfig};
}

#[cfg(test)]
mod tests;
