//! # appraise-example-corridor: the tutorial
//!
//! A downstream crate that plugs its own dynamics into appraise using only the public API of
//! `appraise-idiom`, `appraise-svi` and `appraise-affect`. Nothing here is about grids: the robot
//! is a cart on a 1-D rail (state `z_s ∈ R`, one motor action `z_a ∈ [0, 1]`), with two range
//! sensors (looking left and right) and a corridor whose far end may be unknown.
//!
//! Steps a new application takes (each one is a section below):
//!
//! 1. **Planning model** ([`Cart`]): implement [`PlanningModel<1, 1>`]: the current state, the
//!    action transform and the reparameterised transition. Everything that enters a gradient is
//!    generic over [`Scalar`], so the same code runs with `f64` and with dual numbers.
//! 2. **Perception model** ([`RangeSensors`]): implement [`PerceptionModel<1>`]: contexts (which
//!    sensor), a sample of the long-term memory along a context (where the wall is), the reading
//!    likelihood, prior readings and the constraint indicator `I_c`. Ready-made pieces
//!    ([`RangeLikelihood`], [`LogisticIndicator`]) do the arithmetic.
//! 3. **A mechanism of your own** ([`keep_clear_and_progress`]): a [`CustomMechanism`] built from
//!    a formula [`Phi`], next to the paper's [`StandardMechanism`](appraise_idiom::StandardMechanism)s.
//! 4. **Inference and control**: [`appraise_svi::Svi`] fits the posterior over motor actions for
//!    a mechanism; [`appraise_affect::AffectiveController`] runs Algorithms A1-A3 over them.
//! 5. **The loop** ([`Corridor`]): implement [`Environment`] and let [`run_agent`] observe,
//!    remember, decide and act ([`drive`]).
//!
//! ```
//! use appraise_example_corridor::{Cart, RangeSensors, keep_clear_and_progress};
//! use appraise_idiom::{AppraisalParams, DecisionModel, IsoGaussian, PlanningModel, stream_rng};
//! use appraise_svi::Svi;
//! use nalgebra::Vector1;
//!
//! let cart = Cart::new(1.0);
//! let rail = RangeSensors::new(0.0, 10.0, None);
//! let params = AppraisalParams::paper_goal_seeking();
//! let past = [cart.remembered_state(&Vector1::new(0.6))];
//! let decision = DecisionModel { planning: &cart, perception: &rail, params: &params, past_states: &past };
//! let mechanism = keep_clear_and_progress();
//! let eval = Svi::new(&decision, &mechanism).run(&mut stream_rng(3, 0)).unwrap();
//! // Progress away from the remembered state at 0.6 and clear of the wall at 0: move right.
//! assert!(eval.action_plan[0].x > 0.1, "{:?}", eval.action_plan);
//! ```
#![deny(missing_docs)]

use appraise_affect::agent::{AgentConfig, Environment, StepResult, run_agent};
use appraise_affect::{Controller, Decision};
use appraise_idiom::sensors::{LogisticIndicator, RangeLikelihood};
use appraise_idiom::{
    AppraisalParams, CustomMechanism, DecisionRng, IsoGaussian, PerceptionModel, Phi,
    PlanningModel, Scalar,
};
use appraise_svi::SviConfig;
use nalgebra::SVector;
use rand::RngExt;

/// A cart on a rail: position `x`, steps of at most `max_step` metres either way.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cart {
    /// Current position (mean of `p(z_s^t)`).
    pub position: f64,
    /// Position uncertainty `s_0`.
    pub position_sd: f64,
    /// Motion noise `s_m`.
    pub motion_sd: f64,
    /// Largest step, metres.
    pub max_step: f64,
}

impl Cart {
    /// A cart at `position` with 5 cm uncertainty, 5 cm motion noise and 1 m steps.
    pub fn new(position: f64) -> Self {
        Self {
            position,
            position_sd: 0.05,
            motion_sd: 0.05,
            max_step: 1.0,
        }
    }
}

impl PlanningModel<1, 1> for Cart {
    fn current_state(&self) -> IsoGaussian<1> {
        IsoGaussian::new(SVector::<f64, 1>::new(self.position), self.position_sd)
    }

    fn transform<S: Scalar>(&self, z_a: &SVector<S, 1>) -> SVector<S, 1> {
        // z_a in [0, 1] -> a step in [-max_step, max_step].
        SVector::<S, 1>::new((z_a[0] * S::from(2.0) - S::one()) * S::from(self.max_step))
    }

    fn transition<S: Scalar>(
        &self,
        previous: &SVector<S, 1>,
        z_a: &SVector<S, 1>,
        eps: &SVector<f64, 1>,
    ) -> SVector<S, 1> {
        previous + self.transform(z_a) + SVector::<S, 1>::new(S::from(self.motion_sd * eps[0]))
    }

    fn transition_log_prob<S: Scalar>(
        &self,
        z: &SVector<S, 1>,
        previous: &SVector<S, 1>,
        z_a: &SVector<S, 1>,
    ) -> S {
        let mean = previous + self.transform(z_a);
        IsoGaussian::new(SVector::<f64, 1>::zeros(), self.motion_sd).log_prob(&(z - mean))
    }
}

/// Two range sensors on the cart, looking left (context 0) and right (context 1), at walls at
/// `left` and `right`. With `unknown_beyond = Some(u)` the corridor past `u` on the right is
/// unknown: a wall there is present with probability 1/2 per metre.
#[derive(Clone, Debug, PartialEq)]
pub struct RangeSensors {
    /// The left wall.
    pub left: f64,
    /// The right wall.
    pub right: f64,
    /// Where the unknown part begins, if any.
    pub unknown_beyond: Option<f64>,
    /// The beam model.
    pub likelihood: RangeLikelihood,
    /// The constraint indicator.
    pub indicator: LogisticIndicator,
}

impl RangeSensors {
    /// Sensors of 4 m range, σ 5 cm, that keep the cart 0.3 m from the walls.
    pub fn new(left: f64, right: f64, unknown_beyond: Option<f64>) -> Self {
        Self {
            left,
            right,
            unknown_beyond,
            likelihood: RangeLikelihood {
                range: 4.0,
                sigma_hit: 0.05,
                p_hit: 0.999,
                p_rand: 0.001,
            },
            indicator: LogisticIndicator {
                scale: 200.0,
                d_min: 0.3,
            },
        }
    }
}

impl PerceptionModel<1> for RangeSensors {
    /// 0 = looking left, 1 = looking right.
    type Context = u8;
    /// Where the sampled wall is (`None`: nothing within range).
    type MemorySample = Option<f64>;

    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<u8>) {
        out.clear();
        if count >= 2 {
            out.extend([0, 1]);
        } else if count == 1 {
            out.push(rng.random_range(0..2));
        }
    }

    fn sample_memory(
        &self,
        ctx: &u8,
        state: &SVector<f64, 1>,
        rng: &mut DecisionRng,
    ) -> Option<f64> {
        let x = state[0];
        let range = self.likelihood.range;
        if *ctx == 0 {
            return (x - self.left <= range).then_some(self.left);
        }
        // Looking right: through the unknown part, a wall at each metre with probability 1/2.
        if let Some(u) = self.unknown_beyond {
            let mut w = u.max(x);
            while w < self.right && w - x <= range {
                if rng.random::<f64>() < 0.5 {
                    return Some(w);
                }
                w += 1.0;
            }
        }
        (self.right - x <= range).then_some(self.right)
    }

    fn sample_reading<S: Scalar>(
        &self,
        ctx: &u8,
        memory: &Option<f64>,
        state: &SVector<S, 1>,
        rng: &mut DecisionRng,
    ) -> S {
        self.likelihood
            .sample(self.distance(*ctx, memory, state), rng)
    }

    fn reading_log_likelihood<S: Scalar>(
        &self,
        reading: f64,
        ctx: &u8,
        memory: &Option<f64>,
        state: &SVector<S, 1>,
    ) -> S {
        self.likelihood
            .log_likelihood(reading, self.distance(*ctx, memory, state))
    }

    fn sample_prior_reading(&self, _ctx: &u8, rng: &mut DecisionRng) -> f64 {
        self.likelihood.sample_prior(rng)
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.indicator.eval(reading)
    }
}

impl RangeSensors {
    fn distance<S: Scalar>(&self, ctx: u8, memory: &Option<f64>, state: &SVector<S, 1>) -> S {
        match memory {
            None => S::from(self.likelihood.range),
            Some(w) if ctx == 0 => state[0] - S::from(*w),
            Some(w) => S::from(*w) - state[0],
        }
    }
}

/// A mechanism of our own: "keep clear and make progress", `Φ(τ) = z_Ac` for `τ < T` and
/// `Φ(T) = z_Ac` when constraints are at risk, else `z_p ∧ z_c` (a variant of Table 2 that the
/// paper does not have).
pub fn keep_clear_and_progress() -> CustomMechanism<1> {
    CustomMechanism {
        name: "KCP".to_string(),
        intermediate: Phi::AccumulatedConstraints,
        last: Phi::gated(Phi::And(vec![Phi::Progress, Phi::Constraint])),
        target: None,
    }
}

/// The corridor as an [`Environment`] of the generic agent loop: a cart at `x` in a corridor
/// from 0 to `length` metres whose part beyond 4 m of the cart is unknown; the goal zone is
/// within 0.3 m of `goal`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corridor {
    /// The cart's position.
    pub x: f64,
    /// The corridor's length.
    pub length: f64,
    /// The goal, if any.
    pub goal: Option<f64>,
}

impl Environment<1, 1> for Corridor {
    type Planning = Cart;
    type Perception<'a> = RangeSensors;

    fn planning(&self) -> Cart {
        Cart::new(self.x)
    }

    fn perception(&self) -> RangeSensors {
        RangeSensors::new(
            0.0,
            self.length,
            (self.x + 4.0 < self.length).then_some(self.x + 4.0),
        )
    }

    fn goal(&self) -> Option<IsoGaussian<1>> {
        self.goal
            .map(|g| IsoGaussian::new(SVector::<f64, 1>::new(g), 0.2))
    }

    fn reached_goal(&self) -> bool {
        self.goal.is_some_and(|g| (self.x - g).abs() < 0.3)
    }

    fn step(&mut self, action: &SVector<f64, 1>) -> StepResult {
        self.x = (self.x + action.x).clamp(0.0, self.length);
        let reached = self.reached_goal();
        StepResult {
            collided: false,
            reached_goal: reached,
            terminated: reached,
            truncated: false,
        }
    }
}

/// Drive a cart from `start` for at most `steps` decisions with `controller` in a
/// [`Corridor`] with the paper's appraisal and SVI parameters, through the generic agent loop
/// ([`run_agent`]); stop within 0.3 m of `goal`. `observe` sees each position and decision.
/// Returns the positions visited.
pub fn drive(
    controller: &mut dyn Controller<1, 1>,
    start: f64,
    length: f64,
    goal: Option<f64>,
    steps: usize,
    seed: u64,
    mut observe: impl FnMut(f64, &Decision<1, 1>),
) -> Vec<f64> {
    let config = AgentConfig {
        params: AppraisalParams::paper_goal_seeking(),
        svi: SviConfig::paper(),
        max_steps: steps,
    };
    let mut corridor = Corridor {
        x: start,
        length,
        goal,
    };
    let mut visited = vec![start];
    run_agent(&mut corridor, controller, &config, seed, |c, s| {
        visited.push(c.x);
        observe(c.x, s.decision);
    })
    .expect("the paper's SVI config is valid and the controller's proposal complete");
    visited
}
