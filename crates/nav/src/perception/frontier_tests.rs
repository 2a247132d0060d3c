use super::*;
use appraise_gridworld::{FREE, FrontierSearch, GridSpec, OCCUPIED, UNKNOWN};
use appraise_idiom::sensors::{LogisticIndicator, RangeLikelihood};

/// A known 2 m x 2 m room walled on three sides, open to unknown space at x >= 2 m.
pub(super) fn room() -> OccupancyGrid {
    let spec = GridSpec {
        width: 100,
        height: 50,
        resolution: 25.0,
        origin: [0.0, 0.0],
    };
    let mut g = OccupancyGrid::filled(spec, UNKNOWN);
    for iy in 0..50 {
        for ix in 0..50 {
            let wall = ix < 3 || !(3..47).contains(&iy);
            g.set(ix, iy, if wall { OCCUPIED } else { FREE });
        }
    }
    g
}

pub(super) fn lidar(g: &OccupancyGrid) -> LidarPerception<'_> {
    LidarPerception::new(
        g,
        360,
        RangeLikelihood {
            range: 2.0,
            sigma_hit: 0.1,
            p_hit: 0.99999,
            p_rand: 1e-5,
        },
        LogisticIndicator {
            scale: 500.0,
            d_min: 0.2,
        },
    )
}

/// The frontier search of the tests: a 0.2 m robot, states 0.5 m apart.
fn way(unobservable_within: f64) -> FrontierWay {
    FrontierWay {
        search: FrontierSearch {
            clearance: 0.25,
            prefer: 0.5,
            centring: 4.0,
            min_cluster_cells: 5,
            lookahead: 0.5,
        },
        fallback_clearance: 0.2,
        spacing: 0.5,
        unobservable_within,
    }
}

#[test]
fn the_way_to_information_ends_at_the_frontier_in_evenly_spaced_states() {
    let g = room();
    let from = SVector::<f64, 2>::new(0.5, 1.0);
    // Off by default: the paper's perception knows of no such way.
    assert!(lidar(&g).way_to_information(&from).is_none());
    let way = way(0.0);
    let p = lidar(&g).with_frontier(Some(way));
    let states = p
        .way_to_information(&from)
        .expect("the open side is a frontier");
    let last = states.last().unwrap();
    assert!((1.96..2.0).contains(&last.x), "{last:?}");
    assert!(states.len() >= 3, "{states:?}");
    for w in states.windows(2) {
        let d = (w[1] - w[0]).norm();
        assert!(d <= 0.5 * std::f64::consts::SQRT_2 + 1e-9, "{d}");
    }
    // A fully known map has no frontier.
    let mut known = g.clone();
    for c in known.cells.iter_mut() {
        if *c == UNKNOWN {
            *c = OCCUPIED;
        }
    }
    assert!(
        lidar(&known)
            .with_frontier(Some(way))
            .way_to_information(&from)
            .is_none()
    );
}

/// With `unobservable_within`, a frontier the robot has stood next to is given up: the way
/// leads to the next frontier, or there is none.
#[test]
fn frontiers_next_to_visited_positions_are_given_up() {
    let mut g = room();
    // An unknown pocket inside the room, left of the robot.
    for iy in 20..25 {
        for ix in 10..15 {
            g.set(ix, iy, UNKNOWN);
        }
    }
    let from = SVector::<f64, 2>::new(0.9, 0.9);
    let end = |within, visited: &[[f64; 2]]| {
        let p = lidar(&g)
            .with_frontier(Some(way(within)))
            .with_visited(visited);
        *p.way_to_information(&from)
            .expect("a frontier")
            .last()
            .unwrap()
    };
    let visited = [[0.5, 0.7], [0.9, 0.9]];
    // The pocket (x in [0.4, 0.6) m) is the nearest frontier ...
    for (within, visited) in [(0.0, &visited[..]), (0.5, &[][..])] {
        let e = end(within, visited);
        assert!(e.x < 0.7, "{within}: {e:?}");
    }
    // ... until the robot has stood within 0.5 m of all of its frontier cells.
    let e = end(0.5, &visited);
    assert!((1.96..2.0).contains(&e.x), "{e:?}");
}
