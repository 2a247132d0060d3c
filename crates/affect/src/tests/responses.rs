use super::*;
use std::convert::Infallible;

/// Read `ex` as a response reads appraisals on demand (it holds every mechanism read).
fn reading(ex: &Expected) -> impl FnMut(&str) -> Result<Appraisals, Infallible> + '_ {
    |name| Ok(ex[name])
}

/// A1 over the paper's names: CA and those of SR, SRP, SRE that `ex` holds.
fn respond_a1_paper(config: &ResponseConfig, ex: &Expected) -> Response {
    let goal: Vec<&str> = [SR, SRP, SRE]
        .into_iter()
        .filter(|n| ex.contains_key(*n))
        .collect();
    let Ok(r) = respond_a1(config, &mut reading(ex), CA, &goal);
    r
}

/// A2 over the paper's names: CA, E, EP and SR when the goal is known.
fn respond_a2_paper(config: &ResponseConfig, ex: &Expected, goal_known: bool) -> Response {
    let sr = goal_known.then_some(SR);
    let Ok(r) = respond_a2(config, &mut reading(ex), CA, &[E, EP], sr);
    r
}

/// A3 over the paper's names: CA, E, EP and the backtracking SRs.
fn respond_a3_paper(config: &ResponseConfig, ex: &Expected, backtracking: &[String]) -> Response {
    let Ok(r) = respond_a3(config, &mut reading(ex), CA, &[E, EP], backtracking);
    r
}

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
    run(cases, |ex| respond_a1_paper(&cfg, ex));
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
    run(with_goal, |ex| respond_a2_paper(&cfg, ex, true));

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
    run(without_goal, |ex| respond_a2_paper(&cfg, ex, false));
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
    run(cases, |ex| respond_a3_paper(&cfg, ex, &path));
    // An empty path: CA.
    let ex = expected(&[
        (CA, ca),
        (E, ap(SAFE, 0.0, 0.1, 0.0)),
        (EP, ap(SAFE, 0.0, 0.1, 0.0)),
    ]);
    assert_eq!(respond_a3_paper(&cfg, &ex, &[]).verdict, fallback());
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
