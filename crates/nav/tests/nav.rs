//! Integration tests of the navigation application.

use appraise_affect::Algorithm;
use appraise_gridworld::{
    FREE, GridSpec, OCCUPIED, OccupancyGrid, RasterOptions, UNKNOWN, World, load_floor_plan,
};
use appraise_idiom::{PerceptionModel, stream_rng};
use appraise_nav::{
    EpisodeOutcome, FrontierSettings, LidarPerception, NavSettings, StepReport, run_episode,
};
use nalgebra::Vector2;

/// A walled room `w` x `h` metres at 25 cells per metre.
fn room(w: usize, h: usize) -> OccupancyGrid {
    let spec = GridSpec {
        width: w * 25,
        height: h * 25,
        resolution: 25.0,
        origin: [0.0, 0.0],
    };
    let mut g = OccupancyGrid::filled(spec, FREE);
    for ix in 0..spec.width {
        g.set(ix, 0, OCCUPIED);
        g.set(ix, spec.height - 1, OCCUPIED);
    }
    for iy in 0..spec.height {
        g.set(0, iy, OCCUPIED);
        g.set(spec.width - 1, iy, OCCUPIED);
    }
    g
}

/// One episode of `settings` in a walled `w` x `h` m room from (1, 1) m to `goal` (the world
/// built with `world_seed`, the episode run with `seed`): the world's trajectory and the outcome.
fn room_episode(
    settings: &NavSettings,
    (w, h): (usize, usize),
    goal: [f64; 2],
    world_seed: u64,
    seed: u64,
    observe: impl FnMut(&StepReport<'_>),
) -> (Vec<[f64; 2]>, EpisodeOutcome) {
    let mut world = World::new(
        room(w, h),
        settings.world_config(),
        [1.0, 1.0],
        Some(goal),
        world_seed,
    )
    .unwrap();
    let mut controller = settings.controller.build::<2, 2>().unwrap();
    let out = run_episode(&mut world, settings, controller.as_mut(), seed, observe);
    (world.trajectory().to_vec(), out)
}

#[test]
fn lidar_map_samples_hit_known_walls_and_sample_unknown_cells() {
    let mut g = room(6, 4);
    let settings = NavSettings::paper_goal_seeking();
    let p = LidarPerception::new(&g, 360, settings.range_likelihood(), settings.indicator());
    let mut rng = stream_rng(1, 1);
    // Beam 0 points along +x: from x = 3 the wall cell at x ~ 5.98 is hit.
    let hit = p
        .sample_memory(&0, &Vector2::new(3.0, 2.0), &mut rng)
        .expect("hit");
    assert!(
        (hit[0] - (5.0 + 24.5 / 25.0)).abs() < 1e-9 && (hit[1] - 2.02).abs() < 0.03,
        "{hit:?}"
    );
    // A reading from 0.2 m of a wall is a constraint violation, from 2 m it is not.
    let near = p.sample_reading(&0, &Some([3.2, 2.0]), &Vector2::new(3.0, 2.0), &mut rng);
    let far = p.sample_reading(&0, &Some([5.0, 2.0]), &Vector2::new(3.0, 2.0), &mut rng);
    assert!(p.constraint_indicator(near) < 0.01 && p.constraint_indicator(far) > 0.99);
    // Nothing within range: no hit.
    assert!(
        p.sample_memory(&90, &Vector2::new(3.0, 0.5), &mut stream_rng(2, 2))
            .is_some()
    );
    // An unknown band at x in [4, 4.4): a hit inside it in about half of the samples at its
    // first cell, never beyond the known wall.
    for iy in 0..g.spec.height {
        for ix in 100..110 {
            g.set(ix, iy, UNKNOWN);
        }
    }
    let p = LidarPerception::new(&g, 360, settings.range_likelihood(), settings.indicator());
    let mut first = 0;
    let n = 2000;
    for k in 0..n {
        let h = p
            .sample_memory(&0, &Vector2::new(3.0, 2.0), &mut stream_rng(k, 3))
            .expect("hit");
        assert!(h[0] >= 4.0 && h[0] < 6.0);
        if h[0] < 4.04 {
            first += 1;
        }
    }
    let share = first as f64 / n as f64;
    assert!(
        (share - 0.5).abs() < 0.05,
        "first unknown cell hit in {share} of samples"
    );
}

#[test]
fn goal_seeking_reaches_the_goal_in_an_open_room_without_collisions() {
    let mut settings = NavSettings::paper_goal_seeking();
    settings.t_max = 60;
    let (_, out) = room_episode(&settings, (8, 5), [7.0, 4.0], 3, 11, |_| {});
    assert!(
        out.reached_goal,
        "{} steps, {:.2} m",
        out.steps, out.travelled
    );
    assert_eq!(out.collisions, 0);
    // The straight line is 6.7 m; allow a detour but not wandering.
    assert!(out.travelled < 12.0, "{:.2} m", out.travelled);
}

#[test]
fn same_seed_same_episode_on_one_and_two_threads() {
    let mut settings = NavSettings::paper_goal_seeking();
    settings.t_max = 8;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (path, out) = room_episode(&settings, (6, 4), [5.0, 3.0], 1, 5, |_| {});
            (
                path,
                out.trajectory
                    .iter()
                    .map(|s| s.mechanism.clone())
                    .collect::<Vec<_>>(),
            )
        })
    };
    assert_eq!(run(1), run(2));
}

/// One run of the paper's C_shape scenario to the goal (slow; `cargo test -p appraise-nav --
/// --ignored`).
#[test]
#[ignore]
fn c_shape_run_reaches_the_goal() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/goal_seeking/maps/C_shape.json"
    );
    let grid = load_floor_plan(path)
        .unwrap()
        .rasterize(&RasterOptions::default())
        .unwrap();
    let settings = NavSettings::paper_goal_seeking();
    let mut world = World::new(
        grid,
        settings.world_config(),
        [4.0, 12.0],
        Some([16.28, 7.04]),
        1,
    )
    .unwrap();
    let mut controller = settings.controller.build::<2, 2>().unwrap();
    let out = run_episode(&mut world, &settings, controller.as_mut(), 1, |_| {});
    assert!(
        out.reached_goal,
        "not reached after {} steps ({:.1} m)",
        out.steps, out.travelled
    );
}

/// Sighted backtracking's test of a straight way: known free all along with the robot's
/// clearance `d_min`, not through or too near a wall, not through unknown cells.
#[test]
fn a_way_is_clear_only_through_known_free_cells_with_clearance() {
    let mut g = room(6, 4);
    let settings = NavSettings::paper_goal_seeking();
    let p = LidarPerception::new(&g, 360, settings.range_likelihood(), settings.indicator());
    let (a, b) = (Vector2::new(1.0, 2.0), Vector2::new(5.0, 2.5));
    assert!(p.way_is_clear(&a, &b) && p.way_is_clear(&b, &a));
    assert!(p.way_is_clear(&a, &a));
    // Ending 0.2 m from the wall at x = 6: closer than d_min.
    assert!(!p.way_is_clear(&a, &Vector2::new(5.8, 2.0)));
    // A one-cell wall at x = 3 from y = 1.5 to 3: the way at y = 2 crosses it, the way at
    // y = 0.8 passes 0.66 m below its end.
    for iy in 37..75 {
        g.set(75, iy, OCCUPIED);
    }
    let p = LidarPerception::new(&g, 360, settings.range_likelihood(), settings.indicator());
    assert!(!p.way_is_clear(&a, &b));
    assert!(p.way_is_clear(&Vector2::new(1.0, 0.8), &Vector2::new(5.0, 0.8)));
    // One unknown cell on the way is enough to refuse it.
    let mut g = room(6, 4);
    g.set(50, 50, UNKNOWN);
    let p = LidarPerception::new(&g, 360, settings.range_likelihood(), settings.indicator());
    assert!(!p.way_is_clear(&a, &Vector2::new(5.0, 2.0)));
}

/// Warm-started inference (`svi.warm_start`): from the second decision on, the mechanisms the
/// previous decision evaluated with the same target start from their fitted guides and run the
/// warm epochs; the episode is the same on one and two threads; and without the option nothing
/// is warm-started.
#[test]
fn warm_started_episode_is_warm_and_the_same_on_one_and_two_threads() {
    use appraise_svi::WarmStart;
    let mut settings = NavSettings::paper_goal_seeking();
    settings.t_max = 6;
    let run = |settings: &NavSettings, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut warm: Vec<Vec<(String, bool)>> = Vec::new();
            let (path, _) = room_episode(settings, (6, 4), [5.0, 3.0], 1, 5, |r| {
                warm.push(
                    r.decision
                        .evaluations
                        .iter()
                        .map(|e| (e.mechanism.clone(), e.warm_started))
                        .collect(),
                );
            });
            (path, warm)
        })
    };
    let (cold_path, cold) = run(&settings, 1);
    assert!(
        cold.iter().flatten().all(|(_, w)| !w),
        "warm without the option"
    );
    settings.svi.warm_start = Some(WarmStart {
        epochs: 10,
        reset_concentration: false,
    });
    let (path, warm) = run(&settings, 1);
    assert!(
        warm[0].iter().all(|(_, w)| !w),
        "the first decision starts cold"
    );
    for (step, evals) in warm.iter().enumerate().skip(1) {
        for (name, w) in evals {
            let before = warm[step - 1].iter().any(|(n, _)| n == name);
            assert_eq!(*w, before, "step {step}: {name}");
        }
    }
    assert!(warm.iter().flatten().filter(|(_, w)| *w).count() >= 4);
    assert_ne!(path, cold_path, "warm start changed nothing");
    assert_eq!(run(&settings, 2), (path, warm));
}

/// `safe_steps`: a motion cut by `safe_prefix` never collides, however it was planned, while the
/// same motions uncut do; a motion through known free space is not cut.
#[test]
fn safe_prefixes_never_collide_and_leave_clear_motions_alone() {
    use appraise_nav::safe_prefix;
    use rand::RngExt;
    // A 6 m x 4 m room with a wall across half of it at x = 3 m.
    let mut g = room(6, 4);
    for iy in 0..60 {
        g.set(75, iy, OCCUPIED);
    }
    let settings = NavSettings::paper_goal_seeking();
    let mut wc = settings.world_config();
    wc.robot_radius = 0.2;
    wc.lidar_range = 2.0;
    let mut rng = stream_rng(5, 0);
    let (mut plain_collisions, mut cut) = (0, 0);
    for i in 0..150 {
        let start = [rng.random_range(0.3..5.7), rng.random_range(0.3..3.7)];
        let Ok(world) = World::new(g.clone(), wc, start, None, i) else {
            continue;
        };
        if world.start() != start {
            continue; // the start collided and was redrawn
        }
        let action = [rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)];
        let safe = safe_prefix(world.belief(), start, action, wc.robot_radius, wc.substeps);
        let mut w = world.clone();
        assert!(
            !w.step(safe).collided,
            "{start:?} + {safe:?} (cut from {action:?}) collided"
        );
        let mut w = world.clone();
        plain_collisions += usize::from(w.step(action).collided);
        cut += usize::from(safe != action);
    }
    assert!(
        plain_collisions >= 10,
        "only {plain_collisions} uncut motions collided"
    );
    assert!(cut >= plain_collisions);
    // In the open, known part of the room a short motion is left as planned.
    let world = World::new(g.clone(), wc, [1.5, 2.0], None, 1).unwrap();
    assert_eq!(
        safe_prefix(world.belief(), [1.5, 2.0], [0.4, -0.3], 0.2, 50),
        [0.4, -0.3]
    );
    // Straight into the wall: cut, and the cut motion stops short of it.
    let cut = safe_prefix(world.belief(), [1.5, 2.0], [2.0, -1.5], 0.2, 50);
    assert!(cut[0] > 0.0 && cut[0] < 2.0 && cut[1] < 0.0, "{cut:?}");
}

/// `lidar.skip_free_space`: map samples that jump over known-free cells give the same samples
/// and leave the random stream where the plain traversal leaves it, for states inside and outside
/// the focus window, with walls, unknown cells and uncertain walls (`wall_belief` < 1).
#[test]
fn map_samples_skipping_free_space_are_the_plain_samples() {
    use rand::RngExt;
    let mut g = room(8, 6);
    for iy in 40..90 {
        for ix in 60..75 {
            g.set(ix, iy, UNKNOWN);
        }
        g.set(120, iy, OCCUPIED);
        g.set(121, iy, 0.3);
    }
    let settings = NavSettings::paper_goal_seeking();
    let mut reading = settings.beam_reading();
    for (wall_belief, entry) in [(1.0, false), (0.99, true)] {
        reading.wall_belief = wall_belief;
        reading.distance_to_cell_entry = entry;
        let plain =
            LidarPerception::new(&g, 360, settings.range_likelihood(), settings.indicator())
                .with_reading(reading);
        let skip = plain.clone().with_focus(Some(([4.0, 3.0], 2.5)));
        let mut pick = stream_rng(7, 7);
        let mut hits = 0;
        for k in 0..3000u64 {
            let state = Vector2::new(pick.random::<f64>() * 8.0, pick.random::<f64>() * 6.0);
            let ctx = pick.random_range(0..360u16);
            let (mut r1, mut r2) = (stream_rng(k, 1), stream_rng(k, 1));
            let a = plain.sample_memory(&ctx, &state, &mut r1);
            let b = skip.sample_memory(&ctx, &state, &mut r2);
            match (a, b) {
                (Some(a), Some(b)) => {
                    assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
                    hits += 1;
                }
                (None, None) => {}
                other => panic!("state {state:?} beam {ctx}: {other:?}"),
            }
            assert_eq!(r1.random::<u64>(), r2.random::<u64>(), "random stream");
        }
        assert!(hits > 500, "{hits}");
    }
}

/// The option changes nothing but speed: the same episode both ways.
#[test]
fn an_episode_is_the_same_with_and_without_free_space_skipping() {
    let mut settings = NavSettings::paper_goal_seeking();
    settings.t_max = 8;
    let run = |skip: bool| {
        let mut settings = settings.clone();
        settings.lidar.skip_free_space = skip;
        let mut appraised = Vec::new();
        let (path, _) = room_episode(&settings, (6, 4), [5.0, 3.0], 1, 5, |r| {
            for e in &r.decision.evaluations {
                appraised.push((
                    e.mechanism.clone(),
                    e.expected,
                    e.final_loss,
                    e.guide.clone(),
                ));
            }
        });
        (path, appraised)
    };
    let (with, without) = (run(true), run(false));
    assert_eq!(with.0.len(), 9);
    assert_eq!(with, without);
}

/// `frontier.unobservable_within` is read from JSON (absent: 0, off), and a negative or
/// non-finite distance is refused with the field's name.
#[test]
fn unobservable_within_is_read_and_checked() {
    let mut s = NavSettings::paper_goal_seeking();
    s.frontier = Some(FrontierSettings {
        clearance_margin: 0.05,
        prefer: 0.6,
        centring: 4.0,
        min_cluster_cells: 5,
        spacing: 0.5,
        unobservable_within: 0.0,
    });
    let mut v = serde_json::to_value(&s).unwrap();
    // Serialised (so `--set` reaches it), and read as 0 when absent.
    assert_eq!(v["frontier"]["unobservable_within"], 0.0);
    v["frontier"]
        .as_object_mut()
        .unwrap()
        .remove("unobservable_within");
    let back: NavSettings = serde_json::from_value(v.clone()).unwrap();
    assert_eq!(back, s);
    v["frontier"]["unobservable_within"] = 1.0.into();
    let on: NavSettings = serde_json::from_value(v).unwrap();
    assert_eq!(on.frontier_search().unwrap().unobservable_within, 1.0);
    assert!(on.validate().is_ok());
    for bad in [-0.5, f64::INFINITY] {
        let mut b = on.clone();
        b.frontier.as_mut().unwrap().unobservable_within = bad;
        let e = b.validate().unwrap_err().to_string();
        assert!(e.contains("frontier.unobservable_within"), "{e}");
    }
}

/// `controller.affective_responses.lazy_evaluation` changes what is evaluated, not what is
/// done: the same episode, exploring (informative backtracking, in a room small enough to run
/// out of information) and goal seeking (the paper's random-leaf backtracking), eager on one
/// thread and lazy on two; every lazy evaluation is the eager one of that name; and fewer are
/// made.
#[test]
fn an_episode_is_the_same_with_and_without_lazy_evaluation() {
    use appraise_affect::{BacktrackingTarget, ControllerSpec};
    let mut reflected_to_a3 = false;
    let targets = [
        (None, (4, 3), BacktrackingTarget::Informative),
        (Some([5.0, 3.0]), (6, 4), BacktrackingTarget::RandomLeaf),
    ];
    for (goal, size, target) in targets {
        let run = |lazy: bool| {
            let mut settings = NavSettings::paper_goal_seeking();
            settings.t_max = 14;
            // Explore on after the room is seen, into A2's no-information impasse.
            settings.explore_done_fraction = 1.0;
            if let ControllerSpec::AffectiveResponses(c) = &mut settings.controller {
                c.backtracking_target = target;
                c.lazy_evaluation = lazy;
            }
            let mut world = World::new(
                room(size.0, size.1),
                settings.world_config(),
                [1.0, 1.0],
                goal,
                1,
            )
            .unwrap();
            let mut controller = settings.controller.build::<2, 2>().unwrap();
            let mut decisions = Vec::new();
            let mut evaluations = Vec::new();
            run_episode(&mut world, &settings, controller.as_mut(), 5, |r| {
                let d = &r.decision.record;
                decisions.push((d.chosen.clone(), d.algorithms.clone(), r.decision.action));
                for e in &r.decision.evaluations {
                    evaluations.push((e.mechanism.clone(), e.expected, e.guide.clone()));
                }
            });
            (world.trajectory().to_vec(), decisions, evaluations)
        };
        // Eager on one thread, lazy on two: the thread count changes nothing either.
        let on = |threads: usize, lazy: bool| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| run(lazy))
        };
        let (eager, lazy) = (on(1, false), on(2, true));
        assert_eq!(eager.0, lazy.0, "goal {goal:?}: the same path");
        assert_eq!(eager.1, lazy.1, "goal {goal:?}: the same decisions");
        for e in &lazy.2 {
            assert!(eager.2.contains(e), "goal {goal:?}: {} as eagerly", e.0);
        }
        assert!(
            lazy.2.len() < eager.2.len(),
            "goal {goal:?}: {} lazy evaluations, {} eager",
            lazy.2.len(),
            eager.2.len()
        );
        reflected_to_a3 |= eager.1.iter().any(|(_, a, _)| a.contains(&Algorithm::A3));
    }
    assert!(reflected_to_a3, "the episodes reach A3");
}

/// `stretch_steps`: an action keeps its direction and grows to the edge of the action support
/// (never shrinks, never leaves it); a near-zero action stays as it is; the option needs
/// `safe_steps` and is checked by name.
#[test]
fn stretched_actions_keep_their_direction_up_to_the_support_edge() {
    use appraise_nav::stretched;
    let half = [1.0, 1.0];
    for a in [
        [0.3, 0.1],
        [-0.2, 0.4],
        [0.0, -0.5],
        [0.7, -0.7],
        [1.0, 0.2],
    ] {
        let s = stretched(a, half);
        let (la, ls) = (a[0].hypot(a[1]), s[0].hypot(s[1]));
        assert!(ls >= la - 1e-12, "{a:?} -> {s:?}");
        // Same direction.
        assert!((a[0] * s[1] - a[1] * s[0]).abs() < 1e-9 && a[0] * s[0] + a[1] * s[1] > 0.0);
        // On the edge of the support box.
        let edge = s[0].abs().max(s[1].abs());
        assert!((edge - 1.0).abs() < 1e-9, "{a:?} -> {s:?}");
    }
    assert_eq!(stretched([0.0004, 0.0], half), [0.0004, 0.0]);
    assert_eq!(stretched([1.5, 0.0], half), [1.5, 0.0]);
    let mut settings = NavSettings::paper_goal_seeking();
    settings.stretch_steps = true;
    let e = settings.validate().unwrap_err();
    assert_eq!(e.field, "stretch_steps", "{}", e.reason);
    settings.safe_steps = true;
    settings.validate().unwrap();
}
