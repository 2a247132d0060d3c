//! The thresholds of the affective responses (paper Appendix A).

use serde::{Deserialize, Serialize};

/// The thresholds of Algorithms A1-A3 (docs/reference-notes.md "Experiment settings", "Responses").
///
/// Build one with [`ResponseConfig::paper`] or deserialise it (unknown fields are rejected), then
/// [`validate`](ResponseConfig::validate) it; the controllers validate on construction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResponseConfig {
    /// `P_z_p_lim`: a mechanism offers progress when `P(z_p = 1) > P_z_p_lim` (0.5). No
    /// state-reach (A1) or explore (A2) mechanism above it is the "no-change" impasse.
    pub p_z_p_lim: f64,
    /// `P_z_i_lim`: information can be gained when `P(z_i = 1) > P_z_i_lim` (0.0). The best
    /// explore mechanism at or below it is the "no information" impasse of A2.
    pub p_z_i_lim: f64,
    /// `P_z_i_Δ`: A2 takes StateReach instead of an explore mechanism when SR offers at least
    /// `(1 − P_z_i_Δ)` of its information gain (0.25).
    pub p_z_i_delta: f64,
    /// `P_z_C_lim`: a mechanism passes the constraint rule when `P(z_Ac = 1) ≥ P_z_C_lim` (0.95)
    /// or `P(z_Ac = 1) ≥` that of ConstraintAvoidance.
    pub p_z_c_lim: f64,
    /// `P_min_backtracking` (`p_BT,min`): a backtracking state is a candidate only when SR towards
    /// it has desirability `> P_min_backtracking` (0.1).
    pub p_min_backtracking: f64,
    /// `T_BT`: how many of the next states of the backtracking path A3 evaluates (2).
    pub max_backtracking_evaluations: usize,
    /// Which states leave the backtracking path when A3 heads for one of them.
    #[serde(default)]
    pub path_consumption: PathConsumption,
    /// Whether a random backtracking path (every path after the first) may lead back to the
    /// start while the tree does not fork there, i.e. whether "leaf" is read in the undirected
    /// sense, where the start with one child is a leaf too (default `true`). With `false` only
    /// nodes without children are leaves, and once the first path back to the start has been
    /// interrupted by a new branch the start is never aimed for again. See docs/DEVIATIONS.md.
    #[serde(default = "default_true")]
    pub start_is_leaf: bool,
    /// Where a new backtracking path leads (default: the paper's rule).
    #[serde(default)]
    pub backtracking_target: BacktrackingTarget,
    /// Beyond the paper: when a new backtracking path is set, cut out its loops with
    /// `StateTree::shortcut_path` at this radius (in state
    /// units, metres for the navigation robot). Default 0: the path retraces every visited
    /// state, as in the paper.
    #[serde(default)]
    pub path_shortcut_radius: f64,
    /// Beyond the paper: sighted backtracking (default off). While backtracking, the path is cut
    /// to the farthest path state within [`SightedBacktracking::range`] whose straight way from
    /// the current state is known to be clear
    /// ([`ModelQueries::way_is_clear`](crate::ModelQueries::way_is_clear)), and SR
    /// aims at most [`SightedBacktracking::step`] along such a way.
    #[serde(default)]
    pub sighted_backtracking: Option<SightedBacktracking>,
    /// Beyond the paper: when A3 falls back to ConstraintAvoidance because no state of the
    /// backtracking path qualifies (none desirable above `P_min_backtracking` that passes the
    /// constraint rule), drop the path, so that the next A3 sets a new one from where the robot
    /// is (for frontier backtracking: the way from here to the nearest frontier). Default
    /// `false`, the paper's rule: A3 keeps the path, and while no state on it qualifies it takes
    /// CA at every decision.
    #[serde(default)]
    pub replan_after_fallback: bool,
    /// Beyond the paper, exact: evaluate ConstraintAvoidance (CA) and the backtracking
    /// StateReach mechanisms of A3 only when the response reads them (default `false`: every
    /// proposed mechanism is evaluated, as in the paper). A1-A3 read CA only when they test a
    /// candidate below `P_z_C_lim` against the [constraint rule](crate::response::passes_constraints) or
    /// fall back to CA, and A3 reads the backtracking mechanisms only when it opens no new
    /// branch, farthest first up to the one it takes
    /// ([`respond_a3`](crate::response::respond_a3)). The information a state records for
    /// backtracking is decided the same way
    /// (`EvaluationCache::promise`): a mechanism is evaluated
    /// for it only when its value could move a value the backtracking target reads across
    /// `P_z_i_lim`.
    ///
    /// Each mechanism draws from its own random stream, so decisions, actions and runs are the
    /// same as with `false` (tested). What differs: the decision records list only the
    /// mechanisms evaluated, a state's recorded information is the largest of those (on the
    /// same side of `P_z_i_lim` as the full one), on several threads a mechanism read late is
    /// evaluated after the others instead of beside them, and with `svi.warm_start` a mechanism
    /// starts cold after a decision that did not evaluate it.
    #[serde(default)]
    pub lazy_evaluation: bool,
    /// Beyond the paper: what the distances of the state tree are measured on: the path
    /// shortcuts ([`path_shortcut_radius`](Self::path_shortcut_radius)), sighted backtracking
    /// ([`sighted_backtracking`](Self::sighted_backtracking)) and the spread rule
    /// ([`consume_within_spread`](Self::consume_within_spread)). Default [`Metric::State`]
    /// (the paper's: the state means in their [`StateSpace`](appraise_idiom::StateSpace)).
    #[serde(default, skip_serializing_if = "Metric::is_state")]
    pub metric: Metric,
    /// Beyond the paper (default `None`, the paper's rule): before A3 evaluates the backtracking
    /// path, the path states nearest first that lie within `k` spreads of the current state
    /// leave the path (the cursor moves to the last of them), for `Some(k)`. The spread is
    /// that of the current state on the [`metric`](Self::metric)'s coordinates: the largest
    /// distance one standard deviation along any state coordinate moves them (on the goal
    /// coordinates of an arm, the end effector's). Such a state is as good as reached: SR
    /// towards it cannot become desirable above `P_min_backtracking` (its KL baseline is about
    /// as small as the prediction's own spread), so it would never be taken, never consumed, and
    /// A3 would fall back to ConstraintAvoidance decision after decision. When a new path's
    /// states all lie within the spread, its last one stays.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub consume_within_spread: Option<f64>,
}

/// What the controller's distances are measured on ([`ResponseConfig::metric`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// The state means in the states' [`StateSpace`](appraise_idiom::StateSpace) (the paper's;
    /// metres for the navigation robot). A distance then depends on the units given to every
    /// state coordinate, e.g. a heading's.
    #[default]
    State,
    /// The goal coordinates `g(z)` of the state means
    /// ([`ModelQueries::goal_coordinates`](crate::ModelQueries::goal_coordinates))
    /// in the planning model's goal space
    /// ([`ModelQueries::goal_space`](crate::ModelQueries::goal_space)): metres for a
    /// mobile base whatever the unit of its heading.
    GoalCoordinates,
}

impl Metric {
    fn is_state(&self) -> bool {
        *self == Metric::State
    }
}

/// The parameters of sighted backtracking ([`ResponseConfig::sighted_backtracking`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SightedBacktracking {
    /// How far (in state units, metres for the navigation robot) a path state may be for the
    /// path to be cut to it.
    pub range: f64,
    /// How far along a clear way the SR target `p(Z_s^*)` of a backtracking state is put at most
    /// (the state's own distribution when it is nearer), so that its desirability stays
    /// reachable within one planning horizon; the state stays the next target until SR aims at
    /// the state itself.
    pub step: f64,
}

/// Where `set_path_to_backtrack()` leads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BacktrackingTarget {
    /// The paper's rule: the first path back to the start, later ones to a random other leaf.
    #[default]
    RandomLeaf,
    /// Beyond the paper: to the most recently visited state where some mechanism expected
    /// information gain above `P_z_i_lim`, forgetting a state's promise once the robot is back
    /// there and finds none; the paper's rule when no such state is left.
    Informative,
    /// Beyond the paper: as `Informative`, but a state counts only for information the robot
    /// could obtain from it: offered by E, EP or a goal-directed SR* whose expected progress
    /// exceeds `P_z_p_lim` and which passes the constraint rule, the same condition under which
    /// A3 opens a new branch. When no such state is left, the most recent state with any
    /// information (as `Informative`), then the paper's rule.
    Obtainable,
    /// Beyond the paper: to the most recently visited state that promised obtainable
    /// information when the robot was last there (as `Obtainable`) *and* at which the memory as
    /// it is now still offers information above `P_z_i_lim` (appraised again with
    /// [`ModelQueries::information_at`](crate::ModelQueries::information_at)), so
    /// promises the robot has since fulfilled elsewhere are dropped. When no such state is left,
    /// as `Obtainable` (which falls back to `Informative`, then to the paper's rule). Meant to be
    /// used with [`ResponseConfig::sighted_backtracking`]: a target beyond the stale promises is
    /// often in sight, so the robot goes there straight instead of retracing its way.
    Reappraised,
    /// Beyond the paper: along the way the memory knows to the nearest place where information
    /// is to be had and the robot has not been
    /// ([`ModelQueries::way_to_information`](crate::ModelQueries::way_to_information):
    /// for the navigation robot the nearest frontier of its belief map). The way's states join
    /// the state tree as a new branch of planned states growing from the robot's state
    /// (`StateTree::set_path_through`), so A3 follows them
    /// as it follows visited ones. When the memory knows of no such place, as `Reappraised`.
    Frontier,
}

fn default_true() -> bool {
    true
}

/// Which states leave the backtracking path `ℙ_BT` when A3 takes path state `k` (path states are
/// numbered nearest first). The paper's pseudo-code and docs/reference-notes.md ("dropping the reached
/// states") read differently here; the choice decides whether backtracking keeps pace with the
/// robot, so it is configurable (docs/DEVIATIONS.md has the measurements).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PathConsumption {
    /// The states nearer than `k` leave the path (the robot passes them on its way); `k` stays as
    /// the next intermediate target until a farther state is taken, except the last state of the
    /// path, which leaves when taken. The robot keeps aiming one to `T_BT` states ahead.
    #[default]
    Passed,
    /// Algorithm A3 as printed, `ℙ_BT ← ℙ_BT \ DAMS`: candidates are tried farthest first and
    /// accumulated in `DAMS`, so `k` and the farther candidates tried before it leave; nearer
    /// states stay. A passed state can then linger at the front of the path, and once it is the
    /// last one left and out of reach, A3 falls back to CA for ever.
    Considered,
    /// `k` and every nearer state leave. The path then shrinks by up to `T_BT` states per decision
    /// while the robot covers about one, so the next targets drift out of reach.
    ChosenAndNearer,
}

impl Default for ResponseConfig {
    fn default() -> Self {
        Self::paper()
    }
}

/// An invalid configuration value: the field and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid response parameter `{field}`: {reason}")]
#[non_exhaustive]
pub struct ConfigError {
    /// The field name.
    pub field: &'static str,
    /// Why it is invalid.
    pub reason: String,
}

impl ConfigError {
    fn new(field: &'static str, reason: impl Into<String>) -> Self {
        Self {
            field,
            reason: reason.into(),
        }
    }
}

impl ResponseConfig {
    /// The settings of every experiment of the paper.
    pub fn paper() -> Self {
        Self {
            p_z_p_lim: 0.5,
            p_z_i_lim: 0.0,
            p_z_i_delta: 0.25,
            p_z_c_lim: 0.95,
            p_min_backtracking: 0.1,
            max_backtracking_evaluations: 2,
            path_consumption: PathConsumption::Passed,
            start_is_leaf: true,
            backtracking_target: BacktrackingTarget::RandomLeaf,
            path_shortcut_radius: 0.0,
            sighted_backtracking: None,
            replan_after_fallback: false,
            lazy_evaluation: false,
            metric: Metric::State,
            consume_within_spread: None,
        }
    }

    /// Check every field; the error names the first bad one.
    ///
    /// Probabilities must lie in `[0, 1]`; `P_z_i_lim` in `[0, 1)` (otherwise information could
    /// never be gained); `max_backtracking_evaluations` at least 1.
    pub fn validate(&self) -> Result<(), ConfigError> {
        for (field, v) in [
            ("p_z_p_lim", self.p_z_p_lim),
            ("p_z_i_delta", self.p_z_i_delta),
            ("p_z_c_lim", self.p_z_c_lim),
            ("p_min_backtracking", self.p_min_backtracking),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(ConfigError::new(
                    field,
                    format!("must be a probability in [0, 1], got {v}"),
                ));
            }
        }
        if !(0.0..1.0).contains(&self.p_z_i_lim) {
            return Err(ConfigError::new(
                "p_z_i_lim",
                format!("must be in [0, 1), got {}", self.p_z_i_lim),
            ));
        }
        if !(self.path_shortcut_radius.is_finite() && self.path_shortcut_radius >= 0.0) {
            return Err(ConfigError::new(
                "path_shortcut_radius",
                format!(
                    "must be a finite non-negative distance, got {}",
                    self.path_shortcut_radius
                ),
            ));
        }
        if let Some(sight) = self.sighted_backtracking {
            for (field, v) in [
                ("sighted_backtracking.range", sight.range),
                ("sighted_backtracking.step", sight.step),
            ] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(ConfigError::new(
                        field,
                        format!("must be a finite positive distance, got {v}"),
                    ));
                }
            }
        }
        if let Some(k) = self.consume_within_spread
            && !(k.is_finite() && k >= 0.0)
        {
            return Err(ConfigError::new(
                "consume_within_spread",
                format!("must be a finite non-negative number of spreads, got {k}"),
            ));
        }
        if self.max_backtracking_evaluations == 0 {
            return Err(ConfigError::new(
                "max_backtracking_evaluations",
                "must be at least 1",
            ));
        }
        Ok(())
    }
}
