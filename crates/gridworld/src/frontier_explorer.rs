//! A greedy nearest-frontier explorer (Yamauchi 1997; what ROS `explore_lite` does): the
//! baseline the appraisal-driven robot is measured against. A pure grid algorithm over the
//! [`World`]'s belief map; it knows nothing of appraisals or inference.
//!
//! One decision ([`NearestFrontierExplorer::decide`]):
//! 1. frontier cells are known-free cells with an unknown 4-neighbour, clustered 8-connected
//!    ([`FrontierMap`]); frontier cells within `give_up_within` of a position the robot has stood
//!    at (it scanned from there and still did not see behind them) or of a frontier it could not
//!    approach are given up;
//! 2. a Dijkstra search over known-free cells at the robot's clearance (radius plus
//!    `clearance_margin`, or the radius alone when that finds no way) finds the way to the
//!    nearest frontier cluster of at least `min_cluster_cells` cells;
//! 3. the motion goes straight to the farthest waypoint of the way within `step` (metres, from
//!    the robot) whose straight motion is safe: every sub-step pose the simulator moves through
//!    keeps the robot's disc on cells the belief map knows to be free (unknown cells count as
//!    obstacles), so the robot never collides;
//! 4. a way whose motion would be shorter than half a cell gives its frontier up, and the next
//!    nearest is tried.
//!
//! Without any reachable frontier the explorer is done ([`NearestFrontierExplorer::decide`]
//! returns `None`).

use serde::{Deserialize, Serialize};

use crate::connectivity::disc_collides;
use crate::frontier::{FrontierMap, FrontierSearch};
use crate::world::World;

/// The explorer's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NearestFrontierConfig {
    /// The longest motion of one decision, metres (null: the caller's default, such as the
    /// longest action of the appraisal-driven robot, √2 m for `a_support` [2, 2]).
    #[serde(default)]
    pub step: Option<f64>,
    /// The way keeps this much more than the robot's radius from known walls (metres, 0.05).
    #[serde(default = "default_margin")]
    pub clearance_margin: f64,
    /// Frontier cells within this distance (metres, 0.5) of a position the robot has stood at,
    /// or of a frontier it could not approach, are given up.
    #[serde(default = "default_give_up")]
    pub give_up_within: f64,
    /// The smallest frontier cluster worth going to, in cells (1).
    #[serde(default = "default_min_cluster")]
    pub min_cluster_cells: usize,
}

fn default_margin() -> f64 {
    0.05
}
fn default_give_up() -> f64 {
    0.5
}
fn default_min_cluster() -> usize {
    1
}

impl Default for NearestFrontierConfig {
    fn default() -> Self {
        Self {
            step: None,
            clearance_margin: default_margin(),
            give_up_within: default_give_up(),
            min_cluster_cells: default_min_cluster(),
        }
    }
}

impl NearestFrontierConfig {
    /// Checks every field: `Err((field, reason))`.
    pub fn validate(&self) -> std::result::Result<(), (&'static str, String)> {
        if let Some(s) = self.step
            && !(s.is_finite() && s > 0.0)
        {
            return Err(("step", format!("must be a finite number > 0, got {s}")));
        }
        if !(self.clearance_margin.is_finite() && self.clearance_margin >= 0.0) {
            return Err((
                "clearance_margin",
                format!(
                    "must be a finite number >= 0, got {}",
                    self.clearance_margin
                ),
            ));
        }
        if !(self.give_up_within.is_finite() && self.give_up_within >= 0.0) {
            return Err((
                "give_up_within",
                format!("must be a finite number >= 0, got {}", self.give_up_within),
            ));
        }
        if self.min_cluster_cells == 0 {
            return Err(("min_cluster_cells", "must be at least 1".into()));
        }
        Ok(())
    }
}

/// The most frontiers one decision gives up before it stands still.
const MAX_GIVE_UPS_PER_DECISION: usize = 64;

/// The nearest-frontier explorer of one episode (it remembers the frontiers it gave up).
#[derive(Clone, Debug)]
pub struct NearestFrontierExplorer {
    step: f64,
    config: NearestFrontierConfig,
    given_up: Vec<[f64; 2]>,
}

/// One decision of the explorer.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontierMove {
    /// The motion command `(dx, dy)`, metres (safe: see the module docs).
    pub action: [f64; 2],
    /// The frontier cell the way leads to.
    pub target: [f64; 2],
    /// The length of the way to it, metres.
    pub way_length: f64,
    /// Frontiers given up in this decision before this one was taken.
    pub given_up: usize,
}

impl NearestFrontierExplorer {
    /// An explorer with motions of at most `step` metres (`config.step` is ignored: the caller
    /// resolves it).
    pub fn new(step: f64, config: NearestFrontierConfig) -> Self {
        Self {
            step,
            config,
            given_up: Vec::new(),
        }
    }

    /// The frontiers given up so far (the positions their cells were given up around).
    pub fn given_up(&self) -> &[[f64; 2]] {
        &self.given_up
    }

    /// The next motion in `world`, or `None` when no frontier is reachable (exploration over).
    pub fn decide(&mut self, world: &World) -> Option<FrontierMove> {
        let belief = world.belief();
        let radius = world.config().robot_radius;
        let substeps = world.config().substeps.max(1);
        let p = world.position();
        let cell = belief.spec.cell_size();
        let searches =
            [radius + self.config.clearance_margin, radius].map(|clearance| FrontierSearch {
                clearance,
                prefer: 0.0,
                centring: 0.0,
                min_cluster_cells: self.config.min_cluster_cells,
                lookahead: self.step,
            });
        let reach = radius + self.config.clearance_margin;
        let mut gave_up = 0;
        while gave_up <= MAX_GIVE_UPS_PER_DECISION {
            let mut avoid: Vec<[f64; 2]> = world.trajectory().to_vec();
            avoid.extend_from_slice(&self.given_up);
            let map = FrontierMap::without_frontiers_near(
                belief,
                reach,
                &avoid,
                self.config.give_up_within,
            );
            let way = searches.iter().find_map(|s| map.nearest_path(p, s))?;
            let target = *way.waypoints.last().expect("a way has a cell");
            let safe = |to: [f64; 2]| {
                let d = [to[0] - p[0], to[1] - p[1]];
                (1..=substeps).all(|j| {
                    let f = j as f64 / substeps as f64;
                    !disc_collides(belief, [p[0] + f * d[0], p[1] + f * d[1]], radius)
                })
            };
            // The farthest waypoint within the step whose straight motion is safe.
            let mut arc = 0.0;
            let mut best = None;
            for k in 1..way.waypoints.len() {
                let (a, b) = (way.waypoints[k - 1], way.waypoints[k]);
                arc += (b[0] - a[0]).hypot(b[1] - a[1]);
                if arc > 2.0 * self.step + cell {
                    break;
                }
                let w = way.waypoints[k];
                if (w[0] - p[0]).hypot(w[1] - p[1]) <= self.step && safe(w) {
                    best = Some(w);
                }
            }
            let way_length = way
                .waypoints
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .sum();
            match best {
                Some(w) if (w[0] - p[0]).hypot(w[1] - p[1]) >= 0.5 * cell => {
                    return Some(FrontierMove {
                        action: [w[0] - p[0], w[1] - p[1]],
                        target,
                        way_length,
                        given_up: gave_up,
                    });
                }
                _ => {
                    // The frontier cannot be approached from here: give it up.
                    self.given_up.push(target);
                    gave_up += 1;
                }
            }
        }
        Some(FrontierMove {
            action: [0.0, 0.0],
            target: p,
            way_length: 0.0,
            given_up: gave_up,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{FREE, GridSpec, OCCUPIED, OccupancyGrid};
    use crate::world::WorldConfig;

    /// A `w` x `h` metre room with walls one cell thick and, with `door`, an inner wall at
    /// x = w / 2 with a door of `door` metres at y = h / 2.
    fn plan(w: f64, h: f64, door: Option<f64>) -> OccupancyGrid {
        let res = 25.0;
        let spec = GridSpec {
            width: (w * res) as usize,
            height: (h * res) as usize,
            resolution: res,
            origin: [0.0, 0.0],
        };
        let mut g = OccupancyGrid::filled(spec, FREE);
        for iy in 0..spec.height {
            for ix in 0..spec.width {
                let [x, y] = spec.cell_center(ix, iy);
                let outer = ix == 0 || iy == 0 || ix + 1 == spec.width || iy + 1 == spec.height;
                let inner = door
                    .is_some_and(|d| (x - w / 2.0).abs() < 0.06 && (y - h / 2.0).abs() >= d / 2.0);
                if outer || inner {
                    g.set(ix, iy, OCCUPIED);
                }
            }
        }
        g
    }

    fn run(truth: OccupancyGrid, start: [f64; 2], step: f64) -> (World, usize) {
        let mut world = World::new(truth, WorldConfig::exploration(), start, None, 1).unwrap();
        let mut ex = NearestFrontierExplorer::new(step, NearestFrontierConfig::default());
        let mut decisions = 0;
        while world.steps() < world.config().max_steps {
            let Some(m) = ex.decide(&world) else { break };
            assert!((m.action[0].hypot(m.action[1])) <= step + 1e-9);
            decisions += 1;
            let out = world.step(m.action);
            assert!(!out.collided, "decision {decisions} collided");
            if out.done {
                break;
            }
        }
        (world, decisions)
    }

    #[test]
    fn it_explores_an_empty_room_without_collisions() {
        let (world, decisions) = run(plan(8.0, 6.0, None), [1.0, 1.0], std::f64::consts::SQRT_2);
        assert!(
            world.explored_fraction() > 0.95,
            "{}",
            world.explored_fraction()
        );
        assert_eq!(world.collisions(), 0);
        assert!(decisions < 60, "{decisions}");
    }

    #[test]
    fn it_explores_two_rooms_through_a_door_at_either_step() {
        for step in [0.6, std::f64::consts::SQRT_2] {
            let (world, _) = run(plan(10.0, 5.0, Some(0.8)), [1.0, 1.0], step);
            assert!(
                world.explored_fraction() > 0.95,
                "step {step}: {}",
                world.explored_fraction()
            );
            assert_eq!(world.collisions(), 0);
            // It went through the door.
            assert!(world.trajectory().iter().any(|p| p[0] > 6.0), "step {step}");
        }
    }

    #[test]
    fn a_door_too_narrow_for_the_robot_ends_the_exploration_in_the_first_room() {
        let (world, decisions) = run(plan(10.0, 5.0, Some(0.3)), [1.0, 1.0], 1.0);
        assert!(world.trajectory().iter().all(|p| p[0] < 5.0));
        assert!(
            decisions < world.config().max_steps,
            "it stops: nothing left to reach"
        );
        assert_eq!(world.collisions(), 0);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let mut c = NearestFrontierConfig {
            step: Some(0.0),
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().0, "step");
        c.step = None;
        c.min_cluster_cells = 0;
        assert_eq!(c.validate().unwrap_err().0, "min_cluster_cells");
        c.min_cluster_cells = 1;
        c.give_up_within = f64::NAN;
        assert_eq!(c.validate().unwrap_err().0, "give_up_within");
    }
}
