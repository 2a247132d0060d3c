//! A small synthetic perception model over line segments: fixtures for tests, benchmarks and the
//! tutorial. Not used by the robot application (which perceives an occupancy grid).

use crate::model::PerceptionModel;
use crate::rng::DecisionRng;
use crate::sensors::{LogisticIndicator, RangeLikelihood};
use appraise_logic::Scalar;
use nalgebra::{SVector, Vector2};
use rand::RngExt;

/// A wall segment that is present with probability `p` (1 = known wall, 0.5 = unknown).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// One end.
    pub a: [f64; 2],
    /// The other end.
    pub b: [f64; 2],
    /// Probability that the segment is there.
    pub p: f64,
}

/// Range beams against a set of [`Segment`]s: beams are `beams` evenly spaced directions.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentWorld {
    /// The walls.
    pub segments: Vec<Segment>,
    /// Number of beam directions (360 for a 1-degree lidar).
    pub beams: usize,
    /// The beam likelihood.
    pub likelihood: RangeLikelihood,
    /// The constraint indicator.
    pub indicator: LogisticIndicator,
}

impl SegmentWorld {
    /// A world with the paper's goal-seeking sensor parameters (range 4 m, σ_hit 0.1, 360 beams,
    /// `P_z_C_scale` 500, `d_min` 0.35).
    pub fn paper_like(segments: Vec<Segment>) -> Self {
        Self {
            segments,
            beams: 360,
            likelihood: RangeLikelihood {
                range: 4.0,
                sigma_hit: 0.1,
                p_hit: 0.99999,
                p_rand: 0.00001,
            },
            indicator: LogisticIndicator {
                scale: 500.0,
                d_min: 0.35,
            },
        }
    }

    fn ray_hit(&self, o: Vector2<f64>, dir: Vector2<f64>, s: &Segment) -> Option<f64> {
        let a = Vector2::new(s.a[0], s.a[1]);
        let b = Vector2::new(s.b[0], s.b[1]);
        let e = b - a;
        let den = dir.x * e.y - dir.y * e.x;
        if den.abs() < 1e-12 {
            return None;
        }
        let w = a - o;
        let t = (w.x * e.y - w.y * e.x) / den;
        let u = (w.x * dir.y - w.y * dir.x) / den;
        (t >= 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
    }
}

impl PerceptionModel<2> for SegmentWorld {
    type Context = u16;
    /// The index of the sampled first wall segment on the beam, if any within range.
    type MemorySample = Option<u32>;

    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<u16>) {
        crate::sample_distinct_indices(count, self.beams, rng, out)
    }

    fn sample_memory(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Option<u32> {
        let dir = self.direction(*ctx);
        let o = Vector2::new(state[0], state[1]);
        let mut hits: Vec<(f64, usize)> = self
            .segments
            .iter()
            .enumerate()
            .filter_map(|(i, s)| self.ray_hit(o, dir, s).map(|t| (t, i)))
            .filter(|(t, _)| *t <= self.likelihood.range)
            .collect();
        hits.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, i) in hits {
            let p = self.segments[i].p;
            if p >= 1.0 || rng.random::<f64>() < p {
                return Some(i as u32);
            }
        }
        None
    }

    fn sample_reading<S: Scalar>(
        &self,
        ctx: &u16,
        memory: &Option<u32>,
        state: &SVector<S, 2>,
        rng: &mut DecisionRng,
    ) -> S {
        self.likelihood
            .sample(self.distance(*ctx, memory, state), rng)
    }

    fn reading_log_likelihood<S: Scalar>(
        &self,
        reading: f64,
        ctx: &u16,
        memory: &Option<u32>,
        state: &SVector<S, 2>,
    ) -> S {
        self.likelihood
            .log_likelihood(reading, self.distance(*ctx, memory, state))
    }

    fn sample_prior_reading(&self, _ctx: &u16, rng: &mut DecisionRng) -> f64 {
        self.likelihood.sample_prior(rng)
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.indicator.eval(reading)
    }
}

impl SegmentWorld {
    fn direction(&self, beam: u16) -> Vector2<f64> {
        let ang = beam as f64 * std::f64::consts::TAU / self.beams as f64;
        Vector2::new(ang.cos(), ang.sin())
    }

    /// Distance along beam `ctx` from `state` to the sampled segment (the range without one),
    /// differentiable in `state`.
    fn distance<S: Scalar>(&self, ctx: u16, memory: &Option<u32>, state: &SVector<S, 2>) -> S {
        let Some(i) = memory else {
            return S::from(self.likelihood.range);
        };
        let s = &self.segments[*i as usize];
        let dir = self.direction(ctx);
        let (ex, ey) = (s.b[0] - s.a[0], s.b[1] - s.a[1]);
        let den = dir.x * ey - dir.y * ex;
        let wx = S::from(s.a[0]) - state[0];
        let wy = S::from(s.a[1]) - state[1];
        let t = (wx * S::from(ey) - wy * S::from(ex)) / S::from(den);
        if t.value() < 0.0 { S::zero() } else { t }
    }
}
