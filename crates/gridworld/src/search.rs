//! The priority queue of the grid's shortest-way searches (the geodesic goal field of
//! [`GoalDistance`](crate::GoalDistance), the way to the nearest frontier of
//! [`FrontierMap`](crate::FrontierMap)): cells by cost, cheapest first, ties by the smaller cell
//! index, so every search expands its cells in one order whatever the platform.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

#[derive(Clone, Copy, PartialEq)]
struct Entry {
    cost: f64,
    cell: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap pops the greatest: the lowest cost, then the lowest cell index.
        other
            .cost
            .total_cmp(&self.cost)
            .then_with(|| other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Cells waiting to be expanded, with their tentative costs (a cell may be queued more than
/// once; the search skips the stale entries).
#[derive(Default)]
pub(crate) struct CellQueue(BinaryHeap<Entry>);

impl CellQueue {
    /// An empty queue.
    pub(crate) fn new() -> Self {
        Self::default()
    }

    /// Queue `cell` at `cost`.
    pub(crate) fn push(&mut self, cost: f64, cell: usize) {
        self.0.push(Entry { cost, cell });
    }

    /// The cheapest queued `(cost, cell)`.
    pub(crate) fn pop(&mut self) -> Option<(f64, usize)> {
        self.0.pop().map(|e| (e.cost, e.cell))
    }
}

#[cfg(test)]
mod tests {
    use super::CellQueue;

    #[test]
    fn cheapest_first_and_ties_by_the_smaller_cell() {
        let mut q = CellQueue::new();
        for (c, i) in [(2.0, 1), (1.0, 7), (1.0, 3), (0.5, 9)] {
            q.push(c, i);
        }
        let order: Vec<_> = std::iter::from_fn(|| q.pop()).collect();
        assert_eq!(order, [(0.5, 9), (1.0, 3), (1.0, 7), (2.0, 1)]);
    }
}
