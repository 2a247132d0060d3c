//! `sim_step`: one 1 m step (50 sub-steps, a 360-beam 4 m lidar scan after each) on the C_shape
//! goal-seeking map, from a freshly reset world; and `free_distance_7m`: the free space
//! ([`FreeDistance::of`]) a decision's map samples use, within 7 m of the robot (the paper's
//! settings' reach) after ten such steps.

use std::path::PathBuf;

use appraise_gridworld::{FreeDistance, RasterOptions, World, WorldConfig, load_floor_plan};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs/goal_seeking/maps/C_shape.json");
    let plan = load_floor_plan(&path).unwrap_or_else(|e| panic!("{e}"));
    let truth = plan.rasterize(&RasterOptions::default()).unwrap();
    let world = World::new(
        truth,
        WorldConfig::goal_seeking(),
        [4.0, 12.0],
        Some([16.28, 7.04]),
        0,
    )
    .unwrap();
    {
        let mut w = world.clone();
        assert!(!w.step([1.0, 0.0]).collided);
    }
    c.bench_function("sim_step", |b| {
        b.iter_batched(
            || world.clone(),
            |mut w| {
                let out = w.step([1.0, 0.0]);
                std::hint::black_box(out.explored_fraction);
                w
            },
            BatchSize::LargeInput,
        )
    });
    let mut walked = world.clone();
    for _ in 0..10 {
        walked.step([1.0, 0.0]);
    }
    let focus = Some((walked.position(), 7.0));
    c.bench_function("free_distance_7m", |b| {
        b.iter(|| std::hint::black_box(FreeDistance::of(walked.belief(), focus)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
