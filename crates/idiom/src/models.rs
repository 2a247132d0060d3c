//! Ready-made planning models.

use crate::model::PlanningModel;
use crate::state::IsoGaussian;
use appraise_logic::Scalar;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// A point that moves by its (transformed) motor action with Gaussian motion noise: the planning
/// model of the paper's robot (docs/reference-notes.md "Planning model"), in any dimension `D`.
///
/// * `p(z_s^t) = N(position, s_0² I)` with `s_0 = initial_3_sigma / 3`,
/// * `p(z_a) = Uniform([0,1]^D)`,
/// * `a = a_support ⊙ z_a − a_support / 2`,
/// * `p(z_s^τ | z_s^{τ−1}, z_a^{τ−1}) = N(z_s^{τ−1} + a, s_m² I)` with `s_m = movement_3_sigma / 3`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GaussianPointModel<const D: usize> {
    /// The current position (mean of `p(z_s^t)`).
    pub position: SVector<f64, D>,
    /// `s_0`.
    pub initial_sd: f64,
    /// `s_m`.
    pub movement_sd: f64,
    /// `a_support` per dimension.
    pub a_support: SVector<f64, D>,
}

impl<const D: usize> GaussianPointModel<D> {
    /// The model from the paper's "3 sigma" parameters.
    pub fn from_three_sigma(
        position: SVector<f64, D>,
        initial_3_sigma: f64,
        movement_3_sigma: f64,
        a_support: SVector<f64, D>,
    ) -> Self {
        Self {
            position,
            initial_sd: initial_3_sigma / 3.0,
            movement_sd: movement_3_sigma / 3.0,
            a_support,
        }
    }
}

impl<const D: usize> PlanningModel<D, D> for GaussianPointModel<D> {
    fn current_state(&self) -> IsoGaussian<D> {
        IsoGaussian::new(self.position, self.initial_sd)
    }

    #[inline]
    fn transform<S: Scalar>(&self, z_a: &SVector<S, D>) -> SVector<S, D> {
        SVector::from_fn(|i, _| {
            z_a[i] * S::from(self.a_support[i]) - S::from(0.5 * self.a_support[i])
        })
    }

    #[inline]
    fn transition<S: Scalar>(
        &self,
        previous: &SVector<S, D>,
        z_a: &SVector<S, D>,
        eps: &SVector<f64, D>,
    ) -> SVector<S, D> {
        let a = self.transform(z_a);
        SVector::from_fn(|i, _| previous[i] + a[i] + S::from(self.movement_sd * eps[i]))
    }

    #[inline]
    fn transition_log_prob<S: Scalar>(
        &self,
        z: &SVector<S, D>,
        previous: &SVector<S, D>,
        z_a: &SVector<S, D>,
    ) -> S {
        let a = self.transform(z_a);
        let inv = 1.0 / (self.movement_sd * self.movement_sd);
        let mut sq = S::zero();
        for i in 0..D {
            let d = z[i] - previous[i] - a[i];
            sq += d * d;
        }
        S::from(
            -0.5 * D as f64
                * (2.0 * std::f64::consts::PI * self.movement_sd * self.movement_sd).ln(),
        ) - sq * S::from(0.5 * inv)
    }
}
