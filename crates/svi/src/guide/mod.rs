//! Guide families: reparameterised distributions on `(0, 1)` for one motor-action dimension.
//!
//! The paper's [`BetaFamily`] (implicit reparameterisation by quadrature, [`beta`], and the
//! beyond-the-paper asymptotic derivatives, [`beta_asymptotic`]) and the closed-form
//! [`LogitNormalFamily`], chosen by [`GuideFamily`].

mod beta;
mod beta_asymptotic;
mod logit_normal;

pub use beta::{ASYMPTOTIC_MIN_SHAPE, BetaFamily, MIN_ASYMPTOTIC_SHAPE};
#[cfg(test)]
pub(crate) use beta_asymptotic::{digamma_from_ln, ln_beta_stirling};
pub use logit_normal::LogitNormalFamily;

use appraise_idiom::DecisionRng;
use serde::{Deserialize, Serialize};

/// A reparameterised sample `z ~ q(z; θ)` with its derivatives `∂z/∂θ`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UnitSample {
    /// The sample in `(0, 1)`.
    pub z: f64,
    /// `∂z/∂θ_0`, `∂z/∂θ_1` (pathwise or implicit reparameterisation gradient).
    pub dz: [f64; 2],
}

/// `log q(z; θ)` with its partial derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UnitLogProb {
    /// `log q(z; θ)`.
    pub value: f64,
    /// `∂ log q / ∂θ` at fixed `z`.
    pub d_theta: [f64; 2],
    /// `∂ log q / ∂z` at fixed `θ`.
    pub d_z: f64,
}

/// A two-parameter family on `(0, 1)`, parameterised in unconstrained space `θ ∈ R²`.
pub trait UnitFamily: Send + Sync + std::fmt::Debug {
    /// The unconstrained parameters of the initial guide.
    fn init(&self) -> [f64; 2];
    /// A reparameterised sample.
    fn sample(&self, theta: [f64; 2], rng: &mut DecisionRng) -> UnitSample;
    /// `log q(z; θ)` and its derivatives.
    fn log_prob(&self, theta: [f64; 2], z: f64) -> UnitLogProb;
    /// A sample without its derivatives (posterior sampling): the `z` and random draws of
    /// [`sample`](Self::sample).
    fn sample_z(&self, theta: [f64; 2], rng: &mut DecisionRng) -> f64 {
        self.sample(theta, rng).z
    }
    /// A reparameterised sample and `log q` at it, in one call so a family can share the work
    /// between the two (the SVI loop needs both). Same values and random draws as
    /// [`sample`](Self::sample) followed by [`log_prob`](Self::log_prob).
    fn sample_with_log_prob(
        &self,
        theta: [f64; 2],
        rng: &mut DecisionRng,
    ) -> (UnitSample, UnitLogProb) {
        let s = self.sample(theta, rng);
        (s, self.log_prob(theta, s.z))
    }
}

/// Which guide family to use per motor-action dimension.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "family", rename_all = "snake_case", deny_unknown_fields)]
pub enum GuideFamily {
    /// `Beta(α, β)` with `θ = (log α, log β)`, initialised at `α = β = init_concentration` (500 in
    /// the paper): implicit reparameterisation gradients as in Pyro.
    Beta {
        /// Initial `α = β`.
        init_concentration: f64,
        /// Gauss-Legendre nodes of the reparameterisation quadrature ([`BetaFamily`]): 32 (the
        /// default, the derivatives to about 1e-12) or 16 (beyond the paper: half the
        /// quadrature's cost, over ±9 instead of ±14 standard deviations of the mass; the
        /// derivatives to about 1e-6, tested). Any change of the numbers changes the runs.
        #[serde(default = "default_quadrature_nodes")]
        quadrature_nodes: usize,
        /// Beyond the paper: when both shapes are at least `asymptotic_min_shape`, the
        /// reparameterisation derivatives from the uniform asymptotic expansion of the incomplete
        /// beta function ([`BetaFamily::reparam_derivatives_asymptotic`]: two `ln_1p` and three
        /// square roots instead of the quadrature's 16 or 32 nodes of `ln`, `ln` and `exp`;
        /// within `0.05 / min(α, β)²` of the exact derivatives, tested). Default `false`;
        /// smaller shapes keep the quadrature. Any change of the numbers changes the runs.
        #[serde(default)]
        asymptotic_derivatives: bool,
        /// The smallest shape (both `α` and `β`) at which `asymptotic_derivatives` applies:
        /// [`ASYMPTOTIC_MIN_SHAPE`] (50) by default, at least [`MIN_ASYMPTOTIC_SHAPE`] (3). The
        /// relative error is below `0.08 / min(α, β)²` from 3 on (6e-3 at 3, 5e-4 at 10,
        /// against mpmath) and below `0.05 / min(α, β)²` from 50 on (2e-5 at 50; tested).
        #[serde(default = "default_asymptotic_min_shape")]
        asymptotic_min_shape: f64,
    },
    /// Logit-normal: `z = σ(μ + s ε)`, `θ = (μ, log s)`; closed-form pathwise gradients.
    /// Initialised at `μ = 0` and the `s` that matches the spread of `Beta(c, c)`.
    LogitNormal {
        /// The Beta concentration whose spread the initial guide matches.
        init_concentration: f64,
    },
}

impl GuideFamily {
    /// The paper's guide, `Beta(500, 500)`.
    pub fn paper() -> Self {
        GuideFamily::Beta {
            init_concentration: 500.0,
            quadrature_nodes: DEFAULT_QUADRATURE_NODES,
            asymptotic_derivatives: false,
            asymptotic_min_shape: ASYMPTOTIC_MIN_SHAPE,
        }
    }

    /// The family as a trait object.
    pub fn family(&self) -> Box<dyn UnitFamily> {
        match *self {
            GuideFamily::Beta {
                init_concentration,
                quadrature_nodes,
                asymptotic_derivatives,
                asymptotic_min_shape,
            } => Box::new(BetaFamily {
                init_concentration,
                quadrature_nodes,
                asymptotic_derivatives,
                asymptotic_min_shape,
            }),
            GuideFamily::LogitNormal { init_concentration } => {
                Box::new(LogitNormalFamily { init_concentration })
            }
        }
    }

    /// A unit guide with the mean of `theta` (kept within `[0.001, 0.999]` for the Beta) and the
    /// initial concentration: a warm start that keeps only the direction
    /// ([`WarmStart::reset_concentration`](crate::WarmStart::reset_concentration)).
    pub fn recentred(&self, theta: [f64; 2]) -> [f64; 2] {
        match *self {
            GuideFamily::Beta {
                init_concentration, ..
            } => {
                // mean = α / (α + β) = σ(log α − log β)
                let m = (1.0 / (1.0 + (theta[1] - theta[0]).exp())).clamp(1e-3, 1.0 - 1e-3);
                let total = 2.0 * init_concentration;
                [(total * m).ln(), (total * (1.0 - m)).ln()]
            }
            GuideFamily::LogitNormal { init_concentration } => {
                let init = LogitNormalFamily { init_concentration }.init();
                [theta[0], init[1]]
            }
        }
    }

    pub(crate) fn init_concentration(&self) -> f64 {
        match *self {
            GuideFamily::Beta {
                init_concentration, ..
            }
            | GuideFamily::LogitNormal { init_concentration } => init_concentration,
        }
    }
}

/// The paper's (and the default) quadrature: 32 Gauss-Legendre nodes.
pub(crate) const DEFAULT_QUADRATURE_NODES: usize = 32;

fn default_quadrature_nodes() -> usize {
    DEFAULT_QUADRATURE_NODES
}

fn default_asymptotic_min_shape() -> f64 {
    ASYMPTOTIC_MIN_SHAPE
}
