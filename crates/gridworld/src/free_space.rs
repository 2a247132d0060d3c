//! Free space around known-free cells, for ray traversals that skip it.
//!
//! A map sample along a beam ([`traverse_ray`](crate::traverse_ray) over a belief map) spends
//! most of its time stepping through cells that are known to be free and cannot stop the beam.
//! [`FreeDistance`] stores, for each cell of a window of a grid, the Chebyshev distance (in cells)
//! to the nearest cell that is not known free; [`traverse_ray_skipping_free`] uses it to jump
//! over such cells. Both are exact: the skipped cells are free, and every other cell is visited
//! in the same order, with the same entry distance up to rounding, as by `traverse_ray`.

use crate::grid::{GridSpec, OccupancyGrid};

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
        let mut d = Vec::with_capacity(width * height);
        for y in 1..=height {
            d.extend_from_slice(&p[y * pw + 1..y * pw + 1 + width]);
        }
        FreeDistance {
            x0,
            y0,
            width,
            height,
            d,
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
        self.d[y as usize * self.width + x as usize]
    }
}

/// `x.floor() as i64` without a library call (the same value for every finite `x` within
/// `i64`'s range, and the same saturation beyond).
#[inline]
fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) > x {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// The state of an Amanatides-Woo traversal: the cell, and the ray parameters (in cells) at which
/// the ray crosses the next x and y cell boundaries.
struct Dda {
    gx: f64,
    gy: f64,
    s: f64,
    c: f64,
    ix: i64,
    iy: i64,
    step_x: i64,
    step_y: i64,
    t_max_x: f64,
    t_max_y: f64,
    t_delta_x: f64,
    t_delta_y: f64,
}

impl Dda {
    /// The traversal from grid coordinates `(gx, gy)` along `(c, s)` = (cos, sin), with the
    /// crossings counted from ray parameter `t0`.
    #[inline]
    fn at(gx: f64, gy: f64, s: f64, c: f64, t0: f64) -> Self {
        let (px, py) = if t0 == 0.0 {
            (gx, gy)
        } else {
            (gx + t0 * c, gy + t0 * s)
        };
        let ix = floor_i64(px);
        let iy = floor_i64(py);
        let (step_x, t_max_x, t_delta_x) = if c > 0.0 {
            (1, t0 + (ix as f64 + 1.0 - px) / c, 1.0 / c)
        } else if c < 0.0 {
            (-1, t0 + (px - ix as f64) / -c, -1.0 / c)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        };
        let (step_y, t_max_y, t_delta_y) = if s > 0.0 {
            (1, t0 + (iy as f64 + 1.0 - py) / s, 1.0 / s)
        } else if s < 0.0 {
            (-1, t0 + (py - iy as f64) / -s, -1.0 / s)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        };
        Dda {
            gx,
            gy,
            s,
            c,
            ix,
            iy,
            step_x,
            step_y,
            t_max_x,
            t_max_y,
            t_delta_x,
            t_delta_y,
        }
    }

    /// Into the next cell; returns the parameter at which the ray enters it.
    #[inline]
    fn step(&mut self) -> f64 {
        if self.t_max_x <= self.t_max_y {
            let t = self.t_max_x;
            self.ix += self.step_x;
            self.t_max_x += self.t_delta_x;
            t
        } else {
            let t = self.t_max_y;
            self.iy += self.step_y;
            self.t_max_y += self.t_delta_y;
            t
        }
    }
}

/// [`traverse_ray`](crate::traverse_ray) with the direction given as `(sin, cos)` and the cells
/// that `free` knows to be free skipped: `visit(ix, iy, t)` is called, in order, for every other
/// cell the ray crosses within `max_range_m` (the cells `traverse_ray` would visit, less those
/// with `free.get(ix, iy) > 0`), with the entry distance `t` in metres. A ray that meets a cell
/// at distance `k ≥ 3` jumps `k − 1` cells along itself (all cells within that Chebyshev
/// distance are free) and restarts the traversal there; rays through exact cell corners may
/// then order two corner cells differently from `traverse_ray` (the same cells are visited).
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
    if !(origin[0].is_finite() && origin[1].is_finite() && s.is_finite() && c.is_finite())
        || max_range_m.is_nan()
        || max_range_m < 0.0
    {
        return;
    }
    let res = spec.resolution;
    let gx = (origin[0] - spec.origin[0]) * res;
    let gy = (origin[1] - spec.origin[1]) * res;
    let far = {
        let dx = gx.abs().max((gx - spec.width as f64).abs());
        let dy = gy.abs().max((gy - spec.height as f64).abs());
        (dx * dx + dy * dy).sqrt() + 2.0
    };
    let range = (max_range_m * res).min(far);
    let inv_res = 1.0 / res;
    let mut ray = Dda::at(gx, gy, s, c, 0.0);
    let mut t = 0.0;
    loop {
        let k = free.get(ray.ix, ray.iy);
        if k >= 3 {
            let jump = (k - 1) as f64 - 1e-6;
            if t + jump > range {
                return;
            }
            ray = Dda::at(ray.gx, ray.gy, ray.s, ray.c, t + jump);
        } else if k == 0 && !visit(ray.ix, ray.iy, t * inv_res) {
            return;
        }
        t = ray.step();
        if t > range {
            return;
        }
    }
}
