//! `ResponseConfig::lazy_evaluation`: the reading responses are the eager ones and read only
//! what can change them; a lazy controller makes the decisions an eager one makes.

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
/// responses are tested against.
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
            if a.desirability > config.p_min_backtracking && passes_constraints(config, a, ca_ap) {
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
                let Ok(lazy) = respond_a1(&config(), &mut logging(ex, log), CA, &goal);
                (lazy, reference::a1(&config(), ex, CA, &goal))
            }),
        ),
        (
            "A2",
            Box::new(move |ex, log| {
                let mut read = logging(ex, log);
                let Ok(lazy) = respond_a2(&config(), &mut read, CA, &[E, EP], sr);
                (lazy, reference::a2(&config(), ex, CA, &[E, EP], sr))
            }),
        ),
        (
            "A3",
            Box::new(move |ex, log| {
                let mut read = logging(ex, log);
                let Ok(lazy) = respond_a3(&config(), &mut read, CA, &[E, EP], &bt);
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
    let d = c.decide(&input(0.0), &e);
    assert_eq!(d.record.chosen, E);
    assert_eq!(e.calls(), vec![E, EP]);
    assert_eq!(evaluated(&d), vec![E, EP]);
    e.clear_calls();
    e.set(E, ap(RISKY, 0.0, 0.9, 0.5), vec![Vector2::new(1.0, 1.0)]);
    e.set(EP, ap(RISKY, 0.0, 0.9, 0.3), vec![Vector2::new(2.0, 1.0)]);
    let d = c.decide(&input(1.0), &e);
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
            let a = eager.decide(&input, &e);
            let b = lazy.decide(&input, &e);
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
