//! Reusable perceptual likelihoods for applications.

use crate::rng::DecisionRng;
use appraise_logic::{Scalar, sigmoid};
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// `Φ(x)`, the standard normal CDF, differentiable.
#[inline]
pub fn normal_cdf<S: Scalar>(x: S) -> S {
    let v = x.value();
    let f = 0.5 * statrs::function::erf::erfc(-v / std::f64::consts::SQRT_2);
    let df = (-0.5 * v * v).exp() / (2.0 * std::f64::consts::PI).sqrt();
    x.chain(f, df)
}

/// The likelihood of a range reading `r ∈ [0, R]` given the true distance `d` to the first
/// obstacle along the beam: a mixture of a "hit", `N(d, σ_hit²)` truncated to `[0, R]`, with
/// weight `P_hit`, and a "random" reading, `Uniform(0, R)`, with weight `P_rand` (the classic
/// beam model with `P_max = P_short = 0`). With no obstacle within range the reading is modelled
/// as a hit at `d = R`, as in the reference implementation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RangeLikelihood {
    /// Maximum range `R`.
    pub range: f64,
    /// `σ_hit`.
    pub sigma_hit: f64,
    /// `P_hit`.
    pub p_hit: f64,
    /// `P_rand`.
    pub p_rand: f64,
}

impl RangeLikelihood {
    /// `log p(r | d)`, differentiable in `d`.
    pub fn log_likelihood<S: Scalar>(&self, r: f64, d: S) -> S {
        let sigma = S::from(self.sigma_hit);
        let z = (S::from(r) - d) / sigma;
        let norm = normal_cdf((S::from(self.range) - d) / sigma) - normal_cdf(-d / sigma);
        let norm = if norm.value() > 1e-300 {
            norm
        } else {
            S::from(1e-300)
        };
        let log_hit = S::from(-0.5 * (2.0 * std::f64::consts::PI).ln())
            - sigma.ln()
            - z * z * S::from(0.5)
            - norm.ln();
        let log_rand = (self.p_rand / self.range).ln();
        if self.p_rand <= 0.0 {
            return S::from(self.p_hit.ln()) + log_hit;
        }
        // log(P_hit e^{log_hit} + P_rand / R), stably.
        let a = S::from(self.p_hit.ln()) + log_hit;
        let b = S::from(log_rand);
        let m = if a.value() > b.value() { a } else { b };
        m + ((a - m).exp() + (b - m).exp()).ln()
    }

    /// A reading sampled given the distance `d`: with probability `P_hit / (P_hit + P_rand)` a
    /// truncated-normal hit `d + σ ε` (reparameterised: `∂r/∂d = 1`), else uniform on `[0, R]`.
    pub fn sample<S: Scalar>(&self, d: S, rng: &mut DecisionRng) -> S {
        let total = self.p_hit + self.p_rand;
        if self.p_rand > 0.0 && rng.random::<f64>() * total >= self.p_hit {
            return S::from(rng.random::<f64>() * self.range);
        }
        let dv = d.value().clamp(0.0, self.range);
        for _ in 0..64 {
            let e: f64 = StandardNormal.sample(rng);
            let r = dv + self.sigma_hit * e;
            if (0.0..=self.range).contains(&r) {
                return d + S::from(self.sigma_hit * e);
            }
        }
        d
    }

    /// A reading from the uninformed prior `Uniform(0, R)`.
    pub fn sample_prior(&self, rng: &mut DecisionRng) -> f64 {
        rng.random::<f64>() * self.range
    }
}

/// The logistic constraint indicator `I_c(r) = σ(scale · (r − d_min))`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogisticIndicator {
    /// `P_z_C_scale` (500 in goal seeking).
    pub scale: f64,
    /// `d_min` (robot radius + distance buffer).
    pub d_min: f64,
}

impl LogisticIndicator {
    /// `I_c(r)`.
    #[inline]
    pub fn eval<S: Scalar>(&self, r: S) -> S {
        sigmoid((r - S::from(self.d_min)) * S::from(self.scale))
    }
}
