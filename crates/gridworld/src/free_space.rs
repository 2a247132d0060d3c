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
    /// over the whole grid with `None`. Cost: three passes over the window's cells.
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
        for y in 0..height {
            let row = (y0 as usize + y) * spec.width + x0 as usize;
            let cells = &grid.cells[row..row + width];
            let out = &mut p[(y + 1) * pw + 1..(y + 1) * pw + 1 + width];
            for (v, &c) in out.iter_mut().zip(cells) {
                *v = if c <= 0.0 { u8::MAX } else { 0 };
            }
        }
        // Two chamfer passes with unit weights on the 8 neighbours give the exact Chebyshev
        // distance. Each row takes the three neighbours in the row before (after), then its left
        // (right) neighbour as a running minimum.
        let from_row = |r: &mut [u8], b: &[u8]| {
            for (v, w) in r[1..=width].iter_mut().zip(b[..pw].windows(3)) {
                *v = (*v).min(w[0].min(w[1]).min(w[2]).saturating_add(1));
            }
        };
        // In u32, so that neither the minimum nor the increment branches (`run` never exceeds
        // the cell's own value, at most 255).
        let run = |v: &mut u8, run: &mut u32| {
            *run = u32::from(*v).min(*run + 1);
            *v = *run as u8;
        };
        for y in 1..=height {
            let (lo, hi) = p.split_at_mut(y * pw);
            let r = &mut hi[..pw];
            from_row(r, &lo[(y - 1) * pw..]);
            let mut m = 0;
            r[1..=width].iter_mut().for_each(|v| run(v, &mut m));
        }
        for y in (1..=height).rev() {
            let (lo, hi) = p.split_at_mut((y + 1) * pw);
            let r = &mut lo[y * pw..];
            from_row(r, &hi[..pw]);
            let mut m = 0;
            r[1..=width].iter_mut().rev().for_each(|v| run(v, &mut m));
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
        let (x, y) = (ix.wrapping_sub(self.x0), iy.wrapping_sub(self.y0));
        if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height {
            return 0;
        }
        self.d[(y as usize + 1) * (self.width + 2) + x as usize + 1]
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
    (s, c): (f64, f64),
    max_range_m: f64,
    free: &FreeDistance,
    mut visit: impl FnMut(i64, i64, f64) -> bool,
) {
    if !(s.is_finite() && c.is_finite()) {
        return;
    }
    let Some((g, range)) = ray_in_cells(spec, origin, max_range_m) else {
        return;
    };
    let inv_res = 1.0 / spec.resolution;
    let deltas = (delta(s), delta(c));
    // A move of `u` along the ray changes each cell index by less than `u · max(|sin|, |cos|)`
    // plus one, from any point of a cell: a jump of `(k − 1 − 1e-6) / max(|sin|, |cos|)` stays
    // within Chebyshev distance `k − 1` of the cell, in the known-free square.
    let stretch = 1.0 / s.abs().max(c.abs());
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
            if k == 0 && !visit(ray.ix, ray.iy, t * inv_res) {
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
