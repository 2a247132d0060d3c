//! # appraise-example-heading: a unicycle behind a U-shaped wall
//!
//! A downstream crate written against the public API alone (`appraise_affect::prelude`, with the
//! planar examples' shared `appraise_example_support`): a unicycle robot with state `z_s = (x, y, θ)` (position in
//! metres, heading wrapped into `[−π, π)`) and actions speed and turn rate starts inside a U of
//! walls, facing the goal that lies behind the U's bottom: driving at the goal ends against the
//! wall, a local minimum.
//!
//! What it shows:
//!
//! * **a state with coordinates of two kinds**: metres and an angle. The heading's unit in the
//!   [`StateSpace`] (`1/w_θ`, [`HeadingWorld::heading_unit`]) says how many radians count as much
//!   as a metre. With the controller's distances on the goal coordinates
//!   ([`Metric::GoalCoordinates`]: state tree, path shortcuts, sighted backtracking, the spread
//!   rule) and the goal, backtracking targets and progress on the position, the reach rate does
//!   not hinge on that unit (the test `reach_rate_does_not_hinge_on_the_heading_unit`);
//! * **a goal on part of the state**: [`PlanningModel::goal_coordinates`] is `(x, y, 0)` and
//!   [`PlanningModel::goal_space`] ignores the third coordinate;
//! * **no A3 stall**: [`ResponseConfig::consume_within_spread`] drops the backtracking states at
//!   the robot's feet;
//! * **reusable perception**: [`RangePerception`] is the planar range beams of
//!   `appraise_example_support` read at the position through [`Projected`] (no copy for a state
//!   with a heading), and the walls' clearance is the signed distance
//!   `appraise_idiom::sdf::Segments`;
//! * **the generic agent loop**: [`HeadingWorld`] is an [`Environment`]; [`run`] is
//!   [`run_agent`].
//!
//! ```
//! use appraise_example_heading::{HeadingWorld, Layout};
//! use appraise_affect::prelude::*;
//!
//! let world = HeadingWorld::new(Layout::default(), 1.0);
//! let m = world.planning();
//! // The goal coordinates are the position; the heading does not count in the goal space.
//! let y = m.goal_coordinates(&Vector3::new(1.0, 2.0, 3.0));
//! assert_eq!(y, Vector3::new(1.0, 2.0, 0.0));
//! assert_eq!(m.goal_space().dimension(), 2);
//! ```
#![deny(missing_docs)]

use appraise_affect::Metric;
use appraise_affect::prelude::*;
use appraise_example_support::{DistanceField, RangeBeams, beam_direction};
use appraise_idiom::sdf::{Segments, SignedDistance};

/// The decision budget of a run in the example and the 20-seed tests.
pub const MAX_STEPS: usize = 300;
/// The largest speed, metres per decision (forwards or backwards).
pub const MAX_SPEED: f64 = 1.0;
/// The largest turn, radians per decision.
pub const MAX_TURN: f64 = 1.5;
/// `s_0 = s_m` of the current state's position and of its motion, metres.
pub const STATE_SD: f64 = 0.2 / 3.0;
/// The standard deviation of the heading in the current state and of its motion noise,
/// radians, whatever the heading's unit ([`IsoGaussian::with_coordinate_sd`]).
pub const HEADING_SD: f64 = 0.1 / 3.0;
/// `σ_d`: the paper's 10 leaves a goal 4 m away almost without desirability.
pub const DESIRABILITY_SCALE: f64 = 10.0;
/// The range of the sensor that maps the plane, metres.
pub const SENSING_RANGE: f64 = 4.0;

/// The walls and the task.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Wall segments `[x0, y0, x1, y1]`.
    pub walls: Vec<[f64; 4]>,
    /// The robot's radius, metres.
    pub radius: f64,
    /// The start `(x, y, θ)`.
    pub start: [f64; 3],
    /// The goal position.
    pub goal: [f64; 2],
    /// The goal is reached within this distance.
    pub goal_radius: f64,
}

impl Default for Layout {
    /// A U open towards −x: its bottom at x = 3 from y = −2.5 to 2.5, its sides from x = −1 to
    /// 3; the robot of radius 0.35 m inside at the origin facing +x, the goal at (6, 0) behind
    /// the bottom.
    fn default() -> Self {
        Self {
            walls: vec![
                [3.0, -2.5, 3.0, 2.5],
                [-1.0, 2.5, 3.0, 2.5],
                [-1.0, -2.5, 3.0, -2.5],
            ],
            radius: 0.35,
            start: [0.0, 0.0, 0.0],
            goal: [6.0, 0.0],
            goal_radius: 0.5,
        }
    }
}

impl Layout {
    /// The distance of point `p` to the nearest wall.
    pub fn clearance(&self, p: [f64; 2]) -> f64 {
        Segments(self.walls.clone()).signed_distance(&Vector2::from(p))
    }

    /// The distance along the ray from `o` in unit direction `d` to the first wall, if any.
    pub fn ray(&self, o: [f64; 2], d: [f64; 2]) -> Option<f64> {
        self.walls
            .iter()
            .filter_map(|w| ray_segment(o, d, [w[0], w[1]], [w[2], w[3]]))
            .min_by(f64::total_cmp)
    }
}

fn ray_segment(o: [f64; 2], d: [f64; 2], a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    let e = [b[0] - a[0], b[1] - a[1]];
    let den = d[0] * e[1] - d[1] * e[0];
    if den.abs() < 1e-12 {
        return None;
    }
    let w = [a[0] - o[0], a[1] - o[1]];
    let t = (w[0] * e[1] - w[1] * e[0]) / den;
    let s = (w[0] * d[1] - w[1] * d[0]) / den;
    (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
}

/// The state space of the unicycle: metres, metres, and the heading in units of `heading_unit`
/// radians, wrapped.
pub fn state_space(heading_unit: f64) -> StateSpace<3> {
    StateSpace::euclidean()
        .with_unit(2, heading_unit)
        .with_angle(2)
}

/// The goal space: the position in metres, the heading ignored.
pub fn goal_space() -> StateSpace<3> {
    StateSpace::euclidean().ignoring(2)
}

/// The planning model: `p(z_s^t) = N((x, y, θ), s_0²)` on [`state_space`], speed
/// `v = v_max (2 z_a0 − 1)` and turn `ω = ω_max (2 z_a1 − 1)`, the unicycle step
/// `θ' = θ + ω`, `(x', y') = (x, y) + v (cos, sin)(θ + ω/2)`, plus noise `s_m` on the position
/// and [`HEADING_SD`] on the heading; the position as goal coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct UnicycleModel {
    /// The current state.
    pub state: [f64; 3],
    /// The heading's unit, radians.
    pub heading_unit: f64,
    /// `s_0`.
    pub initial_sd: f64,
    /// `s_m`.
    pub movement_sd: f64,
    /// The way to the goal around the walls known so far, if the goal's desirability measures
    /// it ([`HeadingWorld::geodesic`]): [`PlanningModel::goal_distance`].
    pub goal_field: Option<std::sync::Arc<DistanceField>>,
}

impl UnicycleModel {
    fn sds(&self) -> [f64; 3] {
        let s = self.movement_sd;
        [s, s, HEADING_SD]
    }

    fn mean_step<S: Scalar>(&self, p: &SVector<S, 3>, z_a: &SVector<S, 2>) -> SVector<S, 3> {
        let a = self.transform(z_a);
        let mid = p[2] + a[1] * S::from(0.5);
        SVector::<S, 3>::new(
            p[0] + a[0] * mid.cos(),
            p[1] + a[0] * mid.sin(),
            p[2] + a[1],
        )
    }
}

impl PlanningModel<3, 2> for UnicycleModel {
    fn current_state(&self) -> IsoGaussian<3> {
        let s = self.initial_sd;
        IsoGaussian::new(Vector3::from(self.state), s)
            .in_space(state_space(self.heading_unit))
            .with_coordinate_sd(Vector3::new(s, s, HEADING_SD))
    }

    /// Progress compares positions: a remembered state constrains where the robot was, not
    /// where it faced (turning in place is no progress).
    fn remembered_state(&self, state: &SVector<f64, 3>) -> IsoGaussian<3> {
        IsoGaussian::new(*state, self.initial_sd).in_space(goal_space())
    }

    fn transform<S: Scalar>(&self, z_a: &SVector<S, 2>) -> SVector<S, 2> {
        SVector::<S, 2>::new(
            (z_a[0] * S::from(2.0) - S::one()) * S::from(MAX_SPEED),
            (z_a[1] * S::from(2.0) - S::one()) * S::from(MAX_TURN),
        )
    }

    fn transition<S: Scalar>(
        &self,
        previous: &SVector<S, 3>,
        z_a: &SVector<S, 2>,
        eps: &SVector<f64, 3>,
    ) -> SVector<S, 3> {
        let m = self.mean_step(previous, z_a);
        let sd = self.sds();
        let next = SVector::<S, 3>::from_fn(|i, _| m[i] + S::from(sd[i] * eps[i]));
        state_space(self.heading_unit).wrap(&next)
    }

    fn transition_log_prob<S: Scalar>(
        &self,
        z: &SVector<S, 3>,
        previous: &SVector<S, 3>,
        z_a: &SVector<S, 2>,
    ) -> S {
        let d = state_space(self.heading_unit).difference(z, &self.mean_step(previous, z_a));
        let sd = self.sds();
        let mut lp = S::zero();
        for i in 0..3 {
            let u = d[i] * S::from(1.0 / sd[i]);
            lp -= u * u * S::from(0.5);
            lp -= S::from((sd[i] * (2.0 * std::f64::consts::PI).sqrt()).ln());
        }
        lp
    }

    /// The position; the heading's slot is 0 (ignored by [`goal_space`]).
    fn goal_coordinates<S: Scalar>(&self, z: &SVector<S, 3>) -> SVector<S, 3> {
        SVector::<S, 3>::new(z[0], z[1], S::zero())
    }

    fn goal_space(&self) -> StateSpace<3> {
        goal_space()
    }

    /// The way to the goal around the known walls at the position, with
    /// [`HeadingWorld::geodesic`] (else none: the paper's desirability).
    fn goal_distance<S: Scalar>(&self, z: &SVector<S, 3>) -> Option<S> {
        self.goal_field.as_ref().map(|f| f.at([z[0], z[1]]))
    }
}

/// The robot's long-term memory of the plane: an occupancy belief (the planar examples' shared
/// [`BeliefMap`]), filled in by its range sensor.
pub use appraise_example_support::BeliefMap;

/// The perception model of the unicycle: range beams from its position over the belief map
/// (the planar examples' shared [`RangeBeams`], a 360° sensor, so the heading does not change what
/// it sees), read at the position `(x, y)` of the state `(x, y, θ)` through [`Projected`] with the
/// [`Leading`] projection.
pub type RangePerception<'m> = Projected<RangeBeams<'m>, Leading>;

/// The unicycle's [`RangePerception`]: 36 beams of [`SENSING_RANGE`]; keep `radius + 0.05` m
/// clear.
pub fn range_perception(map: &BeliefMap, radius: f64) -> RangePerception<'_> {
    Projected::new(
        RangeBeams::new(
            map,
            36,
            RangeLikelihood {
                range: SENSING_RANGE,
                sigma_hit: 0.1,
                p_hit: 0.999,
                p_rand: 0.001,
            },
            LogisticIndicator {
                scale: 100.0,
                d_min: radius + 0.05,
            },
        ),
        Leading,
    )
}

/// The simulated unicycle: the true walls, the belief map its sensor fills in, collisions.
#[derive(Clone, Debug, PartialEq)]
pub struct HeadingWorld {
    /// The walls and the task.
    pub layout: Layout,
    /// The heading's unit in the state space, radians.
    pub heading_unit: f64,
    /// The current state `(x, y, θ)`.
    pub state: [f64; 3],
    /// The belief map.
    pub map: BeliefMap,
    /// Sensing beams when mapping.
    pub sensing_beams: usize,
    /// Steps whose motion was stopped by a wall.
    pub collisions: usize,
    /// Beyond the paper: the goal's desirability measures the way to the goal around the walls
    /// known so far ([`DistanceField`], keeping the robot's radius plus 0.1 m from them), not the
    /// straight line (default `false`).
    pub geodesic: bool,
}

impl HeadingWorld {
    /// The robot at `layout.start`, the plane unknown but for what the first sensing shows.
    pub fn new(layout: Layout, heading_unit: f64) -> Self {
        let mut w = Self {
            state: layout.start,
            layout,
            heading_unit,
            map: BeliefMap::unknown([-6.0, -7.5], 100, 0.15),
            sensing_beams: 90,
            collisions: 0,
            geodesic: false,
        };
        w.reset();
        w
    }

    /// Gymnasium-like reset: back to the start, the map forgotten, then sensed once.
    pub fn reset(&mut self) {
        self.state = self.layout.start;
        self.map = self.map.forgotten();
        self.collisions = 0;
        self.sense();
    }

    /// Cast the true beams from the robot: cells before a hit become free, the hit cell
    /// occupied.
    pub fn sense(&mut self) {
        let o = [self.state[0], self.state[1]];
        for k in 0..self.sensing_beams {
            let a = beam_direction(k, self.sensing_beams);
            let dir = [a.cos(), a.sin()];
            let hit = self.layout.ray(o, dir).filter(|&t| t <= SENSING_RANGE);
            self.map.record_ray(o, dir, hit, SENSING_RANGE);
        }
    }

    /// Whether the robot is within `goal_radius` of the goal.
    pub fn at_goal(&self) -> bool {
        let g = self.layout.goal;
        (self.state[0] - g[0]).hypot(self.state[1] - g[1]) < self.layout.goal_radius
    }
}

impl Environment<3, 2> for HeadingWorld {
    type Planning = UnicycleModel;
    type Perception<'a> = RangePerception<'a>;

    fn planning(&self) -> UnicycleModel {
        UnicycleModel {
            state: self.state,
            heading_unit: self.heading_unit,
            initial_sd: STATE_SD,
            movement_sd: STATE_SD,
            goal_field: self.geodesic.then(|| {
                std::sync::Arc::new(DistanceField::to_goal(
                    &self.map,
                    self.layout.goal,
                    self.layout.radius + 0.1,
                ))
            }),
        }
    }

    fn perception(&self) -> RangePerception<'_> {
        range_perception(&self.map, self.layout.radius)
    }

    /// The goal position, on the goal coordinates (in [`goal_space`]).
    fn goal(&self) -> Option<IsoGaussian<3>> {
        let g = self.layout.goal;
        Some(
            IsoGaussian::new(Vector3::new(g[0], g[1], 0.0), self.layout.goal_radius / 3.0)
                .in_space(goal_space()),
        )
    }

    fn reached_goal(&self) -> bool {
        self.at_goal()
    }

    /// [`HeadingWorld::reset`] (the world has no randomness of its own).
    fn reset(&mut self, _seed: u64) {
        HeadingWorld::reset(self)
    }

    /// Drive by `action = (v, ω)` (clamped) in ten sub-steps of the unicycle; a sub-step that
    /// would touch a wall stops the motion there.
    fn step(&mut self, action: &Vector2<f64>) -> StepResult {
        let v = action[0].clamp(-MAX_SPEED, MAX_SPEED);
        let w = action[1].clamp(-MAX_TURN, MAX_TURN);
        let space = state_space(self.heading_unit);
        let mut collided = false;
        for _ in 0..10 {
            let [x, y, th] = self.state;
            let mid = th + 0.05 * w;
            let next = [x + 0.1 * v * mid.cos(), y + 0.1 * v * mid.sin()];
            if self.layout.clearance(next) < self.layout.radius {
                collided = true;
                break;
            }
            let th = space.wrap_coordinate(2, th + 0.1 * w);
            self.state = [next[0], next[1], th];
        }
        self.collisions += usize::from(collided);
        self.sense();
        let reached = self.at_goal();
        StepResult {
            collided,
            reached_goal: reached,
            terminated: reached,
            truncated: false,
        }
    }
}

/// The response thresholds of the unicycle: the paper's, with the distances on the goal
/// coordinates ([`Metric::GoalCoordinates`]) and the backtracking states within three spreads
/// of the robot consumed ([`ResponseConfig::consume_within_spread`]).
pub fn response_config() -> ResponseConfig {
    ResponseConfig {
        metric: Metric::GoalCoordinates,
        consume_within_spread: Some(3.0),
        ..ResponseConfig::paper()
    }
}

/// The affective-response controller of the unicycle with `config`: the goal and the
/// backtracking targets on the position.
pub fn controller_with(config: ResponseConfig) -> Result<AffectiveController<3>, AgentError> {
    Ok(
        AffectiveController::new(config)?.with_proposal(PaperProposal {
            goal_on_goal_coordinates: true,
            backtracking_on_goal_coordinates: true,
        }),
    )
}

/// The agent's parameters: the paper's appraisal and SVI parameters with the constraint also
/// checked at two points between predicted states, `σ_d` = [`DESIRABILITY_SCALE`], at most
/// `max_steps` decisions.
pub fn agent_config(max_steps: usize) -> AgentConfig {
    appraise_example_support::agent_config(DESIRABILITY_SCALE, max_steps)
}

/// The outcome of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct HeadingRun {
    /// The seed.
    pub seed: u64,
    /// Whether the robot reached the goal.
    pub reached_goal: bool,
    /// Decisions taken.
    pub decisions: usize,
    /// Steps stopped by a wall.
    pub collisions: usize,
    /// The states visited, the start first.
    pub states: Vec<[f64; 3]>,
    /// Decisions whose action was A3's fallback to ConstraintAvoidance.
    pub a3_fallbacks: usize,
}

/// One run with the heading in units of `heading_unit` radians, seed `seed`, at most
/// `max_steps` decisions, under `config`.
pub fn run_with(
    layout: &Layout,
    heading_unit: f64,
    config: ResponseConfig,
    seed: u64,
    max_steps: usize,
) -> Result<HeadingRun, AgentError> {
    run_in(
        HeadingWorld::new(layout.clone(), heading_unit),
        config,
        seed,
        max_steps,
    )
}

/// One run of `world` (its layout, heading unit and options; reset to the start first), seed
/// `seed`, at most `max_steps` decisions, under `config`.
pub fn run_in(
    mut world: HeadingWorld,
    config: ResponseConfig,
    seed: u64,
    max_steps: usize,
) -> Result<HeadingRun, AgentError> {
    world.reset();
    let mut ctrl = controller_with(config)?;
    let mut states = vec![world.state];
    let mut a3_fallbacks = 0;
    let out = run_agent(
        &mut world,
        &mut ctrl,
        &agent_config(max_steps),
        seed,
        |w, s| {
            states.push(w.state);
            let r = &s.decision.record;
            a3_fallbacks += usize::from(r.fallback && r.algorithms.last() == Some(&Algorithm::A3));
        },
    )?;
    Ok(HeadingRun {
        seed,
        reached_goal: out.reached_goal,
        decisions: out.steps,
        collisions: out.collisions,
        states,
        a3_fallbacks,
    })
}

/// [`run_with`] the default [`Layout`] and [`response_config`].
pub fn run(heading_unit: f64, seed: u64, max_steps: usize) -> Result<HeadingRun, AgentError> {
    run_with(
        &Layout::default(),
        heading_unit,
        response_config(),
        seed,
        max_steps,
    )
}
