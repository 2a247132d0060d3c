//! The generic appraisal algorithms, written once over the application traits.
//!
//! Each function returns a probability in `[0, 1]` as a [`Scalar`], so the same code gives values
//! (posterior evaluation) and exact gradients (inside SVI).

use crate::model::{PerceptionModel, PlanningModel};
use crate::params::{AppraisalParams, ConstraintMode};
use crate::rng::DecisionRng;
use crate::state::IsoGaussian;
use appraise_logic::{Scalar, and, log_sum_exp, relu};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// The smallest probability whose logarithm enters a loss; below it the log is held constant.
pub const MIN_LOG_PROB: f64 = 1e-300;

/// `log p`, held at `log MIN_LOG_PROB` (with zero gradient) below [`MIN_LOG_PROB`].
#[inline]
pub fn safe_ln<S: Scalar>(p: S) -> S {
    if p.value() > MIN_LOG_PROB {
        p.ln()
    } else {
        S::from(MIN_LOG_PROB.ln())
    }
}

/// The KL point estimate of Section 6.1 between a predicted state distribution `p1` and another
/// `p2`, both evaluated at one sample `ẑ` of `p1`:
/// `D(ẑ) = ReLU(log p1(ẑ) − log p2(ẑ)) / baseline`.
#[inline]
pub fn kl_point_estimate<S: Scalar>(log_p1: S, log_p2: S, baseline: f64) -> S {
    relu(log_p1 - log_p2) / S::from(baseline)
}

/// A desirable state `p(Z_s^*)` with the desirability baseline of the decision.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target<const DS: usize> {
    /// `p(Z_s^*)`.
    pub distribution: IsoGaussian<DS>,
    /// The KL point estimate of the current state against `p(Z_s^*)`, computed once per decision.
    pub baseline: f64,
    /// Whether `distribution` is over the planning model's goal coordinates
    /// `y = g(z_s)` ([`PlanningModel::goal_coordinates`]) rather than the state itself (default
    /// `false`, the paper's). See [`Target::on_goal_coordinates`].
    #[serde(default)]
    pub on_goal_coordinates: bool,
    /// Beyond the paper: whether the desirability of this target measures the planning model's
    /// [`goal_distance`](PlanningModel::goal_distance) instead of the KL point estimate (default
    /// `false`, the paper's). See [`Target::on_goal_distance`].
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub on_goal_distance: bool,
}

impl<const DS: usize> Target<DS> {
    /// The smallest baseline used (a current state already at the target).
    pub const MIN_BASELINE: f64 = 1e-9;

    /// A target with its baseline: `ReLU(log p(z_s^t = ẑ) − log p(Z_s^* = ẑ))` for one sample
    /// `ẑ ~ p(z_s^t)` drawn with standard-normal `eps`.
    pub fn new(
        distribution: IsoGaussian<DS>,
        current: &IsoGaussian<DS>,
        eps: &SVector<f64, DS>,
    ) -> Self {
        let z = current.reparameterise(eps);
        let b = kl_point_estimate(current.log_prob(&z), distribution.log_prob(&z), 1.0);
        Self {
            distribution,
            baseline: b.max(Self::MIN_BASELINE),
            on_goal_coordinates: false,
            on_goal_distance: false,
        }
    }

    /// A target with an explicit baseline.
    pub fn with_baseline(distribution: IsoGaussian<DS>, baseline: f64) -> Self {
        Self {
            distribution,
            baseline: baseline.max(Self::MIN_BASELINE),
            on_goal_coordinates: false,
            on_goal_distance: false,
        }
    }

    /// A target `p(Y^*)` on the goal coordinates `y = g(z_s)` (beyond the paper): a goal that
    /// constrains part of the state, or a function of it. Its KL point estimate at a predicted
    /// state is [`goal_kl_point_estimate`] (that of a prediction as sharp as the target itself),
    /// and the baseline is that estimate at `current`, the goal coordinates of the current state.
    pub fn on_goal_coordinates(distribution: IsoGaussian<DS>, current: &SVector<f64, DS>) -> Self {
        Self {
            distribution,
            baseline: goal_kl_point_estimate(&distribution, current).max(Self::MIN_BASELINE),
            on_goal_coordinates: true,
            on_goal_distance: false,
        }
    }

    /// A target whose desirability measures a distance to it (beyond the paper): the planning
    /// model's [`goal_distance`](PlanningModel::goal_distance) `d(ẑ^τ)`, e.g. the way around the
    /// known obstacles instead of the straight line. Its point estimate is
    /// [`distance_point_estimate`] `= d² / (2σ²)` (`σ` the target's spread: the KL point
    /// estimate of a prediction as sharp as the target at straight-line distance `d`), and the
    /// baseline is that of `current_distance`, the distance of the current state.
    pub fn on_goal_distance(distribution: IsoGaussian<DS>, current_distance: f64) -> Self {
        Self {
            distribution,
            baseline: distance_point_estimate(&distribution, current_distance)
                .max(Self::MIN_BASELINE),
            on_goal_coordinates: false,
            on_goal_distance: true,
        }
    }
}

/// The point estimate of a target at distance `d` from it: `d² / (2σ²)`, `σ` the target's
/// spread ([`Target::on_goal_distance`]).
#[inline]
pub fn distance_point_estimate<S: Scalar, const DS: usize>(
    distribution: &IsoGaussian<DS>,
    d: S,
) -> S {
    let u = d / S::from(distribution.sd);
    u * u * S::from(0.5)
}

/// Desirability `z_d` (Eq. 5, without gating) at distance `d` from a target built by
/// [`Target::on_goal_distance`]: `0` if `k > baseline`, else `exp(−σ_d · k / baseline)` with
/// `k = ` [`distance_point_estimate`].
#[inline]
pub fn distance_desirability<S: Scalar, const DS: usize>(
    params: &AppraisalParams,
    d: S,
    target: &Target<DS>,
) -> S {
    let k = distance_point_estimate(&target.distribution, d);
    if k.value() > target.baseline {
        S::zero()
    } else {
        (-k * S::from(params.desirability_scale_factor / target.baseline)).exp()
    }
}

/// The KL point estimate on goal coordinates: `D_{Y^*}(ŷ) = KL(N(ŷ, σ² I) ‖ p(Y^*)) = |u|²/(2σ²)`
/// with `u` the standardised difference of `ŷ` from the target's mean in its [`StateSpace`]
/// (`σ` the target's spread): the paper's estimate for a predicted distribution as sharp as the
/// target, which needs no density of the prediction on the goal coordinates.
///
/// [`StateSpace`]: crate::StateSpace
#[inline]
pub fn goal_kl_point_estimate<S: Scalar, const DS: usize>(
    distribution: &IsoGaussian<DS>,
    y: &SVector<S, DS>,
) -> S {
    distribution.squared_standard_distance(y) * S::from(0.5)
}

/// Desirability `z_d` (Eq. 5, without gating) of a target on the goal coordinates, at goal
/// coordinates `y = g(ẑ^τ)`: `0` if `k > baseline`, else `exp(−σ_d · k / baseline)` with
/// `k = ` [`goal_kl_point_estimate`].
#[inline]
pub fn goal_desirability<S: Scalar, const DS: usize>(
    params: &AppraisalParams,
    y: &SVector<S, DS>,
    target: &Target<DS>,
) -> S {
    let k = goal_kl_point_estimate(&target.distribution, y);
    if k.value() > target.baseline {
        S::zero()
    } else {
        (-k * S::from(params.desirability_scale_factor / target.baseline)).exp()
    }
}

/// Desirability `z_d` (Eq. 5, without its gating), with `k = D_{Z_s^*}(ẑ^τ)` the KL point estimate
/// of the predicted state against the target (baseline 1): `0` if `k > baseline`, else
/// `exp(−σ_d · k / baseline)`. (The paper's equation shows `−e^{…}`; the sign is a typo.)
#[inline]
pub fn desirability<S: Scalar, const DS: usize>(
    params: &AppraisalParams,
    z: &SVector<S, DS>,
    log_p_tau: S,
    target: &Target<DS>,
) -> S {
    let k = kl_point_estimate(log_p_tau, target.distribution.log_prob(z), 1.0);
    if k.value() > target.baseline {
        S::zero()
    } else {
        (-k * S::from(params.desirability_scale_factor / target.baseline)).exp()
    }
}

/// Progress `z_p̃` (AKS idiom): with the last `L` remembered states `p_l` (most recent first,
/// `l = 0 .. L−1`) and `λ_l = 1 − (1 − Λ_p,min)(L − l)/L`,
/// `P(z_p = 1) = ∏_l (1 − λ_l exp(−progress_scale_factor · D_{p_l}(ẑ^τ)))`. Fewer remembered
/// states give fewer factors; none gives 1.
pub fn progress<S: Scalar, const DS: usize>(
    params: &AppraisalParams,
    z: &SVector<S, DS>,
    log_p_tau: S,
    past_states: &[IsoGaussian<DS>],
) -> S {
    let l_max = params.l;
    let n = past_states.len().min(l_max);
    let mut p = S::one();
    for (l, past) in past_states.iter().take(l_max).enumerate() {
        let lambda = if !params.progress_available_weights {
            1.0 - (1.0 - params.lambda_p_min) * (l_max - l) as f64 / l_max as f64
        } else if n == 1 {
            1.0
        } else {
            1.0 - (1.0 - params.lambda_p_min) * (n - 1 - l) as f64 / (n - 1) as f64
        };
        let kl = kl_point_estimate(log_p_tau, past.log_prob(z), 1.0);
        p *= S::one() - S::from(lambda) * (-kl * S::from(params.progress_scale_factor)).exp();
    }
    p
}

/// Constraints `z_c` at one state: for each of `constraint_subsampling` random contexts, the
/// indicator `I_c` of a reading sampled given a memory sample, averaged over `G` samples; then
/// the minimum (or, in [`ConstraintMode::Product`], the product) over contexts.
pub fn constraint<S: Scalar, const DS: usize, P: PerceptionModel<DS>>(
    params: &AppraisalParams,
    perception: &P,
    z: &SVector<S, DS>,
    rng: &mut DecisionRng,
    contexts: &mut Vec<P::Context>,
) -> S {
    AppraisalScratch::lending(contexts, |scratch| {
        constraint_in(params, perception, z, rng, scratch)
    })
}

/// The buffers of [`constraint`] and [`information_gain`] for contexts `C`, memory samples `M`
/// and scalar `S`: passed to every rollout of a fit
/// ([`DecisionModel::log_attention_in`](crate::DecisionModel::log_attention_in),
/// [`appraise_in`](crate::DecisionModel::appraise_in)), the appraisals reuse them instead of
/// allocating their own at every call (the same values and random draws). Create one with
/// `Default`; see [`RolloutScratch`](crate::RolloutScratch) for the type of a decision model's.
pub struct AppraisalScratch<C, M, S: Scalar> {
    /// The contexts of the last appraisal.
    pub(crate) contexts: Vec<C>,
    /// A context's memory samples, each with the random state before its reading: the current
    /// one's and the smallest so far ([`constraint`]).
    drawn: Vec<(M, DecisionRng)>,
    kept_drawn: Vec<(M, DecisionRng)>,
    /// A context's memory samples and readings: the current one's and the largest so far
    /// ([`information_gain`]).
    memories: Vec<M>,
    kept_memories: Vec<M>,
    readings: Vec<f64>,
    kept_readings: Vec<f64>,
    /// [`context_information`]'s buffers, on plain values and in `S`.
    plain: (Vec<S::Plain>, Vec<S::Plain>),
    full: (Vec<S>, Vec<S>),
}

impl<C, M, S: Scalar> Default for AppraisalScratch<C, M, S> {
    fn default() -> Self {
        Self {
            contexts: Vec::new(),
            drawn: Vec::new(),
            kept_drawn: Vec::new(),
            memories: Vec::new(),
            kept_memories: Vec::new(),
            readings: Vec::new(),
            kept_readings: Vec::new(),
            plain: (Vec::new(), Vec::new()),
            full: (Vec::new(), Vec::new()),
        }
    }
}

impl<C, M, S: Scalar> AppraisalScratch<C, M, S> {
    /// `f` on fresh buffers holding the caller's `contexts`, which it gets back filled: the
    /// one-off call of the public appraisals.
    fn lending<R>(contexts: &mut Vec<C>, f: impl FnOnce(&mut Self) -> R) -> R {
        let mut scratch = Self::default();
        std::mem::swap(&mut scratch.contexts, contexts);
        let v = f(&mut scratch);
        std::mem::swap(&mut scratch.contexts, contexts);
        v
    }
}

/// [`constraint`] with its buffers (and contexts) in `scratch`.
pub(crate) fn constraint_in<S: Scalar, const DS: usize, P: PerceptionModel<DS>>(
    params: &AppraisalParams,
    perception: &P,
    z: &SVector<S, DS>,
    rng: &mut DecisionRng,
    scratch: &mut AppraisalScratch<P::Context, P::MemorySample, S>,
) -> S {
    let contexts = &mut scratch.contexts;
    perception.sample_contexts(params.constraint_subsampling, rng, contexts);
    let zv = z.map(|x| x.value());
    if params.constraint_mode == ConstraintMode::Min {
        // Only the smallest context's indicator carries the value and gradient of the minimum:
        // every context is appraised on plain values, its memory samples kept with the random
        // state before each reading, and the smallest one (the first of equals, as
        // `min_by_value`) appraised again with the derivatives from its kept samples and states.
        // Same draws and values as appraising all with them, and no beam is sampled twice.
        let zp: SVector<S::Plain, DS> = zv.map(<S::Plain as From<f64>>::from);
        let (current, kept) = (&mut scratch.drawn, &mut scratch.kept_drawn);
        kept.clear();
        let mut smallest: Option<(f64, usize)> = None;
        for (k, ctx) in contexts.iter().enumerate() {
            current.clear();
            let ic = context_indicator(params, perception, ctx, &zv, &zp, rng, Some(&mut *current))
                .value();
            if smallest.is_none_or(|(v, _)| ic < v) {
                smallest = Some((ic, k));
                std::mem::swap(kept, current);
            }
        }
        return match smallest {
            None => S::one(),
            Some((ic, _)) if !S::CARRIES_DERIVATIVES => S::from(ic),
            Some((_, k)) => {
                let mut ic = S::zero();
                for (mem, before_reading) in kept.iter() {
                    let mut replay = before_reading.clone();
                    ic += perception.sample_constraint_indicator(&contexts[k], mem, z, &mut replay);
                }
                ic * S::from(1.0 / params.g as f64)
            }
        };
    }
    let mut combined: Option<S> = None;
    for ctx in contexts.iter() {
        let ic = context_indicator(params, perception, ctx, &zv, z, rng, None);
        combined = Some(match combined {
            None => ic,
            Some(c) => and(c, ic),
        });
    }
    combined.unwrap_or_else(S::one)
}

/// The indicator `I_c` of one context averaged over its `G` samples, from the random state `rng`
/// is in: memory samples from the plain state `zv`, readings and indicators in the scalar of `z`.
/// With `kept`, each memory sample is appended to it with the random state before its reading,
/// from which the reading can be drawn again.
fn context_indicator<T: Scalar, const DS: usize, P: PerceptionModel<DS>>(
    params: &AppraisalParams,
    perception: &P,
    ctx: &P::Context,
    zv: &SVector<f64, DS>,
    z: &SVector<T, DS>,
    rng: &mut DecisionRng,
    mut kept: Option<&mut Vec<(P::MemorySample, DecisionRng)>>,
) -> T {
    let mut ic = T::zero();
    for _ in 0..params.g {
        let mem = perception.sample_constraint_memory(ctx, zv, rng);
        if let Some(kept) = kept.as_mut() {
            kept.push((mem, rng.clone()));
        }
        ic += perception.sample_constraint_indicator(ctx, &mem, z, rng);
    }
    ic * T::from(1.0 / params.g as f64)
}

/// Accumulated constraints `z_Ac` (Eq. 4): `P(⋀_τ z_c^τ = 1) = ∏_τ P(z_c^τ = 1)`.
#[inline]
pub fn accumulated_constraints<S: Scalar>(constraints: &[S]) -> S {
    appraise_logic::and_all(constraints.iter().copied())
}

/// Whether the gating of Eq. 5-7 lets desirability, progress and information gain through:
/// `P(z_Ac = 1)` is 1 within [`AppraisalParams::gate_tolerance`].
#[inline]
pub fn gate_open(params: &AppraisalParams, p_ac: f64) -> bool {
    p_ac >= 1.0 - params.gate_tolerance
}

/// Information gain `z_ĩ` (AKS idiom), a Lautum-information estimate: for each of
/// `information_gain_subsampling` contexts (drawn by
/// [`PerceptionModel::sample_information_contexts`], uniformly at random in the paper), `N` memory samples `m_n` and `M` prior
/// readings `r_m`, with `ℓ_nm = log p(r_m | m_n, ẑ)`:
/// `info = mean_m max(0, logsumexp_n ℓ_nm − log N − mean_n ℓ_nm)`; then
/// `P(z_i = 1) = 1 − exp(−info_gain_scale_factor · max_context info)`.
pub fn information_gain<S: Scalar, const DS: usize, P: PerceptionModel<DS>>(
    params: &AppraisalParams,
    perception: &P,
    z: &SVector<S, DS>,
    rng: &mut DecisionRng,
    contexts: &mut Vec<P::Context>,
) -> S {
    AppraisalScratch::lending(contexts, |scratch| {
        information_gain_in(params, perception, z, rng, scratch)
    })
}

/// [`information_gain`] with its buffers (and contexts) in `scratch`.
pub(crate) fn information_gain_in<S: Scalar, const DS: usize, P: PerceptionModel<DS>>(
    params: &AppraisalParams,
    perception: &P,
    z: &SVector<S, DS>,
    rng: &mut DecisionRng,
    scratch: &mut AppraisalScratch<P::Context, P::MemorySample, S>,
) -> S {
    let AppraisalScratch {
        contexts,
        memories,
        kept_memories,
        readings,
        kept_readings,
        plain,
        full,
        ..
    } = scratch;
    perception.sample_information_contexts(params.information_gain_subsampling, rng, contexts);
    let zv = z.map(|x| x.value());
    let (n, m) = (params.n, params.m);
    let zp: SVector<S::Plain, DS> = zv.map(<S::Plain as From<f64>>::from);
    // Every context on plain values; the largest (the first of equals) carries the value and the
    // gradient of the maximum: its samples are kept and it alone is computed again in `S`, with no
    // random draw. Same draws and values as computing every context in `S`.
    kept_memories.clear();
    kept_readings.clear();
    // (estimate, context, one_sample) of the largest so far; its samples are the kept ones.
    let mut largest: Option<(f64, usize, bool)> = None;
    for (k, ctx) in contexts.iter().enumerate() {
        memories.clear();
        let one_sample = perception.sample_memories(ctx, &zv, n, rng, memories) && n > 0;
        // The readings take no other random draw between them, so drawing them all first keeps
        // the random stream of drawing each before its likelihoods.
        readings.clear();
        for _ in 0..m {
            readings.push(perception.sample_prior_reading(ctx, rng));
        }
        let info = context_information(
            params, perception, ctx, memories, one_sample, readings, &zp, plain,
        )
        .value();
        if largest.is_none_or(|(v, _, _)| info > v) {
            largest = Some((info, k, one_sample));
            std::mem::swap(kept_memories, memories);
            std::mem::swap(kept_readings, readings);
        }
    }
    let best = match largest {
        None => S::zero(),
        Some((info, _, _)) if !S::CARRIES_DERIVATIVES => S::from(info),
        Some((_, k, one_sample)) => context_information(
            params,
            perception,
            &contexts[k],
            kept_memories,
            one_sample,
            kept_readings,
            z,
            full,
        ),
    };
    S::one() - (-best * S::from(params.info_gain_scale_factor)).exp()
}

/// One context's Lautum-information estimate `mean_m max(0, logsumexp_n ℓ_nm − log N −
/// mean_n ℓ_nm)` from its `N` memory samples (`one_sample`: `N` copies of the first) and `M`
/// readings, in the scalar of `z`; `buffers` are scratch space.
#[allow(clippy::too_many_arguments)]
fn context_information<T: Scalar, const DS: usize, P: PerceptionModel<DS>>(
    params: &AppraisalParams,
    perception: &P,
    ctx: &P::Context,
    memories: &[P::MemorySample],
    one_sample: bool,
    readings: &[f64],
    z: &SVector<T, DS>,
    (ll_by_memory, ll): &mut (Vec<T>, Vec<T>),
) -> T {
    let (n, m) = (params.n, params.m);
    let ln_n = (n as f64).ln();
    // ll_by_memory[j * m + i] = log p(r_i | memory j, z).
    ll_by_memory.clear();
    if one_sample {
        // n copies of one sample: the same likelihoods n times.
        perception.reading_log_likelihoods(readings, ctx, &memories[0], z, ll_by_memory);
        for _ in 1..n {
            ll_by_memory.extend_from_within(0..m);
        }
    } else {
        for mem in memories {
            perception.reading_log_likelihoods(readings, ctx, mem, z, ll_by_memory);
        }
    }
    let mut info = T::zero();
    for i in 0..m {
        ll.clear();
        ll.extend((0..n).map(|j| ll_by_memory[j * m + i]));
        let mut mean = ll.iter().fold(T::zero(), |a, &x| a + x) / T::from(n as f64);
        if params.detached_information_mean {
            mean = T::from(mean.value());
        }
        info += relu(log_sum_exp(ll) - T::from(ln_n) - mean);
    }
    info / T::from(m as f64)
}

/// The expected appraisals of a mechanism's posterior (or one trajectory's appraisals), all
/// evaluated at `τ = T`; desirability, progress and information gain are gated (0 when
/// `P(z_Ac = 1) < 1`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Appraisals {
    /// `P(z_Ac = 1)` over the whole trajectory.
    pub accumulated_constraints: f64,
    /// `P(z_c^T = 1)` at the final state.
    pub constraint: f64,
    /// `P(z_d^T = 1)` (0 without a target).
    pub desirability: f64,
    /// `P(z_p^T = 1)`.
    pub progress: f64,
    /// `P(z_i^T = 1)`.
    pub information_gain: f64,
}

impl Appraisals {
    /// The componentwise mean (all zeros for an empty input).
    pub fn mean<'a, I: IntoIterator<Item = &'a Appraisals>>(items: I) -> Appraisals {
        let mut sum = Appraisals::default();
        let mut k = 0usize;
        for a in items {
            sum.accumulated_constraints += a.accumulated_constraints;
            sum.constraint += a.constraint;
            sum.desirability += a.desirability;
            sum.progress += a.progress;
            sum.information_gain += a.information_gain;
            k += 1;
        }
        if k > 0 {
            let f = 1.0 / k as f64;
            sum.accumulated_constraints *= f;
            sum.constraint *= f;
            sum.desirability *= f;
            sum.progress *= f;
            sum.information_gain *= f;
        }
        sum
    }
}

/// Helper used by [`PlanningModel`] users: a standard-normal vector.
pub fn standard_normal<const D: usize>(rng: &mut DecisionRng) -> SVector<f64, D> {
    use rand_distr::{Distribution, StandardNormal};
    SVector::from_fn(|_, _| StandardNormal.sample(rng))
}

/// The KL baseline target for `distribution` seen from `model`'s current state, with a fresh
/// standard-normal sample from `rng`.
pub fn target_for<const DS: usize, const DA: usize, M: PlanningModel<DS, DA>>(
    model: &M,
    distribution: IsoGaussian<DS>,
    rng: &mut DecisionRng,
) -> Target<DS> {
    Target::new(distribution, &model.current_state(), &standard_normal(rng))
}
