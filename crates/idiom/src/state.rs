//! State distributions of the planning model.

use appraise_logic::Scalar;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// Isotropic Gaussian `N(μ, σ² I)` over a `D`-dimensional state.
///
/// The paper's current state `p(z_s^t)`, remembered past states and goal states `p(Z_s^*)` are all
/// of this form.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IsoGaussian<const D: usize> {
    /// Mean `μ`.
    pub mean: SVector<f64, D>,
    /// Standard deviation `σ` of every coordinate.
    pub sd: f64,
}

impl<const D: usize> IsoGaussian<D> {
    /// `N(mean, sd² I)`.
    pub fn new(mean: SVector<f64, D>, sd: f64) -> Self {
        Self { mean, sd }
    }

    /// `log N(z; μ, σ² I)`, differentiable in `z`.
    #[inline]
    pub fn log_prob<S: Scalar>(&self, z: &SVector<S, D>) -> S {
        let inv = 1.0 / (self.sd * self.sd);
        let mut sq = S::zero();
        for i in 0..D {
            let d = z[i] - S::from(self.mean[i]);
            sq += d * d;
        }
        S::from(-0.5 * D as f64 * (2.0 * std::f64::consts::PI * self.sd * self.sd).ln())
            - sq * S::from(0.5 * inv)
    }

    /// `μ + σ ε` for a standard-normal `ε`.
    #[inline]
    pub fn reparameterise(&self, eps: &SVector<f64, D>) -> SVector<f64, D> {
        self.mean + eps * self.sd
    }
}
