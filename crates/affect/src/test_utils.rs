//! Test helpers (feature `test-utils`, and this crate's own tests): a [`ScriptedEvaluator`]
//! that returns scripted expected appraisals and plans per mechanism name, for table-driven
//! tests of the responses and the controller without inference.

use crate::evaluator::{EvaluationRequest, MechanismEvaluator, ModelQueries};
use appraise_idiom::{Appraisals, DecisionRng};
use appraise_svi::Evaluation;
use nalgebra::SVector;
use std::collections::BTreeMap;
use std::sync::Mutex;

/// What a [`ScriptedEvaluator`] returns for one mechanism name.
#[derive(Clone, Debug, PartialEq)]
pub struct Script<const DA: usize> {
    /// The expected appraisals.
    pub expected: Appraisals,
    /// The action plan (`[0]` is executed).
    pub action_plan: Vec<SVector<f64, DA>>,
}

/// A stub [`MechanismEvaluator`] that returns scripted expected appraisals and plans per
/// mechanism name, and logs the names it was asked for: for table-driven tests of the responses.
///
/// A name without a script gets [`ScriptedEvaluator::fallback`] appraisals and a zero plan.
#[derive(Debug, Default)]
pub struct ScriptedEvaluator<const DS: usize, const DA: usize> {
    scripts: BTreeMap<String, Script<DA>>,
    /// The appraisals of mechanisms without a script (all zero by default).
    pub fallback: Appraisals,
    /// [`ModelQueries::way_is_clear`] answers `true` when the destination's first
    /// coordinate lies in one of these closed intervals.
    pub clear_to: Vec<(f64, f64)>,
    /// [`ModelQueries::information_at`] answers 0.5 for states whose first coordinate lies
    /// in one of these closed intervals, 0 elsewhere.
    pub informative_at: Vec<(f64, f64)>,
    /// What [`ModelQueries::way_to_information`] answers, from any state.
    pub way_to_information: Option<Vec<SVector<f64, DS>>>,
    calls: Mutex<Vec<String>>,
}

impl<const DS: usize, const DA: usize> ScriptedEvaluator<DS, DA> {
    /// An evaluator without scripts.
    pub fn new() -> Self {
        Self::default()
    }

    /// Script `name` to return `expected` and a one-step plan of `action`.
    pub fn with(
        mut self,
        name: impl Into<String>,
        expected: Appraisals,
        action: SVector<f64, DA>,
    ) -> Self {
        self.set(name, expected, vec![action]);
        self
    }

    /// Script `name` to return `expected` and `action_plan`.
    pub fn set(
        &mut self,
        name: impl Into<String>,
        expected: Appraisals,
        action_plan: Vec<SVector<f64, DA>>,
    ) {
        self.scripts.insert(
            name.into(),
            Script {
                expected,
                action_plan,
            },
        );
    }

    /// Every name evaluated so far, in call order (parallel calls in arbitrary order).
    pub fn calls(&self) -> Vec<String> {
        self.calls.lock().expect("not poisoned").clone()
    }

    /// Forget the logged calls.
    pub fn clear_calls(&self) {
        self.calls.lock().expect("not poisoned").clear();
    }
}

impl<const DS: usize, const DA: usize> MechanismEvaluator<DS, DA> for ScriptedEvaluator<DS, DA> {
    fn evaluate(
        &self,
        request: &EvaluationRequest<'_, DS>,
        _rng: &mut DecisionRng,
    ) -> Evaluation<DS, DA> {
        let name = request.mechanism.name().to_string();
        self.calls.lock().expect("not poisoned").push(name.clone());
        let (expected, action_plan) = match self.scripts.get(&name) {
            Some(s) => (s.expected, s.action_plan.clone()),
            None => (self.fallback, vec![SVector::zeros()]),
        };
        Evaluation::without_inference(name, expected, action_plan)
    }

    fn model(&self) -> &dyn ModelQueries<DS> {
        self
    }
}

impl<const DS: usize, const DA: usize> ModelQueries<DS> for ScriptedEvaluator<DS, DA> {
    fn way_is_clear(&self, _from: &SVector<f64, DS>, to: &SVector<f64, DS>) -> bool {
        first_coordinate_in(&self.clear_to, to)
    }

    fn way_to_information(&self, _from: &SVector<f64, DS>) -> Option<Vec<SVector<f64, DS>>> {
        self.way_to_information.clone()
    }

    fn information_at(&self, state: &SVector<f64, DS>, _rng: &mut DecisionRng) -> f64 {
        if first_coordinate_in(&self.informative_at, state) {
            0.5
        } else {
            0.0
        }
    }
}

/// Whether `state`'s first coordinate lies in one of the closed `intervals`.
fn first_coordinate_in<const DS: usize>(
    intervals: &[(f64, f64)],
    state: &SVector<f64, DS>,
) -> bool {
    intervals.iter().any(|&(a, b)| (a..=b).contains(&state[0]))
}
