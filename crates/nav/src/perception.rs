//! The lidar perception model on the robot's belief map.

use appraise_gridworld::{OccupancyGrid, disc_collides, traverse_ray};
use appraise_idiom::sensors::{LogisticIndicator, RangeLikelihood};
use appraise_idiom::{DecisionRng, PerceptionModel, Scalar, sample_distinct_indices};
use nalgebra::SVector;
use rand::RngExt;
use std::sync::atomic::{AtomicU64, Ordering};

/// A 360-beam lidar reasoning over the belief map (docs/reference-notes.md "Appraisals"):
///
/// * a context is one beam direction `k · resolution`;
/// * a map sample along a beam walks the cells the beam crosses (exact Amanatides-Woo traversal)
///   and makes each cell with belief `p > 0` occupied with probability `p`; the first occupied
///   cell is the hit (cells outside the map count as occupied);
/// * the reading is the distance from the position to the hit cell's centre under the
///   [`RangeLikelihood`] beam model (range maximum when nothing is hit);
/// * `I_c = σ(P_z_C_scale · (reading − d_min))` with `d_min = robot_radius + distance_buffer`.
///
/// Map samples walk the beam over a per-decision cache of the belief map, one bit per cell
/// ("not known free") packed in 8 × 8-cell tiles filled on first use, so the free cells the beam
/// crosses cost a bit test in a few kilobytes instead of a load from the whole map; the cells
/// visited, the values sampled and the random draws are those of the plain traversal
/// ([`sample_memory_uncached`](Self::sample_memory_uncached)).
#[derive(Debug)]
pub struct LidarPerception<'m> {
    belief: &'m OccupancyGrid,
    tiles: NonFreeTiles,
    directions: Vec<f64>,
    /// The beam model.
    pub likelihood: RangeLikelihood,
    /// The constraint indicator.
    pub indicator: LogisticIndicator,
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
        let directions = (0..beams)
            .map(|k| k as f64 * std::f64::consts::TAU / beams as f64)
            .collect();
        Self {
            belief,
            tiles: NonFreeTiles::new(belief),
            directions,
            likelihood,
            indicator,
        }
    }

    /// [`PerceptionModel::sample_memory`] by the plain traversal of the belief map, without the
    /// per-decision cache: the same cells, values and random draws, only slower (the reference
    /// the cache is tested and benchmarked against).
    pub fn sample_memory_uncached(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Option<[f64; 2]> {
        let spec = &self.belief.spec;
        let mut hit = None;
        // The tile of the last cell and its word: consecutive cells mostly share a tile.
        let mut tile = usize::MAX;
        let mut word = 0u64;
        traverse_ray(
            spec,
            [state[0], state[1]],
            self.directions[*ctx as usize],
            self.likelihood.range,
            |ix, iy, _| {
                if spec.contains_cell(ix, iy) {
                    let (x, y) = (ix as usize, iy as usize);
                    let t = (y >> 3) * self.tiles.tiles_x + (x >> 3);
                    if t != tile {
                        tile = t;
                        word = self.tiles.word(t, self.belief);
                    }
                    if (word >> (((y & 7) << 3) | (x & 7))) & 1 == 0 {
                        // Known free (`p <= 0`): the plain traversal passes it without a draw.
                        return true;
                    }
                }
                let p = self.belief.get_i64(ix, iy);
                if p <= 0.0 {
                    return true;
                }
                if p >= 1.0 || rng.random::<f32>() < p {
                    hit = Some(spec.cell_center_i64(ix, iy));
                    return false;
                }
                true
            },
        );
        hit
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

    fn sample_memory(
        &self,
        ctx: &u16,
        state: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Option<[f64; 2]> {
        let spec = &self.belief.spec;
        let mut hit = None;
        traverse_ray(
            spec,
            [state[0], state[1]],
            self.directions[*ctx as usize],
            self.likelihood.range,
            |ix, iy, _| {
                let p = self.belief.get_i64(ix, iy);
                if p <= 0.0 {
                    return true;
                }
                if p >= 1.0 || rng.random::<f32>() < p {
                    hit = Some(spec.cell_center_i64(ix, iy));
                    return false;
                }
                true
            },
        );
        hit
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
        self.likelihood
            .log_likelihood(reading, self.distance(memory, state))
    }

    fn sample_prior_reading(&self, _ctx: &u16, rng: &mut DecisionRng) -> f64 {
        self.likelihood.sample_prior(rng)
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.indicator.eval(reading)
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
}

impl Clone for LidarPerception<'_> {
    /// A clone with an empty cache (it fills again on use).
    fn clone(&self) -> Self {
        Self {
            belief: self.belief,
            tiles: NonFreeTiles::new(self.belief),
            directions: self.directions.clone(),
            likelihood: self.likelihood,
            indicator: self.indicator,
        }
    }
}

/// One bit per cell of a belief map, set where the cell is not known free (`!(p <= 0)`, NaN
/// included), in 8 × 8-cell tiles of one `u64` each (bit `8·(y mod 8) + x mod 8`), each tile
/// filled from the map the first time a beam enters it. Parallel evaluations share it; two
/// threads filling one tile write the same word.
struct NonFreeTiles {
    tiles_x: usize,
    words: Vec<AtomicU64>,
    /// One bit per tile: filled.
    filled: Vec<AtomicU64>,
}

impl NonFreeTiles {
    fn new(grid: &OccupancyGrid) -> Self {
        let tiles_x = grid.spec.width.div_ceil(8);
        let n = tiles_x * grid.spec.height.div_ceil(8);
        Self {
            tiles_x,
            words: (0..n).map(|_| AtomicU64::new(0)).collect(),
            filled: (0..n.div_ceil(64)).map(|_| AtomicU64::new(0)).collect(),
        }
    }

    /// The word of tile `t` (filled from `grid` if it is not yet).
    #[inline]
    fn word(&self, t: usize, grid: &OccupancyGrid) -> u64 {
        let flag = 1u64 << (t & 63);
        if self.filled[t >> 6].load(Ordering::Acquire) & flag != 0 {
            return self.words[t].load(Ordering::Relaxed);
        }
        let spec = &grid.spec;
        let (x0, y0) = ((t % self.tiles_x) * 8, (t / self.tiles_x) * 8);
        let mut w = 0u64;
        for y in y0..(y0 + 8).min(spec.height) {
            for x in x0..(x0 + 8).min(spec.width) {
                // Negated so that NaN counts as not free, as in the traversal's `p <= 0` test.
                #[allow(clippy::neg_cmp_op_on_partial_ord)]
                if !(grid.cells[spec.index(x, y)] <= 0.0) {
                    w |= 1 << (((y & 7) << 3) | (x & 7));
                }
            }
        }
        self.words[t].store(w, Ordering::Relaxed);
        self.filled[t >> 6].fetch_or(flag, Ordering::Release);
        w
    }
}

impl std::fmt::Debug for NonFreeTiles {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NonFreeTiles")
            .field("tiles", &self.words.len())
            .finish_non_exhaustive()
    }
}

impl LidarPerception<'_> {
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
