//! The evaluations of one decision, by mechanism name ([`EvaluationCache`]), and the fitted
//! guides kept for the next decision's warm starts ([`WarmGuide`]).

use super::DecisionError;
use crate::evaluator::{EvaluationRequest, MechanismEvaluator};
use crate::proposal::ProposedMechanism;
use crate::record::{MechanismRecord, TargetRecord};
use appraise_idiom::{IsoGaussian, Target, name_stream, stream_rng};
use appraise_svi::Evaluation;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// A mechanism's fitted guide of one decision, kept for a warm start of the same mechanism
/// with the same target in the next ([`appraise_svi::WarmStart`]).
#[derive(Clone, Debug, PartialEq)]
pub struct WarmGuide<const DS: usize> {
    /// The mechanism's target `p(Z_s^*)`, if it has one.
    pub target: Option<IsoGaussian<DS>>,
    /// The fitted guide ([`Evaluation::guide`]).
    pub guide: Vec<f64>,
}

/// The evaluations of one decision, by mechanism name: a reflective response that moves to
/// another algorithm reuses what was evaluated already.
#[derive(Debug)]
pub struct EvaluationCache<const DS: usize, const DA: usize> {
    pub(super) seed: u64,
    /// The evaluations, in the order their mechanisms were first proposed (`seq`).
    pub(super) entries: Vec<(ProposedMechanism<DS>, Evaluation<DS, DA>)>,
    pub(super) seqs: Vec<usize>,
    pub(super) index: BTreeMap<String, usize>,
    pub(super) warm: BTreeMap<String, WarmGuide<DS>>,
    /// The proposals kept for evaluation on demand ([`ResponseConfig::lazy_evaluation`]), with
    /// their `seq`.
    pub(super) deferred: Vec<(usize, ProposedMechanism<DS>)>,
    pub(super) next_seq: usize,
}

impl<const DS: usize, const DA: usize> EvaluationCache<DS, DA> {
    /// An empty cache for the decision with seed `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            seed,
            entries: Vec::new(),
            seqs: Vec::new(),
            index: BTreeMap::new(),
            warm: BTreeMap::new(),
            deferred: Vec::new(),
            next_seq: 0,
        }
    }

    /// The previous decision's fitted guides by mechanism name: a mechanism evaluated here with
    /// the same target starts from its guide ([`EvaluationRequest::warm`](crate::EvaluationRequest::warm)).
    pub fn with_warm_guides(mut self, guides: BTreeMap<String, WarmGuide<DS>>) -> Self {
        self.warm = guides;
        self
    }

    /// The fitted guides of this decision's evaluations, by mechanism name, for the next.
    pub fn warm_guides(&self) -> BTreeMap<String, WarmGuide<DS>> {
        self.entries
            .iter()
            .filter(|(_, e)| !e.guide.is_empty())
            .map(|(p, e)| {
                let w = WarmGuide {
                    target: p.mechanism.target().map(|t| t.distribution),
                    guide: e.guide.clone(),
                };
                (p.name().to_string(), w)
            })
            .collect()
    }

    /// Deliberate attention evaluation: evaluate every proposed mechanism not evaluated yet in
    /// this decision, in parallel (rayon), each with its own random stream
    /// `stream_rng(seed, name_stream(name))`, so the results depend on neither the thread count
    /// nor the order. Returns the wall time.
    ///
    /// Every mechanism is first [checked](crate::ModelQueries::check), and every evaluation must
    /// carry its mechanism's name: otherwise an error, and nothing is cached.
    pub fn evaluate(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        proposals: Vec<ProposedMechanism<DS>>,
    ) -> Result<Duration, DecisionError> {
        self.evaluate_deferring(evaluator, proposals, |_| false)
    }

    /// [`evaluate`](Self::evaluate), but the new proposals for which `later` holds are
    /// [deferred](Self::defer) instead (still numbered in proposal order, so that the
    /// evaluations and records keep the order `evaluate` gives them).
    pub fn evaluate_deferring(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        proposals: Vec<ProposedMechanism<DS>>,
        later: impl Fn(&ProposedMechanism<DS>) -> bool,
    ) -> Result<Duration, DecisionError> {
        let mut todo: Vec<(usize, ProposedMechanism<DS>)> = Vec::new();
        for p in proposals {
            if self.index.contains_key(p.name())
                || todo.iter().any(|(_, q)| q.name() == p.name())
                || (later(&p) && self.is_deferred(p.name()))
            {
                continue;
            }
            // A deferred proposal of this name was the first: it is the one evaluated.
            let numbered = match self.deferred.iter().position(|(_, q)| q.name() == p.name()) {
                Some(i) => self.deferred.remove(i),
                None => {
                    self.next_seq += 1;
                    (self.next_seq - 1, p)
                }
            };
            if later(&numbered.1) {
                self.deferred.push(numbered);
            } else {
                todo.push(numbered);
            }
        }
        self.evaluate_numbered(evaluator, todo)
    }

    /// Evaluate `todo` (new names, with their `seq`) in parallel and keep the evaluations in
    /// `seq` order.
    pub(super) fn evaluate_numbered(
        &mut self,
        evaluator: &dyn MechanismEvaluator<DS, DA>,
        todo: Vec<(usize, ProposedMechanism<DS>)>,
    ) -> Result<Duration, DecisionError> {
        let start = Instant::now();
        if todo.is_empty() {
            return Ok(start.elapsed());
        }
        let (seqs, todo): (Vec<usize>, Vec<ProposedMechanism<DS>>) = todo.into_iter().unzip();
        for p in &todo {
            evaluator
                .model()
                .check(p.mechanism.as_ref())
                .map_err(|reason| DecisionError::Unevaluable {
                    mechanism: p.name().to_string(),
                    reason,
                })?;
        }
        let seed = self.seed;
        let warm = &self.warm;
        let results: Vec<Evaluation<DS, DA>> = todo
            .par_iter()
            .map(|p| {
                let mut rng = stream_rng(seed, name_stream(p.name()));
                let target = p.mechanism.target().map(|t| t.distribution);
                let request = EvaluationRequest {
                    warm: warm
                        .get(p.name())
                        .filter(|w| w.target == target)
                        .map(|w| w.guide.as_slice()),
                    ..EvaluationRequest::new(p.mechanism.as_ref())
                };
                evaluator.evaluate(&request, &mut rng)
            })
            .collect();
        if let Some((p, e)) = todo
            .iter()
            .zip(&results)
            .find(|(p, e)| e.mechanism != p.name())
        {
            return Err(DecisionError::MisnamedEvaluation {
                asked: p.name().to_string(),
                returned: e.mechanism.clone(),
            });
        }
        let mut all: Vec<(usize, (ProposedMechanism<DS>, Evaluation<DS, DA>))> =
            std::mem::take(&mut self.seqs)
                .into_iter()
                .zip(std::mem::take(&mut self.entries))
                .chain(seqs.into_iter().zip(todo.into_iter().zip(results)))
                .collect();
        all.sort_by_key(|(seq, _)| *seq);
        (self.seqs, self.entries) = all.into_iter().unzip();
        self.index = self
            .entries
            .iter()
            .enumerate()
            .map(|(i, (p, _))| (p.name().to_string(), i))
            .collect();
        Ok(start.elapsed())
    }

    /// The expected appraisals by name.
    #[cfg(test)]
    pub fn expected(&self) -> BTreeMap<String, appraise_idiom::Appraisals> {
        self.entries
            .iter()
            .map(|(p, e)| (p.name().to_string(), e.expected))
            .collect()
    }

    /// The proposal and evaluation of `name`.
    pub fn get(&self, name: &str) -> Option<&(ProposedMechanism<DS>, Evaluation<DS, DA>)> {
        self.index.get(name).map(|&i| &self.entries[i])
    }

    /// Records of every evaluation, in evaluation order.
    pub fn records(&self) -> Vec<MechanismRecord> {
        self.entries
            .iter()
            .map(|(p, e)| MechanismRecord {
                name: p.name().to_string(),
                kind: p.kind,
                role: p.role,
                proposed_by: p.proposed_by,
                target: p.mechanism.target().map(TargetRecord::from),
                expected: e.expected,
                inference_seconds: e.inference_time.as_secs_f64(),
                appraisal_seconds: e.appraisal_time.as_secs_f64(),
            })
            .collect()
    }

    /// The targets of the evaluated mechanisms, by name, in evaluation order.
    pub fn targets(&self) -> Vec<(String, Target<DS>)> {
        self.entries
            .iter()
            .filter_map(|(p, _)| p.mechanism.target().map(|t| (p.name().to_string(), *t)))
            .collect()
    }

    /// The evaluations, in evaluation order.
    pub fn into_evaluations(self) -> Vec<Evaluation<DS, DA>> {
        self.entries.into_iter().map(|(_, e)| e).collect()
    }
}
