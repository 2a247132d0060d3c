//! Grid geometry ([`GridSpec`]), occupancy values ([`OccupancyGrid`]) and exact ray traversal
//! ([`traverse_ray`]).

use serde::{Deserialize, Serialize};

/// Value of a free cell.
pub const FREE: f32 = 0.0;
/// Value of an unknown cell (never observed, or unknown in a ROS map).
pub const UNKNOWN: f32 = 0.5;
/// Value of an occupied cell.
pub const OCCUPIED: f32 = 1.0;

/// The three classes of a cell value.
///
/// Values below 0.25 are free, above 0.75 occupied, anything else (including NaN) unknown. The
/// simulator itself only ever writes [`FREE`], [`UNKNOWN`] and [`OCCUPIED`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum CellClass {
    /// Free space.
    Free,
    /// Not known.
    Unknown,
    /// An obstacle.
    Occupied,
}

impl CellClass {
    /// Classifies a cell value.
    #[inline]
    pub fn of(value: f32) -> Self {
        if value < 0.25 {
            CellClass::Free
        } else if value > 0.75 {
            CellClass::Occupied
        } else {
            CellClass::Unknown
        }
    }

    /// The canonical value of this class.
    pub fn value(self) -> f32 {
        match self {
            CellClass::Free => FREE,
            CellClass::Unknown => UNKNOWN,
            CellClass::Occupied => OCCUPIED,
        }
    }
}

/// Geometry of a grid: size, resolution and placement in the floor-plan frame.
///
/// Cell `(ix, iy)` covers `[origin[0] + ix / resolution, origin[0] + (ix + 1) / resolution)` along
/// x and likewise along y (y increases upwards); storage is row-major, index `iy * width + ix`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Number of cells along x.
    pub width: usize,
    /// Number of cells along y.
    pub height: usize,
    /// Cells per metre (25 in the paper).
    pub resolution: f64,
    /// Position in metres of the lower-left corner of cell `(0, 0)`.
    pub origin: [f64; 2],
}

impl GridSpec {
    /// Number of cells.
    #[inline]
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True if the grid has no cell.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Side of one cell in metres.
    #[inline]
    pub fn cell_size(&self) -> f64 {
        1.0 / self.resolution
    }

    /// Extent of the grid in metres, `[width_m, height_m]`.
    pub fn size_m(&self) -> [f64; 2] {
        [
            self.width as f64 / self.resolution,
            self.height as f64 / self.resolution,
        ]
    }

    /// Upper-right corner of the grid in metres.
    pub fn max_corner(&self) -> [f64; 2] {
        let s = self.size_m();
        [self.origin[0] + s[0], self.origin[1] + s[1]]
    }

    /// The cell containing `p`, unchecked: it may lie outside the grid. Non-finite input gives
    /// `(i64::MIN, i64::MIN)`, which is outside every grid.
    #[inline]
    pub fn cell_of(&self, p: [f64; 2]) -> (i64, i64) {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return (i64::MIN, i64::MIN);
        }
        (
            ((p[0] - self.origin[0]) * self.resolution).floor() as i64,
            ((p[1] - self.origin[1]) * self.resolution).floor() as i64,
        )
    }

    /// The cell containing `p`, or `None` outside the grid (or for non-finite input).
    #[inline]
    pub fn world_to_cell(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let (ix, iy) = self.cell_of(p);
        self.checked_cell(ix, iy)
    }

    /// `Some((ix, iy))` if the signed cell lies in the grid.
    #[inline]
    pub fn checked_cell(&self, ix: i64, iy: i64) -> Option<(usize, usize)> {
        if self.contains_cell(ix, iy) {
            Some((ix as usize, iy as usize))
        } else {
            None
        }
    }

    /// True if the signed cell lies in the grid.
    #[inline]
    pub fn contains_cell(&self, ix: i64, iy: i64) -> bool {
        // A negative index wraps to beyond every width: one comparison per axis.
        (ix as u64) < self.width as u64 && (iy as u64) < self.height as u64
    }

    /// Centre of cell `(ix, iy)` in metres.
    #[inline]
    pub fn cell_center(&self, ix: usize, iy: usize) -> [f64; 2] {
        self.cell_center_i64(ix as i64, iy as i64)
    }

    /// Centre of a (possibly out-of-grid) cell in metres.
    #[inline]
    pub fn cell_center_i64(&self, ix: i64, iy: i64) -> [f64; 2] {
        [
            self.origin[0] + (ix as f64 + 0.5) / self.resolution,
            self.origin[1] + (iy as f64 + 0.5) / self.resolution,
        ]
    }

    /// True if the point lies inside the grid rectangle.
    #[inline]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.world_to_cell(p).is_some()
    }

    /// Storage index of cell `(ix, iy)`.
    #[inline]
    pub fn index(&self, ix: usize, iy: usize) -> usize {
        iy * self.width + ix
    }

    /// Cell of a storage index.
    #[inline]
    pub fn cell_of_index(&self, index: usize) -> (usize, usize) {
        (index % self.width, index / self.width)
    }
}

/// An occupancy grid: cell values [`FREE`] (0), [`UNKNOWN`] (0.5) or [`OCCUPIED`] (1).
///
/// Both the true world and the robot's belief map use this type.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Geometry.
    pub spec: GridSpec,
    /// Row-major cell values, `spec.width * spec.height` of them.
    pub cells: Vec<f32>,
}

impl OccupancyGrid {
    /// A grid with every cell set to `value`.
    pub fn filled(spec: GridSpec, value: f32) -> Self {
        OccupancyGrid {
            spec,
            cells: vec![value; spec.len()],
        }
    }

    /// Value of cell `(ix, iy)`; out of bounds reads as [`OCCUPIED`].
    #[inline]
    pub fn get(&self, ix: usize, iy: usize) -> f32 {
        if ix < self.spec.width && iy < self.spec.height {
            self.cells[self.spec.index(ix, iy)]
        } else {
            OCCUPIED
        }
    }

    /// Value of a signed cell; out of bounds reads as [`OCCUPIED`].
    #[inline]
    pub fn get_i64(&self, ix: i64, iy: i64) -> f32 {
        match self.spec.checked_cell(ix, iy) {
            Some((x, y)) => self.cells[self.spec.index(x, y)],
            None => OCCUPIED,
        }
    }

    /// Value at a position in metres; outside the grid reads as [`OCCUPIED`].
    #[inline]
    pub fn value_at(&self, p: [f64; 2]) -> f32 {
        let (ix, iy) = self.spec.cell_of(p);
        self.get_i64(ix, iy)
    }

    /// Sets cell `(ix, iy)`; out-of-bounds writes are ignored.
    #[inline]
    pub fn set(&mut self, ix: usize, iy: usize, value: f32) {
        if ix < self.spec.width && iy < self.spec.height {
            let i = self.spec.index(ix, iy);
            self.cells[i] = value;
        }
    }

    /// Class of cell `(ix, iy)` (out of bounds is occupied).
    #[inline]
    pub fn class(&self, ix: usize, iy: usize) -> CellClass {
        CellClass::of(self.get(ix, iy))
    }

    /// True if cell `(ix, iy)` is free (out of bounds is not).
    #[inline]
    pub fn is_free(&self, ix: usize, iy: usize) -> bool {
        self.class(ix, iy) == CellClass::Free
    }

    /// True if the signed cell is free (out of bounds is not).
    #[inline]
    pub fn is_free_i64(&self, ix: i64, iy: i64) -> bool {
        CellClass::of(self.get_i64(ix, iy)) == CellClass::Free
    }

    /// True if cell `(ix, iy)` is occupied (out of bounds is).
    #[inline]
    pub fn is_occupied(&self, ix: usize, iy: usize) -> bool {
        self.class(ix, iy) == CellClass::Occupied
    }

    /// True if cell `(ix, iy)` is unknown.
    #[inline]
    pub fn is_unknown(&self, ix: usize, iy: usize) -> bool {
        self.class(ix, iy) == CellClass::Unknown
    }

    /// Number of cells of each class: `(free, unknown, occupied)`.
    pub fn counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for &v in &self.cells {
            match CellClass::of(v) {
                CellClass::Free => c.0 += 1,
                CellClass::Unknown => c.1 += 1,
                CellClass::Occupied => c.2 += 1,
            }
        }
        c
    }

    /// A grid of the same geometry with every cell [`UNKNOWN`] (a fresh belief map).
    pub fn unknown_like(&self) -> Self {
        OccupancyGrid::filled(self.spec, UNKNOWN)
    }
}

/// `x.floor() as i64` without a library call (the same value for every finite `x` within
/// `i64`'s range, and the same saturation beyond).
#[inline]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) > x {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// The grid coordinates (cells) of `origin`, and the range in cells: `max_range_m` clamped to the
/// distance beyond which a ray from there has left the grid for good. `None` for an origin that
/// is not finite or a range that is negative or NaN.
#[inline]
pub(crate) fn ray_in_cells(
    spec: &GridSpec,
    origin: [f64; 2],
    max_range_m: f64,
) -> Option<([f64; 2], f64)> {
    if !(origin[0].is_finite() && origin[1].is_finite() && max_range_m >= 0.0) {
        return None;
    }
    let res = spec.resolution;
    let gx = (origin[0] - spec.origin[0]) * res;
    let gy = (origin[1] - spec.origin[1]) * res;
    let dx = gx.abs().max((gx - spec.width as f64).abs());
    let dy = gy.abs().max((gy - spec.height as f64).abs());
    let range = max_range_m * res;
    // far = sqrt(dx² + dy²) + 2 exceeds max(dx, dy) + 1 even as rounded (for any grid below
    // 1e15 cells), so a range within that is the minimum without the square root.
    if range <= dx.max(dy) + 1.0 {
        return Some(([gx, gy], range));
    }
    let far = (dx * dx + dy * dy).sqrt() + 2.0;
    Some(([gx, gy], range.min(far)))
}

/// The ray parameter between two cell boundaries along an axis with direction component `d`
/// (`|1 / d|`, infinite for 0).
#[inline]
pub(crate) fn delta(d: f64) -> f64 {
    if d > 0.0 {
        1.0 / d
    } else if d < 0.0 {
        -1.0 / d
    } else {
        f64::INFINITY
    }
}

/// Along one axis, from coordinate `p` in cell `i` with direction component `d` (and
/// `delta(d)`): the step, the ray parameter of the first cell boundary (counted from `t0`) and
/// the parameter between two.
#[inline]
fn axis(p: f64, i: i64, d: f64, delta_d: f64, t0: f64) -> (i64, f64, f64) {
    // `delta_d` is `1 / |d|`: a product where a quotient would be (the same up to one rounding).
    if d > 0.0 {
        (1, t0 + (i as f64 + 1.0 - p) * delta_d, delta_d)
    } else if d < 0.0 {
        (-1, t0 + (p - i as f64) * delta_d, delta_d)
    } else {
        (0, f64::INFINITY, f64::INFINITY)
    }
}

/// The state of an Amanatides-Woo traversal: the cell, and the ray parameters (in cells) at which
/// the ray crosses the next x and y cell boundaries.
pub(crate) struct Dda {
    pub(crate) ix: i64,
    pub(crate) iy: i64,
    step_x: i64,
    step_y: i64,
    t_max_x: f64,
    t_max_y: f64,
    t_delta_x: f64,
    t_delta_y: f64,
}

impl Dda {
    /// The traversal of the ray from grid coordinates `g` along `(sin, cos)`, from the cell it
    /// is in at parameter `t0` (cells) on.
    #[inline]
    pub(crate) fn at(g: [f64; 2], (s, c): (f64, f64), t0: f64) -> Self {
        Self::at_with(g, (s, c), (delta(s), delta(c)), t0)
    }

    /// [`at`](Self::at) with the parameters between two boundaries, `(delta(s), delta(c))`,
    /// computed once for the ray (a traversal that restarts reuses them).
    #[inline]
    pub(crate) fn at_with(
        g: [f64; 2],
        (s, c): (f64, f64),
        (delta_s, delta_c): (f64, f64),
        t0: f64,
    ) -> Self {
        let (px, py) = (g[0] + t0 * c, g[1] + t0 * s);
        let (ix, iy) = (floor_i64(px), floor_i64(py));
        let (step_x, t_max_x, t_delta_x) = axis(px, ix, c, delta_c, t0);
        let (step_y, t_max_y, t_delta_y) = axis(py, iy, s, delta_s, t0);
        Dda {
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

    /// Into the next cell (the x-neighbour first at a corner); returns the parameter at which
    /// the ray enters it.
    #[inline]
    pub(crate) fn step(&mut self) -> f64 {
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

/// Visits, in order, every grid cell that a ray crosses (Amanatides-Woo exact traversal).
///
/// The ray starts at `origin` (metres) with heading `direction_rad` (0 along +x, counter-clockwise)
/// and ends at `max_range_m`. For each cell it calls `visit(ix, iy, t)` where `t` is the distance in
/// metres along the ray at which the ray enters the cell (0 for the start cell); the traversal stops
/// when `visit` returns `false` or the range is used up. Cells may lie outside the grid (the caller
/// decides what that means, e.g. [`OccupancyGrid::get_i64`] reads them as occupied); the range is
/// clamped to the distance at which the ray has certainly left the grid, so an infinite range
/// terminates. When the ray passes exactly through a cell corner the x-neighbour is visited first.
#[inline]
pub fn traverse_ray(
    spec: &GridSpec,
    origin: [f64; 2],
    direction_rad: f64,
    max_range_m: f64,
    mut visit: impl FnMut(i64, i64, f64) -> bool,
) {
    if !direction_rad.is_finite() {
        return;
    }
    let Some((g, range)) = ray_in_cells(spec, origin, max_range_m) else {
        return;
    };
    let inv_res = 1.0 / spec.resolution;
    let mut ray = Dda::at(g, direction_rad.sin_cos(), 0.0);
    let mut t = 0.0;
    loop {
        if !visit(ray.ix, ray.iy, t * inv_res) {
            return;
        }
        t = ray.step();
        if t > range {
            return;
        }
    }
}

#[cfg(test)]
mod ray_range_tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The range in cells is `min(range, sqrt(dx² + dy²) + 2)` as computed in full, also
        /// when the square root is skipped (origins inside and far outside the grid, ranges
        /// from 0 to beyond the grid).
        #[test]
        fn ray_range_is_the_full_minimum(
            x in -50.0..150.0f64,
            y in -50.0..150.0f64,
            range in 0.0..400.0f64,
        ) {
            let spec = GridSpec { width: 80, height: 50, resolution: 2.5, origin: [-3.0, 1.0] };
            let (g, r) = ray_in_cells(&spec, [x, y], range).unwrap();
            let dx = g[0].abs().max((g[0] - 80.0).abs());
            let dy = g[1].abs().max((g[1] - 50.0).abs());
            let full = (range * 2.5).min((dx * dx + dy * dy).sqrt() + 2.0);
            prop_assert_eq!(r.to_bits(), full.to_bits());
        }
    }
}
