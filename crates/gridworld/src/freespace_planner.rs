//! The freespace-replanning baseline (issue 33): what a robotics user runs instead of
//! appraisals (the ROS global planner, D* Lite with unknown space taken as free). A pure grid
//! algorithm over the [`World`]'s belief map.
//!
//! Each decision plans the shortest collision-free path of the robot's disc over the belief map
//! with unknown cells free ([`GoalDistance::path`]: a Dijkstra field over the map inflated by the
//! robot's radius and a small margin, the descent pulled straight), moves along it at most
//! `step` metres with [`World::step`], scans (the simulator does) and plans again.

use crate::geodesic::{GeodesicOptions, GoalDistance};
use crate::world::World;
use std::time::Instant;

/// One baseline episode's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerOutcome {
    /// Whether the goal zone was reached.
    pub reached_goal: bool,
    /// Decisions taken.
    pub steps: usize,
    /// Travelled distance (metres).
    pub travelled: f64,
    /// Steps whose motion collided.
    pub collisions: usize,
    /// Per decision: wall time of the planning, ms.
    pub decision_ms: Vec<f64>,
    /// Per decision: `"freespace (planned)"` when it planned, `"freespace"` when it followed the
    /// plan it had, `"freespace (no path)"` when no way was found.
    pub mechanisms: Vec<String>,
    /// Wall time of the episode, s.
    pub wall_time_s: f64,
}

/// Whether `p` lies within `r` of the polyline `path`.
fn near_polyline(p: [f64; 2], path: &[[f64; 2]], r: f64) -> bool {
    path.windows(2).any(|w| {
        let (a, b) = (w[0], w[1]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        let t = if l2 > 0.0 {
            (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p[0] - a[0] - t * d[0]).hypot(p[1] - a[1] - t * d[1]) < r
    })
}

/// The motion of one decision at `from` along `path` (from `from`): at most `step` metres along
/// the path's first leg.
pub fn motion_along(path: &[[f64; 2]], step: f64) -> [f64; 2] {
    let from = path[0];
    let Some(next) = path.get(1) else {
        return [0.0, 0.0];
    };
    let d = [next[0] - from[0], next[1] - from[1]];
    let len = d[0].hypot(d[1]);
    if len <= step || len == 0.0 {
        d
    } else {
        [d[0] * step / len, d[1] * step / len]
    }
}

/// The freespace-replanning planner: the longest motion of a decision and the way's clearance
/// (the robot's radius and a margin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreespacePlanner {
    /// The longest motion of one decision, metres.
    pub step: f64,
    /// The robot's radius and the margin the way keeps from known walls.
    pub options: GeodesicOptions,
}

impl FreespacePlanner {
    /// Run one episode in `world` (already reset) until the goal is reached or `t_max`
    /// decisions are taken. Without a goal the episode ends at once.
    pub fn run(&self, world: &mut World, t_max: usize) -> PlannerOutcome {
        run(world, self.step, self.options, t_max)
    }
}

fn run(world: &mut World, step: f64, options: GeodesicOptions, t_max: usize) -> PlannerOutcome {
    let t0 = Instant::now();
    let mut decision_ms = Vec::new();
    let mut mechanisms = Vec::new();
    let mut steps = 0;
    let clearance = options.radius + options.margin;
    // The current plan (its first point the position it was made or last followed from) and
    // the belief's occupied cells when it was made.
    let mut plan: Option<Vec<[f64; 2]>> = None;
    let mut occupied: Vec<bool> = Vec::new();
    if let Some(goal) = world.goal() {
        while !world.reached_goal() && steps < t_max {
            let t = Instant::now();
            let from = world.position();
            let belief = world.belief();
            let now: Vec<bool> = (0..belief.cells.len())
                .map(|i| {
                    let (x, y) = belief.spec.cell_of_index(i);
                    belief.is_occupied(x, y)
                })
                .collect();
            // Keep the plan while no newly seen wall comes within the clearance of its rest:
            // with unknown cells free, new knowledge only adds walls, so an unblocked shortest
            // path stays the shortest (what D* Lite does); otherwise plan again.
            let keep = plan.as_ref().is_some_and(|p| {
                p[0] == from
                    && (0..now.len()).all(|i| {
                        now[i] == occupied.get(i).copied().unwrap_or(false)
                            || !now[i]
                            || !near_polyline(
                                belief.spec.cell_center(
                                    belief.spec.cell_of_index(i).0,
                                    belief.spec.cell_of_index(i).1,
                                ),
                                p,
                                clearance,
                            )
                    })
            });
            let mut replanned = false;
            if !keep {
                replanned = true;
                let mut path =
                    GoalDistance::until(belief, goal, options, Some((from, 0.0))).path(from);
                if path.is_none() && options.margin > 0.0 {
                    // Nearer a wall than the margin: plan at the robot's radius alone.
                    let tight = GeodesicOptions {
                        margin: 0.0,
                        ..options
                    };
                    path = GoalDistance::until(belief, goal, tight, Some((from, 0.0))).path(from);
                }
                plan = path;
                occupied = now;
            }
            let action = plan
                .as_deref()
                .map_or([0.0, 0.0], |p| motion_along(p, step));
            decision_ms.push(t.elapsed().as_secs_f64() * 1e3);
            mechanisms.push(match (&plan, replanned) {
                (None, _) => "freespace (no path)".to_string(),
                (Some(_), true) => "freespace (planned)".to_string(),
                (Some(_), false) => "freespace".to_string(),
            });
            let out = world.step(action);
            let collided = out.collided;
            steps += 1;
            // Follow the plan: the robot is now on its first leg (or at its next point).
            let pos = world.position();
            plan = match plan.take() {
                Some(mut p) if !collided && p.len() >= 2 => {
                    if (p[1][0] - pos[0]).hypot(p[1][1] - pos[1]) < 1e-9 {
                        p.remove(0);
                    }
                    p[0] = pos;
                    (p.len() >= 2).then_some(p)
                }
                _ => None,
            };
        }
    }
    PlannerOutcome {
        reached_goal: world.reached_goal(),
        steps,
        travelled: world.total_travelled(),
        collisions: world.collisions(),
        decision_ms,
        mechanisms,
        wall_time_s: t0.elapsed().as_secs_f64(),
    }
}
