//! Reusing a perception model written for one state on another: [`Projected`] lifts a
//! `PerceptionModel<DP>` (a lidar over a planar map, `DP = 2`) to a state of any dimension `DS`
//! through a differentiable projection `p = π(z_s)` ([`Projection`]).

use crate::model::PerceptionModel;
use crate::rng::DecisionRng;
use appraise_logic::Scalar;
use nalgebra::SVector;

/// A differentiable projection `p = π(z_s)` from a state of dimension `DS` to the `DP`
/// coordinates a perception model reads (the position of a unicycle `(x, y, θ)`, the end
/// effector of an arm). Generic over [`Scalar`]: the gradient of every perceptual appraisal
/// reaches the state through it (chain rule).
pub trait Projection<const DS: usize, const DP: usize>: Sync {
    /// `π(z)`.
    fn project<S: Scalar>(&self, z: &SVector<S, DS>) -> SVector<S, DP>;

    /// A state whose projection is `p`, near the state `from` (for the ways of
    /// [`PerceptionModel::way_to_information`], which the perception model gives in its own
    /// coordinates). `None` (the default): the projection cannot be inverted, and the lifted
    /// model knows of no way to information.
    fn lift(&self, p: &SVector<f64, DP>, from: &SVector<f64, DS>) -> Option<SVector<f64, DS>> {
        let _ = (p, from);
        None
    }
}

/// The projection onto the first `DP` coordinates of the state (`DP ≤ DS`, checked at compile
/// time): the position `(x, y)` of a state `(x, y, θ)`. Its [`lift`](Projection::lift) keeps the
/// other coordinates of the state it starts from (a waypoint with the robot's heading).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Leading;

impl<const DS: usize, const DP: usize> Projection<DS, DP> for Leading {
    #[inline]
    fn project<S: Scalar>(&self, z: &SVector<S, DS>) -> SVector<S, DP> {
        const {
            assert!(
                DP <= DS,
                "Leading projects onto at most the state's coordinates"
            )
        };
        SVector::from_fn(|i, _| z[i])
    }

    fn lift(&self, p: &SVector<f64, DP>, from: &SVector<f64, DS>) -> Option<SVector<f64, DS>> {
        let mut z = *from;
        z.fixed_rows_mut::<DP>(0).copy_from(p);
        Some(z)
    }
}

/// A perception model `P: PerceptionModel<DP>` read at the projection `π(z_s)` of a state of
/// dimension `DS`: `Projected<P, G, DP>` is a `PerceptionModel<DS>` whose contexts, memory
/// samples, readings, likelihoods and indicators are those of `P` at `π(z_s)`, with the same
/// random draws, so a lidar written for a point robot serves a unicycle or an arm unchanged
/// (constraints `z_c` and information gain `z_i` are the inner model's at the projected state).
/// `way_is_clear` asks the inner model about the projected endpoints; `way_to_information`
/// lifts the inner model's way back with [`Projection::lift`].
///
/// ```
/// use appraise_idiom::{Leading, PerceptionModel, Projected, stream_rng};
/// use appraise_idiom::toy::{Segment, SegmentWorld};
/// use nalgebra::{Vector2, Vector3};
///
/// // The toy planar world, seen from a unicycle state (x, y, heading).
/// let planar = SegmentWorld::paper_like(vec![Segment { a: [1.0, -2.0], b: [1.0, 2.0], p: 1.0 }]);
/// let unicycle = Projected::new(planar.clone(), Leading);
/// let (mut a, mut b) = (stream_rng(3, 0), stream_rng(3, 0));
/// let m3 = unicycle.sample_memory(&0, &Vector3::new(0.2, 0.1, 2.5), &mut a);
/// let m2 = planar.sample_memory(&0, &Vector2::new(0.2, 0.1), &mut b);
/// assert_eq!(m3, m2);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Projected<P, G, const DP: usize = 2> {
    /// The perception model of the projected coordinates.
    pub inner: P,
    /// `π`.
    pub projection: G,
}

impl<P, G, const DP: usize> Projected<P, G, DP> {
    /// `inner` read at `projection(z_s)`.
    pub fn new(inner: P, projection: G) -> Self {
        Self { inner, projection }
    }
}

impl<const DS: usize, const DP: usize, P, G> PerceptionModel<DS> for Projected<P, G, DP>
where
    P: PerceptionModel<DP>,
    G: Projection<DS, DP>,
{
    type Context = P::Context;
    type MemorySample = P::MemorySample;

    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<Self::Context>) {
        self.inner.sample_contexts(count, rng, out)
    }

    fn sample_information_contexts(
        &self,
        count: usize,
        rng: &mut DecisionRng,
        out: &mut Vec<Self::Context>,
    ) {
        self.inner.sample_information_contexts(count, rng, out)
    }

    fn sample_memory(
        &self,
        context: &Self::Context,
        state: &SVector<f64, DS>,
        rng: &mut DecisionRng,
    ) -> Self::MemorySample {
        self.inner
            .sample_memory(context, &self.projection.project(state), rng)
    }

    fn sample_constraint_memory(
        &self,
        context: &Self::Context,
        state: &SVector<f64, DS>,
        rng: &mut DecisionRng,
    ) -> Self::MemorySample {
        self.inner
            .sample_constraint_memory(context, &self.projection.project(state), rng)
    }

    fn sample_memories(
        &self,
        context: &Self::Context,
        state: &SVector<f64, DS>,
        count: usize,
        rng: &mut DecisionRng,
        out: &mut Vec<Self::MemorySample>,
    ) -> bool {
        self.inner
            .sample_memories(context, &self.projection.project(state), count, rng, out)
    }

    fn sample_reading<S: Scalar>(
        &self,
        context: &Self::Context,
        memory: &Self::MemorySample,
        state: &SVector<S, DS>,
        rng: &mut DecisionRng,
    ) -> S {
        self.inner
            .sample_reading(context, memory, &self.projection.project(state), rng)
    }

    fn reading_log_likelihood<S: Scalar>(
        &self,
        reading: f64,
        context: &Self::Context,
        memory: &Self::MemorySample,
        state: &SVector<S, DS>,
    ) -> S {
        self.inner
            .reading_log_likelihood(reading, context, memory, &self.projection.project(state))
    }

    fn reading_log_likelihoods<S: Scalar>(
        &self,
        readings: &[f64],
        context: &Self::Context,
        memory: &Self::MemorySample,
        state: &SVector<S, DS>,
        out: &mut Vec<S>,
    ) {
        self.inner.reading_log_likelihoods(
            readings,
            context,
            memory,
            &self.projection.project(state),
            out,
        )
    }

    fn sample_constraint_indicator<S: Scalar>(
        &self,
        context: &Self::Context,
        memory: &Self::MemorySample,
        state: &SVector<S, DS>,
        rng: &mut DecisionRng,
    ) -> S {
        self.inner.sample_constraint_indicator(
            context,
            memory,
            &self.projection.project(state),
            rng,
        )
    }

    fn sample_prior_reading(&self, context: &Self::Context, rng: &mut DecisionRng) -> f64 {
        self.inner.sample_prior_reading(context, rng)
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.inner.constraint_indicator(reading)
    }

    fn way_is_clear(&self, from: &SVector<f64, DS>, to: &SVector<f64, DS>) -> bool {
        self.inner
            .way_is_clear(&self.projection.project(from), &self.projection.project(to))
    }

    fn way_to_information(&self, from: &SVector<f64, DS>) -> Option<Vec<SVector<f64, DS>>> {
        let way = self
            .inner
            .way_to_information(&self.projection.project(from))?;
        way.iter().map(|p| self.projection.lift(p, from)).collect()
    }
}
