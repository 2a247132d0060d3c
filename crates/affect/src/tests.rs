//! Unit tests: the responses (table-driven, pure), the controller with a scripted evaluator, the
//! state tree, the configuration.

use crate::*;
use appraise_idiom::{Appraisals, IsoGaussian};
use nalgebra::{SVector, Vector2};

/// Expected appraisals `(P(z_Ac), P(z_d), P(z_p), P(z_i))`.
fn ap(ac: f64, d: f64, p: f64, i: f64) -> Appraisals {
    Appraisals {
        accumulated_constraints: ac,
        constraint: ac,
        desirability: d,
        progress: p,
        information_gain: i,
    }
}

fn expected(items: &[(&str, Appraisals)]) -> Expected {
    items.iter().map(|(n, a)| (n.to_string(), *a)).collect()
}

fn take(name: &str) -> Verdict {
    Verdict::Effectuate {
        mechanism: name.into(),
        fallback: false,
    }
}

fn fallback() -> Verdict {
    Verdict::Effectuate {
        mechanism: CA.into(),
        fallback: true,
    }
}

const SAFE: f64 = 1.0;
const RISKY: f64 = 0.5;

mod responses {
    use super::*;

    struct Case {
        name: &'static str,
        ca: Appraisals,
        others: Vec<(&'static str, Appraisals)>,
        verdict: Verdict,
        impasses: Vec<Impasse>,
    }

    fn run(cases: Vec<Case>, respond: impl Fn(&Expected) -> Response) {
        for c in cases {
            let mut items = vec![(CA, c.ca)];
            items.extend(c.others.iter().copied());
            let r = respond(&expected(&items));
            assert_eq!(r.verdict, c.verdict, "case `{}`", c.name);
            assert_eq!(r.impasses, c.impasses, "case `{}` impasses", c.name);
        }
    }

    #[test]
    fn algorithm_a1_every_branch() {
        let cfg = ResponseConfig::paper();
        let ca = ap(0.9, 0.0, 0.0, 0.0);
        let cases = vec![
            Case {
                name: "no SR* with progress above P_z_p_lim: no-change impasse, run A2",
                ca,
                others: vec![
                    (SR, ap(SAFE, 0.9, 0.5, 0.0)),
                    (SRP, ap(SAFE, 0.9, 0.4, 0.0)),
                    (SRE, ap(SAFE, 0.9, 0.1, 0.0)),
                ],
                verdict: Verdict::Reflect(Algorithm::A2),
                impasses: vec![Impasse::NoChange],
            },
            Case {
                name: "progress on one SR* is enough to avoid the impasse",
                ca,
                others: vec![
                    (SR, ap(SAFE, 0.5, 0.0, 0.0)),
                    (SRP, ap(SAFE, 0.4, 0.0, 0.0)),
                    (SRE, ap(SAFE, 0.3, 0.6, 0.0)),
                ],
                verdict: take(SR),
                impasses: vec![],
            },
            Case {
                name: "the most desirable SR* is taken",
                ca,
                others: vec![
                    (SR, ap(SAFE, 0.5, 0.9, 0.0)),
                    (SRP, ap(SAFE, 0.8, 0.9, 0.0)),
                    (SRE, ap(SAFE, 0.3, 0.9, 0.0)),
                ],
                verdict: take(SRP),
                impasses: vec![],
            },
            Case {
                name: "ties keep the proposal order SR, SRP, SRE",
                ca,
                others: vec![
                    (SR, ap(SAFE, 0.7, 0.9, 0.0)),
                    (SRP, ap(SAFE, 0.7, 0.9, 0.0)),
                    (SRE, ap(SAFE, 0.7, 0.9, 0.0)),
                ],
                verdict: take(SR),
                impasses: vec![],
            },
            Case {
                name: "the most desirable violates constraints: the next most desirable",
                ca,
                others: vec![
                    (SR, ap(SAFE, 0.5, 0.9, 0.0)),
                    (SRP, ap(RISKY, 0.8, 0.9, 0.0)),
                    (SRE, ap(SAFE, 0.6, 0.9, 0.0)),
                ],
                verdict: take(SRE),
                impasses: vec![],
            },
            Case {
                name: "below P_z_C_lim but at least as safe as CA passes",
                ca: ap(0.4, 0.0, 0.0, 0.0),
                others: vec![
                    (SR, ap(SAFE, 0.5, 0.9, 0.0)),
                    (SRP, ap(0.4, 0.8, 0.9, 0.0)),
                    (SRE, ap(SAFE, 0.6, 0.9, 0.0)),
                ],
                verdict: take(SRP),
                impasses: vec![],
            },
            Case {
                name: "P_z_C_lim itself passes even when CA is safer",
                ca: ap(1.0, 0.0, 0.0, 0.0),
                others: vec![
                    (SR, ap(0.95, 0.5, 0.9, 0.0)),
                    (SRP, ap(0.94, 0.8, 0.9, 0.0)),
                    (SRE, ap(0.5, 0.6, 0.9, 0.0)),
                ],
                verdict: take(SR),
                impasses: vec![],
            },
            Case {
                name: "SR violates constraints and the rest are less desirable than SR: CA",
                ca,
                others: vec![
                    (SR, ap(RISKY, 0.8, 0.9, 0.0)),
                    (SRP, ap(SAFE, 0.7, 0.9, 0.0)),
                    (SRE, ap(SAFE, 0.2, 0.9, 0.0)),
                ],
                verdict: fallback(),
                impasses: vec![],
            },
            Case {
                name: "all violate constraints: CA",
                ca,
                others: vec![
                    (SR, ap(RISKY, 0.5, 0.9, 0.0)),
                    (SRP, ap(RISKY, 0.8, 0.9, 0.0)),
                    (SRE, ap(RISKY, 0.6, 0.9, 0.0)),
                ],
                verdict: fallback(),
                impasses: vec![],
            },
        ];
        run(cases, |ex| respond_a1(&cfg, ex));
    }

    #[test]
    fn algorithm_a2_every_branch() {
        let cfg = ResponseConfig::paper();
        let ca = ap(0.9, 0.0, 0.0, 0.0);
        let with_goal = vec![
            Case {
                name: "no E/EP with progress above P_z_p_lim: no-change impasse, run A3",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.5, 0.3)),
                    (EP, ap(SAFE, 0.0, 0.2, 0.2)),
                    (SR, ap(SAFE, 0.5, 0.9, 0.3)),
                ],
                verdict: Verdict::Reflect(Algorithm::A3),
                impasses: vec![Impasse::NoChange],
            },
            Case {
                name: "best information gain at P_z_i_lim: no-information impasse, run A3",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.9, 0.0)),
                    (EP, ap(SAFE, 0.0, 0.9, 0.0)),
                    (SR, ap(SAFE, 0.5, 0.9, 0.0)),
                ],
                verdict: Verdict::Reflect(Algorithm::A3),
                impasses: vec![Impasse::NoInformation],
            },
            Case {
                name: "both impasses at once",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.1, 0.0)),
                    (EP, ap(SAFE, 0.0, 0.1, 0.0)),
                    (SR, ap(SAFE, 0.5, 0.9, 0.0)),
                ],
                verdict: Verdict::Reflect(Algorithm::A3),
                impasses: vec![Impasse::NoChange, Impasse::NoInformation],
            },
            Case {
                name: "the most informative explore mechanism is taken",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.2)),
                    (EP, ap(SAFE, 0.0, 0.6, 0.4)),
                    (SR, ap(SAFE, 0.5, 0.9, 0.1)),
                ],
                verdict: take(EP),
                impasses: vec![],
            },
            Case {
                name: "SR gives (1 - P_z_i_delta) of the information and progress: SR instead",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.2)),
                    (EP, ap(SAFE, 0.0, 0.6, 0.4)),
                    (SR, ap(SAFE, 0.5, 0.6, 0.31)),
                ],
                verdict: take(SR),
                impasses: vec![],
            },
            Case {
                name: "SR informative enough but without progress: not SR",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.2)),
                    (EP, ap(SAFE, 0.0, 0.6, 0.4)),
                    (SR, ap(SAFE, 0.5, 0.5, 0.4)),
                ],
                verdict: take(EP),
                impasses: vec![],
            },
            Case {
                name: "SR just below (1 - P_z_i_delta) of the information: not SR",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.2)),
                    (EP, ap(SAFE, 0.0, 0.6, 0.4)),
                    (SR, ap(SAFE, 0.5, 0.9, 0.299)),
                ],
                verdict: take(EP),
                impasses: vec![],
            },
            Case {
                name: "the most informative violates constraints: the next, SR rule against it",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.2)),
                    (EP, ap(RISKY, 0.0, 0.6, 0.4)),
                    (SR, ap(SAFE, 0.5, 0.9, 0.1)),
                ],
                verdict: take(E),
                impasses: vec![],
            },
            Case {
                name: "SR replaces the best but violates constraints; the next candidate is SR again",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.2)),
                    (EP, ap(SAFE, 0.0, 0.6, 0.4)),
                    (SR, ap(RISKY, 0.5, 0.9, 0.35)),
                ],
                verdict: fallback(),
                impasses: vec![],
            },
            Case {
                name: "SR replaces every candidate (0.35 >= 0.75 * 0.1) and violates constraints: CA",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.1)),
                    (EP, ap(SAFE, 0.0, 0.6, 0.4)),
                    (SR, ap(RISKY, 0.5, 0.9, 0.35)),
                ],
                verdict: fallback(),
                impasses: vec![],
            },
            Case {
                name: "all violate constraints: CA",
                ca,
                others: vec![
                    (E, ap(RISKY, 0.0, 0.6, 0.2)),
                    (EP, ap(RISKY, 0.0, 0.6, 0.4)),
                    (SR, ap(RISKY, 0.5, 0.9, 0.1)),
                ],
                verdict: fallback(),
                impasses: vec![],
            },
        ];
        run(with_goal, |ex| respond_a2(&cfg, ex, true));

        let without_goal = vec![
            Case {
                name: "no goal: SR is not consulted",
                ca,
                others: vec![(E, ap(SAFE, 0.0, 0.6, 0.4)), (EP, ap(SAFE, 0.0, 0.6, 0.2))],
                verdict: take(E),
                impasses: vec![],
            },
            Case {
                name: "no goal, ties keep the proposal order E, EP",
                ca,
                others: vec![(E, ap(SAFE, 0.0, 0.6, 0.3)), (EP, ap(SAFE, 0.0, 0.6, 0.3))],
                verdict: take(E),
                impasses: vec![],
            },
        ];
        run(without_goal, |ex| respond_a2(&cfg, ex, false));
    }

    #[test]
    fn algorithm_a3_every_branch() {
        let cfg = ResponseConfig::paper();
        let ca = ap(0.9, 0.0, 0.0, 0.0);
        let near = backtracking_name(7);
        let far = backtracking_name(6);
        let path = [near.clone(), far.clone()];
        let leak = |s: &String| -> &'static str { Box::leak(s.clone().into_boxed_str()) };
        let (n, f) = (leak(&near), leak(&far));
        let new_branch = |m: &str, fb: bool| Verdict::NewBranch {
            mechanism: m.into(),
            fallback: fb,
        };
        let backtrack = |index: usize, m: &str| Verdict::Backtrack {
            index,
            mechanism: m.into(),
        };
        let cases = vec![
            Case {
                name: "information and progress again: new branch, most informative",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.2)),
                    (EP, ap(SAFE, 0.0, 0.6, 0.3)),
                    (n, ap(SAFE, 0.9, 0.0, 0.0)),
                    (f, ap(SAFE, 0.9, 0.0, 0.0)),
                ],
                verdict: new_branch(EP, false),
                impasses: vec![],
            },
            Case {
                name: "new branch, but its mechanism violates constraints: CA",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.6, 0.2)),
                    (EP, ap(RISKY, 0.0, 0.6, 0.3)),
                    (n, ap(SAFE, 0.9, 0.0, 0.0)),
                    (f, ap(SAFE, 0.9, 0.0, 0.0)),
                ],
                verdict: new_branch(CA, true),
                impasses: vec![],
            },
            Case {
                name: "the most informative lacks progress: backtrack to the farthest state",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.9, 0.2)),
                    (EP, ap(SAFE, 0.0, 0.4, 0.3)),
                    (n, ap(SAFE, 0.9, 0.0, 0.0)),
                    (f, ap(SAFE, 0.5, 0.0, 0.0)),
                ],
                verdict: backtrack(1, f),
                impasses: vec![],
            },
            Case {
                name: "no information: backtrack; farthest not desirable enough: nearer",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.9, 0.0)),
                    (EP, ap(SAFE, 0.0, 0.9, 0.0)),
                    (n, ap(SAFE, 0.9, 0.0, 0.0)),
                    (f, ap(SAFE, 0.1, 0.0, 0.0)),
                ],
                verdict: backtrack(0, n),
                impasses: vec![],
            },
            Case {
                name: "farthest violates constraints: nearer",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.9, 0.0)),
                    (EP, ap(SAFE, 0.0, 0.9, 0.0)),
                    (n, ap(SAFE, 0.2, 0.0, 0.0)),
                    (f, ap(RISKY, 0.9, 0.0, 0.0)),
                ],
                verdict: backtrack(0, n),
                impasses: vec![],
            },
            Case {
                name: "no path state reachable: CA",
                ca,
                others: vec![
                    (E, ap(SAFE, 0.0, 0.9, 0.0)),
                    (EP, ap(SAFE, 0.0, 0.9, 0.0)),
                    (n, ap(RISKY, 0.9, 0.0, 0.0)),
                    (f, ap(SAFE, 0.05, 0.0, 0.0)),
                ],
                verdict: fallback(),
                impasses: vec![],
            },
        ];
        run(cases, |ex| respond_a3(&cfg, ex, &path));
        // An empty path: CA.
        let ex = expected(&[
            (CA, ca),
            (E, ap(SAFE, 0.0, 0.1, 0.0)),
            (EP, ap(SAFE, 0.0, 0.1, 0.0)),
        ]);
        assert_eq!(respond_a3(&cfg, &ex, &[]).verdict, fallback());
    }

    #[test]
    fn constraint_rule() {
        let cfg = ResponseConfig::paper();
        let ca = ap(0.6, 0.0, 0.0, 0.0);
        assert!(passes_constraints(
            &cfg,
            &ap(0.95, 0., 0., 0.),
            &ap(1.0, 0., 0., 0.)
        ));
        assert!(passes_constraints(&cfg, &ap(0.6, 0., 0., 0.), &ca));
        assert!(!passes_constraints(&cfg, &ap(0.59, 0., 0., 0.), &ca));
    }
}

mod controller {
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

    fn controller_targeting(
        backtracking_target: crate::BacktrackingTarget,
    ) -> AffectiveController<2> {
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
        let d = c.decide_with(&input(0.0, true, 1), &e);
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
        let d = c.decide_with(&input(0.0, false, 1), &e);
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
            c.decide_with(&input(x as f64, false, 10 + x), &e2);
        }
        e.clear_calls();
        // Now the goal is known, A2 starts (last mechanism E) ... force A1 by a fresh controller
        // with history: use a goal from the start instead.
        let mut c = controller();
        let mut e1 = base();
        reachable(&mut e1);
        c.decide_with(&input(0.0, true, 20), &e1);
        c.decide_with(&input(1.0, true, 21), &e1);
        let d = c.decide_with(&input(2.0, true, 22), &e);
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
            d.record.mechanism("SR[bt 1]").unwrap().target,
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
        let d = c.decide_with(&input(0.0, true, 1), &e);
        assert_eq!(
            (d.record.chosen.as_str(), d.record.next_algorithm),
            (SRP, Algorithm::A1)
        );
        // A1 falls back to CA -> A1 again.
        for n in [SR, SRP, SRE] {
            e.set(n, ap(RISKY, 0.9, 0.9, 0.0), vec![act(1.0)]);
        }
        let d = c.decide_with(&input(0.1, true, 2), &e);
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
        let d = c.decide_with(&input(0.2, true, 3), &e);
        // SR has progress 0.1: the SR-instead-of-explore rule does not apply; E is taken.
        assert_eq!(d.record.algorithms, vec![Algorithm::A1, Algorithm::A2]);
        assert_eq!(
            (d.record.chosen.as_str(), d.record.next_algorithm),
            (E, Algorithm::A2)
        );
        // Next decision starts in A2; SR now informative and with progress: SR -> next A1.
        e.set(SR, ap(SAFE, 0.6, 0.9, 0.45), vec![act(1.0)]);
        let d = c.decide_with(&input(0.3, true, 4), &e);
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
        let d = c.decide_with(&input(0.0, false, 5), &e);
        assert_eq!(
            (d.record.chosen.as_str(), d.record.next_algorithm),
            (CA, Algorithm::A2)
        );
        // A1 as the next algorithm but the goal went away: A2.
        let mut e = base();
        reachable(&mut e);
        explorable(&mut e);
        let mut c = controller();
        c.decide_with(&input(0.0, true, 6), &e);
        let d = c.decide_with(&input(0.5, false, 7), &e);
        assert_eq!(d.record.algorithms, vec![Algorithm::A2]);
    }

    /// Explore along x = 0, 1, .., n-1 (nodes 0..n), then hit the no-information impasse.
    fn explored_line(c: &mut AffectiveController<2>, n: usize) -> Eval {
        let mut e = base();
        explorable(&mut e);
        for x in 0..n {
            let d = c.decide_with(&input(x as f64, false, x as u64), &e);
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
        let d = c.decide_with(&input(5.0, false, 100), e);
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
        let d = c.decide_with(&input(4.0, false, 101), &e);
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
            c.decide_with(&input(x as f64, false, x as u64), &e);
        }
        // Nodes 3 and 4: E still promises information (and A2 takes it) but without progress;
        // EP has progress and no information.
        e.set(E, ap(SAFE, 0.0, 0.2, 0.5), vec![act(4.0)]);
        e.set(EP, ap(SAFE, 0.0, 0.9, 0.0), vec![act(5.0)]);
        for x in 3..5 {
            let d = c.decide_with(&input(x as f64, false, x as u64), &e);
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
        let d = c.decide_with(&input(5.0, false, 100), &e);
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
            let d = c.decide_with(&input(5.0, false, 100), &e);
            assert_eq!(d.record.algorithms, vec![Algorithm::A2, Algorithm::A3]);
            assert_eq!(d.record.chosen, CA, "replan {replan}");
            assert_eq!(d.record.backtracking_path.is_empty(), replan);
            let built = c.tree().paths_built();
            let d = c.decide_with(&input(5.1, false, 101), &e);
            assert_eq!(d.record.algorithms[0], Algorithm::A3);
            assert_eq!(c.tree().paths_built(), built + usize::from(replan));
        }
    }

    /// The issue-36 stall: the robot explored to x = -1, then crept in 2 cm steps; every state
    /// of the first backtracking path but the start lies at its feet, and SR towards them is
    /// never desirable. With the paper's rule A3 evaluates the two nearest, takes neither and
    /// falls back to CA at every decision; with `consume_within_spread` they leave the path
    /// and A3 heads for the start.
    fn crept_then_stuck(
        c: &mut AffectiveController<2>,
        at: impl Fn(f64) -> DecisionInput<2>,
    ) -> Eval {
        let mut e = base();
        explorable(&mut e);
        for (k, x) in [-1.0, 0.0, 0.02, 0.04, 0.06].into_iter().enumerate() {
            let d = c.decide_with(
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
            let d = c.decide_with(&input(0.08, false, 100), &e);
            assert_eq!(d.record.algorithms, vec![Algorithm::A2, Algorithm::A3]);
            if rule.is_none() {
                assert_eq!(d.record.chosen, CA);
                assert_eq!(d.record.backtracking_path, vec![4, 3, 2, 1, 0]);
                for k in 0..4 {
                    let d = c.decide_with(&input(0.08, false, 101 + k), &e);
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
            mechanism: &dyn appraise_idiom::AttentionMechanism<2>,
            rng: &mut appraise_idiom::DecisionRng,
        ) -> Evaluation<2, 2> {
            self.0.evaluate(mechanism, rng)
        }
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
                    state: IsoGaussian::new(Vector2::new(x, theta.get()), 0.2 / 3.0)
                        .in_space(space),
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
            let d = c.decide_with(&at(0.08), &e);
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
            let d = c.decide_with(&input(5.0, false, 100), &e);
            let x = d
                .record
                .mechanisms
                .iter()
                .find(|m| m.name == format!("SR[bt {node}]"))
                .and_then(|m| m.target.as_ref())
                .unwrap_or_else(|| panic!("range {range}: no SR towards {node}"))[0];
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
        let d = c.decide_with(&input(5.0, false, 100), &e);
        assert_eq!(d.record.chosen, "SR[bt 3]");
        assert_eq!(
            d.record.backtracking_path,
            vec![3, 2, 1, 0],
            "4 passed, 3 still the target"
        );
        assert_eq!(c.tree().cursor(), Some(3));
        // Next: SR towards 3 and 2; 2 taken, 3 leaves.
        e.set("SR[bt 2]", ap(SAFE, 0.6, 0.0, 0.0), vec![act(12.0)]);
        let d = c.decide_with(&input(4.0, false, 101), &e);
        assert_eq!(d.record.chosen, "SR[bt 2]");
        assert_eq!(d.record.backtracking_path, vec![2, 1, 0]);
        // The farther (1) not desirable enough: the nearer (2) is taken and stays.
        e.set("SR[bt 1]", ap(SAFE, 0.05, 0.0, 0.0), vec![act(11.0)]);
        let d = c.decide_with(&input(3.0, false, 102), &e);
        assert_eq!(d.record.chosen, "SR[bt 2]");
        assert_eq!(d.record.backtracking_path, vec![2, 1, 0]);
        // Down to the last state: taking it uses the path up and a new one is set.
        e.set("SR[bt 1]", ap(SAFE, 0.6, 0.0, 0.0), vec![act(11.0)]);
        let d = c.decide_with(&input(2.5, false, 103), &e);
        assert_eq!(d.record.backtracking_path, vec![1, 0]);
        e.set("SR[bt 0]", ap(SAFE, 0.6, 0.0, 0.0), vec![act(10.0)]);
        let d = c.decide_with(&input(1.5, false, 104), &e);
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
        let d = c.decide_with(&input(5.0, false, 100), &e);
        assert_eq!(d.record.chosen, "SR[bt 3]");
        assert_eq!(
            d.record.backtracking_path,
            vec![4, 2, 1, 0],
            "DAMS = {{3}}: 4 stays"
        );
        // The farther (2) fails, the nearer (4) is taken: DAMS = {2, 4} both leave.
        e.set("SR[bt 2]", ap(SAFE, 0.05, 0.0, 0.0), vec![act(12.0)]);
        let d = c.decide_with(&input(4.0, false, 101), &e);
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
        let d = c.decide_with(&input(5.0, false, 100), &e);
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
        let d = c.decide_with(&input(3.2, false, 101), &e);
        assert_eq!(d.record.algorithms, vec![Algorithm::A3]);
        assert_eq!(d.record.chosen, "SR[bt 2]");
        assert_eq!(d.record.backtracking_path, vec![1, 0]);
        assert_eq!(c.tree().nodes().len(), 6, "no append while backtracking");

        // Nothing reachable: CA, the path is kept, A3 again.
        e.set("SR[bt 1]", ap(RISKY, 0.9, 0.0, 0.0), vec![act(11.0)]);
        e.set("SR[bt 0]", ap(RISKY, 0.9, 0.0, 0.0), vec![act(10.0)]);
        let d = c.decide_with(&input(2.1, false, 102), &e);
        assert_eq!((d.record.chosen.as_str(), d.record.fallback), (CA, true));
        assert_eq!(d.record.backtracking_path, vec![1, 0]);
        assert_eq!(d.record.next_algorithm, Algorithm::A3);

        // The start reached: the path is used up and a new one is picked. The tree is a single
        // branch, so there is no other leaf: the new path leads back to the start again, from
        // node 0 that is empty.
        e.set("SR[bt 0]", ap(SAFE, 0.9, 0.0, 0.0), vec![act(10.0)]);
        let d = c.decide_with(&input(2.0, false, 103), &e);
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
        let d = c.decide_with(&input(5.0, false, 100), &e);
        assert_eq!(d.record.chosen, "SR[bt 3]");
        // Near node 3 information can be gained again: a new branch from node 3 (in the middle
        // of the root branch, which is split), E taken, next decision in A2.
        explorable(&mut e);
        let d = c.decide_with(&input(3.1, false, 101), &e);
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
        let d = c.decide_with(&input(3.1, false, 102), &e);
        assert_eq!(d.record.algorithms, vec![Algorithm::A2]);
        assert_eq!(c.tree().branches()[2].nodes, vec![6, 7]);
        // The next impasse: a random path to another leaf (5, the only one), never back into
        // the current branch.
        exhausted(&mut e);
        let d = c.decide_with(&input(3.3, false, 103), &e);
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
        let d = c.decide_with(&input(3.0, false, 50), &e);
        assert_eq!(d.record.chosen, CA);
        assert_eq!(d.record.next_algorithm, Algorithm::A3);
        e.set(E, ap(RISKY, 0.0, 0.9, 0.5), vec![act(4.0)]);
        e.set(EP, ap(RISKY, 0.0, 0.9, 0.3), vec![act(5.0)]);
        let d = c.decide_with(&input(3.0, false, 51), &e);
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
        let mut record = c.decide_with(&input(0.0, true, 1), &e).record;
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
        let names =
            |alg, goal: Option<&IsoGaussian<2>>, backtracking: &[(NodeId, IsoGaussian<2>)]| {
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
            mechanism: &dyn appraise_idiom::AttentionMechanism<2>,
            rng: &mut appraise_idiom::DecisionRng,
        ) -> Evaluation<2, 2> {
            use rand::RngExt;
            let mut e = ScriptedEvaluator::<2, 2>::new().evaluate(mechanism, rng);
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
}

mod tree {
    use super::*;
    use appraise_idiom::stream_rng;
    use proptest::prelude::*;

    fn s(x: f64) -> IsoGaussian<1> {
        IsoGaussian::new(SVector::<f64, 1>::new(x), 0.1)
    }

    fn line(n: usize) -> StateTree<1> {
        let mut t = StateTree::new();
        for i in 0..n {
            t.visit(i, s(i as f64));
        }
        t
    }

    #[test]
    fn split_in_the_middle() {
        let mut t = line(5);
        t.set_path_to_backtrack(&mut stream_rng(0, 0));
        assert_eq!(t.path(), &[3, 2, 1, 0]);
        assert!(!t.consume(1)); // reached node 2
        assert_eq!(t.cursor(), Some(2));
        let b = t.open_branch();
        assert!(t.path().is_empty());
        assert_eq!(t.branches()[0].nodes, vec![0, 1, 2]);
        assert_eq!(t.branches()[1].nodes, vec![3, 4]);
        assert_eq!(t.branches()[1].parent, Some(2));
        assert_eq!(t.branches()[b].parent, Some(2));
        assert_eq!(t.node(3).branch, 1);
        let n = t.visit(5, s(2.5));
        assert_eq!(t.node(n).parent, Some(2));
        assert_eq!(t.node(n).branch, b);
        // Opening again at once is a no-op.
        assert_eq!(t.open_branch(), b);
    }

    #[test]
    fn split_at_the_end() {
        let mut t = line(3);
        // A second branch from node 1, then the robot goes back to the leaf 2 of branch 0.
        t.split(1);
        // Cursor at the end of the current branch: visit just appends.
        assert_eq!(t.current_branch(), 1);
        let mut t = line(3);
        t.set_path_to_backtrack(&mut stream_rng(0, 0));
        t.consume(0); // reach node 1
        t.open_branch();
        t.visit(3, s(1.5)); // node 3 in branch 2 from node 1
        // Back to the end of branch 1 (node 2), which is a leaf of another branch.
        let mut rng = stream_rng(1, 0);
        t.set_path_to_backtrack(&mut rng);
        assert_eq!(t.path(), &[1, 2]);
        assert!(t.consume(1));
        assert_eq!(t.cursor(), Some(2));
        let branches_before = t.branches().len();
        assert_eq!(t.split(2), None, "nothing to split at the end");
        let b = t.open_branch();
        assert_eq!(t.branches().len(), branches_before + 1);
        assert_eq!(t.branches()[b].parent, Some(2));
        assert_eq!(t.branches()[1].nodes, vec![2]);
        t.visit(4, s(2.5));
        assert_eq!(t.node(4).parent, Some(2));
    }

    #[test]
    fn ancestors_across_branches() {
        let mut t = line(4); // 0 1 2 3
        t.set_path_to_backtrack(&mut stream_rng(0, 0));
        t.consume(1); // at 1
        t.open_branch();
        t.visit(4, s(1.1)); // 4
        t.visit(5, s(1.2)); // 5
        t.set_path_to_backtrack(&mut stream_rng(0, 1));
        t.consume(0); // at 4
        t.open_branch(); // split branch of 4 after 4
        t.visit(6, s(1.3)); // 6
        let anc: Vec<_> = t.ancestors(6).collect();
        assert_eq!(anc, vec![4, 1, 0]);
        assert_eq!(t.path_to_start(6), vec![4, 1, 0]);
        assert_eq!(t.path_between(6, 3), vec![4, 1, 2, 3]);
        assert_eq!(t.path_between(0, 5), vec![1, 4, 5]);
        let mut leaves = t.other_leaves(6);
        leaves.sort();
        assert_eq!(leaves, vec![3, 5]);
    }

    #[test]
    fn shortcut_paths_skip_detours_and_keep_the_target() {
        // 0 at x=0, a detour out to x=3 and back (1..=6), then on to x=2 (7, 8); cursor at 8.
        let mut t = StateTree::new();
        for (i, x) in [0.0, 1.0, 2.0, 3.0, 2.1, 1.1, 0.1, 1.0, 2.0]
            .into_iter()
            .enumerate()
        {
            t.visit(i, s(x));
        }
        t.set_path_to_backtrack(&mut stream_rng(0, 0));
        assert_eq!(t.path(), &[7, 6, 5, 4, 3, 2, 1, 0]);
        assert_eq!(t.shortcut_path(0.0), 0, "radius 0 keeps the path");
        // From 8 (x=2) the farthest path state within 0.2 is 2 (x=2.0): the detour 7..=3
        // leaves; from 2 on the states are 1 apart and stay.
        assert_eq!(t.shortcut_path(0.2), 5);
        assert_eq!(t.path(), &[2, 1, 0]);
        // Within 0.5 of the cursor the first hop lands on 2 again, not on 4 (x=2.1), which
        // comes earlier on the path.
        t.set_path_to_backtrack(&mut stream_rng(0, 0));
        assert_eq!(t.shortcut_path(0.5), 5);
        assert_eq!(t.path(), &[2, 1, 0]);
        // A radius covering everything jumps straight to the target, which always stays.
        assert_eq!(t.shortcut_path(10.0), 2);
        assert_eq!(t.path(), &[0]);
    }

    #[test]
    fn informative_paths_lead_to_the_most_recent_promising_state() {
        let mut t = line(5); // 0 - 1 - 2 - 3 - 4, cursor at 4
        assert!(
            t.set_path_to_informative(0.0).is_none(),
            "nothing promising yet"
        );
        t.set_information(1, 1e-4, 0.0);
        t.set_information(2, 2e-4, 0.0);
        t.set_information(4, 5e-4, 0.0); // the cursor itself is never a target
        assert_eq!(t.set_path_to_informative(0.0).unwrap(), &[3, 2]);
        assert!(
            t.set_path_to_informative(3e-4).is_none(),
            "threshold respected"
        );
        // The obtainable promise is a separate record.
        assert!(t.set_path_to_obtainable(0.0).is_none());
        t.set_information(1, 1e-4, 1e-4);
        assert_eq!(t.set_path_to_obtainable(0.0).unwrap(), &[3, 2, 1]);
    }

    #[test]
    fn the_start_is_a_leaf_in_the_undirected_sense_when_enabled() {
        // 0 - 1 - 2 with a side branch 1 - 3: leaves {2, 3}; the start 0 has one child.
        let build = |on: bool| {
            let mut t = line(3).with_start_as_leaf(on);
            t.set_path_to_backtrack(&mut stream_rng(0, 0));
            t.consume(0); // at node 1
            t.open_branch();
            t.visit(3, s(1.5));
            t
        };
        let t = build(false);
        assert!(!t.is_terminal(0));
        assert_eq!(t.other_leaves(3), vec![2]);
        let t = build(true);
        assert!(t.is_terminal(0));
        assert_eq!(t.other_leaves(3), vec![0, 2]);
        // Random paths from node 3 now sometimes end at the start.
        let mut ends = std::collections::BTreeSet::new();
        for k in 0..40 {
            let mut t = build(true);
            t.set_path_to_backtrack(&mut stream_rng(k, 9));
            ends.insert(*t.path().last().unwrap());
        }
        assert_eq!(ends.into_iter().collect::<Vec<_>>(), vec![0, 2]);
    }

    #[derive(Clone, Debug)]
    enum Op {
        Visit,
        SetPath(u64),
        Consume(usize),
        OpenBranch,
    }

    fn op() -> impl Strategy<Value = Op> {
        prop_oneof![
            3 => Just(Op::Visit),
            1 => any::<u64>().prop_map(Op::SetPath),
            2 => (0usize..4).prop_map(Op::Consume),
            1 => Just(Op::OpenBranch),
        ]
    }

    fn apply(t: &mut StateTree<1>, ops: &[Op]) {
        for (step, o) in ops.iter().enumerate() {
            match *o {
                Op::Visit => {
                    t.visit(step, s(step as f64));
                }
                Op::SetPath(seed) => {
                    t.set_path_to_backtrack(&mut stream_rng(seed, 0));
                }
                Op::Consume(k) => {
                    if k < t.path().len() {
                        t.consume(k);
                    }
                }
                Op::OpenBranch => {
                    t.open_branch();
                }
            }
        }
    }

    fn is_walk(t: &StateTree<1>, from: NodeId, path: &[NodeId]) -> bool {
        let mut prev = from;
        for &n in path {
            let adjacent = t.node(n).parent == Some(prev) || t.node(prev).parent == Some(n);
            if !adjacent {
                return false;
            }
            prev = n;
        }
        true
    }

    fn well_formed(t: &StateTree<1>) {
        for (b, br) in t.branches().iter().enumerate() {
            let mut prev = br.parent;
            for &n in &br.nodes {
                assert_eq!(t.node(n).branch, b);
                assert_eq!(t.node(n).parent, prev, "branches are chains");
                prev = Some(n);
            }
        }
        let total: usize = t.branches().iter().map(|b| b.nodes.len()).sum();
        assert_eq!(total, t.nodes().len());
    }

    proptest! {
        #[test]
        fn a_path_to_the_start_exists_after_any_sequence(ops in prop::collection::vec(op(), 0..60)) {
            let mut t = StateTree::new();
            apply(&mut t, &ops);
            well_formed(&t);
            if let Some(c) = t.cursor() {
                let p = t.path_to_start(c);
                prop_assert!(is_walk(&t, c, &p));
                if c != 0 {
                    prop_assert_eq!(p.last().copied(), Some(0));
                } else {
                    prop_assert!(p.is_empty());
                }
            }
            for n in 0..t.nodes().len() {
                prop_assert_eq!(t.ancestors(n).last().unwrap_or(0), 0);
            }
            // The backtracking path is always a walk from the cursor.
            if let Some(c) = t.cursor() {
                prop_assert!(is_walk(&t, c, t.path()));
            }
        }

        #[test]
        fn random_paths_never_return_to_the_current_branch(
            ops in prop::collection::vec(op(), 1..60),
            seed in any::<u64>(),
        ) {
            let mut t = StateTree::new();
            apply(&mut t, &ops);
            let Some(c) = t.cursor() else { return Ok(()); };
            let p = t.random_path(c, &mut stream_rng(seed, 0));
            prop_assert!(is_walk(&t, c, &p));
            let own = t.node(c).branch;
            if t.other_leaves(c).is_empty() {
                prop_assert_eq!(p, t.path_to_start(c));
            } else {
                let last = *p.last().unwrap();
                prop_assert!(t.is_leaf(last));
                prop_assert_ne!(t.node(last).branch, own);
                // Once off the current branch, never back on it.
                let first_off = p.iter().position(|&n| t.node(n).branch != own).unwrap();
                prop_assert!(p[first_off..].iter().all(|&n| t.node(n).branch != own));
            }
        }
    }
}

mod config {
    use super::*;

    #[test]
    fn validate_names_the_bad_field() {
        assert!(ResponseConfig::paper().validate().is_ok());
        let cases: Vec<(&str, ResponseConfig)> = vec![
            (
                "p_z_p_lim",
                ResponseConfig {
                    p_z_p_lim: -0.1,
                    ..ResponseConfig::paper()
                },
            ),
            (
                "p_z_i_lim",
                ResponseConfig {
                    p_z_i_lim: 1.0,
                    ..ResponseConfig::paper()
                },
            ),
            (
                "p_z_i_delta",
                ResponseConfig {
                    p_z_i_delta: f64::NAN,
                    ..ResponseConfig::paper()
                },
            ),
            (
                "p_z_c_lim",
                ResponseConfig {
                    p_z_c_lim: 2.0,
                    ..ResponseConfig::paper()
                },
            ),
            (
                "p_min_backtracking",
                ResponseConfig {
                    p_min_backtracking: -1.0,
                    ..ResponseConfig::paper()
                },
            ),
            (
                "max_backtracking_evaluations",
                ResponseConfig {
                    max_backtracking_evaluations: 0,
                    ..ResponseConfig::paper()
                },
            ),
        ];
        for (field, c) in cases {
            let err = c.validate().unwrap_err();
            assert_eq!(err.field, field);
            assert!(err.to_string().contains(field));
            assert!(AffectiveController::<2>::new(c).is_err());
        }
    }

    #[test]
    fn unknown_fields_are_rejected() {
        let json = serde_json::to_string(&ResponseConfig::paper()).unwrap();
        let back: ResponseConfig = serde_json::from_str(&json).unwrap();
        assert_eq!(back, ResponseConfig::paper());
        let bad = json.replace("p_z_p_lim", "p_z_p_limit");
        let err = serde_json::from_str::<ResponseConfig>(&bad).unwrap_err();
        assert!(err.to_string().contains("p_z_p_limit"), "{err}");
    }
}

/// Issue 14: the downstream API (items 2, 3, 4, 6, 7 on the controller's side).
mod downstream {
    use super::*;
    use appraise_idiom::{
        AttentionMechanism, CustomMechanism, DecisionRng, Phi, StateSpace, Target,
    };
    use std::f64::consts::PI;

    fn input(x: f64, goal: Option<f64>) -> DecisionInput<2> {
        DecisionInput {
            state: IsoGaussian::new(Vector2::new(x, 0.0), 0.2 / 3.0),
            goal: goal.map(|g| IsoGaussian::new(Vector2::new(g, 0.0), 0.5 / 3.0)),
            seed: 3,
        }
    }

    /// A1 with progress and the user's goal mechanism most desirable.
    fn a1_script() -> ScriptedEvaluator<2, 2> {
        ScriptedEvaluator::<2, 2>::new()
            .with(CA, ap(1.0, 0.0, 0.9, 0.0), Vector2::new(0.0, 0.0))
            .with(SR, ap(1.0, 0.5, 0.9, 0.0), Vector2::new(1.0, 0.0))
            .with(SRP, ap(1.0, 0.4, 0.9, 0.0), Vector2::new(1.0, 0.1))
            .with(SRE, ap(1.0, 0.3, 0.9, 0.0), Vector2::new(1.0, 0.2))
            .with("ALIGN", ap(1.0, 0.8, 0.9, 0.0), Vector2::new(0.5, 0.5))
    }

    /// The paper's set plus a user's goal-seeking mechanism.
    #[derive(Debug)]
    struct WithAlign;
    impl MechanismProposal<2> for WithAlign {
        fn propose(&self, a: Algorithm, ctx: &ProposalContext<'_, 2>) -> Vec<ProposedMechanism<2>> {
            let mut v = PaperProposal::default().propose(a, ctx);
            if a == Algorithm::A1
                && let Some(g) = ctx.goal
            {
                let target = ctx.target(*g, false, "target goal");
                v.push(ProposedMechanism::user(
                    Role::Goal,
                    CustomMechanism {
                        name: "ALIGN".into(),
                        intermediate: Phi::AccumulatedConstraints,
                        last: Phi::gated(Phi::And(vec![Phi::Desirability, Phi::user("align")])),
                        target: Some(target),
                    },
                ));
            }
            v
        }
    }

    #[test]
    fn a_users_mechanism_takes_part_in_a1_by_its_role() {
        let e = a1_script();
        let mut paper = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
        assert_eq!(
            paper.decide_with(&input(0.0, Some(5.0)), &e).record.chosen,
            SR
        );
        let mut ours = AffectiveController::<2>::new(ResponseConfig::paper())
            .unwrap()
            .with_proposal(WithAlign);
        let d = ours.decide_with(&input(0.0, Some(5.0)), &e);
        assert_eq!(d.record.chosen, "ALIGN");
        assert_eq!(d.action, Vector2::new(0.5, 0.5));
        assert_eq!(d.record.next_algorithm, Algorithm::A1); // a goal role
        let rec = d.record.mechanism("ALIGN").unwrap();
        assert_eq!(rec.kind, None);
        // `ProposedMechanism::user` left the algorithm to the controller.
        assert_eq!(rec.proposed_by, Algorithm::A1);
        assert_eq!(
            d.record.mechanism(SR).unwrap().kind,
            Some(appraise_idiom::MechanismKind::StateReach)
        );
    }

    /// A replaced set without constraint avoidance.
    #[derive(Debug)]
    struct NoCa;
    impl MechanismProposal<2> for NoCa {
        fn propose(&self, a: Algorithm, ctx: &ProposalContext<'_, 2>) -> Vec<ProposedMechanism<2>> {
            PaperProposal::default()
                .propose(a, ctx)
                .into_iter()
                .filter(|p| p.role != Role::ConstraintAvoidance)
                .collect()
        }
    }

    #[test]
    fn a_proposal_missing_a_role_is_an_error() {
        let mut c = AffectiveController::<2>::new(ResponseConfig::paper())
            .unwrap()
            .with_proposal(NoCa);
        let err = c
            .try_decide_with(&input(0.0, Some(5.0)), &a1_script())
            .unwrap_err();
        assert_eq!(
            err,
            DecisionError::MissingRole {
                algorithm: Algorithm::A1,
                role: "constraint-avoidance"
            }
        );
    }

    /// Answers every mechanism with the evaluation of "SR".
    struct Misnaming(ScriptedEvaluator<2, 2>);
    impl MechanismEvaluator<2, 2> for Misnaming {
        fn evaluate(
            &self,
            m: &dyn AttentionMechanism<2>,
            rng: &mut DecisionRng,
        ) -> Evaluation<2, 2> {
            let mut e = self.0.evaluate(m, rng);
            if m.name() == SRE {
                e.mechanism = SR.into();
            }
            e
        }
    }

    #[test]
    fn an_evaluation_under_another_name_is_an_error_not_a_panic() {
        let mut c = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
        let err = c
            .try_decide_with(&input(0.0, Some(5.0)), &Misnaming(a1_script()))
            .unwrap_err();
        assert_eq!(
            err,
            DecisionError::MisnamedEvaluation {
                asked: SRE.into(),
                returned: SR.into()
            }
        );
        assert!(err.to_string().contains("SRE"));
        let mut aks = AksController::new();
        let e = Misnaming(ScriptedEvaluator::new());
        assert!(Controller::<2, 2>::try_decide(&mut aks, &input(0.0, None), &e).is_ok());
    }

    /// Refuses mechanisms reading user appraisals.
    struct NoUserAppraisals(ScriptedEvaluator<2, 2>);
    impl MechanismEvaluator<2, 2> for NoUserAppraisals {
        fn evaluate(
            &self,
            m: &dyn AttentionMechanism<2>,
            rng: &mut DecisionRng,
        ) -> Evaluation<2, 2> {
            self.0.evaluate(m, rng)
        }
        fn check(&self, m: &dyn AttentionMechanism<2>) -> Result<(), String> {
            let mut user = false;
            m.last().visit_user(&mut |_| user = true);
            if user {
                Err("no user appraisals here".into())
            } else {
                Ok(())
            }
        }
    }

    #[test]
    fn an_unevaluable_mechanism_is_an_error() {
        let mut c = AffectiveController::<2>::new(ResponseConfig::paper())
            .unwrap()
            .with_proposal(WithAlign);
        let err = c
            .try_decide_with(&input(0.0, Some(5.0)), &NoUserAppraisals(a1_script()))
            .unwrap_err();
        assert!(
            matches!(err, DecisionError::Unevaluable { ref mechanism, .. } if mechanism == "ALIGN"),
            "{err}"
        );
    }

    /// Goal coordinates: the first coordinate doubled.
    struct Doubling(ScriptedEvaluator<2, 2>);
    impl MechanismEvaluator<2, 2> for Doubling {
        fn evaluate(
            &self,
            m: &dyn AttentionMechanism<2>,
            rng: &mut DecisionRng,
        ) -> Evaluation<2, 2> {
            self.0.evaluate(m, rng)
        }
        fn goal_coordinates(&self, s: &SVector<f64, 2>) -> SVector<f64, 2> {
            Vector2::new(2.0 * s[0], 0.0)
        }
    }

    /// Records the targets of the mechanisms it evaluates.
    #[test]
    fn goals_on_goal_coordinates_take_their_baseline_from_the_projection() {
        let s = IsoGaussian::new(Vector2::new(1.0, 0.0), 0.1);
        let g = IsoGaussian::new(Vector2::new(4.0, 0.0), 0.1);
        let ctx = ProposalContext {
            state: &s,
            goal: Some(&g),
            backtracking: &[],
            seed: 1,
            goal_coordinates: Some(Doubling(ScriptedEvaluator::new()).goal_coordinates(&s.mean)),
            backtracking_goal_coordinates: &[],
            goal_space: None,
            goal_distance: None,
        };
        let on = PaperProposal {
            goal_on_goal_coordinates: true,
            backtracking_on_goal_coordinates: false,
        };
        let p = on.propose(Algorithm::A1, &ctx);
        let t: &Target<2> = p[1].mechanism.target().unwrap();
        assert!(t.on_goal_coordinates);
        // g(μ) = (2, 0): half the squared standardised distance to (4, 0) is 2² / (2 · 0.01).
        assert!((t.baseline - 200.0).abs() < 1e-9, "{}", t.baseline);
        let off = PaperProposal::default().propose(Algorithm::A1, &ctx);
        assert!(!off[1].mechanism.target().unwrap().on_goal_coordinates);
    }

    #[test]
    fn path_shortcuts_measure_in_the_state_space() {
        let angles = StateSpace::euclidean().with_angle(0);
        let at = |x: f64| IsoGaussian::new(Vector2::new(x, 0.0), 0.1).in_space(angles);
        // A detour across the wrap: π − 0.05 → 1.0 → 0.0 → −π + 0.05 (0.1 from the start).
        let mut tree = StateTree::<2>::new();
        for (k, x) in [-PI + 0.05, 0.0, 1.0, PI - 0.05].into_iter().enumerate() {
            tree.visit(k, at(x));
        }
        let mut rng = appraise_idiom::stream_rng(1, 1);
        tree.set_path_to_backtrack(&mut rng);
        assert_eq!(tree.path(), &[2, 1, 0]);
        // On the wrapped space the start is 0.1 away: the shortcut jumps straight to it.
        let mut wrapped = tree.clone();
        assert_eq!(wrapped.shortcut_path(0.2), 2);
        assert_eq!(wrapped.path(), &[0]);
        // Euclidean, the same means are 2π − 0.1 apart: nothing to cut.
        let mut flat = StateTree::<2>::new();
        for (k, x) in [-PI + 0.05, 0.0, 1.0, PI - 0.05].into_iter().enumerate() {
            flat.visit(k, IsoGaussian::new(Vector2::new(x, 0.0), 0.1));
        }
        flat.set_path_to_backtrack(&mut rng);
        assert_eq!(flat.shortcut_path(0.2), 0);
    }

    #[test]
    fn sighted_backtracking_measures_in_the_state_space() {
        // Backtracking from θ = π − 0.05 towards a state at −π + 0.45: 0.5 away on the circle.
        let angles = StateSpace::euclidean().with_angle(0);
        let at = |x: f64| IsoGaussian::new(Vector2::new(x, 0.0), 0.1).in_space(angles);
        let mut config = ResponseConfig::paper();
        config.sighted_backtracking = Some(SightedBacktracking {
            range: 1.0,
            step: 0.2,
        });
        let mut c = AffectiveController::<2>::new(config).unwrap();
        let mut e = ScriptedEvaluator::<2, 2>::new()
            .with(CA, ap(1.0, 0.0, 0.0, 0.0), Vector2::new(0.0, 0.0))
            .with(E, ap(1.0, 0.0, 0.9, 0.1), Vector2::new(0.1, 0.0))
            .with(EP, ap(1.0, 0.0, 0.9, 0.1), Vector2::new(0.1, 0.0));
        e.clear_to = vec![(-4.0, 4.0)];
        let go = |c: &mut AffectiveController<2>, e: &ScriptedEvaluator<2, 2>, x: f64| {
            c.decide_with(
                &DecisionInput {
                    state: at(x),
                    goal: None,
                    seed: 1,
                },
                e,
            )
        };
        go(&mut c, &e, -PI + 0.45);
        go(&mut c, &e, PI - 0.05);
        // Nothing informative any more: A2 → A3, SR towards the backtracking states.
        e.set(E, ap(1.0, 0.0, 0.0, 0.0), vec![Vector2::zeros()]);
        e.set(EP, ap(1.0, 0.0, 0.0, 0.0), vec![Vector2::zeros()]);
        e.set(
            "SR[bt 0]",
            ap(1.0, 0.9, 0.0, 0.0),
            vec![Vector2::new(0.2, 0.0)],
        );
        let d = go(&mut c, &e, PI - 0.05);
        let t = d
            .record
            .mechanism("SR[bt 0]")
            .expect("backtracking towards the start")
            .target
            .clone()
            .unwrap();
        // A step of 0.2 the short way, across the wrap: from π − 0.05 to −π + 0.15.
        assert!((t[0] - (-PI + 0.15)).abs() < 1e-9, "{t:?}");
    }
}

/// `ResponseConfig::lazy_evaluation`: the reading responses are the eager ones and read only
/// what can change them; a lazy controller makes the decisions an eager one makes.
mod lazy {
    use super::*;
    use proptest::prelude::*;
    use std::convert::Infallible;

    /// Levels on both sides of every threshold of `ResponseConfig::paper`, with ties.
    const LEVELS: [f64; 8] = [0.0, 0.05, 0.1, 0.5, 0.6, 0.94, 0.95, 1.0];
    const BT: [&str; 2] = ["SR[bt 1]", "SR[bt 2]"];

    fn level() -> impl Strategy<Value = f64> {
        (0usize..LEVELS.len()).prop_map(|i| LEVELS[i])
    }

    fn appraisals() -> impl Strategy<Value = Appraisals> {
        (level(), level(), level(), level()).prop_map(|(ac, d, p, i)| ap(ac, d, p, i))
    }

    type Respond = Box<dyn Fn(&Expected, &mut dyn FnMut(&str)) -> (Response, Response)>;

    /// A reader of `ex` that logs each name read.
    fn logging<'a>(
        ex: &'a Expected,
        log: &'a mut dyn FnMut(&str),
    ) -> impl FnMut(&str) -> Result<Appraisals, Infallible> + 'a {
        move |n| {
            log(n);
            Ok(ex[n])
        }
    }

    /// A1-A3 as they were written before they read on demand: every appraisal looked up first,
    /// CA's included, and the constraint rule on full values. The reference the reading
    /// responses are tested against (the `respond_*_by` functions now wrap those, so comparing
    /// with them would compare the code with itself).
    mod reference {
        use super::*;

        fn take(name: &str, fallback: bool) -> Response {
            Response {
                verdict: Verdict::Effectuate {
                    mechanism: name.to_string(),
                    fallback,
                },
                impasses: Vec::new(),
            }
        }

        fn by_descending<'n>(
            ex: &Expected,
            names: &[&'n str],
            key: impl Fn(&Appraisals) -> f64,
        ) -> Vec<&'n str> {
            let mut v = names.to_vec();
            v.sort_by(|a, b| key(&ex[*b]).total_cmp(&key(&ex[*a])));
            v
        }

        pub fn a1(config: &ResponseConfig, ex: &Expected, ca: &str, goal: &[&str]) -> Response {
            if !goal.iter().any(|n| ex[*n].progress > config.p_z_p_lim) {
                return Response {
                    verdict: Verdict::Reflect(Algorithm::A2),
                    impasses: vec![Impasse::NoChange],
                };
            }
            let ca_ap = &ex[ca];
            let sr_desirability = ex[goal[0]].desirability;
            for name in by_descending(ex, goal, |a| a.desirability) {
                let a = &ex[name];
                if a.desirability >= sr_desirability && passes_constraints(config, a, ca_ap) {
                    return take(name, false);
                }
            }
            take(ca, true)
        }

        pub fn a2(
            config: &ResponseConfig,
            ex: &Expected,
            ca: &str,
            explore: &[&str],
            sr: Option<&str>,
        ) -> Response {
            let order = by_descending(ex, explore, |a| a.information_gain);
            let mut impasses = Vec::new();
            if !explore.iter().any(|n| ex[*n].progress > config.p_z_p_lim) {
                impasses.push(Impasse::NoChange);
            }
            if ex[order[0]].information_gain <= config.p_z_i_lim {
                impasses.push(Impasse::NoInformation);
            }
            if !impasses.is_empty() {
                return Response {
                    verdict: Verdict::Reflect(Algorithm::A3),
                    impasses,
                };
            }
            let ca_ap = &ex[ca];
            for name in order {
                let cand = &ex[name];
                let chosen = match sr {
                    Some(sr)
                        if ex[sr].information_gain
                            >= cand.information_gain * (1.0 - config.p_z_i_delta)
                            && ex[sr].progress > config.p_z_p_lim =>
                    {
                        sr
                    }
                    _ => name,
                };
                if passes_constraints(config, &ex[chosen], ca_ap) {
                    return take(chosen, false);
                }
            }
            take(ca, true)
        }

        pub fn a3(
            config: &ResponseConfig,
            ex: &Expected,
            ca: &str,
            explore: &[&str],
            backtracking: &[String],
        ) -> Response {
            let best_name = by_descending(ex, explore, |a| a.information_gain)[0];
            let best = &ex[best_name];
            let ca_ap = &ex[ca];
            if best.information_gain > config.p_z_i_lim && best.progress > config.p_z_p_lim {
                let ok = passes_constraints(config, best, ca_ap);
                return Response {
                    verdict: Verdict::NewBranch {
                        mechanism: if ok { best_name } else { ca }.to_string(),
                        fallback: !ok,
                    },
                    impasses: Vec::new(),
                };
            }
            for (index, name) in backtracking.iter().enumerate().rev() {
                let a = &ex[name];
                if a.desirability > config.p_min_backtracking
                    && passes_constraints(config, a, ca_ap)
                {
                    return Response {
                        verdict: Verdict::Backtrack {
                            index,
                            mechanism: name.clone(),
                        },
                        impasses: Vec::new(),
                    };
                }
            }
            take(ca, true)
        }
    }

    /// Each algorithm, lazily over a logging reader and by the [`reference`].
    fn algorithms(sr_known: bool) -> Vec<(&'static str, Respond)> {
        let config = ResponseConfig::paper;
        let sr = sr_known.then_some(SR);
        let bt: Vec<String> = BT.iter().map(|s| s.to_string()).collect();
        vec![
            (
                "A1",
                Box::new(move |ex, log| {
                    let goal = [SR, SRP, SRE];
                    let Ok(lazy) = respond_a1_reading(&config(), &mut logging(ex, log), CA, &goal);
                    (lazy, reference::a1(&config(), ex, CA, &goal))
                }),
            ),
            (
                "A2",
                Box::new(move |ex, log| {
                    let mut read = logging(ex, log);
                    let Ok(lazy) = respond_a2_reading(&config(), &mut read, CA, &[E, EP], sr);
                    (lazy, reference::a2(&config(), ex, CA, &[E, EP], sr))
                }),
            ),
            (
                "A3",
                Box::new(move |ex, log| {
                    let mut read = logging(ex, log);
                    let Ok(lazy) = respond_a3_reading(&config(), &mut read, CA, &[E, EP], &bt);
                    (lazy, reference::a3(&config(), ex, CA, &[E, EP], &bt))
                }),
            ),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// Same response as the reference, which reads everything; the mechanism taken was
        /// read; and a mechanism not read can be anything without changing the reference's
        /// response.
        #[test]
        fn reading_responses_are_the_full_ones_and_skip_only_what_cannot_matter(
            all in proptest::collection::vec(appraisals(), 8),
            other in appraisals(),
            sr_known in any::<bool>(),
        ) {
            let names = [CA, SR, SRP, SRE, E, EP, BT[0], BT[1]];
            let ex: Expected = names.iter().zip(&all).map(|(n, a)| (n.to_string(), *a)).collect();
            for (algorithm, respond) in algorithms(sr_known) {
                let mut read = Vec::new();
                let (lazy, full) = respond(&ex, &mut |n| read.push(n.to_string()));
                prop_assert_eq!(&lazy, &full, "{}", algorithm);
                if let Some(m) = lazy.verdict.mechanism() {
                    prop_assert!(read.iter().any(|r| r == m), "{} took unread {}", algorithm, m);
                }
                for n in names.iter().filter(|n| !read.iter().any(|r| r == *n)) {
                    for changed in [other, ap(0.0, 0.0, 0.0, 0.0), ap(1.0, 1.0, 1.0, 1.0)] {
                        let mut ex2 = ex.clone();
                        ex2.insert(n.to_string(), changed);
                        let (_, full2) = respond(&ex2, &mut |_| {});
                        prop_assert_eq!(&full2, &full, "{} unread {} changed", algorithm, n);
                    }
                }
            }
        }
    }

    /// The laziness is real: a safe candidate is taken without reading CA, and A3 opening a
    /// new branch reads no backtracking SR.
    #[test]
    fn a_safe_candidate_is_taken_without_reading_ca_or_the_backtracking_srs() {
        let ex = expected(&[
            (CA, ap(0.9, 0.0, 0.0, 0.0)),
            (E, ap(SAFE, 0.0, 0.9, 0.5)),
            (EP, ap(SAFE, 0.0, 0.9, 0.3)),
            (BT[0], ap(SAFE, 0.9, 0.0, 0.0)),
            (BT[1], ap(SAFE, 0.9, 0.0, 0.0)),
        ]);
        for (algorithm, respond) in algorithms(false).into_iter().skip(1) {
            let mut read = Vec::new();
            let (lazy, _) = respond(&ex, &mut |n| read.push(n.to_string()));
            assert_eq!(read, vec![E, EP], "{algorithm}");
            assert_eq!(lazy.verdict.mechanism(), Some(E));
        }
        // A risky candidate makes A2 read CA (and take CA's fallback when CA is safer).
        let mut risky = ex.clone();
        risky.insert(E.into(), ap(RISKY, 0.0, 0.9, 0.5));
        risky.insert(EP.into(), ap(RISKY, 0.0, 0.9, 0.3));
        let mut read = Vec::new();
        let (lazy, _) = algorithms(false)[1].1(&risky, &mut |n| read.push(n.to_string()));
        assert_eq!(read, vec![E, EP, CA]);
        assert_eq!(lazy.verdict, fallback());
        // A3 without information backtracks to the farthest state, reading only it.
        let mut spent = ex.clone();
        spent.insert(E.into(), ap(SAFE, 0.0, 0.9, 0.0));
        spent.insert(EP.into(), ap(SAFE, 0.0, 0.9, 0.0));
        let mut read = Vec::new();
        let (lazy, _) = algorithms(false)[2].1(&spent, &mut |n| read.push(n.to_string()));
        assert_eq!(read, vec![E, EP, BT[1]]);
        assert_eq!(lazy.verdict.mechanism(), Some(BT[1]));
    }

    /// In a controller: CA is not evaluated beside a safe explorer, and is when the explorers
    /// are risky; the record lists what was evaluated.
    #[test]
    fn a_lazy_controller_evaluates_ca_only_when_the_response_reads_it() {
        let mut c = AffectiveController::<2>::new(ResponseConfig {
            lazy_evaluation: true,
            ..ResponseConfig::paper()
        })
        .unwrap();
        let input = |x: f64| DecisionInput {
            state: IsoGaussian::new(Vector2::new(x, 0.0), 0.2 / 3.0),
            goal: None,
            seed: 3,
        };
        let mut e = ScriptedEvaluator::<2, 2>::new()
            .with(CA, ap(0.9, 0.0, 0.0, 0.0), Vector2::new(0.0, 1.0))
            .with(E, ap(SAFE, 0.0, 0.9, 0.5), Vector2::new(1.0, 1.0))
            .with(EP, ap(SAFE, 0.0, 0.9, 0.3), Vector2::new(2.0, 1.0));
        let evaluated = |d: &Decision<2, 2>| -> Vec<String> {
            d.record.mechanisms.iter().map(|m| m.name.clone()).collect()
        };
        let d = c.decide_with(&input(0.0), &e);
        assert_eq!(d.record.chosen, E);
        assert_eq!(e.calls(), vec![E, EP]);
        assert_eq!(evaluated(&d), vec![E, EP]);
        e.clear_calls();
        e.set(E, ap(RISKY, 0.0, 0.9, 0.5), vec![Vector2::new(1.0, 1.0)]);
        e.set(EP, ap(RISKY, 0.0, 0.9, 0.3), vec![Vector2::new(2.0, 1.0)]);
        let d = c.decide_with(&input(1.0), &e);
        assert_eq!(d.record.chosen, CA);
        assert!(d.record.fallback);
        assert_eq!(d.action, Vector2::new(0.0, 1.0));
        let mut calls = e.calls();
        calls.sort();
        assert_eq!(calls, vec![CA, E, EP]);
        assert_eq!(evaluated(&d), vec![CA, E, EP], "proposal order");
    }

    /// One scripted step: the appraisals of every mechanism the controller may propose.
    #[derive(Clone, Debug)]
    struct Step {
        dx: f64,
        scripts: Vec<Appraisals>,
    }

    fn step() -> impl Strategy<Value = Step> {
        (
            prop_oneof![Just(0.0), Just(0.5), Just(-1.0), Just(1.0)],
            proptest::collection::vec(appraisals(), 6 + 16),
        )
            .prop_map(|(dx, scripts)| Step { dx, scripts })
    }

    fn evaluator(s: &Step) -> ScriptedEvaluator<2, 2> {
        let mut e = ScriptedEvaluator::new();
        for (k, n) in [CA, SR, SRP, SRE, E, EP].iter().enumerate() {
            e.set(*n, s.scripts[k], vec![Vector2::new(k as f64, 1.0)]);
        }
        for k in 0..16 {
            e.set(
                format!("SR[bt {k}]"),
                s.scripts[6 + k],
                vec![Vector2::new(10.0 + k as f64, 1.0)],
            );
        }
        e.informative_at = vec![(0.0, 1.5)];
        e.way_to_information = Some(vec![Vector2::new(0.5, 0.0), Vector2::new(1.0, 0.0)]);
        e
    }

    const TARGETS: [BacktrackingTarget; 5] = [
        BacktrackingTarget::RandomLeaf,
        BacktrackingTarget::Informative,
        BacktrackingTarget::Obtainable,
        BacktrackingTarget::Reappraised,
        BacktrackingTarget::Frontier,
    ];

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1000))]

        /// Over random scripted episodes, with and without a goal and under every backtracking
        /// target: the lazy controller makes every decision the eager one makes, its
        /// evaluations are theirs, and the recorded promises its target reads fall on the same
        /// side of `P_z_i_lim`.
        #[test]
        fn a_lazy_controller_decides_as_an_eager_one(
            steps in proptest::collection::vec(step(), 1..14),
            goal in any::<bool>(),
            target in 0usize..TARGETS.len(),
        ) {
            let config = ResponseConfig {
                backtracking_target: TARGETS[target],
                ..ResponseConfig::paper()
            };
            let mut eager = AffectiveController::<2>::new(config.clone()).unwrap();
            let mut lazy = AffectiveController::<2>::new(ResponseConfig {
                lazy_evaluation: true,
                ..config
            })
            .unwrap();
            let mut x = 0.0;
            for (k, s) in steps.iter().enumerate() {
                let e = evaluator(s);
                let input = DecisionInput {
                    state: IsoGaussian::new(Vector2::new(x, 0.0), 0.2 / 3.0),
                    goal: goal.then(|| IsoGaussian::new(Vector2::new(10.0, 0.0), 0.5 / 3.0)),
                    seed: k as u64,
                };
                let a = eager.decide_with(&input, &e);
                let b = lazy.decide_with(&input, &e);
                let (ra, rb) = (&a.record, &b.record);
                prop_assert_eq!(&ra.chosen, &rb.chosen, "step {}", k);
                prop_assert_eq!(a.action, b.action);
                prop_assert_eq!(&ra.algorithms, &rb.algorithms);
                prop_assert_eq!(&ra.impasses, &rb.impasses);
                prop_assert_eq!(ra.fallback, rb.fallback);
                prop_assert_eq!(ra.next_algorithm, rb.next_algorithm);
                prop_assert_eq!(ra.new_branch, rb.new_branch);
                prop_assert_eq!(&ra.backtracking_path, &rb.backtracking_path);
                for m in &rb.mechanisms {
                    let full = ra.mechanisms.iter().find(|n| n.name == m.name);
                    prop_assert_eq!(full.map(|n| n.expected), Some(m.expected), "{}", &m.name);
                }
                let names = |r: &DecisionRecord| r.mechanisms.iter().map(|m| m.name.clone()).collect::<Vec<_>>();
                let eager_order: Vec<String> = names(ra).into_iter().filter(|n| names(rb).contains(n)).collect();
                prop_assert_eq!(names(rb), eager_order, "records in proposal order");
                let (ta, tb) = (eager.tree(), lazy.tree());
                prop_assert_eq!(ta.nodes().len(), tb.nodes().len());
                prop_assert_eq!(ta.path(), tb.path());
                prop_assert_eq!(ta.cursor(), tb.cursor());
                // The sides of P_z_i_lim the target reads.
                let lim = config.p_z_i_lim;
                let reads_information = TARGETS[target] != BacktrackingTarget::RandomLeaf;
                let reads_obtainable = target >= 2;
                for id in 0..ta.nodes().len() {
                    let (na, nb) = (ta.node(id), tb.node(id));
                    prop_assert_eq!(na.state, nb.state);
                    if reads_information {
                        prop_assert_eq!(na.information > lim, nb.information > lim, "node {}", id);
                    }
                    if reads_obtainable {
                        prop_assert_eq!(
                            na.obtainable_information > lim,
                            nb.obtainable_information > lim,
                            "node {}", id
                        );
                    }
                }
                x += s.dx;
            }
        }
    }
}
