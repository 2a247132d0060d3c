//! Geodesic distance to a goal over a belief map, and shortest collision-free paths of the disc
//! robot: a pure grid algorithm (it knows nothing of appraisals or inference).
//!
//! [`GoalDistance`] is the distance field of a goal: for every cell centre of a (possibly
//! coarsened) lattice over the map, the length of the cheapest way to the goal, by a Dijkstra
//! search with 16 neighbours (the 8 neighbours and the 8 knight's moves, each needing the cells
//! it crosses passable; the metric error against the Euclidean length is at most ~2.7 %). A
//! lattice cell is *clear* when its clearance from the nearest known occupied cell (or the map's
//! edge) is at least `radius + margin`, a *band* cell when it is closer to a wall but holds no
//! occupied cell, and a *wall* cell when it holds one. Unknown cells count as free ("freespace"
//! planning). A way costs its length on clear cells and `band_cost` times its length on band
//! cells; wall cells receive a value (their neighbour's plus `band_cost` times the step) but are
//! not passed through, and cells no way reaches hold a finite cap (the largest value plus the
//! lattice's diagonal), so the field can be interpolated everywhere.
//!
//! [`GoalDistance::path`] follows the field down from a position and pulls the way straight
//! (each point of the way the farthest one of the descent in straight sight of the previous
//! over cells with clearance at least `radius + margin`): a freespace planner's path, equal to
//! the straight line when that is clear. [`shortest_path_length`] is the same on the true map:
//! the omniscient any-angle shortest path length (an upper bound within the lattice's error).

use crate::frontier::wall_distance;
use crate::grid::{GridSpec, OccupancyGrid};
use crate::search::CellQueue;

/// How a [`GoalDistance`] field is built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeodesicOptions {
    /// The robot's radius (metres).
    pub radius: f64,
    /// Clearance beyond the radius that a clear cell keeps from known walls (metres).
    pub margin: f64,
    /// Lattice cells per side of one field cell (1: the map's own cells).
    pub coarsen: usize,
    /// Cost per metre of band cells (near a wall) relative to clear ones (`>= 1`; `f64::INFINITY`
    /// makes them impassable).
    pub band_cost: f64,
}

impl GeodesicOptions {
    /// A planner's options: band cells impassable, the map's own cells, `margin` 0.05 m.
    pub fn planner(radius: f64) -> Self {
        Self {
            radius,
            margin: 0.05,
            coarsen: 1,
            band_cost: f64::INFINITY,
        }
    }
}

/// The 16 neighbour moves `(dx, dy)` with the cells each crosses (besides its two ends).
const MOVES: [(i64, i64); 16] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
    (2, 1),
    (2, -1),
    (-2, 1),
    (-2, -1),
    (1, 2),
    (1, -2),
    (-1, 2),
    (-1, -2),
];

/// The cells a move crosses: a diagonal its two side cells, a knight's move the two cells beside
/// its middle.
fn crossed(dx: i64, dy: i64) -> [(i64, i64); 2] {
    match (dx.abs(), dy.abs()) {
        (1, 1) => [(dx, 0), (0, dy)],
        (2, 1) => [(dx / 2, 0), (dx / 2, dy)],
        (1, 2) => [(0, dy / 2), (dx, dy / 2)],
        _ => [(0, 0), (0, 0)],
    }
}

/// The geodesic distance field of a goal (see the module docs).
#[derive(Clone, Debug)]
pub struct GoalDistance {
    /// The field's lattice (the map's cells, or blocks of `coarsen` of them).
    pub spec: GridSpec,
    /// Row-major distances (metres, weighted by the band cost); finite everywhere.
    pub dist: Vec<f64>,
    /// Whether a way reaches the cell (clear or band, not a wall, not cut off).
    reached: Vec<bool>,
    /// Whether a way may pass the cell (clear or band).
    passable: Vec<bool>,
    /// Per map cell: clearance (metres) from the nearest known occupied cell or the map's edge.
    clearance: Vec<f64>,
    /// The map's grid.
    fine: GridSpec,
    /// The goal.
    goal: [f64; 2],
    options: GeodesicOptions,
}

impl GoalDistance {
    /// The field of `goal` over `belief` (unknown cells free).
    pub fn new(belief: &OccupancyGrid, goal: [f64; 2], options: GeodesicOptions) -> Self {
        Self::until(belief, goal, options, None)
    }

    /// [`new`](Self::new), but with `Some((p, extra))` the search stops once it has settled
    /// every cell up to `extra` metres beyond the value of `p`'s cell: the field is exact there
    /// (all a descent from `p` or an interpolation near `p` reads) and holds the cap beyond.
    pub fn until(
        belief: &OccupancyGrid,
        goal: [f64; 2],
        options: GeodesicOptions,
        until: Option<([f64; 2], f64)>,
    ) -> Self {
        let need = options.radius + options.margin;
        let k = options.coarsen.max(1);
        // Coarsened: a field cell is occupied when one of its map cells is, and the clearance
        // is measured on the field's cells.
        let coarse;
        let grid = if k == 1 {
            belief
        } else {
            let spec = GridSpec {
                width: belief.spec.width.div_ceil(k),
                height: belief.spec.height.div_ceil(k),
                resolution: belief.spec.resolution / k as f64,
                origin: belief.spec.origin,
            };
            let mut g = OccupancyGrid::filled(spec, crate::grid::FREE);
            for iy in 0..belief.spec.height {
                for ix in 0..belief.spec.width {
                    if belief.is_occupied(ix, iy) {
                        g.set(ix / k, iy / k, crate::grid::OCCUPIED);
                    }
                }
            }
            coarse = g;
            &coarse
        };
        let fine = grid.spec;
        let spec = grid.spec;
        let clearance = wall_distance(grid, need + 1.0);
        let n = spec.len();
        let clear_min = &clearance;
        let half_cell = 0.5 * fine.cell_size();
        // Cost per metre: 1 clear, band_cost band, None wall.
        let cost: Vec<Option<f64>> = clear_min
            .iter()
            .map(|&c| {
                if c >= need {
                    Some(1.0)
                } else if c > half_cell * 1.01 && options.band_cost.is_finite() {
                    Some(options.band_cost.max(1.0))
                } else {
                    None
                }
            })
            .collect();
        let mut dist = vec![f64::INFINITY; n];
        let mut reached = vec![false; n];
        let mut heap = CellQueue::new();
        let (w, h) = (spec.width as i64, spec.height as i64);
        let cell = spec.cell_size();
        let (gx, gy) = spec.cell_of(goal);
        if let Some((x, y)) = spec.checked_cell(gx, gy) {
            let i = spec.index(x, y);
            let c = spec.cell_center(x, y);
            dist[i] = (c[0] - goal[0]).hypot(c[1] - goal[1]);
            if cost[i].is_some() {
                heap.push(dist[i], i);
            }
        }
        let wall_step = if options.band_cost.is_finite() {
            options.band_cost.max(1.0)
        } else {
            1.0
        };
        let stop_cell = until.and_then(|(p, _)| {
            let (x, y) = spec.cell_of(p);
            spec.checked_cell(x, y).map(|(x, y)| spec.index(x, y))
        });
        let extra = until.map_or(0.0, |u| u.1);
        let mut stop_at = f64::INFINITY;
        while let Some((d, i)) = heap.pop() {
            if reached[i] || d > dist[i] {
                continue;
            }
            if d > stop_at {
                break;
            }
            reached[i] = true;
            if Some(i) == stop_cell {
                stop_at = d + extra;
            }
            let ci = cost[i].unwrap_or(1.0);
            let (x, y) = ((i % spec.width) as i64, (i / spec.width) as i64);
            for &(dx, dy) in &MOVES {
                let (nx, ny) = (x + dx, y + dy);
                if nx < 0 || ny < 0 || nx >= w || ny >= h {
                    continue;
                }
                let j = (ny * w + nx) as usize;
                if reached[j] {
                    continue;
                }
                let len = cell * ((dx * dx + dy * dy) as f64).sqrt();
                let passable = |(ox, oy): (i64, i64)| {
                    let (px, py) = (x + ox, y + oy);
                    px >= 0 && py >= 0 && px < w && py < h && cost[(py * w + px) as usize].is_some()
                };
                let [a, b] = crossed(dx, dy);
                if !(passable(a) && passable(b)) {
                    continue;
                }
                match cost[j] {
                    Some(cj) => {
                        let nd = d + len * 0.5 * (ci + cj);
                        if nd < dist[j] {
                            dist[j] = nd;
                            heap.push(nd, j);
                        }
                    }
                    None => {
                        // A wall cell: a value for interpolation, never expanded.
                        if dx.abs() + dy.abs() == 1 {
                            dist[j] = dist[j].min(d + len * wall_step);
                        }
                    }
                }
            }
        }
        let max = dist
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let cap = max + cell * std::f64::consts::SQRT_2;
        for v in &mut dist {
            if !v.is_finite() {
                *v = cap;
            }
        }
        GoalDistance {
            spec,
            dist,
            reached,
            passable: cost.iter().map(Option::is_some).collect(),
            clearance,
            fine,
            goal,
            options,
        }
    }

    /// The goal.
    pub fn goal(&self) -> [f64; 2] {
        self.goal
    }

    /// The options the field was built with.
    pub fn options(&self) -> &GeodesicOptions {
        &self.options
    }

    /// The field's value at lattice cell `(ix, iy)`, clamped to the lattice (metres).
    #[inline]
    pub fn cell_value(&self, ix: i64, iy: i64) -> f64 {
        let x = ix.clamp(0, self.spec.width as i64 - 1) as usize;
        let y = iy.clamp(0, self.spec.height as i64 - 1) as usize;
        self.dist[self.spec.index(x, y)]
    }

    /// The lattice coordinates of `p` in units of cells, relative to the centre of cell
    /// `(0, 0)`: `p` lies between the centres of cells `floor(u)` and `floor(u) + 1` on each
    /// axis (bilinear interpolation reads those four).
    #[inline]
    pub fn lattice_coordinates(&self, p: [f64; 2]) -> [f64; 2] {
        [
            (p[0] - self.spec.origin[0]) * self.spec.resolution - 0.5,
            (p[1] - self.spec.origin[1]) * self.spec.resolution - 0.5,
        ]
    }

    /// The distance at `p`, bilinearly interpolated between the four surrounding cell centres.
    pub fn distance(&self, p: [f64; 2]) -> f64 {
        let u = self.lattice_coordinates(p);
        let (x0, y0) = (u[0].floor(), u[1].floor());
        let (fx, fy) = (u[0] - x0, u[1] - y0);
        let (ix, iy) = (x0 as i64, y0 as i64);
        let v00 = self.cell_value(ix, iy);
        let v10 = self.cell_value(ix + 1, iy);
        let v01 = self.cell_value(ix, iy + 1);
        let v11 = self.cell_value(ix + 1, iy + 1);
        (1.0 - fy) * ((1.0 - fx) * v00 + fx * v10) + fy * ((1.0 - fx) * v01 + fx * v11)
    }

    /// Whether the segment from `a` to `b` keeps clearance `radius + margin` from every known
    /// wall (sampled at a quarter of a map cell; unknown cells count as free).
    pub fn segment_clear(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let need = self.options.radius + self.options.margin;
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let n = ((len / (0.25 * self.fine.cell_size())).ceil() as usize).max(1);
        (0..=n).all(|j| {
            let f = j as f64 / n as f64;
            let p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
            self.fine
                .world_to_cell(p)
                .is_some_and(|(x, y)| self.clearance[self.fine.index(x, y)] >= need)
        })
    }

    /// The descent of the field from `from`: lattice cell centres, each the lowest-valued
    /// reached neighbour of the one before, down to the goal's cell, the goal last. `None` when
    /// `from` is not on a cell a way reaches.
    pub fn descent(&self, from: [f64; 2]) -> Option<Vec<[f64; 2]>> {
        let (cx, cy) = self.spec.cell_of(from);
        let (mut x, mut y) = self.spec.checked_cell(cx, cy)?;
        if !self.reached[self.spec.index(x, y)] {
            return None;
        }
        let (gx, gy) = self.spec.cell_of(self.goal);
        let mut out = Vec::new();
        let (w, h) = (self.spec.width as i64, self.spec.height as i64);
        while (x as i64, y as i64) != (gx, gy) {
            let here = self.dist[self.spec.index(x, y)];
            let mut best: Option<(usize, usize, f64)> = None;
            for &(dx, dy) in &MOVES {
                let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                if nx < 0 || ny < 0 || nx >= w || ny >= h {
                    continue;
                }
                let j = self.spec.index(nx as usize, ny as usize);
                let crosses_clear = crossed(dx, dy).iter().all(|&(ox, oy)| {
                    let (px, py) = (x as i64 + ox, y as i64 + oy);
                    px >= 0
                        && py >= 0
                        && px < w
                        && py < h
                        && self.passable[self.spec.index(px as usize, py as usize)]
                });
                if self.reached[j] && crosses_clear && self.dist[j] < best.map_or(here, |b| b.2) {
                    best = Some((nx as usize, ny as usize, self.dist[j]));
                }
            }
            let (nx, ny, _) = best?;
            x = nx;
            y = ny;
            out.push(self.spec.cell_center(x, y));
            if out.len() > self.spec.len() {
                return None;
            }
        }
        out.push(self.goal);
        Some(out)
    }

    /// The freespace planner's path from `from` to the goal: `from` first, then the
    /// [`descent`](Self::descent) pulled straight (each next point the farthest descent point
    /// in clear straight sight of the previous, or the next descent point when none is). `None`
    /// when no way reaches `from`.
    pub fn path(&self, from: [f64; 2]) -> Option<Vec<[f64; 2]>> {
        let descent = self.descent(from)?;
        let mut out = vec![from];
        let mut i = 0;
        while i < descent.len() {
            let last = *out.last().expect("not empty");
            let mut j = i;
            while j + 1 < descent.len() && self.segment_clear(last, descent[j + 1]) {
                j += 1;
            }
            out.push(descent[j]);
            i = j + 1;
        }
        Some(out)
    }
}

/// The length of a polyline.
pub fn path_length(path: &[[f64; 2]]) -> f64 {
    path.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

/// The omniscient shortest path length (metres) for a disc of `radius` from `start` to `goal` on
/// the fully known map `truth` ([`GoalDistance::path`] at the map's own resolution, band cells
/// impassable, no margin); `None` when no way exists.
pub fn shortest_path_length(
    truth: &OccupancyGrid,
    start: [f64; 2],
    goal: [f64; 2],
    radius: f64,
) -> Option<f64> {
    let options = GeodesicOptions {
        margin: 0.0,
        ..GeodesicOptions::planner(radius)
    };
    GoalDistance::new(truth, goal, options)
        .path(start)
        .map(|p| path_length(&p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{FREE, OCCUPIED, UNKNOWN};

    fn room(w: usize, h: usize, fill: f32) -> OccupancyGrid {
        let spec = GridSpec {
            width: w,
            height: h,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let mut g = OccupancyGrid::filled(spec, fill);
        for ix in 0..w {
            g.set(ix, 0, OCCUPIED);
            g.set(ix, h - 1, OCCUPIED);
        }
        for iy in 0..h {
            g.set(0, iy, OCCUPIED);
            g.set(w - 1, iy, OCCUPIED);
        }
        g
    }

    #[test]
    fn empty_room_path_is_the_straight_line() {
        for fill in [FREE, UNKNOWN] {
            let g = room(250, 150, fill);
            let f = GoalDistance::new(&g, [8.3, 4.1], GeodesicOptions::planner(0.35));
            let from = [1.2, 1.7];
            let p = f.path(from).unwrap();
            assert_eq!(p, vec![from, [8.3, 4.1]]);
            let straight = (8.3f64 - 1.2).hypot(4.1 - 1.7);
            assert!((f.distance(from) - straight).abs() < 0.03 * straight);
        }
    }

    #[test]
    fn wall_makes_the_way_longer_and_the_path_goes_around() {
        let mut g = room(250, 150, FREE);
        // A wall across x = 5 m from y = 0 to y = 4.5 m (the room is 6 m high).
        for iy in 0..112 {
            for ix in 124..126 {
                g.set(ix, iy, OCCUPIED);
            }
        }
        let start = [2.0, 1.0];
        let goal = [8.0, 1.0];
        let f = GoalDistance::new(&g, goal, GeodesicOptions::planner(0.35));
        let p = f.path(start).unwrap();
        let len = path_length(&p);
        // Around the wall's end at y = 4.5 + 0.35: at least 2 * hypot(3, 3.85).
        let lower = 2.0 * 3.0f64.hypot(3.85);
        assert!(len > lower - 0.05 && len < lower + 0.6, "{len} vs {lower}");
        for w in p.windows(2) {
            assert!(f.segment_clear(w[0], w[1]), "{:?} {p:?}", w);
        }
        assert!((f.distance(start) - len).abs() < 0.05 * len);
        let sp = shortest_path_length(&g, start, goal, 0.35).unwrap();
        assert!(sp <= len + 1e-9 && sp > lower - 0.05);
    }

    #[test]
    fn fields_are_finite_and_cut_off_regions_have_no_path() {
        let mut g = room(250, 150, FREE);
        for iy in 0..150 {
            g.set(125, iy, OCCUPIED);
        }
        let opts = GeodesicOptions {
            coarsen: 3,
            band_cost: 5.0,
            ..GeodesicOptions::planner(0.35)
        };
        let f = GoalDistance::new(&g, [8.0, 3.0], opts);
        assert!(f.dist.iter().all(|v| v.is_finite()));
        assert!(f.path([2.0, 3.0]).is_none());
        assert!(f.path([7.0, 3.0]).is_some());
        assert!(f.distance([2.0, 3.0]) > f.distance([7.0, 3.0]));
    }
}
