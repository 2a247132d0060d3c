//! The SVI executor: the consuming builder [`Svi`], its observers and its loop.

use crate::adam::ClippedAdam;
use crate::config::{SviConfig, SviError};
use crate::elbo::NegativeElbo;
use crate::guide::UnitFamily;
use crate::params::GuideParams;
use crate::posterior::{Evaluation, Posterior};
use appraise_idiom::{
    Appraisals, AttentionMechanism, DecisionModel, DecisionRng, PerceptionModel, PlanningModel,
};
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
    deadline: Option<Instant>,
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
            deadline: None,
        }
    }

    /// The previous decision's fitted guide of this mechanism ([`Evaluation::guide`]), for a warm
    /// start under [`SviConfig::warm_start`](crate::SviConfig::warm_start); ignored when that is
    /// `None` or when `guide` does not have this configuration's layout (then the fit starts cold).
    pub fn warm_start_from(mut self, guide: &'d [f64]) -> Self {
        self.warm = Some(guide);
        self
    }

    /// Anytime inference: stop optimising at the wall-clock `deadline` (checked before every
    /// epoch) and evaluate the guide reached so far, the latest iterate (the per-epoch losses
    /// are one-sample estimates, so the lowest of them would mostly pick noise). Without a
    /// deadline (the default) every epoch runs, and a deadline that is never reached changes
    /// nothing: the run is the same bit for bit. A deadline already passed runs no epoch and
    /// evaluates the initial (or warm) guide.
    pub fn deadline(mut self, deadline: Instant) -> Self {
        self.deadline = Some(deadline);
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

    /// The fit: the initial guide (cold or warm), the optimisation of Eq. 3's objective, then
    /// the posterior's evaluation.
    fn fit<const N: usize>(&mut self, rng: &mut DecisionRng) -> Evaluation<DS, DA> {
        let family = self.config.guide.family();
        let (mut phi, epochs, warm_started) = self.initial_guide(family.as_ref());
        let t0 = Instant::now();
        let final_loss = self.optimise::<N>(&mut phi, epochs, family.as_ref(), rng);
        let inference_time = t0.elapsed();

        let t1 = Instant::now();
        let posterior = Posterior::sample(
            self.decision,
            self.mechanism,
            family.as_ref(),
            &phi,
            self.config.posterior_samples,
            rng,
        );
        let motor_plan = posterior.motor_plan();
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
            expected: Appraisals::mean(&posterior.appraisals),
            action_plan,
            motor_plan,
            trajectories: posterior.trajectories,
            samples: posterior.appraisals,
            component_weights: posterior.weights,
            final_loss,
            inference_time,
            appraisal_time,
            guide: phi.into_vec(),
            warm_started,
        }
    }

    /// The guide the fit starts from, with its number of epochs and whether it is a warm start
    /// (the previous guide shifted by one step, [`SviConfig::warm_start`]).
    fn initial_guide(&self, family: &dyn UnitFamily) -> (GuideParams, usize, bool) {
        let cold = GuideParams::initial(&self.config, family, DA);
        if let (Some(warm), Some(previous)) = (self.config.warm_start, self.warm)
            && let Some(shifted) = cold.shifted(previous, warm, &self.config)
        {
            return (shifted, warm.epochs, true);
        }
        (cold, self.config.epochs, false)
    }

    /// `epochs` steps of clipped Adam on the negative ELBO ([`NegativeElbo`]), the learning rate
    /// decaying by `gamma^(1/epochs)` per step, fewer when the [deadline](Svi::deadline) comes
    /// first; the loss of the last step (NaN without steps).
    fn optimise<const N: usize>(
        &mut self,
        phi: &mut GuideParams,
        epochs: usize,
        family: &dyn UnitFamily,
        rng: &mut DecisionRng,
    ) -> f64 {
        let cfg = &self.config;
        let lrd = cfg.gamma.powf(1.0 / epochs.max(1) as f64);
        let mut adam = ClippedAdam::new(
            phi.as_slice().len(),
            cfg.initial_lr,
            lrd,
            cfg.clip,
            cfg.beta1,
            cfg.beta2,
        )
        .decaying_before_update(cfg.decay_before_update);
        let mut grad = phi.zeros_like();
        let mut elbo =
            NegativeElbo::<M, P, N, DS, DA>::new(self.decision, self.mechanism, family, phi);
        let mut final_loss = f64::NAN;
        for epoch in 0..epochs {
            if self.deadline.is_some_and(|d| Instant::now() >= d) {
                break;
            }
            let loss = elbo.estimate(phi, &mut grad, rng);
            let lr = adam.lr();
            adam.step(phi.as_mut_slice(), grad.as_slice());
            final_loss = loss;
            for o in self.observers.iter_mut() {
                o.on_epoch(epoch, loss, lr);
            }
        }
        final_loss
    }
}
