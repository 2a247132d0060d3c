//! # appraise-idiom
//!
//! The probabilistic-programming idiom of the paper as Rust traits: the Rust analogue of the
//! paper's abstract Python classes, and the generic appraisal algorithms written once over them.
//!
//! Layering: this crate sits on [`appraise_logic`] (AND/OR and the [`Scalar`] trait) and below
//! the SVI engine (`appraise-svi`) and the affective-response controller (`appraise-affect`). It
//! knows nothing of grids, lidars, files or terminals.
//!
//! An application implements two traits:
//!
//! * [`PlanningModel`]: `p(z_s^t)`, the motor prior `p(z_a)`, the transition
//!   `p(z_s^τ | z_s^{τ−1}, z_a^{τ−1})` and the action transform (Eq. 1). [`GaussianPointModel`] is
//!   the paper's, ready to use.
//! * [`PerceptionModel`]: sub-sampling contexts (beams), sampling the relevant long-term memory,
//!   reading likelihoods and samples, and the constraint indicator `I_c`.
//!
//! This crate provides on top of them:
//!
//! | paper | item |
//! |---|---|
//! | progress `z_p` | [`progress`] |
//! | information gain `z_i` | [`information_gain`] |
//! | constraints `z_c` | [`constraint`] |
//! | accumulated constraints `z_Ac` (Eq. 4) | [`accumulated_constraints`] |
//! | KL point estimate `D_{Z_s^*}` | [`kl_point_estimate`] |
//! | desirability `z_d` (Eq. 5) | [`desirability`], [`Target`] |
//! | gating (Eq. 5-7) | [`gate_open`], [`Phi::Gated`] |
//! | `Φ(τ)`, Table 2, Eq. 2 | [`Phi`], [`AttentionMechanism`], [`StandardMechanism`], [`MechanismKind`] |
//! | `Σ_τ log P(x_A^τ = 1)` of a rollout | [`DecisionModel::log_attention`] |
//! | (beyond the paper) state spaces: per-coordinate units, angle wrapping | [`StateSpace`], [`IsoGaussian::space`] |
//! | (beyond the paper) desirability of a distance to the goal (the way, not the line) | [`PlanningModel::goal_distance`], [`Target::on_goal_distance`], [`distance_desirability`] |
//! | (beyond the paper) goals on goal coordinates `y = g(z_s)` | [`PlanningModel::goal_coordinates`], [`Target::on_goal_coordinates`], [`goal_desirability`] |
//! | (beyond the paper) user appraisals in `Φ` | [`Phi::User`], [`PlanningModel::user_appraisal`] |
//! | (beyond the paper) a perception model read at a projection `π(z_s)` of the state | [`Projected`], [`Projection`], [`Leading`] |
//! | (beyond the paper) constraint-only perception `P(z_c) = I_c(sdf(g(z)) − d_min)` | [`sdf::SdfConstraint`], [`sdf::SignedDistance`] |
//!
//! ```
//! use appraise_idiom::{
//!     toy::{Segment, SegmentWorld}, AppraisalParams, DecisionModel, GaussianPointModel,
//!     StandardMechanism, stream_rng, target_for, IsoGaussian,
//! };
//! use nalgebra::Vector2;
//!
//! // The paper's point robot at the origin, a wall 1 m to its right.
//! let robot = GaussianPointModel::from_three_sigma(Vector2::zeros(), 0.2, 0.2, Vector2::new(2.0, 2.0));
//! let world = SegmentWorld::paper_like(vec![Segment { a: [1.0, -2.0], b: [1.0, 2.0], p: 1.0 }]);
//! let params = AppraisalParams::paper_goal_seeking();
//! let decision = DecisionModel { planning: &robot, perception: &world, params: &params, past_states: &[] };
//!
//! // StateReach towards a goal 2 m up.
//! let mut rng = stream_rng(7, 0);
//! let goal = target_for(&robot, IsoGaussian::new(Vector2::new(0.0, 2.0), 0.5 / 3.0), &mut rng);
//! let sr = StandardMechanism::state_reach(goal);
//!
//! // Two steps of 1 m upwards (z_a = 1 is +1 m), no noise: desirable and safe.
//! let up = [Vector2::new(0.5, 1.0), Vector2::new(0.5, 1.0)];
//! let eps = [Vector2::zeros(), Vector2::zeros()];
//! let traj = decision.appraise(&sr, &Vector2::zeros(), &up, &eps, &mut rng);
//! assert!(traj.appraisals.accumulated_constraints > 0.99);
//! assert!(traj.appraisals.desirability > 0.7);
//! // Stopping halfway is less desirable.
//! let half = [Vector2::new(0.5, 0.75), Vector2::new(0.5, 0.75)];
//! let halfway = decision.appraise(&sr, &Vector2::zeros(), &half, &eps, &mut rng);
//! assert!(halfway.appraisals.desirability < traj.appraisals.desirability);
//! // Two steps of 1 m to the right end inside the wall: the constraint appraisal says no.
//! let right = [Vector2::new(1.0, 0.5), Vector2::new(1.0, 0.5)];
//! let traj = decision.appraise(&sr, &Vector2::zeros(), &right, &eps, &mut rng);
//! assert!(traj.appraisals.accumulated_constraints < 0.01);
//! assert_eq!(traj.appraisals.desirability, 0.0); // gated (Eq. 5)
//! ```
#![deny(missing_docs)]

mod appraisal;
mod decision;
mod mechanism;
mod model;
pub mod models;
mod params;
mod projected;
mod rng;
pub mod sdf;
pub mod sensors;
mod state;
pub mod toy;

pub use appraisal::{
    AppraisalScratch, Appraisals, MIN_LOG_PROB, Target, accumulated_constraints, constraint,
    desirability, distance_desirability, distance_point_estimate, gate_open, goal_desirability,
    goal_kl_point_estimate, information_gain, kl_point_estimate, progress, safe_ln,
    standard_normal, target_for,
};
pub use appraise_logic::{Grad, GradExt, Scalar};
pub use decision::{AppraisedTrajectory, DecisionModel, RolloutScratch, UnknownAppraisal};
pub use mechanism::{AttentionMechanism, CustomMechanism, MechanismKind, Phi, StandardMechanism};
pub use model::{PerceptionModel, PlanningModel};
pub use models::GaussianPointModel;
pub use params::{
    AppraisalParams, ConstraintMode, FLOAT32_EPSILON, ParamError, default_gate_tolerance,
};
pub use projected::{Leading, Projected, Projection};
pub use rng::{DecisionRng, derive_seed, mix64, name_stream, sample_distinct_indices, stream_rng};
pub use state::{IsoGaussian, StateSpace};

/// The linear-algebra crate of every signature here (re-exported so a downstream crate need not
/// match its version by hand).
pub use nalgebra;
/// The random-number crate of every signature here (re-exported for the same reason).
pub use rand;

/// What a downstream crate implementing the idiom traits needs, in one `use`:
/// `use appraise_idiom::prelude::*;` (the affective controller's crate has a larger prelude).
pub mod prelude {
    pub use crate::sensors::{LogisticIndicator, RangeLikelihood};
    pub use crate::{
        AppraisalParams, Appraisals, AttentionMechanism, CustomMechanism, DecisionModel,
        DecisionRng, Grad, GradExt, IsoGaussian, Leading, MechanismKind, PerceptionModel, Phi,
        PlanningModel, Projected, Projection, Scalar, StandardMechanism, StateSpace, Target,
        derive_seed, name_stream, stream_rng,
    };
    pub use nalgebra::{self, SVector, Vector1, Vector2, Vector3};
    pub use rand::{self, Rng, RngExt, SeedableRng};
}

#[cfg(test)]
mod tests;
