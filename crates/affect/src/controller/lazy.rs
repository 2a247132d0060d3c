//! Lazy evaluation ([`ResponseConfig::lazy_evaluation`], exact): mechanisms kept for
//! evaluation until a response reads them, and what a state promises for backtracking
//! ([`Promise`]) decided from the evaluations made when it can be.

use super::{DecisionError, EvaluationCache};
use crate::config::{BacktrackingTarget, ResponseConfig};
use crate::evaluator::MechanismEvaluator;
use crate::proposal::{ProposedMechanism, Role};
use crate::response::passes_constraints;
use appraise_idiom::Appraisals;
use std::time::Duration;

/// What a state promises for backtracking ([`EvaluationCache::promise`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Promise {
    /// The largest expected information gain ([`EvaluationCache::max_information`]).
    pub information: f64,
    /// The obtainable information ([`EvaluationCache::obtainable_information`]).
    pub obtainable: f64,
}

impl<const DS: usize, const DA: usize> EvaluationCache<DS, DA> {
    /// Whether a deferred proposal has this name.
    pub fn is_deferred(&self, name: &str) -> bool {
        self.deferred.iter().any(|(_, p)| p.name() == name)
    }

    /// Evaluate the deferred proposal `name`, if there is one, as [`evaluate`](Self::evaluate)
    /// would have (its own random stream); returns the wall time.
    pub fn evaluate_named(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        name: &str,
    ) -> Result<Duration, DecisionError> {
        let (now, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.deferred)
            .into_iter()
            .partition(|(_, p)| p.name() == name);
        self.deferred = later;
        self.evaluate_numbered(evaluator, now)
    }

    /// Evaluate every deferred proposal (in parallel); returns the wall time.
    pub fn evaluate_deferred(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Duration, DecisionError> {
        let now = std::mem::take(&mut self.deferred);
        self.evaluate_numbered(evaluator, now)
    }

    /// The largest expected information gain `P(z_i = 1)` among the evaluations so far (0 when
    /// there are none).
    pub fn max_information(&self) -> f64 {
        self.entries
            .iter()
            .map(|(_, e)| e.expected.information_gain)
            .fold(0.0, f64::max)
    }

    /// The information the robot could actually obtain from here: the largest expected
    /// information gain `P(z_i = 1)` of an evaluated E, EP or goal-directed SR* whose expected
    /// progress exceeds `P_z_p_lim` and which passes the [constraint rule](passes_constraints)
    /// against CA (0 when there is none, or CA was not evaluated). This is the condition under
    /// which A2 would explore and A3 would open a new branch, so a state promising it is one
    /// "in which new information can be obtained".
    pub fn obtainable_information(&self, config: &ResponseConfig) -> f64 {
        let Some((_, ca)) = self
            .entries
            .iter()
            .find(|(p, _)| p.role == Role::ConstraintAvoidance)
        else {
            return 0.0;
        };
        self.obtainable_where(config, |a| passes_constraints(config, a, &ca.expected))
    }

    /// The largest information gain of an evaluated E, EP or goal-directed SR* with progress
    /// above `P_z_p_lim` that `passes` (0 when there is none).
    fn obtainable_where(
        &self,
        config: &ResponseConfig,
        passes: impl Fn(&Appraisals) -> bool,
    ) -> f64 {
        self.entries
            .iter()
            .filter(|(p, e)| {
                matches!(p.role, Role::Explore | Role::Goal)
                    && e.expected.progress > config.p_z_p_lim
                    && passes(&e.expected)
            })
            .map(|(_, e)| e.expected.information_gain)
            .fold(0.0, f64::max)
    }

    /// What the current state promises for backtracking: [`max_information`](Self::max_information)
    /// and [`obtainable_information`](Self::obtainable_information).
    ///
    /// With deferred mechanisms: the backtracking targets read each value only against
    /// `P_z_i_lim` (`information > P_z_i_lim`: [`StateTree::set_path_to_informative`];
    /// `obtainable > P_z_i_lim`: [`StateTree::set_path_to_obtainable`] and the reappraised
    /// target), and [`BacktrackingTarget::RandomLeaf`] reads neither, `Informative` only the
    /// first. So a value from the evaluated mechanisms is returned when it falls on the side of
    /// `P_z_i_lim` the full one does, or when `config`'s target does not read it; `None` when a
    /// value read depends on a deferred mechanism ([`evaluate_deferred`](Self::evaluate_deferred)
    /// settles it).
    pub fn promise(&self, config: &ResponseConfig) -> Option<Promise> {
        if self.deferred.is_empty() {
            return Some(self.full_promise(config));
        }
        let lim = config.p_z_i_lim;
        let information = self.max_information();
        let (reads_information, reads_obtainable) = match config.backtracking_target {
            BacktrackingTarget::RandomLeaf => (false, false),
            BacktrackingTarget::Informative => (true, false),
            BacktrackingTarget::Obtainable
            | BacktrackingTarget::Reappraised
            | BacktrackingTarget::Frontier => (true, true),
        };
        // The deferred ones can only raise the maximum.
        if reads_information && information <= lim {
            return None;
        }
        let first_ca = |seq: &usize, p: &ProposedMechanism<DS>| {
            (p.role == Role::ConstraintAvoidance).then_some(*seq)
        };
        let evaluated_ca = self
            .seqs
            .iter()
            .zip(&self.entries)
            .find_map(|(s, (p, _))| first_ca(s, p));
        let deferred_ca = self.deferred.iter().find_map(|(s, p)| first_ca(s, p));
        // The candidates at or above P_z_C_lim pass whatever CA is; at most every one passes.
        let sure =
            || self.obtainable_where(config, |a| a.accumulated_constraints >= config.p_z_c_lim);
        let obtainable = match (evaluated_ca, deferred_ca) {
            (Some(e), Some(d)) if d < e => None,
            (Some(_), _) => Some(self.obtainable_information(config)),
            (None, None) => Some(0.0),
            (None, Some(_)) => {
                let (sure, at_most) = (sure(), self.obtainable_where(config, |_| true));
                if sure > lim {
                    Some(sure)
                } else if at_most <= lim {
                    Some(at_most)
                } else {
                    None
                }
            }
        };
        let obtainable = match obtainable {
            Some(v) => v,
            None if !reads_obtainable => sure(),
            None => return None,
        };
        Some(Promise {
            information,
            obtainable,
        })
    }

    /// The promise over the evaluations made, deferred mechanisms left out.
    pub(super) fn full_promise(&self, config: &ResponseConfig) -> Promise {
        Promise {
            information: self.max_information(),
            obtainable: self.obtainable_information(config),
        }
    }
}
