use appraise_gridworld::{ConfigSpace, FREE, OCCUPIED, World, WorldConfig, reachable};

use super::util::*;

#[test]
fn all_four_goal_seeking_maps_load_and_rasterise() {
    for name in [
        "C_shape.json",
        "U_shape.json",
        "V_shape.json",
        "double_U_shape.json",
    ] {
        let plan = load_map(name);
        let g = raster(&plan);
        let bb = plan.vertex_bbox();
        // Floor-plan coordinates are preserved: origin = bbox_min - 10 / 25.
        assert!(
            (g.spec.origin[0] - (bb.min[0] - 0.4)).abs() < 1e-12,
            "{name}"
        );
        assert!(
            (g.spec.origin[1] - (bb.min[1] - 0.4)).abs() < 1e-12,
            "{name}"
        );
        // 10-cell obstacle border.
        for ix in 0..g.spec.width {
            for iy in (0..10).chain(g.spec.height - 10..g.spec.height) {
                assert_eq!(g.get(ix, iy), OCCUPIED, "{name} border ({ix},{iy})");
            }
        }
        for iy in 0..g.spec.height {
            for ix in (0..10).chain(g.spec.width - 10..g.spec.width) {
                assert_eq!(g.get(ix, iy), OCCUPIED, "{name} border ({ix},{iy})");
            }
        }
        let (free, _, _) = g.counts();
        assert!(free > 1000, "{name}: only {free} free cells");
    }
}

#[test]
fn every_scenario_goal_is_reachable_so_slits_vanish() {
    let sc = scenarios();
    assert_eq!(sc.len(), 4);
    for s in &sc {
        let g = raster(&load_map(&s.map));
        assert_eq!(g.value_at(s.start), FREE, "{}: start not free", s.name);
        assert_eq!(g.value_at(s.goal), FREE, "{}: goal not free", s.name);
        assert!(
            reachable(&g, s.start, s.goal, s.robot_radius),
            "{}: goal not reachable at radius {}",
            s.name,
            s.robot_radius
        );
        // The start is a valid pose, so World keeps it.
        let cfg = WorldConfig {
            robot_radius: s.robot_radius,
            ..WorldConfig::goal_seeking()
        };
        let w = World::new(g.clone(), cfg, s.start, Some(s.goal), 1).unwrap();
        assert_eq!(w.start(), s.start, "{}", s.name);
    }
}

#[test]
fn slits_are_erased_along_their_whole_length() {
    // C_shape: the slit from (0, 11.856) to (5.94, 11.856) must leave no obstacle cell.
    let g = raster(&load_map("C_shape.json"));
    let y = 11.855848439664433;
    let mut x = 0.05;
    while x < 5.9 {
        assert_eq!(g.value_at([x, y]), FREE, "slit cell at x={x}");
        assert_eq!(g.value_at([x, y + 0.02]), FREE);
        assert_eq!(g.value_at([x, y - 0.02]), FREE);
        x += 0.02;
    }
    // The C itself is an obstacle: the band between radii ~3.9 and ~5.15 around (7.9, 8.5).
    assert_eq!(g.value_at([7.9 + 4.5, 8.5]), OCCUPIED);
    assert_eq!(g.value_at([7.9, 8.5 - 4.5]), OCCUPIED);
    // ... and its inside is free.
    assert_eq!(g.value_at([7.9, 8.5]), FREE);
}

#[test]
fn comb_pillars_survive_rasterisation() {
    let g = raster(&load_map("U_shape.json"));
    for k in 0..6 {
        let y = 2.1 + 0.4 * k as f64;
        assert_eq!(g.value_at([4.4, y]), OCCUPIED, "pillar {k}");
        assert_eq!(g.value_at([4.4, y + 0.2]), FREE, "gap {k}");
    }
    // Both walls of the U.
    assert_eq!(g.value_at([3.0, 1.6]), OCCUPIED);
    assert_eq!(g.value_at([3.0, 4.6]), OCCUPIED);
    // The 0.35 m robot cannot leave the U through the comb, but goes around.
    let cs = ConfigSpace::new(&g, 0.1);
    assert!(cs.snap([3.48, 2.96]).is_some());
}
