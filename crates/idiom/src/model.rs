//! The traits an application implements: the planning model and the perceptual model.

use crate::rng::DecisionRng;
use crate::state::IsoGaussian;
use appraise_logic::Scalar;
use nalgebra::SVector;

/// The planning model of one decision (paper Eq. 1): the current state `p(z_s^t)`, the motor
/// prior `p(z_a^τ)`, the transition `p(z_s^τ | z_s^{τ−1}, z_a^{τ−1})` and the action transform.
///
/// `DS` is the state dimension, `DA` the motor-action dimension. Motor actions `z_a` live in the
/// unit cube `[0,1]^DA` (the support of the guide); [`transform`](Self::transform) maps them to
/// physical actions. Every method that enters a gradient is generic over [`Scalar`].
pub trait PlanningModel<const DS: usize, const DA: usize>: Sync {
    /// `p(z_s^t)`: the distribution of the current state.
    fn current_state(&self) -> IsoGaussian<DS>;

    /// The distribution the idiom assigns to a remembered (past) state at `state`; progress
    /// compares predicted states against these. Default: same spread as the current state.
    fn remembered_state(&self, state: &SVector<f64, DS>) -> IsoGaussian<DS> {
        IsoGaussian {
            mean: *state,
            ..self.current_state()
        }
    }

    /// `y = g(z_s)`: the goal coordinates of a state, which a target "on the goal coordinates"
    /// ([`Target::on_goal_coordinates`](crate::Target::on_goal_coordinates)) constrains; a
    /// function of the state, not only a sub-vector (the end-effector position of an arm). There
    /// are as many goal coordinates as state coordinates: set unused ones to 0 and give them
    /// weight 0 in the goal's [`StateSpace`](crate::StateSpace). Default: the state itself.
    fn goal_coordinates<S: Scalar>(&self, z: &SVector<S, DS>) -> SVector<S, DS> {
        *z
    }

    /// The [`StateSpace`](crate::StateSpace) of the goal coordinates `y = g(z_s)`: how two goal
    /// coordinate vectors are compared (metres for the position of a mobile base, the heading
    /// ignored). A controller measuring distances on the goal coordinates (the state tree, path
    /// shortcuts, sighted backtracking, targets of backtracking towards goal coordinates when no
    /// goal is given) reads it, so those distances do not hinge on the units of state
    /// coordinates the goal does not constrain. Default: the current state's space (the goal
    /// coordinates default to the state itself).
    fn goal_space(&self) -> crate::StateSpace<DS> {
        self.current_state().space
    }

    /// Beyond the paper: the distance `d(z)` from predicted state `z` to the goal that the
    /// goal's desirability measures instead of the KL point estimate (a target built by
    /// [`Target::on_goal_distance`](crate::Target::on_goal_distance);
    /// [`distance_desirability`](crate::distance_desirability)), e.g. the length of the way
    /// around the obstacles known so far (the robot application's geodesic distance on its
    /// belief map). Differentiable in `z`. `None` (the default): the model has no such distance
    /// and the goal's desirability is the paper's.
    fn goal_distance<S: Scalar>(&self, z: &SVector<S, DS>) -> Option<S> {
        let _ = z;
        None
    }

    /// A user appraisal `P(z_name = 1)` at predicted state `z`, in `[0, 1]` and differentiable:
    /// what [`Phi::User`](crate::Phi::User) reads (for example a heading-alignment term next to
    /// the paper's appraisals). `target` is the evaluated mechanism's target `p(Z_s^*)` (`None`
    /// for a mechanism without one, and when [`DecisionModel::check`](crate::DecisionModel::check)
    /// asks whether the appraisal exists), so an appraisal may face the goal or a backtracking
    /// state. `None` when the model has no appraisal of that name (the default);
    /// `DecisionModel::check` reports it as an error before inference.
    fn user_appraisal<S: Scalar>(
        &self,
        name: &str,
        z: &SVector<S, DS>,
        target: Option<&crate::Target<DS>>,
    ) -> Option<S> {
        let _ = (name, z, target);
        None
    }

    /// `log p(z_a^τ)` of a motor action in the unit cube. Default: uniform prior, log density 0.
    fn motor_prior_log_prob<S: Scalar>(&self, _z_a: &SVector<S, DA>) -> S {
        S::zero()
    }

    /// The action transform `a = f(z_a)` (in the paper `a_support · z_a − a_support / 2`).
    fn transform<S: Scalar>(&self, z_a: &SVector<S, DA>) -> SVector<S, DA>;

    /// A reparameterised sample of `p(z_s^τ | z_s^{τ−1}, z_a^{τ−1})` from standard-normal noise
    /// `eps` (in the paper `z_s^{τ−1} + f(z_a^{τ−1}) + σ_m ε`).
    fn transition<S: Scalar>(
        &self,
        previous: &SVector<S, DS>,
        z_a: &SVector<S, DA>,
        eps: &SVector<f64, DS>,
    ) -> SVector<S, DS>;

    /// `log p(z_s^τ = z | z_s^{τ−1}, z_a^{τ−1})`.
    fn transition_log_prob<S: Scalar>(
        &self,
        z: &SVector<S, DS>,
        previous: &SVector<S, DS>,
        z_a: &SVector<S, DA>,
    ) -> S;
}

/// The perceptual side of the idiom: what constraints `z_c` and information gain `z_i` need.
///
/// Perception is sub-sampled: a [`Context`](Self::Context) selects one part of it (in the robot
/// application one lidar beam direction). For a context and a state, the long-term memory
/// relevant to it is sampled ([`sample_memory`](Self::sample_memory): the map along the beam, its
/// first occupied cell), then perceptual readings are either sampled given that memory sample
/// (the posterior, [`sample_reading`](Self::sample_reading)) or from an uninformed prior
/// ([`sample_prior_reading`](Self::sample_prior_reading)) and scored with
/// [`reading_log_likelihood`](Self::reading_log_likelihood).
pub trait PerceptionModel<const DS: usize>: Sync {
    /// One sub-sampling context (e.g. a beam direction).
    type Context: Copy + Send + Sync + std::fmt::Debug;
    /// One sample of the relevant long-term memory along a context (e.g. the hit point of a beam
    /// in a sampled map, or none within range).
    type MemorySample: Copy + Send + Sync + std::fmt::Debug;

    /// Draw `count` contexts at random into `out` (cleared first).
    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<Self::Context>);

    /// Draw the `count` contexts of one information-gain estimate (`z_ĩ` takes the maximum over
    /// them) into `out` (cleared first). The default is [`sample_contexts`](Self::sample_contexts),
    /// as in the paper; an application may prefer contexts that face unknown memory, so that the
    /// maximum finds the information there is instead of vanishing when few contexts are drawn
    /// (beyond the paper; the robot application's `lidar.informative_beams`).
    fn sample_information_contexts(
        &self,
        count: usize,
        rng: &mut DecisionRng,
        out: &mut Vec<Self::Context>,
    ) {
        self.sample_contexts(count, rng, out)
    }

    /// Sample the long-term memory along `context` as seen from `state` (a plain value: the
    /// sample itself is not differentiated, distances to it are).
    fn sample_memory(
        &self,
        context: &Self::Context,
        state: &SVector<f64, DS>,
        rng: &mut DecisionRng,
    ) -> Self::MemorySample;

    /// The memory sample the constraint appraisal (Eq. 2) reads along `context` from `state`.
    /// The default is [`sample_memory`](Self::sample_memory). An application whose constraint
    /// indicator is exactly 1 for every reading beyond some distance may stop the sample there
    /// (the robot application's `lidar.truncate_constraint_beams`): the indicator's values stay
    /// the same, but fewer random draws are taken, so the runs change.
    fn sample_constraint_memory(
        &self,
        context: &Self::Context,
        state: &SVector<f64, DS>,
        rng: &mut DecisionRng,
    ) -> Self::MemorySample {
        self.sample_memory(context, state, rng)
    }

    /// `count` memory samples for `context` from `state`, appended to `out`: the `n` samples of
    /// one context in the information gain (Eq. 3). Returns `true` when the samples are known to
    /// be one and the same (in the robot application: the beam meets only cells the map is
    /// certain of, so no random draw decides anything), so their likelihoods may be computed
    /// once. The default calls [`sample_memory`](Self::sample_memory) `count` times and returns
    /// `false`; an override must leave the random stream where those calls would.
    fn sample_memories(
        &self,
        context: &Self::Context,
        state: &SVector<f64, DS>,
        count: usize,
        rng: &mut DecisionRng,
        out: &mut Vec<Self::MemorySample>,
    ) -> bool {
        for _ in 0..count {
            out.push(self.sample_memory(context, state, rng));
        }
        false
    }

    /// A reparameterised reading for `context` given the memory sample, from `state` (the
    /// constraint distance: in the robot application the lidar range reading). Its value and
    /// random draws must depend on the values of `state` only, whatever the scalar: the
    /// constraint appraisal (Eq. 2) reads every context on plain values and then the smallest
    /// one again with derivatives, from the same random state.
    fn sample_reading<S: Scalar>(
        &self,
        context: &Self::Context,
        memory: &Self::MemorySample,
        state: &SVector<S, DS>,
        rng: &mut DecisionRng,
    ) -> S;

    /// `log p(reading | memory sample, state)`: the perceptual likelihood (the beam model).
    fn reading_log_likelihood<S: Scalar>(
        &self,
        reading: f64,
        context: &Self::Context,
        memory: &Self::MemorySample,
        state: &SVector<S, DS>,
    ) -> S;

    /// `log p(r | memory sample, state)` for every reading `r` of `readings`, appended to `out`
    /// in that order: what the information gain (Eq. 3) needs of one memory sample. The default
    /// calls [`reading_log_likelihood`](Self::reading_log_likelihood) per reading; an
    /// application can share the work that depends on the memory sample and state only (the
    /// robot application computes the distance and the beam model's normaliser once), as long as
    /// each value is the one `reading_log_likelihood` gives.
    fn reading_log_likelihoods<S: Scalar>(
        &self,
        readings: &[f64],
        context: &Self::Context,
        memory: &Self::MemorySample,
        state: &SVector<S, DS>,
        out: &mut Vec<S>,
    ) {
        out.extend(
            readings
                .iter()
                .map(|&r| self.reading_log_likelihood(r, context, memory, state)),
        );
    }

    /// The constraint indicator `I_c` of one reading sampled given the memory sample, from
    /// `state`: what the constraint appraisal (Eq. 2) averages over its `G` samples. The default
    /// is [`constraint_indicator`](Self::constraint_indicator) of
    /// [`sample_reading`](Self::sample_reading). An application may leave out random draws that
    /// cannot change the indicator (the robot application's
    /// `lidar.certain_constraint_readings`: a beam that meets nothing gives a hit reading near
    /// the range, where the indicator is exactly 1): the indicator's distribution stays the
    /// same, but fewer draws are taken, so the runs change. As for `sample_reading`, the value
    /// and the draws must depend on the values of `state` only.
    fn sample_constraint_indicator<S: Scalar>(
        &self,
        context: &Self::Context,
        memory: &Self::MemorySample,
        state: &SVector<S, DS>,
        rng: &mut DecisionRng,
    ) -> S {
        let reading = self.sample_reading(context, memory, state, rng);
        self.constraint_indicator(reading)
    }

    /// A reading drawn from the uninformed prior (in the paper `Uniform(0, range)`).
    fn sample_prior_reading(&self, context: &Self::Context, rng: &mut DecisionRng) -> f64;

    /// The smooth constraint indicator `I_c(reading)` in `[0, 1]`: the probability that the
    /// reading satisfies the constraint (in the paper `σ(P_z_C_scale · (reading − d_min))`).
    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S;

    /// Whether the long-term memory holds the straight way from state `from` to state `to` as
    /// known and satisfying the constraint all along (in the robot application: every map cell
    /// within `d_min` of the segment known to be free). Not part of the paper's idiom; it lets a
    /// controller cut a backtracking path short ("sighted backtracking", beyond the paper). The
    /// default knows nothing and answers `false`.
    fn way_is_clear(&self, from: &SVector<f64, DS>, to: &SVector<f64, DS>) -> bool {
        let _ = (from, to);
        false
    }

    /// A way through the known part of the long-term memory from `from` to the nearest place
    /// where information is to be had (in the robot application the nearest frontier of the
    /// belief map, a known-free cell next to unknown ones), as states to pass, nearest first,
    /// the last one at that place; `None` when the memory knows of none. Not part of the paper's
    /// idiom; it lets a controller backtrack towards information it has not been near yet
    /// ("frontier backtracking", beyond the paper). The default knows of none.
    fn way_to_information(&self, from: &SVector<f64, DS>) -> Option<Vec<SVector<f64, DS>>> {
        let _ = from;
        None
    }
}
