use appraise_gridworld::{
    FREE, FloorPlan, GridError, GridSpec, OccupancyGrid, RasterOptions, World, WorldConfig,
    load_floor_plan, load_ros_map, save_ros_map,
};

use super::util::scratch;

const SQUARE: &str = r#"{"verts": [[0,0],[4,0],[4,4],[0,4]], "id": "sq", "room_num": 1,
  "room_category": {"room": [[0,0,4,4]]}, "bbox": {"min": [0,0], "max": [4,4]}}"#;

#[test]
fn missing_file_is_an_io_error() {
    let e = load_floor_plan("/nonexistent/plan.json").unwrap_err();
    match e {
        GridError::Io { path, source } => {
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
            assert!(path.ends_with("plan.json"));
        }
        other => panic!("unexpected {other}"),
    }
    let e = load_ros_map("/nonexistent/map.yaml", 25.0, 1 << 20).unwrap_err();
    assert!(matches!(e, GridError::Io { .. }), "{e}");
}

#[test]
fn malformed_json_names_the_source() {
    let e = FloorPlan::from_json_str("{\"verts\": [[0,0],", "bad.json").unwrap_err();
    assert!(
        matches!(&e, GridError::Json { source_name, .. } if source_name == "bad.json"),
        "{e}"
    );
    assert!(e.to_string().contains("bad.json"));
}

#[test]
fn missing_and_invalid_fields() {
    let e = FloorPlan::from_json_str(r#"{"id": "x"}"#, "m.json").unwrap_err();
    assert!(
        matches!(&e, GridError::InvalidField { field, .. } if field == "verts"),
        "{e}"
    );
    let e = FloorPlan::from_json_str(r#"{"verts": [[0,0],[1,"a"],[1,1]]}"#, "m.json").unwrap_err();
    assert!(
        matches!(&e, GridError::InvalidField { field, .. } if field == "verts[1][1]"),
        "{e}"
    );
    let e = FloorPlan::from_json_str(
        r#"{"verts": [[0,0],[1,0],[1,1]], "room_num": -2}"#,
        "m.json",
    )
    .unwrap_err();
    assert!(
        matches!(&e, GridError::InvalidField { field, .. } if field == "room_num"),
        "{e}"
    );
}

#[test]
fn fewer_than_three_vertices() {
    let e = FloorPlan::from_json_str(r#"{"verts": [[0,0],[1,0]]}"#, "two.json").unwrap_err();
    assert!(
        matches!(e, GridError::TooFewVertices { count: 2, .. }),
        "{e}"
    );
}

#[test]
fn non_finite_coordinates() {
    let mut plan = FloorPlan::from_json_str(SQUARE, "sq.json").unwrap();
    plan.verts[2][1] = f64::NAN;
    let e = plan.rasterize(&RasterOptions::default()).unwrap_err();
    assert!(
        matches!(&e, GridError::NonFinite { field, .. } if field == "verts[2][1]"),
        "{e}"
    );
    plan.verts[2][1] = f64::INFINITY;
    assert!(matches!(
        plan.validate("sq"),
        Err(GridError::NonFinite { .. })
    ));
    // JSON cannot spell NaN; an overflowing literal is rejected either by the parser or as
    // non-finite, never accepted.
    let r = FloorPlan::from_json_str(r#"{"verts": [[0,0],[1e999,0],[1,1]]}"#, "inf.json");
    assert!(matches!(
        r,
        Err(GridError::Json { .. } | GridError::NonFinite { .. })
    ));
}

#[test]
fn map_larger_than_the_limit() {
    let plan = FloorPlan::from_json_str(SQUARE, "sq.json").unwrap();
    let opts = RasterOptions {
        max_cells: 1000,
        ..RasterOptions::default()
    };
    let e = plan.rasterize(&opts).unwrap_err();
    assert!(
        matches!(
            e,
            GridError::TooLarge {
                max_cells: 1000,
                ..
            }
        ),
        "{e}"
    );
    // Same for a ROS map.
    let dir = scratch("too-large");
    let g = OccupancyGrid::filled(
        GridSpec {
            width: 50,
            height: 40,
            resolution: 25.0,
            origin: [0.0, 0.0],
        },
        FREE,
    );
    save_ros_map(&g, dir.join("m.yaml")).unwrap();
    let e = load_ros_map(dir.join("m.yaml"), 25.0, 1000).unwrap_err();
    assert!(matches!(e, GridError::TooLarge { .. }), "{e}");
}

#[test]
fn image_that_does_not_decode() {
    let dir = scratch("bad-image");
    let yaml = "image: m.png\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::fs::write(dir.join("m.yaml"), yaml).unwrap();
    std::fs::write(dir.join("m.png"), b"\x89PNG\r\n\x1a\n garbage").unwrap();
    let e = load_ros_map(dir.join("m.yaml"), 25.0, 1 << 20).unwrap_err();
    assert!(matches!(e, GridError::ImageDecode { .. }), "{e}");
    std::fs::write(dir.join("m.png"), b"P5\n10 10\n255\nshort").unwrap();
    let e = load_ros_map(dir.join("m.yaml"), 25.0, 1 << 20).unwrap_err();
    assert!(matches!(e, GridError::ImageDecode { .. }), "{e}");
    std::fs::write(dir.join("m.png"), b"GIF89a").unwrap();
    let e = load_ros_map(dir.join("m.yaml"), 25.0, 1 << 20).unwrap_err();
    assert!(matches!(e, GridError::ImageDecode { .. }), "{e}");
}

#[test]
fn malformed_yaml_and_bad_yaml_fields() {
    let dir = scratch("bad-yaml");
    let p = dir.join("m.yaml");
    std::fs::write(&p, "image: [unclosed\nresolution: 0.05\n").unwrap();
    let e = load_ros_map(&p, 25.0, 1 << 20).unwrap_err();
    assert!(matches!(e, GridError::Yaml { .. }), "{e}");
    let base = "image: m.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    for (text, field) in [
        (base.replace("resolution: 0.05\n", ""), "resolution"),
        (base.replace("0.05", "-1"), "resolution"),
        (base.replace("image: m.pgm\n", ""), "image"),
        (
            base.replace("[0.0, 0.0, 0.0]", "[0.0, 0.0, 1.0]"),
            "origin[2]",
        ),
        (base.replace("[0.0, 0.0, 0.0]", "oops"), "origin"),
        (base.replace("negate: 0", "negate: 7"), "negate"),
        (format!("{base}mode: scale\n"), "mode"),
        (
            base.replace("free_thresh: 0.196", "free_thresh: 0.9"),
            "free_thresh",
        ),
    ] {
        std::fs::write(&p, &text).unwrap();
        let e = load_ros_map(&p, 25.0, 1 << 20).unwrap_err();
        assert!(
            matches!(&e, GridError::InvalidField { field: f, .. } if f == field),
            "expected field {field}, got {e}"
        );
    }
}

#[test]
fn invalid_world_config_is_an_error_not_a_panic() {
    let g = OccupancyGrid::filled(
        GridSpec {
            width: 50,
            height: 40,
            resolution: 25.0,
            origin: [0.0, 0.0],
        },
        FREE,
    );
    for cfg in [
        WorldConfig {
            robot_radius: f64::NAN,
            ..WorldConfig::default()
        },
        WorldConfig {
            substeps: 0,
            ..WorldConfig::default()
        },
        WorldConfig {
            lidar_range: -1.0,
            ..WorldConfig::default()
        },
    ] {
        let e = World::new(g.clone(), cfg, [1.0, 0.8], None, 0).unwrap_err();
        assert!(matches!(e, GridError::InvalidConfig { .. }), "{e}");
    }
    // No free pose at all.
    let blocked = OccupancyGrid::filled(g.spec, 1.0);
    let e = World::new(blocked, WorldConfig::default(), [1.0, 0.8], None, 0).unwrap_err();
    assert!(matches!(e, GridError::NoFreeStart { .. }), "{e}");
}
