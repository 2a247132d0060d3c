//! Free space around known-free cells, for ray traversals that skip it.
//!
//! A map sample along a beam ([`traverse_ray`](crate::traverse_ray) over a belief map) spends
//! most of its time stepping through cells that are known to be free and cannot stop the beam.
//! [`FreeDistance`] stores, for each cell of a window of a grid, the Chebyshev distance (in cells)
//! to the nearest cell that is not known free; [`traverse_ray_skipping_free`] uses it to jump
//! over such cells. Both are exact: the skipped cells are free, and every other cell is visited
//! in the same order, with the same entry distance up to rounding, as by `traverse_ray`, except
//! where the DDA breaks a tie by rounding (a ray exactly through a cell corner, or a boundary
//! exactly at the range), which the jumps may break the other way.

use crate::grid::{Dda, GridSpec, OccupancyGrid, delta, floor_i64, ray_in_cells};

/// The Chebyshev distance, in cells and capped at 255, from each cell of a rectangular window of
/// a grid to the nearest cell that is not known free (value `> 0`); cells outside the window, and
/// outside the grid, count as not free. A known-free cell next to a wall has distance 1; a cell
/// that is not known free has 0.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FreeDistance {
    x0: i64,
    y0: i64,
    width: usize,
    height: usize,
    /// Row-major over the window with a border of one cell at 0 on every side.
    d: Vec<u8>,
}

impl FreeDistance {
    /// The distances over the cells of `grid` within `radius` metres (per axis) of `centre`, or
    /// over the whole grid with `None`. Cost: a scan of the window's rows for their first and
    /// last known-free cell, and two passes over the cells between them (the rest are not free
    /// and stay 0).
    pub fn of(grid: &OccupancyGrid, focus: Option<([f64; 2], f64)>) -> Self {
        let spec = &grid.spec;
        let (w, h) = (spec.width as i64, spec.height as i64);
        let (mut x0, mut y0, mut x1, mut y1) = (0, 0, w, h);
        if let Some((c, r)) = focus {
            let (cx, cy) = spec.cell_of(c);
            let rc = (r.max(0.0) * spec.resolution).ceil().min(1e9) as i64;
            x0 = cx.saturating_sub(rc).clamp(0, w);
            y0 = cy.saturating_sub(rc).clamp(0, h);
            x1 = cx.saturating_add(rc + 1).clamp(0, w);
            y1 = cy.saturating_add(rc + 1).clamp(0, h);
        }
        let (width, height) = ((x1 - x0) as usize, (y1 - y0) as usize);
        // The window with a border of one cell at 0 (not free), so the passes need no bounds.
        let pw = width + 2;
        let mut p = vec![0u8; pw * (height + 2)];
        // The columns (of the bordered window) from the first to the last free cell of each
        // row, `lo..hi`, empty where the row has none. A cell that is not free keeps 0 in every
        // pass, so the passes need only these spans: the cells `lo − 1` and `hi` are 0 (not
        // free, or the border), which is where the running minima start.
        let mut spans = vec![(1usize, 1usize); height + 2];
        for y in 0..height {
            let row = (y0 as usize + y) * spec.width + x0 as usize;
            let cells = &grid.cells[row..row + width];
            let Some((first, last)) = free_span(cells) else {
                continue;
            };
            let out = &mut p[(y + 1) * pw + 1 + first..(y + 1) * pw + 2 + last];
            for (v, &c) in out.iter_mut().zip(&cells[first..=last]) {
                *v = if c <= 0.0 { u8::MAX } else { 0 };
            }
            spans[y + 1] = (first + 1, last + 2);
        }
        // Two chamfer passes with unit weights on the 8 neighbours give the exact Chebyshev
        // distance. Each row takes the three neighbours in the row before (after), then its left
        // (right) neighbour as a running minimum.
        let from_row = |r: &mut [u8], b: &[u8], (lo, hi): (usize, usize)| {
            let (left, mid, right) = (&b[lo - 1..hi - 1], &b[lo..hi], &b[lo + 1..=hi]);
            for (((v, &l), &m), &r) in r[lo..hi].iter_mut().zip(left).zip(mid).zip(right) {
                *v = (*v).min(l.min(m).min(r).saturating_add(1));
            }
        };
        for y in 1..=height {
            let (lo, hi) = spans[y];
            if lo == hi {
                continue;
            }
            let (before, rest) = p.split_at_mut(y * pw);
            let r = &mut rest[..pw];
            from_row(r, &before[(y - 1) * pw..], (lo, hi));
            running_min_plus_one(&mut r[lo - 1..hi], false);
        }
        for y in (1..=height).rev() {
            let (lo, hi) = spans[y];
            if lo == hi {
                continue;
            }
            let (r, after) = p.split_at_mut((y + 1) * pw);
            let r = &mut r[y * pw..];
            from_row(r, &after[..pw], (lo, hi));
            running_min_plus_one(&mut r[lo..=hi], true);
        }
        FreeDistance {
            x0,
            y0,
            width,
            height,
            d: p,
        }
    }

    /// The distance at signed cell `(ix, iy)` (0 outside the window): every cell within
    /// Chebyshev distance `get − 1` of it is known free.
    #[inline]
    pub fn get(&self, ix: i64, iy: i64) -> u8 {
        // A negative offset wraps to beyond every width: one comparison per axis.
        let x = ix.wrapping_sub(self.x0) as u64;
        let y = iy.wrapping_sub(self.y0) as u64;
        if x >= self.width as u64 || y >= self.height as u64 {
            return 0;
        }
        let (x, y) = (x as usize, y as usize);
        self.d[(y + 1) * (self.width + 2) + x + 1]
    }

    /// [`get`](Self::get) at the cell of the point `p` (metres) of a grid of geometry `spec`
    /// (0 for a point that is not finite).
    #[inline]
    pub fn at(&self, spec: &GridSpec, p: [f64; 2]) -> u8 {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return 0;
        }
        let gx = (p[0] - spec.origin[0]) * spec.resolution;
        let gy = (p[1] - spec.origin[1]) * spec.resolution;
        self.get(floor_i64(gx), floor_i64(gy))
    }
}

/// The first and last index of a known-free cell (value `<= 0`) of `cells`, if any, skipping
/// eight cells at a time where none is.
fn free_span(cells: &[f32]) -> Option<(usize, usize)> {
    let none = |c: &[f32]| !c.iter().fold(false, |any, &v| any | (v <= 0.0));
    let mut lo = 0;
    while lo + 8 <= cells.len() && none(&cells[lo..lo + 8]) {
        lo += 8;
    }
    let first = lo + cells[lo..].iter().position(|&c| c <= 0.0)?;
    let mut hi = cells.len();
    while hi >= first + 8 && none(&cells[hi - 8..hi]) {
        hi -= 8;
    }
    let last = first + cells[first..hi].iter().rposition(|&c| c <= 0.0)?;
    Some((first, last))
}

/// `a[i] = min(a[i], a[i − 1] + 1)` for `i` from 1 in order (`a[0]` as it is), that is
/// `a[i] = min_{j ≤ i} a[j] + (i − j)`; with `reverse`, the same from the end. In `u32`, so that
/// neither the minimum nor the increment branches (the running value never exceeds the cell's
/// own, at most 255, so `+ 1` needs no saturation). A serial chain of an increment and a
/// minimum per cell. Measured slower (docs/DEVIATIONS.md): vectorised doubling steps (four over
/// the row, one carry per 16 cells), a running minimum of `a[j] − j`, and a saturating
/// increment from `u32::MAX` in place of the first cell's value.
fn running_min_plus_one(a: &mut [u8], reverse: bool) {
    let n = a.len();
    if n == 0 {
        return;
    }
    let mut run = u32::from(if reverse { a[n - 1] } else { a[0] });
    let mut visit = |v: &mut u8| {
        run = u32::from(*v).min(run + 1);
        *v = run as u8;
    };
    if reverse {
        a[..n - 1].iter_mut().rev().for_each(&mut visit);
    } else {
        a[1..].iter_mut().for_each(&mut visit);
    }
}

/// [`traverse_ray`](crate::traverse_ray) with the direction given as `(sin, cos)` and the cells
/// that `free` knows to be free skipped: `visit(ix, iy, t)` is called, in order, for every other
/// cell the ray crosses within `max_range_m` (the cells `traverse_ray` would visit, less those
/// with `free.get(ix, iy) > 0`), with the entry distance `t` in metres. A ray that meets a cell
/// at distance `k ≥ 3` jumps `(k − 1) / max(|sin|, |cos|)` cells along itself (less a margin;
/// it stays within Chebyshev distance `k − 1`, where all cells are free), jumps again from the
/// cell it lands in while that cell's distance is 3 or more, and restarts the cell-by-cell
/// traversal from the last landing point. Where `traverse_ray` breaks a tie by rounding (a ray
/// exactly through a cell corner, or a boundary exactly at the range), the restarted traversal
/// may break it the other way; elsewhere the same cells are visited.
/// The traversal stops when `visit` returns `false` or the range is used up.
#[inline]
pub fn traverse_ray_skipping_free(
    spec: &GridSpec,
    origin: [f64; 2],
    sin_cos: (f64, f64),
    max_range_m: f64,
    free: &FreeDistance,
    visit: impl FnMut(i64, i64, f64) -> bool,
) {
    traverse_ray_skipping_free_along(
        spec,
        origin,
        &RayDirection::new(sin_cos),
        max_range_m,
        free,
        visit,
    );
}

/// A ray direction `(sin, cos)` with what [`traverse_ray_skipping_free_along`] derives from it
/// (the ray parameter between two cell boundaries along each axis, and the jump's stretch),
/// computed once for the many rays of one direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayDirection {
    sin_cos: (f64, f64),
    deltas: (f64, f64),
    stretch: f64,
}

impl RayDirection {
    /// The direction `(sin, cos)`.
    pub fn new((s, c): (f64, f64)) -> Self {
        Self {
            sin_cos: (s, c),
            deltas: (delta(s), delta(c)),
            // A move of `u` along the ray changes each cell index by less than
            // `u · max(|sin|, |cos|)` plus one, from any point of a cell: a jump of
            // `(k − 1 − 1e-6) / max(|sin|, |cos|)` stays within Chebyshev distance `k − 1` of the
            // cell, in the known-free square.
            stretch: 1.0 / s.abs().max(c.abs()),
        }
    }

    /// `(sin, cos)`.
    pub fn sin_cos(&self) -> (f64, f64) {
        self.sin_cos
    }
}

/// [`traverse_ray_skipping_free`] along a [`RayDirection`] (the same cells, distances and calls).
#[inline]
pub fn traverse_ray_skipping_free_along(
    spec: &GridSpec,
    origin: [f64; 2],
    dir: &RayDirection,
    max_range_m: f64,
    free: &FreeDistance,
    mut visit: impl FnMut(i64, i64, f64) -> bool,
) {
    let (s, c) = dir.sin_cos;
    if !(s.is_finite() && c.is_finite()) {
        return;
    }
    let Some((g, range)) = ray_in_cells(spec, origin, max_range_m) else {
        return;
    };
    let (deltas, stretch) = (dir.deltas, dir.stretch);
    let mut t = 0.0;
    let (mut ix, mut iy) = (floor_i64(g[0]), floor_i64(g[1]));
    let mut k = free.get(ix, iy);
    loop {
        // Jumps from jump point to jump point while the cell's free distance allows, with no
        // cell boundary computed on the way.
        while k >= 3 {
            let jump = ((k - 1) as f64 - 1e-6) * stretch;
            if t + jump > range {
                return;
            }
            t += jump;
            (ix, iy) = (floor_i64(g[0] + t * c), floor_i64(g[1] + t * s));
            k = free.get(ix, iy);
        }
        // Cell by cell from the point at `t` (in the cell `(ix, iy)`), until a cell far enough
        // from the unknown and occupied ones to jump again.
        let mut ray = Dda::at_with(g, (s, c), deltas, t);
        loop {
            if k == 0 && !visit(ray.ix, ray.iy, t * (1.0 / spec.resolution)) {
                return;
            }
            t = ray.step();
            if t > range {
                return;
            }
            k = free.get(ray.ix, ray.iy);
            if k >= 3 {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{FREE, OCCUPIED, UNKNOWN};
    use proptest::prelude::*;

    /// [`FreeDistance::of`] as first written: every cell of the window in both passes, the
    /// running minima serially. The reference of the test below.
    fn chamfer_over_the_whole_window(
        grid: &OccupancyGrid,
        focus: Option<([f64; 2], f64)>,
    ) -> FreeDistance {
        let shape = FreeDistance::of(grid, focus);
        let (x0, y0, width, height) = (shape.x0, shape.y0, shape.width, shape.height);
        let spec = &grid.spec;
        let pw = width + 2;
        let mut p = vec![0u8; pw * (height + 2)];
        for y in 0..height {
            let row = (y0 as usize + y) * spec.width + x0 as usize;
            for x in 0..width {
                p[(y + 1) * pw + 1 + x] = if grid.cells[row + x] <= 0.0 { 255 } else { 0 };
            }
        }
        let cell = |p: &[u8], x: usize, y: usize| p[y * pw + x];
        for y in 1..=height {
            let mut run = 0u32;
            for x in 1..=width {
                let up = cell(&p, x - 1, y - 1)
                    .min(cell(&p, x, y - 1))
                    .min(cell(&p, x + 1, y - 1));
                let v = p[y * pw + x].min(up.saturating_add(1));
                run = u32::from(v).min(run + 1);
                p[y * pw + x] = run as u8;
            }
        }
        for y in (1..=height).rev() {
            let mut run = 0u32;
            for x in (1..=width).rev() {
                let down =
                    cell(&p, x - 1, y + 1)
                        .min(cell(&p, x, y + 1))
                        .min(cell(&p, x + 1, y + 1));
                let v = p[y * pw + x].min(down.saturating_add(1));
                run = u32::from(v).min(run + 1);
                p[y * pw + x] = run as u8;
            }
        }
        FreeDistance {
            x0,
            y0,
            width,
            height,
            d: p,
        }
    }

    /// A grid of `w × h` free cells with `boxes` rectangles of walls, unknown and uncertain
    /// cells, from `seed`.
    fn grid(w: usize, h: usize, boxes: usize, seed: u64) -> OccupancyGrid {
        let spec = GridSpec {
            width: w,
            height: h,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let mut g = OccupancyGrid::filled(spec, FREE);
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = move |n: usize| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % n as u64) as usize
        };
        for _ in 0..boxes {
            let (cx, cy) = (next(w), next(h));
            let (bw, bh) = (1 + next(w / 4 + 1), 1 + next(h / 4 + 1));
            let v = [OCCUPIED, UNKNOWN, 0.3, FREE][next(4)];
            for iy in cy..(cy + bh).min(h) {
                for ix in cx..(cx + bw).min(w) {
                    g.set(ix, iy, v);
                }
            }
        }
        g
    }

    /// Outside its window the distance is 0 on every side, down to the extreme signed indices
    /// (the window's offsets wrap, so a negative one must not read as inside).
    #[test]
    fn free_distance_is_zero_outside_the_window() {
        let g = grid(40, 30, 0, 0);
        let free = FreeDistance::of(&g, Some(([0.8, 0.6], 0.4)));
        let (x0, y0) = (free.x0, free.y0);
        let (x1, y1) = (x0 + free.width as i64, y0 + free.height as i64);
        assert!(free.width > 0 && free.height > 0 && x0 > 0 && y0 > 0);
        let inside = free.get(x0 + free.width as i64 / 2, y0 + free.height as i64 / 2);
        assert!(inside > 0, "a free cell inside the window has a distance");
        for (ix, iy) in [
            (x0 - 1, y0),
            (x0, y0 - 1),
            (x1, y0),
            (x0, y1),
            (-1, y0),
            (x0, -1),
            (i64::MIN, y0),
            (x0, i64::MIN),
            (i64::MAX, y0),
            (x0, i64::MAX),
            (i64::MIN, i64::MAX),
        ] {
            assert_eq!(free.get(ix, iy), 0, "cell ({ix}, {iy})");
        }
        assert!(free.get(x0, y0) > 0 && free.get(x1 - 1, y1 - 1) > 0);
        assert!(!g.spec.contains_cell(-1, 0) && !g.spec.contains_cell(0, i64::MIN));
        assert!(!g.spec.contains_cell(40, 0) && g.spec.contains_cell(39, 29));
    }

    /// `at` is `get` at the point's cell (`GridSpec::cell_of`), on and off the grid, at cell
    /// boundaries, and 0 for a point that is not finite.
    #[test]
    fn free_distance_at_a_point_is_that_of_its_cell() {
        let mut g = grid(60, 50, 6, 3);
        g.spec.origin = [-0.7, 0.3];
        let free = FreeDistance::of(&g, None);
        let mut hits = 0;
        for i in 0..4000 {
            let x = -1.5 + 0.0013 * i as f64;
            let y = -0.5 + 0.00071 * (i * 7 % 4000) as f64;
            for p in [[x, y], [(x * 25.0).round() / 25.0 - 0.7, y]] {
                let (ix, iy) = g.spec.cell_of(p);
                assert_eq!(free.at(&g.spec, p), free.get(ix, iy), "{p:?}");
                hits += usize::from(free.get(ix, iy) > 0);
            }
        }
        assert!(hits > 1000, "{hits}");
        for p in [
            [f64::NAN, 1.0],
            [1.0, f64::INFINITY],
            [f64::NEG_INFINITY, 0.5],
        ] {
            assert_eq!(free.at(&g.spec, p), 0);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(96))]
        /// The passes over the rows' spans give the distances of the plain
        /// chamfer passes over the whole window, to the cell: grids up to 700 cells a side
        /// (free squares beyond the cap of 255, rows of every span length), with and without a
        /// focus.
        #[test]
        fn free_distance_over_the_spans_is_the_plain_chamfer(
            w in 1usize..700, h in 1usize..700, boxes in 0usize..12, seed in any::<u64>(),
            focus in proptest::option::of((0.0f64..28.0, 0.0f64..28.0, 0.0f64..20.0)),
        ) {
            let g = grid(w, h, boxes, seed);
            let focus = focus.map(|(x, y, r)| ([x, y], r));
            prop_assert_eq!(FreeDistance::of(&g, focus), chamfer_over_the_whole_window(&g, focus));
        }
    }
}
