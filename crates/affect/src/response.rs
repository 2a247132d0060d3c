//! The affective responses, Algorithms A1-A3 of Appendix A, as pure functions of the expected
//! appraisals (docs/reference-notes.md "Affective responses").

use crate::config::ResponseConfig;
use crate::proposal::{Algorithm, CA, E, EP, SR, SRE, SRP};
use appraise_idiom::Appraisals;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// An impasse detected by an affective response.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Impasse {
    /// No candidate offers progress above `P_z_p_lim` (A1, A2): the analogue of SOAR's
    /// "no-change" impasse.
    NoChange,
    /// The most informative explore mechanism offers no information above `P_z_i_lim` (A2).
    NoInformation,
}

/// What an affective response decided.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Effectuate `mechanism`; `fallback` when it is the constraint-avoidance backup.
    Effectuate {
        /// The mechanism's name.
        mechanism: String,
        /// Whether CA was taken because no candidate was accepted.
        fallback: bool,
    },
    /// A reflective response: run `Algorithm` now, in the same decision (A1 → A2, A2 → A3; for
    /// A3 the controller sets a backtracking path first).
    Reflect(Algorithm),
    /// A3: information can be obtained again: open a new state-tree branch, then effectuate
    /// `mechanism` (E/EP, or CA when E/EP fails the constraint rule).
    NewBranch {
        /// The mechanism's name.
        mechanism: String,
        /// Whether CA was taken because E/EP failed the constraint rule.
        fallback: bool,
    },
    /// A3: effectuate SR towards backtracking state `index` of the evaluated path states and drop
    /// it and every nearer state from the path.
    Backtrack {
        /// Index into the evaluated path states (0 = nearest).
        index: usize,
        /// The mechanism's name.
        mechanism: String,
    },
}

impl Verdict {
    /// The mechanism effectuated, if the verdict effectuates one.
    pub fn mechanism(&self) -> Option<&str> {
        match self {
            Verdict::Effectuate { mechanism, .. }
            | Verdict::NewBranch { mechanism, .. }
            | Verdict::Backtrack { mechanism, .. } => Some(mechanism),
            Verdict::Reflect(_) => None,
        }
    }
}

/// A verdict with the impasses detected on the way.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Response {
    /// What to do.
    pub verdict: Verdict,
    /// The impasses detected.
    pub impasses: Vec<Impasse>,
}

impl Response {
    fn take(mechanism: &str) -> Self {
        Self {
            verdict: Verdict::Effectuate {
                mechanism: mechanism.to_string(),
                fallback: false,
            },
            impasses: Vec::new(),
        }
    }
    fn fallback_to(ca: &str) -> Self {
        Self {
            verdict: Verdict::Effectuate {
                mechanism: ca.to_string(),
                fallback: true,
            },
            impasses: Vec::new(),
        }
    }
}

/// The expected appraisals of the mechanisms evaluated so far in a decision, by name.
pub type Expected = BTreeMap<String, Appraisals>;

fn get<'a>(ex: &'a Expected, name: &str) -> &'a Appraisals {
    ex.get(name)
        .unwrap_or_else(|| panic!("mechanism `{name}` was not evaluated"))
}

/// The constraint rule of Algorithms A1-A3: accept a mechanism when
/// `P(z_Ac = 1) ≥ P_z_C_lim` or `P(z_Ac = 1) ≥ P(z_Ac^{CA} = 1)`.
pub fn passes_constraints(
    config: &ResponseConfig,
    candidate: &Appraisals,
    ca: &Appraisals,
) -> bool {
    candidate.accumulated_constraints >= config.p_z_c_lim
        || candidate.accumulated_constraints >= ca.accumulated_constraints
}

/// `names` ordered by `key` descending; ties keep the given order (the proposal order).
fn by_descending<'n>(
    ex: &Expected,
    names: &[&'n str],
    key: impl Fn(&Appraisals) -> f64,
) -> Vec<&'n str> {
    let mut v = names.to_vec();
    v.sort_by(|a, b| key(get(ex, b)).total_cmp(&key(get(ex, a))));
    v
}

/// Algorithm A1 (state reach) over the evaluations of CA, SR, SRP, SRE.
///
/// No SR* with progress above `P_z_p_lim`: no-change impasse, reflect to A2. Else the SR*, most
/// desirable first, that are at least as desirable as SR and pass the
/// [constraint rule](passes_constraints); else CA.
pub fn respond_a1(config: &ResponseConfig, ex: &Expected) -> Response {
    let goal: Vec<&str> = [SR, SRP, SRE]
        .into_iter()
        .filter(|n| ex.contains_key(*n))
        .collect();
    respond_a1_by(config, ex, CA, &goal)
}

/// Algorithm A1 over the mechanisms of each role ([`respond_a1`] with the paper's names):
/// `ca` the constraint-avoidance mechanism, `goal` the goal-seeking ones in proposal order, the
/// first being the reference SR of the desirability rule.
pub fn respond_a1_by(config: &ResponseConfig, ex: &Expected, ca: &str, goal: &[&str]) -> Response {
    let dams = goal;
    if !dams.iter().any(|n| get(ex, n).progress > config.p_z_p_lim) {
        return Response {
            verdict: Verdict::Reflect(Algorithm::A2),
            impasses: vec![Impasse::NoChange],
        };
    }
    let ca_name = ca;
    let ca = get(ex, ca_name);
    let sr_desirability = get(ex, dams[0]).desirability;
    for name in by_descending(ex, dams, |a| a.desirability) {
        let a = get(ex, name);
        if a.desirability >= sr_desirability && passes_constraints(config, a, ca) {
            return Response::take(name);
        }
    }
    Response::fallback_to(ca_name)
}

/// Algorithm A2 (explore) over the evaluations of CA, E, EP (and SR when `goal_known`).
///
/// No E/EP with progress above `P_z_p_lim` (no-change) or the best information gain
/// `≤ P_z_i_lim` (no information): reflect to A3 (the controller sets a backtracking path). Else
/// E/EP most informative first; SR replaces the candidate when it gives at least
/// `(1 − P_z_i_Δ)` of its information gain and progress above `P_z_p_lim`; the first that passes
/// the [constraint rule](passes_constraints) is taken; else CA.
pub fn respond_a2(config: &ResponseConfig, ex: &Expected, goal_known: bool) -> Response {
    let goal: &[&str] = if goal_known { &[SR] } else { &[] };
    respond_a2_by(config, ex, CA, &[E, EP], goal.first().copied())
}

/// Algorithm A2 over the mechanisms of each role ([`respond_a2`] with the paper's names): `ca`,
/// the explorers `explore` (at least one) in proposal order, and the goal-seeking `sr` of the SR
/// rule when a goal is known.
pub fn respond_a2_by(
    config: &ResponseConfig,
    ex: &Expected,
    ca: &str,
    explore: &[&str],
    sr: Option<&str>,
) -> Response {
    let order = by_descending(ex, explore, |a| a.information_gain);
    let best = get(ex, order[0]);
    let mut impasses = Vec::new();
    if !explore
        .iter()
        .any(|n| get(ex, n).progress > config.p_z_p_lim)
    {
        impasses.push(Impasse::NoChange);
    }
    if best.information_gain <= config.p_z_i_lim {
        impasses.push(Impasse::NoInformation);
    }
    if !impasses.is_empty() {
        return Response {
            verdict: Verdict::Reflect(Algorithm::A3),
            impasses,
        };
    }
    let ca_name = ca;
    let ca = get(ex, ca_name);
    let sr_name = sr;
    let sr = sr_name.map(|n| get(ex, n));
    for name in order {
        let cand = get(ex, name);
        let chosen = match (sr_name, sr) {
            (Some(sr_name), Some(sr))
                if sr.information_gain >= cand.information_gain * (1.0 - config.p_z_i_delta)
                    && sr.progress > config.p_z_p_lim =>
            {
                sr_name
            }
            _ => name,
        };
        if passes_constraints(config, get(ex, chosen), ca) {
            return Response::take(chosen);
        }
    }
    Response::fallback_to(ca_name)
}

/// Algorithm A3 (backtracking) over the evaluations of CA, E, EP and SR towards the next path
/// states `backtracking` (their mechanism names, nearest first).
///
/// The most informative of E/EP offering information above `P_z_i_lim` and progress above
/// `P_z_p_lim`: open a new branch and take it if it passes the
/// [constraint rule](passes_constraints) (else CA). Otherwise the farthest path state whose SR
/// has desirability above `P_min_backtracking` and passes the constraint rule; else CA.
pub fn respond_a3(config: &ResponseConfig, ex: &Expected, backtracking: &[String]) -> Response {
    respond_a3_by(config, ex, CA, &[E, EP], backtracking)
}

/// Algorithm A3 over the mechanisms of each role ([`respond_a3`] with the paper's names): `ca`,
/// the explorers `explore` (at least one) in proposal order and the backtracking ones, nearest
/// path state first.
pub fn respond_a3_by(
    config: &ResponseConfig,
    ex: &Expected,
    ca: &str,
    explore: &[&str],
    backtracking: &[String],
) -> Response {
    let best_name = by_descending(ex, explore, |a| a.information_gain)[0];
    let best = get(ex, best_name);
    let ca_name = ca;
    let ca = get(ex, ca_name);
    if best.information_gain > config.p_z_i_lim && best.progress > config.p_z_p_lim {
        let ok = passes_constraints(config, best, ca);
        return Response {
            verdict: Verdict::NewBranch {
                mechanism: if ok { best_name } else { ca_name }.to_string(),
                fallback: !ok,
            },
            impasses: Vec::new(),
        };
    }
    for (index, name) in backtracking.iter().enumerate().rev() {
        let a = get(ex, name);
        if a.desirability > config.p_min_backtracking && passes_constraints(config, a, ca) {
            return Response {
                verdict: Verdict::Backtrack {
                    index,
                    mechanism: name.clone(),
                },
                impasses: Vec::new(),
            };
        }
    }
    Response::fallback_to(ca_name)
}
