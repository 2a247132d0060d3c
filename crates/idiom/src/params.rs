//! Appraisal parameters.

use serde::{Deserialize, Serialize};

/// How constraint indicators of several contexts (beams) combine into `P(z_c = 1)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConstraintMode {
    /// The smallest indicator (the appraisal-driven responses of the paper).
    Min,
    /// The product of the indicators (the original AKS idiom, paper Eq. 2).
    Product,
}

/// Parameters of the generic appraisal algorithms (docs/reference-notes.md "Experiment settings",
/// `AppraisalParams`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AppraisalParams {
    /// `σ_d`, the desirability scale factor (10 in goal seeking).
    pub desirability_scale_factor: f64,
    /// The progress scale factor (0.01).
    pub progress_scale_factor: f64,
    /// The information-gain scale factor (0.001 for AR, 2.0 for AKS).
    pub info_gain_scale_factor: f64,
    /// `Λ_p,min`, the weight of the most recent past state in progress (0.5).
    pub lambda_p_min: f64,
    /// Number of contexts (beams) sub-sampled for the constraint appraisal (8).
    pub constraint_subsampling: usize,
    /// Number of contexts (beams) sub-sampled for information gain (6; 3 for AKS).
    pub information_gain_subsampling: usize,
    /// `M`: readings drawn from the prior per context for information gain (2).
    pub m: usize,
    /// `N`: memory (map) samples per context for information gain (3).
    pub n: usize,
    /// `G`: memory samples per context for the constraint appraisal (1).
    pub g: usize,
    /// `L`: number of past states that progress compares against (5).
    pub l: usize,
    /// How constraint indicators combine over contexts.
    pub constraint_mode: ConstraintMode,
    /// Tolerance of the gating of Eq. 5-7: desirability, progress and information gain are 0
    /// (and Table 2 falls back to `z_Ac`) when `P(z_Ac = 1) < 1 − gate_tolerance`. The reference
    /// tests `< 1.0` in float32, where a probability within half an ulp of 1 (`2^-25`) rounds to
    /// 1; the default `2^-24 ≈ 5.96e-8` reproduces that saturation margin in f64.
    #[serde(default = "default_gate_tolerance")]
    pub gate_tolerance: f64,
    /// Evaluate `log P(x_A = 1)` in log space through conjunctions and gates (`log ∏ p = Σ log
    /// p`), flooring each factor at [`MIN_LOG_PROB`](crate::MIN_LOG_PROB) separately (default
    /// `true`). With `false` the product is formed first and its logarithm floored, as the
    /// reference does (Pyro clamps the Bernoulli probability): then one factor that underflows to
    /// 0 — no information within reach, say — removes the gradient of all the others, e.g. the
    /// progress term of ExploreWithProgress. See docs/DEVIATIONS.md.
    #[serde(default = "default_true")]
    pub log_space_conjunctions: bool,
    /// Beyond the paper: also appraise the constraint at this many evenly spaced points on the
    /// straight line from `z_s^{τ-1}` to `z_s^τ`, and count them into `P(z_c^τ = 1)` by the AND
    /// of Section 3, so that a transition whose end states are safe but whose way between them
    /// is not (across a thin wall, around a corner) is appraised as a constraint violation. The
    /// paper appraises the states only (default 0).
    #[serde(default)]
    pub constraint_midpoints: usize,
    /// docs/reference-notes.md Corrections 3: every probability that enters a logarithm of the
    /// loss is clamped to `[ε, 1 − ε]` with `ε` float32's machine epsilon (1.19e-7) and zero
    /// gradient outside the clamp, as the reference's Pyro Bernoulli does; with
    /// `log_space_conjunctions: false` that is the reference's whole-product clamp. Default
    /// `false`: floored at [`MIN_LOG_PROB`](crate::MIN_LOG_PROB) only.
    #[serde(default)]
    pub float32_clamp: bool,
    /// docs/reference-notes.md Corrections 4: for `τ < T`, `z_Ac` is the constraint accumulated
    /// over the whole horizon (up to `T`), as the reference computes it, so the last step's
    /// constraint counts at every step. Default `false`: accumulated up to `τ` (Eq. 4).
    #[serde(default)]
    pub accumulate_to_horizon: bool,
    /// docs/reference-notes.md Corrections 10: the mean term `mean_n log p(r | m_n, ẑ)` of the
    /// information-gain estimate is a constant for the gradient (detached, as in the
    /// reference), so the gradient is `Σ_n softmax_n ∇ log p_n`. Default `false`: the whole
    /// estimate is differentiated (its gradient is 0 whenever the `N` map samples agree).
    #[serde(default)]
    pub detached_information_mean: bool,
    /// docs/reference-notes.md Corrections 5: progress weighs the `n` remembered states actually
    /// available (not `L`), from `λ = Λ_p,min` on the most recent to `λ = 1` on the oldest,
    /// evenly (`λ_l = 1 − (1 − Λ_p,min)(n − 1 − l)/(n − 1)`, and `λ = 1` when there is one),
    /// as a `linspace` over the available states does. Default `false`:
    /// `λ_l = 1 − (1 − Λ_p,min)(L − l)/L`.
    #[serde(default)]
    pub progress_available_weights: bool,
    /// docs/reference-notes.md Corrections 1: Table 2's gated conjunctions of two appraisals at
    /// `τ = T` (SRP `z_d ∧ z_p`, SRE `z_d ∧ z_i`, EP `z_i ∧ z_p`) are read as OR, as the
    /// reference code combines them ([`Phi::table2_or`](crate::Phi::table2_or)). Default
    /// `false`: AND, as printed.
    #[serde(default)]
    pub table2_or: bool,
    /// docs/reference-notes.md Corrections 12: the constraint leaf `z_c` (the AKS formula of
    /// Eq. 2) reads the constraint accumulated up to `τ`, as the reference's AKS-era code does
    /// (the first step's constraint then counts `T_delta` times). Default `false`.
    #[serde(default)]
    pub aks_accumulated_constraints: bool,
}

/// float32's machine epsilon, the clamp of [`AppraisalParams::float32_clamp`].
pub const FLOAT32_EPSILON: f64 = f32::EPSILON as f64;

fn default_true() -> bool {
    true
}

/// The largest sub-sampled context count and sample count (`constraint_subsampling`,
/// `information_gain_subsampling`, `M`, `N`, `G`) and memory length `L` of
/// [`AppraisalParams::validate`]: 1000 (the paper uses at most 8).
pub const MAX_SAMPLE_COUNT: usize = 1000;

/// The default [`AppraisalParams::gate_tolerance`], `2^-24`.
pub fn default_gate_tolerance() -> f64 {
    2f64.powi(-24)
}

/// An invalid parameter: the field and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid parameter `{field}`: {reason}")]
#[non_exhaustive]
pub struct ParamError {
    /// The field name.
    pub field: &'static str,
    /// Why it is invalid.
    pub reason: String,
}

impl ParamError {
    /// A new error for `field`.
    pub fn new(field: &'static str, reason: impl Into<String>) -> Self {
        Self {
            field,
            reason: reason.into(),
        }
    }
}

pub(crate) fn check_positive(field: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(
            field,
            format!("must be a finite number > 0, got {v}"),
        ))
    }
}

impl AppraisalParams {
    /// `log p` of a probability entering the loss: [`safe_ln`](crate::safe_ln), or with
    /// [`float32_clamp`](Self::float32_clamp) the log of `p` clamped to `[ε, 1 − ε]` (constant
    /// outside the clamp).
    #[inline]
    pub fn ln_prob<S: appraise_logic::Scalar>(&self, p: S) -> S {
        if !self.float32_clamp {
            return crate::appraisal::safe_ln(p);
        }
        let v = p.value();
        if v < FLOAT32_EPSILON {
            S::from(FLOAT32_EPSILON.ln())
        } else if v > 1.0 - FLOAT32_EPSILON {
            S::from((1.0 - FLOAT32_EPSILON).ln())
        } else {
            p.ln()
        }
    }

    /// The goal-seeking parameters of the paper.
    pub fn paper_goal_seeking() -> Self {
        Self {
            desirability_scale_factor: 10.0,
            progress_scale_factor: 0.01,
            info_gain_scale_factor: 0.001,
            lambda_p_min: 0.5,
            constraint_subsampling: 8,
            information_gain_subsampling: 6,
            m: 2,
            n: 3,
            g: 1,
            l: 5,
            constraint_mode: ConstraintMode::Min,
            gate_tolerance: default_gate_tolerance(),
            log_space_conjunctions: true,
            constraint_midpoints: 0,
            float32_clamp: false,
            accumulate_to_horizon: false,
            detached_information_mean: false,
            progress_available_weights: false,
            table2_or: false,
            aks_accumulated_constraints: false,
        }
    }

    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("desirability_scale_factor", self.desirability_scale_factor)?;
        check_positive("progress_scale_factor", self.progress_scale_factor)?;
        check_positive("info_gain_scale_factor", self.info_gain_scale_factor)?;
        if !(0.0..=1.0).contains(&self.lambda_p_min) {
            return Err(ParamError::new("lambda_p_min", "must be in [0, 1]"));
        }
        for (field, v) in [
            ("constraint_subsampling", self.constraint_subsampling),
            (
                "information_gain_subsampling",
                self.information_gain_subsampling,
            ),
            ("m", self.m),
            ("n", self.n),
            ("g", self.g),
        ] {
            if v == 0 {
                return Err(ParamError::new(field, "must be at least 1"));
            }
            if v > MAX_SAMPLE_COUNT {
                return Err(ParamError::new(
                    field,
                    format!(
                        "must be at most {MAX_SAMPLE_COUNT} (the work and memory of a decision grow with it), got {v}"
                    ),
                ));
            }
        }
        if self.l > MAX_SAMPLE_COUNT {
            return Err(ParamError::new(
                "l",
                format!("must be at most {MAX_SAMPLE_COUNT}, got {}", self.l),
            ));
        }
        if !(self.gate_tolerance.is_finite() && (0.0..1.0).contains(&self.gate_tolerance)) {
            return Err(ParamError::new("gate_tolerance", "must be in [0, 1)"));
        }
        Ok(())
    }
}
