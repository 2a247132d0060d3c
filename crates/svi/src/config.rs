//! SVI configuration.

use crate::guide::{GuideFamily, MIN_ASYMPTOTIC_SHAPE};
use serde::{Deserialize, Serialize};

/// How the executed action plan is read off the posterior.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanMode {
    /// The mean of the sampled motor-action sequences (within the most sampled component).
    Mean,
}

/// Parameters of one SVI decision (docs/reference-notes.md "Planning model").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SviConfig {
    /// `T_delta`: number of future steps planned (2 in the paper).
    pub horizon: usize,
    /// Optimisation steps per decision (`svi_epochs`, 30). 0 is allowed and means the guide keeps
    /// its initialisation (the no-motion prior of the Beta guide): a baseline without inference.
    pub epochs: usize,
    /// Initial learning rate of clipped Adam (0.05).
    pub initial_lr: f64,
    /// Total learning-rate decay over the epochs (`gamma`, 0.2): the rate is multiplied by
    /// `gamma^(1/epochs)` after each step.
    pub gamma: f64,
    /// Elementwise gradient clip of clipped Adam (10).
    pub clip: f64,
    /// Adam's `β_1`.
    #[serde(default = "default_beta1")]
    pub beta1: f64,
    /// Adam's `β_2`.
    #[serde(default = "default_beta2")]
    pub beta2: f64,
    /// Trajectories drawn from the fitted guide to estimate the expected appraisals (20).
    pub posterior_samples: usize,
    /// `K`: mixture components of the guide, enumerated exactly (1).
    pub mixture_components: usize,
    /// The guide family per motor-action dimension.
    pub guide: GuideFamily,
    /// How the executed plan is read off the posterior.
    #[serde(default = "default_plan_mode")]
    pub plan_mode: PlanMode,
    /// docs/reference-notes.md Corrections 7: the reference's Pyro multiplies the learning rate
    /// by `gamma^(1/epochs)` *before* each update (the first step already uses the decayed
    /// rate: the rates over 30 steps sum to 0.726 instead of 0.766). Default `false`: the decay
    /// follows each update, as the notes' planning model reads.
    #[serde(default)]
    pub decay_before_update: bool,
    /// Beyond the paper: start each mechanism's guide from its fitted guide of the previous
    /// decision, shifted by the executed step, and fit it for fewer epochs
    /// ([`WarmStart`]). `None` (the default, the paper's rule): every decision starts at the
    /// initial guide (`Beta(500, 500)`).
    #[serde(default)]
    pub warm_start: Option<WarmStart>,
}

/// Warm start of the guide (beyond the paper; the paper re-initialises every decision).
///
/// When the previous decision evaluated the same mechanism with the same target
/// (`p(Z_s^*)`), its fitted guide `q_φ(z_a^{t}) … q_φ(z_a^{t+T−1})` is shifted by one step, the
/// action just executed: step `k` starts from the previous step `k + 1`, the last step from the
/// previous last. The fit then runs `epochs` steps (the learning-rate decay `gamma` spans them)
/// instead of [`SviConfig::epochs`]. Without such a previous guide (the first decision, a new
/// mechanism, another target) the fit starts cold at the initial guide with
/// [`SviConfig::epochs`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WarmStart {
    /// Optimisation steps of a warm-started fit.
    pub epochs: usize,
    /// Keep only the previous guide's mean: reset its concentration to the initial guide's
    /// (`guide.init_concentration`), so the new fit starts as uncertain as a cold one but in the
    /// previous direction. `false` (default): keep the previous guide as it is.
    #[serde(default)]
    pub reset_concentration: bool,
}

fn default_beta1() -> f64 {
    0.9
}
fn default_beta2() -> f64 {
    0.999
}
fn default_plan_mode() -> PlanMode {
    PlanMode::Mean
}

/// The largest [`SviConfig::posterior_samples`]: 10 000 (the paper draws 20).
pub const MAX_POSTERIOR_SAMPLES: usize = 10_000;
/// The largest [`SviConfig::epochs`] (and [`WarmStart::epochs`]): 100 000 (the paper runs 30).
pub const MAX_EPOCHS: usize = 100_000;
/// The largest [`SviConfig::mixture_components`]: 64 (the paper uses 1).
pub const MAX_MIXTURE_COMPONENTS: usize = 64;
/// The largest [`SviConfig::initial_lr`]: 1 (the paper's is 0.05; from about 10 on the guide's
/// parameters leave every representable Beta shape).
pub const MAX_INITIAL_LR: f64 = 1.0;
/// The smallest [`SviConfig::beta2`]: 0.5 (Adam's default 0.999; at 0 a step of Adam is the
/// mean gradient over the current one's magnitude, without bound).
pub const MIN_BETA2: f64 = 0.5;
/// The smallest initial concentration (`guide.init_concentration`): 0.01.
pub const MIN_INIT_CONCENTRATION: f64 = 0.01;
/// The largest initial concentration: 1e9.
pub const MAX_INIT_CONCENTRATION: f64 = 1e9;

/// An invalid SVI configuration field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SviError {
    /// A field is out of range.
    #[error("invalid SVI parameter `{field}`: {reason}")]
    InvalidParameter {
        /// The field.
        field: &'static str,
        /// Why.
        reason: String,
    },
}

impl SviConfig {
    /// The paper's settings.
    pub fn paper() -> Self {
        Self {
            horizon: 2,
            epochs: 30,
            initial_lr: 0.05,
            gamma: 0.2,
            clip: 10.0,
            beta1: default_beta1(),
            beta2: default_beta2(),
            posterior_samples: 20,
            mixture_components: 1,
            guide: GuideFamily::paper(),
            plan_mode: PlanMode::Mean,
            decay_before_update: false,
            warm_start: None,
        }
    }

    /// Check every field for a model with `action_dim` motor-action dimensions.
    pub fn validate(&self, action_dim: usize) -> Result<(), SviError> {
        let bad = |field, reason: &str| {
            Err(SviError::InvalidParameter {
                field,
                reason: reason.to_string(),
            })
        };
        if self.horizon == 0 {
            return bad("horizon", "must be at least 1");
        }
        if self.horizon * action_dim > crate::engine::MAX_GRADIENT_WIDTH {
            return bad(
                "horizon",
                &format!(
                    "horizon x action dimension = {} exceeds the supported gradient width {}",
                    self.horizon * action_dim,
                    crate::engine::MAX_GRADIENT_WIDTH
                ),
            );
        }
        if self.posterior_samples == 0 || self.posterior_samples > MAX_POSTERIOR_SAMPLES {
            return bad(
                "posterior_samples",
                &format!(
                    "must be in 1..={MAX_POSTERIOR_SAMPLES}, got {}",
                    self.posterior_samples
                ),
            );
        }
        if self.epochs > MAX_EPOCHS {
            return bad(
                "epochs",
                &format!("must be at most {MAX_EPOCHS}, got {}", self.epochs),
            );
        }
        if let Some(w) = &self.warm_start
            && w.epochs > MAX_EPOCHS
        {
            return bad(
                "warm_start.epochs",
                &format!("must be at most {MAX_EPOCHS}, got {}", w.epochs),
            );
        }
        if self.mixture_components == 0 || self.mixture_components > MAX_MIXTURE_COMPONENTS {
            return bad(
                "mixture_components",
                &format!(
                    "must be in 1..={MAX_MIXTURE_COMPONENTS}, got {}",
                    self.mixture_components
                ),
            );
        }
        if !(self.initial_lr.is_finite()
            && self.initial_lr > 0.0
            && self.initial_lr <= MAX_INITIAL_LR)
        {
            return bad(
                "initial_lr",
                &format!(
                    "must be a number in (0, {MAX_INITIAL_LR}], got {}",
                    self.initial_lr
                ),
            );
        }
        if !(self.gamma.is_finite() && self.gamma > 0.0 && self.gamma <= 1.0) {
            return bad("gamma", "must be in (0, 1]");
        }
        if !(self.clip.is_finite() && self.clip > 0.0) {
            return bad("clip", "must be a finite number > 0");
        }
        if !(0.0..1.0).contains(&self.beta1) {
            return bad(
                "beta1",
                &format!("Adam's beta1 must be in [0, 1), got {}", self.beta1),
            );
        }
        if !(MIN_BETA2..1.0).contains(&self.beta2) {
            return bad(
                "beta2",
                &format!(
                    "Adam's beta2 must be in [{MIN_BETA2}, 1) (a smaller one lets a step grow without bound), got {}",
                    self.beta2
                ),
            );
        }
        let c = self.guide.init_concentration();
        if !(c.is_finite() && (MIN_INIT_CONCENTRATION..=MAX_INIT_CONCENTRATION).contains(&c)) {
            return bad(
                "guide.init_concentration",
                &format!(
                    "must be a number in [{MIN_INIT_CONCENTRATION}, {MAX_INIT_CONCENTRATION}], got {c}"
                ),
            );
        }
        if let GuideFamily::Beta {
            quadrature_nodes,
            asymptotic_min_shape,
            ..
        } = self.guide
        {
            if quadrature_nodes != 16 && quadrature_nodes != 32 {
                return bad("guide.quadrature_nodes", "must be 16 or 32");
            }
            if !(asymptotic_min_shape.is_finite() && asymptotic_min_shape >= MIN_ASYMPTOTIC_SHAPE) {
                return bad(
                    "guide.asymptotic_min_shape",
                    "must be a finite number >= 3 (below, the expansion is not checked)",
                );
            }
        }
        Ok(())
    }
}
