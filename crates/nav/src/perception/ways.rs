//! The ways through the known part of the belief map: whether a straight way is clear (sighted
//! backtracking) and the way to the nearest frontier (frontier backtracking), both beyond the
//! paper.

use super::LidarPerception;
use appraise_gridworld::{FrontierMap, FrontierSearch, disc_collides};
use nalgebra::SVector;

/// How [`LidarPerception::way_to_information`](appraise_idiom::PerceptionModel::way_to_information)
/// finds the way to the nearest frontier (beyond the paper; see
/// [`NavSettings::frontier`](crate::NavSettings::frontier)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontierWay {
    /// The search (its clearance includes the robot's radius).
    pub search: FrontierSearch,
    /// The clearance of a second search when the first finds no frontier (the robot's radius).
    pub fallback_clearance: f64,
    /// The distance between the states of the way handed out (metres).
    pub spacing: f64,
    /// Frontier cells within this distance (metres) of a visited position
    /// ([`LidarPerception::with_visited`]) are given up; 0: none.
    pub unobservable_within: f64,
}
impl LidarPerception<'_> {
    /// [`PerceptionModel::way_is_clear`](appraise_idiom::PerceptionModel::way_is_clear) of the
    /// lidar.
    #[inline]
    pub(super) fn swept_disc_is_known_free(
        &self,
        from: &SVector<f64, 2>,
        to: &SVector<f64, 2>,
    ) -> bool {
        let spacing = self.belief.spec.cell_size();
        let n = ((to - from).norm() / spacing).ceil().max(1.0) as usize;
        let r = self.indicator.d_min + 0.5 * spacing;
        (0..=n).all(|k| {
            let p = from + (to - from) * (k as f64 / n as f64);
            !disc_collides(self.belief, [p.x, p.y], r)
        })
    }

    /// [`PerceptionModel::way_to_information`](appraise_idiom::PerceptionModel::way_to_information)
    /// of the lidar.
    pub(super) fn way_to_nearest_frontier(
        &self,
        from: &SVector<f64, 2>,
    ) -> Option<Vec<SVector<f64, 2>>> {
        let f = self.frontier.as_ref()?;
        let from = [from.x, from.y];
        let map = FrontierMap::without_frontiers_near(
            self.belief,
            FrontierMap::reach_of(&f.search),
            self.visited,
            f.unobservable_within,
        );
        let path = map.nearest_path(from, &f.search).or_else(|| {
            let mut search = f.search;
            search.clearance = f.fallback_clearance;
            map.nearest_path(from, &search)
        })?;
        let mut way = Vec::new();
        let mut arc = 0.0;
        let mut next = f.spacing;
        for w in path.waypoints.windows(2) {
            arc += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            if arc >= next {
                way.push(SVector::<f64, 2>::new(w[1][0], w[1][1]));
                next = arc + f.spacing;
            }
        }
        let last = *path.waypoints.last().expect("a way has a cell");
        if way.last().is_none_or(|p| (p.x, p.y) != (last[0], last[1])) {
            way.push(SVector::<f64, 2>::new(last[0], last[1]));
        }
        Some(way)
    }
}
