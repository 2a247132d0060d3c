//! The SVI executor.

use crate::adam::ClippedAdam;
use crate::config::{SviConfig, SviError};
use crate::guide::{UnitSample, sample_index};
use appraise_idiom::{
    AppraisalScratch, Appraisals, AttentionMechanism, DecisionModel, DecisionRng, Grad, GradExt,
    PerceptionModel, PlanningModel, Scalar, standard_normal,
};
use nalgebra::SVector;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// The largest `horizon × action dimension` the engine differentiates (width of the dual number).
pub const MAX_GRADIENT_WIDTH: usize = 16;

/// Hooks into an SVI run, in the style of argmin's observers: every method has a default.
pub trait SviObserver {
    /// Called after each optimisation step with the loss (negative ELBO estimate) of that step
    /// and the learning rate used.
    fn on_epoch(&mut self, _epoch: usize, _loss: f64, _lr: f64) {}
    /// Called once with the wall time of optimisation and of posterior appraisal.
    fn on_finish(&mut self, _inference: Duration, _appraisal: Duration) {}
}

/// Records the loss of every epoch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LossTrace {
    /// Loss per epoch.
    pub losses: Vec<f64>,
}

impl SviObserver for LossTrace {
    fn on_epoch(&mut self, _epoch: usize, loss: f64, _lr: f64) {
        self.losses.push(loss);
    }
}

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

/// The SVI executor: a consuming builder, configured then run.
///
/// `Svi::new(&decision, &mechanism).epochs(30).lr(0.05).observe(&mut trace).run(&mut rng)`;
/// see the crate example.
#[must_use]
pub struct Svi<'d, 'a, M, P, const DS: usize, const DA: usize> {
    decision: &'d DecisionModel<'a, M, P, DS, DA>,
    mechanism: &'d dyn AttentionMechanism<DS>,
    config: SviConfig,
    observers: Vec<&'d mut dyn SviObserver>,
    warm: Option<&'d [f64]>,
}

impl<'d, 'a, M, P, const DS: usize, const DA: usize> Svi<'d, 'a, M, P, DS, DA>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    /// An executor with the paper's settings ([`SviConfig::paper`]).
    pub fn new(
        decision: &'d DecisionModel<'a, M, P, DS, DA>,
        mechanism: &'d dyn AttentionMechanism<DS>,
    ) -> Self {
        Self {
            decision,
            mechanism,
            config: SviConfig::paper(),
            observers: Vec::new(),
            warm: None,
        }
    }

    /// The previous decision's fitted guide of this mechanism ([`Evaluation::guide`]), for a warm
    /// start under [`SviConfig::warm_start`](crate::SviConfig::warm_start); ignored when that is
    /// `None` or when `guide` does not have this configuration's layout (then the fit starts cold).
    pub fn warm_start_from(mut self, guide: &'d [f64]) -> Self {
        self.warm = Some(guide);
        self
    }

    /// Replace the whole configuration.
    pub fn config(mut self, config: SviConfig) -> Self {
        self.config = config;
        self
    }

    /// Number of optimisation steps.
    pub fn epochs(mut self, epochs: usize) -> Self {
        self.config.epochs = epochs;
        self
    }

    /// Initial learning rate.
    pub fn lr(mut self, lr: f64) -> Self {
        self.config.initial_lr = lr;
        self
    }

    /// Planning horizon `T_delta`.
    pub fn horizon(mut self, horizon: usize) -> Self {
        self.config.horizon = horizon;
        self
    }

    /// Add an observer.
    pub fn observe(mut self, observer: &'d mut dyn SviObserver) -> Self {
        self.observers.push(observer);
        self
    }

    /// Fit the guide and evaluate its posterior.
    pub fn run(mut self, rng: &mut DecisionRng) -> Result<Evaluation<DS, DA>, SviError> {
        self.config.validate(DA)?;
        let width = self.config.horizon * DA;
        Ok(match width {
            0..=2 => self.fit::<2>(rng),
            3..=4 => self.fit::<4>(rng),
            5..=8 => self.fit::<8>(rng),
            _ => self.fit::<16>(rng),
        })
    }

    fn fit<const N: usize>(&mut self, rng: &mut DecisionRng) -> Evaluation<DS, DA> {
        let cfg = &self.config;
        let family = cfg.guide.family();
        let (h_len, k_len) = (cfg.horizon, cfg.mixture_components);
        let per_component = h_len * DA;
        let mut theta: Vec<f64> = Vec::with_capacity(2 * k_len * per_component + k_len);
        for _ in 0..k_len * per_component {
            theta.extend_from_slice(&family.init());
        }
        let logits_at = 2 * k_len * per_component;
        theta.extend(std::iter::repeat_n(0.0, k_len));
        if k_len > 1 {
            // Break the symmetry between components: spread their initial means a little.
            for k in 0..k_len {
                for j in 0..per_component {
                    let off = 0.05
                        * ((k as f64 + 0.5) / k_len as f64 - 0.5)
                        * ((j % 2) as f64 * 2.0 - 1.0);
                    let i = 2 * (k * per_component + j);
                    theta[i] += off;
                    theta[i + 1] -= off;
                }
            }
        }
        let mut epochs = cfg.epochs;
        let mut warm_started = false;
        if let (Some(ws), Some(prev)) = (cfg.warm_start, self.warm)
            && prev.len() == theta.len()
        {
            // Shift by the executed step: step h starts from the previous step h + 1, the last
            // one from the previous last.
            for k in 0..k_len {
                for h in 0..h_len {
                    let from = (h + 1).min(h_len - 1);
                    for d in 0..DA {
                        let i = 2 * (k * per_component + h * DA + d);
                        let src = 2 * (k * per_component + from * DA + d);
                        let unit = [prev[src], prev[src + 1]];
                        let unit = if ws.reset_concentration {
                            cfg.guide.recentred(unit)
                        } else {
                            unit
                        };
                        theta[i] = unit[0];
                        theta[i + 1] = unit[1];
                    }
                }
            }
            theta[logits_at..].copy_from_slice(&prev[logits_at..]);
            epochs = ws.epochs;
            warm_started = true;
        }
        let lrd = cfg.gamma.powf(1.0 / epochs.max(1) as f64);
        let mut adam = ClippedAdam::new(
            theta.len(),
            cfg.initial_lr,
            lrd,
            cfg.clip,
            cfg.beta1,
            cfg.beta2,
        )
        .decaying_before_update(cfg.decay_before_update);
        let current = self.decision.planning.current_state();
        let mut grad = vec![0.0; theta.len()];
        let mut samples: Vec<UnitSample> = vec![
            UnitSample {
                z: 0.5,
                dz: [0.0; 2]
            };
            per_component
        ];
        let mut z_a: Vec<SVector<Grad<N>, DA>> =
            vec![SVector::from_element(Grad::<N>::constant(0.5)); h_len];
        let mut eps: Vec<SVector<f64, DS>> = vec![SVector::zeros(); h_len];
        let mut comp_loss = vec![0.0; k_len];
        let mut final_loss = f64::NAN;

        let mut lqs: Vec<crate::guide::UnitLogProb> = vec![
            crate::guide::UnitLogProb {
                value: 0.0,
                d_theta: [0.0; 2],
                d_z: 0.0
            };
            per_component
        ];
        let mut weights = Vec::with_capacity(k_len);
        // The appraisals' buffers, shared by every rollout of the fit.
        let mut scratch = AppraisalScratch::default();
        let t0 = Instant::now();
        for epoch in 0..epochs {
            let start = current.reparameterise(&standard_normal(rng));
            for e in eps.iter_mut() {
                *e = standard_normal(rng);
            }
            softmax_into(&theta[logits_at..], &mut weights);
            grad.iter_mut().for_each(|g| *g = 0.0);
            for k in 0..k_len {
                let base = k * per_component;
                for j in 0..per_component {
                    let i = 2 * (base + j);
                    (samples[j], lqs[j]) =
                        family.sample_with_log_prob([theta[i], theta[i + 1]], rng);
                    z_a[j / DA][j % DA] = Grad::<N>::variable(samples[j].z, j);
                }
                let mut log_att = self.decision.log_attention_in(
                    self.mechanism,
                    &start,
                    &z_a,
                    &eps,
                    rng,
                    &mut scratch,
                );
                for a in &z_a {
                    log_att += self.decision.planning.motor_prior_log_prob(a);
                }
                let g_att = log_att.gradient();
                let mut loss = -log_att.value();
                let w = weights[k];
                for j in 0..per_component {
                    let i = 2 * (base + j);
                    let lq = lqs[j];
                    loss += lq.value;
                    let g_z = -g_att[j] + lq.d_z;
                    for p in 0..2 {
                        grad[i + p] = w * (g_z * samples[j].dz[p] + lq.d_theta[p]);
                    }
                }
                comp_loss[k] = loss + w.max(1e-300).ln();
            }
            let total: f64 = weights.iter().zip(&comp_loss).map(|(w, l)| w * l).sum();
            if k_len > 1 {
                for k in 0..k_len {
                    grad[logits_at + k] = weights[k] * (comp_loss[k] - total);
                }
            }
            let lr = adam.lr();
            adam.step(&mut theta, &grad);
            final_loss = total;
            for o in self.observers.iter_mut() {
                o.on_epoch(epoch, total, lr);
            }
        }
        let inference_time = t0.elapsed();

        // Posterior evaluation without gradients.
        let t1 = Instant::now();
        let weights = softmax(&theta[logits_at..]);
        let n_post = cfg.posterior_samples;
        let mut components = Vec::with_capacity(n_post);
        let mut plans: Vec<Vec<SVector<f64, DA>>> = Vec::with_capacity(n_post);
        let mut trajectories = Vec::with_capacity(n_post);
        let mut sample_appraisals = Vec::with_capacity(n_post);
        let mut posterior_scratch = AppraisalScratch::default();
        for _ in 0..n_post {
            let k = if k_len > 1 {
                sample_index(&weights, rng)
            } else {
                0
            };
            let plan: Vec<SVector<f64, DA>> = (0..h_len)
                .map(|h| {
                    SVector::from_fn(|d, _| {
                        let i = 2 * (k * per_component + h * DA + d);
                        family.sample_z([theta[i], theta[i + 1]], rng)
                    })
                })
                .collect();
            let start = current.reparameterise(&standard_normal(rng));
            for e in eps.iter_mut() {
                *e = standard_normal(rng);
            }
            let traj = self.decision.appraise_in(
                self.mechanism,
                &start,
                &plan,
                &eps,
                rng,
                &mut posterior_scratch,
            );
            components.push(k);
            plans.push(plan);
            sample_appraisals.push(traj.appraisals);
            trajectories.push(traj.states);
        }
        let mut counts = vec![0usize; k_len];
        for &k in &components {
            counts[k] += 1;
        }
        let best = (0..k_len)
            .max_by_key(|&k| (counts[k], std::cmp::Reverse(k)))
            .unwrap_or(0);
        let mut motor_plan = vec![SVector::<f64, DA>::zeros(); h_len];
        let mut n_best = 0.0;
        for (plan, &k) in plans.iter().zip(&components) {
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
        let action_plan = motor_plan
            .iter()
            .map(|m| self.decision.planning.transform(m))
            .collect();
        let appraisal_time = t1.elapsed();
        for o in self.observers.iter_mut() {
            o.on_finish(inference_time, appraisal_time);
        }
        Evaluation {
            mechanism: self.mechanism.name().to_string(),
            expected: Appraisals::mean(&sample_appraisals),
            action_plan,
            motor_plan,
            trajectories,
            samples: sample_appraisals,
            component_weights: weights,
            final_loss,
            inference_time,
            appraisal_time,
            guide: theta,
            warm_started,
        }
    }
}

fn softmax(logits: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(logits.len());
    softmax_into(logits, &mut out);
    out
}

/// [`softmax`] into `out` (cleared first), reusing its allocation.
fn softmax_into(logits: &[f64], out: &mut Vec<f64>) {
    let m = logits.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    out.clear();
    out.extend(logits.iter().map(|l| (l - m).exp()));
    let s: f64 = out.iter().sum();
    out.iter_mut().for_each(|x| *x /= s);
}

/// Run SVI for one mechanism on one decision model with `config` and evaluate its posterior.
pub fn evaluate<M, P, const DS: usize, const DA: usize>(
    decision: &DecisionModel<'_, M, P, DS, DA>,
    mechanism: &dyn AttentionMechanism<DS>,
    config: &SviConfig,
    rng: &mut DecisionRng,
) -> Result<Evaluation<DS, DA>, SviError>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    Svi::new(decision, mechanism)
        .config(config.clone())
        .run(rng)
}

/// [`evaluate`] with a warm start from `warm`, the previous decision's fitted guide of the same
/// mechanism ([`Evaluation::guide`]), when `config.warm_start` is set (see
/// [`WarmStart`](crate::WarmStart)); `None` starts cold.
pub fn evaluate_warm<M, P, const DS: usize, const DA: usize>(
    decision: &DecisionModel<'_, M, P, DS, DA>,
    mechanism: &dyn AttentionMechanism<DS>,
    config: &SviConfig,
    warm: Option<&[f64]>,
    rng: &mut DecisionRng,
) -> Result<Evaluation<DS, DA>, SviError>
where
    M: PlanningModel<DS, DA>,
    P: PerceptionModel<DS>,
{
    let svi = Svi::new(decision, mechanism).config(config.clone());
    match warm {
        Some(g) => svi.warm_start_from(g).run(rng),
        None => svi.run(rng),
    }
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
    let mut la = decision.log_attention(mechanism, start, &duals, eps, rng);
    for a in &duals {
        la += decision.planning.motor_prior_log_prob(a);
    }
    let g = la.gradient();
    Ok((
        -la.value(),
        g[..z_a.len() * DA].iter().map(|x| -x).collect(),
    ))
}
