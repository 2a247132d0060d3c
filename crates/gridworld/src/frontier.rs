//! Frontiers of a belief map and the shortest way to the nearest one (Yamauchi's frontier-based
//! exploration, 1997), a pure grid algorithm: it knows nothing of appraisals or inference.
//!
//! A *frontier cell* is a known-free cell with an unknown 4-neighbour. The robot may stand on a
//! known-free cell whose centre keeps `clearance` from every known *occupied* cell (unknown cells
//! do not count: the robot may go up to the edge of the unknown, which is what it has to do to
//! see into it). [`nearest_frontier_path`] runs a Dijkstra search (8-connected, diagonal moves
//! need both side cells passable) from the robot's cell over those cells, with cells near walls
//! made dearer so that the way keeps to the middle of doors and corridors, and stops at the first
//! frontier cell of a frontier cluster of at least `min_cluster_cells` cells.

use std::collections::VecDeque;

use crate::grid::{CellClass, GridSpec, OccupancyGrid};
use crate::search::CellQueue;

/// The way from a position to the nearest frontier.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontierPath {
    /// The cell centres of the way (metres), from the robot's cell to the frontier cell.
    pub waypoints: Vec<[f64; 2]>,
    /// Where to head now: the farthest waypoint within the search's lookahead (arc length) in
    /// straight sight of the first one over passable cells.
    pub aim: [f64; 2],
    /// The cost of the way (metres, weighted by the centring penalty).
    pub cost: f64,
    /// The number of cells of the frontier cluster the way ends at.
    pub cluster_cells: usize,
}

/// The distance (metres) from each cell centre to the nearest known occupied cell (or the grid's
/// outside), by an 8-neighbour chamfer transform (steps of 1 and √2 cells), capped at `cap`.
pub fn wall_distance(belief: &OccupancyGrid, cap: f64) -> Vec<f64> {
    let spec = belief.spec;
    let (w, h) = (spec.width, spec.height);
    let cell = spec.cell_size();
    let mut d: Vec<f64> = belief
        .cells
        .iter()
        .map(|&v| {
            if CellClass::of(v) == CellClass::Occupied {
                0.0
            } else {
                cap
            }
        })
        .collect();
    let s2 = std::f64::consts::SQRT_2 * cell;
    // The outside counts as occupied: border cells are half a cell from it.
    for iy in 0..h {
        for ix in 0..w {
            if ix == 0 || iy == 0 || ix + 1 == w || iy + 1 == h {
                let i = iy * w + ix;
                d[i] = d[i].min(0.5 * cell);
            }
        }
    }
    for iy in 0..h {
        for ix in 0..w {
            let i = iy * w + ix;
            let mut v = d[i];
            if ix > 0 {
                v = v.min(d[i - 1] + cell);
            }
            if iy > 0 {
                v = v.min(d[i - w] + cell);
                if ix > 0 {
                    v = v.min(d[i - w - 1] + s2);
                }
                if ix + 1 < w {
                    v = v.min(d[i - w + 1] + s2);
                }
            }
            d[i] = v;
        }
    }
    for iy in (0..h).rev() {
        for ix in (0..w).rev() {
            let i = iy * w + ix;
            let mut v = d[i];
            if ix + 1 < w {
                v = v.min(d[i + 1] + cell);
            }
            if iy + 1 < h {
                v = v.min(d[i + w] + cell);
                if ix + 1 < w {
                    v = v.min(d[i + w + 1] + s2);
                }
                if ix > 0 {
                    v = v.min(d[i + w - 1] + s2);
                }
            }
            d[i] = v;
        }
    }
    d
}

/// Frontier cells (known free with an unknown 4-neighbour) labelled by 8-connected cluster:
/// `labels[i]` is the cluster index + 1 (0: not a frontier cell); returns the labels and the
/// size of each cluster.
pub fn frontier_clusters(belief: &OccupancyGrid) -> (Vec<u32>, Vec<usize>) {
    clusters_except(belief, None)
}

/// [`frontier_clusters`] with the cells where `excluded` is true taken as no frontier cells.
fn clusters_except(belief: &OccupancyGrid, excluded: Option<&[bool]>) -> (Vec<u32>, Vec<usize>) {
    let spec = belief.spec;
    let (w, h) = (spec.width as i64, spec.height as i64);
    let class = |x: i64, y: i64| belief.get_i64(x, y);
    let is_frontier = |x: i64, y: i64| {
        CellClass::of(class(x, y)) == CellClass::Free
            && [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|&(dx, dy)| CellClass::of(class(x + dx, y + dy)) == CellClass::Unknown)
    };
    let mut frontier = vec![false; spec.len()];
    for iy in 0..h {
        for ix in 0..w {
            let i = (iy * w + ix) as usize;
            frontier[i] = is_frontier(ix, iy) && !excluded.is_some_and(|e| e[i]);
        }
    }
    let mut labels = vec![0u32; spec.len()];
    let mut sizes = Vec::new();
    let mut queue = VecDeque::new();
    for start in 0..spec.len() {
        if !frontier[start] || labels[start] != 0 {
            continue;
        }
        let label = sizes.len() as u32 + 1;
        let mut size = 0;
        labels[start] = label;
        queue.push_back(start);
        while let Some(i) = queue.pop_front() {
            size += 1;
            let (x, y) = ((i as i64) % w, (i as i64) / w);
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (nx, ny) = (x + dx, y + dy);
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        continue;
                    }
                    let j = (ny * w + nx) as usize;
                    if frontier[j] && labels[j] == 0 {
                        labels[j] = label;
                        queue.push_back(j);
                    }
                }
            }
        }
        sizes.push(size);
    }
    (labels, sizes)
}

/// How [`nearest_frontier_path`] searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontierSearch {
    /// The robot may stand on known-free cells at least this far (metres) from known walls.
    pub clearance: f64,
    /// Cells nearer than this (metres) to a wall cost more, up to `1 + centring` times their
    /// length at the clearance, so the way keeps to the middle of doors and corridors.
    pub prefer: f64,
    /// How much more a cell at the clearance costs (see `prefer`).
    pub centring: f64,
    /// The smallest frontier cluster (cells) worth going to.
    pub min_cluster_cells: usize,
    /// How far along the way (metres) [`FrontierPath::aim`] is put at most.
    pub lookahead: f64,
}

/// What every [`FrontierSearch`] over one belief map needs, computed once: the
/// [`wall_distance`] of each cell (capped) and the [`frontier_clusters`]. Searches with
/// different clearances (such as a search and its fallback at the robot's radius alone) share
/// it: [`FrontierMap::nearest_path`] gives what [`nearest_frontier_path`] gives, without
/// repeating the two passes over the whole grid.
#[derive(Clone, Debug)]
pub struct FrontierMap<'b> {
    belief: &'b OccupancyGrid,
    /// `wall_distance(belief, cap)`.
    wall: Vec<f64>,
    cap: f64,
    labels: Vec<u32>,
    sizes: Vec<usize>,
}

impl<'b> FrontierMap<'b> {
    /// The wall distances and frontier clusters of `belief`, enough for every search with
    /// `prefer` and `clearance` up to `reach` metres.
    pub fn new(belief: &'b OccupancyGrid, reach: f64) -> Self {
        Self::build(belief, reach, None)
    }

    /// [`FrontierMap::new`] without the frontier cells whose centre lies within `radius` of one
    /// of `visited`: frontier cells the robot has stood next to and whose unknown neighbour its
    /// lidar still did not reveal, so it cannot (in a map recorded from a robot's belief, the
    /// simulator never reveals the cells that robot did not see; on a real robot, glass or a
    /// black surface). Clusters are formed from the remaining frontier cells.
    pub fn without_frontiers_near(
        belief: &'b OccupancyGrid,
        reach: f64,
        visited: &[[f64; 2]],
        radius: f64,
    ) -> Self {
        if visited.is_empty() || radius <= 0.0 {
            return Self::new(belief, reach);
        }
        let spec = belief.spec;
        let mut near = vec![false; spec.len()];
        let r_cells = (radius * spec.resolution).ceil() as i64 + 1;
        for p in visited {
            let (cx, cy) = spec.cell_of(*p);
            for y in cy - r_cells..=cy + r_cells {
                for x in cx - r_cells..=cx + r_cells {
                    if let Some((ux, uy)) = spec.checked_cell(x, y) {
                        let c = spec.cell_center(ux, uy);
                        if (c[0] - p[0]).hypot(c[1] - p[1]) <= radius {
                            near[spec.index(ux, uy)] = true;
                        }
                    }
                }
            }
        }
        Self::build(belief, reach, Some(&near))
    }

    fn build(belief: &'b OccupancyGrid, reach: f64, excluded: Option<&[bool]>) -> Self {
        let cap = reach + belief.spec.cell_size();
        let (labels, sizes) = clusters_except(belief, excluded);
        Self {
            belief,
            wall: wall_distance(belief, cap),
            cap,
            labels,
            sizes,
        }
    }

    /// The reach a search needs of its map: the larger of `prefer` and `clearance`.
    pub fn reach_of(search: &FrontierSearch) -> f64 {
        search.prefer.max(search.clearance)
    }

    /// [`nearest_frontier_path`] over this map. A search that needs more than the map's reach
    /// ([`FrontierMap::reach_of`]) gets a map of its own.
    pub fn nearest_path(&self, from: [f64; 2], search: &FrontierSearch) -> Option<FrontierPath> {
        let need = Self::reach_of(search) + self.belief.spec.cell_size();
        if need > self.cap {
            let wall = wall_distance(self.belief, need);
            return shortest_way(self.belief, &wall, &self.labels, &self.sizes, from, search);
        }
        self.search(from, search)
    }

    fn search(&self, from: [f64; 2], search: &FrontierSearch) -> Option<FrontierPath> {
        shortest_way(
            self.belief,
            &self.wall,
            &self.labels,
            &self.sizes,
            from,
            search,
        )
    }
}

/// The cheapest way (see [`FrontierSearch`]) from `from` to the nearest frontier cell of a
/// cluster of at least `min_cluster_cells` cells over known-free cells at least `clearance` from
/// known walls; `None` when no such frontier is reachable. When the robot's own cell is too near
/// a wall, the search starts from the nearest passable cell within `clearance` of it. Several
/// searches over one map share a [`FrontierMap`].
pub fn nearest_frontier_path(
    belief: &OccupancyGrid,
    from: [f64; 2],
    search: &FrontierSearch,
) -> Option<FrontierPath> {
    FrontierMap::new(belief, FrontierMap::reach_of(search)).search(from, search)
}

/// The search of [`nearest_frontier_path`] over the wall distances `wall` (capped at no less
/// than the search's reach plus a cell: below the cap they do not depend on it) and the frontier
/// clusters of `belief`.
fn shortest_way(
    belief: &OccupancyGrid,
    wall: &[f64],
    labels: &[u32],
    sizes: &[usize],
    from: [f64; 2],
    search: &FrontierSearch,
) -> Option<FrontierPath> {
    let spec = belief.spec;
    let passable: Vec<bool> = belief
        .cells
        .iter()
        .zip(wall)
        .map(|(&v, &d)| CellClass::of(v) == CellClass::Free && d >= search.clearance)
        .collect();
    let start = start_cell(&spec, &passable, from, search.clearance)?;
    let (w, h) = (spec.width as i64, spec.height as i64);
    let mut dist = vec![f64::INFINITY; spec.len()];
    let mut prev = vec![usize::MAX; spec.len()];
    let mut heap = CellQueue::new();
    dist[start] = 0.0;
    prev[start] = start;
    heap.push(0.0, start);
    let cell_m = spec.cell_size();
    let prefer = search.prefer.max(1e-9);
    let mut goal = None;
    while let Some((cost, cell)) = heap.pop() {
        if cost > dist[cell] {
            continue;
        }
        let l = labels[cell];
        if l != 0 && sizes[l as usize - 1] >= search.min_cluster_cells.max(1) {
            goal = Some(cell);
            break;
        }
        let (x, y) = ((cell as i64) % w, (cell as i64) / w);
        for dy in -1..=1i64 {
            for dx in -1..=1i64 {
                if dx == 0 && dy == 0 {
                    continue;
                }
                let (nx, ny) = (x + dx, y + dy);
                let ok = |ax: i64, ay: i64| {
                    ax >= 0 && ay >= 0 && ax < w && ay < h && passable[(ay * w + ax) as usize]
                };
                if !ok(nx, ny) || (dx != 0 && dy != 0 && !(ok(x + dx, y) && ok(x, y + dy))) {
                    continue;
                }
                let j = (ny * w + nx) as usize;
                let len = if dx != 0 && dy != 0 {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                } * cell_m;
                let penalty = search.centring * ((prefer - wall[j]) / prefer).max(0.0);
                let c = cost + len * (1.0 + penalty);
                if c < dist[j] {
                    dist[j] = c;
                    prev[j] = cell;
                    heap.push(c, j);
                }
            }
        }
    }
    let goal = goal?;
    let mut cells = vec![goal];
    let mut i = goal;
    while i != start {
        i = prev[i];
        cells.push(i);
    }
    cells.reverse();
    let centre = |i: usize| {
        let (x, y) = spec.cell_of_index(i);
        spec.cell_center(x, y)
    };
    // The aim: the farthest cell of the way within `lookahead` of arc length whose straight
    // segment from the start cell stays on passable cells.
    let mut aim = 0;
    let mut arc = 0.0;
    for k in 1..cells.len() {
        let (a, b) = (centre(cells[k - 1]), centre(cells[k]));
        arc += (b[0] - a[0]).hypot(b[1] - a[1]);
        if arc > search.lookahead {
            break;
        }
        if segment_passable(&spec, &passable, cells[0], cells[k]) {
            aim = k;
        }
    }
    let waypoints: Vec<[f64; 2]> = cells.iter().map(|&c| centre(c)).collect();
    Some(FrontierPath {
        aim: waypoints[aim],
        waypoints,
        cost: dist[goal],
        cluster_cells: sizes[labels[goal] as usize - 1],
    })
}
fn start_cell(spec: &GridSpec, passable: &[bool], from: [f64; 2], clearance: f64) -> Option<usize> {
    let (cx, cy) = spec.cell_of(from);
    if let Some((x, y)) = spec.checked_cell(cx, cy)
        && passable[spec.index(x, y)]
    {
        return Some(spec.index(x, y));
    }
    let r = (clearance * spec.resolution).ceil() as i64 + 1;
    let mut best: Option<(usize, f64)> = None;
    for dy in -r..=r {
        for dx in -r..=r {
            if let Some((x, y)) = spec.checked_cell(cx + dx, cy + dy) {
                let i = spec.index(x, y);
                if !passable[i] {
                    continue;
                }
                let c = spec.cell_center(x, y);
                let d = (c[0] - from[0]).hypot(c[1] - from[1]);
                if best.is_none_or(|(_, bd)| d < bd) {
                    best = Some((i, d));
                }
            }
        }
    }
    best.map(|(i, _)| i)
}

/// Whether every cell the straight segment between the centres of cells `a` and `b` passes
/// (sampled at a quarter cell) is passable.
fn segment_passable(spec: &GridSpec, passable: &[bool], a: usize, b: usize) -> bool {
    let (ax, ay) = spec.cell_of_index(a);
    let (bx, by) = spec.cell_of_index(b);
    let (ax, ay, bx, by) = (ax as f64, ay as f64, bx as f64, by as f64);
    let n = (((bx - ax).abs().max((by - ay).abs())) * 4.0)
        .ceil()
        .max(1.0) as usize;
    (0..=n).all(|k| {
        let f = k as f64 / n as f64;
        let x = (ax + (bx - ax) * f + 0.5).floor() as usize;
        let y = (ay + (by - ay) * f + 0.5).floor() as usize;
        x < spec.width && y < spec.height && passable[spec.index(x, y)]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{FREE, OCCUPIED, UNKNOWN};

    /// A 4 m x 2 m map at 25 cells/m: a known room x < 2 m, a wall at x in [2, 2.12) m with a
    /// door of `door` metres centred at y = 1 m, and unknown space beyond the door.
    fn room_with_door(door: f64) -> OccupancyGrid {
        let spec = GridSpec {
            width: 100,
            height: 50,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let mut g = OccupancyGrid::filled(spec, UNKNOWN);
        for iy in 0..50 {
            for ix in 0..100 {
                let [x, y] = spec.cell_center(ix, iy);
                let v = if x < 2.0 {
                    FREE
                } else if x < 2.12 {
                    if (y - 1.0).abs() < door / 2.0 {
                        FREE
                    } else {
                        OCCUPIED
                    }
                } else {
                    UNKNOWN
                };
                g.set(ix, iy, v);
            }
        }
        g
    }

    fn search(clearance: f64) -> FrontierSearch {
        FrontierSearch {
            clearance,
            prefer: 0.5,
            centring: 4.0,
            min_cluster_cells: 3,
            lookahead: 1.0,
        }
    }

    #[test]
    fn the_way_leads_through_the_middle_of_the_door_to_the_unknown() {
        let g = room_with_door(0.8);
        let p = nearest_frontier_path(&g, [0.5, 0.3], &search(0.2)).expect("a frontier");
        let end = *p.waypoints.last().unwrap();
        // The frontier is the door's last free column, next to the unknown.
        assert!((2.0..2.12).contains(&end[0]), "{end:?}");
        assert!((end[1] - 1.0).abs() < 0.2 + 1e-9, "{end:?}");
        // Inside the door the way keeps to its middle (the centring penalty).
        for w in p.waypoints.iter().filter(|w| w[0] >= 2.0) {
            assert!((w[1] - 1.0).abs() <= 0.1, "{w:?} is off the door's centre");
        }
        // The aim is within the lookahead and in sight of the start.
        let a = p.aim;
        assert!((a[0] - 0.5).hypot(a[1] - 0.3) <= 1.0 + 0.05, "{a:?}");
        assert_ne!(a, p.waypoints[0]);
    }

    #[test]
    fn a_door_narrower_than_twice_the_clearance_leaves_no_way() {
        let g = room_with_door(0.3);
        assert!(nearest_frontier_path(&g, [0.5, 1.0], &search(0.2)).is_none());
        assert!(nearest_frontier_path(&g, [0.5, 1.0], &search(0.1)).is_some());
    }

    #[test]
    fn small_frontier_clusters_are_ignored() {
        let g = room_with_door(0.2);
        // The 0.2 m door gives a 5-cell frontier: worth it at 3 cells, not at 6.
        let mut s = search(0.04);
        assert!(nearest_frontier_path(&g, [0.5, 1.0], &s).is_some());
        s.min_cluster_cells = 6;
        assert!(nearest_frontier_path(&g, [0.5, 1.0], &s).is_none());
    }

    /// One shared map gives every search what a search of its own gives: the wall distances
    /// below a cap do not depend on the cap. Also for a search reaching past the map's cap.
    #[test]
    fn a_shared_frontier_map_gives_the_ways_of_separate_searches() {
        for door in [0.2, 0.3, 0.5, 0.8] {
            let g = room_with_door(door);
            let map = FrontierMap::new(&g, 0.5);
            for clearance in [0.04, 0.1, 0.15, 0.2, 0.25, 0.45, 0.7] {
                for from in [[0.5, 1.0], [0.1, 0.1], [1.9, 1.6]] {
                    let mut s = search(clearance);
                    for lookahead in [0.5, 1.0, 3.0] {
                        s.lookahead = lookahead;
                        assert_eq!(
                            map.nearest_path(from, &s),
                            nearest_frontier_path(&g, from, &s),
                            "door {door}, clearance {clearance}, from {from:?}"
                        );
                    }
                }
            }
        }
        // Capped wall distances agree below the smaller cap.
        let g = room_with_door(0.8);
        let (a, b) = (wall_distance(&g, 0.3), wall_distance(&g, 2.0));
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(*x, y.min(0.3));
        }
    }

    /// Frontier cells within the radius of a visited position are no frontier cells: the way
    /// leads past an unknown pocket the robot stood next to, to the next frontier.
    #[test]
    fn frontiers_next_to_visited_positions_are_given_up() {
        let mut g = room_with_door(0.8);
        // An unknown pocket in the room's corner (0.2 m x 0.2 m).
        for iy in 0..5 {
            for ix in 0..5 {
                g.set(ix, iy, UNKNOWN);
            }
        }
        let s = search(0.1);
        let from = [0.6, 0.6];
        let near = nearest_frontier_path(&g, from, &s).expect("a frontier");
        let end = *near.waypoints.last().unwrap();
        assert!(
            end[0] < 0.3 && end[1] < 0.3,
            "the pocket is nearest: {end:?}"
        );
        let map = FrontierMap::without_frontiers_near(&g, 0.5, &[[0.35, 0.35]], 0.4);
        let far = map.nearest_path(from, &s).expect("the door's frontier");
        let end = *far.waypoints.last().unwrap();
        assert!((2.0..2.12).contains(&end[0]), "{end:?}");
        // A radius that reaches none of the pocket's frontier cells changes nothing, nor does
        // an empty list of positions.
        for map in [
            FrontierMap::without_frontiers_near(&g, 0.5, &[[0.35, 0.35]], 0.05),
            FrontierMap::without_frontiers_near(&g, 0.5, &[], 0.4),
        ] {
            assert_eq!(map.nearest_path(from, &s).as_ref(), Some(&near));
        }
    }

    #[test]
    fn wall_distance_is_the_distance_to_the_nearest_occupied_cell() {
        let g = room_with_door(0.8);
        let d = wall_distance(&g, 10.0);
        let spec = g.spec;
        // (1.02, 1.02): the nearest occupied cell centre is the wall's first column at x = 2.02.
        let (ix, iy) = spec.world_to_cell([1.02, 1.02]).unwrap();
        let v = d[spec.index(ix, iy)];
        assert!((v - 1.0).abs() < 0.05, "{v}");
        // The map's outside counts as a wall: half a cell from the border cells.
        assert!((d[spec.index(10, 0)] - 0.02).abs() < 1e-12);
    }
}
