//! Beyond the paper: the Beta guide's reparameterisation derivatives from Temme's uniform
//! asymptotic expansion of the incomplete beta function, and `ln B(α, β)` from Stirling's series
//! ([`GuideFamily::Beta`]'s `asymptotic_derivatives`).

use super::beta::BetaFamily;
#[cfg(doc)]
use super::{GuideFamily, MIN_ASYMPTOTIC_SHAPE};
use statrs::function::gamma::digamma;

/// The smallest shape [`ln_beta_stirling_from_ln`] is used for.
pub(super) const MIN_STIRLING_SHAPE: f64 = 8.0;

/// [`ln_beta_stirling_from_ln`] taking its own logarithms (the tests' entry point).
#[cfg(test)]
pub(crate) fn ln_beta_stirling(a: f64, b: f64) -> f64 {
    ln_beta_stirling_from_ln(a, b, [a.ln(), b.ln(), (a + b).ln()])
}

/// `ln B(α, β) = ln Γ(α) + ln Γ(β) − ln Γ(α + β)` from Stirling's series,
/// `ln Γ(x) = (x − ½) ln x − x + ½ ln 2π + 1/(12x) − 1/(360x³) + 1/(1260x⁵) − 1/(1680x⁷)
/// + 1/(1188x⁹) − 691/(360360x¹¹)` (the `−x` cancel): for shapes of at least
/// [`MIN_STIRLING_SHAPE`] the series' remainder is below `1/(156 x¹³)` (1e-14 at 8), and the
/// result agrees with statrs' `ln_beta` to rounding (tested).
///
/// It takes `[ln a, ln b, ln(a + b)]`, which [`digamma_from_ln`] shares.
pub(super) fn ln_beta_stirling_from_ln(a: f64, b: f64, [ln_a, ln_b, ln_n]: [f64; 3]) -> f64 {
    fn correction(x: f64) -> f64 {
        let r = 1.0 / x;
        let r2 = r * r;
        r * (1.0 / 12.0
            - r2 * (1.0 / 360.0
                - r2 * (1.0 / 1260.0
                    - r2 * (1.0 / 1680.0 - r2 * (1.0 / 1188.0 - r2 * (691.0 / 360_360.0))))))
    }
    let n = a + b;
    // ½ ln 2π
    const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;
    (a - 0.5) * ln_a + (b - 0.5) * ln_b - (n - 0.5) * ln_n
        + HALF_LN_2PI
        + correction(a)
        + correction(b)
        - correction(n)
}

/// The shape from which [`digamma_from_ln`] applies: statrs' `digamma` takes no recurrence step
/// from 12 on.
const DIGAMMA_ASYMPTOTIC_FROM: f64 = 12.0;

/// statrs' `digamma(x)` for `x ≥ DIGAMMA_ASYMPTOTIC_FROM` (its asymptotic series, the same
/// operations in the same order, so the same bits) with `ln x` given: the Stirling path of the
/// guide has it already. Elsewhere statrs' own.
pub(crate) fn digamma_from_ln(x: f64, ln_x: f64) -> f64 {
    if !(x >= DIGAMMA_ASYMPTOTIC_FROM && x.is_finite()) {
        return digamma(x);
    }
    let (s3, s4, s5, s6, s7) = (
        1.0 / 12.0,
        1.0 / 120.0,
        1.0 / 252.0,
        1.0 / 240.0,
        1.0 / 132.0,
    );
    let mut result = 0.0;
    let mut r = 1.0 / x;
    result += ln_x - 0.5 * r;
    r *= r;
    result -= r * (s3 - r * (s4 - r * (s5 - r * (s6 - r * s7))));
    result
}

/// `(∂z/∂α, ∂z/∂β)` from the expansion's leading two terms at `x` (`x ≠ α / (α + β)`).
fn temme_reparam(a: f64, b: f64, x: f64) -> [f64; 2] {
    let n = a + b;
    let mu = a / n;
    let nu = b / n;
    let d = x - mu;
    // ln(x / μ) and ln((1 − x) / ν), accurate near the mean.
    let lx = (d / mu).ln_1p();
    let l1x = (-d / nu).ln_1p();
    // H = ½ w² = a ln(μ / x) + b ln(ν / (1 − x)), w = sign(x − μ) √(2 H).
    let h = (-a * lx - b * l1x).max(f64::MIN_POSITIVE);
    let w = (2.0 * h).sqrt().copysign(d);
    let (h_a, h_b, h_x) = (-lx, -l1x, n * d / (x * (1.0 - x)));
    // D = √(ab/n) / (n (x − μ)), the correction's pole.
    let nd = n * d;
    let dd = (a * b / n).sqrt() / nd;
    let d_a = dd * (0.5 / a - 0.5 / n - (x - 1.0) / nd);
    let d_b = dd * (0.5 / b - 0.5 / n - x / nd);
    let d_x = -dd / d;
    // ∂F̃/∂p = φ(w) (H_p D − H_p / w³ − D_p); φ(w) cancels in the ratio.
    let w3 = w * w * w;
    let part = |h_p: f64, d_p: f64| h_p * dd - h_p / w3 - d_p;
    let n_x = part(h_x, d_x);
    [-part(h_a, d_a) / n_x, -part(h_b, d_b) / n_x]
}

impl BetaFamily {
    /// `(∂z/∂α, ∂z/∂β)` for `z ~ Beta(α, β)` from Temme's uniform asymptotic expansion of the
    /// incomplete beta function (NIST DLMF §8.18(ii)), its first two terms: with `n = α + β`,
    /// `μ = α / n`, `½ w² = α ln(μ / x) + β ln((1 − μ) / (1 − x))` and `sign(w) = sign(x − μ)`,
    ///
    /// `F(x; α, β) ≈ Φ(w) + φ(w) (1/w − √(αβ/n) / (n (x − μ)))`,
    ///
    /// and `∂z/∂α = −(∂F/∂α) / (∂F/∂x)` from this `F` on both sides (the normal density `φ(w)`
    /// cancels; this form of the two terms was checked numerically against the exact function
    /// when it was written). The expression has a removable singularity at the mean; within
    /// 0.002 standard deviations of it the derivative is interpolated linearly between the two
    /// points at that distance. Relative error below `0.05 / min(α, β)²` (tested against the
    /// quadrature for shapes 50-30000 and samples within ±5 standard deviations) and below
    /// `0.08 / min(α, β)²` from [`MIN_ASYMPTOTIC_SHAPE`] (3) on (tested against mpmath): meant for
    /// shapes of at least 3.
    pub fn reparam_derivatives_asymptotic(alpha: f64, beta: f64, z: f64) -> [f64; 2] {
        let n = alpha + beta;
        let mu = alpha / n;
        let sd = (mu * (1.0 - mu) / (n + 1.0)).sqrt();
        let eps = 2e-3 * sd;
        let d = z - mu;
        if d.abs() < eps {
            let lo = temme_reparam(alpha, beta, mu - eps);
            let hi = temme_reparam(alpha, beta, mu + eps);
            let t = (d + eps) / (2.0 * eps);
            return [lo[0] + (hi[0] - lo[0]) * t, lo[1] + (hi[1] - lo[1]) * t];
        }
        temme_reparam(alpha, beta, z)
    }
}
