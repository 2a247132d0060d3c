//! Map samples along the beams: the traversal of the belief map, the replay of one beam's cells
//! for the further samples of the information gain, and the distance to a sampled obstacle.

use super::LidarPerception;
use appraise_gridworld::{
    FreeDistance, RayDirection, traverse_ray, traverse_ray_skipping_free_along,
};
use appraise_idiom::{DecisionRng, Scalar};
use nalgebra::SVector;
use rand::RngExt;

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
impl LidarPerception<'_> {
    /// [`PerceptionModel::sample_memories`](appraise_idiom::PerceptionModel::sample_memories) of
    /// the lidar.
    #[inline]
    pub(super) fn sample_memories_replayed(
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
}

impl LidarPerception<'_> {
    /// A map sample along beam `ctx` from `state` up to `range` metres (the first cell it samples
    /// occupied), and whether a random draw was taken on the way.
    pub(super) fn sample_memory_drawing(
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
    pub(super) fn reach_is_known_free(&self, state: &SVector<f64, 2>, reach: f64) -> bool {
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
    pub(super) fn distance<S: Scalar>(
        &self,
        memory: &Option<[f64; 2]>,
        state: &SVector<S, 2>,
    ) -> S {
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
