//! Eq. 3's objective: the one-particle estimate of the negative ELBO of
//! `q_φ(Z_Mb) ≈ p(Z_Mb | x_A = 1)` and its exact gradient in `φ`.
//!
//! With the guide `q_φ(z_a^{1..T}, k) = w_k Π_τ q_φk(z_a^τ)` (mixture index `k` enumerated
//! exactly) and the states `z_s` drawn from the model's own transition (so their terms cancel),
//! the loss is
//!
//! `L(φ) = Σ_k w_k (L_k + log w_k)`, `L_k = −Σ_τ log P(x_A^τ = 1 | z^τ) − Σ_τ log p(z_a^τ) +
//! Σ_τ log q_φk(z_a^τ)` at one reparameterised sample `z_a ~ q_φk`,
//!
//! i.e. `−ELBO`. Its gradient chains the forward-mode derivative `∂L_k/∂z_a` (dual numbers in
//! the motor actions) with the guide's `∂z_a/∂θ` ([`UnitSample::dz`]).

use crate::config::SviError;
use crate::engine::MAX_GRADIENT_WIDTH;
use crate::guide::{UnitFamily, UnitLogProb, UnitSample};
use crate::params::GuideParams;
use appraise_idiom::{
    AppraisalScratch, AttentionMechanism, DecisionModel, DecisionRng, Grad, GradExt, IsoGaussian,
    PerceptionModel, PlanningModel, RolloutScratch, Scalar, standard_normal,
};
use nalgebra::SVector;

/// `Σ_τ log P(x_A^τ = 1) + Σ_τ log p(z_a^τ)`: the log likelihood of the attention observation
/// along one rollout of the motor actions `z_a` (from `start`, with transition noise `eps`)
/// plus the motor prior.
fn log_attention_and_prior<S, M, P, const DS: usize, const DA: usize>(
    decision: &DecisionModel<'_, M, P, DS, DA>,
    mechanism: &dyn AttentionMechanism<DS>,
    start: &SVector<f64, DS>,
    z_a: &[SVector<S, DA>],
    eps: &[SVector<f64, DS>],
    rng: &mut DecisionRng,
    scratch: &mut RolloutScratch<S, P, DS>,
) -> S
where
    S: Scalar,
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    let mut log_att = decision.log_attention_in(mechanism, start, z_a, eps, rng, scratch);
    for a in z_a {
        log_att += decision.planning.motor_prior_log_prob(a);
    }
    log_att
}

/// The state part of one sample of the guide: the start state `z_s^t ~ p(z_s^t)`
/// (reparameterised from `current`) and one transition noise per step into `eps`.
pub(crate) fn draw_state_noise<const DS: usize>(
    current: &IsoGaussian<DS>,
    eps: &mut [SVector<f64, DS>],
    rng: &mut DecisionRng,
) -> SVector<f64, DS> {
    let start = current.reparameterise(&standard_normal(rng));
    for e in eps.iter_mut() {
        *e = standard_normal(rng);
    }
    start
}

/// The one-particle negative ELBO of one decision model and mechanism, with the buffers every
/// epoch of a fit shares; `N` is the width of the dual numbers (at least `T_delta × DA`).
pub(crate) struct NegativeElbo<'e, 'a, M, P, const N: usize, const DS: usize, const DA: usize>
where
    P: PerceptionModel<DS>,
{
    decision: &'e DecisionModel<'a, M, P, DS, DA>,
    mechanism: &'e dyn AttentionMechanism<DS>,
    family: &'e dyn UnitFamily,
    /// `p(z_s^t)`, the current state.
    current: IsoGaussian<DS>,
    /// Per unit of the component at hand, its sample `z_a^τ[d]` and `log q` there.
    units: Vec<(UnitSample, UnitLogProb)>,
    z_a: Vec<SVector<Grad<N>, DA>>,
    eps: Vec<SVector<f64, DS>>,
    weights: Vec<f64>,
    component_loss: Vec<f64>,
    /// The appraisals' buffers, shared by every rollout of the fit.
    scratch: RolloutScratch<Grad<N>, P, DS>,
}

impl<'e, 'a, M, P, const N: usize, const DS: usize, const DA: usize>
    NegativeElbo<'e, 'a, M, P, N, DS, DA>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    /// The objective for guides of `layout`'s shape.
    pub(crate) fn new(
        decision: &'e DecisionModel<'a, M, P, DS, DA>,
        mechanism: &'e dyn AttentionMechanism<DS>,
        family: &'e dyn UnitFamily,
        layout: &GuideParams,
    ) -> Self {
        Self {
            decision,
            mechanism,
            family,
            current: decision.planning.current_state(),
            units: vec![Default::default(); layout.units_per_component()],
            z_a: vec![SVector::from_element(Grad::<N>::constant(0.5)); layout.horizon()],
            eps: vec![SVector::zeros(); layout.horizon()],
            weights: Vec::with_capacity(layout.components()),
            component_loss: vec![0.0; layout.components()],
            scratch: AppraisalScratch::default(),
        }
    }

    /// `L(φ)` at one particle (one state noise shared by the components, one motor sample per
    /// component), with `∂L/∂φ` into `grad`.
    pub(crate) fn estimate(
        &mut self,
        phi: &GuideParams,
        grad: &mut GuideParams,
        rng: &mut DecisionRng,
    ) -> f64 {
        let start = draw_state_noise(&self.current, &mut self.eps, rng);
        phi.mixture_weights_into(&mut self.weights);
        grad.as_mut_slice().iter_mut().for_each(|g| *g = 0.0);
        for k in 0..phi.components() {
            let w = self.weights[k];
            self.component_loss[k] =
                self.component(phi, k, w, &start, grad, rng) + w.max(1e-300).ln();
        }
        mixture_loss(&self.weights, &self.component_loss, grad.logits_mut())
    }

    /// `L_k`, the loss of component `k` at one motor sample `z_a ~ q_φk`, with
    /// `w_k ∂L_k/∂θ_k = w_k ((−∂ log P/∂z_a + ∂ log q/∂z_a) ∂z_a/∂θ + ∂ log q/∂θ)` into `grad`'s
    /// units of `k`.
    fn component(
        &mut self,
        phi: &GuideParams,
        k: usize,
        w: f64,
        start: &SVector<f64, DS>,
        grad: &mut GuideParams,
        rng: &mut DecisionRng,
    ) -> f64 {
        for j in 0..phi.units_per_component() {
            self.units[j] = self.family.sample_with_log_prob(phi.unit(k, j), rng);
            self.z_a[j / DA][j % DA] = Grad::<N>::variable(self.units[j].0.z, j);
        }
        let log_att = log_attention_and_prior(
            self.decision,
            self.mechanism,
            start,
            &self.z_a,
            &self.eps,
            rng,
            &mut self.scratch,
        );
        let g_att = log_att.gradient();
        let mut loss = -log_att.value();
        for (j, (sample, lq)) in self.units.iter().enumerate() {
            loss += lq.value;
            let g_z = -g_att[j] + lq.d_z;
            let [d0, d1] = sample.dz;
            let g_theta = [
                w * (g_z * d0 + lq.d_theta[0]),
                w * (g_z * d1 + lq.d_theta[1]),
            ];
            grad.set_unit(k, j, g_theta);
        }
        loss
    }
}

/// `L = Σ_k w_k (L_k + log w_k)` over the exactly enumerated mixture index, with
/// `∂L/∂logit_k = w_k (L_k + log w_k − L)` into `grad_logits` (left alone for one component).
fn mixture_loss(weights: &[f64], component_loss: &[f64], grad_logits: &mut [f64]) -> f64 {
    let total: f64 = weights.iter().zip(component_loss).map(|(w, l)| w * l).sum();
    if weights.len() > 1 {
        for k in 0..weights.len() {
            grad_logits[k] = weights[k] * (component_loss[k] - total);
        }
    }
    total
}

/// The loss `−Σ_τ log P(x_A^τ = 1) − Σ log p(z_a)` of one rollout and its gradient with respect to
/// the motor actions (flattened step-major), for gradient checks and custom optimisers. More than
/// [`MAX_GRADIENT_WIDTH`] action components, or not one noise vector per step, is an error.
pub fn attention_loss_gradient<M, P, const DS: usize, const DA: usize>(
    decision: &DecisionModel<'_, M, P, DS, DA>,
    mechanism: &dyn AttentionMechanism<DS>,
    start: &SVector<f64, DS>,
    z_a: &[SVector<f64, DA>],
    eps: &[SVector<f64, DS>],
    rng: &mut DecisionRng,
) -> Result<(f64, Vec<f64>), SviError>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    if z_a.len() * DA > MAX_GRADIENT_WIDTH {
        return Err(SviError::InvalidParameter {
            field: "z_a",
            reason: format!(
                "{} action components exceed the gradient width {MAX_GRADIENT_WIDTH}",
                z_a.len() * DA
            ),
        });
    }
    if eps.len() != z_a.len() {
        return Err(SviError::InvalidParameter {
            field: "eps",
            reason: format!("{} noise vectors for {} steps", eps.len(), z_a.len()),
        });
    }
    let duals: Vec<SVector<Grad<MAX_GRADIENT_WIDTH>, DA>> = z_a
        .iter()
        .enumerate()
        .map(|(h, a)| {
            SVector::from_fn(|d, _| Grad::<MAX_GRADIENT_WIDTH>::variable(a[d], h * DA + d))
        })
        .collect();
    let la = log_attention_and_prior(
        decision,
        mechanism,
        start,
        &duals,
        eps,
        rng,
        &mut AppraisalScratch::default(),
    );
    let g = la.gradient();
    Ok((
        -la.value(),
        g[..z_a.len() * DA].iter().map(|x| -x).collect(),
    ))
}
