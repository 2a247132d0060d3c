//! Running one navigation episode: decide, act, repeat.

use crate::geodesic::NavPlanning;
use crate::perception::LidarPerception;
use crate::settings::NavSettings;
use appraise_affect::agent::{self, AgentConfig, Environment, StepResult, run_agent};
use appraise_affect::record::DecisionRecord;
use appraise_affect::{Controller, Decision};
use appraise_gridworld::World;
use appraise_idiom::{GaussianPointModel, IsoGaussian, PerceptionModel};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// What happened in one step, handed to the episode observer (with the full decision, for
/// pictures and logs).
pub struct StepReport<'a> {
    /// The decision step.
    pub step: usize,
    /// The position the decision was made at.
    pub position: [f64; 2],
    /// The decision (record, action and every mechanism's posterior).
    pub decision: &'a Decision<2, 2>,
    /// The world after the action.
    pub world: &'a World,
    /// Whether the motion was stopped by an obstacle.
    pub collided: bool,
    /// Wall time of the decision.
    pub decision_time: Duration,
}

/// One step of an episode, as logged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepSummary {
    /// Position after the step.
    pub position: [f64; 2],
    /// The chosen mechanism.
    pub mechanism: String,
    /// The algorithms run.
    pub algorithms: Vec<String>,
    /// Explored fraction after the step.
    pub explored: f64,
    /// Whether the motion collided.
    pub collided: bool,
    /// Decision wall time, milliseconds.
    pub decision_ms: f64,
}

/// The result of one episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeOutcome {
    /// The start position actually used.
    pub start: [f64; 2],
    /// Whether the goal zone was reached.
    pub reached_goal: bool,
    /// Decisions taken.
    pub steps: usize,
    /// Travelled distance: the sum of straight-line lengths between consecutive positions.
    pub travelled: f64,
    /// Steps whose motion collided.
    pub collisions: usize,
    /// Explored fraction at the end.
    pub explored: f64,
    /// Per step.
    pub trajectory: Vec<StepSummary>,
    /// Wall time of the episode.
    pub wall_time_s: f64,
}

/// The planning model at `position` under `settings`.
pub fn planning_model(settings: &NavSettings, position: [f64; 2]) -> GaussianPointModel<2> {
    GaussianPointModel::from_three_sigma(
        Vector2::new(position[0], position[1]),
        settings.planning.initial_3_sigma,
        settings.planning.movement_3_sigma,
        Vector2::new(
            settings.planning.a_support[0],
            settings.planning.a_support[1],
        ),
    )
}

/// One decision at the world's current state: builds the planning and perception models, the
/// evaluator and the controller input, and asks the controller.
pub fn decide(
    world: &World,
    settings: &NavSettings,
    controller: &mut dyn Controller<2, 2>,
    history: &[[f64; 2]],
    seed: u64,
) -> Decision<2, 2> {
    decide_with_perception(world, settings, controller, history, seed, |lidar| lidar)
}

/// [`decide`] with the lidar perception model passed through `wrap` first (e.g. to instrument
/// it); `wrap` returns the perception model the decision uses. The decision itself is the
/// generic agent loop's ([`appraise_affect::agent::decide`]).
pub fn decide_with_perception<'w, P, W>(
    world: &'w World,
    settings: &NavSettings,
    controller: &mut dyn Controller<2, 2>,
    history: &[[f64; 2]],
    seed: u64,
    wrap: W,
) -> Decision<2, 2>
where
    P: PerceptionModel<2>,
    W: FnOnce(LidarPerception<'w>) -> P,
{
    let position = world.position();
    let model = NavPlanning::new(world, settings);
    let perception = wrap(lidar_perception(world, settings));
    let past = progress_memory(settings, &model.model, history, position);
    agent::decide_with_past(
        controller,
        &model,
        &perception,
        goal(world, settings),
        &past,
        &settings.appraisal,
        &settings.svi,
        seed,
    )
    .expect("settings validated")
}

/// The perception model of a decision at `world` under `settings`, as an episode builds it: the
/// belief map, beams, likelihood and indicator, the frontier search, the visited positions, the
/// reference-code readings, the free-space focus and the informative beams.
pub fn lidar_perception<'w>(world: &'w World, settings: &NavSettings) -> LidarPerception<'w> {
    LidarPerception::new(
        world.belief(),
        settings.beams(),
        settings.range_likelihood(),
        settings.indicator(),
    )
    .with_frontier(settings.frontier_search())
    .with_visited(world.trajectory())
    .with_reading(settings.beam_reading())
    .with_focus(
        settings
            .lidar
            .skip_free_space
            .then(|| (world.position(), map_sample_reach(settings))),
    )
    .with_informative_beams(
        settings
            .lidar
            .informative_beams
            .map(|ib| (world.position(), ib)),
    )
}

/// How far (per axis, metres) from the robot the map samples of a decision reach: the lidar
/// range beyond the farthest predicted state (`horizon` steps of at most half the action support,
/// and 1 m for the state noise and backtracking targets).
pub fn map_sample_reach(settings: &NavSettings) -> f64 {
    let step = settings.planning.a_support[0].max(settings.planning.a_support[1]) / 2.0;
    settings.lidar.range + settings.svi.horizon as f64 * step + 1.0
}

fn goal(world: &World, settings: &NavSettings) -> Option<IsoGaussian<2>> {
    world
        .goal()
        .map(|g| IsoGaussian::new(Vector2::new(g[0], g[1]), settings.goal_radius / 3.0))
}

/// The states progress compares against at `position`: [`past_states`] of `history`, with the
/// current position as the most recent one under
/// [`NavSettings::progress_memory_includes_current`] (reference-notes.md Corrections 12), and
/// none at decisions 3 and 4 under [`NavSettings::progress_reference_slice`] (Corrections 5).
pub fn progress_memory(
    settings: &NavSettings,
    model: &GaussianPointModel<2>,
    history: &[[f64; 2]],
    position: [f64; 2],
) -> Vec<IsoGaussian<2>> {
    if settings.progress_reference_slice && matches!(history.len(), 3 | 4) {
        return Vec::new();
    }
    if settings.progress_memory_includes_current {
        let mut with_current = history.to_vec();
        with_current.push(position);
        past_states(settings, model, &with_current)
    } else {
        past_states(settings, model, history)
    }
}

/// The remembered past states of progress: the last `L` positions of `history` (oldest first),
/// most recent first, as the planning model's remembered-state distributions
/// ([`appraise_affect::agent::past_states`]).
pub fn past_states(
    settings: &NavSettings,
    model: &GaussianPointModel<2>,
    history: &[[f64; 2]],
) -> Vec<IsoGaussian<2>> {
    let history: Vec<Vector2<f64>> = history.iter().map(|p| Vector2::new(p[0], p[1])).collect();
    agent::past_states(model, &history, settings.appraisal.l)
}

/// The navigation robot in its world, as an [`Environment`] of the generic agent loop.
pub struct NavEnvironment<'w, 's> {
    /// The world (the simulator).
    pub world: &'w mut World,
    /// The settings.
    pub settings: &'s NavSettings,
}

impl Environment<2, 2> for NavEnvironment<'_, '_> {
    type Planning = NavPlanning;
    type Perception<'a>
        = LidarPerception<'a>
    where
        Self: 'a;

    fn planning(&self) -> NavPlanning {
        NavPlanning::new(self.world, self.settings)
    }

    fn perception(&self) -> LidarPerception<'_> {
        lidar_perception(self.world, self.settings)
    }

    fn goal(&self) -> Option<IsoGaussian<2>> {
        goal(self.world, self.settings)
    }

    /// [`progress_memory`] (the reference readings of the settings included).
    fn past_states(
        &self,
        planning: &NavPlanning,
        history: &[Vector2<f64>],
        _l: usize,
    ) -> Vec<IsoGaussian<2>> {
        let history: Vec<[f64; 2]> = history.iter().map(|p| [p.x, p.y]).collect();
        progress_memory(
            self.settings,
            &planning.model,
            &history,
            self.world.position(),
        )
    }

    fn reached_goal(&self) -> bool {
        self.world.reached_goal()
    }

    /// Exploration (no goal) is complete.
    fn is_done(&self) -> bool {
        self.world.goal().is_none()
            && self.world.explored_fraction() > self.settings.explore_done_fraction
    }

    /// The action as planned, or under [`NavSettings::safe_steps`] its [`safe_prefix`]
    /// (stretched first under [`NavSettings::stretch_steps`], see [`stretched`]).
    fn step(&mut self, action: &Vector2<f64>) -> StepResult {
        let planned = if self.settings.stretch_steps {
            let a = self.settings.planning.a_support;
            stretched([action.x, action.y], [a[0] / 2.0, a[1] / 2.0])
        } else {
            [action.x, action.y]
        };
        let action = if self.settings.safe_steps {
            safe_prefix(
                self.world.belief(),
                self.world.position(),
                planned,
                self.settings.robot.radius,
                self.settings.substeps,
            )
        } else {
            [action.x, action.y]
        };
        let out = self.world.step(action);
        StepResult {
            collided: out.collided,
            reached_goal: out.reached_goal,
            terminated: out.done,
            truncated: false,
        }
    }
}

/// `action` scaled by the largest factor `s >= 1` that keeps `|s a_i| <= half_support_i`: the same
/// direction, as long as the action support allows. An action of length below 1 mm, or one
/// outside the support already, is returned as it is.
pub fn stretched(action: [f64; 2], half_support: [f64; 2]) -> [f64; 2] {
    let d = action.map(|v| if v.is_finite() { v } else { 0.0 });
    if d[0].hypot(d[1]) < 1e-3 {
        return d;
    }
    let s = (0..2)
        .filter(|&i| d[i] != 0.0)
        .map(|i| half_support[i] / d[i].abs())
        .fold(f64::INFINITY, f64::min);
    if s.is_finite() && s > 1.0 {
        [s * d[0], s * d[1]]
    } else {
        d
    }
}

/// The longest prefix `a' = (k / substeps) · action` of a motion from `position` whose own
/// sub-step poses `position + (j / substeps) · a'`, `j = 1 ..= substeps` (the poses the simulator
/// moves through), all leave the disc of `radius` on cells `belief` knows to be free
/// ([`disc_collides`](appraise_gridworld::disc_collides), the simulator's collision rule; unknown
/// cells count as obstacles). `[0, 0]` if no prefix is clear; non-finite components count as 0,
/// as in the simulator.
pub fn safe_prefix(
    belief: &appraise_gridworld::OccupancyGrid,
    position: [f64; 2],
    action: [f64; 2],
    radius: f64,
    substeps: usize,
) -> [f64; 2] {
    let d = action.map(|v| if v.is_finite() { v } else { 0.0 });
    let n = substeps.max(1);
    let clear_at = |f: f64| {
        !appraise_gridworld::disc_collides(
            belief,
            [position[0] + f * d[0], position[1] + f * d[1]],
            radius,
        )
    };
    // The longest prefix of the planned motion's own sub-step poses that is clear ...
    let mut k = (1..=n)
        .take_while(|&j| clear_at(j as f64 / n as f64))
        .count();
    // ... shortened until the shortened motion's sub-step poses are clear too.
    while k > 0 && !(1..=n).all(|j| clear_at(k as f64 * j as f64 / (n * n) as f64)) {
        k -= 1;
    }
    let f = k as f64 / n as f64;
    [f * d[0], f * d[1]]
}

/// Run an episode in `world` (already reset) until it is done (goal reached, exploration
/// complete or `t_max` decisions), calling `observe` after every step: the generic agent loop
/// ([`run_agent`]) on a [`NavEnvironment`].
///
/// Every random choice derives from `seed` (decision `t` uses `derive_seed(seed, t)`), so the
/// episode is reproducible on any number of threads.
pub fn run_episode(
    world: &mut World,
    settings: &NavSettings,
    controller: &mut dyn Controller<2, 2>,
    seed: u64,
    mut observe: impl FnMut(&StepReport<'_>),
) -> EpisodeOutcome {
    let config = AgentConfig {
        params: settings.appraisal.clone(),
        svi: settings.svi.clone(),
        max_steps: settings.t_max,
    };
    let mut trajectory = Vec::new();
    let mut env = NavEnvironment { world, settings };
    let out = run_agent(&mut env, controller, &config, seed, |env, s| {
        let world: &World = env.world;
        let collided = s.result.collided;
        trajectory.push(summary(
            &s.decision.record,
            world,
            collided,
            s.decision_time,
        ));
        observe(&StepReport {
            step: s.step,
            position: [s.state.x, s.state.y],
            decision: s.decision,
            world,
            collided,
            decision_time: s.decision_time,
        });
    })
    .expect("settings validated");
    let world = env.world;
    EpisodeOutcome {
        start: world.start(),
        reached_goal: out.reached_goal,
        steps: out.steps,
        travelled: world.total_travelled(),
        collisions: world.collisions(),
        explored: world.explored_fraction(),
        trajectory,
        wall_time_s: out.wall_time.as_secs_f64(),
    }
}

fn summary(record: &DecisionRecord, world: &World, collided: bool, time: Duration) -> StepSummary {
    StepSummary {
        position: world.position(),
        mechanism: record.chosen.clone(),
        algorithms: record
            .algorithms
            .iter()
            .map(|a| a.name().to_string())
            .collect(),
        explored: world.explored_fraction(),
        collided,
        decision_ms: time.as_secs_f64() * 1e3,
    }
}
