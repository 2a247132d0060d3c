use super::*;

type Eval = ScriptedEvaluator<2, 2>;

fn state(x: f64) -> IsoGaussian<2> {
    IsoGaussian::new(Vector2::new(x, 0.0), 0.2 / 3.0)
}

fn input(x: f64, goal: bool, seed: u64) -> DecisionInput<2> {
    DecisionInput {
        state: state(x),
        goal: goal.then(|| IsoGaussian::new(Vector2::new(10.0, 0.0), 0.5 / 3.0)),
        seed,
    }
}

fn act(k: f64) -> SVector<f64, 2> {
    Vector2::new(k, -k)
}

/// An evaluator where every mechanism has a distinct action and zero appraisals.
fn base() -> Eval {
    let mut e = Eval::new();
    for (k, n) in [CA, SR, SRP, SRE, E, EP, AKS].iter().enumerate() {
        e.set(*n, ap(0.0, 0.0, 0.0, 0.0), vec![act(k as f64)]);
    }
    e
}

/// A1 finds SR reachable.
fn reachable(e: &mut Eval) {
    e.set(CA, ap(0.9, 0.0, 0.0, 0.0), vec![act(0.0)]);
    e.set(SR, ap(SAFE, 0.6, 0.9, 0.0), vec![act(1.0)]);
    e.set(SRP, ap(SAFE, 0.5, 0.9, 0.0), vec![act(2.0)]);
    e.set(SRE, ap(SAFE, 0.4, 0.9, 0.0), vec![act(3.0)]);
}

/// A1 hits the no-change impasse.
fn stuck_goal(e: &mut Eval) {
    e.set(SR, ap(SAFE, 0.6, 0.1, 0.0), vec![act(1.0)]);
    e.set(SRP, ap(SAFE, 0.5, 0.1, 0.0), vec![act(2.0)]);
    e.set(SRE, ap(SAFE, 0.4, 0.1, 0.0), vec![act(3.0)]);
}

/// A2 can explore with E.
fn explorable(e: &mut Eval) {
    e.set(CA, ap(0.9, 0.0, 0.0, 0.0), vec![act(0.0)]);
    e.set(E, ap(SAFE, 0.0, 0.9, 0.5), vec![act(4.0)]);
    e.set(EP, ap(SAFE, 0.0, 0.9, 0.3), vec![act(5.0)]);
}

/// A2 finds no information.
fn exhausted(e: &mut Eval) {
    e.set(CA, ap(0.9, 0.0, 0.0, 0.0), vec![act(0.0)]);
    e.set(E, ap(SAFE, 0.0, 0.9, 0.0), vec![act(4.0)]);
    e.set(EP, ap(SAFE, 0.0, 0.9, 0.0), vec![act(5.0)]);
}

fn controller() -> AffectiveController<2> {
    AffectiveController::new(ResponseConfig::paper()).unwrap()
}

fn controller_targeting(backtracking_target: crate::BacktrackingTarget) -> AffectiveController<2> {
    AffectiveController::new(ResponseConfig {
        backtracking_target,
        ..ResponseConfig::paper()
    })
    .unwrap()
}

fn controller_consuming(path_consumption: crate::PathConsumption) -> AffectiveController<2> {
    AffectiveController::new(ResponseConfig {
        path_consumption,
        ..ResponseConfig::paper()
    })
    .unwrap()
}

#[test]
fn first_decision_a1_with_goal_a2_without() {
    let mut e = base();
    reachable(&mut e);
    explorable(&mut e);
    let mut c = controller();
    let d = c.decide(&input(0.0, true, 1), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A1]);
    assert_eq!(d.record.chosen, SR);
    assert_eq!(d.action, act(1.0));
    assert_eq!(d.record.action, vec![1.0, -1.0]);
    assert_eq!(d.record.next_algorithm, Algorithm::A1);
    let names: Vec<_> = d
        .record
        .mechanisms
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(names, vec![CA, SR, SRP, SRE]);

    let mut c = controller();
    let d = c.decide(&input(0.0, false, 1), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A2]);
    assert_eq!(d.record.chosen, E);
    let names: Vec<_> = d
        .record
        .mechanisms
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(names, vec![CA, E, EP]);
}

#[test]
fn reflective_chain_reuses_evaluations() {
    let mut e = base();
    stuck_goal(&mut e);
    exhausted(&mut e);
    let mut c = controller();
    // Build some history first (A2 exploring without a goal).
    let mut e2 = base();
    explorable(&mut e2);
    for x in 0..3 {
        c.decide(&input(x as f64, false, 10 + x), &e2);
    }
    e.clear_calls();
    // Now the goal is known, A2 starts (last mechanism E) ... force A1 by a fresh controller
    // with history: use a goal from the start instead.
    let mut c = controller();
    let mut e1 = base();
    reachable(&mut e1);
    c.decide(&input(0.0, true, 20), &e1);
    c.decide(&input(1.0, true, 21), &e1);
    let d = c.decide(&input(2.0, true, 22), &e);
    assert_eq!(
        d.record.algorithms,
        vec![Algorithm::A1, Algorithm::A2, Algorithm::A3]
    );
    let impasses: Vec<_> = d
        .record
        .impasses
        .iter()
        .map(|i| (i.algorithm, i.impasse))
        .collect();
    assert_eq!(
        impasses,
        vec![
            (Algorithm::A1, Impasse::NoChange),
            (Algorithm::A2, Impasse::NoInformation)
        ]
    );
    // Every name evaluated once: CA and SR shared between the algorithms.
    let mut calls = e.calls();
    calls.sort();
    let mut dedup = calls.clone();
    dedup.dedup();
    assert_eq!(calls, dedup, "no mechanism evaluated twice in one decision");
    let names: Vec<_> = d
        .record
        .mechanisms
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(
        names,
        vec![CA, SR, SRP, SRE, E, EP, "SR[bt 1]", "SR[bt 0]"],
        "A2 reuses CA and SR, A3 reuses CA, E, EP"
    );
    assert_eq!(
        d.record
            .mechanism("SR[bt 1]")
            .unwrap()
            .target
            .as_ref()
            .map(|t| t.mean.clone()),
        Some(vec![1.0, 0.0])
    );
    // Unscripted backtracking SRs have zero desirability: CA, A3 kept.
    assert_eq!(d.record.chosen, CA);
    assert!(d.record.fallback);
    assert_eq!(d.record.next_algorithm, Algorithm::A3);
    // The first backtracking path leads back to the start.
    assert_eq!(d.record.backtracking_path, vec![1, 0]);
}

#[test]
fn transitions_of_figure_4() {
    // A1 takes SRP -> next A1.
    let mut e = base();
    reachable(&mut e);
    e.set(SRP, ap(SAFE, 0.9, 0.9, 0.0), vec![act(2.0)]);
    let mut c = controller();
    let d = c.decide(&input(0.0, true, 1), &e);
    assert_eq!(
        (d.record.chosen.as_str(), d.record.next_algorithm),
        (SRP, Algorithm::A1)
    );
    // A1 falls back to CA -> A1 again.
    for n in [SR, SRP, SRE] {
        e.set(n, ap(RISKY, 0.9, 0.9, 0.0), vec![act(1.0)]);
    }
    let d = c.decide(&input(0.1, true, 2), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A1]);
    assert_eq!(
        (d.record.chosen.as_str(), d.record.next_algorithm),
        (CA, Algorithm::A1)
    );
    // A1 impasse -> A2 takes SR (informative enough, progress) -> next A1.
    let mut e = base();
    stuck_goal(&mut e);
    explorable(&mut e);
    e.set(SR, ap(SAFE, 0.6, 0.1, 0.45), vec![act(1.0)]);
    let d = c.decide(&input(0.2, true, 3), &e);
    // SR has progress 0.1: the SR-instead-of-explore rule does not apply; E is taken.
    assert_eq!(d.record.algorithms, vec![Algorithm::A1, Algorithm::A2]);
    assert_eq!(
        (d.record.chosen.as_str(), d.record.next_algorithm),
        (E, Algorithm::A2)
    );
    // Next decision starts in A2; SR now informative and with progress: SR -> next A1.
    e.set(SR, ap(SAFE, 0.6, 0.9, 0.45), vec![act(1.0)]);
    let d = c.decide(&input(0.3, true, 4), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A2]);
    assert_eq!(
        (d.record.chosen.as_str(), d.record.next_algorithm),
        (SR, Algorithm::A1)
    );
    // A2 falls back to CA -> A2 kept (without a goal).
    let mut e = base();
    e.set(CA, ap(0.9, 0.0, 0.0, 0.0), vec![act(0.0)]);
    e.set(E, ap(RISKY, 0.0, 0.9, 0.5), vec![act(4.0)]);
    e.set(EP, ap(RISKY, 0.0, 0.9, 0.3), vec![act(5.0)]);
    let mut c = controller();
    let d = c.decide(&input(0.0, false, 5), &e);
    assert_eq!(
        (d.record.chosen.as_str(), d.record.next_algorithm),
        (CA, Algorithm::A2)
    );
    // A1 as the next algorithm but the goal went away: A2.
    let mut e = base();
    reachable(&mut e);
    explorable(&mut e);
    let mut c = controller();
    c.decide(&input(0.0, true, 6), &e);
    let d = c.decide(&input(0.5, false, 7), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A2]);
}

/// Explore along x = 0, 1, .., n-1 (nodes 0..n), then hit the no-information impasse.
fn explored_line(c: &mut AffectiveController<2>, n: usize) -> Eval {
    let mut e = base();
    explorable(&mut e);
    for x in 0..n {
        let d = c.decide(&input(x as f64, false, x as u64), &e);
        assert_eq!(d.record.chosen, E);
    }
    exhausted(&mut e);
    e
}

/// The impasse at x = 5 after [`explored_line`]: SR towards path states 4 and 3 both
/// desirable, A2 reflects to A3.
fn backtrack_at_5(c: &mut AffectiveController<2>, e: &mut Eval) -> Decision<2, 2> {
    e.set("SR[bt 4]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(14.0)]);
    e.set("SR[bt 3]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(13.0)]);
    let d = c.decide(&input(5.0, false, 100), e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A2, Algorithm::A3]);
    d
}

/// Informative backtracking: the impasse's path leads to the last state that offered
/// information, not to the start.
#[test]
fn informative_backtracking_targets_the_last_informative_state() {
    let mut c = controller_targeting(crate::BacktrackingTarget::Informative);
    // E/EP offer information at x = 0..4: recorded at nodes 0..4
    let mut e = explored_line(&mut c, 5);
    let d = backtrack_at_5(&mut c, &mut e);
    // The paper's first path would lead back to the start [4, 3, 2, 1, 0]; the informative
    // one ends at node 4, the most recent state that offered information.
    assert_eq!(d.record.chosen, "SR[bt 4]");
    // That one-state path is used up at once and the next one leads to the next promising
    // state, node 3.
    assert_eq!(d.record.backtracking_path, vec![3]);
    // Next decision, at node 4 (the last target) with nothing to gain there: its promise is
    // forgotten; the robot heads for node 3 and the path after it leads to node 2.
    let d = c.decide(&input(4.0, false, 101), &e);
    assert_eq!(d.record.chosen, "SR[bt 3]");
    assert_eq!(c.tree().node(4).information, 0.0);
    assert_eq!(d.record.backtracking_path, vec![2]);
}

/// Obtainable backtracking only counts information the robot could obtain: a state where
/// the informative mechanism had no progress above `P_z_p_lim` is not a target (it would be
/// for `Informative`).
#[test]
fn obtainable_backtracking_skips_information_without_progress() {
    let mut c = controller_targeting(crate::BacktrackingTarget::Obtainable);
    let mut e = base();
    explorable(&mut e); // nodes 0..2: E offers information with progress
    for x in 0..3 {
        c.decide(&input(x as f64, false, x as u64), &e);
    }
    // Nodes 3 and 4: E still promises information (and A2 takes it) but without progress;
    // EP has progress and no information.
    e.set(E, ap(SAFE, 0.0, 0.2, 0.5), vec![act(4.0)]);
    e.set(EP, ap(SAFE, 0.0, 0.9, 0.0), vec![act(5.0)]);
    for x in 3..5 {
        let d = c.decide(&input(x as f64, false, x as u64), &e);
        assert_eq!(d.record.chosen, E);
    }
    assert_eq!(c.tree().node(2).obtainable_information, 0.5);
    assert_eq!(c.tree().node(4).information, 0.5);
    assert_eq!(c.tree().node(4).obtainable_information, 0.0);
    exhausted(&mut e);
    let d = backtrack_at_5(&mut c, &mut e);
    // The path leads past nodes 4 and 3 to node 2; the farther of the two evaluated is taken.
    assert_eq!(d.record.chosen, "SR[bt 3]");
    assert_eq!(d.record.backtracking_path, vec![3, 2]);
}

/// Reappraised backtracking skips the promises the map as it is now no longer backs: of
/// nodes 0..4, which all promised obtainable information, only node 2 still offers some, so
/// the path leads past 4 and 3 to it. With no state backed it falls back to `Obtainable`
/// (node 4, the most recent promise).
#[test]
fn reappraised_backtracking_skips_promises_the_map_no_longer_backs() {
    for (informative_at, chosen, path) in [
        (vec![(1.5, 2.5)], "SR[bt 3]", vec![3, 2]),
        // Node 4 was the whole path; taking it used the path up and a new one leads on to
        // node 3, the next most recent promise.
        (vec![], "SR[bt 4]", vec![3]),
    ] {
        let mut c = controller_targeting(crate::BacktrackingTarget::Reappraised);
        let mut e = explored_line(&mut c, 5);
        e.informative_at = informative_at;
        let d = backtrack_at_5(&mut c, &mut e);
        assert_eq!(d.record.chosen, chosen);
        assert_eq!(d.record.backtracking_path, path);
    }
}

/// Frontier backtracking: the path leads along the way the memory knows to information (here
/// ahead, at x = 6 and 7), whose states join the tree as planned nodes after the current one
/// (node 5); without such a way it is reappraised backtracking.
#[test]
fn frontier_backtracking_follows_the_way_to_information() {
    let mut c = controller_targeting(crate::BacktrackingTarget::Frontier);
    let mut e = explored_line(&mut c, 5);
    e.way_to_information = Some(vec![SVector::from([6.0, 0.0]), SVector::from([7.0, 0.0])]);
    e.set("SR[bt 7]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(17.0)]);
    e.set("SR[bt 6]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(16.0)]);
    let d = c.decide(&input(5.0, false, 100), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A2, Algorithm::A3]);
    assert_eq!(d.record.chosen, "SR[bt 7]");
    assert_eq!(d.action, act(17.0));
    let (n6, n7) = (c.tree().node(6), c.tree().node(7));
    assert_eq!((n6.state.mean.x, n7.state.mean.x), (6.0, 7.0));
    assert_eq!((n6.parent, n7.parent), (Some(5), Some(6)));
    // The planned nodes carry the spread of the current state.
    assert_eq!(n7.state.sd, c.tree().node(5).state.sd);

    // Without a way to information: as reappraised backtracking (the last promise, node 4).
    let mut c = controller_targeting(crate::BacktrackingTarget::Frontier);
    let mut e = explored_line(&mut c, 5);
    let d = backtrack_at_5(&mut c, &mut e);
    assert_eq!(d.record.chosen, "SR[bt 4]");
}

/// `replan_after_fallback`: when A3 falls back to CA because no path state qualifies, the
/// path is dropped and the next A3 sets a new one from where the robot is; by default A3
/// keeps the path (and keeps taking CA while no state on it qualifies).
#[test]
fn a3_falling_back_to_ca_replans_only_when_asked() {
    for replan in [false, true] {
        let mut c = AffectiveController::new(ResponseConfig {
            replan_after_fallback: replan,
            ..ResponseConfig::paper()
        })
        .unwrap();
        let mut e = explored_line(&mut c, 5);
        e.set("SR[bt 4]", ap(SAFE, 0.05, 0.0, 0.0), vec![act(14.0)]);
        e.set("SR[bt 3]", ap(SAFE, 0.05, 0.0, 0.0), vec![act(13.0)]);
        let d = c.decide(&input(5.0, false, 100), &e);
        assert_eq!(d.record.algorithms, vec![Algorithm::A2, Algorithm::A3]);
        assert_eq!(d.record.chosen, CA, "replan {replan}");
        assert_eq!(d.record.backtracking_path.is_empty(), replan);
        let built = c.tree().paths_built();
        let d = c.decide(&input(5.1, false, 101), &e);
        assert_eq!(d.record.algorithms[0], Algorithm::A3);
        assert_eq!(c.tree().paths_built(), built + usize::from(replan));
    }
}

/// The issue-36 stall: the robot explored to x = -1, then crept in 2 cm steps; every state
/// of the first backtracking path but the start lies at its feet, and SR towards them is
/// never desirable. With the paper's rule A3 evaluates the two nearest, takes neither and
/// falls back to CA at every decision; with `consume_within_spread` they leave the path
/// and A3 heads for the start.
fn crept_then_stuck(c: &mut AffectiveController<2>, at: impl Fn(f64) -> DecisionInput<2>) -> Eval {
    let mut e = base();
    explorable(&mut e);
    for (k, x) in [-1.0, 0.0, 0.02, 0.04, 0.06].into_iter().enumerate() {
        let d = c.decide(
            &DecisionInput {
                seed: k as u64,
                ..at(x)
            },
            &e,
        );
        assert_eq!(d.record.chosen, E);
    }
    exhausted(&mut e);
    e.set("SR[bt 0]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(10.0)]);
    e
}

#[test]
fn a3_consumes_path_states_within_the_spread_and_moves_on() {
    let at = |x: f64| input(x, false, 0);
    for rule in [None, Some(3.0)] {
        let mut c = AffectiveController::new(ResponseConfig {
            consume_within_spread: rule,
            ..ResponseConfig::paper()
        })
        .unwrap();
        let e = crept_then_stuck(&mut c, at);
        let d = c.decide(&input(0.08, false, 100), &e);
        assert_eq!(d.record.algorithms, vec![Algorithm::A2, Algorithm::A3]);
        if rule.is_none() {
            assert_eq!(d.record.chosen, CA);
            assert_eq!(d.record.backtracking_path, vec![4, 3, 2, 1, 0]);
            for k in 0..4 {
                let d = c.decide(&input(0.08, false, 101 + k), &e);
                assert_eq!(d.record.algorithms, vec![Algorithm::A3]);
                assert_eq!(d.record.chosen, CA, "the paper's rule stalls");
            }
        } else {
            assert_eq!(d.record.chosen, "SR[bt 0]", "A3 heads for the start");
            // Only SR towards the start was proposed: the crept states left the path.
            assert!(d.record.mechanism("SR[bt 4]").is_none());
            assert!(d.record.mechanism("SR[bt 1]").is_none());
        }
    }
}

/// The goal coordinates of a state `(x, θ)`: `(x, 0)`, θ ignored in the goal space.
struct OnX(Eval);

impl MechanismEvaluator<2, 2> for OnX {
    fn evaluate(
        &self,
        request: &EvaluationRequest<'_, 2>,
        rng: &mut appraise_idiom::DecisionRng,
    ) -> Evaluation<2, 2> {
        self.0.evaluate(request, rng)
    }
    fn model(&self) -> &dyn ModelQueries<2> {
        self
    }
}

impl ModelQueries<2> for OnX {
    fn goal_coordinates(&self, state: &SVector<f64, 2>) -> SVector<f64, 2> {
        Vector2::new(state[0], 0.0)
    }
    fn goal_space(&self) -> Option<appraise_idiom::StateSpace<2>> {
        Some(appraise_idiom::StateSpace::euclidean().ignoring(1))
    }
}

/// On the goal coordinates the spread rule does not hinge on the unit of a coordinate the
/// goal ignores: the robot crept along x while turning (θ steps of 0.3 rad); with θ in units
/// of 0.01 rad the crept states are far apart on the state metric (not consumed: CA), and
/// at the feet on the goal coordinates (consumed: A3 heads for the start), whatever the unit.
#[test]
fn the_spread_rule_on_goal_coordinates_ignores_the_heading_unit() {
    for (metric, unit, moves_on) in [
        (crate::Metric::State, 0.01, false),
        (crate::Metric::GoalCoordinates, 0.01, true),
        (crate::Metric::GoalCoordinates, 1.0, true),
        (crate::Metric::GoalCoordinates, 100.0, true),
    ] {
        let space = appraise_idiom::StateSpace::euclidean().with_unit(1, unit);
        let theta = std::cell::Cell::new(0.0);
        let at = |x: f64| {
            theta.set(theta.get() + 0.3);
            DecisionInput {
                state: IsoGaussian::new(Vector2::new(x, theta.get()), 0.2 / 3.0).in_space(space),
                goal: None,
                seed: 0,
            }
        };
        let mut c = AffectiveController::new(ResponseConfig {
            consume_within_spread: Some(3.0),
            metric,
            ..ResponseConfig::paper()
        })
        .unwrap();
        let e = OnX(crept_then_stuck(&mut c, at));
        let d = c.decide(&at(0.08), &e);
        let expected = if moves_on { "SR[bt 0]" } else { CA };
        assert_eq!(d.record.chosen, expected, "{metric:?}, unit {unit}");
    }
}

/// Sighted backtracking: the path (here the paper's first one, back to the start at x = 0)
/// is cut to its farthest state within range whose way is clear, and SR aims at most `step`
/// along that way; the state stays the target until the robot is within `step` of it.
#[test]
fn sighted_backtracking_heads_straight_for_the_farthest_clear_path_state() {
    let sighted = |range: f64| {
        AffectiveController::new(ResponseConfig {
            sighted_backtracking: Some(crate::SightedBacktracking { range, step: 1.0 }),
            ..ResponseConfig::paper()
        })
        .unwrap()
    };
    // (range, clear destinations, the node whose SR aim is checked, the x it aims at, the
    // SR taken, the path after the decision)
    for (range, clear_to, node, aim, chosen, path) in [
        (10.0, vec![(-1.0, 10.0)], 0, 4.0, 0, vec![0]),
        // Node 3 is out of range and not cut to, but SR towards it (the second state
        // evaluated) still aims 1 m along its clear way; taking it drops node 4.
        (1.5, vec![(-1.0, 10.0)], 3, 4.0, 3, vec![3, 2, 1, 0]),
        // Cut to node 2; SR towards node 1, whose way is not known to be clear, aims at the
        // state itself and is taken as the farther of the two.
        (10.0, vec![(2.0, 10.0)], 2, 4.0, 1, vec![1, 0]),
        // Nothing in sight: the paper's path, SR aims at the states themselves.
        (10.0, vec![], 3, 3.0, 3, vec![3, 2, 1, 0]),
    ] {
        let mut c = sighted(range);
        let mut e = explored_line(&mut c, 5);
        e.clear_to = clear_to;
        for n in 0..5 {
            e.set(
                format!("SR[bt {n}]"),
                ap(SAFE, 0.9, 0.0, 0.0),
                vec![act(10.0 + n as f64)],
            );
        }
        let d = c.decide(&input(5.0, false, 100), &e);
        let x = d
            .record
            .mechanisms
            .iter()
            .find(|m| m.name == format!("SR[bt {node}]"))
            .and_then(|m| m.target.as_ref())
            .unwrap_or_else(|| panic!("range {range}: no SR towards {node}"))
            .mean[0];
        assert!(
            (x - aim).abs() < 1e-12,
            "range {range}: SR towards {node} aims at {x}"
        );
        assert_eq!(d.record.chosen, format!("SR[bt {chosen}]"), "range {range}");
        assert_eq!(d.record.backtracking_path, path, "range {range}");
    }
}

/// The default consumption (`Passed`): the chosen state stays as the next target, the nearer
/// ones leave; the last state leaves when taken.
#[test]
fn passed_consumption_keeps_the_chosen_state_until_a_farther_one_is_taken() {
    let mut c = controller();
    let mut e = explored_line(&mut c, 5);
    e.set("SR[bt 4]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(14.0)]);
    e.set("SR[bt 3]", ap(SAFE, 0.5, 0.0, 0.0), vec![act(13.0)]);
    let d = c.decide(&input(5.0, false, 100), &e);
    assert_eq!(d.record.chosen, "SR[bt 3]");
    assert_eq!(
        d.record.backtracking_path,
        vec![3, 2, 1, 0],
        "4 passed, 3 still the target"
    );
    assert_eq!(c.tree().cursor(), Some(3));
    // Next: SR towards 3 and 2; 2 taken, 3 leaves.
    e.set("SR[bt 2]", ap(SAFE, 0.6, 0.0, 0.0), vec![act(12.0)]);
    let d = c.decide(&input(4.0, false, 101), &e);
    assert_eq!(d.record.chosen, "SR[bt 2]");
    assert_eq!(d.record.backtracking_path, vec![2, 1, 0]);
    // The farther (1) not desirable enough: the nearer (2) is taken and stays.
    e.set("SR[bt 1]", ap(SAFE, 0.05, 0.0, 0.0), vec![act(11.0)]);
    let d = c.decide(&input(3.0, false, 102), &e);
    assert_eq!(d.record.chosen, "SR[bt 2]");
    assert_eq!(d.record.backtracking_path, vec![2, 1, 0]);
    // Down to the last state: taking it uses the path up and a new one is set.
    e.set("SR[bt 1]", ap(SAFE, 0.6, 0.0, 0.0), vec![act(11.0)]);
    let d = c.decide(&input(2.5, false, 103), &e);
    assert_eq!(d.record.backtracking_path, vec![1, 0]);
    e.set("SR[bt 0]", ap(SAFE, 0.6, 0.0, 0.0), vec![act(10.0)]);
    let d = c.decide(&input(1.5, false, 104), &e);
    assert_eq!(d.record.chosen, "SR[bt 0]");
    assert!(d.record.backtracking_path.is_empty());
    assert_eq!(
        c.tree().paths_built(),
        2,
        "the last state taken: a new path"
    );
}

/// Algorithm A3 as printed (`Considered`): the chosen and the farther candidates leave, the
/// nearer stay.
#[test]
fn considered_consumption_follows_the_printed_pseudo_code() {
    let mut c = controller_consuming(crate::PathConsumption::Considered);
    let mut e = explored_line(&mut c, 5);
    e.set("SR[bt 4]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(14.0)]);
    e.set("SR[bt 3]", ap(SAFE, 0.5, 0.0, 0.0), vec![act(13.0)]);
    let d = c.decide(&input(5.0, false, 100), &e);
    assert_eq!(d.record.chosen, "SR[bt 3]");
    assert_eq!(
        d.record.backtracking_path,
        vec![4, 2, 1, 0],
        "DAMS = {{3}}: 4 stays"
    );
    // The farther (2) fails, the nearer (4) is taken: DAMS = {2, 4} both leave.
    e.set("SR[bt 2]", ap(SAFE, 0.05, 0.0, 0.0), vec![act(12.0)]);
    let d = c.decide(&input(4.0, false, 101), &e);
    assert_eq!(d.record.chosen, "SR[bt 4]");
    assert_eq!(d.record.backtracking_path, vec![1, 0]);
}

#[test]
fn backtracking_target_choice_and_path_consumption() {
    let mut c = controller_consuming(crate::PathConsumption::ChosenAndNearer);
    let mut e = explored_line(&mut c, 5);
    // Impasse at x = 5 (node 5): path back to the start [4, 3, 2, 1, 0]; SR towards 4 and 3
    // evaluated; the farther (3) desirable and safe.
    e.set("SR[bt 4]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(14.0)]);
    e.set("SR[bt 3]", ap(SAFE, 0.5, 0.0, 0.0), vec![act(13.0)]);
    let d = c.decide(&input(5.0, false, 100), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A2, Algorithm::A3]);
    assert_eq!(d.record.chosen, "SR[bt 3]");
    let names: Vec<_> = d
        .record
        .mechanisms
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(
        names,
        vec![CA, E, EP, "SR[bt 4]", "SR[bt 3]"],
        "T_BT = 2 states"
    );
    assert_eq!(d.action, act(13.0));
    assert_eq!(d.record.next_algorithm, Algorithm::A3);
    assert_eq!(
        d.record.backtracking_path,
        vec![2, 1, 0],
        "4 and 3 consumed"
    );
    assert_eq!(c.tree().cursor(), Some(3));
    assert_eq!(c.tree().nodes().len(), 6);

    // Backtracking: starts in A3, the state is not appended; SR towards 2 and 1; the farther
    // is not desirable enough: the nearer.
    e.set("SR[bt 2]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(12.0)]);
    e.set("SR[bt 1]", ap(SAFE, 0.1, 0.0, 0.0), vec![act(11.0)]);
    let d = c.decide(&input(3.2, false, 101), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A3]);
    assert_eq!(d.record.chosen, "SR[bt 2]");
    assert_eq!(d.record.backtracking_path, vec![1, 0]);
    assert_eq!(c.tree().nodes().len(), 6, "no append while backtracking");

    // Nothing reachable: CA, the path is kept, A3 again.
    e.set("SR[bt 1]", ap(RISKY, 0.9, 0.0, 0.0), vec![act(11.0)]);
    e.set("SR[bt 0]", ap(RISKY, 0.9, 0.0, 0.0), vec![act(10.0)]);
    let d = c.decide(&input(2.1, false, 102), &e);
    assert_eq!((d.record.chosen.as_str(), d.record.fallback), (CA, true));
    assert_eq!(d.record.backtracking_path, vec![1, 0]);
    assert_eq!(d.record.next_algorithm, Algorithm::A3);

    // The start reached: the path is used up and a new one is picked. The tree is a single
    // branch, so there is no other leaf: the new path leads back to the start again, from
    // node 0 that is empty.
    e.set("SR[bt 0]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(10.0)]);
    let d = c.decide(&input(2.0, false, 103), &e);
    assert_eq!(d.record.chosen, "SR[bt 0]");
    assert_eq!(c.tree().cursor(), Some(0));
    assert_eq!(c.tree().paths_built(), 2);
    assert!(d.record.backtracking_path.is_empty());
}

#[test]
fn new_branch_when_information_again() {
    // Leaves in the directed sense only, so the later random path can only end at leaf 5.
    let mut c = AffectiveController::new(ResponseConfig {
        start_is_leaf: false,
        ..ResponseConfig::paper()
    })
    .unwrap();
    let mut e = explored_line(&mut c, 5);
    e.set("SR[bt 4]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(14.0)]);
    e.set("SR[bt 3]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(13.0)]);
    let d = c.decide(&input(5.0, false, 100), &e);
    assert_eq!(d.record.chosen, "SR[bt 3]");
    // Near node 3 information can be gained again: a new branch from node 3 (in the middle
    // of the root branch, which is split), E taken, next decision in A2.
    explorable(&mut e);
    let d = c.decide(&input(3.1, false, 101), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A3]);
    assert!(d.record.new_branch);
    assert_eq!(
        (d.record.chosen.as_str(), d.record.next_algorithm),
        (E, Algorithm::A2)
    );
    assert!(d.record.backtracking_path.is_empty());
    let t = c.tree();
    assert_eq!(t.nodes().len(), 7);
    let n6 = t.node(6);
    assert_eq!((n6.step, n6.parent), (6, Some(3)));
    assert_eq!(t.branches()[0].nodes, vec![0, 1, 2, 3]);
    assert_eq!(t.branches()[1].nodes, vec![4, 5]);
    assert_eq!(t.branches()[2].nodes, vec![6]);
    assert_eq!(t.current_branch(), 2);
    // Exploring on: appended to the new branch.
    let d = c.decide(&input(3.1, false, 102), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A2]);
    assert_eq!(c.tree().branches()[2].nodes, vec![6, 7]);
    // The next impasse: a random path to another leaf (5, the only one), never back into
    // the current branch.
    exhausted(&mut e);
    let d = c.decide(&input(3.3, false, 103), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::A2, Algorithm::A3]);
    let names: Vec<_> = d
        .record
        .mechanisms
        .iter()
        .map(|m| m.name.as_str())
        .collect();
    assert_eq!(names, vec![CA, E, EP, "SR[bt 7]", "SR[bt 6]"]);
    assert_eq!(d.record.backtracking_path, vec![7, 6, 3, 4, 5]);
}

#[test]
fn new_branch_with_unsafe_explore_falls_back_and_stays_in_a3() {
    let mut c = controller();
    let mut e = explored_line(&mut c, 3);
    let d = c.decide(&input(3.0, false, 50), &e);
    assert_eq!(d.record.chosen, CA);
    assert_eq!(d.record.next_algorithm, Algorithm::A3);
    e.set(E, ap(RISKY, 0.0, 0.9, 0.5), vec![act(4.0)]);
    e.set(EP, ap(RISKY, 0.0, 0.9, 0.3), vec![act(5.0)]);
    let d = c.decide(&input(3.0, false, 51), &e);
    assert!(d.record.new_branch);
    assert_eq!((d.record.chosen.as_str(), d.record.fallback), (CA, true));
    assert_eq!(d.record.next_algorithm, Algorithm::A3);
}

#[test]
fn aks_controller_takes_its_one_mechanism() {
    let mut e = base();
    e.set(AKS, ap(0.5, 0.0, 0.2, 0.3), vec![act(6.0)]);
    let spec: ControllerSpec = serde_json::from_str(r#""active_knowledge_search""#).unwrap();
    let mut c = spec.build::<2, 2>().unwrap();
    assert_eq!(c.name(), "AKS");
    let d = c.decide(&input(0.0, true, 1), &e);
    assert_eq!(d.record.algorithms, vec![Algorithm::Aks]);
    assert_eq!(d.record.chosen, AKS);
    assert_eq!(d.action, act(6.0));
    assert_eq!(e.calls(), vec![AKS.to_string()]);
    let d = c.decide(&input(0.0, true, 2), &e);
    assert_eq!(d.record.step, 1);
}

#[test]
fn controllers_swap_by_configuration() {
    let spec: ControllerSpec = serde_json::from_str(
        r#"{"affective_responses": {"p_z_p_lim": 0.5, "p_z_i_lim": 0.0, "p_z_i_delta": 0.25,
            "p_z_c_lim": 0.95, "p_min_backtracking": 0.1, "max_backtracking_evaluations": 2}}"#,
    )
    .unwrap();
    assert_eq!(
        spec,
        ControllerSpec::AffectiveResponses(ResponseConfig::paper())
    );
    let mut c = spec.build::<2, 2>().unwrap();
    assert_eq!(c.name(), "AR");
    let mut e = base();
    explorable(&mut e);
    let d = c.decide(&input(0.0, false, 1), &e);
    assert_eq!(d.record.chosen, E);
    let bad = ControllerSpec::AffectiveResponses(ResponseConfig {
        p_z_c_lim: 1.5,
        ..ResponseConfig::paper()
    });
    assert_eq!(bad.build::<2, 2>().err().unwrap().field, "p_z_c_lim");
}

#[test]
fn decision_record_round_trips_through_json() {
    let mut e = base();
    stuck_goal(&mut e);
    explorable(&mut e);
    let mut c = controller();
    let mut record = c.decide(&input(0.0, true, 1), &e).record;
    // Wall times do not round-trip bit-exactly through decimal text.
    record.timings = Timings::default();
    let json = serde_json::to_string(&record).unwrap();
    assert!(json.contains(r#""algorithms":["A1","A2"]"#), "{json}");
    assert!(json.contains(r#""impasse":"no_change""#), "{json}");
    let back: DecisionRecord = serde_json::from_str(&json).unwrap();
    assert_eq!(back, record);
}

#[test]
fn proposals_per_algorithm() {
    let s = state(0.0);
    let g = IsoGaussian::new(Vector2::new(3.0, 0.0), 0.5 / 3.0);
    let bt = [(4, state(4.0)), (3, state(3.0))];
    let names = |alg, goal: Option<&IsoGaussian<2>>, backtracking: &[(NodeId, IsoGaussian<2>)]| {
        propose(
            alg,
            &ProposalContext {
                state: &s,
                goal,
                backtracking,
                seed: 1,
                goal_coordinates: None,
                backtracking_goal_coordinates: &[],
                goal_space: None,
                goal_distance: None,
            },
        )
        .iter()
        .map(|p| (p.name().to_string(), p.role, p.proposed_by))
        .collect::<Vec<_>>()
    };
    let n = |v: Vec<(String, Role, Algorithm)>| v.into_iter().map(|x| x.0).collect::<Vec<_>>();
    type Row<'a> = (
        Algorithm,
        Option<&'a IsoGaussian<2>>,
        &'a [(NodeId, IsoGaussian<2>)],
        Vec<&'static str>,
    );
    let table: Vec<Row<'_>> = vec![
        (Algorithm::A1, Some(&g), &[], vec![CA, SR, SRP, SRE]),
        (Algorithm::A1, None, &[], vec![CA]),
        (Algorithm::A2, Some(&g), &[], vec![CA, E, EP, SR]),
        (Algorithm::A2, None, &[], vec![CA, E, EP]),
        (
            Algorithm::A3,
            Some(&g),
            &bt,
            vec![CA, E, EP, "SR[bt 4]", "SR[bt 3]"],
        ),
        (Algorithm::A3, None, &[], vec![CA, E, EP]),
        (Algorithm::Aks, Some(&g), &[], vec![AKS]),
    ];
    for (alg, goal, backtracking, want) in table {
        assert_eq!(
            n(names(alg, goal, backtracking)),
            want,
            "{alg} goal {}",
            goal.is_some()
        );
    }
    let roles: Vec<_> = names(Algorithm::A3, None, &bt)
        .into_iter()
        .map(|x| x.1)
        .collect();
    assert_eq!(
        roles,
        vec![
            Role::ConstraintAvoidance,
            Role::Explore,
            Role::Explore,
            Role::Backtrack(4),
            Role::Backtrack(3)
        ]
    );
    // The backtracking target is the past state's distribution.
    let p = propose(
        Algorithm::A3,
        &ProposalContext {
            state: &s,
            goal: None,
            backtracking: &bt,
            seed: 1,
            goal_coordinates: None,
            backtracking_goal_coordinates: &[],
            goal_space: None,
            goal_distance: None,
        },
    );
    assert_eq!(p[3].mechanism.target().unwrap().distribution, state(4.0));
}

/// Returns appraisals drawn from the random stream it is given.
struct RngEcho;
impl MechanismEvaluator<2, 2> for RngEcho {
    fn evaluate(
        &self,
        request: &EvaluationRequest<'_, 2>,
        rng: &mut appraise_idiom::DecisionRng,
    ) -> Evaluation<2, 2> {
        use rand::RngExt;
        let mut e = ScriptedEvaluator::<2, 2>::new().evaluate(request, rng);
        e.expected.information_gain = rng.random::<f64>();
        e
    }
}

#[test]
fn each_mechanism_has_its_own_stream_whatever_the_order() {
    let s = state(0.0);
    let ctx = ProposalContext {
        state: &s,
        goal: None,
        backtracking: &[],
        seed: 5,
        goal_coordinates: None,
        backtracking_goal_coordinates: &[],
        goal_space: None,
        goal_distance: None,
    };
    let mut forward = EvaluationCache::<2, 2>::new(5);
    forward
        .evaluate(&RngEcho, propose(Algorithm::A2, &ctx))
        .unwrap();
    let mut backward = EvaluationCache::<2, 2>::new(5);
    let mut reversed = propose(Algorithm::A2, &ctx);
    reversed.reverse();
    backward.evaluate(&RngEcho, reversed).unwrap();
    assert_eq!(forward.expected(), backward.expected());
    let ex = forward.expected();
    assert_ne!(ex[E].information_gain, ex[EP].information_gain);
    // A different decision seed gives different streams.
    let mut other = EvaluationCache::<2, 2>::new(6);
    other
        .evaluate(&RngEcho, propose(Algorithm::A2, &ctx))
        .unwrap();
    assert_ne!(other.expected()[E], ex[E]);
    // Already evaluated names are not evaluated again.
    let e = ScriptedEvaluator::<2, 2>::new();
    let mut cache = EvaluationCache::<2, 2>::new(5);
    cache.evaluate(&e, propose(Algorithm::A2, &ctx)).unwrap();
    cache.evaluate(&e, propose(Algorithm::A3, &ctx)).unwrap();
    assert_eq!(e.calls().len(), 3);
}

#[test]
fn targets_share_one_baseline_per_decision_and_are_seeded() {
    let s = state(0.0);
    let g = IsoGaussian::new(Vector2::new(3.0, 0.0), 0.5 / 3.0);
    let ctx = ProposalContext {
        state: &s,
        goal: Some(&g),
        backtracking: &[],
        seed: 9,
        goal_coordinates: None,
        backtracking_goal_coordinates: &[],
        goal_space: None,
        goal_distance: None,
    };
    let a = propose(Algorithm::A1, &ctx);
    let b = propose(Algorithm::A1, &ctx);
    assert_eq!(a, b);
    let baselines: Vec<f64> = a[1..]
        .iter()
        .map(|p| p.mechanism.target().unwrap().baseline)
        .collect();
    assert!(baselines.iter().all(|&x| x == baselines[0]));
    let other = propose(Algorithm::A1, &ProposalContext { seed: 10, ..ctx });
    assert_ne!(other[1].mechanism.target().unwrap().baseline, baselines[0]);
}
