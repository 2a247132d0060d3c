use appraise_gridworld::{ConfigSpace, FREE, OCCUPIED, UNKNOWN, World, WorldConfig, disc_collides};

use super::util::*;

fn c_world() -> World {
    let g = raster(&load_map("C_shape.json"));
    World::new(
        g,
        WorldConfig::goal_seeking(),
        [4.0, 12.0],
        Some([16.28, 7.04]),
        3,
    )
    .unwrap()
}

#[test]
fn reset_scans_once_and_observation_is_consistent() {
    let mut w = c_world();
    let obs = w.reset();
    assert_eq!(obs.position, [4.0, 12.0]);
    assert_eq!(obs.goal, Some([16.28, 7.04]));
    assert_eq!(obs.step, 0);
    let (free, unknown, occ) = obs.belief.counts();
    assert!(free > 0 && unknown > 0 && occ > 0);
    let f = w.explored_fraction();
    assert!(f > 0.0 && f < 1.0);
    // The robot's own cell and the wall 2 m above (y = 14) are seen; far-away cells are not.
    assert_eq!(w.belief().value_at([4.0, 12.0]), FREE);
    assert_eq!(w.belief().value_at([4.0, 14.01]), OCCUPIED);
    assert_eq!(w.belief().value_at([20.0, 2.0]), UNKNOWN);
    // Belief values are always the true ones where known.
    for (b, t) in w.belief().cells.iter().zip(&w.truth().cells) {
        assert!(*b == UNKNOWN || b == t);
    }
}

#[test]
fn step_into_a_wall_stops_at_contact_and_flags_a_collision() {
    let mut w = c_world();
    // Wall y = 14 is 2 m above; ask for 3 m up.
    let out = w.step([0.0, 3.0]);
    let (collided, done, travelled) = (out.collided, out.done, out.travelled);
    assert!(collided);
    assert!(!done);
    let p = w.position();
    assert_eq!(p[0], 4.0);
    let r = 0.35;
    // Stopped within one sub-step (3 m / 50) of contact, contact being when the disc reaches the
    // first obstacle cell centre at y = 14.02.
    assert!(p[1] < 14.02 - r + 1e-9, "{p:?}");
    assert!(p[1] > 14.02 - r - 3.0 / 50.0 - 1e-9, "{p:?}");
    assert!(!w.collides(p));
    assert!(w.collides([p[0], p[1] + 3.0 / 50.0]));
    assert!((travelled - (p[1] - 12.0)).abs() < 1e-9);
    assert_eq!(w.collisions(), 1);
    // Pushing again: no motion, still a collision.
    // Pushing again: sub-steps are now 2 cm, so at most 2 more fit before contact.
    let out = w.step([0.0, 1.0]);
    assert!(out.collided);
    assert!(out.travelled < 3.0 / 50.0);
    // A free step is not a collision.
    let out = w.step([1.0, -1.0]);
    assert!(!out.collided);
    assert!((out.travelled - 2f64.sqrt()).abs() < 1e-9);
}

#[test]
fn explored_fraction_never_decreases_and_goal_ends_the_episode() {
    let mut w = c_world();
    let cs = ConfigSpace::new(w.truth(), 0.35 + 0.04);
    let path = cs
        .shortest_path([4.0, 12.0], [16.28, 7.04])
        .expect("C_shape goal reachable");
    let mut last = w.explored_fraction();
    let mut reached = false;
    for chunk in path
        .chunks(12)
        .skip(1)
        .chain(std::iter::once(&path[path.len() - 1..]))
    {
        let target = chunk[0];
        let p = w.position();
        let out = w.step([target[0] - p[0], target[1] - p[1]]);
        assert!(!out.collided, "scripted path collided at {p:?}");
        assert!(out.explored_fraction >= last);
        last = out.explored_fraction;
        if out.done {
            assert!(out.reached_goal);
            reached = true;
            break;
        }
    }
    assert!(reached);
    assert!(w.total_travelled() > 12.0);
    assert_eq!(w.trajectory().len(), w.steps() + 1);
}

#[test]
fn skipping_rescans_is_identical_to_scanning_every_sub_step() {
    // Reference: a lidar applied after every sub-step, straight from the definition.
    let mut w = c_world();
    let truth = w.truth().clone();
    let mut belief = truth.unknown_like();
    let spec = truth.spec;
    let scan = |belief: &mut appraise_gridworld::OccupancyGrid, p: [f64; 2]| {
        let (cx, cy) = spec.cell_of(p);
        for k in 0..360 {
            let a = (k as f64).to_radians();
            for j in 0..=100 {
                let x = cx + (j as f64 * a.cos()).round() as i64;
                let y = cy + (j as f64 * a.sin()).round() as i64;
                let Some((ux, uy)) = spec.checked_cell(x, y) else {
                    break;
                };
                let t = truth.get(ux, uy);
                if t != UNKNOWN {
                    belief.set(ux, uy, t);
                }
                if t != FREE {
                    break;
                }
            }
        }
    };
    scan(&mut belief, [4.0, 12.0]);
    assert_same(&belief, w.belief());
    let mut p = [4.0, 12.0];
    for action in [
        [1.0, -0.3],
        [0.4, -1.0],
        [-0.7, 0.2],
        [0.0, 3.0],
        [1.0, 0.0],
    ] {
        let out = w.step(action);
        let collided = out.collided;
        let p0 = p;
        for k in 1..=50 {
            let f = k as f64 / 50.0;
            let q = [p0[0] + f * action[0], p0[1] + f * action[1]];
            if disc_collides(&truth, q, 0.35) {
                assert!(collided);
                break;
            }
            p = q;
            scan(&mut belief, q);
        }
        assert_eq!(p, w.position());
        assert_same(&belief, w.belief());
    }
}

#[test]
fn colliding_start_is_replaced_deterministically() {
    let g = raster(&load_map("C_shape.json"));
    let inside_wall = [-0.2, 5.0];
    let a = World::new(
        g.clone(),
        WorldConfig::goal_seeking(),
        inside_wall,
        None,
        42,
    )
    .unwrap();
    let b = World::new(
        g.clone(),
        WorldConfig::goal_seeking(),
        inside_wall,
        None,
        42,
    )
    .unwrap();
    let c = World::new(
        g.clone(),
        WorldConfig::goal_seeking(),
        inside_wall,
        None,
        43,
    )
    .unwrap();
    assert_eq!(a.start(), b.start());
    assert_ne!(a.start(), c.start());
    let spec = g.spec;
    let size = spec.size_m();
    for w in [&a, &c] {
        let s = w.start();
        assert!(!w.collides(s));
        let fx = (s[0] - spec.origin[0]) / size[0];
        let fy = (s[1] - spec.origin[1]) / size[1];
        assert!((0.1..=0.8).contains(&fx) && (0.1..=0.8).contains(&fy));
    }
}

#[test]
fn without_goal_exploration_ends_at_max_steps() {
    let g = raster(&load_map("V_shape.json"));
    let cfg = WorldConfig {
        max_steps: 3,
        ..WorldConfig::exploration()
    };
    let mut w = World::new(g, cfg, [3.0, 6.0], None, 0).unwrap();
    assert!(!w.step([0.5, 0.0]).done);
    assert!(!w.step([0.5, 0.0]).done);
    let out = w.step([f64::NAN, 0.0]);
    assert!(out.done && !out.reached_goal);
    assert_eq!(out.travelled, 0.0);
}

fn assert_same(a: &appraise_gridworld::OccupancyGrid, b: &appraise_gridworld::OccupancyGrid) {
    assert_eq!(a.spec, b.spec);
    let diff: Vec<_> = (0..a.cells.len())
        .filter(|&i| a.cells[i] != b.cells[i])
        .map(|i| (a.spec.cell_of_index(i), a.cells[i], b.cells[i]))
        .collect();
    assert!(
        diff.is_empty(),
        "{} cells differ, first: {:?}",
        diff.len(),
        &diff[..diff.len().min(5)]
    );
}
