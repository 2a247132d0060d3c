//! The logit-normal guide family: closed-form pathwise gradients.

use super::{UnitFamily, UnitLogProb, UnitSample};
use appraise_idiom::DecisionRng;
use rand_distr::{Distribution, StandardNormal};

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
}
