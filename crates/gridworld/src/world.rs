//! The simulated world: true map, disc robot, sub-stepped motion, lidar, belief map.

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::error::{GridError, Result, config_err};
use crate::grid::{CellClass, FREE, GridSpec, OCCUPIED, OccupancyGrid, UNKNOWN};

/// Parameters of the simulated robot and episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorldConfig {
    /// Robot disc radius in metres (0.35 goal seeking, 0.2 exploration).
    pub robot_radius: f64,
    /// Lidar range in metres (4 goal seeking, 2 exploration).
    pub lidar_range: f64,
    /// Angle between beams in degrees (1.0 gives 360 beams).
    pub lidar_resolution_deg: f64,
    /// Number of equal sub-steps a motion command is executed in (50).
    pub substeps: usize,
    /// Goal zone radius in metres (0.5).
    pub goal_radius: f64,
    /// Episode length `t_max` in steps (400 goal seeking, 200 exploration).
    pub max_steps: usize,
    /// Without a goal the episode ends once the explored fraction exceeds this (0.95).
    pub explore_done_fraction: f64,
}

impl WorldConfig {
    /// The paper's goal-seeking settings (Table 4).
    pub fn goal_seeking() -> Self {
        WorldConfig {
            robot_radius: 0.35,
            lidar_range: 4.0,
            lidar_resolution_deg: 1.0,
            substeps: 50,
            goal_radius: 0.5,
            max_steps: 400,
            explore_done_fraction: 0.95,
        }
    }

    /// The paper's exploration settings (Table 3, "RGS").
    pub fn exploration() -> Self {
        WorldConfig {
            robot_radius: 0.2,
            lidar_range: 2.0,
            max_steps: 200,
            ..Self::goal_seeking()
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(config_err(
                    name,
                    format!("must be a positive finite number, got {v}"),
                ))
            }
        };
        pos("robot_radius", self.robot_radius)?;
        pos("lidar_range", self.lidar_range)?;
        pos("lidar_resolution_deg", self.lidar_resolution_deg)?;
        pos("goal_radius", self.goal_radius)?;
        if self.lidar_resolution_deg > 360.0 {
            return Err(config_err("lidar_resolution_deg", "must not exceed 360"));
        }
        if self.substeps == 0 {
            return Err(config_err("substeps", "must be at least 1"));
        }
        if !(0.0..=1.0).contains(&self.explore_done_fraction) {
            return Err(config_err("explore_done_fraction", "must lie in [0, 1]"));
        }
        Ok(())
    }
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self::goal_seeking()
    }
}

/// What the robot knows after `reset` or a step.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Robot position in metres.
    pub position: [f64; 2],
    /// The robot's belief map.
    pub belief: &'a OccupancyGrid,
    /// The goal, if the task has one.
    pub goal: Option<[f64; 2]>,
    /// Steps taken so far in the episode.
    pub step: usize,
}

/// Result of [`World::step`].
#[derive(Debug, Clone, Copy)]
pub struct StepOutcome<'a> {
    /// The observation after the step.
    pub observation: Observation<'a>,
    /// The motion was stopped by an obstacle or the world bounds.
    pub collided: bool,
    /// The episode is over (goal reached, exploration complete or `max_steps` reached).
    pub done: bool,
    /// The position is within `goal_radius` of the goal.
    pub reached_goal: bool,
    /// Share of truly free cells whose belief is not unknown.
    pub explored_fraction: f64,
    /// Straight-line distance moved in this step, metres.
    pub travelled: f64,
}

/// Precomputed lidar beams, merged into a prefix tree.
///
/// Beam `k` is the sequence of cells `(round(j cos a), round(j sin a))`, `j = 1..=floor(range *
/// resolution)`, relative to the robot's cell, with repeats removed. Beams with a common prefix of
/// cells share it, so the beams form a tree; it is stored in preorder with, per node, the index
/// just past its subtree. A scan walks the nodes in order and, at a cell that stops a beam (not
/// free, or outside the grid), skips the node's subtree: exactly the beams through that cell, each
/// of which would stop there. This visits every distinct beam prefix once.
#[derive(Debug, Clone)]
struct Lidar {
    /// Largest |dx| or |dy| of any beam cell.
    reach: i64,
    /// Preorder nodes: (linear offset in the padded state array, index past the subtree).
    nodes: Vec<(i32, u32)>,
}

impl Lidar {
    fn new(spec: &GridSpec, range_m: f64, res_deg: f64) -> Result<Self> {
        let samples = (range_m * spec.resolution + 1e-9).floor();
        if samples > 100_000.0 {
            return Err(config_err(
                "lidar_range",
                format!("{range_m} m is more than 100000 cells at this resolution"),
            ));
        }
        let samples = samples as i64;
        let n_beams = ((360.0 / res_deg).round() as usize).max(1);
        // Trie: node 0 is the robot's own cell.
        let mut offs: Vec<(i32, i32)> = vec![(0, 0)];
        let mut children: Vec<Vec<usize>> = vec![Vec::new()];
        let mut index: std::collections::HashMap<(usize, (i32, i32)), usize> =
            std::collections::HashMap::new();
        let mut reach = 0i64;
        for k in 0..n_beams {
            let a = (k as f64 * res_deg).to_radians();
            let (s, c) = (a.sin(), a.cos());
            let mut last = (0i32, 0i32);
            let mut node = 0usize;
            for j in 1..=samples {
                let o = ((j as f64 * c).round() as i32, (j as f64 * s).round() as i32);
                if o == last {
                    continue;
                }
                last = o;
                reach = reach.max(o.0.unsigned_abs().max(o.1.unsigned_abs()) as i64);
                node = *index.entry((node, o)).or_insert_with(|| {
                    offs.push(o);
                    children.push(Vec::new());
                    children[node].push(offs.len() - 1);
                    offs.len() - 1
                });
            }
        }
        // Stride of the padded state array (see `World::state`).
        let w = spec.width as i64 + 2 * reach;
        if (reach + 1).saturating_mul(w + 1) > i32::MAX as i64
            || (spec.height as i64 + 2 * reach).saturating_mul(w) > isize::MAX as i64 / 2
        {
            return Err(config_err(
                "lidar_range",
                "range x grid width too large for the precomputed beam offsets",
            ));
        }
        // Preorder without the root, with subtree ends.
        let mut dxy = Vec::with_capacity(offs.len());
        let mut end = Vec::with_capacity(offs.len());
        let mut stack: Vec<(usize, usize, usize)> = Vec::new(); // (node, next child, out index)
        for &c in &children[0] {
            stack.push((c, 0, dxy.len()));
            dxy.push(offs[c]);
            end.push(0u32);
            while let Some(top) = stack.last_mut() {
                let (n, next, out) = *top;
                if next < children[n].len() {
                    top.1 += 1;
                    let ch = children[n][next];
                    stack.push((ch, 0, dxy.len()));
                    dxy.push(offs[ch]);
                    end.push(0);
                } else {
                    end[out] = dxy.len() as u32;
                    stack.pop();
                }
            }
        }
        let nodes = dxy
            .iter()
            .zip(&end)
            .map(|(&(dx, dy), &e)| ((dy as i64 * w + dx as i64) as i32, e))
            .collect();
        Ok(Lidar { reach, nodes })
    }
}

const CODE_FREE: u8 = 0;
const CODE_UNKNOWN: u8 = 1;
const CODE_OCCUPIED: u8 = 2;
const CODE_MASK: u8 = 3;
/// Flag in `World::state`: the cell has been seen by the lidar.
const KNOWN: u8 = 4;
const FREE_KNOWN: u8 = CODE_FREE | KNOWN;
/// Outside the grid: stops every beam and is never written.
const SENTINEL: u8 = CODE_OCCUPIED | KNOWN;

/// The simulated world and gym-like environment.
///
/// Motion: [`World::step`] moves the disc by `(dx, dy)` in `substeps` equal sub-steps. A pose
/// collides if the disc leaves the grid rectangle, if the cell under its centre is not free, or if
/// the centre of any non-free cell (occupied or unknown) lies within `robot_radius` of it
/// (distance <= radius). On a collision the robot stays at the last free sub-step pose and the
/// step is flagged.
///
/// Sensing: after the reset and after every successful sub-step the lidar scans from the centre of
/// the robot's cell: beam `k` at `k * lidar_resolution_deg` degrees samples the cells
/// `cell + (round(j cos a), round(j sin a))` for `j = 0, 1, ..., floor(lidar_range * resolution)`;
/// every sampled cell up to and including the first non-free one takes its true value in the
/// belief map. The scan depends only on the robot's cell and the true map, and it only ever writes
/// true values, so a scan from a cell that was already scanned from changes nothing and is skipped:
/// the result is identical to scanning after every sub-step.
#[derive(Debug, Clone)]
pub struct World {
    truth: OccupancyGrid,
    codes: Vec<u8>,
    /// Per cell: truth code | KNOWN once the lidar has seen it, on the grid padded by
    /// `lidar.reach` cells of `SENTINEL` on every side, so beam walks need no bounds checks.
    state: Vec<u8>,
    /// Width of the padded state array.
    state_stride: usize,
    config: WorldConfig,
    lidar: Lidar,
    start: [f64; 2],
    goal: Option<[f64; 2]>,
    seed: u64,
    belief: OccupancyGrid,
    scanned: Vec<bool>,
    free_total: usize,
    explored: usize,
    position: [f64; 2],
    trajectory: Vec<[f64; 2]>,
    steps: usize,
    total_travelled: f64,
    collisions: usize,
}

impl World {
    /// Builds a world over the true map `truth`.
    ///
    /// If `start` collides (see the type docs) it is replaced by a random collision-free position
    /// with x in [0.1, 0.8] of the world width and y in [0.1, 0.8] of its height, drawn from
    /// `Xoshiro256PlusPlus::seed_from_u64(seed)`. Cell values of `truth` are normalised to
    /// [`FREE`] / [`UNKNOWN`] / [`OCCUPIED`]. Call [`World::reset`] to get the first observation
    /// (the world is built already reset).
    pub fn new(
        mut truth: OccupancyGrid,
        config: WorldConfig,
        start: [f64; 2],
        goal: Option<[f64; 2]>,
        seed: u64,
    ) -> Result<Self> {
        config.validate()?;
        let spec = truth.spec;
        if !(spec.resolution.is_finite() && spec.resolution > 0.0) || spec.is_empty() {
            return Err(config_err(
                "truth.spec",
                "grid must be non-empty with a positive resolution",
            ));
        }
        if truth.cells.len() != spec.len() {
            return Err(config_err(
                "truth.cells",
                format!("expected {} cells, got {}", spec.len(), truth.cells.len()),
            ));
        }
        if let Some(g) = goal
            && !(g[0].is_finite() && g[1].is_finite())
        {
            return Err(config_err("goal", "must be finite"));
        }
        let mut codes = Vec::with_capacity(spec.len());
        for v in &mut truth.cells {
            let c = CellClass::of(*v);
            *v = c.value();
            codes.push(match c {
                CellClass::Free => CODE_FREE,
                CellClass::Unknown => CODE_UNKNOWN,
                CellClass::Occupied => CODE_OCCUPIED,
            });
        }
        let free_total = codes.iter().filter(|&&c| c == CODE_FREE).count();
        let lidar = Lidar::new(&spec, config.lidar_range, config.lidar_resolution_deg)?;
        let mut world = World {
            belief: truth.unknown_like(),
            scanned: vec![false; spec.len()],
            truth,
            state: Vec::new(),
            state_stride: 0,
            codes,
            config,
            lidar,
            start,
            goal,
            seed,
            free_total,
            explored: 0,
            position: start,
            trajectory: Vec::new(),
            steps: 0,
            total_travelled: 0.0,
            collisions: 0,
        };
        if world.collides(start) {
            world.start = world.random_start()?;
        }
        world.reset();
        Ok(world)
    }

    /// Fills the padded state array from the true map.
    fn init_state(&mut self) {
        let spec = self.truth.spec;
        let r = self.lidar.reach as usize;
        let stride = spec.width + 2 * r;
        self.state_stride = stride;
        self.state.clear();
        self.state.resize(stride * (spec.height + 2 * r), SENTINEL);
        for iy in 0..spec.height {
            let dst = (iy + r) * stride + r;
            let src = iy * spec.width;
            self.state[dst..dst + spec.width].copy_from_slice(&self.codes[src..src + spec.width]);
        }
    }

    fn random_start(&self) -> Result<[f64; 2]> {
        const ATTEMPTS: usize = 100_000;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let spec = self.truth.spec;
        let size = spec.size_m();
        for _ in 0..ATTEMPTS {
            let p = [
                spec.origin[0] + size[0] * rng.random_range(0.1..0.8),
                spec.origin[1] + size[1] * rng.random_range(0.1..0.8),
            ];
            if !self.collides(p) {
                return Ok(p);
            }
        }
        Err(GridError::NoFreeStart {
            attempts: ATTEMPTS,
            robot_radius: self.config.robot_radius,
        })
    }

    /// Starts the episode again: unknown belief map, robot at the start, one lidar scan.
    pub fn reset(&mut self) -> Observation<'_> {
        self.belief.cells.fill(UNKNOWN);
        self.init_state();
        self.scanned.fill(false);
        self.explored = 0;
        self.position = self.start;
        self.trajectory.clear();
        self.trajectory.push(self.start);
        self.steps = 0;
        self.total_travelled = 0.0;
        self.collisions = 0;
        self.scan_at(self.start);
        self.observation()
    }

    /// The current observation.
    pub fn observation(&self) -> Observation<'_> {
        Observation {
            position: self.position,
            belief: &self.belief,
            goal: self.goal,
            step: self.steps,
        }
    }

    /// True if the robot disc at `p` collides with the true map (see the type docs).
    #[inline]
    pub fn collides(&self, p: [f64; 2]) -> bool {
        disc_collides_codes(&self.truth.spec, &self.codes, p, self.config.robot_radius)
    }

    /// Executes the motion command `(dx, dy)` in metres. Non-finite components count as 0.
    pub fn step(&mut self, action: [f64; 2]) -> StepOutcome<'_> {
        let d = [
            if action[0].is_finite() {
                action[0]
            } else {
                0.0
            },
            if action[1].is_finite() {
                action[1]
            } else {
                0.0
            },
        ];
        let p0 = self.position;
        let n = self.config.substeps;
        let mut collided = false;
        let mut last_cell = self.truth.spec.cell_of(p0);
        for k in 1..=n {
            let f = k as f64 / n as f64;
            let p = [p0[0] + f * d[0], p0[1] + f * d[1]];
            if self.collides(p) {
                collided = true;
                break;
            }
            self.position = p;
            let c = self.truth.spec.cell_of(p);
            if c != last_cell {
                last_cell = c;
                self.scan_cell(c.0, c.1);
            }
        }
        let travelled =
            ((self.position[0] - p0[0]).powi(2) + (self.position[1] - p0[1]).powi(2)).sqrt();
        self.total_travelled += travelled;
        self.steps += 1;
        if collided {
            self.collisions += 1;
        }
        self.trajectory.push(self.position);
        let reached_goal = self.reached_goal();
        let explored_fraction = self.explored_fraction();
        let done = reached_goal
            || self.steps >= self.config.max_steps
            || (self.goal.is_none() && explored_fraction > self.config.explore_done_fraction);
        StepOutcome {
            observation: self.observation(),
            collided,
            done,
            reached_goal,
            explored_fraction,
            travelled,
        }
    }

    /// True if the position is within `goal_radius` of the goal.
    pub fn reached_goal(&self) -> bool {
        self.goal.is_some_and(|g| {
            (self.position[0] - g[0]).hypot(self.position[1] - g[1]) <= self.config.goal_radius
        })
    }

    fn scan_at(&mut self, p: [f64; 2]) {
        let (cx, cy) = self.truth.spec.cell_of(p);
        self.scan_cell(cx, cy);
    }

    /// Lidar scan from the centre of cell `(cx, cy)`.
    fn scan_cell(&mut self, cx: i64, cy: i64) {
        let spec = self.truth.spec;
        let Some((ux, uy)) = spec.checked_cell(cx, cy) else {
            return;
        };
        let base = spec.index(ux, uy);
        if self.scanned[base] {
            return;
        }
        self.scanned[base] = true;
        let r = self.lidar.reach as usize;
        let stride = self.state_stride;
        let width = spec.width;
        let state = &mut self.state;
        let belief = &mut self.belief.cells;
        let mut explored = self.explored;
        // Padded index -> grid index (only for newly seen cells).
        let to_grid = |pi: usize| (pi / stride - r) * width + (pi % stride - r);
        let pbase = (uy + r) * stride + ux + r;
        // The robot's own cell (sample j = 0 of every beam).
        let own = state[pbase];
        reveal(state, belief, &mut explored, pbase, to_grid(pbase));
        if own & CODE_MASK != CODE_FREE {
            self.explored = explored;
            return;
        }
        let b = pbase as isize;
        let nodes = &self.lidar.nodes;
        let n = nodes.len();
        let mut k = 0usize;
        while k < n {
            let (off, end) = nodes[k];
            // Every beam cell lies within `reach` of the robot, inside the padded array.
            let i = (b + off as isize) as usize;
            let st = state[i];
            if st == FREE_KNOWN {
                k += 1;
                continue;
            }
            if st & KNOWN == 0 {
                reveal(state, belief, &mut explored, i, to_grid(i));
            }
            if st & CODE_MASK != CODE_FREE {
                // A blocking cell (or the outside) ends every beam through it.
                k = end as usize;
            } else {
                k += 1;
            }
        }
        self.explored = explored;
    }

    /// Robot position in metres.
    pub fn position(&self) -> [f64; 2] {
        self.position
    }

    /// The start position actually used (after a colliding start was replaced).
    pub fn start(&self) -> [f64; 2] {
        self.start
    }

    /// The goal, if any.
    pub fn goal(&self) -> Option<[f64; 2]> {
        self.goal
    }

    /// The robot's belief map.
    pub fn belief(&self) -> &OccupancyGrid {
        &self.belief
    }

    /// The true map.
    pub fn truth(&self) -> &OccupancyGrid {
        &self.truth
    }

    /// Grid geometry (shared by truth and belief).
    pub fn spec(&self) -> &GridSpec {
        &self.truth.spec
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// The seed given to [`World::new`].
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Share of truly free cells whose belief is not unknown (1 if the map has no free cell).
    pub fn explored_fraction(&self) -> f64 {
        if self.free_total == 0 {
            1.0
        } else {
            self.explored as f64 / self.free_total as f64
        }
    }

    /// Positions after reset and after every step.
    pub fn trajectory(&self) -> &[[f64; 2]] {
        &self.trajectory
    }

    /// Steps taken in this episode.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Sum of the straight-line lengths between consecutive positions, metres.
    pub fn total_travelled(&self) -> f64 {
        self.total_travelled
    }

    /// Number of steps that ended in a collision.
    pub fn collisions(&self) -> usize {
        self.collisions
    }
}

/// Marks cell `i` as seen: the belief takes the true value (unknown truth stays unknown).
#[inline]
fn reveal(state: &mut [u8], belief: &mut [f32], explored: &mut usize, i: usize, g: usize) {
    let st = state[i];
    if st & KNOWN != 0 {
        return;
    }
    state[i] = st | KNOWN;
    match st & CODE_MASK {
        CODE_FREE => {
            belief[g] = FREE;
            *explored += 1;
        }
        CODE_OCCUPIED => belief[g] = OCCUPIED,
        _ => {}
    }
}

fn disc_collides_codes(spec: &GridSpec, codes: &[u8], p: [f64; 2], r: f64) -> bool {
    disc_collides_with(spec, p, r, |i| codes[i] != CODE_FREE)
}

/// Shared disc test; `blocked(index)` tells whether an in-grid cell is an obstacle.
#[inline]
pub(crate) fn disc_collides_with(
    spec: &GridSpec,
    p: [f64; 2],
    r: f64,
    blocked: impl Fn(usize) -> bool,
) -> bool {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return true;
    }
    let max = spec.max_corner();
    if p[0] - r < spec.origin[0]
        || p[1] - r < spec.origin[1]
        || p[0] + r > max[0]
        || p[1] + r > max[1]
    {
        return true;
    }
    let Some((ux, uy)) = spec.world_to_cell(p) else {
        return true;
    };
    if blocked(spec.index(ux, uy)) {
        return true;
    }
    let res = spec.resolution;
    let gx = (p[0] - spec.origin[0]) * res;
    let gy = (p[1] - spec.origin[1]) * res;
    let rc = r * res;
    let r2 = rc * rc;
    let x0 = ((gx - rc - 0.5).ceil() as i64).max(0);
    let x1 = ((gx + rc - 0.5).floor() as i64).min(spec.width as i64 - 1);
    let y0 = ((gy - rc - 0.5).ceil() as i64).max(0);
    let y1 = ((gy + rc - 0.5).floor() as i64).min(spec.height as i64 - 1);
    for iy in y0..=y1 {
        let dy = iy as f64 + 0.5 - gy;
        let rem = r2 - dy * dy;
        if rem < 0.0 {
            continue;
        }
        let half = rem.sqrt();
        let xa = ((gx - half - 0.5).ceil() as i64).max(x0);
        let xb = ((gx + half - 0.5).floor() as i64).min(x1);
        let row = iy as usize * spec.width;
        for ix in xa..=xb {
            if blocked(row + ix as usize) {
                return true;
            }
        }
    }
    false
}
