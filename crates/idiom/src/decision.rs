//! The decision model of one decision: rollouts of a motor plan, appraised step by step, scored
//! by an attention mechanism.

use crate::appraisal::{
    AppraisalScratch, Appraisals, Target, constraint_in, desirability, distance_desirability,
    gate_open, goal_desirability, information_gain_in, progress,
};
use crate::mechanism::{AttentionMechanism, Phi};
use crate::model::{PerceptionModel, PlanningModel};
use crate::params::AppraisalParams;
use crate::rng::DecisionRng;
use crate::state::IsoGaussian;
use appraise_logic::{Scalar, and, not, or};
use nalgebra::SVector;

/// Everything one decision is conditioned on: the planning and perception models, the appraisal
/// parameters and the remembered past states `Z_WM\b^{t−}` (most recent first, the current state
/// excluded).
pub struct DecisionModel<'a, M, P, const DS: usize, const DA: usize> {
    /// The application's planning model.
    pub planning: &'a M,
    /// The application's perceptual model.
    pub perception: &'a P,
    /// Appraisal parameters.
    pub params: &'a AppraisalParams,
    /// Past state distributions, most recent first.
    pub past_states: &'a [IsoGaussian<DS>],
}

impl<M, P, const DS: usize, const DA: usize> Clone for DecisionModel<'_, M, P, DS, DA> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M, P, const DS: usize, const DA: usize> Copy for DecisionModel<'_, M, P, DS, DA> {}

/// The appraisal buffers of a rollout of perception `P`, in scalar `S`.
pub type RolloutScratch<S, P, const DS: usize> = AppraisalScratch<
    <P as PerceptionModel<DS>>::Context,
    <P as PerceptionModel<DS>>::MemorySample,
    S,
>;

/// The appraisals at one step of a rollout, computed lazily and cached.
struct StepAppraiser<'m, 'a, S: Scalar, M, P: PerceptionModel<DS>, const DS: usize, const DA: usize>
{
    model: &'m DecisionModel<'a, M, P, DS, DA>,
    target: Option<&'m Target<DS>>,
    z: SVector<S, DS>,
    log_p_tau: S,
    p_c: S,
    p_ac: S,
    progress: Option<S>,
    information_gain: Option<S>,
    desirability: Option<S>,
}

impl<S, M, P, const DS: usize, const DA: usize> StepAppraiser<'_, '_, S, M, P, DS, DA>
where
    S: Scalar,
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    fn progress(&mut self) -> S {
        if let Some(v) = self.progress {
            return v;
        }
        let v = progress(
            self.model.params,
            &self.z,
            self.log_p_tau,
            self.model.past_states,
        );
        self.progress = Some(v);
        v
    }

    fn information_gain(&mut self, rng: &mut DecisionRng, ctx: &mut RolloutScratch<S, P, DS>) -> S {
        if let Some(v) = self.information_gain {
            return v;
        }
        let v = information_gain_in(self.model.params, self.model.perception, &self.z, rng, ctx);
        self.information_gain = Some(v);
        v
    }

    fn desirability(&mut self) -> S {
        if let Some(v) = self.desirability {
            return v;
        }
        let v = match self.target {
            Some(t) if t.on_goal_distance => match self.model.planning.goal_distance(&self.z) {
                Some(d) => distance_desirability(self.model.params, d, t),
                // A model without a distance: the straight line (the same estimate).
                None => goal_desirability(self.model.params, &self.z, t),
            },
            Some(t) if t.on_goal_coordinates => {
                let y = self.model.planning.goal_coordinates(&self.z);
                goal_desirability(self.model.params, &y, t)
            }
            Some(t) => desirability(self.model.params, &self.z, self.log_p_tau, t),
            None => S::zero(),
        };
        self.desirability = Some(v);
        v
    }

    /// `log P(Φ)`, evaluated in log space through conjunctions and gates (`log ∏ p = Σ log p`),
    /// so the floor [`safe_ln`] applies per factor: one factor underflowing to 0 (e.g. no
    /// information in reach) does not erase the gradient of the others.
    fn eval_log(
        &mut self,
        phi: &Phi,
        rng: &mut DecisionRng,
        ctx: &mut RolloutScratch<S, P, DS>,
    ) -> S {
        match phi {
            Phi::And(v) => {
                let mut acc = S::zero();
                for p in v {
                    acc += self.eval_log(p, rng, ctx);
                }
                acc
            }
            Phi::Gated(p) => {
                if gate_open(self.model.params, self.p_ac.value()) {
                    self.eval_log(p, rng, ctx)
                } else {
                    self.model.params.ln_prob(self.p_ac)
                }
            }
            other => {
                let p = self.eval(other, rng, ctx);
                self.model.params.ln_prob(p)
            }
        }
    }

    fn eval(&mut self, phi: &Phi, rng: &mut DecisionRng, ctx: &mut RolloutScratch<S, P, DS>) -> S {
        match phi {
            Phi::AccumulatedConstraints => self.p_ac,
            Phi::Constraint if self.model.params.aks_accumulated_constraints => self.p_ac,
            Phi::Constraint => self.p_c,
            Phi::Progress => self.progress(),
            Phi::InformationGain => self.information_gain(rng, ctx),
            Phi::Desirability => self.desirability(),
            Phi::Constant(c) => S::from(*c),
            Phi::User(name) => self
                .model
                .planning
                .user_appraisal(name, &self.z, self.target)
                .unwrap_or_else(|| {
                    panic!("unknown user appraisal `{name}` (DecisionModel::check reports it)")
                }),
            Phi::And(v) => {
                let mut acc = S::one();
                for p in v {
                    acc = and(acc, self.eval(p, rng, ctx));
                }
                acc
            }
            Phi::Or(v) => {
                let mut acc = S::zero();
                for p in v {
                    acc = or(acc, self.eval(p, rng, ctx));
                }
                acc
            }
            Phi::Not(p) => not(self.eval(p, rng, ctx)),
            Phi::Gated(p) => {
                if gate_open(self.model.params, self.p_ac.value()) {
                    self.eval(p, rng, ctx)
                } else {
                    self.p_ac
                }
            }
        }
    }
}

/// A mechanism reads a user appraisal ([`Phi::User`]) the planning model does not know.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "mechanism `{mechanism}` reads the user appraisal `{appraisal}`, which the planning model does not provide (PlanningModel::user_appraisal)"
)]
pub struct UnknownAppraisal {
    /// The mechanism's name.
    pub mechanism: String,
    /// The unknown appraisal's name.
    pub appraisal: String,
}

/// One rollout appraised at its last step `τ = T` (posterior evaluation).
#[derive(Clone, Debug, PartialEq)]
pub struct AppraisedTrajectory<const DS: usize> {
    /// The gated appraisals at `T`.
    pub appraisals: Appraisals,
    /// The predicted states `z_s^{t+1} .. z_s^T`.
    pub states: Vec<SVector<f64, DS>>,
}

impl<'a, M, P, const DS: usize, const DA: usize> DecisionModel<'a, M, P, DS, DA>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    /// Check that `mechanism` can be evaluated on this model: every [`Phi::User`] appraisal its
    /// formulas read is one the planning model knows ([`PlanningModel::user_appraisal`] answers
    /// at the current state). Evaluating a mechanism that fails the check panics.
    pub fn check(&self, mechanism: &dyn AttentionMechanism<DS>) -> Result<(), UnknownAppraisal> {
        let at = self.planning.current_state().mean;
        let mut missing = None;
        for phi in [mechanism.intermediate(), mechanism.last()] {
            phi.visit_user(&mut |name| {
                if missing.is_none()
                    && self
                        .planning
                        .user_appraisal::<f64>(name, &at, None)
                        .is_none()
                {
                    missing = Some(name.to_string());
                }
            });
        }
        match missing {
            None => Ok(()),
            Some(appraisal) => Err(UnknownAppraisal {
                mechanism: mechanism.name().to_string(),
                appraisal,
            }),
        }
    }

    /// `Σ_{τ=t+1}^{T} log P(x_A^τ = 1)` for one rollout: the model's attention term of the ELBO.
    ///
    /// `start` is a sample of `z_s^t`, `z_a[k]` the motor action taken at `t+k`, `eps[k]` the
    /// standard-normal transition noise of step `t+k+1`. `Φ(τ)` of `mechanism` is
    /// [`intermediate`](AttentionMechanism::intermediate) for `τ < T` and
    /// [`last`](AttentionMechanism::last) at `τ = T`.
    ///
    /// # Panics
    ///
    /// If `z_a` and `eps` differ in length (one transition noise per motor action).
    pub fn log_attention<S: Scalar>(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        start: &SVector<f64, DS>,
        z_a: &[SVector<S, DA>],
        eps: &[SVector<f64, DS>],
        rng: &mut DecisionRng,
    ) -> S {
        let mut scratch = AppraisalScratch::default();
        self.log_attention_in(mechanism, start, z_a, eps, rng, &mut scratch)
    }

    /// [`log_attention`](Self::log_attention) with the appraisals' buffers in `scratch`: one
    /// scratch passed to every rollout of a fit allocates them once (the same value and random
    /// draws).
    pub fn log_attention_in<S: Scalar>(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        start: &SVector<f64, DS>,
        z_a: &[SVector<S, DA>],
        eps: &[SVector<f64, DS>],
        rng: &mut DecisionRng,
        scratch: &mut RolloutScratch<S, P, DS>,
    ) -> S {
        let mut total = S::zero();
        let table2_or = self.params.table2_or.then(|| mechanism.last().table2_or());
        self.rollout(
            mechanism,
            start,
            z_a,
            eps,
            rng,
            scratch,
            |step, last, rng, ctx| {
                let phi = match (last, &table2_or) {
                    (true, Some(or)) => or,
                    (true, None) => mechanism.last(),
                    (false, _) => mechanism.intermediate(),
                };
                total += if self.params.log_space_conjunctions {
                    step.eval_log(phi, rng, ctx)
                } else {
                    self.params.ln_prob(step.eval(phi, rng, ctx))
                };
            },
        );
        total
    }

    /// The appraisals of one rollout at `τ = T`, gated as in Eq. 5-7 (desirability, progress and
    /// information gain are 0 when `P(z_Ac = 1) < 1`), and its predicted states.
    ///
    /// # Panics
    ///
    /// If `z_a` and `eps` differ in length.
    pub fn appraise(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        start: &SVector<f64, DS>,
        z_a: &[SVector<f64, DA>],
        eps: &[SVector<f64, DS>],
        rng: &mut DecisionRng,
    ) -> AppraisedTrajectory<DS> {
        let mut scratch = AppraisalScratch::default();
        self.appraise_in(mechanism, start, z_a, eps, rng, &mut scratch)
    }

    /// [`appraise`](Self::appraise) with the appraisals' buffers in `scratch` (see
    /// [`log_attention_in`](Self::log_attention_in)).
    pub fn appraise_in(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        start: &SVector<f64, DS>,
        z_a: &[SVector<f64, DA>],
        eps: &[SVector<f64, DS>],
        rng: &mut DecisionRng,
        scratch: &mut RolloutScratch<f64, P, DS>,
    ) -> AppraisedTrajectory<DS> {
        let mut out = Appraisals::default();
        let mut states = Vec::with_capacity(z_a.len());
        self.rollout(
            mechanism,
            start,
            z_a,
            eps,
            rng,
            scratch,
            |step, last, rng, ctx| {
                states.push(step.z);
                if !last {
                    return;
                }
                out.accumulated_constraints = step.p_ac;
                out.constraint = step.p_c;
                if gate_open(self.params, step.p_ac) {
                    out.desirability = step.desirability();
                    out.progress = step.progress();
                    out.information_gain = step.information_gain(rng, ctx);
                }
            },
        );
        AppraisedTrajectory {
            appraisals: out,
            states,
        }
    }

    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    fn rollout<S: Scalar>(
        &self,
        mechanism: &dyn AttentionMechanism<DS>,
        start: &SVector<f64, DS>,
        z_a: &[SVector<S, DA>],
        eps: &[SVector<f64, DS>],
        rng: &mut DecisionRng,
        ctx: &mut RolloutScratch<S, P, DS>,
        mut visit: impl FnMut(
            &mut StepAppraiser<'_, 'a, S, M, P, DS, DA>,
            bool,
            &mut DecisionRng,
            &mut RolloutScratch<S, P, DS>,
        ),
    ) {
        assert_eq!(
            z_a.len(),
            eps.len(),
            "one transition noise per motor action"
        );
        let space = self.planning.current_state().space;
        let mut prev: SVector<S, DS> = start.map(S::from);
        let mut p_ac = S::one();
        let horizon = z_a.len();
        // One predicted step: the state, its transition log-density and its constraint.
        let predict = |prev: &SVector<S, DS>,
                       a: &SVector<S, DA>,
                       e: &SVector<f64, DS>,
                       rng: &mut DecisionRng,
                       ctx: &mut RolloutScratch<S, P, DS>| {
            let z = self.planning.transition(prev, a, e);
            let log_p_tau = self.planning.transition_log_prob(&z, prev, a);
            let mut p_c = constraint_in(self.params, self.perception, &z, rng, ctx);
            let parts = self.params.constraint_midpoints + 1;
            for j in 1..parts {
                let f = S::from(j as f64 / parts as f64);
                let mid = if space.is_euclidean() {
                    *prev + (z - *prev) * f
                } else {
                    space.wrap(&(*prev + space.difference(&z, prev) * f))
                };
                p_c = and(
                    p_c,
                    constraint_in(self.params, self.perception, &mid, rng, ctx),
                );
            }
            (z, log_p_tau, p_c)
        };
        // Corrections 4: every step sees the constraint accumulated over the whole horizon, so
        // the horizon is predicted first.
        let ahead: Vec<(SVector<S, DS>, S, S)> = if self.params.accumulate_to_horizon {
            let mut out = Vec::with_capacity(horizon);
            let mut p = prev;
            for (a, e) in z_a.iter().zip(eps) {
                let step = predict(&p, a, e, rng, ctx);
                p = step.0;
                out.push(step);
            }
            out
        } else {
            Vec::new()
        };
        let p_ac_horizon = ahead.iter().fold(S::one(), |acc, s| and(acc, s.2));
        for (k, (a, e)) in z_a.iter().zip(eps).enumerate() {
            let (z, log_p_tau, p_c) = match ahead.get(k) {
                Some(&s) => s,
                None => predict(&prev, a, e, rng, ctx),
            };
            p_ac = if ahead.is_empty() {
                and(p_ac, p_c)
            } else {
                p_ac_horizon
            };
            let mut step = StepAppraiser {
                model: self,
                target: mechanism.target(),
                z,
                log_p_tau,
                p_c,
                p_ac,
                progress: None,
                information_gain: None,
                desirability: None,
            };
            visit(&mut step, k + 1 == horizon, rng, ctx);
            prev = z;
        }
    }
}
