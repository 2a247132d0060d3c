//! # appraise-logic
//!
//! The bottom layer of appraise: the approximate probabilistic logic of the paper's Section 3 and
//! the one scalar trait, [`Scalar`], over which everything that enters a gradient is written.
//!
//! The logic treats probabilities of independent events:
//!
//! * `p(z ∧ y) = p(z) · p(y)` — [`and`], n-ary [`and_all`] (`∏_i p_i`),
//! * `p(z ∨ y) = p(z) + p(y) − p(z) p(y)` — [`or`], n-ary [`or_all`],
//! * `p(¬z) = 1 − p(z)` — [`not`].
//!
//! Beside the logic, the smooth helpers appraisals are built from: [`sigmoid`], [`relu`],
//! [`log_sum_exp`], and [`safe_sqrt`] / [`safe_norm`], whose gradients stay finite at 0.
//!
//! Every operation is generic over [`Scalar`], which admits `f64` and the forward-mode dual number
//! [`Grad<N>`] (value plus an `N`-wide gradient), so an attention formula written once gives both
//! its value and its exact gradient.
//!
//! ```
//! use appraise_logic::{and, or, Grad, GradExt, Scalar};
//!
//! // Plain probabilities.
//! assert!((or(0.5_f64, 0.5) - 0.75).abs() < 1e-12);
//! assert!((and(0.5_f64, 0.5) - 0.25).abs() < 1e-12);
//!
//! // The same formula with a gradient with respect to p (dual number with one direction).
//! let p = Grad::<1>::variable(0.5, 0);
//! let q = or(p, Grad::<1>::constant(0.5));
//! assert!((q.value() - 0.75).abs() < 1e-12);
//! assert!((q.gradient()[0] - 0.5).abs() < 1e-12); // d/dp (p + q - pq) = 1 - q
//! ```
#![deny(missing_docs)]

mod scalar;

pub use scalar::{Grad, GradExt, Scalar};

/// Approximate AND of two independent events: `p(z ∧ y) = p(z) · p(y)`.
#[inline]
pub fn and<S: Scalar>(p: S, q: S) -> S {
    p * q
}

/// Approximate OR of two independent events: `p(z ∨ y) = p(z) + p(y) − p(z) p(y)`.
#[inline]
pub fn or<S: Scalar>(p: S, q: S) -> S {
    p + q - p * q
}

/// Complement: `p(¬z) = 1 − p(z)`.
#[inline]
pub fn not<S: Scalar>(p: S) -> S {
    S::one() - p
}

/// n-ary AND: `p(⋀_i z_i) = ∏_i p(z_i)`; the empty conjunction is 1.
#[inline]
pub fn and_all<S: Scalar, I: IntoIterator<Item = S>>(ps: I) -> S {
    ps.into_iter().fold(S::one(), and)
}

/// n-ary OR, the fold of [`or`]: `p(⋁_i z_i) = 1 − ∏_i (1 − p(z_i))`; the empty disjunction is 0.
#[inline]
pub fn or_all<S: Scalar, I: IntoIterator<Item = S>>(ps: I) -> S {
    ps.into_iter().fold(S::zero(), or)
}

/// Logistic function `σ(x) = 1 / (1 + e^{−x})`, evaluated stably for any sign of `x` (no overflow
/// for large `|x|`), with the exact derivative `σ(x)(1 − σ(x))` carried by dual numbers.
#[inline]
pub fn sigmoid<S: Scalar>(x: S) -> S {
    let v = x.value();
    // From 40 on, `1 + e^{−x}` rounds to exactly 1 (from 37.5 on): σ is 1 and its derivative
    // σ(1 − σ) is 0, as the full computation gives, without the `exp`.
    if v > 40.0 {
        return x.chain(1.0, 0.0);
    }
    let s = if v >= 0.0 {
        1.0 / (1.0 + (-v).exp())
    } else {
        let e = v.exp();
        e / (1.0 + e)
    };
    x.chain(s, s * (1.0 - s))
}

/// `max(x, 0)`; its derivative is taken as 0 at and below 0, 1 above.
#[inline]
pub fn relu<S: Scalar>(x: S) -> S {
    if x.value() > 0.0 { x } else { S::zero() }
}

/// `log Σ_i e^{x_i}`, evaluated stably; `−∞` for an empty input.
pub fn log_sum_exp<S: Scalar>(xs: &[S]) -> S {
    let Some(max) = xs
        .iter()
        .map(|x| x.value())
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))))
    else {
        return S::from(f64::NEG_INFINITY);
    };
    if !max.is_finite() {
        return S::from(max);
    }
    let m = S::from(max);
    let sum = xs.iter().fold(S::zero(), |acc, &x| {
        let d = x - m;
        // Below −746 `e^d` underflows to exactly 0: a scalar without derivatives adds nothing,
        // as the full computation does, and skips the slow underflow path of `exp`. At the
        // largest term (and at its ties) `e^0` is exactly 1, and such a scalar adds 1.
        if !S::CARRIES_DERIVATIVES && d.value() < -746.0 {
            acc
        } else if !S::CARRIES_DERIVATIVES && d.value() == 0.0 {
            acc + S::one()
        } else {
            acc + d.exp()
        }
    });
    m + sum.ln()
}

/// The smaller of two scalars by value (the gradient is that of the smaller one).
#[inline]
pub fn min_by_value<S: Scalar>(a: S, b: S) -> S {
    if b.value() < a.value() { b } else { a }
}

/// `√x` with a finite derivative everywhere: `√x` and `1/(2√x)` above [`SAFE_SQRT_MIN`]; at and
/// below it (0, or a negative `x` from rounding) the value `√max(x, 0)` and derivative 0, where
/// the plain square root's derivative is infinite (and would turn a gradient into NaN).
#[inline]
pub fn safe_sqrt<S: Scalar>(x: S) -> S {
    let v = x.value();
    if v > SAFE_SQRT_MIN {
        let s = v.sqrt();
        x.chain(s, 0.5 / s)
    } else {
        x.chain(v.max(0.0).sqrt(), 0.0)
    }
}

/// Below this argument [`safe_sqrt`] has derivative 0.
pub const SAFE_SQRT_MIN: f64 = 1e-300;

/// The Euclidean norm `|v| = √(Σ_i v_i²)`, differentiable with a finite gradient everywhere: at
/// `v = 0` (a predicted position exactly at a sampled obstacle) the gradient is 0 instead of NaN
/// ([`safe_sqrt`]).
#[inline]
pub fn safe_norm<S: Scalar>(v: &[S]) -> S {
    safe_sqrt(v.iter().fold(S::zero(), |acc, &x| acc + x * x))
}

#[cfg(test)]
mod tests;
