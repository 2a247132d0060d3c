//! # appraise-svi
//!
//! Stochastic variational inference over the future motor actions of an appraise decision
//! model (paper Eq. 3): `q_φ(Z_Mb) ≈ p(Z_Mb | x_A = 1)`, for one deliberate attention mechanism at
//! a time, then the posterior's expected appraisals ("deliberate attention evaluation").
//!
//! Layering: generic over the traits of [`appraise_idiom`]; knows nothing of grids, files or
//! terminals. A run is the consuming builder [`Svi`], observed by [`SviObserver`]s, giving an
//! [`Evaluation`].
//!
//! | paper | item |
//! |---|---|
//! | Eq. 3: `q_φ(Z_Mb) ≈ p(Z_Mb \| x_A = 1)` | [`Svi`] (module `engine`: initial guide, optimisation, posterior) |
//! | the guide `q_φ`: per step `τ` and motor dimension a unit distribution on `(0, 1)`, in a mixture of `K` components | [`GuideFamily`] (module `guide`); its parameters `φ` and their layout: `GuideParams` (module `params`) |
//! | the paper's `Beta(500, 500)` with implicit reparameterisation gradients (Pyro) | [`BetaFamily`] (module `guide::beta`) |
//! | (beyond the paper) the closed-form logit-normal guide | [`LogitNormalFamily`] |
//! | (beyond the paper, approximate) Beta derivatives without quadrature | [`BetaFamily::reparam_derivatives_asymptotic`] (module `guide::beta_asymptotic`) |
//! | the loss `−ELBO = Σ_k w_k (L_k + log w_k)`, `L_k = −Σ_τ log P(x_A^τ = 1) − Σ_τ log p(z_a^τ) + Σ_τ log q(z_a^τ)` and its gradient | `NegativeElbo::estimate` (module `elbo`); the model part for gradient checks: [`attention_loss_gradient`] |
//! | Pyro's `ClippedAdam`, learning-rate decay `gamma^(1/epochs)` per step | `ClippedAdam` (module `adam`), configured by [`SviConfig`] |
//! | posterior samples appraised at `τ = T`, their expected appraisals and the action plan | `Posterior` (module `posterior`), [`Evaluation`] |
//! | (beyond the paper) warm start from the previous decision's guide | [`WarmStart`], [`Svi::warm_start_from`] |
//!
//! * The mixture index is enumerated exactly; the state terms of the ELBO cancel because the
//!   guide samples `z_s` from the model's own transition.
//! * Gradients: exact, forward mode: the rollout is evaluated with dual numbers in the motor
//!   actions (at most [`MAX_GRADIENT_WIDTH`] of them), and chained with `∂z_a/∂φ` of the guide.
//!
//! ```
//! use appraise_idiom::{
//!     toy::SegmentWorld, AppraisalParams, DecisionModel, GaussianPointModel, IsoGaussian,
//!     StandardMechanism, stream_rng, target_for,
//! };
//! use appraise_svi::{LossTrace, Svi};
//! use nalgebra::Vector2;
//!
//! // A point robot in open space with a goal 3 m to the right.
//! let robot = GaussianPointModel::from_three_sigma(Vector2::zeros(), 0.2, 0.2, Vector2::new(2.0, 2.0));
//! let world = SegmentWorld::paper_like(vec![]);
//! let params = AppraisalParams::paper_goal_seeking();
//! let decision = DecisionModel { planning: &robot, perception: &world, params: &params, past_states: &[] };
//! let mut rng = stream_rng(1, 0);
//! let goal = target_for(&robot, IsoGaussian::new(Vector2::new(3.0, 0.0), 0.5 / 3.0), &mut rng);
//! let sr = StandardMechanism::state_reach(goal);
//!
//! let mut trace = LossTrace::default();
//! let eval = Svi::new(&decision, &sr).epochs(30).lr(0.05).observe(&mut trace).run(&mut rng).unwrap();
//! assert_eq!(trace.losses.len(), 30);
//! // The first planned step heads for the goal, close to the maximum step of 1 m.
//! // (30 clipped-Adam steps at lr 0.05 decaying to 0.01 can move the Beta mean to at most
//! // tanh(0.766) = 0.645 m from the initial no-motion guide.)
//! assert!(eval.action_plan[0].x > 0.55, "{:?}", eval.action_plan[0]);
//! assert!(eval.expected.desirability > 0.0);
//! ```
#![deny(missing_docs)]

mod adam;
mod config;
mod elbo;
mod engine;
mod guide;
mod params;
mod posterior;

pub use config::{PlanMode, SviConfig, SviError, WarmStart};
pub use elbo::attention_loss_gradient;
pub use engine::{LossTrace, MAX_GRADIENT_WIDTH, Svi, SviObserver};
pub use guide::{
    ASYMPTOTIC_MIN_SHAPE, BetaFamily, GuideFamily, LogitNormalFamily, MIN_ASYMPTOTIC_SHAPE,
    UnitFamily, UnitLogProb, UnitSample,
};
pub use posterior::Evaluation;

#[cfg(test)]
mod tests;
