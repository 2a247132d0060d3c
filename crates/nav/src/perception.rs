//! The lidar perception model on the robot's belief map.

use appraise_gridworld::{
    FreeDistance, FrontierMap, FrontierSearch, OccupancyGrid, RayDirection, disc_collides,
    traverse_ray, traverse_ray_skipping_free_along,
};
use appraise_idiom::sensors::{LogConstants, LogisticIndicator, RangeLikelihood};
use appraise_idiom::{DecisionRng, PerceptionModel, Scalar, sample_distinct_indices};
use nalgebra::SVector;
use rand::RngExt;
use serde::{Deserialize, Serialize};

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

/// Beams for information gain drawn towards unknown cells (beyond the paper; see
/// [`LidarSettings::informative_beams`](crate::LidarSettings::informative_beams)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InformativeBeams {
    /// How far beyond the lidar range unknown cells count, metres (the reach of the predicted
    /// states; 1).
    pub reach: f64,
    /// The share of the draw kept uniform over all beams, in `0 ..= 1` (every beam keeps a
    /// chance; 1 is the paper's uniform draw).
    pub uniform_share: f64,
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

/// How [`LidarPerception::way_to_information`] finds the way to the nearest frontier (beyond the
/// paper; see [`NavSettings::frontier`](crate::NavSettings::frontier)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontierWay {
    /// The search (its clearance includes the robot's radius).
    pub search: FrontierSearch,
    /// The clearance of a second search when the first finds no frontier (the robot's radius).
    pub fallback_clearance: f64,
    /// The distance between the states of the way handed out (metres).
    pub spacing: f64,
    /// Frontier cells within this distance (metres) of a visited position
    /// ([`LidarPerception::with_visited`]) are given up; 0: none.
    pub unobservable_within: f64,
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
    /// the known-free cells there ([`traverse_ray_skipping_free_along`]) instead of stepping
    /// through each. Only the speed depends on it; samples from elsewhere read every cell.
    /// `None` (the default) is the plain traversal.
    pub fn with_focus(mut self, focus: Option<([f64; 2], f64)>) -> Self {
        self.focus = focus;
        self.free = std::sync::OnceLock::new();
        self
    }

    /// The same perception drawing the beams of information gain towards unknown cells as seen
    /// from `position` (`Some`), or uniformly (`None`, the paper). Beam `k` is drawn with
    /// probability `u / K + (1 − u) · n_k / Σ n`, `n_k` being the unknown cells the beam crosses
    /// within `range + reach` before a known wall, `u` the uniform share (uniform when no beam
    /// sees an unknown cell).
    pub fn with_informative_beams(mut self, from: Option<([f64; 2], InformativeBeams)>) -> Self {
        self.information_weights = from.map(|(position, ib)| {
            let spec = &self.belief.spec;
            let counts: Vec<f64> = self
                .directions
                .iter()
                .map(|&d| {
                    let mut n = 0usize;
                    traverse_ray(
                        spec,
                        position,
                        d,
                        self.likelihood.range + ib.reach,
                        |ix, iy, _| {
                            let p = self.belief.get_i64(ix, iy);
                            if p >= 1.0 {
                                return false;
                            }
                            if p > 0.0 {
                                n += 1;
                            }
                            true
                        },
                    );
                    n as f64
                })
                .collect();
            let total: f64 = counts.iter().sum();
            let k = counts.len() as f64;
            let u = if total > 0.0 { ib.uniform_share } else { 1.0 };
            let mut acc = 0.0;
            counts
                .iter()
                .map(|&n| {
                    acc += u / k
                        + if total > 0.0 {
                            (1.0 - u) * n / total
                        } else {
                            0.0
                        };
                    acc
                })
                .collect()
        });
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

/// A cell a map sample could be stopped at (belief above 0): its index, the distance along the
/// beam where the traversal met it (metres) and the probability of finding it occupied.
#[derive(Clone, Copy, Debug, Default)]
struct BeamCell {
    ix: i64,
    iy: i64,
    t: f64,
    p: f32,
}

/// The first [`BEAM_CELLS`] cells a map sample could be stopped at, in the order it met them
/// (`truncated` when there were more).
struct BeamCells {
    cells: [BeamCell; BEAM_CELLS],
    len: usize,
    truncated: bool,
}

/// How many cells [`BeamCells`] keeps: a sample that passes them walks the beam on.
const BEAM_CELLS: usize = 32;

impl Default for BeamCells {
    fn default() -> Self {
        Self {
            cells: [BeamCell::default(); BEAM_CELLS],
            len: 0,
            truncated: false,
        }
    }
}

impl BeamCells {
    #[inline]
    fn push(&mut self, cell: BeamCell) {
        if self.len < BEAM_CELLS {
            self.cells[self.len] = cell;
            self.len += 1;
        } else {
            self.truncated = true;
        }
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
        let Some(cum) = &self.information_weights else {
            return sample_distinct_indices(count, self.directions.len(), rng, out);
        };
        out.clear();
        let count = count.min(cum.len());
        let total = cum.last().copied().unwrap_or(1.0);
        let mut tries = 0;
        while out.len() < count && tries < 16 * count {
            tries += 1;
            let x = rng.random::<f64>() * total;
            let k = cum.partition_point(|&c| c <= x).min(cum.len() - 1) as u16;
            if !out.contains(&k) {
                out.push(k);
            }
        }
        while out.len() < count {
            let k = rng.random_range(0..cum.len()) as u16;
            if !out.contains(&k) {
                out.push(k);
            }
        }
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
        if count == 0 {
            return false;
        }
        let range = self.likelihood.range;
        if count == 1 {
            out.push(self.sample_memory_drawing(ctx, state, range, rng).0);
            return false;
        }
        let mut cells = BeamCells::default();
        let (first, drew) = self.sample_memory_walk(ctx, state, range, rng, 0, Some(&mut cells));
        out.push(first);
        if !drew {
            out.extend(std::iter::repeat_n(first, count - 1));
            return true;
        }
        // The further samples meet the cells the first one met, in the same order: they are
        // drawn at from its list, and only a sample that passes them all walks on.
        let passed_all = first.is_none() && !cells.truncated;
        let ray = &self.rays[*ctx as usize];
        for _ in 1..count {
            let replayed = cells.cells[..cells.len].iter().find_map(|c| {
                (c.p >= 1.0 || rng.random::<f32>() < c.p).then(|| self.hit_point(state, ray, c))
            });
            out.push(match replayed {
                Some(hit) => Some(hit),
                None if passed_all => None,
                None => {
                    self.sample_memory_walk(ctx, state, range, rng, cells.len, None)
                        .0
                }
            });
        }
        false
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
    /// knows to be free ([`disc_collides`] at points at most one cell apart, each disc grown by
    /// half that spacing so the discs cover the swept area).
    fn way_is_clear(&self, from: &SVector<f64, 2>, to: &SVector<f64, 2>) -> bool {
        let spacing = self.belief.spec.cell_size();
        let n = ((to - from).norm() / spacing).ceil().max(1.0) as usize;
        let r = self.indicator.d_min + 0.5 * spacing;
        (0..=n).all(|k| {
            let p = from + (to - from) * (k as f64 / n as f64);
            !disc_collides(self.belief, [p.x, p.y], r)
        })
    }

    /// The way to the nearest frontier of the belief map
    /// ([`appraise_gridworld::nearest_frontier_path`]), as states every `spacing` metres of arc
    /// length after the robot's own cell, ending at the frontier cell; `None` without frontier
    /// search or without a reachable frontier.
    fn way_to_information(&self, from: &SVector<f64, 2>) -> Option<Vec<SVector<f64, 2>>> {
        let f = self.frontier.as_ref()?;
        let from = [from.x, from.y];
        let map = FrontierMap::without_frontiers_near(
            self.belief,
            FrontierMap::reach_of(&f.search),
            self.visited,
            f.unobservable_within,
        );
        let path = map.nearest_path(from, &f.search).or_else(|| {
            let mut search = f.search;
            search.clearance = f.fallback_clearance;
            map.nearest_path(from, &search)
        })?;
        let mut way = Vec::new();
        let mut arc = 0.0;
        let mut next = f.spacing;
        for w in path.waypoints.windows(2) {
            arc += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            if arc >= next {
                way.push(SVector::<f64, 2>::new(w[1][0], w[1][1]));
                next = arc + f.spacing;
            }
        }
        let last = *path.waypoints.last().expect("a way has a cell");
        if way.last().is_none_or(|p| (p.x, p.y) != (last[0], last[1])) {
            way.push(SVector::<f64, 2>::new(last[0], last[1]));
        }
        Some(way)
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

    /// A map sample along beam `ctx` from `state` up to `range` metres (the first cell it samples
    /// occupied), and whether a random draw was taken on the way.
    fn sample_memory_drawing(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        range: f64,
        rng: &mut DecisionRng,
    ) -> (Option<[f64; 2]>, bool) {
        self.sample_memory_walk(ctx, state, range, rng, 0, None)
    }

    /// Whether every beam from `state` ends within `reach` metres in cells the belief map knows
    /// to be free, by the free distance of the state's cell alone: the walk of
    /// [`traverse_ray_skipping_free_along`] would end at its first jump, past the reach, without
    /// a cell visited or a draw taken (its jump, `(k − 1 − 10⁻⁶)` cells times a stretch of at
    /// least 1, beyond its range of at most `reach` in cells). The same sample, `None`, without
    /// the walk; `false` without free-space skipping.
    #[inline]
    fn reach_is_known_free(&self, state: &SVector<f64, 2>, reach: f64) -> bool {
        if self.focus.is_none() {
            return false;
        }
        let free = self
            .free
            .get_or_init(|| FreeDistance::of(self.belief, self.focus));
        let spec = &self.belief.spec;
        let k = free.at(spec, [state[0], state[1]]);
        k >= 3 && (f64::from(k) - 1.0 - 1e-6) > reach * spec.resolution
    }

    /// [`sample_memory_drawing`](Self::sample_memory_drawing) that passes the first `skip` cells
    /// it could be stopped at (belief above 0) without a draw, as a sample that was drawn free
    /// there already; with `cells`, each cell it could be stopped at is listed, the hit last.
    fn sample_memory_walk(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        range: f64,
        rng: &mut DecisionRng,
        mut skip: usize,
        mut cells: Option<&mut BeamCells>,
    ) -> (Option<[f64; 2]>, bool) {
        let spec = &self.belief.spec;
        let mut hit = None;
        let mut drew = false;
        let ray = &self.rays[*ctx as usize];
        let wall = self.reading.wall_belief as f32;
        let visit = |ix: i64, iy: i64, t: f64| {
            let mut p = self.belief.get_i64(ix, iy);
            if p <= 0.0 {
                return true;
            }
            if skip > 0 {
                skip -= 1;
                return true;
            }
            if p >= 1.0 {
                p = wall;
            }
            let cell = BeamCell { ix, iy, t, p };
            if let Some(cells) = cells.as_mut() {
                cells.push(cell);
            }
            if p >= 1.0 || {
                drew = true;
                rng.random::<f32>() < p
            } {
                hit = Some(self.hit_point(state, ray, &cell));
                return false;
            }
            true
        };
        let origin = [state[0], state[1]];
        if self.focus.is_some() {
            let free = self
                .free
                .get_or_init(|| FreeDistance::of(self.belief, self.focus));
            traverse_ray_skipping_free_along(spec, origin, ray, range, free, visit);
        } else {
            traverse_ray(spec, origin, self.directions[*ctx as usize], range, visit);
        }
        (hit, drew)
    }

    /// Where a map sample from `state` that stops at `cell` puts the obstacle.
    #[inline]
    fn hit_point(&self, state: &SVector<f64, 2>, ray: &RayDirection, cell: &BeamCell) -> [f64; 2] {
        if self.reading.distance_to_cell_entry {
            let (sin, cos) = ray.sin_cos();
            [state[0] + cell.t * cos, state[1] + cell.t * sin]
        } else {
            self.belief.spec.cell_center_i64(cell.ix, cell.iy)
        }
    }

    #[inline]
    fn distance<S: Scalar>(&self, memory: &Option<[f64; 2]>, state: &SVector<S, 2>) -> S {
        match memory {
            Some(h) => {
                let dx = state[0] - S::from(h[0]);
                let dy = state[1] - S::from(h[1]);
                let d2 = dx * dx + dy * dy;
                if d2.value() > 1e-18 {
                    d2.sqrt()
                } else {
                    S::zero()
                }
            }
            None => S::from(self.likelihood.range),
        }
    }
}

#[cfg(test)]
mod frontier_tests {
    use super::*;
    use appraise_gridworld::{FREE, GridSpec, OCCUPIED, UNKNOWN};
    use appraise_idiom::sensors::{LogisticIndicator, RangeLikelihood};

    /// A known 2 m x 2 m room walled on three sides, open to unknown space at x >= 2 m.
    pub(super) fn room() -> OccupancyGrid {
        let spec = GridSpec {
            width: 100,
            height: 50,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let mut g = OccupancyGrid::filled(spec, UNKNOWN);
        for iy in 0..50 {
            for ix in 0..50 {
                let wall = ix < 3 || !(3..47).contains(&iy);
                g.set(ix, iy, if wall { OCCUPIED } else { FREE });
            }
        }
        g
    }

    pub(super) fn lidar(g: &OccupancyGrid) -> LidarPerception<'_> {
        LidarPerception::new(
            g,
            360,
            RangeLikelihood {
                range: 2.0,
                sigma_hit: 0.1,
                p_hit: 0.99999,
                p_rand: 1e-5,
            },
            LogisticIndicator {
                scale: 500.0,
                d_min: 0.2,
            },
        )
    }

    /// The frontier search of the tests: a 0.2 m robot, states 0.5 m apart.
    fn way(unobservable_within: f64) -> FrontierWay {
        FrontierWay {
            search: FrontierSearch {
                clearance: 0.25,
                prefer: 0.5,
                centring: 4.0,
                min_cluster_cells: 5,
                lookahead: 0.5,
            },
            fallback_clearance: 0.2,
            spacing: 0.5,
            unobservable_within,
        }
    }

    #[test]
    fn the_way_to_information_ends_at_the_frontier_in_evenly_spaced_states() {
        let g = room();
        let from = SVector::<f64, 2>::new(0.5, 1.0);
        // Off by default: the paper's perception knows of no such way.
        assert!(lidar(&g).way_to_information(&from).is_none());
        let way = way(0.0);
        let p = lidar(&g).with_frontier(Some(way));
        let states = p
            .way_to_information(&from)
            .expect("the open side is a frontier");
        let last = states.last().unwrap();
        assert!((1.96..2.0).contains(&last.x), "{last:?}");
        assert!(states.len() >= 3, "{states:?}");
        for w in states.windows(2) {
            let d = (w[1] - w[0]).norm();
            assert!(d <= 0.5 * std::f64::consts::SQRT_2 + 1e-9, "{d}");
        }
        // A fully known map has no frontier.
        let mut known = g.clone();
        for c in known.cells.iter_mut() {
            if *c == UNKNOWN {
                *c = OCCUPIED;
            }
        }
        assert!(
            lidar(&known)
                .with_frontier(Some(way))
                .way_to_information(&from)
                .is_none()
        );
    }

    /// With `unobservable_within`, a frontier the robot has stood next to is given up: the way
    /// leads to the next frontier, or there is none.
    #[test]
    fn frontiers_next_to_visited_positions_are_given_up() {
        let mut g = room();
        // An unknown pocket inside the room, left of the robot.
        for iy in 20..25 {
            for ix in 10..15 {
                g.set(ix, iy, UNKNOWN);
            }
        }
        let from = SVector::<f64, 2>::new(0.9, 0.9);
        let end = |within, visited: &[[f64; 2]]| {
            let p = lidar(&g)
                .with_frontier(Some(way(within)))
                .with_visited(visited);
            *p.way_to_information(&from)
                .expect("a frontier")
                .last()
                .unwrap()
        };
        let visited = [[0.5, 0.7], [0.9, 0.9]];
        // The pocket (x in [0.4, 0.6) m) is the nearest frontier ...
        for (within, visited) in [(0.0, &visited[..]), (0.5, &[][..])] {
            let e = end(within, visited);
            assert!(e.x < 0.7, "{within}: {e:?}");
        }
        // ... until the robot has stood within 0.5 m of all of its frontier cells.
        let e = end(0.5, &visited);
        assert!((1.96..2.0).contains(&e.x), "{e:?}");
    }
}

#[cfg(test)]
mod reference_reading_tests {
    use super::*;
    use crate::{NavSettings, planning_model, progress_memory};
    use appraise_gridworld::{FREE, GridSpec, OCCUPIED, UNKNOWN};
    use appraise_idiom::{PlanningModel, stream_rng};

    /// A free 4 m x 1 m strip with a known wall column at x in [2, 2.04).
    fn strip() -> OccupancyGrid {
        let spec = GridSpec {
            width: 100,
            height: 25,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let mut g = OccupancyGrid::filled(spec, FREE);
        for iy in 0..25 {
            g.set(50, iy, OCCUPIED);
        }
        g
    }

    fn lidar(g: &OccupancyGrid, reading: BeamReading) -> LidarPerception<'_> {
        let s = NavSettings::paper_goal_seeking();
        LidarPerception::new(g, 360, s.range_likelihood(), s.indicator()).with_reading(reading)
    }

    const EAST: u16 = 0;

    /// A free grid of `spec` with `boxes` rectangles, each of sides below `max_side` cells and
    /// of one of `values`, placed by draws from `pick`.
    fn with_boxes(
        spec: GridSpec,
        mut pick: DecisionRng,
        boxes: usize,
        max_side: usize,
        values: &[f32],
    ) -> OccupancyGrid {
        use rand::RngExt;
        let mut g = OccupancyGrid::filled(spec, FREE);
        for _ in 0..boxes {
            let (cx, cy) = (
                pick.random_range(0..spec.width),
                pick.random_range(0..spec.height),
            );
            let (w, h) = (
                pick.random_range(1..max_side),
                pick.random_range(1..max_side),
            );
            let v = values[pick.random_range(0..values.len())];
            for iy in cy..(cy + h).min(spec.height) {
                for ix in cx..(cx + w).min(spec.width) {
                    g.set(ix, iy, v);
                }
            }
        }
        g
    }

    /// Corrections 6: the hit is where the beam enters the wall cell (x = 2.00), not its centre
    /// (x = 2.02).
    #[test]
    fn distance_to_cell_entry_measures_to_where_the_beam_enters() {
        let g = strip();
        let from = SVector::<f64, 2>::new(1.0, 0.5);
        let mut rng = stream_rng(1, 0);
        let centre = lidar(&g, BeamReading::default()).sample_memory(&EAST, &from, &mut rng);
        let entry = lidar(
            &g,
            BeamReading {
                distance_to_cell_entry: true,
                ..BeamReading::default()
            },
        )
        .sample_memory(&EAST, &from, &mut rng);
        assert!((centre.unwrap()[0] - 2.02).abs() < 1e-9, "{centre:?}");
        assert!((entry.unwrap()[0] - 2.0).abs() < 1e-9, "{entry:?}");
    }

    /// Corrections 11: with walls at 0.99 a map sample passes a known wall about 1 % of the
    /// time; at 1 never.
    #[test]
    fn wall_belief_below_one_lets_map_samples_pass_known_walls() {
        let g = strip();
        let from = SVector::<f64, 2>::new(1.0, 0.5);
        let passes = |wall_belief: f64| {
            let p = lidar(
                &g,
                BeamReading {
                    wall_belief,
                    ..BeamReading::default()
                },
            );
            let mut rng = stream_rng(2, 0);
            (0..20_000)
                .filter(|_| {
                    p.sample_memory(&EAST, &from, &mut rng)
                        .is_none_or(|h| h[0] > 2.04)
                })
                .count()
        };
        assert_eq!(passes(1.0), 0);
        let n = passes(0.99);
        assert!((120..280).contains(&n), "{n} of 20000");
    }

    /// Corrections 2: under the hit model alone a reading far from the sampled distance costs
    /// hundreds of nats; the mixture floors it near log(P_rand / range).
    #[test]
    fn information_hit_only_drops_the_random_floor() {
        let g = strip();
        let from = SVector::<f64, 2>::new(1.0, 0.5);
        let memory = Some([2.02, 0.5]);
        let mixture = lidar(&g, BeamReading::default());
        let hit_only = lidar(
            &g,
            BeamReading {
                information_hit_only: true,
                ..BeamReading::default()
            },
        );
        let l_mix: f64 = mixture.reading_log_likelihood(3.5, &EAST, &memory, &from);
        let l_hit: f64 = hit_only.reading_log_likelihood(3.5, &EAST, &memory, &from);
        assert!(l_mix > -14.0, "{l_mix}");
        assert!(l_hit < -100.0, "{l_hit}");
        // Near the sampled distance the two agree (the hit term dominates the mixture).
        let near_mix: f64 = mixture.reading_log_likelihood(1.0, &EAST, &memory, &from);
        let near_hit: f64 = hit_only.reading_log_likelihood(1.0, &EAST, &memory, &from);
        assert!((near_mix - near_hit).abs() < 1e-3);
    }

    /// The likelihoods of several readings against one memory sample (the distance and the
    /// normaliser computed once) are those of one reading at a time, to the last bit, with the
    /// mixture and under the hit model alone, for a hit and for no hit within range.
    #[test]
    fn readings_against_one_memory_sample_are_each_reading_alone() {
        use appraise_idiom::{Grad, GradExt};
        let g = strip();
        let from = SVector::<Grad<2>, 2>::new(Grad::variable(1.0, 0), Grad::variable(0.5, 1));
        let readings = [0.0, 0.4, 0.98, 1.0, 1.03, 2.5, 3.99];
        for hit_only in [false, true] {
            let p = lidar(
                &g,
                BeamReading {
                    information_hit_only: hit_only,
                    ..BeamReading::default()
                },
            );
            for memory in [Some([2.02, 0.5]), Some([1.3, 0.9]), None] {
                let mut together = Vec::new();
                p.reading_log_likelihoods(&readings, &EAST, &memory, &from, &mut together);
                assert_eq!(together.len(), readings.len());
                for (&r, t) in readings.iter().zip(&together) {
                    let alone = p.reading_log_likelihood(r, &EAST, &memory, &from);
                    assert_eq!(t.re.to_bits(), alone.re.to_bits(), "{memory:?} r {r}");
                    for (a, b) in t.gradient().iter().zip(alone.gradient()) {
                        assert_eq!((a + 0.0).to_bits(), (b + 0.0).to_bits(), "{memory:?} r {r}");
                    }
                }
            }
        }
    }

    /// A beam that meets only cells the map is certain of gives one sample, repeated and
    /// flagged, without a random draw; a beam through uncertain cells gives what as many single
    /// samples would, and leaves the random stream where they would.
    #[test]
    fn memory_samples_of_a_certain_beam_are_one_sample_repeated() {
        use rand::RngExt;
        let mut g = strip();
        let from = SVector::<f64, 2>::new(1.0, 0.5);
        let certain = lidar(&g, BeamReading::default());
        let mut rng = stream_rng(3, 0);
        let mut out = Vec::new();
        assert!(certain.sample_memories(&EAST, &from, 3, &mut rng, &mut out));
        assert_eq!(out, vec![Some([2.02, 0.5]); 3]);
        assert_eq!(rng.random::<u64>(), stream_rng(3, 0).random::<u64>());
        // Under a wall belief below 1 even the known wall is a draw.
        let doubtful = lidar(
            &g,
            BeamReading {
                wall_belief: 0.99,
                ..BeamReading::default()
            },
        );
        out.clear();
        assert!(!doubtful.sample_memories(&EAST, &from, 3, &mut rng, &mut out));
        // Uncertain cells in front of the wall.
        for ix in 30..50 {
            g.set(ix, 12, 0.5);
        }
        let uncertain = lidar(&g, BeamReading::default());
        for seed in 0..50 {
            let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
            out.clear();
            assert!(!uncertain.sample_memories(&EAST, &from, 3, &mut a, &mut out));
            let single: Vec<_> = (0..3)
                .map(|_| uncertain.sample_memory(&EAST, &from, &mut b))
                .collect();
            assert_eq!(out, single, "seed {seed}");
            assert_eq!(a.random::<u64>(), b.random::<u64>(), "seed {seed}");
        }
    }

    /// The further memory samples of a beam, drawn at from the cells the first one met, are the
    /// samples that walking the beam each time gives, with the random stream left in the same
    /// place: over maps of many faint cells (so that samples pass more than the 32 listed cells
    /// and walk on), uncertain walls, the plain and the skipping traversal, hits at cell
    /// centres and cell entries, and 2 to 6 samples.
    #[test]
    fn memory_samples_drawn_from_the_first_ones_cells_are_walked_samples() {
        use rand::RngExt;
        let spec = GridSpec {
            width: 120,
            height: 120,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let mut shared = (0usize, 0usize, 0usize); // samples, distinct from the first, walked on
        for map in 0..6u64 {
            let g = with_boxes(
                spec,
                stream_rng(map, 99),
                40,
                30,
                &[OCCUPIED, UNKNOWN, 0.02, 0.05, 0.3, FREE],
            );
            for (k, reading) in [
                BeamReading::default(),
                BeamReading {
                    wall_belief: 0.9,
                    distance_to_cell_entry: true,
                    ..BeamReading::default()
                },
            ]
            .into_iter()
            .enumerate()
            {
                for focus in [None, Some(([2.4, 2.4], 6.0))] {
                    let lidar = lidar(&g, reading).with_focus(focus);
                    for case in 0..120u64 {
                        let mut at = stream_rng(map * 1000 + case, 7);
                        let from = SVector::<f64, 2>::new(
                            at.random_range(0.2..4.6),
                            at.random_range(0.2..4.6),
                        );
                        let beam = at.random_range(0..360u16);
                        let count = at.random_range(2..7usize);
                        let seed = map * 10_000 + case * 10 + k as u64;
                        let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
                        let mut out = Vec::new();
                        let once = lidar.sample_memories(&beam, &from, count, &mut a, &mut out);
                        let (first, drew) = lidar.sample_memory_drawing(&beam, &from, 4.0, &mut b);
                        let mut walked = vec![first];
                        walked
                            .extend((1..count).map(|_| lidar.sample_memory(&beam, &from, &mut b)));
                        assert_eq!(out, walked, "map {map} case {case} reading {k} {focus:?}");
                        assert_eq!(once, !drew);
                        assert_eq!(
                            a.random::<u64>(),
                            b.random::<u64>(),
                            "map {map} case {case}"
                        );
                        shared.0 += count - 1;
                        shared.1 += walked[1..].iter().filter(|&&w| w != first).count();
                        let d = |m: &Option<[f64; 2]>| {
                            m.map_or(f64::INFINITY, |h| (h[0] - from.x).hypot(h[1] - from.y))
                        };
                        shared.2 += walked[1..].iter().filter(|w| d(w) > d(&first)).count();
                    }
                }
            }
        }
        // The cases reach every branch: samples that differ from the first, and samples that
        // pass the first one's hit (or its 32 listed cells) and walk on.
        assert!(shared.1 > 200 && shared.2 > 100, "{shared:?}");
    }

    /// A constraint's map sample from a state whose cell's free distance covers the reach is
    /// `None` without a walk (`reach_is_known_free`): the sample and the random state are the
    /// walk's, over states near walls, unknown and faint cells and far from them, and reaches
    /// from 0.3 to 1.5 m.
    #[test]
    fn constraint_samples_far_from_the_unknown_are_the_walks() {
        use rand::RngExt;
        let spec = GridSpec {
            width: 200,
            height: 200,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let g = with_boxes(spec, stream_rng(3, 99), 12, 20, &[OCCUPIED, UNKNOWN, 0.05]);
        let mut fired = (0usize, 0usize);
        for case in 0..3000u64 {
            let mut at = stream_rng(case, 7);
            let reach = at.random_range(0.3..1.5);
            let reading = BeamReading {
                constraint_reach: Some(reach),
                ..BeamReading::default()
            };
            let lidar = lidar(&g, reading).with_focus(Some(([4.0, 4.0], 4.0)));
            let from = SVector::<f64, 2>::new(at.random_range(0.1..7.9), at.random_range(0.1..7.9));
            let free = lidar.reach_is_known_free(&from, reach);
            if free {
                fired.0 += 1;
            } else {
                fired.1 += 1;
            }
            let (mut a, mut b) = (stream_rng(case, 1), stream_rng(case, 1));
            for _ in 0..8 {
                let beam = at.random_range(0..360u16);
                let sample = lidar.sample_constraint_memory(&beam, &from, &mut a);
                let (walked, _) = lidar.sample_memory_drawing(&beam, &from, reach, &mut b);
                assert_eq!(sample, walked, "case {case} beam {beam}");
                if free {
                    assert_eq!(sample, None, "case {case}");
                }
            }
            assert_eq!(a.random::<u64>(), b.random::<u64>(), "case {case}");
        }
        assert!(fired.0 > 300 && fired.1 > 300, "{fired:?}");
    }

    /// `lidar.truncate_constraint_beams`: a constraint's map sample stops at the constraint
    /// reach, so a wall past it is not found; the constraint indicator of the readings is the
    /// same (exactly 1) either way, reading by reading; a wall within the reach is found.
    #[test]
    fn truncated_constraint_beams_give_the_same_indicator() {
        use rand::RngExt;
        let g = strip();
        let mut settings = NavSettings::paper_goal_seeking();
        settings.lidar.truncate_constraint_beams = true;
        let reach = settings.constraint_reach();
        assert!(
            (reach - (0.35 + 37.0 / 500.0 + 0.9)).abs() < 1e-12,
            "{reach}"
        );
        let truncated = lidar(&g, settings.beam_reading());
        let full = lidar(&g, BeamReading::default());
        let far = SVector::<f64, 2>::new(0.5, 0.5);
        let near = SVector::<f64, 2>::new(1.0, 0.5);
        let mut rng = stream_rng(5, 0);
        assert_eq!(
            truncated.sample_constraint_memory(&EAST, &far, &mut rng),
            None
        );
        assert_eq!(
            full.sample_constraint_memory(&EAST, &far, &mut rng),
            Some([2.02, 0.5])
        );
        assert_eq!(
            truncated.sample_constraint_memory(&EAST, &near, &mut rng),
            Some([2.02, 0.5])
        );
        // The full map sample is still what the information gain reads.
        assert_eq!(
            truncated.sample_memory(&EAST, &far, &mut rng),
            Some([2.02, 0.5])
        );
        for seed in 0..3000 {
            let seed = stream_rng(seed, 2).random::<u64>();
            let mut a = stream_rng(seed, 0);
            let mut b = stream_rng(seed, 0);
            let ra: f64 = truncated.sample_reading(&EAST, &None, &far, &mut a);
            let rb: f64 = full.sample_reading(&EAST, &Some([2.02, 0.5]), &far, &mut b);
            let (ia, ib): (f64, f64) = (
                truncated.constraint_indicator(ra),
                full.constraint_indicator(rb),
            );
            assert_eq!(ia.to_bits(), ib.to_bits(), "seed {seed}: {ra} {rb}");
        }
    }

    /// `lidar.constraint_reach_sd`: the reach is `d_min + 37 / P_z_C_scale + k σ_hit`; a wall
    /// between the reaches at 6 and 9 standard deviations is found at 9 only, one nearer at
    /// both, and a hit reading `k` standard deviations short of either reach (a share `Φ(−k)`
    /// of the readings from a wall there) still gives the indicator exactly 1.
    #[test]
    fn a_shorter_constraint_reach_misses_only_walls_past_it() {
        let g = strip();
        let mut settings = NavSettings::paper_goal_seeking();
        settings.lidar.truncate_constraint_beams = true;
        let nine = settings.clone();
        settings.lidar.constraint_reach_sd = 6.0;
        let six = settings;
        assert_eq!(nine.lidar.constraint_reach_sd, 9.0, "the default");
        let (r9, r6) = (nine.constraint_reach(), six.constraint_reach());
        assert!((r9 - r6 - 0.3).abs() < 1e-12, "{r9} {r6}");
        let (long, short) = (
            lidar(&g, nine.beam_reading()),
            lidar(&g, six.beam_reading()),
        );
        let mut rng = stream_rng(5, 0);
        // The wall's cell starts at x = 2.0: 1.15 m ahead of x = 0.85, between the reaches
        // (1.024 and 1.324 m); 0.6 m ahead of x = 1.4, within both.
        let between = SVector::<f64, 2>::new(0.85, 0.5);
        let within = SVector::<f64, 2>::new(1.4, 0.5);
        assert_eq!(
            long.sample_constraint_memory(&EAST, &between, &mut rng),
            Some([2.02, 0.5])
        );
        assert_eq!(
            short.sample_constraint_memory(&EAST, &between, &mut rng),
            None
        );
        for l in [&long, &short] {
            assert_eq!(
                l.sample_constraint_memory(&EAST, &within, &mut rng),
                Some([2.02, 0.5])
            );
        }
        let sigma = six.lidar.sigma_hit;
        for (s, reach) in [(&nine, r9), (&six, r6)] {
            let k = s.lidar.constraint_reach_sd;
            let i = short.constraint_indicator(reach - k * sigma);
            assert_eq!(i, 1.0, "k {k}");
            // ... and the slope starts within a standard deviation below that.
            assert!(
                short.constraint_indicator(reach - (k + 1.0) * sigma) < 1.0,
                "k {k}"
            );
        }
    }

    /// `lidar.certain_constraint_readings`: from a state, with the same random state, the
    /// indicator of a beam that meets nothing is the one the full reading gives, to the bit,
    /// whenever the mixture picks a random reading (the same draws then follow), and 1 (as the
    /// full reading's) otherwise, values and derivatives; a memory sample near enough for a
    /// hit reading to matter, and a beam model whose hit readings can reach the indicator's
    /// slope, are read in full, with the same draws.
    #[test]
    fn certain_constraint_readings_give_the_same_indicators() {
        use appraise_idiom::{Grad, GradExt};
        use rand::RngExt;
        let g = strip();
        let mut settings = NavSettings::paper_goal_seeking();
        // A random reading every third draw, so both branches are met often.
        settings.lidar.p_hit = 0.7;
        settings.lidar.p_rand = 0.3;
        let with = |s: &NavSettings, on: bool| {
            let reading = BeamReading {
                certain_constraint_readings: on,
                ..BeamReading::default()
            };
            LidarPerception::new(&g, 360, s.range_likelihood(), s.indicator()).with_reading(reading)
        };
        let (short, full) = (with(&settings, true), with(&settings, false));
        let at = SVector::<f64, 2>::new(0.5, 0.5);
        let dual = SVector::<Grad<2>, 2>::new(Grad::variable(0.5, 0), Grad::variable(0.5, 1));
        let (mut random, mut below_one) = (0, 0);
        for seed in 0..4000 {
            let seed = stream_rng(seed, 3).random::<u64>();
            let (mut a, mut b) = (stream_rng(seed, 0), stream_rng(seed, 0));
            let ia: f64 = short.sample_constraint_indicator(&EAST, &None, &at, &mut a);
            let ib: f64 = full.sample_constraint_indicator(&EAST, &None, &at, &mut b);
            assert_eq!(ia.to_bits(), ib.to_bits(), "seed {seed}");
            // The random branch was taken exactly when the two streams are in step after it.
            if a.random::<u64>() == b.random::<u64>() {
                random += 1;
            }
            below_one += usize::from(ia < 1.0);
            let (mut a, mut b) = (stream_rng(seed, 0), stream_rng(seed, 0));
            let da = short.sample_constraint_indicator(&EAST, &None, &dual, &mut a);
            let db = full.sample_constraint_indicator(&EAST, &None, &dual, &mut b);
            assert_eq!(da.value().to_bits(), db.value().to_bits(), "seed {seed}");
            assert_eq!(da.gradient(), db.gradient(), "seed {seed}");
            // Near a wall the reading is drawn in full: the same value and draws.
            let wall = Some([0.6, 0.5]);
            let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
            let wa: f64 = short.sample_constraint_indicator(&EAST, &wall, &at, &mut a);
            let wb: f64 = full.sample_constraint_indicator(&EAST, &wall, &at, &mut b);
            assert_eq!(wa.to_bits(), wb.to_bits(), "seed {seed}");
            assert_eq!(a.random::<u64>(), b.random::<u64>(), "seed {seed}");
        }
        // Both branches were met; random readings below the reach of the indicator's slope give
        // values below 1.
        assert!((900..1500).contains(&random), "{random}");
        assert!(below_one > 50, "{below_one}");
        // A lidar range of 1 m: a hit reading from the range can fall to 1 − 1.4 m, within the
        // indicator's slope, so every reading is drawn in full.
        settings.lidar.range = 1.0;
        let (short, full) = (with(&settings, true), with(&settings, false));
        for seed in 0..200 {
            let (mut a, mut b) = (stream_rng(seed, 4), stream_rng(seed, 4));
            let ia: f64 = short.sample_constraint_indicator(&EAST, &None, &at, &mut a);
            let ib: f64 = full.sample_constraint_indicator(&EAST, &None, &at, &mut b);
            assert_eq!(ia.to_bits(), ib.to_bits(), "seed {seed}");
            assert_eq!(a.random::<u64>(), b.random::<u64>(), "seed {seed}");
        }
    }

    /// Corrections 12: progress memory holds the current state first when asked.
    #[test]
    fn progress_memory_can_include_the_current_state() {
        let mut s = NavSettings::paper_goal_seeking();
        let model = planning_model(&s, [3.0, 0.0]);
        let history = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        let xs = |s: &NavSettings| -> Vec<f64> {
            progress_memory(s, &model, &history, [3.0, 0.0])
                .iter()
                .map(|g| g.mean.x)
                .collect()
        };
        assert_eq!(xs(&s), vec![2.0, 1.0, 0.0]);
        s.progress_memory_includes_current = true;
        assert_eq!(xs(&s), vec![3.0, 2.0, 1.0, 0.0]);
        assert_eq!(
            progress_memory(&s, &model, &history, [3.0, 0.0])[0].sd,
            model.current_state().sd
        );
        // Corrections 5: nothing remembered at decision 3 (three past positions) and 4.
        s.progress_reference_slice = true;
        assert!(xs(&s).is_empty());
    }
}

#[cfg(test)]
mod informative_beam_tests {
    use super::frontier_tests::{lidar, room};
    use super::*;
    use appraise_idiom::{AppraisalParams, information_gain, stream_rng};

    const FROM: [f64; 2] = [0.5, 1.0];

    #[test]
    fn informative_beams_face_the_unknown_and_uniform_ones_do_not() {
        let g = room();
        let all_in = |p: &LidarPerception, seed: u64| {
            let mut rng = stream_rng(seed, 1);
            let mut out = Vec::new();
            (0..50).all(|_| {
                p.sample_information_contexts(6, &mut rng, &mut out);
                assert_eq!(out.len(), 6);
                let mut d = out.clone();
                d.sort();
                d.dedup();
                assert_eq!(d.len(), 6, "distinct beams");
                // A beam from FROM crosses unknown cells within 3 m iff it reaches x = 2 m.
                out.iter().all(|&k| (k as f64).to_radians().cos() > 0.49)
            })
        };
        let focused = lidar(&g).with_informative_beams(Some((
            FROM,
            InformativeBeams {
                reach: 1.0,
                uniform_share: 0.0,
            },
        )));
        assert!(all_in(&focused, 7));
        assert!(
            !all_in(&lidar(&g), 7),
            "the paper's uniform draw looks everywhere"
        );
        // Uniform share 1 is the uniform draw again (other random numbers, same distribution).
        let uniform = lidar(&g).with_informative_beams(Some((
            FROM,
            InformativeBeams {
                reach: 1.0,
                uniform_share: 1.0,
            },
        )));
        assert!(!all_in(&uniform, 7));
    }

    #[test]
    fn information_gain_with_informative_beams_does_not_vanish() {
        let g = room();
        let params = AppraisalParams {
            info_gain_scale_factor: 1.0,
            ..AppraisalParams::paper_goal_seeking()
        };
        let z = SVector::<f64, 2>::new(FROM[0], FROM[1]);
        let gains = |p: &LidarPerception| -> Vec<f64> {
            let mut rng = stream_rng(11, 2);
            let mut ctx = Vec::new();
            (0..40)
                .map(|_| information_gain(&params, p, &z, &mut rng, &mut ctx))
                .collect()
        };
        let uniform = gains(&lidar(&g));
        let focused = gains(&lidar(&g).with_informative_beams(Some((
            FROM,
            InformativeBeams {
                reach: 1.0,
                uniform_share: 0.2,
            },
        ))));
        let zeros = |v: &[f64]| v.iter().filter(|&&x| x < 1e-9).count();
        assert!(zeros(&uniform) >= 3, "uniform: {uniform:?}");
        assert_eq!(zeros(&focused), 0, "informative: {focused:?}");
    }
}
