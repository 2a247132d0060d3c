//! # appraise-example-support: what the planar examples share
//!
//! The arm (`appraise-example-arm`) and the unicycle (`appraise-example-heading`) both map the
//! plane with range sensors and reason over that map. This crate holds that part once, written,
//! as they are, against the framework's public API alone (no grid world, no navigation crate):
//!
//! * [`BeliefMap`]: an occupancy belief of the plane on a square grid (0 free, 1 occupied, 0.5
//!   unknown), filled in by range sensing ([`BeliefMap::record_ray`]) and sampled along beams
//!   ([`BeliefMap::sample_hit`]: each cell occupied with its belief);
//! * [`RangeBeams`]: range beams from a point of the plane over a [`BeliefMap`], a
//!   `PerceptionModel<2>`; a state that is more than a position reads it at its position through
//!   `appraise_idiom::Projected` (the unicycle's `(x, y, θ)`);
//! * [`agent_config`]: the agent parameters both use;
//! * [`Flags`] and [`mechanism_summary`]: the example binaries' command line and their verbose
//!   decision lines.
//!
//! ```
//! use appraise_example_support::{BeliefMap, RangeBeams};
//! use appraise_affect::prelude::*;
//!
//! // A wall 2 m ahead along +x, sensed once from the origin.
//! let mut map = BeliefMap::unknown([-5.0, -5.0], 100, 0.1);
//! map.record_ray([0.0, 0.0], [1.0, 0.0], Some(2.0), 4.0);
//! let beams = RangeBeams::new(&map, 4, RangeLikelihood { range: 4.0, sigma_hit: 0.1, p_hit: 0.999, p_rand: 0.001 },
//!     LogisticIndicator { scale: 100.0, d_min: 0.3 });
//! let hit = beams.sample_memory(&0, &Vector2::zeros(), &mut stream_rng(1, 0));
//! assert!((hit.unwrap()[0] - 2.05).abs() < 1e-9); // the centre of the wall's cell
//! ```
#![deny(missing_docs)]

use appraise_affect::prelude::*;
use appraise_affect::record::DecisionRecord;
use appraise_idiom::sample_distinct_indices;
use appraise_logic::safe_norm;

/// An occupancy belief of the plane on a square grid (0 free, 1 occupied, 0.5 unknown).
#[derive(Clone, Debug, PartialEq)]
pub struct BeliefMap {
    /// The lower-left corner.
    pub origin: [f64; 2],
    /// Cell side, metres.
    pub cell: f64,
    /// Cells per side.
    pub size: usize,
    /// Row-major beliefs.
    pub cells: Vec<f32>,
}

impl BeliefMap {
    /// An unknown map of `size²` cells of side `cell` from `origin`.
    pub fn unknown(origin: [f64; 2], size: usize, cell: f64) -> Self {
        Self {
            origin,
            cell,
            size,
            cells: vec![0.5; size * size],
        }
    }

    /// An unknown map of `size²` cells of side `cell` centred on the origin.
    pub fn centred(size: usize, cell: f64) -> Self {
        let half = 0.5 * size as f64 * cell;
        Self::unknown([-half, -half], size, cell)
    }

    /// The same map with every cell unknown again.
    pub fn forgotten(&self) -> Self {
        Self::unknown(self.origin, self.size, self.cell)
    }

    /// The index of the cell holding `p` (`None` outside the map).
    pub fn index(&self, p: [f64; 2]) -> Option<usize> {
        let ix = ((p[0] - self.origin[0]) / self.cell).floor();
        let iy = ((p[1] - self.origin[1]) / self.cell).floor();
        let n = self.size as f64;
        (ix >= 0.0 && iy >= 0.0 && ix < n && iy < n).then(|| iy as usize * self.size + ix as usize)
    }

    /// The centre of cell `i`.
    pub fn center(&self, i: usize) -> [f64; 2] {
        let (ix, iy) = (i % self.size, i / self.size);
        [
            self.origin[0] + (ix as f64 + 0.5) * self.cell,
            self.origin[1] + (iy as f64 + 0.5) * self.cell,
        ]
    }

    /// Visit the cells along the ray from `from` in unit direction `dir` up to `range` (each
    /// once, in order, sampled every quarter cell) until `visit` returns `false`.
    pub fn march(
        &self,
        from: [f64; 2],
        dir: [f64; 2],
        range: f64,
        mut visit: impl FnMut(usize) -> bool,
    ) {
        let step = 0.25 * self.cell;
        let mut last = None;
        let mut t = 0.0;
        while t <= range {
            if let Some(i) = self.index([from[0] + t * dir[0], from[1] + t * dir[1]])
                && last != Some(i)
            {
                last = Some(i);
                if !visit(i) {
                    return;
                }
            }
            t += step;
        }
    }

    /// A map sample along the ray from `from` in unit direction `dir` up to `range`: each cell
    /// with belief `p > 0` is occupied with probability `p` (one draw per uncertain cell), and
    /// the centre of the first occupied one is the hit (`None`: nothing within range).
    pub fn sample_hit(
        &self,
        from: [f64; 2],
        dir: [f64; 2],
        range: f64,
        rng: &mut DecisionRng,
    ) -> Option<[f64; 2]> {
        let mut hit = None;
        self.march(from, dir, range, |i| {
            let p = self.cells[i];
            if p > 0.0 && (p >= 1.0 || rng.random::<f32>() < p) {
                hit = Some(self.center(i));
                return false;
            }
            true
        });
        hit
    }

    /// What one true range reading from `from` along unit direction `dir` shows: the cells
    /// before the hit at distance `hit` (or up to `range` when nothing was hit) become free,
    /// unless known occupied; the hit's cell becomes occupied.
    pub fn record_ray(&mut self, from: [f64; 2], dir: [f64; 2], hit: Option<f64>, range: f64) {
        let end = hit.unwrap_or(range);
        let mut cells = Vec::new();
        self.march(from, dir, end, |i| {
            cells.push(i);
            true
        });
        for &i in &cells {
            if self.cells[i] != 1.0 {
                self.cells[i] = 0.0;
            }
        }
        if let Some(t) = hit
            && let Some(i) = self.index([from[0] + t * dir[0], from[1] + t * dir[1]])
        {
            self.cells[i] = 1.0;
        }
    }

    /// The fraction of cells known (belief 0 or 1).
    pub fn known_fraction(&self) -> f64 {
        self.cells.iter().filter(|&&p| p == 0.0 || p == 1.0).count() as f64
            / self.cells.len() as f64
    }
}

/// The length of the way from each cell of a [`BeliefMap`] to a goal around the obstacles known
/// so far (8-connected Dijkstra between cell centres): a step into a cell within `clearance` of
/// a known-occupied cell costs [`DistanceField::BAND_COST`] times its length, so a robot next to
/// a wall still has a finite, falling distance. Unknown cells count as free (optimistic). Read
/// with [`at`](Self::at), bilinear between cell centres (differentiable almost everywhere): the
/// goal distance `d(z)` of `PlanningModel::goal_distance` (the way, not the line).
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceField {
    origin: [f64; 2],
    cell: f64,
    size: usize,
    distance: Vec<f64>,
}

impl DistanceField {
    /// How much more a metre costs within the clearance band of a known wall.
    pub const BAND_COST: f64 = 20.0;

    /// The field of the way to `goal` on `map`, keeping `clearance` metres from known walls.
    pub fn to_goal(map: &BeliefMap, goal: [f64; 2], clearance: f64) -> Self {
        let n = map.size;
        let reach = (clearance / map.cell).ceil() as i64;
        let mut band = vec![false; n * n];
        for (i, &p) in map.cells.iter().enumerate() {
            if p < 1.0 {
                continue;
            }
            let (cx, cy) = ((i % n) as i64, (i / n) as i64);
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let (x, y) = (cx + dx, cy + dy);
                    let d = ((dx * dx + dy * dy) as f64).sqrt() * map.cell;
                    if d <= clearance + 0.5 * map.cell
                        && (0..n as i64).contains(&x)
                        && (0..n as i64).contains(&y)
                    {
                        band[y as usize * n + x as usize] = true;
                    }
                }
            }
        }
        let mut distance = vec![f64::INFINITY; n * n];
        let mut heap = std::collections::BinaryHeap::new();
        let start = map.index(goal).unwrap_or(0);
        distance[start] = 0.0;
        // Non-negative distances order as their bits do; the heap is a max-heap.
        heap.push(std::cmp::Reverse((0u64, start)));
        while let Some(std::cmp::Reverse((bits, i))) = heap.pop() {
            let d = f64::from_bits(bits);
            if d > distance[i] {
                continue;
            }
            let (x, y) = ((i % n) as i64, (i / n) as i64);
            for (dx, dy) in [
                (1, 0),
                (-1, 0),
                (0, 1),
                (0, -1),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ] {
                let (nx, ny) = (x + dx, y + dy);
                if !(0..n as i64).contains(&nx) || !(0..n as i64).contains(&ny) {
                    continue;
                }
                let j = ny as usize * n + nx as usize;
                let length = if dx != 0 && dy != 0 {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                } * map.cell;
                let cost = if band[j] || map.cells[j] >= 1.0 {
                    Self::BAND_COST
                } else {
                    1.0
                };
                let next = d + length * cost;
                if next < distance[j] {
                    distance[j] = next;
                    heap.push(std::cmp::Reverse((next.to_bits(), j)));
                }
            }
        }
        Self {
            origin: map.origin,
            cell: map.cell,
            size: n,
            distance,
        }
    }

    /// The field at cell `(ix, iy)`, clamped into the map.
    fn value(&self, ix: i64, iy: i64) -> f64 {
        let m = self.size as i64 - 1;
        self.distance[iy.clamp(0, m) as usize * self.size + ix.clamp(0, m) as usize]
    }

    /// `d(p)`: the field at `p`, bilinear between the four surrounding cell centres.
    pub fn at<S: Scalar>(&self, p: [S; 2]) -> S {
        let u = (p[0] - S::from(self.origin[0])) * S::from(1.0 / self.cell) - S::from(0.5);
        let v = (p[1] - S::from(self.origin[1])) * S::from(1.0 / self.cell) - S::from(0.5);
        let (x0, y0) = (u.value().floor(), v.value().floor());
        let (fx, fy) = (u - S::from(x0), v - S::from(y0));
        let (ix, iy) = (x0 as i64, y0 as i64);
        let v00 = S::from(self.value(ix, iy));
        let v10 = S::from(self.value(ix + 1, iy));
        let v01 = S::from(self.value(ix, iy + 1));
        let v11 = S::from(self.value(ix + 1, iy + 1));
        let one = S::one();
        (one - fx) * (one - fy) * v00
            + fx * (one - fy) * v10
            + (one - fx) * fy * v01
            + fx * fy * v11
    }
}

/// The direction of beam `k` of `n` evenly spaced ones, radians.
pub fn beam_direction(k: usize, n: usize) -> f64 {
    k as f64 * std::f64::consts::TAU / n as f64
}

/// Range beams from a point of the plane over a [`BeliefMap`]: a context is a beam direction
/// (fixed in the plane), a memory sample the centre of the first cell a map sample finds
/// occupied ([`BeliefMap::sample_hit`]), the reading the distance to it under the
/// [`RangeLikelihood`] beam model (the range when nothing is hit), `I_c` the
/// [`LogisticIndicator`].
#[derive(Clone, Debug)]
pub struct RangeBeams<'m> {
    /// The belief map.
    pub map: &'m BeliefMap,
    /// Beam directions, radians.
    pub directions: Vec<f64>,
    /// The beam model.
    pub likelihood: RangeLikelihood,
    /// The constraint indicator `I_c`.
    pub indicator: LogisticIndicator,
}

impl<'m> RangeBeams<'m> {
    /// `beams` evenly spaced beams over `map`.
    pub fn new(
        map: &'m BeliefMap,
        beams: usize,
        likelihood: RangeLikelihood,
        indicator: LogisticIndicator,
    ) -> Self {
        Self {
            map,
            directions: (0..beams).map(|k| beam_direction(k, beams)).collect(),
            likelihood,
            indicator,
        }
    }

    /// The distance from `p` to the memory sample (a hit, or the range), differentiable
    /// ([`safe_norm`]: gradient 0 at the hit itself).
    pub fn distance<S: Scalar>(&self, memory: &Option<[f64; 2]>, p: &SVector<S, 2>) -> S {
        match memory {
            Some(h) => safe_norm(&[p[0] - S::from(h[0]), p[1] - S::from(h[1])]),
            None => S::from(self.likelihood.range),
        }
    }
}

impl PerceptionModel<2> for RangeBeams<'_> {
    /// The beam's index.
    type Context = u16;
    /// The hit cell's centre (`None`: nothing within range).
    type MemorySample = Option<[f64; 2]>;

    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<u16>) {
        sample_distinct_indices(count, self.directions.len(), rng, out)
    }

    fn sample_memory(
        &self,
        beam: &u16,
        p: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Option<[f64; 2]> {
        let a = self.directions[*beam as usize];
        self.map
            .sample_hit([p[0], p[1]], [a.cos(), a.sin()], self.likelihood.range, rng)
    }

    fn sample_reading<S: Scalar>(
        &self,
        _beam: &u16,
        memory: &Option<[f64; 2]>,
        p: &SVector<S, 2>,
        rng: &mut DecisionRng,
    ) -> S {
        self.likelihood.sample(self.distance(memory, p), rng)
    }

    fn reading_log_likelihood<S: Scalar>(
        &self,
        reading: f64,
        _beam: &u16,
        memory: &Option<[f64; 2]>,
        p: &SVector<S, 2>,
    ) -> S {
        self.likelihood
            .log_likelihood(reading, self.distance(memory, p))
    }

    fn sample_prior_reading(&self, _beam: &u16, rng: &mut DecisionRng) -> f64 {
        self.likelihood.sample_prior(rng)
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.indicator.eval(reading)
    }
}

/// The planar examples' agent parameters: the paper's appraisal and SVI parameters with the
/// constraint also checked at two points between predicted states (`constraint_midpoints`: a
/// step sweeps more than the robot's clearance), the desirability scale `σ_d` =
/// `desirability_scale`, at most `max_steps` decisions.
pub fn agent_config(desirability_scale: f64, max_steps: usize) -> AgentConfig {
    let mut params = AppraisalParams::paper_goal_seeking();
    params.constraint_midpoints = 2;
    params.desirability_scale_factor = desirability_scale;
    AgentConfig {
        params,
        svi: SviConfig::paper(),
        max_steps,
    }
}

/// One line of a decision's evaluated mechanisms and their expected appraisals:
/// `name(c… d… p… i…)` each, for the example binaries' `--verbose`.
pub fn mechanism_summary(record: &DecisionRecord) -> String {
    record
        .mechanisms
        .iter()
        .map(|m| {
            let e = &m.expected;
            format!(
                "{}(c{:.2} d{:.2} p{:.2} i{:.3})",
                m.name, e.accumulated_constraints, e.desirability, e.progress, e.information_gain
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The example binaries' command line: `--flag value` pairs and bare switches. A value that does
/// not parse ends the program with exit code 2 and a message naming the flag.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Flags(pub Vec<String>);

impl Flags {
    /// The program's arguments.
    pub fn from_env() -> Self {
        Self(std::env::args().collect())
    }

    /// The value after `flag`, if any.
    pub fn value(&self, flag: &str) -> Option<&str> {
        let i = self.0.iter().position(|a| a == flag)?;
        self.0.get(i + 1).map(String::as_str)
    }

    /// Whether the switch `flag` is given.
    pub fn has(&self, flag: &str) -> bool {
        self.0.iter().any(|a| a == flag)
    }

    /// The value of `flag` parsed, `default` without it.
    pub fn parsed<T: std::str::FromStr>(&self, flag: &str, default: T) -> T
    where
        T::Err: std::fmt::Display,
    {
        match self.value(flag) {
            None => default,
            Some(s) => s.parse().unwrap_or_else(|e| fail(flag, e)),
        }
    }

    /// The comma-separated list after `flag`, each item parsed (`None` without the flag).
    pub fn list<T: std::str::FromStr>(&self, flag: &str) -> Option<Vec<T>>
    where
        T::Err: std::fmt::Display,
    {
        self.value(flag).map(|s| {
            s.split(',')
                .map(|x| x.trim().parse::<T>().unwrap_or_else(|e| fail(flag, e)))
                .collect()
        })
    }
}

/// End the program with exit code 2 and `what: why` on standard error (a bad flag).
pub fn fail(what: &str, why: impl std::fmt::Display) -> ! {
    eprintln!("{what}: {why}");
    std::process::exit(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensing_frees_the_cells_before_the_hit_and_marks_the_hit() {
        let mut map = BeliefMap::unknown([0.0, 0.0], 10, 1.0);
        map.record_ray([0.5, 0.5], [1.0, 0.0], Some(5.0), 8.0);
        assert_eq!(&map.cells[0..7], &[0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.5]);
        // A later ray that passes the wall's cell does not free it.
        map.record_ray([0.5, 0.5], [1.0, 0.0], None, 8.0);
        assert_eq!(map.cells[5], 1.0);
        assert_eq!(map.cells[9], 0.5); // beyond the range
        assert!((map.known_fraction() - 0.09).abs() < 1e-12);
        assert_eq!(map.forgotten().known_fraction(), 0.0);
    }

    #[test]
    fn map_samples_stop_at_known_walls_and_sometimes_at_unknown_cells() {
        let mut map = BeliefMap::unknown([0.0, 0.0], 10, 1.0);
        map.record_ray([0.5, 0.5], [1.0, 0.0], Some(5.0), 8.0);
        let mut rng = stream_rng(1, 0);
        for _ in 0..20 {
            assert_eq!(
                map.sample_hit([0.5, 0.5], [1.0, 0.0], 9.0, &mut rng),
                Some([5.5, 0.5])
            );
        }
        // Straight up everything is unknown: half the samples stop at the first cell above.
        let first = (0..400)
            .filter(|_| map.sample_hit([0.5, 0.5], [0.0, 1.0], 9.0, &mut rng) == Some([0.5, 1.5]))
            .count();
        assert!((150..250).contains(&first), "{first}");
        assert_eq!(map.index([10.5, 0.0]), None);
        assert_eq!(map.center(map.index([3.2, 4.9]).unwrap()), [3.5, 4.5]);
    }

    #[test]
    fn the_distance_field_goes_around_known_walls() {
        // A wall across x = 5 m from y = 0 to 8 m; the goal beyond it at (8, 2).
        let mut map = BeliefMap::unknown([0.0, 0.0], 10, 1.0);
        for y in 0..8 {
            map.cells[y * 10 + 5] = 1.0;
        }
        let f = DistanceField::to_goal(&map, [8.5, 2.5], 0.0);
        assert_eq!(f.at([8.5, 2.5]), 0.0);
        // From (2.5, 2.5) the line is 6 m; the way goes round the wall's end at y = 8.
        let d = f.at([2.5, 2.5]);
        assert!(d > 12.0 && d < 15.0, "{d}");
        // The field falls towards the way round: up, not right.
        let g = f.at([
            appraise_idiom::Grad::<2>::variable(2.5, 0),
            appraise_idiom::Grad::<2>::variable(2.5, 1),
        ]);
        let g = g.gradient();
        assert!(g[1] < 0.0, "{g:?}");
        // Without the wall the way is the line (8-connected: within the octagon's excess).
        let open =
            DistanceField::to_goal(&BeliefMap::unknown([0.0, 0.0], 10, 1.0), [8.5, 2.5], 0.0);
        let d = open.at([2.5, 2.5]);
        assert!((d - 6.0).abs() < 1e-9, "{d}");
    }

    #[test]
    fn flags_read_values_switches_and_lists() {
        let f = Flags(
            ["prog", "--seeds", "7", "--verbose", "--units", "0.5, 2"]
                .map(String::from)
                .to_vec(),
        );
        assert_eq!(f.parsed("--seeds", 20u64), 7);
        assert_eq!(f.parsed("--max-steps", 300usize), 300);
        assert!(f.has("--verbose") && !f.has("--picture"));
        assert_eq!(f.list::<f64>("--units"), Some(vec![0.5, 2.0]));
        assert_eq!(f.list::<f64>("--seed-list"), None);
    }
}
