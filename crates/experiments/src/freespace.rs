//! The freespace-replanning baseline of the goal-seeking study (issue 33): its configuration
//! (`planner`) and the episode under the study's settings; the planner itself is
//! [`appraise_gridworld::FreespacePlanner`].
//!
//! Each decision plans the shortest collision-free path of the robot's disc over the belief map
//! with unknown cells free ([`appraise_gridworld::GoalDistance::path`]: a Dijkstra field over the
//! map inflated by the robot's radius and a small margin, the descent pulled straight), moves
//! along it at most `step` metres with the same [`World::step`] as the appraisal-driven robot,
//! scans (the simulator does) and plans again. Same simulator, start, lidar, radius, goal radius
//! and `t_max`.

pub use appraise_gridworld::{FreespacePlanner, PlannerOutcome, motion_along};
use appraise_gridworld::{GeodesicOptions, World};
use appraise_nav::NavSettings;
use serde::{Deserialize, Serialize};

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

/// Run one freespace-replanning episode in `world` (already reset) under `settings` until the
/// goal is reached or `t_max` decisions are taken ([`FreespacePlanner`]). Without a goal the
/// episode ends at once.
pub fn run_freespace(
    world: &mut World,
    settings: &NavSettings,
    spec: &PlannerSpec,
) -> PlannerOutcome {
    FreespacePlanner {
        step: spec.step(settings),
        options: GeodesicOptions {
            margin: spec.margin(),
            ..GeodesicOptions::planner(settings.robot.radius)
        },
    }
    .run(world, settings.t_max)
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
