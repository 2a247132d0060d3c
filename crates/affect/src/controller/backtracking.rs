//! Algorithm A3's side of the state tree: `set_path_to_backtrack()` under the configured
//! backtracking target, path shortcuts, the spread rule and sighted backtracking, with distances
//! under [`ResponseConfig::metric`](crate::ResponseConfig::metric).

use super::affective::Deciding;
use super::{AffectiveController, DecisionError, EvaluationCache};
use crate::config::{BacktrackingTarget, Metric};
use crate::evaluator::MechanismEvaluator;
use crate::tree::NodeId;
use appraise_idiom::{DecisionRng, IsoGaussian, StateSpace, name_stream, stream_rng};
use nalgebra::SVector;
use std::time::Duration;

impl<const DS: usize> AffectiveController<DS> {
    /// Record at node `n` the information offered there, all of it and the obtainable part
    /// ([`EvaluationCache::promise`], evaluating the deferred mechanisms when it depends on
    /// them); returns the time waited for them.
    pub(super) fn record_promise<const DA: usize>(
        &mut self,
        n: NodeId,
        cache: &mut EvaluationCache<DS, DA>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Duration, DecisionError> {
        let mut waited = Duration::ZERO;
        let promise = match cache.promise(&self.config) {
            Some(p) => p,
            None => {
                waited = cache.evaluate_deferred(evaluator)?;
                // Nothing is deferred now: the promise over every evaluation.
                cache.full_promise(&self.config)
            }
        };
        self.tree
            .set_information(n, promise.information, promise.obtainable);
        Ok(waited)
    }

    /// `set_path_to_backtrack()` under [`ResponseConfig::backtracking_target`]; returns the time
    /// waited for deferred mechanisms ([`record_promise`](Self::record_promise)).
    pub(super) fn new_backtracking_path<const DA: usize>(
        &mut self,
        d: &mut Deciding<'_, DS, DA>,
    ) -> Result<Duration, DecisionError> {
        let (here, current, step, evaluator) = (d.here, &d.input.state, d.step, d.evaluator);
        let (cache, rng) = (&mut d.cache, &mut d.path_rng);
        let target = self.config.backtracking_target;
        let mut waited = Duration::ZERO;
        if target != BacktrackingTarget::RandomLeaf
            && let Some(n) = here
        {
            // What the robot sees here now replaces the promise recorded for this state.
            waited = self.record_promise(n, cache, evaluator)?;
        }
        let lim = self.config.p_z_i_lim;
        let found = match target {
            BacktrackingTarget::RandomLeaf => false,
            BacktrackingTarget::Informative => self.tree.set_path_to_informative(lim).is_some(),
            BacktrackingTarget::Obtainable => {
                self.tree.set_path_to_obtainable(lim).is_some()
                    || self.tree.set_path_to_informative(lim).is_some()
            }
            BacktrackingTarget::Reappraised => self.set_path_reappraised(evaluator, rng),
            BacktrackingTarget::Frontier => {
                match evaluator.model().way_to_information(&current.mean) {
                    Some(way) if !way.is_empty() => {
                        let states: Vec<IsoGaussian<DS>> = way
                            .iter()
                            .map(|&mean| IsoGaussian { mean, ..*current })
                            .collect();
                        !self.tree.set_path_through(step, &states).is_empty()
                    }
                    _ => self.set_path_reappraised(evaluator, rng),
                }
            }
        };
        if !found {
            self.tree.set_path_to_backtrack(rng);
        }
        match self.config.metric {
            Metric::State => {
                self.tree.shortcut_path(self.config.path_shortcut_radius);
            }
            Metric::GoalCoordinates => {
                let space = current.space;
                let radius = self.config.path_shortcut_radius;
                let mut tree = std::mem::take(&mut self.tree);
                tree.shortcut_path_by(radius, |a, b| self.distance(evaluator, &space, a, b));
                self.tree = tree;
            }
        }
        // The new path's first states may lie at the robot's feet too; its last one stays.
        self.consume_within_spread(current, evaluator, 1);
        Ok(waited)
    }

    /// The path of [`BacktrackingTarget::Reappraised`]; whether one was found.
    pub(super) fn set_path_reappraised<const DA: usize>(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        rng: &mut DecisionRng,
    ) -> bool {
        let lim = self.config.p_z_i_lim;
        let mut info_rng = stream_rng(rand::RngExt::random(rng), name_stream("reappraisal"));
        self.tree
            .set_path_to_first(|n| {
                n.obtainable_information > lim
                    && evaluator
                        .model()
                        .information_at(&n.state.mean, &mut info_rng)
                        > lim
            })
            .is_some()
            || self.tree.set_path_to_obtainable(lim).is_some()
            || self.tree.set_path_to_informative(lim).is_some()
    }
}

impl<const DS: usize> AffectiveController<DS> {
    /// The distance of two state means under [`ResponseConfig::metric`]: in `space` (the states'
    /// own, exactly as before metrics existed) or on their goal coordinates in the goal space.
    pub(super) fn distance<const DA: usize>(
        &self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        space: &StateSpace<DS>,
        a: &SVector<f64, DS>,
        b: &SVector<f64, DS>,
    ) -> f64 {
        match self.config.metric {
            Metric::State => space.distance(a, b),
            Metric::GoalCoordinates => evaluator.model().goal_space().unwrap_or(*space).distance(
                &evaluator.model().goal_coordinates(a),
                &evaluator.model().goal_coordinates(b),
            ),
        }
    }

    /// The spread of `state` under [`ResponseConfig::metric`]: the largest distance from its
    /// mean of the mean moved by one standard deviation along one state coordinate (its `sd` on
    /// the state's own space; on goal coordinates, how far that moves them).
    pub(super) fn spread<const DA: usize>(
        &self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        state: &IsoGaussian<DS>,
    ) -> f64 {
        (0..DS)
            .filter(|&i| state.space.weights[i] > 0.0)
            .map(|i| {
                let moved = state.reparameterise(&SVector::from_fn(|j, _| f64::from(j == i)));
                self.distance(evaluator, &state.space, &state.mean, &moved)
            })
            .fold(0.0, f64::max)
    }

    /// The spread rule ([`ResponseConfig::consume_within_spread`]), keeping `keep` path states.
    pub(super) fn consume_within_spread<const DA: usize>(
        &mut self,
        state: &IsoGaussian<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        keep: usize,
    ) {
        let Some(k) = self.config.consume_within_spread else {
            return;
        };
        let radius = k * self.spread(evaluator, state);
        let mut tree = std::mem::take(&mut self.tree);
        tree.consume_near(keep, |n| {
            self.distance(evaluator, &state.space, &n.state.mean, &state.mean) <= radius
        });
        self.tree = tree;
    }

    /// Sighted backtracking: cut the path to its farthest state within range whose way from
    /// `here` is clear.
    pub(super) fn sight_along_path<const DA: usize>(
        &mut self,
        here: &SVector<f64, DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) {
        let Some(sight) = self.config.sighted_backtracking else {
            return;
        };
        let path = self.tree.path();
        let space = path
            .first()
            .map(|&n| self.tree.node(n).state.space)
            .unwrap_or_default();
        let farthest = (1..path.len()).rev().find(|&j| {
            let m = self.tree.node(path[j]).state.mean;
            self.distance(evaluator, &space, &m, here) <= sight.range
                && evaluator.model().way_is_clear(here, &m)
        });
        if let Some(j) = farthest {
            self.tree.skip_path_to(j);
        }
    }

    /// `p(Z_s^*)` of SR towards tree node `n`: the node's state, or under sighted backtracking a
    /// point at most `step` along the clear way towards it.
    pub(super) fn backtracking_target<const DA: usize>(
        &self,
        n: NodeId,
        here: &SVector<f64, DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> IsoGaussian<DS> {
        let mut state = self.tree.node(n).state;
        if let Some(sight) = self.config.sighted_backtracking {
            let len = self.distance(evaluator, &state.space, &state.mean, here);
            if len > sight.step && evaluator.model().way_is_clear(here, &state.mean) {
                state.mean = state
                    .space
                    .step_towards(here, &state.mean, sight.step / len);
            }
        }
        state
    }
}
