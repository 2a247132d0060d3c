//! `svi_step`: one SVI decision of one mechanism on the 2-D point model (30 epochs, 20 posterior
//! samples, horizon 2) with a synthetic perception model of 8 constraint beams and 6 information
//! beams (the paper's subsampling), near a known and an unknown wall.

use appraise_idiom::toy::{Segment, SegmentWorld};
use appraise_idiom::{
    AppraisalParams, DecisionModel, GaussianPointModel, IsoGaussian, StandardMechanism, Target,
    stream_rng,
};
use appraise_svi::{Svi, SviConfig};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = GaussianPointModel::from_three_sigma(
        Vector2::new(0.0, 0.0),
        0.2,
        0.2,
        Vector2::new(2.0, 2.0),
    );
    let world = SegmentWorld::paper_like(vec![
        Segment {
            a: [1.5, -4.0],
            b: [1.5, 4.0],
            p: 1.0,
        },
        Segment {
            a: [-4.0, 2.0],
            b: [4.0, 2.0],
            p: 0.5,
        },
        Segment {
            a: [-1.5, -4.0],
            b: [-1.5, 4.0],
            p: 0.5,
        },
    ]);
    let params = AppraisalParams::paper_goal_seeking();
    assert_eq!(
        (
            params.constraint_subsampling,
            params.information_gain_subsampling
        ),
        (8, 6)
    );
    let past = [IsoGaussian::new(Vector2::new(-0.4, 0.0), 0.2 / 3.0)];
    let decision = DecisionModel {
        planning: &robot,
        perception: &world,
        params: &params,
        past_states: &past,
    };
    let cfg = SviConfig::paper();
    assert_eq!(
        (cfg.epochs, cfg.posterior_samples, cfg.horizon),
        (30, 20, 2)
    );
    let target = Target::with_baseline(IsoGaussian::new(Vector2::new(1.0, 3.0), 0.5 / 3.0), 300.0);
    let mechanisms = [
        ("SRE", StandardMechanism::state_reach_with_explore(target)),
        ("E", StandardMechanism::explore()),
        ("CA", StandardMechanism::constraint_avoidance()),
    ];
    let mut group = c.benchmark_group("svi_step");
    for (name, mech) in &mechanisms {
        let mut seed = 0u64;
        group.bench_function(*name, |b| {
            b.iter(|| {
                seed += 1;
                let mut rng = stream_rng(seed, 0);
                black_box(
                    Svi::new(&decision, mech)
                        .config(cfg.clone())
                        .run(&mut rng)
                        .unwrap(),
                )
            })
        });
    }
    // The closed-form alternative guide on the same problem.
    let ln_cfg = SviConfig {
        guide: appraise_svi::GuideFamily::LogitNormal {
            init_concentration: 500.0,
        },
        ..cfg.clone()
    };
    let sre = &mechanisms[0].1;
    let mut seed = 0u64;
    group.bench_function("SRE_logit_normal", |b| {
        b.iter(|| {
            seed += 1;
            let mut rng = stream_rng(seed, 0);
            black_box(
                Svi::new(&decision, sre)
                    .config(ln_cfg.clone())
                    .run(&mut rng)
                    .unwrap(),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
