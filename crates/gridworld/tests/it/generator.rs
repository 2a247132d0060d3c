use appraise_gridworld::{
    ConfigSpace, FloorPlan, GeneratorOptions, RasterOptions, World, WorldConfig,
    generate_floor_plan, generate_plan_set, try_generate_floor_plan,
};

#[test]
fn default_plans_satisfy_the_table_3_selection_and_are_deterministic() {
    let plans = generate_plan_set(6, 11);
    assert_eq!(plans.len(), 6);
    for (i, p) in plans.iter().enumerate() {
        assert_eq!(p.id, format!("gen-{i:04}"));
        assert!(
            p.vertex_bbox().area() > 100.0,
            "{}: area {}",
            p.id,
            p.vertex_bbox().area()
        );
        let rooms: usize = p
            .room_category
            .iter()
            .filter(|(k, _)| k.as_str() != "corridor")
            .map(|(_, v)| v.len())
            .sum();
        assert!(rooms > 3, "{}: {rooms} rooms", p.id);
        assert_eq!(p.room_num, p.rooms().len());
        // JSON round trip.
        let back = FloorPlan::from_json_str(&p.to_json_string(), &p.id).unwrap();
        assert_eq!(&back, p);
    }
    assert_eq!(generate_plan_set(3, 11), plans[..3].to_vec());
    assert_ne!(generate_plan_set(1, 12)[0].verts, plans[0].verts);
}

#[test]
fn every_room_is_reachable_at_0_2_m_and_walls_exist() {
    for seed in 0..8 {
        let p = generate_floor_plan(&GeneratorOptions::default(), seed);
        let g = p.rasterize(&RasterOptions::default()).unwrap();
        let cs = ConfigSpace::new(&g, 0.2);
        let (label, _) = cs.components();
        let centre = |b: &[f64; 4]| [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0];
        let rooms = p.rooms();
        let l0 = {
            let (x, y) = cs.snap(centre(&rooms[0].1)).unwrap();
            label[cs.spec.index(x, y)]
        };
        for (name, b) in &rooms {
            let (x, y) = cs
                .snap(centre(b))
                .unwrap_or_else(|| panic!("seed {seed} {name}"));
            assert_eq!(
                label[cs.spec.index(x, y)],
                l0,
                "seed {seed}: {name} not connected"
            );
        }
        // Interior walls survive: a real plan has clearly more obstacle cells than its border.
        let (free, _, occ) = g.counts();
        let border = 2 * 10 * (g.spec.width + g.spec.height);
        assert!(occ > border + 500, "seed {seed}: no interior walls?");
        assert!(free > 50_000);
    }
}

#[test]
fn invalid_generator_options_are_errors() {
    let bad = GeneratorOptions {
        wall_thickness_m: f64::NAN,
        ..GeneratorOptions::default()
    };
    assert!(try_generate_floor_plan(&bad, 0).is_err());
    // The infallible entry point falls back to the defaults.
    let p = generate_floor_plan(&bad, 0);
    assert!(p.vertex_bbox().area() > 100.0);
}

#[test]
fn scripted_tour_of_every_room_explores_more_than_95_percent() {
    let plan = generate_floor_plan(&GeneratorOptions::default(), 5);
    let truth = plan.rasterize(&RasterOptions::default()).unwrap();
    let cfg = WorldConfig {
        robot_radius: 0.2,
        lidar_range: 5.0,
        max_steps: 1_000_000,
        explore_done_fraction: 1.0,
        ..WorldConfig::exploration()
    };
    let cs = ConfigSpace::new(&truth, 0.2 + 0.06);
    let rooms = plan.rooms();
    let mut waypoints = Vec::new();
    for (_, b) in &rooms {
        let c = [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0];
        waypoints.push(c);
        // Long rooms (corridors): also visit both ends.
        let (w, h) = (b[2] - b[0], b[3] - b[1]);
        if w > 4.0 {
            waypoints.push([b[0] + 1.0, c[1]]);
            waypoints.push([b[2] - 1.0, c[1]]);
        }
        if h > 4.0 {
            waypoints.push([c[0], b[1] + 1.0]);
            waypoints.push([c[0], b[3] - 1.0]);
        }
    }
    let start = {
        let (x, y) = cs.snap(waypoints[0]).unwrap();
        cs.spec.cell_center(x, y)
    };
    let mut world = World::new(truth, cfg, start, None, 0).unwrap();
    assert_eq!(world.start(), start);
    let mut last = world.explored_fraction();
    for wp in &waypoints {
        let path = cs
            .shortest_path(world.position(), *wp)
            .unwrap_or_else(|| panic!("waypoint {wp:?} unreachable"));
        for chunk in path
            .chunks(5)
            .skip(1)
            .chain(std::iter::once(&path[path.len() - 1..]))
        {
            let p = world.position();
            let out = world.step([chunk[0][0] - p[0], chunk[0][1] - p[1]]);
            assert!(!out.collided, "tour collided near {p:?}");
            assert!(out.explored_fraction >= last, "explored fraction decreased");
            last = out.explored_fraction;
        }
    }
    assert!(last > 0.95, "explored only {last}");
}
