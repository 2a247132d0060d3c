//! The scalar trait of every differentiable quantity.

use nalgebra::{RealField, SVector};
use num_dual::{Derivative, DualSVec64};

/// A real scalar that appraisals, transitions and attention formulas are written over.
///
/// Implemented for `f64` (plain evaluation) and [`Grad<N>`] (forward-mode value + gradient). It
/// extends nalgebra's [`RealField`], so nalgebra vectors, norms and Cholesky factorisations work
/// with it. Application code should only name `S: Scalar`, never the dual type itself, so the
/// automatic-differentiation backend can be swapped without touching models.
pub trait Scalar: RealField + Copy + From<f64> + Send + Sync {
    /// The plain value (the real part of a dual number).
    fn value(&self) -> f64;

    /// Apply a scalar function whose value `f(x)` and derivative `f'(x)` at `x = self.value()` the
    /// caller computed in `f64`: returns `f(x)` carrying the gradient `f'(x) · ∇x` (chain rule).
    /// This is how special functions (erf, incomplete beta, ...) join the gradient.
    fn chain(&self, f: f64, df: f64) -> Self;

    /// The cheapest scalar whose values are exactly this one's, operation for operation: `f64`
    /// for `f64`, the zero-width [`Grad<0>`] for every [`Grad<N>`] (a dual number's value is not
    /// always the `f64` one: it divides by multiplying with the reciprocal). An appraisal finds
    /// with it which part of a computation its result depends on (the smallest or largest of its
    /// contexts), then computes only that part in this scalar, to the same bits.
    type Plain: Scalar;

    /// Whether the scalar carries derivatives (`false` for plain `f64`): if not, a value found
    /// in [`Plain`](Self::Plain) is already the result.
    const CARRIES_DERIVATIVES: bool = true;
}

impl Scalar for f64 {
    type Plain = f64;
    const CARRIES_DERIVATIVES: bool = false;

    #[inline]
    fn value(&self) -> f64 {
        *self
    }

    #[inline]
    fn chain(&self, f: f64, _df: f64) -> Self {
        f
    }
}

/// Forward-mode dual number carrying a gradient of fixed width `N` (num-dual's `DualSVec64<N>`,
/// kept behind this alias so a different autodiff backend can replace it).
pub type Grad<const N: usize> = DualSVec64<N>;

impl<const N: usize> Scalar for Grad<N> {
    type Plain = Grad<0>;
    /// `Grad<0>` (the [`Plain`](Scalar::Plain) of every `Grad<N>`) carries none.
    const CARRIES_DERIVATIVES: bool = N > 0;

    #[inline]
    fn value(&self) -> f64 {
        self.re
    }

    #[inline]
    fn chain(&self, f: f64, df: f64) -> Self {
        Grad::new(f, self.eps * df)
    }
}

/// Constructors and accessors for [`Grad<N>`] that do not expose num-dual's types.
pub trait GradExt<const N: usize>: Sized {
    /// The `i`-th independent variable with value `x` (gradient = unit vector `e_i`).
    fn variable(x: f64, i: usize) -> Self;
    /// A constant (zero gradient).
    fn constant(x: f64) -> Self;
    /// The gradient as an array (zeros for a constant).
    fn gradient(&self) -> [f64; N];
}

impl<const N: usize> GradExt<N> for Grad<N> {
    fn variable(x: f64, i: usize) -> Self {
        let mut e = SVector::<f64, N>::zeros();
        e[i] = 1.0;
        Grad::new(x, Derivative::some(e))
    }

    fn constant(x: f64) -> Self {
        Grad::from_re(x)
    }

    fn gradient(&self) -> [f64; N] {
        let mut g = [0.0; N];
        if let Some(v) = self.eps.0.as_ref() {
            g.copy_from_slice(v.as_slice());
        }
        g
    }
}
