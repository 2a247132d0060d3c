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

/// An exponent below whose negative `e^x` (under 4.3e-18) vanishes against 1: `1 + e^x` rounds to
/// exactly 1 (for any `x < −37.5`).
pub(crate) const NEGLIGIBLE_EXPONENT: f64 = 40.0;

/// The number of standard deviations beyond which [`normal_cdf`] is exactly 1 (and below whose
/// negative it is under 1.2e-19).
pub(crate) const SATURATED_SD: f64 = 9.0;

/// A bound on the magnitude of every standard normal draw of [`RangeLikelihood::sample`]:
/// `rand_distr`'s ziggurat returns either a value within its base strip (below `R = 3.654`) or a
/// tail value `R − ln(u) / R` with `u` from `Open01`, whose smallest value `2^-53` gives 13.71.
pub const HIT_NOISE_BOUND: f64 = 14.0;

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

/// The terms of `log p(r | d)` that depend on the distance `d` only
/// ([`RangeLikelihood::at_distance`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtDistance<S> {
    /// The distance `d` to the first obstacle.
    pub d: S,
    /// `ln(Φ((R − d)/σ) − Φ(−d/σ))`, floored at `ln 1e-300`.
    pub ln_norm: S,
    constants: LogConstants,
}

/// The logarithms of `log p(r | d)` that depend on the beam model's parameters only
/// ([`RangeLikelihood::log_constants`]): `−ln √(2π)`, `ln σ_hit`, `ln P_hit` and `ln(P_rand / R)`.
/// A perception model that computes many [`AtDistance`] takes them once
/// ([`RangeLikelihood::at_distance_with`]), with the same values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogConstants {
    ln_hit_constant: f64,
    ln_sigma: f64,
    ln_p_hit: f64,
    ln_rand: f64,
}

impl RangeLikelihood {
    /// `log p(r | d)`, differentiable in `d`.
    pub fn log_likelihood<S: Scalar>(&self, r: f64, d: S) -> S {
        self.log_likelihood_at(r, &self.at_distance(d))
    }

    /// What `log p(r | d)` shares between all readings `r` at one distance `d`: the truncation
    /// normaliser `ln(Φ((R − d)/σ) − Φ(−d/σ))` and the constant logarithms. Several readings
    /// against one memory sample (the `m` readings of the information gain, Eq. 3) compute it
    /// once; [`log_likelihood_at`](Self::log_likelihood_at) gives exactly the value and
    /// derivatives of [`log_likelihood`](Self::log_likelihood).
    pub fn at_distance<S: Scalar>(&self, d: S) -> AtDistance<S> {
        self.at_distance_with(d, &self.log_constants())
    }

    /// The logarithms of the parameters that [`at_distance`](Self::at_distance) takes.
    pub fn log_constants(&self) -> LogConstants {
        LogConstants {
            // The same operations as written out in log p(r | d), so the values are the same.
            ln_hit_constant: -0.5 * (2.0 * std::f64::consts::PI).ln(),
            ln_sigma: self.sigma_hit.ln(),
            ln_p_hit: self.p_hit.ln(),
            ln_rand: (self.p_rand / self.range).ln(),
        }
    }

    /// [`at_distance`](Self::at_distance) with the logarithms `constants` computed before by
    /// [`log_constants`](Self::log_constants) of this model (the same value).
    pub fn at_distance_with<S: Scalar>(&self, d: S, constants: &LogConstants) -> AtDistance<S> {
        let sigma = S::from(self.sigma_hit);
        let (upper, lower) = ((S::from(self.range) - d) / sigma, -d / sigma);
        // Beyond 9 standard deviations `Φ` is exactly 1 (and `1 − Φ(−9)`, 1.1e-19, rounds to 1):
        // the normaliser is 1 and its logarithm 0, which a scalar without derivatives takes
        // without the two `erfc` (the same value; test
        // `plain_beam_likelihoods_skip_saturated_terms_to_the_same_bits`).
        if !S::CARRIES_DERIVATIVES && upper.value() > SATURATED_SD && lower.value() < -SATURATED_SD
        {
            return AtDistance {
                d,
                ln_norm: S::zero(),
                constants: *constants,
            };
        }
        let norm = normal_cdf(upper) - normal_cdf(lower);
        let norm = if norm.value() > 1e-300 {
            norm
        } else {
            S::from(1e-300)
        };
        AtDistance {
            d,
            ln_norm: norm.ln(),
            constants: *constants,
        }
    }

    /// `log p(r | d)` from the terms of [`at_distance`](Self::at_distance)`(d)`.
    pub fn log_likelihood_at<S: Scalar>(&self, r: f64, at: &AtDistance<S>) -> S {
        let c = &at.constants;
        let sigma = S::from(self.sigma_hit);
        let z = (S::from(r) - at.d) / sigma;
        let log_hit =
            S::from(c.ln_hit_constant) - S::from(c.ln_sigma) - z * z * S::from(0.5) - at.ln_norm;
        if self.p_rand <= 0.0 {
            return S::from(c.ln_p_hit) + log_hit;
        }
        // log(P_hit e^{log_hit} + P_rand / R), stably: m + ln(e^{a − m} + e^{b − m}) with m the
        // larger of the two, whose own term e^0 is 1.
        let a = S::from(c.ln_p_hit) + log_hit;
        let b = S::from(c.ln_rand);
        // Below −NEGLIGIBLE_EXPONENT, `1 + e^x` rounds to 1 and its logarithm is 0: a scalar
        // without derivatives has its value without the `exp` and `ln` (the same bits).
        if a.value() > b.value() {
            if !S::CARRIES_DERIVATIVES && (b - a).value() < -NEGLIGIBLE_EXPONENT {
                return a;
            }
            a + (S::one() + (b - a).exp()).ln()
        } else {
            if !S::CARRIES_DERIVATIVES && (a - b).value() < -NEGLIGIBLE_EXPONENT {
                return b;
            }
            b + ((a - b).exp() + S::one()).ln()
        }
    }

    /// A reading sampled given the distance `d`: with probability `P_hit / (P_hit + P_rand)` a
    /// truncated-normal hit `d + σ ε` (reparameterised: `∂r/∂d = 1`), else uniform on `[0, R]`.
    pub fn sample<S: Scalar>(&self, d: S, rng: &mut DecisionRng) -> S {
        if let Some(r) = self.sample_random_branch(rng) {
            return S::from(r);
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

    /// The mixture's choice of [`sample`](Self::sample), with the same draws: `Some` uniform
    /// reading on `[0, R]` with probability `P_rand / (P_hit + P_rand)`, else `None` (the hit
    /// branch, whose reading `sample` then draws).
    #[inline]
    pub fn sample_random_branch(&self, rng: &mut DecisionRng) -> Option<f64> {
        let total = self.p_hit + self.p_rand;
        (self.p_rand > 0.0 && rng.random::<f64>() * total >= self.p_hit)
            .then(|| rng.random::<f64>() * self.range)
    }

    /// The lowest hit reading [`sample`](Self::sample) can give from distance `d`:
    /// `d − σ_hit · HIT_NOISE_BOUND` (at least 0, the truncation). The standard normal draws of
    /// `rand_distr` (a ziggurat) never reach `HIT_NOISE_BOUND` in magnitude.
    pub fn lowest_hit_reading(&self, d: f64) -> f64 {
        // `max` / `min` rather than `clamp`, which panics on a NaN or negative range.
        (d.max(0.0).min(self.range) - self.sigma_hit * HIT_NOISE_BOUND).max(0.0)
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
    /// The reading above which `I_c` is exactly 1 with derivative 0 (`σ` rounds to 1 from an
    /// argument of 37.5 on; the bound is `d_min + 38 / scale`, infinite for a scale that is not
    /// positive).
    pub fn certain_above(&self) -> f64 {
        if self.scale > 0.0 {
            self.d_min + 38.0 / self.scale
        } else {
            f64::INFINITY
        }
    }

    /// `I_c(r)`.
    #[inline]
    pub fn eval<S: Scalar>(&self, r: S) -> S {
        sigmoid((r - S::from(self.d_min)) * S::from(self.scale))
    }
}
