//! The state tree of visited decision steps and the backtracking path through it.

use appraise_idiom::{DecisionRng, IsoGaussian};
use nalgebra::SVector;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Index of a node (a visited decision step) in a [`StateTree`]; nodes are numbered in the order
/// they were visited, the root (the start) is node 0.
pub type NodeId = usize;
/// Index of a branch in a [`StateTree`]; the root branch is branch 0.
pub type BranchId = usize;

/// One visited decision step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TreeNode<const DS: usize> {
    /// The decision step at which the state was visited.
    pub step: usize,
    /// The state distribution `p(z_s^t)` at that step (its mean is the visited state); a
    /// backtracking target towards this node uses it as `p(Z_s^*)`.
    pub state: IsoGaussian<DS>,
    /// The node this one was reached from (`None` for the root).
    pub parent: Option<NodeId>,
    /// The branch the node belongs to.
    pub branch: BranchId,
    /// The largest expected information gain `P(z_i = 1)` any mechanism offered when the robot
    /// was last at this state (0 until known); used by informative backtracking.
    #[serde(default)]
    pub information: f64,
    /// The part of it the robot could obtain (0 until known): the largest expected information
    /// gain of an E, EP or goal-directed SR* with progress above `P_z_p_lim` that passed the
    /// constraint rule (see
    /// `EvaluationCache::obtainable_information`);
    /// used by obtainable backtracking.
    #[serde(default)]
    pub obtainable_information: f64,
}

/// A branch: a chain of nodes, each the child of the one before; its first node is a child of
/// [`Branch::parent`] (a node of another branch), or the root.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Branch {
    /// The node the branch grows from (`None` for the root branch).
    pub parent: Option<NodeId>,
    /// The branch's nodes, in visiting order.
    pub nodes: Vec<NodeId>,
}

/// The state tree of Algorithm A3: every visited decision step, organised in branches, with the
/// robot's position in it (the *cursor*) and the path currently being backtracked, `ℙ_BT`.
///
/// * `visit` appends a state as a child of the cursor: to the end of the current
///   branch, or — when backtracking moved the cursor elsewhere — to a new branch opened there.
/// * `open_branch` (`create_new_state_branch()`) opens a new branch at the
///   cursor, splitting the cursor's branch when the cursor is in its middle.
/// * `set_path_to_backtrack`: the first path leads back to the
///   start ([`path_to_start`](Self::path_to_start)); later ones lead to a random other leaf
///   ([`random_path`](Self::random_path)).
/// * `consume` drops the reached states from the path and moves the cursor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StateTree<const DS: usize> {
    nodes: Vec<TreeNode<DS>>,
    branches: Vec<Branch>,
    current: BranchId,
    cursor: Option<NodeId>,
    path: Vec<NodeId>,
    paths_built: usize,
    #[serde(default)]
    start_is_leaf: bool,
}

impl<const DS: usize> Default for StateTree<DS> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const DS: usize> StateTree<DS> {
    /// An empty tree with an empty root branch.
    pub fn new() -> Self {
        Self {
            nodes: Vec::new(),
            branches: vec![Branch::default()],
            current: 0,
            cursor: None,
            path: Vec::new(),
            paths_built: 0,
            start_is_leaf: false,
        }
    }

    /// Whether random backtracking paths may lead back to the start while the tree does not
    /// fork there (the start is then a leaf of the tree seen as an undirected graph). Off by
    /// default; see [`ResponseConfig::start_is_leaf`](crate::ResponseConfig::start_is_leaf).
    pub(crate) fn with_start_as_leaf(mut self, on: bool) -> Self {
        self.start_is_leaf = on;
        self
    }

    /// All nodes, by [`NodeId`].
    pub fn nodes(&self) -> &[TreeNode<DS>] {
        &self.nodes
    }

    /// Node `id`.
    pub fn node(&self, id: NodeId) -> &TreeNode<DS> {
        &self.nodes[id]
    }

    /// All branches, by [`BranchId`].
    pub fn branches(&self) -> &[Branch] {
        &self.branches
    }

    /// The branch new visits are appended to.
    pub fn current_branch(&self) -> BranchId {
        self.current
    }

    /// The node the robot is at: the last visited node, or the last backtracking state reached.
    pub fn cursor(&self) -> Option<NodeId> {
        self.cursor
    }

    /// The path being backtracked, `ℙ_BT`, nearest state first (the cursor excluded).
    pub fn path(&self) -> &[NodeId] {
        &self.path
    }

    /// How many backtracking paths have been set so far.
    pub fn paths_built(&self) -> usize {
        self.paths_built
    }

    /// The children of `id` (in node order).
    pub fn children(&self, id: NodeId) -> impl Iterator<Item = NodeId> + '_ {
        self.nodes
            .iter()
            .enumerate()
            .filter(move |(_, n)| n.parent == Some(id))
            .map(|(i, _)| i)
    }

    /// Whether `id` has no children.
    pub fn is_leaf(&self, id: NodeId) -> bool {
        self.children(id).next().is_none()
    }

    /// Record a visited decision step as a child of the cursor and move the cursor to it.
    ///
    /// The node is appended to the current branch when the cursor is that branch's last node (or
    /// the branch is still empty and grows from the cursor); otherwise a branch is first opened
    /// at the cursor ([`open_branch`](Self::open_branch)). A visit ends backtracking: the path is
    /// cleared.
    pub(crate) fn visit(&mut self, step: usize, state: IsoGaussian<DS>) -> NodeId {
        self.open_branch();
        let id = self.nodes.len();
        self.nodes.push(TreeNode {
            step,
            state,
            parent: self.cursor,
            branch: self.current,
            information: 0.0,
            obtainable_information: 0.0,
        });
        self.branches[self.current].nodes.push(id);
        self.cursor = Some(id);
        id
    }

    fn appends_at_cursor(&self) -> bool {
        let b = &self.branches[self.current];
        match b.nodes.last() {
            Some(&last) => self.cursor == Some(last),
            None => b.parent == self.cursor,
        }
    }

    /// Drop the backtracking path: the next A3 sets a new one.
    pub(crate) fn clear_path(&mut self) {
        self.path.clear();
    }

    /// `create_new_state_branch()`: clear the backtracking path and open a new, empty branch
    /// growing from the cursor, which becomes the current branch. When the cursor is in the middle
    /// of its branch, that branch is split there first ([`split`](Self::split)); at the end of
    /// another branch the new branch is a continuation of it. Nothing is opened on an empty tree
    /// or when the current branch already continues at the cursor (the cursor is its last node,
    /// or it is empty and grows from the cursor): the robot never left the frontier, so its
    /// branch simply goes on. Returns the current branch.
    pub(crate) fn open_branch(&mut self) -> BranchId {
        self.path.clear();
        let Some(at) = self.cursor else {
            return self.current;
        };
        if self.appends_at_cursor() {
            return self.current;
        }
        self.split(at);
        self.branches.push(Branch {
            parent: Some(at),
            nodes: Vec::new(),
        });
        self.current = self.branches.len() - 1;
        self.current
    }

    /// Split the branch of `at` after `at`: the nodes after it move to a new branch growing from
    /// `at`. Returns the new branch, or `None` when `at` is the last node of its branch (nothing
    /// to split). The current branch follows its last node (it becomes the new branch when that
    /// node moved).
    pub(crate) fn split(&mut self, at: NodeId) -> Option<BranchId> {
        let b = self.nodes[at].branch;
        let pos = self.branches[b]
            .nodes
            .iter()
            .position(|&n| n == at)
            .expect("a node is in its branch");
        if pos + 1 == self.branches[b].nodes.len() {
            return None;
        }
        let tail = self.branches[b].nodes.split_off(pos + 1);
        let nb = self.branches.len();
        for &n in &tail {
            self.nodes[n].branch = nb;
        }
        self.branches.push(Branch {
            parent: Some(at),
            nodes: tail,
        });
        if self.current == b {
            self.current = nb;
        }
        Some(nb)
    }

    /// The ancestors of `id`, nearest first, across branches, ending at the root.
    pub fn ancestors(&self, id: NodeId) -> impl Iterator<Item = NodeId> + '_ {
        std::iter::successors(self.nodes[id].parent, move |&n| self.nodes[n].parent)
    }

    /// The path from `from` back to the start (the root), nearest first, `from` excluded.
    pub fn path_to_start(&self, from: NodeId) -> Vec<NodeId> {
        self.ancestors(from).collect()
    }

    /// Whether `id` can end a random backtracking path: a leaf, or (with
    /// `with_start_as_leaf`) the start while it has one child, i.e.
    /// a leaf of the tree seen as an undirected graph.
    pub fn is_terminal(&self, id: NodeId) -> bool {
        let children = self.children(id).count();
        children == 0 || (self.start_is_leaf && self.nodes[id].parent.is_none() && children == 1)
    }

    /// The leaves a random path from `from` may lead to: every terminal node
    /// ([`is_terminal`](Self::is_terminal)) not in `from`'s branch, in node order.
    pub fn other_leaves(&self, from: NodeId) -> Vec<NodeId> {
        let b = self.nodes[from].branch;
        (0..self.nodes.len())
            .filter(|&n| self.nodes[n].branch != b && self.is_terminal(n))
            .collect()
    }

    /// The tree path from `from` to `to`, `from` excluded, `to` included: up to their lowest
    /// common ancestor, then down.
    pub fn path_between(&self, from: NodeId, to: NodeId) -> Vec<NodeId> {
        let up: Vec<NodeId> = std::iter::once(from).chain(self.ancestors(from)).collect();
        let mut down: Vec<NodeId> = Vec::new();
        let mut n = Some(to);
        while let Some(x) = n {
            if let Some(k) = up.iter().position(|&u| u == x) {
                let mut path: Vec<NodeId> = up[1..=k].to_vec();
                down.reverse();
                path.extend(down);
                return path;
            }
            down.push(x);
            n = self.nodes[x].parent;
        }
        unreachable!("every node descends from the root")
    }

    /// A path from `from` to a leaf chosen uniformly among [`other_leaves`](Self::other_leaves):
    /// once it leaves `from`'s branch it never returns to it. Without another leaf, the path to
    /// the start.
    pub fn random_path(&self, from: NodeId, rng: &mut DecisionRng) -> Vec<NodeId> {
        let leaves = self.other_leaves(from);
        if leaves.is_empty() {
            return self.path_to_start(from);
        }
        let leaf = leaves[rng.random_range(0..leaves.len())];
        self.path_between(from, leaf)
    }

    /// `set_path_to_backtrack()`: the first path (of the whole run) leads from the cursor back to
    /// the start, every later one to a random other leaf. Returns the new path (empty on an empty
    /// tree or a tree of only the start).
    pub(crate) fn set_path_to_backtrack(&mut self, rng: &mut DecisionRng) -> &[NodeId] {
        self.path = match self.cursor {
            None => Vec::new(),
            Some(c) if self.paths_built == 0 => self.path_to_start(c),
            Some(c) => self.random_path(c, rng),
        };
        self.paths_built += 1;
        &self.path
    }

    /// Record the information gain offered at node `id` (see [`TreeNode::information`]).
    pub(crate) fn set_information(&mut self, id: NodeId, information: f64, obtainable: f64) {
        self.nodes[id].information = information;
        self.nodes[id].obtainable_information = obtainable;
    }

    /// Informative backtracking: a path from the cursor to the most recently visited state (other
    /// than the cursor) whose recorded information gain exceeds `threshold`; `None` when there is
    /// none. This follows the paper's intuition for backtracking ("bring itself back to a previous
    /// state in which new information can be obtained") rather than its random choice of leaf.
    pub(crate) fn set_path_to_informative(&mut self, threshold: f64) -> Option<&[NodeId]> {
        self.set_path_to_first(|n| n.information > threshold)
    }

    /// Obtainable backtracking: as [`set_path_to_informative`](Self::set_path_to_informative)
    /// with the recorded [`TreeNode::obtainable_information`].
    pub(crate) fn set_path_to_obtainable(&mut self, threshold: f64) -> Option<&[NodeId]> {
        self.set_path_to_first(|n| n.obtainable_information > threshold)
    }

    /// Beyond the paper: shorten the backtracking path by cutting out its loops. Starting from
    /// the cursor, the path jumps to the farthest later path state whose mean lies within
    /// `radius` of the state it jumps from (the distance of the state means in their
    /// [`StateSpace`](appraise_idiom::StateSpace), Euclidean for the paper's robot), so detours
    /// the robot made and came back from are skipped and the path keeps its final state. A
    /// `radius` of 0 leaves the path as it is. Returns the number of states removed.
    pub(crate) fn shortcut_path(&mut self, radius: f64) -> usize {
        let Some(c) = self.cursor else { return 0 };
        let space = self.nodes[c].state.space;
        self.shortcut_path_by(radius, |a, b| space.distance(a, b))
    }

    /// [`shortcut_path`](Self::shortcut_path) with the distance of two state means given by
    /// `distance` (e.g. on goal coordinates, [`Metric::GoalCoordinates`](crate::Metric)).
    pub(crate) fn shortcut_path_by(
        &mut self,
        radius: f64,
        distance: impl Fn(&SVector<f64, DS>, &SVector<f64, DS>) -> f64,
    ) -> usize {
        let Some(c) = self.cursor else { return 0 };
        if radius <= 0.0 || self.path.is_empty() {
            return 0;
        }
        let before = self.path.len();
        let mean = |n: NodeId| self.nodes[n].state.mean;
        let mut out = Vec::with_capacity(before);
        let mut from = mean(c);
        let mut i = 0;
        while i < before {
            let next = (i..before)
                .rev()
                .find(|&j| distance(&mean(self.path[j]), &from) <= radius)
                .unwrap_or(i);
            out.push(self.path[next]);
            from = mean(self.path[next]);
            i = next + 1;
        }
        self.path = out;
        before - self.path.len()
    }

    /// A path from the cursor to the most recently visited state (other than the cursor) for
    /// which `promising` holds; `None` when there is none. Informative, obtainable and
    /// reappraised backtracking are this search with their own test.
    pub(crate) fn set_path_to_first(
        &mut self,
        mut promising: impl FnMut(&TreeNode<DS>) -> bool,
    ) -> Option<&[NodeId]> {
        let c = self.cursor?;
        let target = (0..self.nodes.len())
            .rev()
            .find(|&n| n != c && promising(&self.nodes[n]))?;
        self.path = self.path_between(c, target);
        self.paths_built += 1;
        Some(&self.path)
    }

    /// Frontier backtracking: the path leads through `states` (nearest first), which join the
    /// tree as a new chain of planned nodes growing from the cursor (their `step` is `step`, the
    /// decision that planned them); the current branch stays as it is, so a later
    /// [`visit`](Self::visit) grows the tree from wherever the robot then is. Returns the new
    /// path (empty when `states` is empty or the tree is).
    pub(crate) fn set_path_through(
        &mut self,
        step: usize,
        states: &[IsoGaussian<DS>],
    ) -> &[NodeId] {
        self.path.clear();
        let Some(mut parent) = self.cursor else {
            return &self.path;
        };
        if states.is_empty() {
            return &self.path;
        }
        let branch = self.branches.len();
        self.branches.push(Branch {
            parent: Some(parent),
            nodes: Vec::new(),
        });
        for &state in states {
            let id = self.nodes.len();
            self.nodes.push(TreeNode {
                step,
                state,
                parent: Some(parent),
                branch,
                information: 0.0,
                obtainable_information: 0.0,
            });
            self.branches[branch].nodes.push(id);
            self.path.push(id);
            parent = id;
        }
        self.paths_built += 1;
        &self.path
    }

    /// Sighted backtracking: drop the first `index` states of the path (the robot heads
    /// straight for path state `index`). The cursor does not move.
    pub(crate) fn skip_path_to(&mut self, index: usize) {
        self.path.drain(..index.min(self.path.len()));
    }

    /// The spread rule ([`ResponseConfig::consume_within_spread`](crate::ResponseConfig)): drop
    /// the path states, nearest first, for which `near` holds, keeping at least `keep` states,
    /// and move the cursor to the last state dropped (the robot is there, or as good as there).
    /// Returns how many states left the path.
    pub(crate) fn consume_near(
        &mut self,
        keep: usize,
        mut near: impl FnMut(&TreeNode<DS>) -> bool,
    ) -> usize {
        let most = self.path.len().saturating_sub(keep);
        let k = self.path[..most]
            .iter()
            .take_while(|&&n| near(&self.nodes[n]))
            .count();
        if k > 0 {
            self.cursor = Some(self.path[k - 1]);
            self.path.drain(..k);
        }
        k
    }

    /// The next `count` states of the backtracking path, nearest first.
    pub fn next_path_states(&self, count: usize) -> &[NodeId] {
        &self.path[..count.min(self.path.len())]
    }

    /// The robot is heading for path state `index`: drop it and every nearer state from the path
    /// (`ℙ_BT ← ℙ_BT \ DAMS`) and move the cursor there. Returns whether the path is used up.
    pub(crate) fn consume(&mut self, index: usize) -> bool {
        let reached = self.path[index];
        self.path.drain(..=index);
        self.cursor = Some(reached);
        self.path.is_empty()
    }

    /// The robot is heading for path state `index`: drop every nearer state; drop `index` too
    /// only when it is the last state of the path. Moves the cursor there. Returns whether the
    /// path is used up.
    pub(crate) fn consume_passed(&mut self, index: usize) -> bool {
        let reached = self.path[index];
        if index + 1 == self.path.len() {
            self.path.clear();
        } else {
            self.path.drain(..index);
        }
        self.cursor = Some(reached);
        self.path.is_empty()
    }

    /// Algorithm A3 as printed (`ℙ_BT ← ℙ_BT \ DAMS`): the robot is heading for path state
    /// `index` after trying the farther candidates `index+1 .. considered` first; drop the chosen
    /// and those farther candidates, keep the nearer states, move the cursor to the chosen.
    /// Returns whether the path is used up.
    pub(crate) fn consume_considered(&mut self, index: usize, considered: usize) -> bool {
        let reached = self.path[index];
        let end = considered.clamp(index + 1, self.path.len());
        self.path.drain(index..end);
        self.cursor = Some(reached);
        self.path.is_empty()
    }
}
