//! Validated settings of the navigation application.

use crate::perception::{BeamReading, FrontierWay};
use appraise_affect::ControllerSpec;
use appraise_gridworld::{FrontierSearch, WorldConfig, short_num};
use appraise_idiom::AppraisalParams;
use appraise_idiom::sensors::{LogisticIndicator, RangeLikelihood};
use appraise_svi::SviConfig;
use serde::{Deserialize, Serialize};

/// The planning model's parameters (docs/reference-notes.md "Planning model").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanningSettings {
    /// `3 s_0` of the current state (0.2 m; 0.1 for "AR small").
    pub initial_3_sigma: f64,
    /// `3 s_m` of the motion (0.2 m; 0.1 for "AR small").
    pub movement_3_sigma: f64,
    /// `a_support` ([2, 2]: steps in `[−1, 1]²` m).
    pub a_support: [f64; 2],
}

/// The lidar and its beam model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LidarSettings {
    /// Range in metres (4 goal seeking, 2 exploration).
    pub range: f64,
    /// Angle between beams in degrees (1).
    pub resolution_deg: f64,
    /// `σ_hit` (0.1).
    pub sigma_hit: f64,
    /// `P_hit` (0.99999).
    pub p_hit: f64,
    /// `P_rand` (0.00001).
    pub p_rand: f64,
    /// docs/reference-notes.md Corrections 2: information gain scores a reading under the
    /// truncated-normal hit model alone (no `P_rand` floor), as the reference does; the
    /// constraint readings keep the mixture. Default `false`.
    #[serde(default)]
    pub information_hit_only: bool,
    /// docs/reference-notes.md Corrections 6: the distance to a sampled obstacle is measured to
    /// where the beam enters the hit cell (as the reference), not to the cell's centre. Default
    /// `false`.
    #[serde(default)]
    pub distance_to_cell_entry: bool,
    /// docs/reference-notes.md Corrections 11: the probability with which a map sample finds a
    /// known wall cell occupied (the reference stores walls as 100/101 = 0.990, so a sample
    /// passes a known wall with probability 0.0099). Default 1.
    #[serde(default = "one")]
    pub wall_belief: f64,
    /// Beyond the paper: the beams of information gain drawn towards unknown cells as seen from
    /// the robot ([`InformativeBeams`](crate::InformativeBeams)) instead of uniformly. `z_ĩ` is
    /// the maximum over the drawn beams, so it then finds the unknown space in reach instead of
    /// vanishing when none of the few beams faces it. Default `null` (uniform, the paper).
    #[serde(default)]
    pub informative_beams: Option<crate::InformativeBeams>,
    /// Map samples jump over the belief map's known-free cells around the robot
    /// ([`appraise_gridworld::traverse_ray_skipping_free`]) instead of stepping through each.
    /// Only the speed depends on it: the cells met, the samples and the random draws are the
    /// same (`false` is the plain traversal, kept to measure the difference). Default `true`.
    #[serde(default = "yes")]
    pub skip_free_space: bool,
    /// Beyond the paper: the constraint's map samples (Eq. 2) stop at
    /// [`NavSettings::constraint_reach`], the distance past which the constraint indicator is 1
    /// for every reading but a share of about 1e-19, instead of at the lidar range. The
    /// constraint's values are the same; fewer random draws are taken, so the runs change.
    /// Default `false`.
    #[serde(default)]
    pub truncate_constraint_beams: bool,
    /// Beyond the paper: a constraint reading (Eq. 2) is not drawn where every hit reading the
    /// beam model can give has indicator 1: from a beam that meets nothing (the reading is the
    /// range less at most 14 `σ_hit`, far above `d_min`), only the mixture's choice of a random
    /// reading is drawn. The constraint's distribution is the same; fewer random draws are
    /// taken, so the runs change. Default `false`.
    #[serde(default)]
    pub certain_constraint_readings: bool,
    /// Beyond the paper: `k` of the constraint reach `d_min + 37 / P_z_C_scale + k σ_hit`
    /// ([`NavSettings::constraint_reach`]) that `truncate_constraint_beams` stops the map samples
    /// at. A wall past the reach is missed by a constraint reading with probability at most
    /// `Φ(−k)` (1.1e-19 at 9, 9.9e-10 at 6): at 6 and above, less than the gate's tolerance
    /// `2^-24` (6e-8) with which `P(z_Ac = 1)` counts as 1. Shorter map samples take fewer
    /// random draws, so the runs change. Only read with `truncate_constraint_beams`. Default 9.
    #[serde(default = "nine")]
    pub constraint_reach_sd: f64,
}

fn one() -> f64 {
    1.0
}

fn nine() -> f64 {
    9.0
}

fn yes() -> bool {
    true
}

/// The robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSettings {
    /// Disc radius in metres (0.35 goal seeking, 0.2 exploration, 0.1 "AR small").
    pub radius: f64,
    /// `P_z_C_scale` of the constraint indicator (500; 19.75 for AKS).
    pub p_z_c_scale: f64,
    /// Safety distance added to the radius in `d_min` (0; 0.05 for AKS).
    pub distance_buffer: f64,
}

/// Everything one navigation episode needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NavSettings {
    /// Appraisal parameters.
    pub appraisal: AppraisalParams,
    /// Planning model.
    pub planning: PlanningSettings,
    /// SVI.
    pub svi: SviConfig,
    /// The controller and its response thresholds.
    pub controller: ControllerSpec,
    /// Lidar.
    pub lidar: LidarSettings,
    /// Robot.
    pub robot: RobotSettings,
    /// Goal zone radius in metres (0.5); the goal distribution is `N(goal, (goal_radius/3)² I)`.
    pub goal_radius: f64,
    /// Episode length in decisions (400 goal seeking, 200 exploration).
    pub t_max: usize,
    /// Without a goal, the episode ends above this explored fraction (0.95).
    pub explore_done_fraction: f64,
    /// Sub-steps of one motion (50).
    pub substeps: usize,
    /// Beyond the paper: how the robot finds the way to the nearest frontier of its belief map
    /// for frontier backtracking (`backtracking_target: "frontier"`); default off (the perception
    /// knows of no such way, and frontier backtracking falls back to reappraised backtracking).
    #[serde(default)]
    pub frontier: Option<FrontierSettings>,
    /// docs/reference-notes.md Corrections 12: progress's memory holds the current state and the
    /// `L − 1` before it (the reference's AKS-era code; `λ = Λ_p,min` on the current state), so
    /// progress is active from the first decision. Default `false`: the last `L` states before
    /// the current one.
    #[serde(default)]
    pub progress_memory_includes_current: bool,
    /// Beyond the paper: the executed motion is cut to its longest prefix, in the `substeps`
    /// sub-steps the simulator moves in, along which the robot's disc covers only cells the
    /// belief map knows to be free (unknown cells count as obstacles). The belief map only ever
    /// holds true values, so such a step cannot collide; the appraisals alone do not guarantee
    /// it (they see the map along a few sampled beams at the predicted states). Default `false`
    /// (the motion as planned, the paper).
    #[serde(default)]
    pub safe_steps: bool,
    /// Beyond the paper (with `safe_steps`): the chosen action's direction is kept and its
    /// length stretched to the edge of the action support (`|a_i| <= a_support_i / 2`) before
    /// the safe cut, so a decision moves as far along its direction as the known-free cells
    /// allow instead of the SVI posterior mean's length (which averages towards the middle of
    /// the support). Default `false` (the length as planned).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub stretch_steps: bool,
    /// docs/reference-notes.md Corrections 5: the reference's slice of past states starts at a
    /// negative index at decisions `t = 3` and `t = 4` and comes out empty, so progress is 1
    /// there; with this option progress remembers nothing at those two decisions. Default
    /// `false`.
    #[serde(default)]
    pub progress_reference_slice: bool,
    /// Beyond the paper (issue 33): the goal's desirability measures the way, not the line: the
    /// geodesic distance to the goal on the current belief map (unknown cells free, walls
    /// inflated by the robot's radius), a distance field computed once per decision and read
    /// with bilinear interpolation ([`crate::NavPlanning`]). Default `None`: the paper's
    /// straight-line KL desirability.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geodesic: Option<GeodesicSettings>,
}

/// The geodesic desirability of [`NavSettings::geodesic`] (beyond the paper): the field of
/// [`appraise_gridworld::GoalDistance`] over the belief map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeodesicSettings {
    /// Clearance beyond the robot's radius that clear field cells keep from known walls (metres).
    pub margin: f64,
    /// Map cells per side of one field cell (1: the map's own; 4: 0.16 m at 25 cells/m).
    pub coarsen: usize,
    /// Cost per metre of cells nearer a wall than radius + margin, relative to clear ones (>= 1).
    pub band_cost: f64,
    /// How far (metres of field value) beyond the robot's own value the field is computed
    /// exactly (it must cover the predicted states of a decision); the rest holds a cap.
    pub reach: f64,
    /// Unknown cells within this distance (metres) of a known occupied cell count as occupied
    /// for the field: a seen wall is taken to go on into the unknown for that far, so the field
    /// does not route through the unseen corners and step faces between seen stretches of one
    /// wall (beyond freespace planning, which takes every unknown cell as free). Default 0: every
    /// unknown cell free.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub unknown_wall: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The frontier search of [`NavSettings::frontier`] (beyond the paper).
///
/// The cheapest way over known-free cells from the robot to the nearest frontier (a known-free
/// cell next to an unknown one, of a frontier cluster of at least `min_cluster_cells` cells) for
/// a disc of radius `robot.radius + clearance_margin`, keeping to the middle of doors and
/// corridors ([`appraise_gridworld::nearest_frontier_path`]); without one at that clearance the
/// search is repeated at the robot's radius alone. The way is handed to the controller as
/// states `spacing` metres apart ([`LidarPerception::way_to_information`](crate::LidarPerception)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontierSettings {
    /// Clearance beyond the robot's radius that the way keeps from known walls (metres).
    pub clearance_margin: f64,
    /// Cells nearer than this to a known wall (metres) cost more on the way.
    pub prefer: f64,
    /// How much more a cell at the clearance costs than one at `prefer` (a factor `1 +
    /// centring`).
    pub centring: f64,
    /// The smallest frontier cluster (cells) worth going to.
    pub min_cluster_cells: usize,
    /// The distance between the states of the way (metres).
    pub spacing: f64,
    /// Frontier cells within this distance (metres) of a position the robot has been at are
    /// given up as unobservable: the robot stood next to them and its lidar still did not reveal
    /// their unknown neighbour (in a map recorded from a robot's belief the simulator never
    /// reveals what that robot did not see; on a real robot, glass or a black surface). 0 (the
    /// default): every frontier counts
    /// ([`FrontierMap::without_frontiers_near`](appraise_gridworld::FrontierMap::without_frontiers_near)).
    #[serde(default)]
    pub unobservable_within: f64,
}

/// A settings field that is out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid setting `{field}`: {reason}")]
#[non_exhaustive]
pub struct SettingsError {
    /// The dotted field path.
    pub field: String,
    /// Why.
    pub reason: String,
}

fn err(field: impl Into<String>, reason: impl Into<String>) -> SettingsError {
    SettingsError {
        field: field.into(),
        reason: reason.into(),
    }
}

fn positive(field: &str, v: f64) -> Result<(), SettingsError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(err(
            field,
            format!("must be a finite number > 0, got {}", short_num(v)),
        ))
    }
}

fn at_most(field: &str, v: f64, max: f64) -> Result<(), SettingsError> {
    if v <= max {
        Ok(())
    } else {
        Err(err(
            field,
            format!("must be at most {max}, got {}", short_num(v)),
        ))
    }
}

/// The largest robot radius ([`RobotSettings::radius`]): 10 m (the paper's is 0.35 m; the
/// configuration space's work grows with the square of the radius in cells).
pub const MAX_ROBOT_RADIUS_M: f64 = 10.0;
/// The largest lidar range and goal radius: 100 m (the paper's range is 4 m).
pub const MAX_LENGTH_M: f64 = 100.0;
/// The smallest angle between beams ([`LidarSettings::resolution_deg`]): 0.01 degrees.
pub const MIN_RESOLUTION_DEG: f64 = 0.01;
/// The largest episode length ([`NavSettings::t_max`]): 1 000 000 decisions.
pub const MAX_T_MAX: usize = 1_000_000;
/// The largest number of sub-steps of a motion ([`NavSettings::substeps`]): 10 000.
pub const MAX_SUBSTEPS: usize = 10_000;
/// The largest smallest frontier cluster ([`FrontierSettings::min_cluster_cells`]): 1 000 000.
pub const MAX_CLUSTER_CELLS: usize = 1_000_000;

impl NavSettings {
    /// The paper's goal-seeking settings (docs/reference-notes.md "Experiment settings").
    pub fn paper_goal_seeking() -> Self {
        Self {
            appraisal: AppraisalParams::paper_goal_seeking(),
            planning: PlanningSettings {
                initial_3_sigma: 0.2,
                movement_3_sigma: 0.2,
                a_support: [2.0, 2.0],
            },
            svi: SviConfig::paper(),
            controller: ControllerSpec::AffectiveResponses(appraise_affect::ResponseConfig::paper()),
            lidar: LidarSettings {
                range: 4.0,
                resolution_deg: 1.0,
                sigma_hit: 0.1,
                p_hit: 0.99999,
                p_rand: 0.00001,
                information_hit_only: false,
                distance_to_cell_entry: false,
                wall_belief: 1.0,
                informative_beams: None,
                skip_free_space: true,
                truncate_constraint_beams: false,
                certain_constraint_readings: false,
                constraint_reach_sd: 9.0,
            },
            robot: RobotSettings {
                radius: 0.35,
                p_z_c_scale: 500.0,
                distance_buffer: 0.0,
            },
            goal_radius: 0.5,
            t_max: 400,
            explore_done_fraction: 0.95,
            substeps: 50,
            frontier: None,
            progress_memory_includes_current: false,
            safe_steps: false,
            stretch_steps: false,
            progress_reference_slice: false,
            geodesic: None,
        }
    }

    /// Check every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.appraisal
            .validate()
            .map_err(|e| err(format!("appraisal.{}", e.field), e.reason))?;
        self.svi.validate(2).map_err(|e| match e {
            appraise_svi::SviError::InvalidParameter { field, reason } => {
                err(format!("svi.{field}"), reason)
            }
            other => err("svi", other.to_string()),
        })?;
        if self.svi.epochs == 0 {
            // No inference: the plan would be the untrained guide's.
            return Err(err("svi.epochs", "must be at least 1"));
        }
        match &self.controller {
            ControllerSpec::AffectiveResponses(r) => {
                r.validate()
                    .map_err(|e| err("controller.affective_responses", e.to_string()))?;
                if r.backtracking_target == appraise_affect::BacktrackingTarget::Frontier
                    && self.frontier.is_none()
                {
                    return Err(err(
                        "controller.affective_responses.backtracking_target",
                        "\"frontier\" needs a `frontier` section in the settings (how the robot finds the way to the nearest frontier); without one it would run as \"reappraised\"",
                    ));
                }
            }
            ControllerSpec::ActiveKnowledgeSearch => {}
        }
        if let Some(g) = &self.geodesic {
            if !(g.margin.is_finite() && (0.0..=1.0).contains(&g.margin)) {
                return Err(err(
                    "geodesic.margin",
                    format!("must be in [0, 1] metres, got {}", g.margin),
                ));
            }
            if !(1..=16).contains(&g.coarsen) {
                return Err(err(
                    "geodesic.coarsen",
                    format!("must be in 1..=16, got {}", g.coarsen),
                ));
            }
            if !(g.band_cost.is_finite() && g.band_cost >= 1.0) {
                return Err(err(
                    "geodesic.band_cost",
                    format!("must be a finite number >= 1, got {}", g.band_cost),
                ));
            }
            positive("geodesic.reach", g.reach)?;
            if !(g.unknown_wall.is_finite() && (0.0..=2.0).contains(&g.unknown_wall)) {
                return Err(err(
                    "geodesic.unknown_wall",
                    format!("must be in [0, 2] metres, got {}", g.unknown_wall),
                ));
            }
        }
        positive("planning.initial_3_sigma", self.planning.initial_3_sigma)?;
        positive("planning.movement_3_sigma", self.planning.movement_3_sigma)?;
        positive("planning.a_support[0]", self.planning.a_support[0])?;
        positive("planning.a_support[1]", self.planning.a_support[1])?;
        positive("lidar.range", self.lidar.range)?;
        at_most("lidar.range", self.lidar.range, MAX_LENGTH_M)?;
        if !(MIN_RESOLUTION_DEG..=360.0).contains(&self.lidar.resolution_deg) {
            return Err(err(
                "lidar.resolution_deg",
                format!(
                    "must be in {MIN_RESOLUTION_DEG} ..= 360 degrees (at most 36 000 beams), got {}",
                    short_num(self.lidar.resolution_deg)
                ),
            ));
        }
        positive("lidar.sigma_hit", self.lidar.sigma_hit)?;
        positive("lidar.p_hit", self.lidar.p_hit)?;
        if self.lidar.p_hit > 1.0 {
            return Err(err("lidar.p_hit", "a probability: must be in (0, 1]"));
        }
        if !(0.0..=1.0).contains(&self.lidar.p_rand) {
            return Err(err("lidar.p_rand", "a probability: must be in [0, 1]"));
        }
        if !(self.lidar.constraint_reach_sd.is_finite() && self.lidar.constraint_reach_sd > 0.0) {
            return Err(err(
                "lidar.constraint_reach_sd",
                "must be a finite number > 0 (standard deviations sigma_hit)",
            ));
        }
        if !(self.lidar.wall_belief > 0.0 && self.lidar.wall_belief <= 1.0) {
            return Err(err("lidar.wall_belief", "must be in (0, 1]"));
        }
        if let Some(ib) = &self.lidar.informative_beams {
            if !(ib.reach.is_finite() && ib.reach >= 0.0) {
                return Err(err(
                    "lidar.informative_beams.reach",
                    "must be a finite number >= 0 (metres)",
                ));
            }
            if !(0.0..=1.0).contains(&ib.uniform_share) {
                return Err(err(
                    "lidar.informative_beams.uniform_share",
                    "must be in 0 ..= 1",
                ));
            }
        }
        positive("robot.radius", self.robot.radius)?;
        at_most("robot.radius", self.robot.radius, MAX_ROBOT_RADIUS_M)?;
        positive("robot.p_z_c_scale", self.robot.p_z_c_scale)?;
        if !(self.robot.distance_buffer.is_finite() && self.robot.distance_buffer >= 0.0) {
            return Err(err("robot.distance_buffer", "must be a finite number >= 0"));
        }
        positive("goal_radius", self.goal_radius)?;
        at_most("goal_radius", self.goal_radius, MAX_LENGTH_M)?;
        if self.t_max == 0 || self.t_max > MAX_T_MAX {
            return Err(err(
                "t_max",
                format!("must be in 1 ..= {MAX_T_MAX}, got {}", self.t_max),
            ));
        }
        if !(0.0..=1.0).contains(&self.explore_done_fraction) {
            return Err(err("explore_done_fraction", "must be in [0, 1]"));
        }
        if self.substeps == 0 || self.substeps > MAX_SUBSTEPS {
            return Err(err(
                "substeps",
                format!("must be in 1 ..= {MAX_SUBSTEPS}, got {}", self.substeps),
            ));
        }
        if self.stretch_steps && !self.safe_steps {
            return Err(err(
                "stretch_steps",
                "needs `safe_steps: true` (a stretched motion is only safe when it is cut to the known-free cells)",
            ));
        }
        if let Some(f) = &self.frontier {
            if !(f.clearance_margin.is_finite() && f.clearance_margin >= 0.0) {
                return Err(err(
                    "frontier.clearance_margin",
                    "must be a finite number >= 0",
                ));
            }
            positive("frontier.prefer", f.prefer)?;
            if !(f.centring.is_finite() && f.centring >= 0.0) {
                return Err(err("frontier.centring", "must be a finite number >= 0"));
            }
            if f.min_cluster_cells == 0 {
                return Err(err("frontier.min_cluster_cells", "must be at least 1"));
            }
            positive("frontier.spacing", f.spacing)?;
            at_most("frontier.spacing", f.spacing, MAX_LENGTH_M)?;
            at_most("frontier.prefer", f.prefer, MAX_LENGTH_M)?;
            at_most(
                "frontier.clearance_margin",
                f.clearance_margin,
                MAX_LENGTH_M,
            )?;
            if f.min_cluster_cells > MAX_CLUSTER_CELLS {
                return Err(err(
                    "frontier.min_cluster_cells",
                    format!("must be at most {MAX_CLUSTER_CELLS}"),
                ));
            }
            if !(f.unobservable_within.is_finite() && f.unobservable_within >= 0.0) {
                return Err(err(
                    "frontier.unobservable_within",
                    "must be a finite number >= 0",
                ));
            }
        }
        Ok(())
    }

    /// The simulator configuration these settings imply.
    pub fn world_config(&self) -> WorldConfig {
        WorldConfig {
            robot_radius: self.robot.radius,
            lidar_range: self.lidar.range,
            lidar_resolution_deg: self.lidar.resolution_deg,
            substeps: self.substeps,
            goal_radius: self.goal_radius,
            max_steps: self.t_max,
            explore_done_fraction: self.explore_done_fraction,
        }
    }

    /// The beam model.
    pub fn range_likelihood(&self) -> RangeLikelihood {
        RangeLikelihood {
            range: self.lidar.range,
            sigma_hit: self.lidar.sigma_hit,
            p_hit: self.lidar.p_hit,
            p_rand: self.lidar.p_rand,
        }
    }

    /// The constraint indicator.
    pub fn indicator(&self) -> LogisticIndicator {
        LogisticIndicator {
            scale: self.robot.p_z_c_scale,
            d_min: self.robot.radius + self.distance_buffer(),
        }
    }

    fn distance_buffer(&self) -> f64 {
        self.robot.distance_buffer
    }

    /// The frontier search of [`NavSettings::frontier`], if on: the clearances (with the
    /// robot's radius) and the spacing of the way's states.
    pub fn frontier_search(&self) -> Option<FrontierWay> {
        self.frontier.as_ref().map(|f| FrontierWay {
            search: FrontierSearch {
                clearance: self.robot.radius + f.clearance_margin,
                prefer: f.prefer,
                centring: f.centring,
                min_cluster_cells: f.min_cluster_cells,
                lookahead: f.spacing,
            },
            fallback_clearance: self.robot.radius,
            spacing: f.spacing,
            unobservable_within: f.unobservable_within,
        })
    }

    /// The reference-code readings of the lidar ([`LidarSettings`], Corrections 2, 6 and 11).
    pub fn beam_reading(&self) -> BeamReading {
        BeamReading {
            information_hit_only: self.lidar.information_hit_only,
            distance_to_cell_entry: self.lidar.distance_to_cell_entry,
            wall_belief: self.lidar.wall_belief,
            constraint_reach: self
                .lidar
                .truncate_constraint_beams
                .then(|| self.constraint_reach()),
            certain_constraint_readings: self.lidar.certain_constraint_readings,
        }
    }

    /// How far a constraint's map sample must look: `d_min + 37 / P_z_C_scale + k σ_hit`, `k`
    /// being `lidar.constraint_reach_sd` (9 by default).
    /// `σ(P_z_C_scale · (r − d_min))` rounds to exactly 1 once `r − d_min > 36.8 / P_z_C_scale`,
    /// and a hit reading `d + σ_hit ε` falls below that from a distance `d` past the reach only
    /// when `ε < −k` (probability `Φ(−k)`: 1e-19 at 9, 1e-9 at 6); a random reading does not
    /// depend on `d`.
    pub fn constraint_reach(&self) -> f64 {
        let i = self.indicator();
        i.d_min + 37.0 / i.scale + self.lidar.constraint_reach_sd * self.lidar.sigma_hit
    }

    /// Number of lidar beams.
    pub fn beams(&self) -> usize {
        ((360.0 / self.lidar.resolution_deg).round() as usize).max(1)
    }
}
