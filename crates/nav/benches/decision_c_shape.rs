//! `decision_c_shape`: one full decision (proposal + every evaluation + response) at the start of
//! the paper's C_shape scenario, single-threaded, with the paper's parameters. The first decision
//! runs Algorithm A1 (CA, SR, SRP, SRE); a second group measures a decision with two impasses
//! (A1 -> A2 -> A3: 9 mechanisms), as in Figure 7's upper bound. A third measures the first
//! decision with 200 SVI epochs (the beyond-the-paper budget). A fourth measures the first
//! decision with `configs/goal_seeking/fast.json`'s budget (70 epochs at initial_lr 0.15), a fifth
//! the second decision with warm-started inference (`svi.warm_start`: 200 epochs cold, then 40
//! from the previous decision's guides; measured, not used by any config). The `*_plain` and
//! `*_skip_free` cases build the perception model afresh in every iteration, as an episode does
//! each decision, with map samples stepping through every cell (`lidar.skip_free_space` false)
//! or jumping over known-free ones (true, the default; the same decision), at 30 and 200 epochs;
//! the two-impasse decision is timed both ways too. The `*_approx` cases add
//! `configs/goal_seeking/beyond-approx.json`'s approximations (`svi.guide.quadrature_nodes` 16,
//! `lidar.truncate_constraint_beams`) at 30 and 200 epochs, and the `*_approx_asym` cases
//! `configs/goal_seeking/beyond-approx-asym.json`'s third (`svi.guide.asymptotic_derivatives` from
//! `svi.guide.asymptotic_min_shape` 3 on); the `*_approx_asym_lazy` cases that config in full,
//! with its lazy evaluation (`controller.affective_responses.lazy_evaluation`: CA evaluated only
//! when the response reads it), and `*_approx_asym_lazy_certain` with the constraint's certain
//! readings left undrawn (`lidar.certain_constraint_readings`), also at 160 epochs
//! (`configs/exploration/beyond-approx-asym-160.json`'s inference), and
//! `*_approx_asym_lazy_certain_short_reach` with the constraint reach at 6 standard deviations
//! (`lidar.constraint_reach_sd`; `configs/exploration/beyond-approx-asym-short-reach.json`'s
//! inference) at 30 and 200 epochs. The two-impasse decision is timed lazily too.

use appraise_affect::{
    AffectiveController, Controller, DecisionInput, ResponseConfig, SviEvaluator,
};
use appraise_gridworld::{RasterOptions, World, load_floor_plan};
use appraise_idiom::{DecisionModel, IsoGaussian, PlanningModel};
use appraise_nav::{LidarPerception, NavSettings, lidar_perception, planning_model};
use appraise_svi::{GuideFamily, WarmStart};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector2;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/goal_seeking/maps/C_shape.json"
    );
    let grid = load_floor_plan(path)
        .unwrap()
        .rasterize(&RasterOptions::default())
        .unwrap();
    let settings = NavSettings::paper_goal_seeking();
    let (start, goal) = ([4.0, 12.0], [16.28, 7.04]);
    let world = World::new(grid.clone(), settings.world_config(), start, Some(goal), 1).unwrap();
    let model = planning_model(&settings, world.position());
    let perception = LidarPerception::new(
        world.belief(),
        settings.beams(),
        settings.range_likelihood(),
        settings.indicator(),
    );
    let decision = DecisionModel {
        planning: &model,
        perception: &perception,
        params: &settings.appraisal,
        past_states: &[],
    };
    let evaluator = SviEvaluator::new(&decision, settings.svi.clone()).unwrap();
    let input = DecisionInput {
        state: model.current_state(),
        goal: Some(IsoGaussian::new(
            Vector2::new(goal[0], goal[1]),
            settings.goal_radius / 3.0,
        )),
        seed: 0,
    };
    // The first decision with the paper's 30 epochs, and with the beyond-the-paper inference
    // budget (svi.epochs 200, configs/goal_seeking/beyond.json).
    let mut svi200 = settings.svi.clone();
    svi200.epochs = 200;
    let evaluator200 = SviEvaluator::new(&decision, svi200).unwrap();
    let mut seed = 0;
    for (name, evaluator) in [
        ("decision_c_shape/first_decision_A1", &evaluator),
        (
            "decision_c_shape/first_decision_A1_200_epochs",
            &evaluator200,
        ),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| {
                seed += 1;
                let mut controller =
                    AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
                let input = DecisionInput { seed, ..input };
                pool.install(|| black_box(controller.decide(&input, evaluator)))
            })
        });
    }

    // The perception built per decision as an episode builds it: plain traversal against
    // free-space skipping, and beyond-approx.json's approximations (the Beta guide's derivatives
    // over 16 quadrature nodes, constraint map samples stopped where the indicator is exactly 1),
    // alone and with the asymptotic Beta derivatives, at 30 and 200 epochs.
    // With the constraint's certain readings left undrawn too (`lidar.certain_constraint_readings`)
    // at 30 and 200 epochs, and at 160 (configs/exploration/beyond-approx-asym-160.json's
    // inference, here on the goal-seeking decision) in that case only; and with the constraint
    // reach at 6 standard deviations (beyond-approx-asym-short-reach.json's) at 30 and 200.
    for (epochs, label) in [(30, ""), (200, "_200_epochs"), (160, "_160_epochs")] {
        let mut plain = settings.clone();
        plain.svi.epochs = epochs;
        plain.lidar.skip_free_space = false;
        let mut skip_free = plain.clone();
        skip_free.lidar.skip_free_space = true;
        let mut approx = skip_free.clone();
        approx.svi.guide = GuideFamily::Beta {
            init_concentration: 500.0,
            quadrature_nodes: 16,
            asymptotic_derivatives: false,
            asymptotic_min_shape: appraise_svi::ASYMPTOTIC_MIN_SHAPE,
        };
        approx.lidar.truncate_constraint_beams = true;
        let mut approx_asym = approx.clone();
        approx_asym.svi.guide = GuideFamily::Beta {
            init_concentration: 500.0,
            quadrature_nodes: 16,
            asymptotic_derivatives: true,
            asymptotic_min_shape: 3.0,
        };
        let mut certain = approx_asym.clone();
        certain.lidar.certain_constraint_readings = true;
        let mut short_reach = certain.clone();
        short_reach.lidar.constraint_reach_sd = 6.0;
        for (case, s, lazy) in [
            ("plain", plain, false),
            ("skip_free", skip_free, false),
            ("approx", approx, false),
            ("approx_asym", approx_asym.clone(), false),
            ("approx_asym_lazy", approx_asym, true),
            ("approx_asym_lazy_certain", certain, true),
            ("approx_asym_lazy_certain_short_reach", short_reach, true),
        ] {
            if epochs == 160 && case != "approx_asym_lazy_certain" {
                continue;
            }
            let responses = ResponseConfig {
                lazy_evaluation: lazy,
                ..ResponseConfig::paper()
            };
            let name = format!("decision_c_shape/first_decision_A1{label}_{case}");
            c.bench_function(&name, |b| {
                b.iter(|| {
                    seed += 1;
                    let perception = lidar_perception(&world, &s);
                    let decision = DecisionModel {
                        planning: &model,
                        perception: &perception,
                        params: &s.appraisal,
                        past_states: &[],
                    };
                    let evaluator = SviEvaluator::new(&decision, s.svi.clone()).unwrap();
                    let mut controller = AffectiveController::<2>::new(responses.clone()).unwrap();
                    let input = DecisionInput { seed, ..input };
                    pool.install(|| black_box(controller.decide(&input, &evaluator).action))
                })
            });
        }
    }

    // fast.json's budget.
    let mut svi70 = settings.svi.clone();
    (svi70.epochs, svi70.initial_lr) = (70, 0.15);
    let evaluator70 = SviEvaluator::new(&decision, svi70).unwrap();
    c.bench_function("decision_c_shape/first_decision_A1_70_epochs_fast", |b| {
        b.iter(|| {
            seed += 1;
            let mut controller = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
            let input = DecisionInput { seed, ..input };
            pool.install(|| black_box(controller.decide(&input, &evaluator70)))
        })
    });

    // Warm-started inference: a cold first decision at 200 epochs, then the decision timed is a
    // warm start of 40 epochs from the guides of the first (same place, same mechanisms).
    let mut svi_fast = settings.svi.clone();
    svi_fast.epochs = 200;
    svi_fast.warm_start = Some(WarmStart {
        epochs: 40,
        reset_concentration: false,
    });
    let evaluator_fast = SviEvaluator::new(&decision, svi_fast).unwrap();
    let mut warmed = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
    pool.install(|| warmed.decide(&input, &evaluator_fast));
    c.bench_function(
        "decision_c_shape/second_decision_A1_warm_start_40_epochs",
        |b| {
            b.iter(|| {
                seed += 1;
                let mut controller = warmed.clone();
                let input = DecisionInput { seed, ..input };
                pool.install(|| black_box(controller.decide(&input, &evaluator_fast)))
            })
        },
    );

    // Drive a run into the C until a decision with two impasses (A1 -> A2 -> A3) comes up, then
    // time that decision again and again from a clone of the controller and world.
    let mut world = World::new(grid, settings.world_config(), start, Some(goal), 1).unwrap();
    let mut controller = AffectiveController::<2>::new(ResponseConfig::paper()).unwrap();
    // The same run with lazy evaluation, in step (the same decisions).
    let mut lazy_controller = AffectiveController::<2>::new(ResponseConfig {
        lazy_evaluation: true,
        ..ResponseConfig::paper()
    })
    .unwrap();
    let mut snapshot = None;
    let mut history: Vec<[f64; 2]> = Vec::new();
    for step in 0..60u64 {
        let before = (controller.clone(), world.clone(), history.clone());
        let lazy_before = lazy_controller.clone();
        let d = pool
            .install(|| appraise_nav::decide(&world, &settings, &mut controller, &history, step));
        let lazy_d = pool.install(|| {
            appraise_nav::decide(&world, &settings, &mut lazy_controller, &history, step)
        });
        assert_eq!(d.action, lazy_d.action, "lazy evaluation decides the same");
        if d.record.algorithms.len() == 3 {
            snapshot = Some((before, lazy_before, step));
            break;
        }
        history.push(world.position());
        world.step([d.action.x, d.action.y]);
    }
    if let Some(((eager, w, hist), lazy, step)) = snapshot {
        let mut plain = settings.clone();
        plain.lidar.skip_free_space = false;
        for (name, settings, ctrl) in [
            ("decision_c_shape/two_impasses_A1_A2_A3", &settings, &eager),
            (
                "decision_c_shape/two_impasses_A1_A2_A3_plain",
                &plain,
                &eager,
            ),
            (
                "decision_c_shape/two_impasses_A1_A2_A3_lazy",
                &settings,
                &lazy,
            ),
        ] {
            c.bench_function(name, |b| {
                b.iter(|| {
                    let mut ctrl = ctrl.clone();
                    pool.install(|| {
                        black_box(appraise_nav::decide(&w, settings, &mut ctrl, &hist, step))
                    })
                })
            });
        }
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
