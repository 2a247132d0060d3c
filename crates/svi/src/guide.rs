//! Guide families: reparameterised distributions on `(0, 1)` for one motor-action dimension.

use appraise_idiom::DecisionRng;
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};
use statrs::function::beta::{beta_reg, ln_beta};
use statrs::function::gamma::digamma;

/// A reparameterised sample `z ~ q(z; θ)` with its derivatives `∂z/∂θ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitSample {
    /// The sample in `(0, 1)`.
    pub z: f64,
    /// `∂z/∂θ_0`, `∂z/∂θ_1` (pathwise or implicit reparameterisation gradient).
    pub dz: [f64; 2],
}

/// `log q(z; θ)` with its partial derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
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
    /// The mean of `q(·; θ)`.
    fn mean(&self, theta: [f64; 2]) -> f64;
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
pub const DEFAULT_QUADRATURE_NODES: usize = 32;

fn default_quadrature_nodes() -> usize {
    DEFAULT_QUADRATURE_NODES
}

fn default_asymptotic_min_shape() -> f64 {
    ASYMPTOTIC_MIN_SHAPE
}

/// `Beta(α, β)` with implicit reparameterisation: for `z ~ Beta(α, β)`,
/// `∂z/∂α = −(∂F(z; α, β)/∂α) / q(z)` with `F` the regularised incomplete beta function.
///
/// `∂F/∂α = ∫_0^z q(t) (ln t − ψ(α) + ψ(α+β)) dt` (and likewise for `β` with `ln(1 − t)`) is
/// computed by 32-point Gauss-Legendre quadrature over the shorter of `[0, z]` and `[z, 1]`
/// (using `∫_0^1 q · score = 0`), truncated to ±14 standard deviations of the mass; for shapes
/// below 8 a central difference of `F` (statrs `beta_reg`) is used instead. Both are checked
/// against each other in the tests. With `quadrature_nodes` 16 the rule has 16 nodes over ±9
/// standard deviations (within 3e-7 of the 32-node derivatives, tested).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BetaFamily {
    /// Initial `α = β`.
    pub init_concentration: f64,
    /// Gauss-Legendre nodes of the quadrature: 16 over ±9 standard deviations, any other value
    /// 32 over ±14 ([`GuideFamily::Beta`]; a configuration accepts 16 and 32 only).
    pub quadrature_nodes: usize,
    /// The uniform asymptotic expansion instead of the quadrature when both shapes are at least
    /// `asymptotic_min_shape` ([`reparam_derivatives_asymptotic`](Self::reparam_derivatives_asymptotic)).
    pub asymptotic_derivatives: bool,
    /// Where `asymptotic_derivatives` starts: [`ASYMPTOTIC_MIN_SHAPE`] by default; a value below
    /// [`MIN_ASYMPTOTIC_SHAPE`] counts as that (a configuration refuses it).
    pub asymptotic_min_shape: f64,
}

impl BetaFamily {
    /// The paper's guide family with the default quadrature.
    pub fn new(init_concentration: f64) -> Self {
        Self {
            init_concentration,
            quadrature_nodes: DEFAULT_QUADRATURE_NODES,
            asymptotic_derivatives: false,
            asymptotic_min_shape: ASYMPTOTIC_MIN_SHAPE,
        }
    }
}

/// The default smallest shape (both `α` and `β`) at which [`BetaFamily::asymptotic_derivatives`] uses the
/// uniform asymptotic expansion. Its relative error is below `0.05 / min(α, β)²`: 2e-5 at 50, 8e-7
/// at 200, 1e-7 at 500 (tested against the 32-node quadrature). In a 200-epoch goal-seeking run
/// about 73 % of the guide's draws have both shapes at 50 or more (43 % at 200).
pub const ASYMPTOTIC_MIN_SHAPE: f64 = 50.0;

/// The smallest shape [`ln_beta_stirling_from_ln`] is used for.
const MIN_STIRLING_SHAPE: f64 = 8.0;

/// The smallest `asymptotic_min_shape` ([`GuideFamily::Beta`]) a configuration accepts: down to
/// here the expansion is checked against high-precision values (mpmath), within
/// `0.08 / min(α, β)²` (6e-3 at 3, 2e-3 at 8; test
/// `asymptotic_beta_derivatives_hold_against_mpmath_from_shape_three`).
pub const MIN_ASYMPTOTIC_SHAPE: f64 = 3.0;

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
fn ln_beta_stirling_from_ln(a: f64, b: f64, [ln_a, ln_b, ln_n]: [f64; 3]) -> f64 {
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

#[allow(clippy::excessive_precision)]
const GL32: [(f64, f64); 16] = [
    (0.048_307_665_687_738_32, 0.096_540_088_514_727_8),
    (0.144_471_961_582_796_5, 0.095_638_720_079_274_86),
    (0.239_287_362_252_137_07, 0.093_844_399_080_804_57),
    (0.331_868_602_282_127_6, 0.091_173_878_695_763_89),
    (0.421_351_276_130_635_35, 0.087_652_093_004_403_81),
    (0.506_899_908_932_229_4, 0.083_311_924_226_946_76),
    (0.587_715_757_240_762_3, 0.078_193_895_787_070_31),
    (0.663_044_266_930_215_2, 0.072_345_794_108_848_51),
    (0.732_182_118_740_289_7, 0.065_822_222_776_361_85),
    (0.794_483_795_967_942_4, 0.058_684_093_478_535_55),
    (0.849_367_613_732_569_9, 0.050_998_059_262_376_18),
    (0.896_321_155_766_052_1, 0.042_835_898_022_226_68),
    (0.934_906_075_937_739_7, 0.034_273_862_913_021_43),
    (0.964_762_255_587_506_4, 0.025_392_065_309_262_06),
    (0.985_611_511_545_268_3, 0.016_274_394_730_905_67),
    (0.997_263_861_849_481_6, 0.007_018_610_009_470_097),
];

#[allow(clippy::excessive_precision)]
const GL16: [(f64, f64); 8] = [
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_5),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_7),
    (0.755_404_408_355_003_0, 0.124_628_971_255_533_9),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_09),
];

fn gauss_legendre(a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    let c = 0.5 * (a + b);
    let h = 0.5 * (b - a);
    let mut s = 0.0;
    for &(x, w) in &GL32 {
        s += w * (f(c + h * x) + f(c - h * x));
    }
    s * h
}

impl BetaFamily {
    /// `(∂F/∂α, ∂F/∂β)` at `z`.
    pub fn cdf_shape_derivatives(alpha: f64, beta: f64, z: f64) -> [f64; 2] {
        let c = ShapeConstants::new(alpha, beta);
        Self::cdf_shape_derivatives_with(&c, z, &GL32, 14.0)
    }

    /// [`cdf_shape_derivatives`](Self::cdf_shape_derivatives) with 16 nodes over ±9 standard
    /// deviations ([`GuideFamily::Beta`]'s `quadrature_nodes` 16).
    pub fn cdf_shape_derivatives_16(alpha: f64, beta: f64, z: f64) -> [f64; 2] {
        let c = ShapeConstants::new(alpha, beta);
        Self::cdf_shape_derivatives_with(&c, z, &GL16, 9.0)
    }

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

    fn rule(&self) -> (&'static [(f64, f64)], f64) {
        if self.quadrature_nodes == 16 {
            (&GL16, 9.0)
        } else {
            (&GL32, 14.0)
        }
    }

    /// [`cdf_shape_derivatives`](Self::cdf_shape_derivatives) with the shape constants computed
    /// once for the sample and its `log q`.
    fn cdf_shape_derivatives_with(
        c: &ShapeConstants,
        z: f64,
        rule: &[(f64, f64)],
        sds: f64,
    ) -> [f64; 2] {
        let (alpha, beta) = (c.alpha, c.beta);
        if alpha < 8.0 || beta < 8.0 {
            let ha = 1e-5 * alpha.max(1.0);
            let hb = 1e-5 * beta.max(1.0);
            let da = (beta_reg(alpha + ha, beta, z) - beta_reg(alpha - ha, beta, z)) / (2.0 * ha);
            let db = (beta_reg(alpha, beta + hb, z) - beta_reg(alpha, beta - hb, z)) / (2.0 * hb);
            return [da, db];
        }
        let lnb = c.ln_beta;
        let psi_ab = c.psi_ab;
        let ca = psi_ab - c.psi_a;
        let cb = psi_ab - c.psi_b;
        let mean = alpha / (alpha + beta);
        let sd = (alpha * beta / ((alpha + beta).powi(2) * (alpha + beta + 1.0))).sqrt();
        let lo = (mean - sds * sd).max(0.0);
        let hi = (mean + sds * sd).min(1.0);
        let density = |t: f64| ((alpha - 1.0) * t.ln() + (beta - 1.0) * (1.0 - t).ln() - lnb).exp();
        let (a, b, sign) = if z <= mean {
            (lo, z.max(lo), 1.0)
        } else {
            (z.min(hi), hi, -1.0)
        };
        if b <= a {
            return [0.0, 0.0];
        }
        let mut ia = 0.0;
        let mut ib = 0.0;
        // Both integrands on the same nodes.
        let c = 0.5 * (a + b);
        let h = 0.5 * (b - a);
        for &(x, w) in rule {
            for t in [c + h * x, c - h * x] {
                let q = density(t);
                ia += w * q * (t.ln() + ca);
                ib += w * q * ((1.0 - t).ln() + cb);
            }
        }
        [sign * ia * h, sign * ib * h]
    }
}

impl UnitFamily for BetaFamily {
    fn init(&self) -> [f64; 2] {
        [self.init_concentration.ln(), self.init_concentration.ln()]
    }

    fn sample(&self, theta: [f64; 2], rng: &mut DecisionRng) -> UnitSample {
        self.sample_with_log_prob(theta, rng).0
    }

    fn log_prob(&self, theta: [f64; 2], z: f64) -> UnitLogProb {
        ShapeConstants::new(theta[0].exp(), theta[1].exp()).log_prob(z)
    }

    fn sample_z(&self, theta: [f64; 2], rng: &mut DecisionRng) -> f64 {
        let (alpha, beta) = (theta[0].exp(), theta[1].exp());
        let dist = rand_distr::Beta::new(alpha, beta).expect("finite positive shapes");
        let z: f64 = dist.sample(rng);
        z.clamp(1e-12, 1.0 - 1e-12)
    }

    fn sample_with_log_prob(
        &self,
        theta: [f64; 2],
        rng: &mut DecisionRng,
    ) -> (UnitSample, UnitLogProb) {
        let (alpha, beta) = (theta[0].exp(), theta[1].exp());
        let smaller = alpha.min(beta);
        let asymptotic = self.asymptotic_derivatives
            && smaller >= self.asymptotic_min_shape.max(MIN_ASYMPTOTIC_SHAPE);
        // On the asymptotic path `ln B(α, β)` enters `log q`'s value only, not its derivatives
        // nor the sample's: Stirling's series, three `ln` instead of statrs' three Lanczos sums.
        let c = if asymptotic && smaller >= MIN_STIRLING_SHAPE {
            ShapeConstants::stirling(alpha, beta)
        } else {
            ShapeConstants::new(alpha, beta)
        };
        let dist = rand_distr::Beta::new(alpha, beta).expect("finite positive shapes");
        let z: f64 = dist.sample(rng);
        let z = z.clamp(1e-12, 1.0 - 1e-12);
        let lq = c.log_prob(z);
        if asymptotic {
            let [da, db] = Self::reparam_derivatives_asymptotic(alpha, beta, z);
            let dz = [da * alpha, db * beta];
            return (UnitSample { z, dz }, lq);
        }
        let q = lq.value.exp();
        let (rule, sds) = self.rule();
        let [fa, fb] = Self::cdf_shape_derivatives_with(&c, z, rule, sds);
        // dz/dθ = α dz/dα with θ = log α.
        let dz = if q > 0.0 {
            [-fa / q * alpha, -fb / q * beta]
        } else {
            [0.0, 0.0]
        };
        (UnitSample { z, dz }, lq)
    }

    fn mean(&self, theta: [f64; 2]) -> f64 {
        let (alpha, beta) = (theta[0].exp(), theta[1].exp());
        alpha / (alpha + beta)
    }
}

/// What the Beta's density, score and CDF derivatives share for one `(α, β)`.
struct ShapeConstants {
    alpha: f64,
    beta: f64,
    ln_beta: f64,
    psi_a: f64,
    psi_b: f64,
    psi_ab: f64,
}

impl ShapeConstants {
    fn new(alpha: f64, beta: f64) -> Self {
        Self {
            alpha,
            beta,
            ln_beta: ln_beta(alpha, beta),
            psi_a: digamma(alpha),
            psi_b: digamma(beta),
            psi_ab: digamma(alpha + beta),
        }
    }

    /// With `ln B` from Stirling's series ([`ln_beta_stirling_from_ln`]) and the digammas sharing its
    /// three logarithms ([`digamma_from_ln`]): the same digammas as statrs'.
    fn stirling(alpha: f64, beta: f64) -> Self {
        let n = alpha + beta;
        let lns = [alpha.ln(), beta.ln(), n.ln()];
        Self {
            alpha,
            beta,
            ln_beta: ln_beta_stirling_from_ln(alpha, beta, lns),
            psi_a: digamma_from_ln(alpha, lns[0]),
            psi_b: digamma_from_ln(beta, lns[1]),
            psi_ab: digamma_from_ln(n, lns[2]),
        }
    }

    /// `log Beta(z; α, β)` and its derivatives (`θ = (log α, log β)`).
    fn log_prob(&self, z: f64) -> UnitLogProb {
        let (alpha, beta, psi_ab) = (self.alpha, self.beta, self.psi_ab);
        let value = (alpha - 1.0) * z.ln() + (beta - 1.0) * (1.0 - z).ln() - self.ln_beta;
        UnitLogProb {
            value,
            d_theta: [
                alpha * (z.ln() - self.psi_a + psi_ab),
                beta * ((1.0 - z).ln() - self.psi_b + psi_ab),
            ],
            d_z: (alpha - 1.0) / z - (beta - 1.0) / (1.0 - z),
        }
    }
}

/// The logit-normal family `z = σ(μ + s ε)`, `ε ~ N(0, 1)`, `θ = (μ, log s)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogitNormalFamily {
    /// The Beta concentration whose spread the initial guide matches.
    pub init_concentration: f64,
}

impl UnitFamily for LogitNormalFamily {
    fn init(&self) -> [f64; 2] {
        // sd of Beta(c, c) is 1/(2 sqrt(2c+1)); near 1/2 the logit stretches by 4.
        let c = self.init_concentration;
        let sd = 1.0 / (2.0 * (2.0 * c + 1.0).sqrt());
        [0.0, (4.0 * sd).ln()]
    }

    fn sample(&self, theta: [f64; 2], rng: &mut DecisionRng) -> UnitSample {
        let s = theta[1].exp();
        let e: f64 = StandardNormal.sample(rng);
        let y = theta[0] + s * e;
        let z = 1.0 / (1.0 + (-y).exp());
        let z = z.clamp(1e-12, 1.0 - 1e-12);
        let dzdy = z * (1.0 - z);
        UnitSample {
            z,
            dz: [dzdy, dzdy * s * e],
        }
    }

    fn log_prob(&self, theta: [f64; 2], z: f64) -> UnitLogProb {
        let (mu, s) = (theta[0], theta[1].exp());
        let y = (z / (1.0 - z)).ln();
        let u = (y - mu) / s;
        let value = -0.5 * u * u
            - s.ln()
            - 0.5 * (2.0 * std::f64::consts::PI).ln()
            - z.ln()
            - (1.0 - z).ln();
        let dydz = 1.0 / (z * (1.0 - z));
        UnitLogProb {
            value,
            d_theta: [u / s, u * u - 1.0],
            d_z: -u / s * dydz - 1.0 / z + 1.0 / (1.0 - z),
        }
    }

    fn mean(&self, theta: [f64; 2]) -> f64 {
        // No closed form: 16-point Gauss-Hermite-like estimate by quadrature on ε.
        let s = theta[1].exp();
        gauss_legendre(-8.0, 8.0, |e| {
            let w = (-0.5 * e * e).exp() / (2.0 * std::f64::consts::PI).sqrt();
            w / (1.0 + (-(theta[0] + s * e)).exp())
        })
    }
}

/// Draw a component index from normalised weights.
pub(crate) fn sample_index(weights: &[f64], rng: &mut DecisionRng) -> usize {
    let u: f64 = rng.random();
    let mut acc = 0.0;
    for (i, w) in weights.iter().enumerate() {
        acc += w;
        if u < acc {
            return i;
        }
    }
    weights.len() - 1
}
