//! Configuration space of the disc robot, flood fill and reachability.

use std::collections::VecDeque;

use crate::grid::{CellClass, GridSpec, OccupancyGrid};
use crate::world::disc_collides_with;

/// True if a disc of radius `r` (metres) centred at `p` collides with `grid`, with the same rule as
/// [`crate::World`]: outside the grid rectangle, centre cell not free, or any non-free cell centre
/// within `r` (unknown cells count as obstacles).
pub fn disc_collides(grid: &OccupancyGrid, p: [f64; 2], r: f64) -> bool {
    disc_collides_with(&grid.spec, p, r, |i| {
        CellClass::of(grid.cells[i]) != CellClass::Free
    })
}

/// The robot's configuration space on the grid: cell `c` is free if the disc centred at the
/// centre of `c` does not collide (see [`disc_collides`]). This is the disc-dilated free space.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigSpace {
    /// Geometry (that of the map).
    pub spec: GridSpec,
    /// Robot radius in metres.
    pub robot_radius: f64,
    /// Row-major, `true` where the robot's centre may be.
    pub free: Vec<bool>,
}

impl ConfigSpace {
    /// Dilates the non-free cells of `grid` by the disc of radius `robot_radius` (metres).
    pub fn new(grid: &OccupancyGrid, robot_radius: f64) -> Self {
        let spec = grid.spec;
        let (w, h) = (spec.width as i64, spec.height as i64);
        let r = robot_radius.max(0.0) * spec.resolution;
        let blocked: Vec<bool> = grid
            .cells
            .iter()
            .map(|&v| CellClass::of(v) != CellClass::Free)
            .collect();
        let mut free: Vec<bool> = blocked.iter().map(|b| !b).collect();
        // Border: the disc must stay inside the grid rectangle.
        for iy in 0..h {
            for ix in 0..w {
                let (cx, cy) = (ix as f64 + 0.5, iy as f64 + 0.5);
                if cx - r < 0.0 || cy - r < 0.0 || cx + r > w as f64 || cy + r > h as f64 {
                    free[(iy * w + ix) as usize] = false;
                }
            }
        }
        // Disc offsets with centre distance <= r.
        let ri = r.floor() as i64;
        let mut offs = Vec::new();
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f64) <= r * r && (dx, dy) != (0, 0) {
                    offs.push((dx, dy));
                }
            }
        }
        // Only obstacle cells with a free 4-neighbour can newly block anything.
        for iy in 0..h {
            for ix in 0..w {
                let i = (iy * w + ix) as usize;
                if !blocked[i] {
                    continue;
                }
                let edge = [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|&(dx, dy)| {
                    let (x, y) = (ix + dx, iy + dy);
                    x >= 0 && y >= 0 && x < w && y < h && !blocked[(y * w + x) as usize]
                });
                if !edge {
                    continue;
                }
                for &(dx, dy) in &offs {
                    let (x, y) = (ix + dx, iy + dy);
                    if x >= 0 && y >= 0 && x < w && y < h {
                        free[(y * w + x) as usize] = false;
                    }
                }
            }
        }
        ConfigSpace {
            spec,
            robot_radius,
            free,
        }
    }

    /// True if the robot's centre may be at the centre of `(ix, iy)`; out of bounds is not free.
    #[inline]
    pub fn is_free_i64(&self, ix: i64, iy: i64) -> bool {
        self.spec
            .checked_cell(ix, iy)
            .is_some_and(|(x, y)| self.free[self.spec.index(x, y)])
    }

    /// The free cell nearest to `p` among its cell and the 8 neighbours, if any.
    pub fn snap(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let (cx, cy) = self.spec.cell_of(p);
        if self.is_free_i64(cx, cy) {
            return self.spec.checked_cell(cx, cy);
        }
        let mut best: Option<((usize, usize), f64)> = None;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (x, y) = (cx.saturating_add(dx), cy.saturating_add(dy));
                if self.is_free_i64(x, y) {
                    let c = self.spec.cell_center_i64(x, y);
                    let d = (c[0] - p[0]).hypot(c[1] - p[1]);
                    if best.is_none_or(|(_, bd)| d < bd) {
                        best = Some(((x as usize, y as usize), d));
                    }
                }
            }
        }
        best.map(|(c, _)| c)
    }

    /// Cells reachable from `start` through free cells (8-connected; a diagonal move also needs
    /// both side cells free). Returns a row-major mask; empty start gives all `false`.
    pub fn flood_fill(&self, start: (usize, usize)) -> Vec<bool> {
        let spec = self.spec;
        let mut seen = vec![false; spec.len()];
        if start.0 >= spec.width
            || start.1 >= spec.height
            || !self.free[spec.index(start.0, start.1)]
        {
            return seen;
        }
        let mut queue = VecDeque::new();
        seen[spec.index(start.0, start.1)] = true;
        queue.push_back((start.0 as i64, start.1 as i64));
        while let Some((x, y)) = queue.pop_front() {
            for dy in -1..=1i64 {
                for dx in -1..=1i64 {
                    if dx == 0 && dy == 0 {
                        continue;
                    }
                    let (nx, ny) = (x + dx, y + dy);
                    if !self.is_free_i64(nx, ny) {
                        continue;
                    }
                    if dx != 0
                        && dy != 0
                        && !(self.is_free_i64(x + dx, y) && self.is_free_i64(x, y + dy))
                    {
                        continue;
                    }
                    let i = spec.index(nx as usize, ny as usize);
                    if !seen[i] {
                        seen[i] = true;
                        queue.push_back((nx, ny));
                    }
                }
            }
        }
        seen
    }

    /// Connected components of the free cells (same connectivity as [`ConfigSpace::flood_fill`]):
    /// a label per cell (0 for blocked cells, 1.. for components) and the number of components.
    pub fn components(&self) -> (Vec<u32>, u32) {
        let spec = self.spec;
        let mut label = vec![0u32; spec.len()];
        let mut n = 0;
        for i in 0..spec.len() {
            if self.free[i] && label[i] == 0 {
                n += 1;
                let mask = self.flood_fill(spec.cell_of_index(i));
                for (l, m) in label.iter_mut().zip(mask) {
                    if m {
                        *l = n;
                    }
                }
            }
        }
        (label, n)
    }

    /// Shortest 8-connected path of cells from `start` to `goal` (both snapped, see
    /// [`ConfigSpace::snap`]), as cell-centre positions; `None` if unreachable.
    pub fn shortest_path(&self, start: [f64; 2], goal: [f64; 2]) -> Option<Vec<[f64; 2]>> {
        let spec = self.spec;
        let s = self.snap(start)?;
        let g = self.snap(goal)?;
        let mut prev = vec![usize::MAX; spec.len()];
        let si = spec.index(s.0, s.1);
        let gi = spec.index(g.0, g.1);
        prev[si] = si;
        let mut queue = VecDeque::from([si]);
        while let Some(i) = queue.pop_front() {
            if i == gi {
                break;
            }
            let (x, y) = spec.cell_of_index(i);
            let (x, y) = (x as i64, y as i64);
            for dy in -1..=1i64 {
                for dx in -1..=1i64 {
                    let (nx, ny) = (x + dx, y + dy);
                    if (dx == 0 && dy == 0) || !self.is_free_i64(nx, ny) {
                        continue;
                    }
                    if dx != 0
                        && dy != 0
                        && !(self.is_free_i64(x + dx, y) && self.is_free_i64(x, y + dy))
                    {
                        continue;
                    }
                    let ni = spec.index(nx as usize, ny as usize);
                    if prev[ni] == usize::MAX {
                        prev[ni] = i;
                        queue.push_back(ni);
                    }
                }
            }
        }
        if prev[gi] == usize::MAX {
            return None;
        }
        let mut path = vec![];
        let mut i = gi;
        loop {
            let (x, y) = spec.cell_of_index(i);
            path.push(spec.cell_center(x, y));
            if i == si {
                break;
            }
            i = prev[i];
        }
        path.reverse();
        Some(path)
    }
}

/// True if a disc of radius `robot_radius` can travel from `start` to `goal` in `truth`: both are
/// snapped to a free configuration-space cell ([`ConfigSpace::snap`]) and joined by a flood fill
/// over the disc-dilated free space.
pub fn reachable(
    truth: &OccupancyGrid,
    start: [f64; 2],
    goal: [f64; 2],
    robot_radius: f64,
) -> bool {
    let cs = ConfigSpace::new(truth, robot_radius);
    let (Some(s), Some(g)) = (cs.snap(start), cs.snap(goal)) else {
        return false;
    };
    cs.flood_fill(s)[cs.spec.index(g.0, g.1)]
}
