//! The fitted posterior: samples from the guide appraised at `τ = T` (the "deliberate attention
//! evaluation"), the expected appraisals and the action plan, gathered in an [`Evaluation`].

use crate::elbo::draw_state_noise;
use crate::guide::UnitFamily;
use crate::params::GuideParams;
use appraise_idiom::{
    AppraisalScratch, Appraisals, AttentionMechanism, DecisionModel, DecisionRng, PerceptionModel,
    PlanningModel,
};
use nalgebra::SVector;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// The result of one deliberate attention evaluation: the fitted posterior over motor actions of
/// one mechanism and its expected appraisals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation<const DS: usize, const DA: usize> {
    /// The mechanism's name.
    pub mechanism: String,
    /// The expected appraisals: means over the posterior samples, at `τ = T`.
    pub expected: Appraisals,
    /// The action plan: the transformed mean motor action of each horizon step (`[0]` is the one
    /// to execute).
    pub action_plan: Vec<SVector<f64, DA>>,
    /// The mean motor actions `z_a` (unit cube) of each horizon step.
    pub motor_plan: Vec<SVector<f64, DA>>,
    /// The predicted states of every posterior sample.
    pub trajectories: Vec<Vec<SVector<f64, DS>>>,
    /// The appraisals of every posterior sample.
    pub samples: Vec<Appraisals>,
    /// Mixture weights of the fitted guide.
    pub component_weights: Vec<f64>,
    /// The loss of the last optimisation step.
    pub final_loss: f64,
    /// Wall time of the optimisation (inference).
    pub inference_time: Duration,
    /// Wall time of the posterior appraisal.
    pub appraisal_time: Duration,
    /// The fitted guide's unconstrained parameters `φ` (per component, step and action
    /// dimension two, then the `K` mixture logits): what a warm start of the next decision
    /// starts from ([`SviConfig::warm_start`](crate::SviConfig::warm_start)).
    #[serde(default)]
    pub guide: Vec<f64>,
    /// Whether the fit started from a previous guide (warm start) rather than the initial one.
    #[serde(default)]
    pub warm_started: bool,
}

impl<const DS: usize, const DA: usize> Evaluation<DS, DA> {
    /// An evaluation made without inference, for evaluators that are not SVI (scripted ones in
    /// tests, a planner of one's own): `expected` as the one sample, `action_plan` as the motor
    /// and action plan, one mixture component, no trajectories, no guide, zero times.
    pub fn without_inference(
        mechanism: impl Into<String>,
        expected: Appraisals,
        action_plan: Vec<SVector<f64, DA>>,
    ) -> Self {
        Self {
            mechanism: mechanism.into(),
            expected,
            motor_plan: action_plan.clone(),
            action_plan,
            trajectories: Vec::new(),
            samples: vec![expected],
            component_weights: vec![1.0],
            final_loss: 0.0,
            inference_time: Duration::ZERO,
            appraisal_time: Duration::ZERO,
            guide: Vec::new(),
            warm_started: false,
        }
    }
}

/// Samples of the fitted guide `q_φ`, each rolled out and appraised at `τ = T`.
pub(crate) struct Posterior<const DS: usize, const DA: usize> {
    /// The mixture weights `w_k` of `q_φ`.
    pub(crate) weights: Vec<f64>,
    /// `T_delta`.
    horizon: usize,
    /// The mixture component of each sample.
    components: Vec<usize>,
    /// The motor actions `z_a^{1..T}` of each sample.
    plans: Vec<Vec<SVector<f64, DA>>>,
    /// The predicted states of each sample.
    pub(crate) trajectories: Vec<Vec<SVector<f64, DS>>>,
    /// The appraisals of each sample at `τ = T`.
    pub(crate) appraisals: Vec<Appraisals>,
}

impl<const DS: usize, const DA: usize> Posterior<DS, DA> {
    /// `samples` draws of `q_φ` (component, motor actions, start state and transition noise, in
    /// this order per sample), each appraised without gradients.
    pub(crate) fn sample<M, P>(
        decision: &DecisionModel<'_, M, P, DS, DA>,
        mechanism: &dyn AttentionMechanism<DS>,
        family: &dyn UnitFamily,
        phi: &GuideParams,
        samples: usize,
        rng: &mut DecisionRng,
    ) -> Self
    where
        M: PlanningModel<DS, DA>,
        P: PerceptionModel<DS>,
    {
        let current = decision.planning.current_state();
        let weights = phi.mixture_weights();
        let mut posterior = Self {
            horizon: phi.horizon(),
            components: Vec::with_capacity(samples),
            plans: Vec::with_capacity(samples),
            trajectories: Vec::with_capacity(samples),
            appraisals: Vec::with_capacity(samples),
            weights,
        };
        let mut eps = vec![SVector::zeros(); phi.horizon()];
        let mut scratch = AppraisalScratch::default();
        for _ in 0..samples {
            let k = if phi.components() > 1 {
                sample_index(&posterior.weights, rng)
            } else {
                0
            };
            let plan: Vec<SVector<f64, DA>> = (0..phi.horizon())
                .map(|h| SVector::from_fn(|d, _| family.sample_z(phi.unit(k, h * DA + d), rng)))
                .collect();
            let start = draw_state_noise(&current, &mut eps, rng);
            let traj = decision.appraise_in(mechanism, &start, &plan, &eps, rng, &mut scratch);
            posterior.components.push(k);
            posterior.plans.push(plan);
            posterior.appraisals.push(traj.appraisals);
            posterior.trajectories.push(traj.states);
        }
        posterior
    }

    /// The most sampled mixture component (the lowest index among ties).
    fn most_sampled_component(&self) -> usize {
        let mut counts = vec![0usize; self.weights.len()];
        for &k in &self.components {
            counts[k] += 1;
        }
        (0..counts.len())
            .max_by_key(|&k| (counts[k], std::cmp::Reverse(k)))
            .unwrap_or(0)
    }

    /// The motor plan: the mean sampled `z_a^τ` of each step within the most sampled component.
    pub(crate) fn motor_plan(&self) -> Vec<SVector<f64, DA>> {
        let best = self.most_sampled_component();
        let mut motor_plan = vec![SVector::<f64, DA>::zeros(); self.horizon];
        let mut n_best = 0.0;
        for (plan, &k) in self.plans.iter().zip(&self.components) {
            if k == best {
                n_best += 1.0;
                for (m, p) in motor_plan.iter_mut().zip(plan) {
                    *m += p;
                }
            }
        }
        for m in motor_plan.iter_mut() {
            *m /= n_best;
        }
        motor_plan
    }
}

/// Draw a component index from normalised weights.
fn sample_index(weights: &[f64], rng: &mut DecisionRng) -> usize {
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
