//! Deliberate attention mechanisms (paper Section 6.2, Table 2) and the AKS idiom (Eq. 2).

use crate::appraisal::Target;
use serde::{Deserialize, Serialize};

/// A formula `Φ(τ)` combining appraisals with the approximate logic of Section 3.
///
/// Leaves are the raw appraisals at step `τ` (`z_p̃`, `z_ĩ`, `z_d` without the gating of Eq. 5-7);
/// [`Phi::Gated`] applies the gating as Table 2 does: `z_Ac` when `P(z_Ac = 1) < 1`, else the
/// inner formula.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phi {
    /// `z_Ac = 1`: the accumulated constraints up to `τ` (Eq. 4).
    AccumulatedConstraints,
    /// `z_c^τ = 1`: the constraints at `τ` alone.
    Constraint,
    /// `z_p^τ = 1`: progress.
    Progress,
    /// `z_i^τ = 1`: information gain.
    InformationGain,
    /// `z_d^τ = 1`: desirability of the mechanism's target (0 without one).
    Desirability,
    /// A constant probability.
    Constant(f64),
    /// A user appraisal `P(z_name = 1)`, provided by the planning model
    /// ([`PlanningModel::user_appraisal`](crate::PlanningModel::user_appraisal)); not gated
    /// (wrap it in [`Phi::Gated`] to gate it).
    User(String),
    /// Approximate AND of all operands.
    And(Vec<Phi>),
    /// Approximate OR of all operands.
    Or(Vec<Phi>),
    /// Complement.
    Not(Box<Phi>),
    /// `z_Ac` if `P(z_Ac = 1) < 1`, else the inner formula (Table 2, Eq. 5-7).
    Gated(Box<Phi>),
}

impl Phi {
    /// `Φ` gated as in Table 2.
    pub fn gated(inner: Phi) -> Phi {
        Phi::Gated(Box::new(inner))
    }

    /// The reference code's reading of Table 2 (docs/reference-notes.md Corrections 1): every
    /// gated conjunction of exactly two of `z_d`, `z_p`, `z_i` becomes their disjunction
    /// (`z_Ac` when `P(z_Ac = 1) < 1`, else `z_a ∨ z_b`); anything else is left as it is.
    pub fn table2_or(&self) -> Phi {
        let appraisal =
            |p: &Phi| matches!(p, Phi::Desirability | Phi::Progress | Phi::InformationGain);
        match self {
            Phi::Gated(inner) => match inner.as_ref() {
                Phi::And(v) if v.len() == 2 && v.iter().all(appraisal) => {
                    Phi::gated(Phi::Or(v.clone()))
                }
                _ => self.clone(),
            },
            _ => self.clone(),
        }
    }

    /// A user appraisal leaf.
    pub fn user(name: impl Into<String>) -> Phi {
        Phi::User(name.into())
    }

    /// Call `f` with the name of every [`Phi::User`] leaf.
    pub fn visit_user(&self, f: &mut impl FnMut(&str)) {
        match self {
            Phi::User(name) => f(name),
            Phi::And(v) | Phi::Or(v) => v.iter().for_each(|p| p.visit_user(f)),
            Phi::Not(p) | Phi::Gated(p) => p.visit_user(f),
            _ => {}
        }
    }

    /// Whether the formula reads desirability (so needs a target).
    pub fn uses_desirability(&self) -> bool {
        match self {
            Phi::Desirability => true,
            Phi::And(v) | Phi::Or(v) => v.iter().any(Phi::uses_desirability),
            Phi::Not(p) | Phi::Gated(p) => p.uses_desirability(),
            _ => false,
        }
    }
}

/// A deliberate attention mechanism: `p(x_A^τ | …) = Bernoulli(p(Φ(τ)))`.
///
/// Implement it to add a mechanism; the SVI engine and the controller take `&dyn
/// AttentionMechanism<DS>`.
pub trait AttentionMechanism<const DS: usize>: Send + Sync + std::fmt::Debug {
    /// A short name (`"CA"`, `"SR"`, …), used in logs and to derive random streams.
    fn name(&self) -> &str;
    /// `Φ(τ)` for `τ ∈ [t+1, T−1]`.
    fn intermediate(&self) -> &Phi;
    /// `Φ(T)` for the last step `τ = T`.
    fn last(&self) -> &Phi;
    /// The desirable state `Z_s^*` that [`Phi::Desirability`] refers to, if any.
    fn target(&self) -> Option<&Target<DS>> {
        None
    }
}

/// The mechanisms of the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MechanismKind {
    /// CA: `z_Ac` at every step.
    ConstraintAvoidance,
    /// SR(Z*): gated `z_d` at `T`.
    StateReach,
    /// SRP(Z*): gated `z_d ∧ z_p` at `T`.
    StateReachWithProgress,
    /// SRE(Z*): gated `z_d ∧ z_i` at `T`.
    StateReachWithExplore,
    /// E: gated `z_i` at `T`.
    Explore,
    /// EP: gated `z_i ∧ z_p` at `T`.
    ExploreWithProgress,
    /// AKS (Eq. 2): `(z_i ∨ z_p) ∧ z_c` at every step, no accumulation, no gating.
    ActiveKnowledgeSearch,
}

impl MechanismKind {
    /// The paper's abbreviation.
    pub fn short_name(self) -> &'static str {
        match self {
            MechanismKind::ConstraintAvoidance => "CA",
            MechanismKind::StateReach => "SR",
            MechanismKind::StateReachWithProgress => "SRP",
            MechanismKind::StateReachWithExplore => "SRE",
            MechanismKind::Explore => "E",
            MechanismKind::ExploreWithProgress => "EP",
            MechanismKind::ActiveKnowledgeSearch => "AKS",
        }
    }

    /// Whether the mechanism needs a target state.
    pub fn needs_target(self) -> bool {
        matches!(
            self,
            MechanismKind::StateReach
                | MechanismKind::StateReachWithProgress
                | MechanismKind::StateReachWithExplore
        )
    }

    /// `(Φ(τ < T), Φ(T))` of Table 2 / Eq. 2.
    pub fn formulas(self) -> (Phi, Phi) {
        use Phi::*;
        let ac = AccumulatedConstraints;
        match self {
            MechanismKind::ConstraintAvoidance => (ac.clone(), ac),
            MechanismKind::StateReach => (ac, Phi::gated(Desirability)),
            MechanismKind::StateReachWithProgress => {
                (ac, Phi::gated(And(vec![Desirability, Progress])))
            }
            MechanismKind::StateReachWithExplore => {
                (ac, Phi::gated(And(vec![Desirability, InformationGain])))
            }
            MechanismKind::Explore => (ac, Phi::gated(InformationGain)),
            MechanismKind::ExploreWithProgress => {
                (ac, Phi::gated(And(vec![InformationGain, Progress])))
            }
            MechanismKind::ActiveKnowledgeSearch => {
                let f = And(vec![Or(vec![InformationGain, Progress]), Constraint]);
                (f.clone(), f)
            }
        }
    }
}

/// One of the paper's mechanisms, with its target where it has one.
#[derive(Clone, Debug, PartialEq)]
pub struct StandardMechanism<const DS: usize> {
    kind: MechanismKind,
    name: String,
    intermediate: Phi,
    last: Phi,
    target: Option<Target<DS>>,
}

impl<const DS: usize> StandardMechanism<DS> {
    fn build(kind: MechanismKind, target: Option<Target<DS>>) -> Self {
        let (intermediate, last) = kind.formulas();
        Self {
            kind,
            name: kind.short_name().to_string(),
            intermediate,
            last,
            target,
        }
    }

    /// ConstraintAvoidance (CA).
    pub fn constraint_avoidance() -> Self {
        Self::build(MechanismKind::ConstraintAvoidance, None)
    }
    /// StateReach (SR) towards `target`.
    pub fn state_reach(target: Target<DS>) -> Self {
        Self::build(MechanismKind::StateReach, Some(target))
    }
    /// StateReachWithProgress (SRP) towards `target`.
    pub fn state_reach_with_progress(target: Target<DS>) -> Self {
        Self::build(MechanismKind::StateReachWithProgress, Some(target))
    }
    /// StateReachWithExplore (SRE) towards `target`.
    pub fn state_reach_with_explore(target: Target<DS>) -> Self {
        Self::build(MechanismKind::StateReachWithExplore, Some(target))
    }
    /// Explore (E).
    pub fn explore() -> Self {
        Self::build(MechanismKind::Explore, None)
    }
    /// ExploreWithProgress (EP).
    pub fn explore_with_progress() -> Self {
        Self::build(MechanismKind::ExploreWithProgress, None)
    }
    /// The AKS idiom's fixed mechanism (Eq. 2).
    pub fn active_knowledge_search() -> Self {
        Self::build(MechanismKind::ActiveKnowledgeSearch, None)
    }

    /// Mechanism `kind`; `target` is required exactly for the state-reach kinds.
    pub fn new(kind: MechanismKind, target: Option<Target<DS>>) -> Option<Self> {
        (kind.needs_target() == target.is_some()).then(|| Self::build(kind, target))
    }

    /// Give the mechanism a distinct name (e.g. `"SR[bt 3]"` for a backtracking target).
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Which of the paper's mechanisms this is.
    pub fn kind(&self) -> MechanismKind {
        self.kind
    }
}

impl<const DS: usize> AttentionMechanism<DS> for StandardMechanism<DS> {
    fn name(&self) -> &str {
        &self.name
    }
    fn intermediate(&self) -> &Phi {
        &self.intermediate
    }
    fn last(&self) -> &Phi {
        &self.last
    }
    fn target(&self) -> Option<&Target<DS>> {
        self.target.as_ref()
    }
}

/// A mechanism given by its two formulas: how a user defines one from data (e.g. a JSON config).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CustomMechanism<const DS: usize> {
    /// Its name.
    pub name: String,
    /// `Φ(τ < T)`.
    pub intermediate: Phi,
    /// `Φ(T)`.
    pub last: Phi,
    /// The target of [`Phi::Desirability`], if used.
    pub target: Option<Target<DS>>,
}

impl<const DS: usize> AttentionMechanism<DS> for CustomMechanism<DS> {
    fn name(&self) -> &str {
        &self.name
    }
    fn intermediate(&self) -> &Phi {
        &self.intermediate
    }
    fn last(&self) -> &Phi {
        &self.last
    }
    fn target(&self) -> Option<&Target<DS>> {
        self.target.as_ref()
    }
}
