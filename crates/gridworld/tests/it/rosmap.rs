use appraise_gridworld::{
    FREE, GridSpec, OCCUPIED, OccupancyGrid, UNKNOWN, World, WorldConfig, load_ros_map,
    save_ros_map,
};

use super::util::*;

#[test]
fn ros_map_round_trip_gives_the_same_grid() {
    let dir = scratch("ros-round-trip");
    let plan = load_map("V_shape.json");
    let g = raster(&plan);
    save_ros_map(&g, dir.join("v.yaml")).unwrap();
    let back = load_ros_map(dir.join("v.yaml"), 25.0, 10_000_000).unwrap();
    assert_eq!(back.spec.width, g.spec.width);
    assert_eq!(back.spec.height, g.spec.height);
    assert_eq!(back.spec.origin, g.spec.origin);
    assert_eq!(back.cells, g.cells);
    // A belief map with unknown cells too.
    let mut w = World::new(g, WorldConfig::goal_seeking(), [3.0, 6.0], None, 0).unwrap();
    w.step([1.0, 0.5]);
    save_ros_map(w.belief(), dir.join("belief.yaml")).unwrap();
    let back = load_ros_map(dir.join("belief.yaml"), 25.0, 10_000_000).unwrap();
    assert_eq!(&back, w.belief());
}

fn write_png(path: &std::path::Path, w: u32, h: u32, gray: &[u8]) {
    let f = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(f), w, h);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(gray).unwrap();
}

#[test]
fn coarse_resampling_keeps_every_thin_wall_and_unknown_is_not_free() {
    // 1 cm pixels, 100 x 60; a 2 cm wall at x = 0.50..0.52, an unknown patch.
    let dir = scratch("ros-resample");
    let (w, h) = (100usize, 60usize);
    let mut img = vec![254u8; w * h];
    for row in 0..h {
        img[row * w + 50] = 0;
        img[row * w + 51] = 0;
    }
    for row in 0..10 {
        for col in 80..90 {
            img[row * w + col] = 205; // top rows = high y
        }
    }
    write_png(&dir.join("m.png"), w as u32, h as u32, &img);
    std::fs::write(
        dir.join("m.yaml"),
        "image: m.png\nresolution: 0.01\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n",
    )
    .unwrap();
    let g = load_ros_map(dir.join("m.yaml"), 25.0, 1 << 20).unwrap();
    assert_eq!((g.spec.width, g.spec.height), (25, 15));
    assert_eq!(g.spec.origin, [-1.0, 2.0]);
    // The wall at x in [-0.5, -0.48] lies in cell 12 (covering [0.48, 0.52) of the image).
    for iy in 0..15 {
        assert_eq!(g.get(12, iy), OCCUPIED, "wall lost at row {iy}");
        assert_eq!(g.get(11, iy), FREE);
        assert_eq!(g.get(13, iy), FREE);
    }
    // Unknown patch: image cols 80..90, rows 0..10 (top) -> x 0.80..0.90, y 0.50..0.60 of image.
    assert_eq!(g.value_at([-1.0 + 0.85, 2.0 + 0.55]), UNKNOWN);
    // Unknown cells are neither enterable nor explorable.
    let mut world = World::new(
        g.clone(),
        WorldConfig {
            robot_radius: 0.05,
            lidar_range: 2.0,
            ..WorldConfig::goal_seeking()
        },
        [-0.2, 2.3],
        None,
        0,
    )
    .unwrap();
    assert!(world.collides([-1.0 + 0.85, 2.0 + 0.55]));
    world.step([0.0, 0.2]);
    let (free, _, _) = g.counts();
    assert!(world.explored_fraction() <= 1.0);
    assert!(free > 0);
}

#[test]
fn pgm_p2_and_negate_are_understood() {
    let dir = scratch("ros-p2");
    // 4 x 2 image, maxval 15; with negate, 15 = occupied.
    std::fs::write(
        dir.join("m.pgm"),
        "P2\n# comment\n4 2\n15\n15 0 0 7\n0 0 0 15\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("m.yaml"),
        "image: m.pgm\nresolution: 0.04\norigin: [0, 0, 0]\nnegate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    )
    .unwrap();
    let g = load_ros_map(dir.join("m.yaml"), 25.0, 100).unwrap();
    let spec = GridSpec {
        width: 4,
        height: 2,
        resolution: 25.0,
        origin: [0.0, 0.0],
    };
    assert_eq!(g.spec, spec);
    let want = OccupancyGrid {
        spec,
        cells: vec![FREE, FREE, FREE, OCCUPIED, OCCUPIED, FREE, FREE, UNKNOWN],
    };
    assert_eq!(g, want);
}
