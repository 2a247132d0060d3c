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
    /// The sampled hit point, if any within range.
    type MemorySample = Option<[f64; 2]>;

    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<u16>) {
        out.clear();
        while out.len() < count.min(self.beams) {
            let b = rng.random_range(0..self.beams) as u16;
            if !out.contains(&b) {
                out.push(b);
            }
        }
    }

    fn sample_memory(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Option<[f64; 2]> {
        let ang = *ctx as f64 * std::f64::consts::TAU / self.beams as f64;
        let dir = Vector2::new(ang.cos(), ang.sin());
        let o = Vector2::new(state[0], state[1]);
        let mut hits: Vec<(f64, f64)> = self
            .segments
            .iter()
            .filter_map(|s| self.ray_hit(o, dir, s).map(|t| (t, s.p)))
            .filter(|(t, _)| *t <= self.likelihood.range)
            .collect();
        hits.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (t, p) in hits {
            if p >= 1.0 || rng.random::<f64>() < p {
                let h = o + dir * t;
                return Some([h.x, h.y]);
            }
        }
        None
    }

    fn sample_reading<S: Scalar>(
        &self,
        _ctx: &u16,
        memory: &Option<[f64; 2]>,
        state: &SVector<S, 2>,
        rng: &mut DecisionRng,
    ) -> S {
        self.likelihood
            .sample(distance(memory, state, self.likelihood.range), rng)
    }

    fn reading_log_likelihood<S: Scalar>(
        &self,
        reading: f64,
        _ctx: &u16,
        memory: &Option<[f64; 2]>,
        state: &SVector<S, 2>,
    ) -> S {
        self.likelihood
            .log_likelihood(reading, distance(memory, state, self.likelihood.range))
    }

    fn sample_prior_reading(&self, _ctx: &u16, rng: &mut DecisionRng) -> f64 {
        self.likelihood.sample_prior(rng)
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.indicator.eval(reading)
    }
}

/// Distance from `state` to the hit point, or the range when nothing was hit.
fn distance<S: Scalar>(memory: &Option<[f64; 2]>, state: &SVector<S, 2>, range: f64) -> S {
    match memory {
        Some(h) => {
            let dx = state[0] - S::from(h[0]);
            let dy = state[1] - S::from(h[1]);
            (dx * dx + dy * dy).sqrt()
        }
        None => S::from(range),
    }
}
