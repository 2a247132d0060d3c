//! The paper's guide family, `Beta(α, β)`, with implicit reparameterisation gradients from the
//! derivatives of the incomplete beta function by Gauss-Legendre quadrature.

#[cfg(doc)]
use super::GuideFamily;
use super::beta_asymptotic::{MIN_STIRLING_SHAPE, digamma_from_ln, ln_beta_stirling_from_ln};
use super::{DEFAULT_QUADRATURE_NODES, UnitFamily, UnitLogProb, UnitSample};
use appraise_idiom::DecisionRng;
use rand_distr::Distribution;
use statrs::function::beta::{beta_reg, ln_beta};
use statrs::function::gamma::digamma;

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

/// The smallest `asymptotic_min_shape` ([`GuideFamily::Beta`]) a configuration accepts: down to
/// here the expansion is checked against high-precision values (mpmath), within
/// `0.08 / min(α, β)²` (6e-3 at 3, 2e-3 at 8; test
/// `asymptotic_beta_derivatives_hold_against_mpmath_from_shape_three`).
pub const MIN_ASYMPTOTIC_SHAPE: f64 = 3.0;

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
        let (alpha, beta) = shapes(theta);
        ShapeConstants::new(alpha, beta).log_prob(z)
    }

    fn sample_z(&self, theta: [f64; 2], rng: &mut DecisionRng) -> f64 {
        let (alpha, beta) = shapes(theta);
        let dist = rand_distr::Beta::new(alpha, beta).expect("finite positive shapes");
        let z: f64 = dist.sample(rng);
        z.clamp(1e-12, 1.0 - 1e-12)
    }

    fn sample_with_log_prob(
        &self,
        theta: [f64; 2],
        rng: &mut DecisionRng,
    ) -> (UnitSample, UnitLogProb) {
        let (alpha, beta) = shapes(theta);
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
}

/// The smallest Beta shape the guide's parameters stand for: `1e-4`.
pub const MIN_SHAPE: f64 = 1e-4;
/// The largest Beta shape the guide's parameters stand for: `1e15`.
pub const MAX_SHAPE: f64 = 1e15;

/// The shapes `(α, β) = (e^θ_0, e^θ_1)`, each kept in [`MIN_SHAPE`] ..= [`MAX_SHAPE`] (a `NaN`
/// parameter reads as shape 1). Valid settings keep the shapes far inside (the paper's move
/// around 500); the bound keeps an optimisation that diverges (a huge learning rate) from
/// shapes of 0 or infinity, which statrs' and rand's Beta functions refuse with a panic.
fn shapes(theta: [f64; 2]) -> (f64, f64) {
    let one = |t: f64| {
        if t.is_nan() {
            1.0
        } else {
            t.exp().clamp(MIN_SHAPE, MAX_SHAPE)
        }
    };
    (one(theta[0]), one(theta[1]))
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
