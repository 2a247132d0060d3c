//! # appraise-example-arm: a planar 2-link arm behind an obstacle
//!
//! A downstream crate written against the public API alone (`appraise_affect::prelude`): a
//! planar arm with two revolute joints whose end effector must reach a point behind a circular
//! obstacle. What it exercises beyond the point robot of the paper:
//!
//! * **a state space that is not Euclidean metres**: the state `z_s = (θ1, θ2)` is two joint
//!   angles, wrapped into `[−π, π)` ([`StateSpace::with_angle`]); θ = π and −π are the same
//!   state for progress, backtracking and the transition;
//! * **a goal on a function of the state**: the goal constrains the end-effector position
//!   `g(θ) = (l1 cos θ1 + l2 cos(θ1+θ2), l1 sin θ1 + l2 sin(θ1+θ2))`
//!   ([`PlanningModel::goal_coordinates`], [`PaperProposal::goal_on_goal_coordinates`]);
//! * **constraints of two kinds**: range readings from five points along the forearm towards a
//!   belief map of the workspace (the obstacle is discovered as the arm moves), and the elbow's
//!   joint limit `|θ2| ≤ θ2,max`, both through one [`PerceptionModel`];
//! * **the generic agent loop**: [`ArmWorld`] is an [`Environment`]; [`run`] is
//!   [`run_agent`] with the affective-response controller.
//!
//! The goal is placed so that the straight joint-space path from the start to the goal's
//! elbow-down configuration sweeps the forearm through the obstacle ([`straight_path_collides`]):
//! pulling the end effector straight at the goal ends against the obstacle, a local minimum.
//!
//! ```
//! use appraise_example_arm::{ArmWorld, Layout};
//! use appraise_affect::prelude::*;
//!
//! let world = ArmWorld::new(Layout::default());
//! // Two wrapped angles: −π + 0.1 and π − 0.1 are 0.2 rad apart.
//! let space = world.planning().current_state().space;
//! let d = space.distance(&Vector2::new(-3.04159, 0.0), &Vector2::new(3.04159, 0.0));
//! assert!((d - 0.2).abs() < 1e-4);
//! ```
#![deny(missing_docs)]

use appraise_affect::prelude::*;
use appraise_example_support::beam_direction;
use appraise_idiom::sample_distinct_indices;
use appraise_idiom::sdf::segment_distance;

/// The decision budget of a run in the example and the 20-seed test.
pub const MAX_STEPS: usize = 400;
/// The largest joint step per decision, radians.
pub const MAX_STEP: f64 = 0.3;
/// The spread `s_0 = s_m` of the current state and of the motion, radians.
pub const STATE_SD: f64 = 0.015;
/// `σ_d` of the arm: the paper's 10 leaves a goal 2 m away almost without desirability.
pub const DESIRABILITY_SCALE: f64 = 3.0;
/// The range of the sensors that map the workspace, metres.
pub const SENSING_RANGE: f64 = 1.0;

/// The geometry of the arm and its workspace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Upper-arm length `l1` (base to elbow), metres.
    pub l1: f64,
    /// Forearm length `l2` (elbow to end effector), metres.
    pub l2: f64,
    /// The elbow's joint limit `θ2,max` (`|θ2| ≤ θ2,max`), radians.
    pub elbow_limit: f64,
    /// The obstacle's centre.
    pub obstacle: [f64; 2],
    /// The obstacle's radius.
    pub obstacle_radius: f64,
    /// The start configuration `(θ1, θ2)`.
    pub start: [f64; 2],
    /// The end-effector goal.
    pub goal: [f64; 2],
    /// The goal is reached within this distance of the end effector.
    pub goal_radius: f64,
}

impl Default for Layout {
    /// Upper arm and forearm of 1 m, the elbow limited to ±2.6 rad, the arm pointing straight
    /// up; an obstacle of radius 0.4 m at 45°, 1.75 m from the base (out of the upper arm's
    /// reach); the goal 1.8 m out at 10°, behind it.
    fn default() -> Self {
        let at = |r: f64, deg: f64| [r * deg.to_radians().cos(), r * deg.to_radians().sin()];
        Self {
            l1: 1.0,
            l2: 1.0,
            elbow_limit: 2.6,
            obstacle: at(1.75, 45.0),
            obstacle_radius: 0.4,
            start: [std::f64::consts::FRAC_PI_2, 0.0],
            goal: at(1.8, 10.0),
            goal_radius: 0.12,
        }
    }
}

impl Layout {
    /// The elbow and end-effector positions of configuration `theta`.
    pub fn forward<S: Scalar>(&self, theta: &SVector<S, 2>) -> ([S; 2], [S; 2]) {
        let (t1, t12) = (theta[0], theta[0] + theta[1]);
        let elbow = [t1.cos() * S::from(self.l1), t1.sin() * S::from(self.l1)];
        let ee = [
            elbow[0] + t12.cos() * S::from(self.l2),
            elbow[1] + t12.sin() * S::from(self.l2),
        ];
        (elbow, ee)
    }

    /// The point a fraction `f` along the forearm (0: elbow, 1: end effector).
    pub fn forearm_point<S: Scalar>(&self, theta: &SVector<S, 2>, f: f64) -> [S; 2] {
        let (e, h) = self.forward(theta);
        [
            e[0] + (h[0] - e[0]) * S::from(f),
            e[1] + (h[1] - e[1]) * S::from(f),
        ]
    }

    /// The clearance of the arm at `theta` from the obstacle: the smallest distance of either
    /// link to the circle (negative inside).
    pub fn clearance(&self, theta: &SVector<f64, 2>) -> f64 {
        let (e, h) = self.forward(theta);
        let c = self.obstacle;
        segment_distance([0.0, 0.0], e, c).min(segment_distance(e, h, c)) - self.obstacle_radius
    }

    /// The elbow-down configuration `(θ1, θ2)`, `θ2 ≤ 0`, putting the end effector at `p`
    /// (`None` out of reach).
    pub fn inverse(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let r2 = p[0] * p[0] + p[1] * p[1];
        let c2 = (r2 - self.l1 * self.l1 - self.l2 * self.l2) / (2.0 * self.l1 * self.l2);
        if !(-1.0..=1.0).contains(&c2) {
            return None;
        }
        let t2 = -c2.acos();
        let t1 = p[1].atan2(p[0]) - (self.l2 * t2.sin()).atan2(self.l1 + self.l2 * t2.cos());
        Some([wrap(t1), t2])
    }
}

/// `x` wrapped into `[−π, π)`.
pub fn wrap(x: f64) -> f64 {
    StateSpace::<1>::euclidean()
        .with_angle(0)
        .wrap_coordinate(0, x)
}

/// Whether the straight joint-space path from the start to the goal's elbow-down configuration
/// (along the wrapped difference) brings the arm into the obstacle.
pub fn straight_path_collides(layout: &Layout) -> bool {
    let Some(goal) = layout.inverse(layout.goal) else {
        return false;
    };
    let space = joint_space();
    let (a, b) = (Vector2::from(layout.start), Vector2::from(goal));
    (0..=200).any(|k| layout.clearance(&space.step_towards(&a, &b, k as f64 / 200.0)) < 0.0)
}

/// The state space of the arm: two angles in radians, wrapped.
pub fn joint_space() -> StateSpace<2> {
    StateSpace::euclidean().with_angle(0).with_angle(1)
}

/// How the arm measures its joint angles: the unit of `θ1` in the joint space and whether the
/// measures that do not hinge on it are used (issue 36's question: does the reach rate hinge on
/// a coordinate's unit?). The default is the shipped arm: radians, the paper's measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    /// `θ1` counts in units of this many radians in the [`StateSpace`] (its weight is
    /// `1 / theta1`; 1: radians).
    pub theta1: f64,
    /// The unit-free measures: each joint's spread in radians
    /// ([`IsoGaussian::with_coordinate_sd`]), the end effector's metres as the goal space
    /// ([`PlanningModel::goal_space`]), and the controller's distances on the end effector
    /// ([`Metric::GoalCoordinates`](appraise_affect::Metric::GoalCoordinates)) with the spread
    /// rule ([`ResponseConfig::consume_within_spread`] 3).
    pub unit_free: bool,
}

impl Default for Units {
    fn default() -> Self {
        Self {
            theta1: 1.0,
            unit_free: false,
        }
    }
}

impl Units {
    /// The joint space with `θ1` in its unit ([`joint_space`] for radians).
    pub fn space(&self) -> StateSpace<2> {
        if self.theta1 == 1.0 {
            joint_space()
        } else {
            joint_space().with_unit(0, self.theta1)
        }
    }
}

/// The planning model: `p(z_s^t) = N(θ, s_0²)` on the wrapped joint space, joint velocity steps
/// `a = max_step (2 z_a − 1)` per joint, `z_s^τ = wrap(z_s^{τ−1} + a + s_m ε)`, and the
/// end effector as goal coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmModel {
    /// The geometry.
    pub layout: Layout,
    /// The current configuration.
    pub theta: [f64; 2],
    /// `s_0`, radians.
    pub initial_sd: f64,
    /// `s_m`, radians.
    pub movement_sd: f64,
    /// The largest joint step per decision, radians.
    pub max_step: f64,
    /// How the joint angles are measured (the transition is in radians whatever the unit).
    pub units: Units,
}

impl PlanningModel<2, 2> for ArmModel {
    fn current_state(&self) -> IsoGaussian<2> {
        let state = IsoGaussian::new(Vector2::from(self.theta), self.initial_sd)
            .in_space(self.units.space());
        if self.units.unit_free {
            state.with_coordinate_sd(Vector2::new(self.initial_sd, self.initial_sd))
        } else {
            state
        }
    }

    /// The end effector's metres with the unit-free measures, else the joint space (the
    /// default: the current state's space).
    fn goal_space(&self) -> StateSpace<2> {
        if self.units.unit_free {
            StateSpace::euclidean()
        } else {
            self.current_state().space
        }
    }

    fn transform<S: Scalar>(&self, z_a: &SVector<S, 2>) -> SVector<S, 2> {
        z_a.map(|z| (z * S::from(2.0) - S::one()) * S::from(self.max_step))
    }

    fn transition<S: Scalar>(
        &self,
        previous: &SVector<S, 2>,
        z_a: &SVector<S, 2>,
        eps: &SVector<f64, 2>,
    ) -> SVector<S, 2> {
        let a = self.transform(z_a);
        let next = SVector::<S, 2>::from_fn(|i, _| {
            previous[i] + a[i] + S::from(self.movement_sd * eps[i])
        });
        joint_space().wrap(&next)
    }

    fn transition_log_prob<S: Scalar>(
        &self,
        z: &SVector<S, 2>,
        previous: &SVector<S, 2>,
        z_a: &SVector<S, 2>,
    ) -> S {
        let space = joint_space();
        let d = space.difference(z, &(previous + self.transform(z_a)));
        let inv = 1.0 / (self.movement_sd * self.movement_sd);
        S::from(-(2.0 * std::f64::consts::PI * self.movement_sd * self.movement_sd).ln())
            - (d[0] * d[0] + d[1] * d[1]) * S::from(0.5 * inv)
    }

    /// The end-effector position.
    fn goal_coordinates<S: Scalar>(&self, z: &SVector<S, 2>) -> SVector<S, 2> {
        let (_, ee) = self.layout.forward(z);
        SVector::<S, 2>::new(ee[0], ee[1])
    }
}

/// The arm's long-term memory of its workspace: an occupancy belief (the planar examples' shared
/// [`BeliefMap`]), filled in by the range sensors.
pub use appraise_example_support::BeliefMap;

/// One perception context.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ArmContext {
    /// A range beam from forearm point `point` (see [`ArmPerception::points`]) in direction
    /// `direction` (see [`ArmPerception::directions`]), fixed in the workspace.
    Beam {
        /// Which forearm point.
        point: u8,
        /// Which direction.
        direction: u8,
    },
    /// The elbow's joint limit.
    ElbowLimit,
}

/// The arm's perception model: range beams from points along the forearm over the belief map,
/// and the elbow's joint limit as a second kind of constraint reading.
#[derive(Clone, Debug)]
pub struct ArmPerception<'m> {
    /// The geometry.
    pub layout: Layout,
    /// The belief map.
    pub map: &'m BeliefMap,
    /// Fractions along the forearm the beams start from.
    pub points: Vec<f64>,
    /// Beam directions, radians.
    pub directions: Vec<f64>,
    /// The beam model.
    pub likelihood: RangeLikelihood,
    /// The constraint indicator `I_c` (also of the joint-limit margin).
    pub indicator: LogisticIndicator,
    /// Metres of constraint reading per radian of joint-limit margin.
    pub limit_scale: f64,
}

impl<'m> ArmPerception<'m> {
    /// Five forearm points, twelve directions, 1 m beams; keep 0.12 m clear.
    pub fn new(layout: Layout, map: &'m BeliefMap) -> Self {
        Self {
            layout,
            map,
            points: vec![0.0, 0.25, 0.5, 0.75, 1.0],
            directions: (0..12).map(|k| beam_direction(k, 12)).collect(),
            likelihood: RangeLikelihood {
                range: 1.0,
                sigma_hit: 0.03,
                p_hit: 0.999,
                p_rand: 0.001,
            },
            indicator: LogisticIndicator {
                scale: 100.0,
                d_min: 0.12,
            },
            limit_scale: 0.5,
        }
    }

    fn beams(&self) -> usize {
        self.points.len() * self.directions.len()
    }

    fn beam(&self, k: usize) -> ArmContext {
        ArmContext::Beam {
            point: (k / self.directions.len()) as u8,
            direction: (k % self.directions.len()) as u8,
        }
    }

    fn origin<S: Scalar>(&self, point: u8, z: &SVector<S, 2>) -> [S; 2] {
        self.layout.forearm_point(z, self.points[point as usize])
    }

    fn distance<S: Scalar>(
        &self,
        ctx: &ArmContext,
        memory: &Option<[f64; 2]>,
        z: &SVector<S, 2>,
    ) -> S {
        match (ctx, memory) {
            (ArmContext::ElbowLimit, _) => {
                let lim = S::from(self.layout.elbow_limit);
                let margin = if z[1].value() >= 0.0 {
                    lim - z[1]
                } else {
                    lim + z[1]
                };
                margin * S::from(self.limit_scale)
            }
            (ArmContext::Beam { point, .. }, Some(h)) => {
                let o = self.origin(*point, z);
                let (dx, dy) = (o[0] - S::from(h[0]), o[1] - S::from(h[1]));
                let d2 = dx * dx + dy * dy;
                if d2.value() > 1e-18 {
                    d2.sqrt()
                } else {
                    S::zero()
                }
            }
            (ArmContext::Beam { .. }, None) => S::from(self.likelihood.range),
        }
    }
}

impl PerceptionModel<2> for ArmPerception<'_> {
    type Context = ArmContext;
    /// The hit cell's centre (`None`: nothing within range, or the joint limit).
    type MemorySample = Option<[f64; 2]>;

    /// The joint limit always, and `count − 1` distinct beams.
    fn sample_contexts(&self, count: usize, rng: &mut DecisionRng, out: &mut Vec<ArmContext>) {
        let mut idx = Vec::new();
        sample_distinct_indices(count.saturating_sub(1), self.beams(), rng, &mut idx);
        out.clear();
        if count > 0 {
            out.push(ArmContext::ElbowLimit);
        }
        out.extend(idx.into_iter().map(|k| self.beam(k as usize)));
    }

    fn sample_memory(
        &self,
        ctx: &ArmContext,
        z: &SVector<f64, 2>,
        rng: &mut DecisionRng,
    ) -> Option<[f64; 2]> {
        let ArmContext::Beam { point, direction } = *ctx else {
            return None;
        };
        let from = self.origin(point, z);
        let a = self.directions[direction as usize];
        self.map
            .sample_hit(from, [a.cos(), a.sin()], self.likelihood.range, rng)
    }

    fn sample_reading<S: Scalar>(
        &self,
        ctx: &ArmContext,
        memory: &Option<[f64; 2]>,
        z: &SVector<S, 2>,
        rng: &mut DecisionRng,
    ) -> S {
        let d = self.distance(ctx, memory, z);
        match ctx {
            ArmContext::ElbowLimit => d,
            ArmContext::Beam { .. } => self.likelihood.sample(d, rng),
        }
    }

    fn reading_log_likelihood<S: Scalar>(
        &self,
        reading: f64,
        ctx: &ArmContext,
        memory: &Option<[f64; 2]>,
        z: &SVector<S, 2>,
    ) -> S {
        match ctx {
            // The joint angle is known: the limit carries no information.
            ArmContext::ElbowLimit => S::zero(),
            ArmContext::Beam { .. } => self
                .likelihood
                .log_likelihood(reading, self.distance(ctx, memory, z)),
        }
    }

    fn sample_prior_reading(&self, _ctx: &ArmContext, rng: &mut DecisionRng) -> f64 {
        self.likelihood.sample_prior(rng)
    }

    fn constraint_indicator<S: Scalar>(&self, reading: S) -> S {
        self.indicator.eval(reading)
    }
}

/// The simulated arm: the true obstacle, the belief map the sensors fill in, collisions.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmWorld {
    /// The geometry.
    pub layout: Layout,
    /// The current configuration.
    pub theta: [f64; 2],
    /// The belief map.
    pub map: BeliefMap,
    /// Sensing beams per forearm point when mapping.
    pub sensing_beams: usize,
    /// Steps whose motion was stopped by the obstacle or the joint limit.
    pub collisions: usize,
    /// How the planning model measures the joint angles.
    pub units: Units,
}

impl ArmWorld {
    /// The arm at `layout.start`, its workspace unknown but for what the first sensing shows.
    pub fn new(layout: Layout) -> Self {
        let mut w = Self {
            layout,
            theta: layout.start,
            map: BeliefMap::centred(128, 0.05),
            sensing_beams: 72,
            collisions: 0,
            units: Units::default(),
        };
        w.reset();
        w
    }

    /// Gymnasium-like reset: back to the start, the map forgotten, then sensed once.
    pub fn reset(&mut self) {
        self.theta = self.layout.start;
        self.map = self.map.forgotten();
        self.collisions = 0;
        self.sense();
    }

    /// The end-effector position.
    pub fn end_effector(&self) -> [f64; 2] {
        self.layout.forward(&Vector2::from(self.theta)).1
    }

    /// Cast the true beams from the forearm points and the elbow: cells before a hit become
    /// free, the hit cell occupied.
    pub fn sense(&mut self) {
        let theta = Vector2::from(self.theta);
        let range = SENSING_RANGE;
        for f in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let o = self.layout.forearm_point(&theta, f);
            for k in 0..self.sensing_beams {
                let a = beam_direction(k, self.sensing_beams);
                let dir = [a.cos(), a.sin()];
                let hit = ray_circle(o, dir, self.layout.obstacle, self.layout.obstacle_radius)
                    .filter(|&t| t <= range);
                self.map.record_ray(o, dir, hit, range);
            }
        }
    }

    /// Whether the end effector is within `goal_radius` of the goal.
    pub fn at_goal(&self) -> bool {
        let (e, g) = (self.end_effector(), self.layout.goal);
        ((e[0] - g[0]).powi(2) + (e[1] - g[1]).powi(2)).sqrt() < self.layout.goal_radius
    }
}

fn ray_circle(o: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64) -> Option<f64> {
    let (fx, fy) = (o[0] - c[0], o[1] - c[1]);
    let b = fx * d[0] + fy * d[1];
    let cc = fx * fx + fy * fy - r * r;
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    if t >= 0.0 {
        Some(t)
    } else if cc < 0.0 {
        Some(0.0)
    } else {
        None
    }
}

impl Environment<2, 2> for ArmWorld {
    type Planning = ArmModel;
    type Perception<'a> = ArmPerception<'a>;

    fn planning(&self) -> ArmModel {
        ArmModel {
            layout: self.layout,
            theta: self.theta,
            initial_sd: STATE_SD,
            movement_sd: STATE_SD,
            max_step: MAX_STEP,
            units: self.units,
        }
    }

    fn perception(&self) -> ArmPerception<'_> {
        ArmPerception::new(self.layout, &self.map)
    }

    /// The end-effector goal, on the goal coordinates (the proposal must say so:
    /// [`controller`] does).
    fn goal(&self) -> Option<IsoGaussian<2>> {
        Some(IsoGaussian::new(
            Vector2::from(self.layout.goal),
            self.layout.goal_radius / 3.0,
        ))
    }

    fn reached_goal(&self) -> bool {
        self.at_goal()
    }

    /// [`ArmWorld::reset`] (the world has no randomness of its own).
    fn reset(&mut self, _seed: u64) {
        ArmWorld::reset(self)
    }

    /// Move the joints by `action` (clamped to the step limit) in ten sub-steps; a sub-step
    /// that would touch the obstacle or pass the elbow limit stops the motion there.
    fn step(&mut self, action: &Vector2<f64>) -> StepResult {
        let space = joint_space();
        let from = Vector2::from(self.theta);
        let a = action.map(|x| x.clamp(-MAX_STEP, MAX_STEP));
        let mut collided = false;
        for k in 1..=10 {
            let next = space.wrap(&(from + a * (k as f64 / 10.0)));
            if self.layout.clearance(&next) < 0.0 || next[1].abs() > self.layout.elbow_limit {
                collided = true;
                break;
            }
            self.theta = [next[0], next[1]];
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

/// The affective-response controller of the arm: the paper's thresholds and proposal, the goal
/// on the end effector ([`PaperProposal::goal_on_goal_coordinates`]).
pub fn controller() -> AffectiveController<2> {
    AffectiveController::new(ResponseConfig::paper())
        .expect("the paper's response config is valid")
        .with_proposal(PaperProposal {
            goal_on_goal_coordinates: true,
            backtracking_on_goal_coordinates: false,
        })
}

/// The controller of the arm under `units`: [`controller`] for the paper's measures; with the
/// unit-free ones the distances on the end effector
/// ([`Metric::GoalCoordinates`](appraise_affect::Metric::GoalCoordinates)) and the spread rule
/// ([`ResponseConfig::consume_within_spread`] 3).
pub fn controller_for(units: Units) -> Result<AffectiveController<2>, AgentError> {
    if !units.unit_free {
        return Ok(controller());
    }
    let config = ResponseConfig {
        metric: appraise_affect::Metric::GoalCoordinates,
        consume_within_spread: Some(3.0),
        ..ResponseConfig::paper()
    };
    Ok(
        AffectiveController::new(config)?.with_proposal(PaperProposal {
            goal_on_goal_coordinates: true,
            backtracking_on_goal_coordinates: false,
        }),
    )
}

/// The agent's parameters: the paper's appraisal and SVI parameters with the constraint also
/// checked at two points between predicted states (`constraint_midpoints`, the forearm sweeps
/// up to 0.6 m per step), at most `max_steps` decisions.
pub fn agent_config(max_steps: usize) -> AgentConfig {
    appraise_example_support::agent_config(DESIRABILITY_SCALE, max_steps)
}

/// The outcome of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmRun {
    /// The seed.
    pub seed: u64,
    /// Whether the end effector reached the goal.
    pub reached_goal: bool,
    /// Decisions taken.
    pub decisions: usize,
    /// Steps stopped by the obstacle or the joint limit.
    pub collisions: usize,
    /// The configurations visited, the start first.
    pub configurations: Vec<[f64; 2]>,
    /// Decision wall time, summed, seconds.
    pub decision_seconds: f64,
}

/// One run of the arm with seed `seed`, at most `max_steps` decisions, through the generic
/// agent loop.
pub fn run(layout: Layout, seed: u64, max_steps: usize) -> Result<ArmRun, AgentError> {
    run_observed(layout, seed, max_steps, |_, _| {})
}

/// [`run`], calling `observe` with the world and each step.
pub fn run_observed(
    layout: Layout,
    seed: u64,
    max_steps: usize,
    observe: impl FnMut(&ArmWorld, &AgentStep<'_, 2, 2>),
) -> Result<ArmRun, AgentError> {
    run_with_units(layout, Units::default(), seed, max_steps, observe)
}

/// [`run_observed`] with the joint angles measured as `units` say.
pub fn run_with_units(
    layout: Layout,
    units: Units,
    seed: u64,
    max_steps: usize,
    mut observe: impl FnMut(&ArmWorld, &AgentStep<'_, 2, 2>),
) -> Result<ArmRun, AgentError> {
    let mut world = ArmWorld::new(layout);
    world.units = units;
    let mut ctrl = controller_for(units)?;
    let mut configurations = vec![world.theta];
    let mut decision_seconds = 0.0;
    let out = run_agent(
        &mut world,
        &mut ctrl,
        &agent_config(max_steps),
        seed,
        |w, s| {
            configurations.push(w.theta);
            decision_seconds += s.decision_time.as_secs_f64();
            observe(w, s);
        },
    )?;
    Ok(ArmRun {
        seed,
        reached_goal: out.reached_goal,
        decisions: out.steps,
        collisions: out.collisions,
        configurations,
        decision_seconds,
    })
}
