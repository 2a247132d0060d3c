//! The lidar perception model on the robot's belief map: the model, its settings and its
//! `PerceptionModel` implementation here; map samples along the beams in [`map_sample`],
//! information-gain beams drawn towards the unknown in [`informative`], and the ways through
//! the known map (sighted and frontier backtracking) in [`ways`].

mod informative;
mod map_sample;
mod ways;

pub use informative::InformativeBeams;
pub use ways::FrontierWay;

use appraise_gridworld::{FreeDistance, OccupancyGrid, RayDirection};
use appraise_idiom::sensors::{LogConstants, LogisticIndicator, RangeLikelihood};
use appraise_idiom::{DecisionRng, PerceptionModel, Scalar, sample_distinct_indices};
use nalgebra::SVector;

/// A 360-beam lidar reasoning over the belief map (docs/reference-notes.md "Appraisals"):
///
/// * a context is one beam direction `k · resolution`;
/// * a map sample along a beam walks the cells the beam crosses (exact Amanatides-Woo traversal)
///   and makes each cell with belief `p > 0` occupied with probability `p`; the first occupied
///   cell is the hit (cells outside the map count as occupied);
/// * the reading is the distance from the position to the hit cell's centre under the
///   [`RangeLikelihood`] beam model (range maximum when nothing is hit);
/// * `I_c = σ(P_z_C_scale · (reading − d_min))` with `d_min = robot_radius + distance_buffer`.
#[derive(Clone, Debug)]
pub struct LidarPerception<'m> {
    belief: &'m OccupancyGrid,
    directions: Vec<f64>,
    /// The beam model.
    pub likelihood: RangeLikelihood,
    /// The constraint indicator.
    pub indicator: LogisticIndicator,
    frontier: Option<FrontierWay>,
    visited: &'m [[f64; 2]],
    reading: BeamReading,
    /// Cumulative draw weights of the beams for information gain (None: uniform).
    information_weights: Option<Vec<f64>>,
    /// Each beam direction's `(sin, cos)` and what a traversal derives from it.
    rays: Vec<RayDirection>,
    /// Where the map samples of a decision lie: centre and radius (metres) of the window of
    /// `free` (None: map samples step through every cell).
    focus: Option<([f64; 2], f64)>,
    /// The belief map's free space within `focus`, built at the first map sample: map samples
    /// jump over known-free cells (the same cells, samples and random draws, but for the
    /// rounding ties of [`traverse_ray_skipping_free_along`]).
    free: std::sync::OnceLock<FreeDistance>,
    /// The information gain's beam model and its logarithms, taken at the first likelihood
    /// (recomputed for a model that no longer equals it).
    information_constants: std::sync::OnceLock<(RangeLikelihood, LogConstants)>,
}
/// Where the reference code reads the beams differently (docs/reference-notes.md Corrections 2,
/// 6 and 11; see [`LidarSettings`](crate::LidarSettings)). The default is the paper as printed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamReading {
    /// Information gain scores readings under the hit model alone (Corrections 2).
    pub information_hit_only: bool,
    /// Distances to a sampled obstacle end where the beam enters its cell (Corrections 6).
    pub distance_to_cell_entry: bool,
    /// The probability that a map sample finds a known wall occupied (Corrections 11).
    pub wall_belief: f64,
    /// Beyond the paper: how far along a beam the constraint's map sample looks (`None`: the
    /// lidar range); see [`NavSettings::constraint_reach`](crate::NavSettings::constraint_reach).
    pub constraint_reach: Option<f64>,
    /// Beyond the paper: a constraint reading whose indicator is 1 for every hit reading
    /// (`LidarSettings::certain_constraint_readings`) is not drawn, only the mixture's choice.
    pub certain_constraint_readings: bool,
}

impl Default for BeamReading {
    fn default() -> Self {
        Self {
            information_hit_only: false,
            distance_to_cell_entry: false,
            wall_belief: 1.0,
            constraint_reach: None,
            certain_constraint_readings: false,
        }
    }
}
impl<'m> LidarPerception<'m> {
    /// A lidar of `beams` evenly spaced beams over `belief`.
    pub fn new(
        belief: &'m OccupancyGrid,
        beams: usize,
        likelihood: RangeLikelihood,
        indicator: LogisticIndicator,
    ) -> Self {
        let beams = beams.max(1);
        let directions: Vec<f64> = (0..beams)
            .map(|k| k as f64 * std::f64::consts::TAU / beams as f64)
            .collect();
        let rays = directions
            .iter()
            .map(|d| RayDirection::new(d.sin_cos()))
            .collect();
        Self {
            belief,
            directions,
            rays,
            focus: None,
            likelihood,
            indicator,
            frontier: None,
            visited: &[],
            reading: BeamReading::default(),
            information_weights: None,
            free: std::sync::OnceLock::new(),
            information_constants: std::sync::OnceLock::new(),
        }
    }

    /// The same perception with its map samples expected within `radius` metres (per axis) of
    /// `centre` (the reach of the predicted states plus the lidar range): map samples jump over
    /// the known-free cells there ([`traverse_ray_skipping_free_along`](appraise_gridworld::traverse_ray_skipping_free_along)) instead of stepping
    /// through each. Only the speed depends on it; samples from elsewhere read every cell.
    /// `None` (the default) is the plain traversal.
    pub fn with_focus(mut self, focus: Option<([f64; 2], f64)>) -> Self {
        self.focus = focus;
        self.free = std::sync::OnceLock::new();
        self
    }
    /// The same perception with the beams read as `reading` says.
    pub fn with_reading(mut self, reading: BeamReading) -> Self {
        self.reading = reading;
        self
    }

    /// The same perception with frontier search on (`Some`) or off (beyond the paper).
    pub fn with_frontier(mut self, frontier: Option<FrontierWay>) -> Self {
        self.frontier = frontier;
        self
    }

    /// The same perception with the positions the robot has been at, for
    /// [`FrontierWay::unobservable_within`] (none by default).
    pub fn with_visited(mut self, visited: &'m [[f64; 2]]) -> Self {
        self.visited = visited;
        self
    }

    /// Number of beams.
    pub fn beams(&self) -> usize {
        self.directions.len()
    }

    /// The belief map.
    pub fn belief(&self) -> &OccupancyGrid {
        self.belief
    }
}
impl PerceptionModel<2> for LidarPerception<'_> {
    type Context = u16;
    /// The centre of the hit cell, or `None` when the beam hits nothing within range.
    type MemorySample = Option<[f64; 2]>;

    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<u16>) {
        sample_distinct_indices(count, self.directions.len(), rng, out)
    }

    /// Uniform as [`sample_contexts`](Self::sample_contexts) (the paper), or with
    /// [`with_informative_beams`](LidarPerception::with_informative_beams) `count` distinct beams
    /// drawn by their weights (a repeated draw is drawn again; after `16 · count` draws the rest
    /// is filled uniformly).
    fn sample_information_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<u16>) {
        self.sample_informative_contexts(count, rng, out)
    }

    fn sample_memory(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Option<[f64; 2]> {
        self.sample_memory_drawing(ctx, state, self.likelihood.range, rng)
            .0
    }

    /// Up to [`BeamReading::constraint_reach`] only, when set: past it no obstacle is sought.
    fn sample_constraint_memory(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Option<[f64; 2]> {
        let range = self.likelihood.range;
        let reach = self
            .reading
            .constraint_reach
            .map_or(range, |r| r.min(range));
        if self.reach_is_known_free(state, reach) {
            return None;
        }
        self.sample_memory_drawing(ctx, state, reach, rng).0
    }

    /// One sample, repeated when the beam met only cells the map is certain of (free, or a
    /// wall under `wall_belief` 1): then no random draw was taken, and every further sample
    /// would be the same and take none either.
    fn sample_memories(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        count: usize,
        rng: &mut DecisionRng,
        out: &mut Vec<Option<[f64; 2]>>,
    ) -> bool {
        self.sample_memories_replayed(ctx, state, count, rng, out)
    }

    fn sample_reading<S: Scalar>(
        &self,
        _ctx: &u16,
        memory: &Option<[f64; 2]>,
        state: &SVector<S, 2>,
        rng: &mut DecisionRng,
    ) -> S {
        self.likelihood.sample(self.distance(memory, state), rng)
    }

    fn reading_log_likelihood<S: Scalar>(
        &self,
        reading: f64,
        _ctx: &u16,
        memory: &Option<[f64; 2]>,
        state: &SVector<S, 2>,
    ) -> S {
        self.information_likelihood()
            .log_likelihood(reading, self.distance(memory, state))
    }

    /// The distance and the beam model's normaliser once for all readings (the same values as
    /// [`reading_log_likelihood`](PerceptionModel::reading_log_likelihood) per reading).
    fn reading_log_likelihoods<S: Scalar>(
        &self,
        readings: &[f64],
        _ctx: &u16,
        memory: &Option<[f64; 2]>,
        state: &SVector<S, 2>,
        out: &mut Vec<S>,
    ) {
        let likelihood = self.information_likelihood();
        let (cached, constants) = self
            .information_constants
            .get_or_init(|| (likelihood, likelihood.log_constants()));
        let constants = if *cached == likelihood {
            *constants
        } else {
            likelihood.log_constants()
        };
        let at = likelihood.at_distance_with(self.distance(memory, state), &constants);
        out.extend(
            readings
                .iter()
                .map(|&r| likelihood.log_likelihood_at(r, &at)),
        );
    }

    fn sample_prior_reading(&self, _ctx: &u16, rng: &mut DecisionRng) -> f64 {
        self.likelihood.sample_prior(rng)
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.indicator.eval(reading)
    }

    /// With [`BeamReading::certain_constraint_readings`], a memory sample from which even the
    /// lowest hit reading ([`RangeLikelihood::lowest_hit_reading`]) is above
    /// [`LogisticIndicator::certain_above`] (every beam that meets nothing, with the lidar
    /// range of 2 m or more at `σ_hit` 0.1) gives 1, with the mixture's choice drawn and the hit
    /// reading not: the same distribution of the indicator, fewer draws.
    fn sample_constraint_indicator<S: Scalar>(
        &self,
        _ctx: &u16,
        memory: &Option<[f64; 2]>,
        state: &SVector<S, 2>,
        rng: &mut DecisionRng,
    ) -> S {
        // The distance once, for the test and for the reading (`sample_reading`'s own body).
        let d = self.distance(memory, state);
        if self.reading.certain_constraint_readings
            && self.likelihood.lowest_hit_reading(d.value()) > self.indicator.certain_above()
        {
            return match self.likelihood.sample_random_branch(rng) {
                Some(r) => self.indicator.eval(S::from(r)),
                None => S::one(),
            };
        }
        self.indicator.eval(self.likelihood.sample(d, rng))
    }

    /// The disc of radius `d_min` swept from `from` to `to` covers only cells the belief map
    /// knows to be free ([`disc_collides`](appraise_gridworld::disc_collides) at points at most one cell apart, each disc grown by
    /// half that spacing so the discs cover the swept area).
    fn way_is_clear(&self, from: &SVector<f64, 2>, to: &SVector<f64, 2>) -> bool {
        self.swept_disc_is_known_free(from, to)
    }

    /// The way to the nearest frontier of the belief map
    /// ([`appraise_gridworld::nearest_frontier_path`]), as states every `spacing` metres of arc
    /// length after the robot's own cell, ending at the frontier cell; `None` without frontier
    /// search or without a reachable frontier.
    fn way_to_information(&self, from: &SVector<f64, 2>) -> Option<Vec<SVector<f64, 2>>> {
        self.way_to_nearest_frontier(from)
    }
}

impl LidarPerception<'_> {
    /// The beam model the information gain scores readings with: the hit model alone under
    /// `information_hit_only` (Corrections 2), else the mixture.
    fn information_likelihood(&self) -> RangeLikelihood {
        if self.reading.information_hit_only {
            RangeLikelihood {
                p_hit: 1.0,
                p_rand: 0.0,
                ..self.likelihood
            }
        } else {
            self.likelihood
        }
    }
}

#[cfg(test)]
mod frontier_tests;
#[cfg(test)]
mod informative_beam_tests;
#[cfg(test)]
mod reference_reading_tests;
