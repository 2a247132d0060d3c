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
