//! The controller of the earlier AKS idiom (Eq. 2).

use super::{
    Controller, Decision, DecisionError, DecisionInput, EvaluationCache, Recorder, WarmGuide,
};
use crate::evaluator::MechanismEvaluator;
use crate::proposal::{Algorithm, ProposalContext, propose};
use std::collections::BTreeMap;
use std::time::Instant;

/// The controller of the earlier AKS idiom: the one fixed mechanism of Eq. 2,
/// `P(x_A) = (P_i ∨ P_p) ∧ P_c` at every step, evaluated and effectuated at every decision.
/// The goal is ignored.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AksController {
    step: usize,
    /// The previous decision's fitted guide of the AKS mechanism (it has no target).
    warm: BTreeMap<String, Vec<f64>>,
}

impl AksController {
    /// A new controller.
    pub fn new() -> Self {
        Self::default()
    }
}

impl<const DS: usize, const DA: usize> Controller<DS, DA> for AksController {
    fn name(&self) -> &'static str {
        "AKS"
    }

    fn try_decide(
        &mut self,
        input: &DecisionInput<DS>,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
    ) -> Result<Decision<DS, DA>, DecisionError> {
        let mut rec = Recorder::new();
        let step = self.step;
        self.step += 1;
        rec.algorithms.push(Algorithm::Aks);
        let t = Instant::now();
        let proposals = propose(
            Algorithm::Aks,
            &ProposalContext {
                state: &input.state,
                goal: None,
                backtracking: &[],
                seed: input.seed,
                goal_coordinates: None,
                backtracking_goal_coordinates: &[],
                goal_space: None,
                goal_distance: None,
            },
        );
        rec.timings.proposal_seconds = t.elapsed().as_secs_f64();
        let warm = std::mem::take(&mut self.warm)
            .into_iter()
            .map(|(name, guide)| {
                let target = None;
                (name, WarmGuide { target, guide })
            })
            .collect();
        let mut cache = EvaluationCache::<DS, DA>::new(input.seed).with_warm_guides(warm);
        rec.timings.evaluation_wall_seconds = cache.evaluate(evaluator, proposals)?.as_secs_f64();
        self.warm = cache
            .warm_guides()
            .into_iter()
            .filter(|(_, w)| w.target.is_none())
            .map(|(name, w)| (name, w.guide))
            .collect();
        let chosen = crate::proposal::AKS.to_string();
        Ok(rec.finish(
            step,
            cache,
            chosen,
            false,
            Algorithm::Aks,
            false,
            Vec::new(),
        ))
    }
}
