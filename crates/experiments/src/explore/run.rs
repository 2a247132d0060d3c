//! One run of a method on a plan: the shared start, the episode seed, the record.

use super::config::{ExploreConfig, MethodConfig};
use super::plans::LoadedPlan;
use anyhow::{Context, Result, anyhow, bail};
use appraise_gridworld::{NearestFrontierConfig, NearestFrontierExplorer, World};
use appraise_idiom::{derive_seed, name_stream};
use appraise_nav::run_episode;
use serde::{Deserialize, Serialize};

/// One line of `runs.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Plan id.
    pub plan: String,
    /// Method name.
    pub method: String,
    /// Episode seed.
    pub seed: u64,
    /// The shared start.
    pub start: [f64; 2],
    /// True free area of the plan, m^2.
    pub free_area_m2: f64,
    /// Decisions taken.
    pub steps: usize,
    /// Explored fraction after the first scan (index 0) and after every step.
    pub explored: Vec<f64>,
    /// Explored beyond `explore_done_fraction`.
    pub finished: bool,
    /// Steps whose motion collided.
    pub collisions: usize,
    /// Decision wall times, ms.
    pub decision_ms: Vec<f64>,
    /// Positions after reset and after every step.
    pub trajectory: Vec<[f64; 2]>,
    /// Chosen mechanism per step.
    pub mechanisms: Vec<String>,
    /// Wall time of the episode, s.
    pub wall_time_s: f64,
}

impl RunRecord {
    /// Final explored fraction.
    pub fn final_explored(&self) -> f64 {
        self.explored.last().copied().unwrap_or(0.0)
    }
}

/// Episode seed of `(plan, method)`.
pub fn run_seed(cfg: &ExploreConfig, plan: &str, method: &str) -> u64 {
    derive_seed(
        derive_seed(cfg.seed, name_stream(plan)),
        name_stream(method),
    )
}

/// The start shared by every method on `plan`: the configured `start` (checked to be inside the
/// plan and collision-free for the largest robot radius), or else a collision-free position for
/// the largest robot radius drawn from the plan id.
pub fn shared_start(cfg: &ExploreConfig, plan: &LoadedPlan) -> Result<[f64; 2]> {
    if let Some(st) = cfg.start {
        let r = cfg.max_radius();
        let spec = plan.grid.spec;
        if !spec.contains(st) {
            bail!(
                "field `start`: {st:?} is outside plan {} (it spans {})",
                plan.id,
                crate::config::extent_of(&spec)
            );
        }
        if appraise_gridworld::disc_collides(&plan.grid, st, r) {
            bail!(
                "field `start`: {st:?} is not collision-free on plan {} for the largest robot radius {r} m (it overlaps a wall, unknown space or the map's edge)",
                plan.id
            );
        }
        return Ok(st);
    }
    let mut wc = cfg.methods[0].settings.world_config();
    wc.robot_radius = cfg.max_radius();
    let seed = derive_seed(cfg.seed, name_stream(&plan.id));
    let w = World::new(plan.grid.clone(), wc, [-1e9, -1e9], None, seed)
        .with_context(|| format!("plan {}: choosing the start", plan.id))?;
    Ok(w.start())
}

/// Run method `m` on a loaded plan from `start`.
pub fn run_one(
    cfg: &ExploreConfig,
    plan: &LoadedPlan,
    m: &MethodConfig,
    start: [f64; 2],
) -> Result<RunRecord> {
    run_one_observed(cfg, plan, m, start, |_| {})
}

/// [`run_one`], calling `observe` after every decision (recordings and replays,
/// [`crate::recording`]); the run is the same.
pub fn run_one_observed(
    cfg: &ExploreConfig,
    plan: &LoadedPlan,
    m: &MethodConfig,
    start: [f64; 2],
    observe: impl FnMut(&appraise_nav::StepReport<'_>),
) -> Result<RunRecord> {
    let seed = run_seed(cfg, &plan.id, &m.name);
    let settings = &m.settings;
    let mut world = World::new(
        plan.grid.clone(),
        settings.world_config(),
        start,
        None,
        seed,
    )
    .with_context(|| format!("plan {}, method {}: building the world", plan.id, m.name))?;
    if let (Some(nf), Some(step)) = (m.nearest_frontier, m.nearest_frontier_step()) {
        return Ok(run_nearest_frontier(plan, m, world, seed, nf, step));
    }
    let mut controller = settings
        .controller
        .build::<2, 2>()
        .map_err(|e| anyhow!("method {}: controller: {e}", m.name))?;
    let first = world.explored_fraction();
    let outcome = run_episode(&mut world, settings, controller.as_mut(), seed, observe);
    let mut explored = vec![first];
    explored.extend(outcome.trajectory.iter().map(|t| t.explored));
    Ok(RunRecord {
        plan: plan.id.clone(),
        method: m.name.clone(),
        seed,
        start: outcome.start,
        free_area_m2: plan.free_area_m2(),
        steps: outcome.steps,
        finished: outcome.explored > settings.explore_done_fraction,
        explored,
        collisions: outcome.collisions,
        decision_ms: outcome.trajectory.iter().map(|t| t.decision_ms).collect(),
        trajectory: world.trajectory().to_vec(),
        mechanisms: outcome
            .trajectory
            .iter()
            .map(|t| t.mechanism.clone())
            .collect(),
        wall_time_s: outcome.wall_time_s,
    })
}

/// The mechanism name the nearest-frontier baseline's decisions carry in `runs.jsonl`.
pub const NEAREST_FRONTIER_MECHANISM: &str = "NearestFrontier";

/// Run the nearest-frontier baseline in `world` (built at the shared start) until it has
/// explored beyond the done fraction, `t_max` decisions are taken, or no frontier is reachable.
fn run_nearest_frontier(
    plan: &LoadedPlan,
    m: &MethodConfig,
    mut world: World,
    seed: u64,
    nf: NearestFrontierConfig,
    step: f64,
) -> RunRecord {
    let settings = &m.settings;
    let t0 = std::time::Instant::now();
    let mut explorer = NearestFrontierExplorer::new(step, nf);
    let mut explored = vec![world.explored_fraction()];
    let mut decision_ms = Vec::new();
    let mut mechanisms = Vec::new();
    let mut done = world.explored_fraction() > settings.explore_done_fraction;
    while !done && world.steps() < settings.t_max {
        let d0 = std::time::Instant::now();
        let Some(mv) = explorer.decide(&world) else {
            break;
        };
        decision_ms.push(d0.elapsed().as_secs_f64() * 1e3);
        let out = world.step(mv.action);
        done = out.done;
        explored.push(out.explored_fraction);
        mechanisms.push(NEAREST_FRONTIER_MECHANISM.to_string());
    }
    RunRecord {
        plan: plan.id.clone(),
        method: m.name.clone(),
        seed,
        start: world.start(),
        free_area_m2: plan.free_area_m2(),
        steps: world.steps(),
        finished: world.explored_fraction() > settings.explore_done_fraction,
        explored,
        collisions: world.collisions(),
        decision_ms,
        trajectory: world.trajectory().to_vec(),
        mechanisms,
        wall_time_s: t0.elapsed().as_secs_f64(),
    }
}
