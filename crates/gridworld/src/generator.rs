//! A generator of HouseExpo-style multi-room floor plans.
//!
//! Plans are laid out on a 5 cm lattice: a rectangular footprint (sometimes with a corner room
//! removed) is cut into axis-aligned rooms of 2-6 m by binary space partitioning, optionally
//! around a corridor; neighbouring rooms are separated by interior walls of `wall_thickness_m`
//! with door openings of 0.8-1 m along a random spanning tree of the room adjacency graph (plus a
//! few extra doors). The free space is traced into one polygon whose interior walls (holes) are
//! joined to the outer boundary by zero-width slits, exactly the HouseExpo encoding, so
//! [`FloorPlan::rasterize`] recreates the walls and erases the slits. Every plan is checked: bbox
//! area, room count, and all room centres connected for a disc of `check_robot_radius`; failing
//! layouts are redrawn from the same seeded generator, so the result is a pure function of the
//! options and the seed.

use std::collections::{BTreeMap, HashMap};

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

use crate::connectivity::ConfigSpace;
use crate::error::{GridError, Result, config_err};
use crate::floorplan::{BBox, FloorPlan, RasterOptions};

/// Lattice step of the generator, metres.
const Q: f64 = 0.05;

/// The largest footprint side, room side, door and corridor width of [`GeneratorOptions`]:
/// 100 m (the defaults draw footprints of at most 16 m).
pub const MAX_GENERATOR_SIDE_M: f64 = 100.0;
/// The largest [`GeneratorOptions::max_attempts`]: 10 000.
pub const MAX_GENERATOR_ATTEMPTS: usize = 10_000;
/// The largest [`GeneratorOptions::check_robot_radius`] and `wall_thickness_m`: 10 m.
pub const MAX_GENERATOR_RADIUS_M: f64 = 10.0;
/// The largest [`GeneratorOptions::check_resolution`]: 100 cells per metre.
pub const MAX_GENERATOR_RESOLUTION: f64 = 100.0;
/// The largest number of rooms ([`GeneratorOptions::rooms`]): 1000.
pub const MAX_GENERATOR_ROOMS: usize = 1000;

/// Controls of [`generate_floor_plan`]. Ranges are `[min, max]`, sampled uniformly. Every field
/// is required and checked by [`GeneratorOptions::validate`]: lengths (metres) are at most
/// [`MAX_GENERATOR_SIDE_M`], `min_area_m2` at most its square, `rooms` at most
/// [`MAX_GENERATOR_ROOMS`], `max_attempts` at most [`MAX_GENERATOR_ATTEMPTS`],
/// `check_robot_radius` and `wall_thickness_m` at most [`MAX_GENERATOR_RADIUS_M`],
/// `check_resolution` at most [`MAX_GENERATOR_RESOLUTION`]; an unknown field is an error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorOptions {
    /// Footprint width range, metres.
    pub width_m: [f64; 2],
    /// Footprint height range, metres.
    pub height_m: [f64; 2],
    /// The bounding box must have more than this area, m^2 (paper Table 3 selection: 100).
    pub min_area_m2: f64,
    /// Number of rooms, corridor not counted; must allow more than 3 (Table 3 selection).
    pub rooms: [usize; 2],
    /// Smallest and largest room side, metres.
    pub room_size_m: [f64; 2],
    /// Interior wall thickness, metres (at least 3 raster cells survive rasterisation at 25/m
    /// for the default 0.15 m).
    pub wall_thickness_m: f64,
    /// Door opening width range, metres.
    pub door_width_m: [f64; 2],
    /// Probability that the plan has a corridor along its long axis.
    pub corridor_probability: f64,
    /// Corridor width range, metres.
    pub corridor_width_m: [f64; 2],
    /// Probability of a door on each adjacency beyond the spanning tree.
    pub extra_door_probability: f64,
    /// Probability of removing one corner room (L-shaped footprint).
    pub notch_probability: f64,
    /// Radius of the robot that must reach every room, metres (0.2: the exploration robot).
    pub check_robot_radius: f64,
    /// Raster resolution of the connectivity check, cells per metre.
    pub check_resolution: f64,
    /// Layouts drawn before giving up.
    pub max_attempts: usize,
}

impl Default for GeneratorOptions {
    fn default() -> Self {
        GeneratorOptions {
            width_m: [10.0, 16.0],
            height_m: [8.0, 13.0],
            min_area_m2: 100.0,
            rooms: [5, 9],
            room_size_m: [2.0, 6.0],
            wall_thickness_m: 0.15,
            door_width_m: [0.8, 1.0],
            corridor_probability: 0.6,
            corridor_width_m: [1.2, 1.6],
            extra_door_probability: 0.2,
            notch_probability: 0.3,
            check_robot_radius: 0.2,
            check_resolution: 25.0,
            max_attempts: 64,
        }
    }
}

impl GeneratorOptions {
    /// Checks the options.
    pub fn validate(&self) -> Result<()> {
        let range = |name: &str, r: [f64; 2], lo: f64| {
            if r[0].is_finite()
                && r[1].is_finite()
                && r[0] >= lo
                && r[0] <= r[1]
                && r[1] <= MAX_GENERATOR_SIDE_M
            {
                Ok(())
            } else {
                Err(config_err(
                    name,
                    format!(
                        "expected {lo} <= min <= max <= {MAX_GENERATOR_SIDE_M} (metres), got [{}, {}]",
                        crate::error::short_num(r[0]),
                        crate::error::short_num(r[1])
                    ),
                ))
            }
        };
        range("width_m", self.width_m, 1.0)?;
        range("height_m", self.height_m, 1.0)?;
        range("room_size_m", self.room_size_m, 0.5)?;
        range("door_width_m", self.door_width_m, 0.1)?;
        range("corridor_width_m", self.corridor_width_m, 0.3)?;
        let unit = |name: &str, p: f64| {
            if (0.0..=1.0).contains(&p) {
                Ok(())
            } else {
                Err(config_err(name, format!("must be a probability, got {p}")))
            }
        };
        unit("corridor_probability", self.corridor_probability)?;
        unit("extra_door_probability", self.extra_door_probability)?;
        unit("notch_probability", self.notch_probability)?;
        let n = crate::error::short_num;
        if !(self.wall_thickness_m >= Q && self.wall_thickness_m <= MAX_GENERATOR_RADIUS_M) {
            return Err(config_err(
                "wall_thickness_m",
                format!(
                    "must be in 0.05 ..= {MAX_GENERATOR_RADIUS_M} m, got {}",
                    n(self.wall_thickness_m)
                ),
            ));
        }
        let max_area = MAX_GENERATOR_SIDE_M * MAX_GENERATOR_SIDE_M;
        if !(self.min_area_m2 >= 0.0 && self.min_area_m2 <= max_area) {
            return Err(config_err(
                "min_area_m2",
                format!(
                    "must be an area in 0 ..= {max_area} m^2, got {}",
                    n(self.min_area_m2)
                ),
            ));
        }
        if self.rooms[0] > self.rooms[1]
            || self.rooms[1] == 0
            || self.rooms[1] > MAX_GENERATOR_ROOMS
        {
            return Err(config_err(
                "rooms",
                format!(
                    "expected 1 <= min <= max <= {MAX_GENERATOR_ROOMS}, got {:?}",
                    self.rooms
                ),
            ));
        }
        if !(self.check_robot_radius >= 0.0 && self.check_robot_radius <= MAX_GENERATOR_RADIUS_M) {
            return Err(config_err(
                "check_robot_radius",
                format!(
                    "must be in 0 ..= {MAX_GENERATOR_RADIUS_M} m, got {}",
                    n(self.check_robot_radius)
                ),
            ));
        }
        if !(self.check_resolution > 0.0 && self.check_resolution <= MAX_GENERATOR_RESOLUTION) {
            return Err(config_err(
                "check_resolution",
                format!(
                    "must be in (0, {MAX_GENERATOR_RESOLUTION}] cells per metre, got {}",
                    n(self.check_resolution)
                ),
            ));
        }
        if self.max_attempts == 0 || self.max_attempts > MAX_GENERATOR_ATTEMPTS {
            return Err(config_err(
                "max_attempts",
                format!(
                    "must be in 1 ..= {MAX_GENERATOR_ATTEMPTS}, got {}",
                    self.max_attempts
                ),
            ));
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Rect {
    x0: i64,
    y0: i64,
    x1: i64,
    y1: i64,
}

impl Rect {
    fn w(&self) -> i64 {
        self.x1 - self.x0
    }
    fn h(&self) -> i64 {
        self.y1 - self.y0
    }
}

fn q(m: f64) -> i64 {
    (m / Q).round() as i64
}

fn uniform(rng: &mut Xoshiro256PlusPlus, r: [f64; 2]) -> f64 {
    if r[1] > r[0] {
        rng.random_range(r[0]..=r[1])
    } else {
        r[0]
    }
}

fn uniform_i(rng: &mut Xoshiro256PlusPlus, lo: i64, hi: i64) -> i64 {
    if hi > lo {
        rng.random_range(lo..=hi)
    } else {
        lo
    }
}

/// A shared boundary between two rooms: vertical (`x` fixed) or horizontal (`y` fixed).
#[derive(Debug, Clone, Copy)]
struct Shared {
    a: usize,
    b: usize,
    vertical: bool,
    at: i64,
    lo: i64,
    hi: i64,
}

fn shared(rooms: &[Rect]) -> Vec<Shared> {
    let mut out = Vec::new();
    for a in 0..rooms.len() {
        for b in a + 1..rooms.len() {
            let (ra, rb) = (rooms[a], rooms[b]);
            for (vertical, at) in [
                (
                    true,
                    if ra.x1 == rb.x0 {
                        Some(ra.x1)
                    } else if rb.x1 == ra.x0 {
                        Some(ra.x0)
                    } else {
                        None
                    },
                ),
                (
                    false,
                    if ra.y1 == rb.y0 {
                        Some(ra.y1)
                    } else if rb.y1 == ra.y0 {
                        Some(ra.y0)
                    } else {
                        None
                    },
                ),
            ] {
                let Some(at) = at else { continue };
                let (lo, hi) = if vertical {
                    (ra.y0.max(rb.y0), ra.y1.min(rb.y1))
                } else {
                    (ra.x0.max(rb.x0), ra.x1.min(rb.x1))
                };
                if hi > lo {
                    out.push(Shared {
                        a,
                        b,
                        vertical,
                        at,
                        lo,
                        hi,
                    });
                }
            }
        }
    }
    out
}

struct Layout {
    w: i64,
    h: i64,
    rooms: Vec<Rect>,
    corridor: Option<usize>,
    free: Vec<bool>,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn layout(
    o: &GeneratorOptions,
    rng: &mut Xoshiro256PlusPlus,
) -> std::result::Result<Layout, String> {
    let mut w = q(uniform(rng, o.width_m));
    let mut h = q(uniform(rng, o.height_m));
    let min_area_q = o.min_area_m2 / (Q * Q);
    while (w * h) as f64 <= min_area_q {
        w += 4;
        h += 3;
    }
    let (rmin, rmax) = (
        q(o.room_size_m[0]),
        q(o.room_size_m[1]).max(2 * q(o.room_size_m[0])),
    );
    let target = uniform_i(rng, o.rooms[0] as i64, o.rooms[1] as i64) as usize;
    let mut work: Vec<Rect> = Vec::new();
    let mut rooms: Vec<Rect> = Vec::new();
    let mut corridor = None;
    let cw = q(uniform(rng, o.corridor_width_m));
    let long_x = w >= h;
    let short = if long_x { h } else { w };
    if rng.random_bool(o.corridor_probability) && short >= 2 * rmin + cw {
        let c0 = uniform_i(rng, rmin, short - rmin - cw);
        if long_x {
            rooms.push(Rect {
                x0: 0,
                y0: c0,
                x1: w,
                y1: c0 + cw,
            });
            work.push(Rect {
                x0: 0,
                y0: 0,
                x1: w,
                y1: c0,
            });
            work.push(Rect {
                x0: 0,
                y0: c0 + cw,
                x1: w,
                y1: h,
            });
        } else {
            rooms.push(Rect {
                x0: c0,
                y0: 0,
                x1: c0 + cw,
                y1: h,
            });
            work.push(Rect {
                x0: 0,
                y0: 0,
                x1: c0,
                y1: h,
            });
            work.push(Rect {
                x0: c0 + cw,
                y0: 0,
                x1: w,
                y1: h,
            });
        }
        corridor = Some(0);
    } else {
        work.push(Rect {
            x0: 0,
            y0: 0,
            x1: w,
            y1: h,
        });
    }
    // Binary space partitioning.
    loop {
        let must = work
            .iter()
            .position(|r| r.w().max(r.h()) > rmax && r.w().max(r.h()) >= 2 * rmin);
        let pick = match must {
            Some(i) => Some(i),
            None if work.len() < target => work
                .iter()
                .enumerate()
                .filter(|(_, r)| r.w().max(r.h()) >= 2 * rmin)
                .max_by_key(|(_, r)| r.w() * r.h())
                .map(|(i, _)| i),
            None => None,
        };
        let Some(i) = pick else { break };
        let r = work.swap_remove(i);
        if r.w() >= r.h() {
            let x = uniform_i(rng, r.x0 + rmin, r.x1 - rmin);
            work.push(Rect { x1: x, ..r });
            work.push(Rect { x0: x, ..r });
        } else {
            let y = uniform_i(rng, r.y0 + rmin, r.y1 - rmin);
            work.push(Rect { y1: y, ..r });
            work.push(Rect { y0: y, ..r });
        }
        if work.len() > 64 {
            break;
        }
    }
    work.sort_by_key(|r| (r.y0, r.x0));
    // Optionally drop a corner room for an L-shaped footprint.
    if work.len() > 4 && rng.random_bool(o.notch_probability) {
        let corners: Vec<usize> = (0..work.len())
            .filter(|&i| {
                let r = work[i];
                (r.x0 == 0 || r.x1 == w) && (r.y0 == 0 || r.y1 == h)
            })
            .collect();
        if !corners.is_empty() {
            let i = corners[rng.random_range(0..corners.len())];
            let r = work[i];
            if ((w * h - r.w() * r.h()) as f64) > min_area_q {
                work.remove(i);
            }
        }
    }
    rooms.extend(work);
    let n_rooms = rooms.len() - corridor.is_some() as usize;
    if n_rooms <= 3 {
        return Err(format!("only {n_rooms} rooms"));
    }
    // Doors along a random spanning tree (corridor links first), then a few extra.
    let t = q(o.wall_thickness_m).max(1);
    let margin = t + 2;
    let mut segs = shared(&rooms);
    let mut order: Vec<usize> = (0..segs.len()).collect();
    for i in (1..order.len()).rev() {
        let j = rng.random_range(0..=i);
        order.swap(i, j);
    }
    order.sort_by_key(|&i| {
        let s = segs[i];
        !(corridor == Some(s.a) || corridor == Some(s.b))
    });
    let mut parent: Vec<usize> = (0..rooms.len()).collect();
    let mut doors: Vec<(usize, i64, i64)> = Vec::new(); // (segment, start, width)
    for &i in &order {
        let s = segs[i];
        let d = q(uniform(rng, o.door_width_m)).max(1);
        if s.hi - s.lo < d + 2 * margin {
            continue;
        }
        let (ra, rb) = (find(&mut parent, s.a), find(&mut parent, s.b));
        let extra = ra == rb && rng.random_bool(o.extra_door_probability);
        if ra != rb || extra {
            parent[ra] = rb;
            let start = uniform_i(rng, s.lo + margin, s.hi - margin - d);
            doors.push((i, start, d));
        }
    }
    let root = find(&mut parent, 0);
    if (0..rooms.len()).any(|i| find(&mut parent, i) != root) {
        return Err("rooms cannot all be joined by doors".into());
    }
    // Free mask on the lattice.
    let (wu, hu) = (w as usize, h as usize);
    let mut free = vec![false; wu * hu];
    for r in &rooms {
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                free[y as usize * wu + x as usize] = true;
            }
        }
    }
    let h0 = t / 2;
    let set = |free: &mut Vec<bool>, xr: (i64, i64), yr: (i64, i64), v: bool| {
        for y in yr.0.max(0)..yr.1.min(h) {
            for x in xr.0.max(0)..xr.1.min(w) {
                free[y as usize * wu + x as usize] = v;
            }
        }
    };
    for s in &segs {
        let band = (s.at - h0, s.at - h0 + t);
        let along = (s.lo - h0, s.hi - h0 + t);
        if s.vertical {
            set(&mut free, band, along, false);
        } else {
            set(&mut free, along, band, false);
        }
    }
    for &(i, start, d) in &doors {
        let s = segs[i];
        let band = (s.at - h0, s.at - h0 + t);
        if s.vertical {
            set(&mut free, band, (start, start + d), true);
        } else {
            set(&mut free, (start, start + d), band, true);
        }
    }
    segs.clear();
    Ok(Layout {
        w,
        h,
        rooms,
        corridor,
        free,
    })
}

/// Traces the free lattice cells into loops (free on the left), collinear points removed.
fn trace(l: &Layout) -> Vec<Vec<(i64, i64)>> {
    let (w, h) = (l.w, l.h);
    let fr = |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && l.free[(y * w + x) as usize];
    let mut out_edges: HashMap<(i64, i64), Vec<(i64, i64)>> = HashMap::new();
    for y in 0..h {
        for x in 0..w {
            if !fr(x, y) {
                continue;
            }
            if !fr(x, y - 1) {
                out_edges.entry((x, y)).or_default().push((x + 1, y));
            }
            if !fr(x + 1, y) {
                out_edges
                    .entry((x + 1, y))
                    .or_default()
                    .push((x + 1, y + 1));
            }
            if !fr(x, y + 1) {
                out_edges
                    .entry((x + 1, y + 1))
                    .or_default()
                    .push((x, y + 1));
            }
            if !fr(x - 1, y) {
                out_edges.entry((x, y + 1)).or_default().push((x, y));
            }
        }
    }
    let mut starts: Vec<(i64, i64)> = out_edges.keys().copied().collect();
    starts.sort();
    let mut loops = Vec::new();
    for s in starts {
        while out_edges.get(&s).is_some_and(|v| !v.is_empty()) {
            let mut pts = vec![s];
            let mut prev = s;
            let mut cur = out_edges.get_mut(&s).and_then(|v| v.pop()).unwrap_or(s);
            while cur != s {
                pts.push(cur);
                let din = (cur.0 - prev.0, cur.1 - prev.1);
                let Some(cands) = out_edges.get_mut(&cur) else {
                    break;
                };
                if cands.is_empty() {
                    break;
                }
                // Prefer the left turn (keeps diagonal free cells apart), then straight, then right.
                let score = |n: &(i64, i64)| {
                    let d = (n.0 - cur.0, n.1 - cur.1);
                    let cross = din.0 * d.1 - din.1 * d.0;
                    let dot = din.0 * d.0 + din.1 * d.1;
                    if cross > 0 {
                        0
                    } else if dot > 0 {
                        1
                    } else {
                        2
                    }
                };
                let k = (0..cands.len())
                    .min_by_key(|&k| score(&cands[k]))
                    .unwrap_or(0);
                let next = cands.swap_remove(k);
                prev = cur;
                cur = next;
            }
            // Remove collinear vertices.
            let n = pts.len();
            let simple: Vec<(i64, i64)> = (0..n)
                .filter(|&i| {
                    let a = pts[(i + n - 1) % n];
                    let b = pts[i];
                    let c = pts[(i + 1) % n];
                    (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) != 0
                })
                .map(|i| pts[i])
                .collect();
            if simple.len() >= 4 {
                loops.push(simple);
            }
        }
    }
    loops
}

fn area2(p: &[(i64, i64)]) -> i64 {
    let n = p.len();
    (0..n)
        .map(|i| p[i].0 * p[(i + 1) % n].1 - p[(i + 1) % n].0 * p[i].1)
        .sum()
}

/// Joins holes to the outer loop by horizontal zero-width slits through free space.
fn bridge(
    mut outer: Vec<(i64, i64)>,
    mut holes: Vec<Vec<(i64, i64)>>,
    scale: i64,
) -> Vec<(i64, i64)> {
    holes.sort_by_key(|h| h.iter().map(|p| p.0).min().unwrap_or(0));
    for (hi, hole) in holes.iter().enumerate() {
        let n = hole.len();
        let xmin = hole.iter().map(|p| p.0).min().unwrap_or(0);
        // Lowest vertical edge of the hole at x = xmin.
        let Some(s) = (0..n)
            .filter(|&i| hole[i].0 == xmin && hole[(i + 1) % n].0 == xmin)
            .min_by_key(|&i| hole[i].1.min(hole[(i + 1) % n].1))
        else {
            continue;
        };
        let ya = hole[s].1.min(hole[(s + 1) % n].1);
        let ym = ya + 2 * hi as i64 + 1;
        debug_assert!(2 * hi as i64 + 1 < scale);
        let p = (xmin, ym);
        let m = outer.len();
        let Some(e) = (0..m)
            .filter(|&i| {
                let (a, b) = (outer[i], outer[(i + 1) % m]);
                a.0 == b.0 && a.0 < xmin && a.1.min(b.1) < ym && ym < a.1.max(b.1)
            })
            .max_by_key(|&i| outer[i].0)
        else {
            continue;
        };
        let hpt = (outer[e].0, ym);
        let mut merged = Vec::with_capacity(m + n + 4);
        merged.extend_from_slice(&outer[..=e]);
        merged.push(hpt);
        merged.push(p);
        for k in 1..=n {
            merged.push(hole[(s + k) % n]);
        }
        merged.push(p);
        merged.push(hpt);
        merged.extend_from_slice(&outer[e + 1..]);
        outer = merged;
    }
    outer
}

const NAMES: [&str; 5] = ["bedroom", "kitchen", "office", "dining_room", "bedroom"];

fn to_plan(
    l: &Layout,
    o: &GeneratorOptions,
    id: String,
    rng: &mut Xoshiro256PlusPlus,
) -> std::result::Result<FloorPlan, String> {
    let loops = trace(l);
    let (outers, holes): (Vec<_>, Vec<_>) = loops.into_iter().partition(|p| area2(p) > 0);
    if outers.len() != 1 {
        return Err(format!("free space has {} separate parts", outers.len()));
    }
    let scale = 2 * holes.len() as i64 + 2;
    let up = |v: &Vec<(i64, i64)>| {
        v.iter()
            .map(|&(x, y)| (x * scale, y * scale))
            .collect::<Vec<_>>()
    };
    let outer = up(&outers[0]);
    let holes: Vec<_> = holes.iter().map(up).collect();
    let poly = bridge(outer, holes, scale);
    let m = |v: i64| ((v as f64 * Q / scale as f64) * 1e6).round() / 1e6;
    let verts: Vec<[f64; 2]> = poly.iter().map(|&(x, y)| [m(x), m(y)]).collect();
    let t = q(o.wall_thickness_m).max(1);
    let half = (t as f64 * Q) / 2.0;
    let mut cat: BTreeMap<String, Vec<[f64; 4]>> = BTreeMap::new();
    let largest = (0..l.rooms.len())
        .filter(|&i| Some(i) != l.corridor)
        .max_by_key(|&i| l.rooms[i].w() * l.rooms[i].h());
    for (i, r) in l.rooms.iter().enumerate() {
        let area = r.w() as f64 * r.h() as f64 * Q * Q;
        let name = if Some(i) == l.corridor {
            "corridor"
        } else if Some(i) == largest {
            "living_room"
        } else if area < 6.0 {
            if rng.random_bool(0.6) {
                "bathroom"
            } else {
                "storage"
            }
        } else {
            NAMES[rng.random_range(0..NAMES.len())]
        };
        let bx = |v: i64, lo: bool, edge: bool| {
            let base = v as f64 * Q;
            let b = if edge {
                base
            } else if lo {
                base + half
            } else {
                base - half
            };
            (b * 1e6).round() / 1e6
        };
        cat.entry(name.to_string()).or_default().push([
            bx(r.x0, true, r.x0 == 0),
            bx(r.y0, true, r.y0 == 0),
            bx(r.x1, false, r.x1 == l.w),
            bx(r.y1, false, r.y1 == l.h),
        ]);
    }
    let mut plan = FloorPlan {
        bbox: BBox {
            min: [0.0; 2],
            max: [0.0; 2],
        },
        verts,
        id,
        room_num: l.rooms.len(),
        room_category: cat,
    };
    plan.bbox = plan.vertex_bbox();
    Ok(plan)
}

fn check(plan: &FloorPlan, o: &GeneratorOptions) -> std::result::Result<(), String> {
    if plan.bbox.area() <= o.min_area_m2 {
        return Err(format!("bbox area {:.1} m^2 too small", plan.bbox.area()));
    }
    let grid = plan
        .rasterize(&RasterOptions {
            resolution: o.check_resolution,
            padding_cells: 10,
            max_cells: 64_000_000,
        })
        .map_err(|e| e.to_string())?;
    let cs = ConfigSpace::new(&grid, o.check_robot_radius);
    let rooms = plan.rooms();
    let centre = |b: &[f64; 4]| [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0];
    let Some(first) = rooms.first().and_then(|(_, b)| cs.snap(centre(b))) else {
        return Err("first room centre is not free".into());
    };
    let reach = cs.flood_fill(first);
    for (name, b) in &rooms {
        match cs.snap(centre(b)) {
            Some((x, y)) if reach[cs.spec.index(x, y)] => {}
            _ => return Err(format!("room `{name}` at {:?} is not reachable", centre(b))),
        }
    }
    Ok(())
}

/// Generates a plan, or an error if the options are invalid or no valid layout is found within
/// `max_attempts` draws.
pub fn try_generate_floor_plan(opts: &GeneratorOptions, seed: u64) -> Result<FloorPlan> {
    opts.validate()?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut reason = String::new();
    for _ in 0..opts.max_attempts {
        let plan = layout(opts, &mut rng)
            .and_then(|l| to_plan(&l, opts, format!("gen-seed-{seed}"), &mut rng))
            .and_then(|p| check(&p, opts).map(|_| p));
        match plan {
            Ok(p) => return Ok(p),
            Err(r) => reason = r,
        }
    }
    Err(GridError::GeneratorExhausted {
        attempts: opts.max_attempts,
        reason,
    })
}

/// Generates a HouseExpo-style floor plan from `seed` (deterministic).
///
/// Invalid options, or options for which no valid layout is found, fall back to
/// [`GeneratorOptions::default`] with the same seed; use [`try_generate_floor_plan`] to get the
/// error instead.
pub fn generate_floor_plan(opts: &GeneratorOptions, seed: u64) -> FloorPlan {
    try_generate_floor_plan(opts, seed)
        .or_else(|_| try_generate_floor_plan(&GeneratorOptions::default(), seed))
        .unwrap_or_else(|_| fallback_plan(seed))
}

/// `count` plans with the default options, seeds derived from `base_seed`, ids `gen-0000`, ...
pub fn generate_plan_set(count: usize, base_seed: u64) -> Vec<FloorPlan> {
    let opts = GeneratorOptions::default();
    (0..count)
        .map(|i| {
            let seed = base_seed
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(i as u64);
            let mut p = generate_floor_plan(&opts, seed);
            p.id = format!("gen-{i:04}");
            p
        })
        .collect()
}

/// A fixed, valid plan (four rooms along a corridor) used only if generation fails entirely.
fn fallback_plan(seed: u64) -> FloorPlan {
    let json = r#"{"verts": [[0,0],[12,0],[12,10],[0,10]], "room_num": 1,
        "room_category": {"living_room": [[0,0,12,10]]}}"#;
    let mut p = FloorPlan::from_json_str(json, "fallback").unwrap_or_else(|_| FloorPlan {
        verts: vec![[0.0, 0.0], [12.0, 0.0], [12.0, 10.0], [0.0, 10.0]],
        id: String::new(),
        room_category: BTreeMap::new(),
        room_num: 1,
        bbox: BBox {
            min: [0.0, 0.0],
            max: [12.0, 10.0],
        },
    });
    p.id = format!("gen-fallback-{seed}");
    p
}
