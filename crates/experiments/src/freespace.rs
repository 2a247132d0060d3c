//! The freespace-replanning baseline of the goal-seeking study (issue 33): what a robotics user
//! runs instead of appraisals (the ROS global planner, D* Lite with unknown space taken as free).
//!
//! Each decision plans the shortest collision-free path of the robot's disc over the belief map
//! with unknown cells free ([`appraise_gridworld::GoalDistance::path`]: a Dijkstra field over the
//! map inflated by the robot's radius and a small margin, the descent pulled straight), moves
//! along it at most `step` metres with the same [`World::step`] as the appraisal-driven robot,
//! scans (the simulator does) and plans again. Same simulator, start, lidar, radius, goal radius
//! and `t_max`.

use appraise_gridworld::{GeodesicOptions, GoalDistance, World};
use appraise_nav::NavSettings;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The planner kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlannerKind {
    /// Freespace replanning (unknown = free).
    Freespace,
}

/// `planner` of a goal-seeking configuration: `{"kind": "freespace", "step": 0.5}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    /// The planner.
    pub kind: PlannerKind,
    /// The longest motion per decision (metres); default and upper bound: the longest motion
    /// one decision of the appraisal-driven robot may make, `|a_support| / 2` (√2 m for
    /// `a_support` [2, 2]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Clearance beyond the robot's radius that the planned path keeps from known walls
    /// (metres; default 0.05).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
}

/// The longest motion of one decision under `settings`: `|a_support| / 2`.
pub fn max_step(settings: &NavSettings) -> f64 {
    let a = settings.planning.a_support;
    (0.5 * a[0]).hypot(0.5 * a[1])
}

impl PlannerSpec {
    /// The step used under `settings`.
    pub fn step(&self, settings: &NavSettings) -> f64 {
        self.step.unwrap_or_else(|| max_step(settings))
    }

    /// The margin used.
    pub fn margin(&self) -> f64 {
        self.margin.unwrap_or(0.05)
    }

    /// Check the spec against `settings`; the error names the field and the reason.
    pub fn validate(&self, settings: &NavSettings) -> Result<(), String> {
        let bound = max_step(settings);
        if let Some(s) = self.step
            && !(s.is_finite() && s > 0.0 && s <= bound + 1e-12)
        {
            return Err(format!(
                "`step`: must be in (0, {bound:.4}] (the longest motion of one decision, |planning.a_support| / 2), got {s}"
            ));
        }
        if let Some(m) = self.margin
            && !(m.is_finite() && (0.0..=1.0).contains(&m))
        {
            return Err(format!("`margin`: must be in [0, 1] metres, got {m}"));
        }
        Ok(())
    }
}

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

/// Run one freespace-replanning episode in `world` (already reset) under `settings` until the
/// goal is reached or `t_max` decisions are taken. Without a goal the episode ends at once.
pub fn run_freespace(
    world: &mut World,
    settings: &NavSettings,
    spec: &PlannerSpec,
) -> PlannerOutcome {
    let t0 = Instant::now();
    let step = spec.step(settings);
    let options = GeodesicOptions {
        margin: spec.margin(),
        ..GeodesicOptions::planner(settings.robot.radius)
    };
    let mut decision_ms = Vec::new();
    let mut mechanisms = Vec::new();
    let mut steps = 0;
    let clearance = options.radius + options.margin;
    // The current plan (its first point the position it was made or last followed from) and
    // the belief's occupied cells when it was made.
    let mut plan: Option<Vec<[f64; 2]>> = None;
    let mut occupied: Vec<bool> = Vec::new();
    if let Some(goal) = world.goal() {
        while !world.reached_goal() && steps < settings.t_max {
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

#[cfg(test)]
mod tests {
    use super::*;
    use appraise_gridworld::{FREE, GridSpec, OCCUPIED, OccupancyGrid};

    #[test]
    fn empty_room_drives_the_straight_line() {
        let spec = GridSpec {
            width: 300,
            height: 200,
            resolution: 25.0,
            origin: [0.0, 0.0],
        };
        let mut g = OccupancyGrid::filled(spec, FREE);
        for ix in 0..300 {
            g.set(ix, 0, OCCUPIED);
            g.set(ix, 199, OCCUPIED);
        }
        for iy in 0..200 {
            g.set(0, iy, OCCUPIED);
            g.set(299, iy, OCCUPIED);
        }
        let settings = NavSettings::paper_goal_seeking();
        let (start, goal) = ([1.5, 1.5], [10.0, 6.5]);
        let mut world =
            World::new(g, settings.world_config(), start, Some(goal), 1).expect("world");
        let spec = PlannerSpec {
            kind: PlannerKind::Freespace,
            step: Some(0.5),
            margin: None,
        };
        let out = run_freespace(&mut world, &settings, &spec);
        assert!(out.reached_goal);
        assert_eq!(out.collisions, 0);
        // The straight line up to the goal zone's edge.
        let straight = (goal[0] - start[0]).hypot(goal[1] - start[1]) - settings.goal_radius;
        assert!(
            (out.travelled - straight).abs() < 0.5 + 1e-9,
            "{} vs {straight}",
            out.travelled
        );
        // Every position on the line.
        let dir = [(goal[0] - start[0]) / 9.8615, (goal[1] - start[1]) / 9.8615];
        for p in world.trajectory() {
            let cross = (p[0] - start[0]) * dir[1] - (p[1] - start[1]) * dir[0];
            assert!(cross.abs() < 1e-6, "{p:?} off the line");
        }
    }

    #[test]
    fn step_is_bounded_by_one_decision() {
        let settings = NavSettings::paper_goal_seeking();
        let mut spec = PlannerSpec {
            kind: PlannerKind::Freespace,
            step: Some(1.5),
            margin: None,
        };
        assert!(spec.validate(&settings).unwrap_err().contains("step"));
        spec.step = Some(std::f64::consts::SQRT_2);
        assert!(spec.validate(&settings).is_ok());
        spec.step = None;
        assert!((spec.step(&settings) - std::f64::consts::SQRT_2).abs() < 1e-12);
        spec.margin = Some(-1.0);
        assert!(spec.validate(&settings).unwrap_err().contains("margin"));
    }
}
