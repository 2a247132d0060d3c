//! State distributions of the planning model, and the state space they live in.

use appraise_logic::Scalar;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// How states (or goal coordinates) of dimension `D` are compared: per-coordinate weights (one
/// over the coordinate's unit) and wrap periods.
///
/// The difference of two states is `Δ_i = wrap_i(a_i − b_i)`, wrapped into `[−P_i/2, P_i/2)` for
/// a coordinate of period `P_i > 0` (an angle: `P_i = 2π`, so θ = π and −π coincide); their
/// standardised difference is `u_i = w_i Δ_i` and their distance `|u|`. A weight of 0 ignores the
/// coordinate: a goal that constrains the position of a unicycle but not its heading.
///
/// The [`euclidean`](Self::euclidean) space (weights 1, no wrapping) is the default and the
/// paper's: every computation on it takes exactly the arithmetic it took before state spaces
/// existed, so the paper's numbers do not move.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateSpace<const D: usize> {
    /// `w_i = 1 / unit_i` (0: the coordinate is ignored).
    pub weights: SVector<f64, D>,
    /// `P_i`, the wrap period of coordinate `i` (0: not wrapped).
    pub periods: SVector<f64, D>,
}

impl<const D: usize> Default for StateSpace<D> {
    fn default() -> Self {
        Self::euclidean()
    }
}

impl<const D: usize> StateSpace<D> {
    /// The Euclidean space: weights 1, nothing wrapped (the paper's).
    pub fn euclidean() -> Self {
        Self {
            weights: SVector::from_element(1.0),
            periods: SVector::zeros(),
        }
    }

    /// Whether this is the [`euclidean`](Self::euclidean) space.
    pub fn is_euclidean(&self) -> bool {
        self.weights.iter().all(|&w| w == 1.0) && self.periods.iter().all(|&p| p == 0.0)
    }

    /// Coordinate `i` measured in units of `unit` (its weight becomes `1 / unit`).
    pub fn with_unit(mut self, i: usize, unit: f64) -> Self {
        self.weights[i] = 1.0 / unit;
        self
    }

    /// Coordinate `i` ignored (weight 0).
    pub fn ignoring(mut self, i: usize) -> Self {
        self.weights[i] = 0.0;
        self
    }

    /// Coordinate `i` an angle: wrapped with period `2π`.
    pub fn with_angle(mut self, i: usize) -> Self {
        self.periods[i] = std::f64::consts::TAU;
        self
    }

    /// The number of coordinates that count (weight > 0).
    pub fn dimension(&self) -> usize {
        self.weights.iter().filter(|&&w| w > 0.0).count()
    }

    /// `x` wrapped as coordinate `i` into `[−P_i/2, P_i/2)` (unchanged when not wrapped);
    /// the gradient passes through unchanged.
    #[inline]
    pub fn wrap_coordinate<S: Scalar>(&self, i: usize, x: S) -> S {
        let p = self.periods[i];
        if p > 0.0 {
            let k = (x.value() / p + 0.5).floor();
            if k != 0.0 { x - S::from(k * p) } else { x }
        } else {
            x
        }
    }

    /// A state with every wrapped coordinate brought into its principal interval.
    pub fn wrap<S: Scalar>(&self, z: &SVector<S, D>) -> SVector<S, D> {
        SVector::from_fn(|i, _| self.wrap_coordinate(i, z[i]))
    }

    /// `Δ = wrap(a − b)`, coordinate by coordinate (unweighted).
    #[inline]
    pub fn difference<S: Scalar>(&self, a: &SVector<S, D>, b: &SVector<S, D>) -> SVector<S, D> {
        SVector::from_fn(|i, _| self.wrap_coordinate(i, a[i] - b[i]))
    }

    /// `|u|²` with `u_i = w_i wrap_i(z_i − μ_i)`, differentiable in `z`.
    #[inline]
    pub fn squared_distance_to<S: Scalar>(&self, z: &SVector<S, D>, mu: &SVector<f64, D>) -> S {
        let mut sq = S::zero();
        for i in 0..D {
            let w = self.weights[i];
            if w > 0.0 {
                let u = self.wrap_coordinate(i, z[i] - S::from(mu[i])) * S::from(w);
                sq += u * u;
            }
        }
        sq
    }

    /// The distance `|u|` of two states; on the Euclidean space exactly `(a − b).norm()`.
    pub fn distance(&self, a: &SVector<f64, D>, b: &SVector<f64, D>) -> f64 {
        if self.is_euclidean() {
            (a - b).norm()
        } else {
            self.squared_distance_to(a, b).sqrt()
        }
    }

    /// The state a fraction `f` of the way from `from` to `to` (along the wrapped difference);
    /// on the Euclidean space exactly `from + (to − from) · f`.
    pub fn step_towards(
        &self,
        from: &SVector<f64, D>,
        to: &SVector<f64, D>,
        f: f64,
    ) -> SVector<f64, D> {
        if self.is_euclidean() {
            from + (to - from) * f
        } else {
            self.wrap(&(from + self.difference(to, from) * f))
        }
    }
}

/// Isotropic Gaussian `N(μ, σ² I)` over a `D`-dimensional state, isotropic in the standardised
/// coordinates of its [`StateSpace`]: coordinate `i` has standard deviation `σ / w_i` and is
/// wrapped with its period (a wrapped normal approximated by its central term). Coordinates of
/// weight 0 are left free (the density is over the others).
///
/// The paper's current state `p(z_s^t)`, remembered past states and goal states `p(Z_s^*)` are all
/// of this form, on the Euclidean space.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IsoGaussian<const D: usize> {
    /// Mean `μ`.
    pub mean: SVector<f64, D>,
    /// Standard deviation `σ` of every coordinate (in the space's units).
    pub sd: f64,
    /// The state space (default Euclidean, then not serialised).
    #[serde(default, skip_serializing_if = "StateSpace::is_euclidean")]
    pub space: StateSpace<D>,
    /// Beyond the paper: a standard deviation per coordinate, in the coordinate's own units
    /// (radians for a heading), instead of `σ / w_i` (default `None`, then not serialised). The
    /// density and samples then no longer depend on the space's weights (only on which
    /// coordinates count, weight > 0, and on the wrap periods): a coordinate's unit is left to
    /// distances alone. See [`with_coordinate_sd`](Self::with_coordinate_sd).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coordinate_sd: Option<SVector<f64, D>>,
}

impl<const D: usize> IsoGaussian<D> {
    /// `N(mean, sd² I)` on the Euclidean space.
    pub fn new(mean: SVector<f64, D>, sd: f64) -> Self {
        Self {
            mean,
            sd,
            space: StateSpace::euclidean(),
            coordinate_sd: None,
        }
    }

    /// The same distribution on `space`.
    pub fn in_space(mut self, space: StateSpace<D>) -> Self {
        self.space = space;
        self
    }

    /// The distribution with standard deviation `sds[i]` of coordinate `i` in its own units
    /// ([`coordinate_sd`](Self::coordinate_sd)): `N(μ, diag(sds²))` over the coordinates of
    /// weight > 0, wrapped as the space says. `sd` stays what distances in standardised units
    /// are compared with.
    pub fn with_coordinate_sd(mut self, sds: SVector<f64, D>) -> Self {
        self.coordinate_sd = Some(sds);
        self
    }

    /// `Σ_i (wrap_i(z_i − μ_i) / s_i)²` over the coordinates of weight > 0, and
    /// `Σ_i log(s_i √(2π))`, for per-coordinate standard deviations `s`.
    #[inline]
    fn per_coordinate<S: Scalar>(&self, s: &SVector<f64, D>, z: &SVector<S, D>) -> (S, f64) {
        let mut sq = S::zero();
        let mut log_norm = 0.0;
        for i in 0..D {
            if self.space.weights[i] > 0.0 {
                let u = self.space.wrap_coordinate(i, z[i] - S::from(self.mean[i]))
                    * S::from(1.0 / s[i]);
                sq += u * u;
                log_norm += (s[i] * (2.0 * std::f64::consts::PI).sqrt()).ln();
            }
        }
        (sq, log_norm)
    }

    /// `log N(z; μ, σ² I)`, differentiable in `z`. Off the Euclidean space:
    /// `−k/2 · log(2πσ²) + Σ_i log w_i − |u|²/(2σ²)` over the `k` coordinates of weight `w_i > 0`.
    #[inline]
    pub fn log_prob<S: Scalar>(&self, z: &SVector<S, D>) -> S {
        if let Some(s) = &self.coordinate_sd {
            let (sq, log_norm) = self.per_coordinate(s, z);
            return S::from(-log_norm) - sq * S::from(0.5);
        }
        if !self.space.is_euclidean() {
            let k = self.space.dimension() as f64;
            let log_w: f64 = self
                .space
                .weights
                .iter()
                .filter(|&&w| w > 0.0)
                .map(|w| w.ln())
                .sum();
            let sq = self.space.squared_distance_to(z, &self.mean);
            return S::from(
                -0.5 * k * (2.0 * std::f64::consts::PI * self.sd * self.sd).ln() + log_w,
            ) - sq * S::from(0.5 / (self.sd * self.sd));
        }
        let inv = 1.0 / (self.sd * self.sd);
        let mut sq = S::zero();
        for i in 0..D {
            let d = z[i] - S::from(self.mean[i]);
            sq += d * d;
        }
        S::from(-0.5 * D as f64 * (2.0 * std::f64::consts::PI * self.sd * self.sd).ln())
            - sq * S::from(0.5 * inv)
    }

    /// `|u|² / σ²`: the squared standardised distance of `z` from the mean (with per-coordinate
    /// standard deviations `s_i`: `Σ_i (wrap_i(z_i − μ_i) / s_i)²`).
    #[inline]
    pub fn squared_standard_distance<S: Scalar>(&self, z: &SVector<S, D>) -> S {
        if let Some(s) = &self.coordinate_sd {
            return self.per_coordinate(s, z).0;
        }
        self.space.squared_distance_to(z, &self.mean) * S::from(1.0 / (self.sd * self.sd))
    }

    /// `μ + σ ε` for a standard-normal `ε` (off the Euclidean space `μ_i + σ ε_i / w_i`, wrapped;
    /// coordinates of weight 0 stay at the mean).
    #[inline]
    pub fn reparameterise(&self, eps: &SVector<f64, D>) -> SVector<f64, D> {
        if let Some(s) = &self.coordinate_sd {
            let w = self.space.weights;
            let z = SVector::from_fn(|i, _| {
                if w[i] > 0.0 {
                    self.mean[i] + s[i] * eps[i]
                } else {
                    self.mean[i]
                }
            });
            return self.space.wrap(&z);
        }
        if self.space.is_euclidean() {
            return self.mean + eps * self.sd;
        }
        let w = self.space.weights;
        let z = SVector::from_fn(|i, _| {
            if w[i] > 0.0 {
                self.mean[i] + self.sd * eps[i] / w[i]
            } else {
                self.mean[i]
            }
        });
        self.space.wrap(&z)
    }
}
