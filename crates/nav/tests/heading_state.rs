//! The lidar perception of the navigation robot, reused by an application whose state is not
//! the 2-D position (a unicycle `(x, y, θ)`): `appraise_idiom::Projected` reads it at the
//! position, without a copy of its code.

use appraise_gridworld::{FREE, GridSpec, OCCUPIED, OccupancyGrid, UNKNOWN};
use appraise_idiom::{
    AppraisalParams, DecisionModel, GaussianPointModel, Grad, GradExt, Leading, PerceptionModel,
    Projected, Scalar, StandardMechanism, constraint, information_gain, stream_rng,
};
use appraise_nav::{FrontierSettings, LidarPerception, NavSettings};
use nalgebra::{Vector2, Vector3};
use rand::RngExt;

/// A walled 6 m x 4 m room at 25 cells per metre whose right half is unknown.
fn half_known_room() -> OccupancyGrid {
    let spec = GridSpec {
        width: 150,
        height: 100,
        resolution: 25.0,
        origin: [0.0, 0.0],
    };
    let mut g = OccupancyGrid::filled(spec, FREE);
    for ix in 75..150 {
        for iy in 0..100 {
            g.set(ix, iy, UNKNOWN);
        }
    }
    for ix in 0..150 {
        g.set(ix, 0, OCCUPIED);
        g.set(ix, 99, OCCUPIED);
    }
    for iy in 0..100 {
        g.set(0, iy, OCCUPIED);
        g.set(149, iy, OCCUPIED);
    }
    g
}

fn settings() -> NavSettings {
    let mut s = NavSettings::paper_goal_seeking();
    s.frontier = Some(FrontierSettings {
        clearance_margin: 0.05,
        prefer: 0.6,
        centring: 4.0,
        min_cluster_cells: 5,
        spacing: 0.5,
        unobservable_within: 0.0,
    });
    s
}

fn lidar<'g>(g: &'g OccupancyGrid, s: &NavSettings) -> LidarPerception<'g> {
    LidarPerception::new(g, s.beams(), s.range_likelihood(), s.indicator())
        .with_frontier(s.frontier_search())
}

#[test]
fn the_lidar_read_at_the_position_of_a_unicycle_state_is_the_lidar() {
    let g = half_known_room();
    let s = settings();
    let planar = lidar(&g, &s);
    let unicycle = Projected::new(lidar(&g, &s), Leading);
    let params = AppraisalParams::paper_goal_seeking();
    for (seed, (x, y, th)) in [(0.5, 0.5, 0.0), (2.6, 1.9, 3.0), (3.4, 2.2, -1.2)]
        .into_iter()
        .enumerate()
    {
        let seed = seed as u64;
        let (z2, z3) = (Vector2::new(x, y), Vector3::new(x, y, th));
        let (mut a, mut b) = (stream_rng(seed, 0), stream_rng(seed, 0));
        let (mut c2, mut c3) = (Vec::new(), Vec::new());
        let k2 = constraint(&params, &planar, &z2, &mut a, &mut c2);
        let k3 = constraint(&params, &unicycle, &z3, &mut b, &mut c3);
        assert_eq!(k2.to_bits(), k3.to_bits());
        let i2 = information_gain(&params, &planar, &z2, &mut a, &mut c2);
        let i3 = information_gain(&params, &unicycle, &z3, &mut b, &mut c3);
        assert_eq!(i2.to_bits(), i3.to_bits());
        assert_eq!(a.random::<u64>(), b.random::<u64>());
        // With derivatives: the heading gets none.
        let g3 = Vector3::new(
            Grad::<3>::variable(x, 0),
            Grad::<3>::variable(y, 1),
            Grad::<3>::variable(th, 2),
        );
        let g2 = Vector2::new(Grad::<2>::variable(x, 0), Grad::<2>::variable(y, 1));
        let (mut a, mut b) = (stream_rng(seed, 1), stream_rng(seed, 1));
        let d2 = information_gain(&params, &planar, &g2, &mut a, &mut c2);
        let d3 = information_gain(&params, &unicycle, &g3, &mut b, &mut c3);
        assert_eq!(d2.value(), d3.value());
        let (d2, d3) = (d2.gradient(), d3.gradient());
        assert_eq!([d2[0], d2[1], 0.0], d3);
    }
    // Near the unknown half there is information to be had (summed over seeds: with the
    // paper's M = 2 and N = 3 one estimate is often 0).
    let mut exploring = params.clone();
    exploring.info_gain_scale_factor = 1.0;
    let i: f64 = (0..20)
        .map(|seed| {
            let mut rng = stream_rng(seed, 9);
            let z = Vector3::new(2.8, 2.0, 1.0);
            information_gain(&exploring, &unicycle, &z, &mut rng, &mut Vec::new())
        })
        .sum();
    assert!(i > 0.0, "{i}");
}

#[test]
fn the_lidars_ways_are_lifted_to_the_unicycle_with_its_heading() {
    let g = half_known_room();
    let s = settings();
    let planar = lidar(&g, &s);
    let unicycle = Projected::new(lidar(&g, &s), Leading);
    let from = Vector3::new(1.0, 2.0, 0.7);
    let way2 = planar
        .way_to_information(&Vector2::new(1.0, 2.0))
        .expect("the unknown half has a frontier");
    let way3 = unicycle.way_to_information(&from).expect("the same way");
    assert_eq!(way2.len(), way3.len());
    for (p, z) in way2.iter().zip(&way3) {
        assert_eq!((z[0], z[1], z[2]), (p[0], p[1], 0.7));
    }
    // The frontier lies at the unknown half (x = 3 m).
    let last = way3.last().unwrap();
    assert!((last[0] - 3.0).abs() < 0.3, "{last:?}");
    for (to, clear) in [
        (Vector3::new(2.0, 2.0, -1.0), true),
        (Vector3::new(4.5, 2.0, 0.0), false),
    ] {
        assert_eq!(unicycle.way_is_clear(&from, &to), clear);
        assert_eq!(
            planar.way_is_clear(&Vector2::new(1.0, 2.0), &Vector2::new(to[0], to[1])),
            clear
        );
    }
}

#[test]
fn a_rollout_of_a_three_dimensional_state_is_kept_off_the_lidars_walls() {
    let mut g = half_known_room();
    // A known wall at x = 2 m.
    for iy in 0..100 {
        g.set(50, iy, OCCUPIED);
    }
    let s = settings();
    let perception = Projected::new(lidar(&g, &s), Leading);
    let robot = GaussianPointModel::from_three_sigma(
        Vector3::new(1.0, 2.0, 0.0),
        0.2,
        0.2,
        Vector3::new(2.0, 2.0, 2.0),
    );
    let params = AppraisalParams::paper_goal_seeking();
    let decision = DecisionModel {
        planning: &robot,
        perception: &perception,
        params: &params,
        past_states: &[],
    };
    let ca = StandardMechanism::constraint_avoidance();
    let eps = [Vector3::zeros(); 2];
    let mut rng = stream_rng(4, 0);
    let start = Vector3::new(1.0, 2.0, 0.0);
    // Two steps of 0.5 m to the right end 0 m from the wall; two steps up stay clear.
    let right = [Vector3::new(0.75, 0.5, 0.9); 2];
    let up = [Vector3::new(0.5, 0.75, 0.1); 2];
    let into = decision.appraise(&ca, &start, &right, &eps, &mut rng);
    let along = decision.appraise(&ca, &start, &up, &eps, &mut rng);
    assert!(into.appraisals.accumulated_constraints < 0.01, "{into:?}");
    assert!(along.appraisals.accumulated_constraints > 0.99, "{along:?}");
}
