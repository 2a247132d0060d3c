//! The affective responses, Algorithms A1-A3 of Appendix A, as pure functions of the expected
//! appraisals (docs/reference-notes.md "Affective responses").

use crate::config::ResponseConfig;
use crate::proposal::Algorithm;
use appraise_idiom::Appraisals;
use serde::{Deserialize, Serialize};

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

/// CA's appraisals, read at most once and only when asked for.
struct LazyCa<'n> {
    name: &'n str,
    read: Option<Appraisals>,
}

impl<'n> LazyCa<'n> {
    fn new(name: &'n str) -> Self {
        Self { name, read: None }
    }

    /// [`passes_constraints`], reading CA only when `candidate` is below `P_z_C_lim`.
    fn passes<E>(
        &mut self,
        config: &ResponseConfig,
        candidate: &Appraisals,
        read: &mut impl FnMut(&str) -> Result<Appraisals, E>,
    ) -> Result<bool, E> {
        if candidate.accumulated_constraints >= config.p_z_c_lim {
            return Ok(true);
        }
        let ca = self.get(read)?;
        Ok(passes_constraints(config, candidate, &ca))
    }

    fn get<E>(
        &mut self,
        read: &mut impl FnMut(&str) -> Result<Appraisals, E>,
    ) -> Result<Appraisals, E> {
        match self.read {
            Some(ca) => Ok(ca),
            None => Ok(*self.read.insert(read(self.name)?)),
        }
    }

    /// Fall back to CA, reading it (its action is the one taken).
    fn fallback<E>(
        &mut self,
        read: &mut impl FnMut(&str) -> Result<Appraisals, E>,
    ) -> Result<Response, E> {
        self.get(read)?;
        Ok(Response::fallback_to(self.name))
    }
}

/// `names` with their appraisals, read in the given order.
fn read_all<'n, E>(
    names: &[&'n str],
    read: &mut impl FnMut(&str) -> Result<Appraisals, E>,
) -> Result<Vec<(&'n str, Appraisals)>, E> {
    names.iter().map(|&n| Ok((n, read(n)?))).collect()
}

/// `v` ordered by `key` descending; ties keep the given order (the proposal order).
fn by_descending<'n>(
    v: &[(&'n str, Appraisals)],
    key: impl Fn(&Appraisals) -> f64,
) -> Vec<(&'n str, Appraisals)> {
    let mut v = v.to_vec();
    v.sort_by(|a, b| key(&b.1).total_cmp(&key(&a.1)));
    v
}

/// Algorithm A1 (state reach) over the mechanisms of each role: `ca` the constraint-avoidance
/// mechanism (CA), `goal` the goal-seeking ones in proposal order (the paper's SR, SRP, SRE), the
/// first being the reference SR of the desirability rule.
///
/// No SR* with progress `P(z_p = 1) > P_z_p_lim`: no-change impasse, reflect to A2. Else the SR*,
/// most desirable `P(z_d = 1)` first, that are at least as desirable as SR and pass the
/// [constraint rule](passes_constraints); else CA.
///
/// Each mechanism's expected appraisals are read from `read` when needed
/// ([`ResponseConfig::lazy_evaluation`]): every goal mechanism, and CA only when a candidate
/// below `P_z_C_lim` is tested or the response falls back to it, so the mechanism the response
/// names has always been read. `read`'s first error is returned.
pub fn respond_a1<E>(
    config: &ResponseConfig,
    read: &mut impl FnMut(&str) -> Result<Appraisals, E>,
    ca: &str,
    goal: &[&str],
) -> Result<Response, E> {
    let dams = read_all(goal, read)?;
    if !dams.iter().any(|(_, a)| a.progress > config.p_z_p_lim) {
        return Ok(Response {
            verdict: Verdict::Reflect(Algorithm::A2),
            impasses: vec![Impasse::NoChange],
        });
    }
    let mut lazy_ca = LazyCa::new(ca);
    let sr_desirability = dams[0].1.desirability;
    for (name, a) in by_descending(&dams, |a| a.desirability) {
        if a.desirability >= sr_desirability && lazy_ca.passes(config, &a, read)? {
            return Ok(Response::take(name));
        }
    }
    lazy_ca.fallback(read)
}

/// Algorithm A2 (explore) over `ca` (CA), the explorers `explore` (E, EP; at least one) in
/// proposal order and, when a goal is known, the goal-seeking `sr` (SR) of the SR rule.
///
/// No E/EP with progress above `P_z_p_lim` (no-change) or the best information gain
/// `P(z_i = 1) ≤ P_z_i_lim` (no information): reflect to A3 (the controller sets a backtracking
/// path `ℙ_BT`). Else E/EP most informative first; SR replaces the candidate when it gives at
/// least `(1 − P_z_i_Δ)` of its information gain and progress above `P_z_p_lim`; the first that
/// passes the [constraint rule](passes_constraints) is taken; else CA.
///
/// Reads every explorer, SR after the impasse tests, CA as [`respond_a1`] does.
pub fn respond_a2<E>(
    config: &ResponseConfig,
    read: &mut impl FnMut(&str) -> Result<Appraisals, E>,
    ca: &str,
    explore: &[&str],
    sr: Option<&str>,
) -> Result<Response, E> {
    let explorers = read_all(explore, read)?;
    let order = by_descending(&explorers, |a| a.information_gain);
    let best = order[0].1;
    let mut impasses = Vec::new();
    if !explorers.iter().any(|(_, a)| a.progress > config.p_z_p_lim) {
        impasses.push(Impasse::NoChange);
    }
    if best.information_gain <= config.p_z_i_lim {
        impasses.push(Impasse::NoInformation);
    }
    if !impasses.is_empty() {
        return Ok(Response {
            verdict: Verdict::Reflect(Algorithm::A3),
            impasses,
        });
    }
    let sr = match sr {
        Some(n) => Some((n, read(n)?)),
        None => None,
    };
    let mut lazy_ca = LazyCa::new(ca);
    for (name, cand) in order {
        let chosen = match sr {
            Some((sr_name, sr))
                if sr.information_gain >= cand.information_gain * (1.0 - config.p_z_i_delta)
                    && sr.progress > config.p_z_p_lim =>
            {
                (sr_name, sr)
            }
            _ => (name, cand),
        };
        if lazy_ca.passes(config, &chosen.1, read)? {
            return Ok(Response::take(chosen.0));
        }
    }
    lazy_ca.fallback(read)
}

/// Algorithm A3 (backtracking) over `ca` (CA), the explorers `explore` (E, EP; at least one) in
/// proposal order and SR towards the next path states of `ℙ_BT`, `backtracking` (their mechanism
/// names, nearest first).
///
/// The most informative of E/EP offering information above `P_z_i_lim` and progress above
/// `P_z_p_lim`: open a new branch (`create_new_state_branch()`) and take it if it passes the
/// [constraint rule](passes_constraints) (else CA). Otherwise the farthest path state whose SR
/// has desirability above `P_min_backtracking` and passes the constraint rule; else CA.
///
/// Reads every explorer; the backtracking SRs only when no new branch is opened, farthest first,
/// up to the one taken; CA as [`respond_a1`] does.
pub fn respond_a3<E>(
    config: &ResponseConfig,
    read: &mut impl FnMut(&str) -> Result<Appraisals, E>,
    ca: &str,
    explore: &[&str],
    backtracking: &[String],
) -> Result<Response, E> {
    let explorers = read_all(explore, read)?;
    let (best_name, best) = by_descending(&explorers, |a| a.information_gain)[0];
    let mut lazy_ca = LazyCa::new(ca);
    if best.information_gain > config.p_z_i_lim && best.progress > config.p_z_p_lim {
        // A candidate that fails the rule was tested against CA, so CA has been read.
        let ok = lazy_ca.passes(config, &best, read)?;
        return Ok(Response {
            verdict: Verdict::NewBranch {
                mechanism: if ok { best_name } else { ca }.to_string(),
                fallback: !ok,
            },
            impasses: Vec::new(),
        });
    }
    for (index, name) in backtracking.iter().enumerate().rev() {
        let a = read(name)?;
        if a.desirability > config.p_min_backtracking && lazy_ca.passes(config, &a, read)? {
            return Ok(Response {
                verdict: Verdict::Backtrack {
                    index,
                    mechanism: name.clone(),
                },
                impasses: Vec::new(),
            });
        }
    }
    lazy_ca.fallback(read)
}
