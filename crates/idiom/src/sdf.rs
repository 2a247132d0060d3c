//! A constraint-only perception model from a signed distance function:
//! `P(z_c = 1) = I_c(sdf(g(z)) − d_min)` ([`SdfConstraint`]; `g` through
//! [`Projected`](crate::Projected)), and a few planar signed distances.
//!
//! For a robot whose obstacles are known (a workspace model, a CAD scene): no long-term memory is
//! sampled and no reading is random, so the constraint appraisal (Eq. 2) is the indicator of the
//! clearance itself and the information gain is 0.

use crate::model::PerceptionModel;
use crate::rng::DecisionRng;
use crate::sensors::LogisticIndicator;
use appraise_logic::{Scalar, safe_norm, safe_sqrt};
use nalgebra::SVector;

/// A signed distance `sdf(p)` in `D` dimensions: the distance from `p` to the nearest obstacle,
/// negative inside one. Differentiable in `p` (generic over [`Scalar`]).
pub trait SignedDistance<const D: usize>: Sync {
    /// `sdf(p)`.
    fn signed_distance<S: Scalar>(&self, p: &SVector<S, D>) -> S;
}

/// The distance from point `p` to the segment from `a` to `b` (0 on it, never negative),
/// differentiable in `p`; its gradient is 0 where `p` lies on the segment.
pub fn segment_distance<S: Scalar>(a: [f64; 2], b: [f64; 2], p: [S; 2]) -> S {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        ((p[0] - S::from(a[0])) * S::from(dx) + (p[1] - S::from(a[1])) * S::from(dy))
            / S::from(len2)
    } else {
        S::zero()
    };
    // `clamp(0, 1)` on the value: the end points have no derivative along the segment.
    let t = if t.value() < 0.0 {
        S::zero()
    } else if t.value() > 1.0 {
        S::one()
    } else {
        t
    };
    let px = S::from(a[0]) + t * S::from(dx) - p[0];
    let py = S::from(a[1]) + t * S::from(dy) - p[1];
    safe_sqrt(px * px + py * py)
}

/// A disc (a circle and its inside): `sdf(p) = |p − centre| − radius`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disc {
    /// The centre.
    pub centre: [f64; 2],
    /// The radius.
    pub radius: f64,
}

impl SignedDistance<2> for Disc {
    fn signed_distance<S: Scalar>(&self, p: &SVector<S, 2>) -> S {
        safe_norm(&[
            p[0] - S::from(self.centre[0]),
            p[1] - S::from(self.centre[1]),
        ]) - S::from(self.radius)
    }
}

/// Thin walls: the distance to the nearest of the segments `[x0, y0, x1, y1]` (never negative:
/// a wall has no inside; infinite without segments).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Segments(pub Vec<[f64; 4]>);

impl SignedDistance<2> for Segments {
    fn signed_distance<S: Scalar>(&self, p: &SVector<S, 2>) -> S {
        let mut nearest: Option<S> = None;
        for w in &self.0 {
            let d = segment_distance([w[0], w[1]], [w[2], w[3]], [p[0], p[1]]);
            if nearest.is_none_or(|n| d.value() < n.value()) {
                nearest = Some(d);
            }
        }
        nearest.unwrap_or_else(|| S::from(f64::INFINITY))
    }
}

/// The constraint-only perception model of a signed distance: one context, no memory to sample,
/// the reading `sdf(z)` without noise, `I_c(r) = σ(scale · (r − d_min))`
/// ([`LogisticIndicator`]). So `P(z_c = 1) = I_c(sdf(z) − d_min)` exactly, and the information
/// gain is 0 (every reading has log-likelihood 0: it tells nothing new). On a state that is not
/// the SDF's space, wrap it in [`Projected`](crate::Projected) with the projection `g`.
///
/// ```
/// use appraise_idiom::sdf::{Disc, SdfConstraint};
/// use appraise_idiom::{AppraisalParams, constraint, stream_rng};
/// use nalgebra::Vector2;
///
/// // A disc of radius 1 at the origin; keep 0.2 m clear.
/// let model = SdfConstraint::new(Disc { centre: [0.0, 0.0], radius: 1.0 }, 0.2, 100.0);
/// let params = AppraisalParams::paper_goal_seeking();
/// let (mut rng, mut ctx) = (stream_rng(1, 0), Vec::new());
/// let far = constraint(&params, &model, &Vector2::new(2.0, 0.0), &mut rng, &mut ctx);
/// let near = constraint(&params, &model, &Vector2::new(1.1, 0.0), &mut rng, &mut ctx);
/// assert!(far > 0.999 && near < 0.001);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SdfConstraint<F> {
    /// `sdf`.
    pub sdf: F,
    /// `I_c`, with `d_min`.
    pub indicator: LogisticIndicator,
}

impl<F> SdfConstraint<F> {
    /// `I_c(sdf(z) − d_min)` with the logistic's `scale` (`P_z_C_scale`).
    pub fn new(sdf: F, d_min: f64, scale: f64) -> Self {
        Self {
            sdf,
            indicator: LogisticIndicator { scale, d_min },
        }
    }
}

impl<const D: usize, F: SignedDistance<D>> PerceptionModel<D> for SdfConstraint<F> {
    /// The only context.
    type Context = ();
    /// Nothing is sampled.
    type MemorySample = ();

    /// The one context (none when `count` is 0): the clearance does not depend on a direction.
    fn sample_contexts(&self, count: usize, _rng: &mut DecisionRng, out: &mut Vec<()>) {
        out.clear();
        if count > 0 {
            out.push(());
        }
    }

    fn sample_memory(&self, _: &(), _: &SVector<f64, D>, _: &mut DecisionRng) {}

    /// `sdf(z)`, without a random draw.
    fn sample_reading<S: Scalar>(
        &self,
        _: &(),
        _: &(),
        state: &SVector<S, D>,
        _: &mut DecisionRng,
    ) -> S {
        self.sdf.signed_distance(state)
    }

    /// 0: the reading is known, it carries no information.
    fn reading_log_likelihood<S: Scalar>(&self, _: f64, _: &(), _: &(), _: &SVector<S, D>) -> S {
        S::zero()
    }

    fn sample_prior_reading(&self, _: &(), _: &mut DecisionRng) -> f64 {
        0.0
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.indicator.eval(reading)
    }
}
