//! Every configuration shipped in `configs/` loads, validates, builds its controllers and finds
//! its maps, so that no documented command fails on a stale config.
use appraise_affect::{BacktrackingTarget, ControllerSpec, SightedBacktracking};
use appraise_experiments::config::load_goal_search;
use appraise_experiments::explore::{load_explore, plan_list};
use appraise_nav::NavSettings;
use std::path::PathBuf;

mod common;
use common::{json_files, repo};

#[test]
fn every_goal_seeking_config_loads_with_its_maps() {
    let dir = repo().join("configs/goal_seeking");
    let files: Vec<PathBuf> = json_files(&dir)
        .into_iter()
        .chain(json_files(&dir.join("variants")))
        .collect();
    assert!(files.len() >= 10, "found only {files:?}");
    for f in &files {
        let (cfg, origin) =
            load_goal_search(Some(f)).unwrap_or_else(|e| panic!("{}: {e:#}", f.display()));
        for s in &cfg.scenarios {
            origin
                .load_map(&s.map, cfg.meter2pixel)
                .unwrap_or_else(|e| panic!("{}: {e:#}", f.display()));
            cfg.scenario_settings(s)
                .controller
                .build::<2, 2>()
                .unwrap_or_else(|e| panic!("{}: {}: {e}", f.display(), s.name));
        }
    }
    // The beyond-the-paper configs differ from the paper's in what they say they change.
    let (paper, _) = load_goal_search(Some(&dir.join("paper.json"))).unwrap();
    let (beyond, _) = load_goal_search(Some(&dir.join("beyond.json"))).unwrap();
    assert_eq!(paper.settings.svi.epochs, 30);
    assert_eq!(beyond.settings.svi.epochs, 200);
    assert_eq!(paper.settings.appraisal, beyond.settings.appraisal);
    assert_eq!(paper.scenarios, beyond.scenarios);
    // ... and the README's description of the beyond config: reappraised, sighted backtracking.
    let ControllerSpec::AffectiveResponses(r) = &beyond.settings.controller else {
        panic!("beyond.json: not the affective-response controller");
    };
    assert_eq!(r.backtracking_target, BacktrackingTarget::Reappraised);
    assert_eq!(
        r.sighted_backtracking,
        Some(SightedBacktracking {
            range: 8.0,
            step: 1.0
        })
    );
    let ControllerSpec::AffectiveResponses(p) = &paper.settings.controller else {
        panic!("paper.json: not the affective-response controller");
    };
    assert_eq!(p.backtracking_target, BacktrackingTarget::RandomLeaf);
    assert_eq!(p.sighted_backtracking, None);
}

#[test]
fn every_exploration_config_loads_and_lists_its_plans() {
    let dir = repo().join("configs/exploration");
    let files = json_files(&dir);
    assert!(files.len() >= 4, "found only {files:?}");
    for f in &files {
        let (cfg, base, _) =
            load_explore(Some(f)).unwrap_or_else(|e| panic!("{}: {e:#}", f.display()));
        let plans = plan_list(&cfg, &base).unwrap_or_else(|e| panic!("{}: {e:#}", f.display()));
        assert!(!plans.is_empty(), "{}", f.display());
        for m in &cfg.methods {
            m.settings
                .controller
                .build::<2, 2>()
                .unwrap_or_else(|e| panic!("{}: {}: {e}", f.display(), m.name));
        }
    }
}

/// Whether `settings` evaluate lazily (`lazy_evaluation`); the flag is cleared, so that what
/// remains can be compared with a config without it.
fn take_lazy_evaluation(settings: &mut NavSettings, name: &str) -> bool {
    match &mut settings.controller {
        ControllerSpec::AffectiveResponses(c) => std::mem::take(&mut c.lazy_evaluation),
        other => panic!("{name}: {other:?}"),
    }
}

/// `approx` is `base` with the approximations of the inference: the Beta guide's derivatives
/// over 16 quadrature nodes (and from the asymptotic expansion from shape 3 on when
/// `asymptotic`), constraint beams stopped at the constraint reach, and nothing else, except
/// that the `asymptotic` ones also evaluate lazily (`lazy_evaluation`, exact: the same runs).
fn assert_base_with_approximations(
    approx: &NavSettings,
    base: &NavSettings,
    asymptotic: bool,
    name: &str,
) {
    let mut a = approx.clone();
    assert_eq!(
        take_lazy_evaluation(&mut a, name),
        asymptotic,
        "{name}: lazy_evaluation"
    );
    assert_eq!(
        a.svi.guide,
        appraise_svi::GuideFamily::Beta {
            init_concentration: 500.0,
            quadrature_nodes: 16,
            asymptotic_derivatives: asymptotic,
            asymptotic_min_shape: if asymptotic {
                3.0
            } else {
                appraise_svi::ASYMPTOTIC_MIN_SHAPE
            },
        },
        "{name}"
    );
    assert!(a.lidar.truncate_constraint_beams, "{name}");
    a.svi.guide = base.svi.guide;
    a.lidar.truncate_constraint_beams = false;
    assert_eq!(&a, base, "{name}");
}

/// beyond-approx.json and paper-approx.json are beyond.json and paper.json with the two
/// approximations of the inference (16 quadrature nodes, constraint beams stopped at the
/// constraint reach) and nothing else; the `-asym` configs add the third, the asymptotic Beta
/// derivatives.
#[test]
fn the_approx_configs_are_their_bases_with_the_two_approximations() {
    let dir = repo().join("configs/goal_seeking");
    for (base, approx, asymptotic) in [
        ("beyond.json", "beyond-approx.json", false),
        ("paper.json", "paper-approx.json", false),
        ("beyond.json", "beyond-approx-asym.json", true),
        ("paper.json", "paper-approx-asym.json", true),
    ] {
        let (base, _) = load_goal_search(Some(&dir.join(base))).unwrap();
        let (approx, _) = load_goal_search(Some(&dir.join(approx))).unwrap();
        assert_base_with_approximations(&approx.settings, &base.settings, asymptotic, &approx.name);
        assert_eq!(approx.scenarios, base.scenarios, "{}", approx.name);
        assert_eq!((approx.runs, approx.seed), (base.runs, base.seed));
    }
}

/// paper-lazy.json is paper.json with lazy evaluation and nothing else (the same runs:
/// `lazy_evaluation_gives_the_same_runs` in goal_search.rs).
#[test]
fn the_lazy_paper_config_is_the_paper_config_evaluating_lazily() {
    let dir = repo().join("configs/goal_seeking");
    let (paper, _) = load_goal_search(Some(&dir.join("paper.json"))).unwrap();
    let (mut lazy, _) = load_goal_search(Some(&dir.join("paper-lazy.json"))).unwrap();
    assert!(take_lazy_evaluation(&mut lazy.settings, "paper-lazy.json"));
    assert_eq!(lazy.settings, paper.settings);
    assert_eq!(lazy.scenarios, paper.scenarios);
    assert_eq!((lazy.runs, lazy.seed), (paper.runs, paper.seed));
}

/// The fast configs are the beyond configs with a third of the epochs at three times the
/// learning rate and nothing else; no shipped config uses warm start (measured, not kept).
#[test]
fn fast_configs_are_the_beyond_configs_with_fewer_larger_steps() {
    let dir = repo().join("configs/goal_seeking");
    let (paper, _) = load_goal_search(Some(&dir.join("paper.json"))).unwrap();
    let (beyond, _) = load_goal_search(Some(&dir.join("beyond.json"))).unwrap();
    let (fast, _) = load_goal_search(Some(&dir.join("fast.json"))).unwrap();
    for c in [&paper, &beyond, &fast] {
        assert_eq!(c.settings.svi.warm_start, None, "{}", c.name);
    }
    let mut f = fast.settings.clone();
    assert_eq!((f.svi.epochs, f.svi.initial_lr), (70, 0.15));
    (f.svi.epochs, f.svi.initial_lr) = (200, 0.05);
    assert_eq!(f, beyond.settings);
    assert_eq!(fast.scenarios, beyond.scenarios);
    assert_eq!((fast.runs, fast.seed), (beyond.runs, beyond.seed));

    let dir = repo().join("configs/exploration");
    let (beyond, _, _) = load_explore(Some(&dir.join("beyond.json"))).unwrap();
    let (fast, _, _) = load_explore(Some(&dir.join("fast.json"))).unwrap();
    assert_eq!(fast.methods.len(), 3);
    for (fast_name, beyond_name) in [
        ("AR fast", "AR 200 epochs"),
        ("AR informative fast", "AR informative 200 epochs"),
        (
            "AR small informative fast",
            "AR small informative 200 epochs",
        ),
    ] {
        let m = fast.methods.iter().find(|m| m.name == fast_name).unwrap();
        let b = beyond
            .methods
            .iter()
            .find(|m| m.name == beyond_name)
            .unwrap();
        let mut s = m.settings.clone();
        assert_eq!((s.svi.epochs, s.svi.initial_lr), (70, 0.15), "{fast_name}");
        (s.svi.epochs, s.svi.initial_lr) = (200, 0.05);
        assert_eq!(s, b.settings, "{fast_name}");
        assert_eq!(s.svi.warm_start, None);
    }
    assert_eq!(fast.seed, beyond.seed);
    assert_eq!(
        serde_json::to_value(&fast.plans).unwrap(),
        serde_json::to_value(&beyond.plans).unwrap()
    );
}

/// best-approx-asym.json's methods are best.json's two AR methods, and beyond-approx-asym.json's
/// beyond.json's three 200-epoch methods, with the three approximations of the inference
/// (asymptotic Beta derivatives, 16 quadrature nodes, constraint beams stopped at the constraint
/// reach) and nothing else, on the same plans.
#[test]
fn approx_asym_exploration_configs_are_their_base_with_the_three_approximations() {
    let dir = repo().join("configs/exploration");
    for (base_file, approx_file, methods) in [
        ("best.json", "best-approx-asym.json", 2),
        ("beyond.json", "beyond-approx-asym.json", 3),
    ] {
        let (base, _, _) = load_explore(Some(&dir.join(base_file))).unwrap();
        let (approx, _, _) = load_explore(Some(&dir.join(approx_file))).unwrap();
        assert_eq!(approx.methods.len(), methods, "{approx_file}");
        for m in &approx.methods {
            let base_name = m.name.strip_suffix(" approx asym").unwrap();
            let b = base.methods.iter().find(|b| b.name == base_name).unwrap();
            assert_base_with_approximations(&m.settings, &b.settings, true, &m.name);
        }
        assert_eq!(approx.seed, base.seed, "{approx_file}");
        assert_eq!(
            serde_json::to_value(&approx.plans).unwrap(),
            serde_json::to_value(&base.plans).unwrap(),
            "{approx_file}"
        );
    }
}

/// beyond-approx-asym-160.json is beyond-approx-asym.json with 160 epochs (the learning rate and
/// its decay as there) and the constraint's certain readings left undrawn, nothing else, on the
/// same plans.
#[test]
fn the_160_epoch_exploration_config_is_the_approx_asym_one_with_fewer_epochs() {
    let dir = repo().join("configs/exploration");
    let (base, _, _) = load_explore(Some(&dir.join("beyond-approx-asym.json"))).unwrap();
    let (fast, _, _) = load_explore(Some(&dir.join("beyond-approx-asym-160.json"))).unwrap();
    assert_eq!(fast.methods.len(), 3);
    for m in &fast.methods {
        let base_name = m.name.replace("160 epochs", "200 epochs");
        let b = base.methods.iter().find(|b| b.name == base_name).unwrap();
        let mut s = m.settings.clone();
        assert_eq!(s.svi.epochs, 160, "{}", m.name);
        assert!(s.lidar.certain_constraint_readings, "{}", m.name);
        assert!(!b.settings.lidar.certain_constraint_readings, "{base_name}");
        s.svi.epochs = 200;
        s.lidar.certain_constraint_readings = false;
        assert_eq!(s, b.settings, "{}", m.name);
    }
    assert_eq!(fast.seed, base.seed);
    assert_eq!(
        serde_json::to_value(&fast.plans).unwrap(),
        serde_json::to_value(&base.plans).unwrap()
    );
}

/// `short` is `base` with the constraint reach at 6 standard deviations (from the default 9) and
/// the constraint's certain readings left undrawn, nothing else.
fn assert_short_reach(short: &NavSettings, base: &NavSettings, name: &str) {
    let mut s = short.clone();
    assert_eq!(s.lidar.constraint_reach_sd, 6.0, "{name}");
    assert_eq!(base.lidar.constraint_reach_sd, 9.0, "{name}: the base");
    assert!(s.lidar.truncate_constraint_beams, "{name}");
    assert!(s.lidar.certain_constraint_readings, "{name}");
    assert!(!base.lidar.certain_constraint_readings, "{name}: the base");
    s.lidar.constraint_reach_sd = 9.0;
    s.lidar.certain_constraint_readings = false;
    assert_eq!(&s, base, "{name}");
}

/// The short-reach configs (exploration and goal seeking) are the beyond-approx-asym ones with
/// the constraint reach at 6 standard deviations and the constraint's certain readings left
/// undrawn, nothing else, on the same plans, scenarios and seeds; the exploration one keeps the
/// 200 epochs.
#[test]
fn the_short_reach_configs_are_the_approx_asym_ones_with_two_options() {
    let dir = repo().join("configs/exploration");
    let (base, _, _) = load_explore(Some(&dir.join("beyond-approx-asym.json"))).unwrap();
    let (fast, _, _) =
        load_explore(Some(&dir.join("beyond-approx-asym-short-reach.json"))).unwrap();
    assert_eq!(fast.methods.len(), 3);
    for m in &fast.methods {
        let base_name = m.name.replace(" short reach", " approx asym");
        let b = base.methods.iter().find(|b| b.name == base_name).unwrap();
        assert_eq!(m.settings.svi.epochs, 200, "{}", m.name);
        assert_short_reach(&m.settings, &b.settings, &m.name);
    }
    assert_eq!(fast.seed, base.seed);
    assert_eq!(
        serde_json::to_value(&fast.plans).unwrap(),
        serde_json::to_value(&base.plans).unwrap()
    );

    let dir = repo().join("configs/goal_seeking");
    let (base, _) = load_goal_search(Some(&dir.join("beyond-approx-asym.json"))).unwrap();
    let (fast, _) =
        load_goal_search(Some(&dir.join("beyond-approx-asym-short-reach.json"))).unwrap();
    assert_short_reach(&fast.settings, &base.settings, &fast.name);
    assert_eq!(fast.scenarios, base.scenarios);
    assert_eq!((fast.runs, fast.seed), (base.runs, base.seed));
}

/// best.json's AR methods are frontier.json's with the learning rate 0.25, one constraint
/// midpoint, safe steps, the constraint rule off (`p_z_c_lim` 0), unobservable frontiers given
/// up within 1 m and replanning after A3's fallback, nothing else;
/// reference-run.json runs them too, and 100 seeds from the logged start, which is
/// collision-free on the logged map for every method.
#[test]
fn best_and_reference_run_configs_are_what_their_docs_say() {
    let dir = repo().join("configs/exploration");
    let (best, _, _) = load_explore(Some(&dir.join("best.json"))).unwrap();
    let (rr, base, _) = load_explore(Some(&dir.join("reference-run.json"))).unwrap();
    let (frontier, _, _) = load_explore(Some(&dir.join("frontier.json"))).unwrap();
    for (b, f) in [
        ("AR frontier safe", "AR frontier"),
        ("AR small frontier safe", "AR small frontier"),
    ] {
        let m = best.methods.iter().find(|m| m.name == b).unwrap();
        let o = frontier.methods.iter().find(|m| m.name == f).unwrap();
        let mut s = m.settings.clone();
        assert_eq!(s.svi.initial_lr, 0.25, "{b}");
        assert_eq!(s.appraisal.constraint_midpoints, 1, "{b}");
        assert!(s.safe_steps, "{b}");
        let rr_method = rr.methods.iter().find(|m| m.name == b).unwrap();
        assert_eq!(rr_method.settings, m.settings, "{b} in reference-run.json");
        let (ControllerSpec::AffectiveResponses(r), ControllerSpec::AffectiveResponses(of)) =
            (&mut s.controller, &o.settings.controller)
        else {
            panic!("{b}: not an affective controller");
        };
        assert_eq!(r.p_z_c_lim, 0.0, "{b}");
        r.p_z_c_lim = of.p_z_c_lim;
        assert!(r.replan_after_fallback, "{b}");
        r.replan_after_fallback = false;
        let frontier_settings = s.frontier.as_mut().unwrap();
        assert_eq!(frontier_settings.unobservable_within, 1.0, "{b}");
        frontier_settings.unobservable_within = 0.0;
        s.safe_steps = false;
        s.svi.initial_lr = o.settings.svi.initial_lr;
        s.appraisal.constraint_midpoints = o.settings.appraisal.constraint_midpoints;
        assert_eq!(s, o.settings, "{b}");
    }
    assert_eq!(rr.repeats, 100);
    assert_eq!(rr.start, Some([1.945687, 1.346796]));
    let plans = plan_list(&rr, &base).unwrap();
    assert_eq!(plans.len(), 100);
    let plan = appraise_experiments::explore::load_plan(&rr, &plans[0]).unwrap();
    assert_eq!(
        appraise_experiments::explore::shared_start(&rr, &plan).unwrap(),
        [1.945687, 1.346796]
    );
}

/// `unseen_as_walls` turns the reference run's never-seen cells into walls and leaves the free
/// area (what explored fractions count) as it is.
#[test]
fn unseen_as_walls_closes_the_reference_runs_unseen_patch() {
    use appraise_gridworld::{OCCUPIED, UNKNOWN};
    let dir = repo().join("configs/exploration");
    let (mut rr, base, _) = load_explore(Some(&dir.join("reference-run.json"))).unwrap();
    assert!(
        !rr.unseen_as_walls,
        "the shipped study keeps the map as recorded"
    );
    let plans = plan_list(&rr, &base).unwrap();
    let as_is = appraise_experiments::explore::load_plan(&rr, &plans[0]).unwrap();
    rr.unseen_as_walls = true;
    let walled = appraise_experiments::explore::load_plan(&rr, &plans[0]).unwrap();
    let count =
        |g: &appraise_gridworld::OccupancyGrid, v: f32| g.cells.iter().filter(|&&c| c == v).count();
    assert!(count(&as_is.grid, UNKNOWN) > 0);
    assert_eq!(count(&walled.grid, UNKNOWN), 0);
    assert_eq!(
        count(&walled.grid, OCCUPIED),
        count(&as_is.grid, OCCUPIED) + count(&as_is.grid, UNKNOWN)
    );
    assert_eq!(as_is.free_area_m2(), walled.free_area_m2());
}

/// efficient.json is best.json's AR small frontier safe with stretched steps and nothing else,
/// beside the nearest-frontier baseline (nearest-frontier.json's two methods) at √2 m and 0.6 m;
/// versus-frontier.json is best.json's methods unchanged beside the same two. Every config
/// shares best.json's seed and plans, so (with a 0.2 m method) the starts are best.json's.
#[test]
fn efficient_and_baseline_configs_are_what_their_docs_say() {
    let dir = repo().join("configs/exploration");
    let (best, _, _) = load_explore(Some(&dir.join("best.json"))).unwrap();
    let (nf, _, _) = load_explore(Some(&dir.join("nearest-frontier.json"))).unwrap();
    let (eff, _, _) = load_explore(Some(&dir.join("efficient.json"))).unwrap();
    let (vs, _, _) = load_explore(Some(&dir.join("versus-frontier.json"))).unwrap();
    let steps: Vec<Option<f64>> = nf
        .methods
        .iter()
        .map(|m| m.nearest_frontier_step())
        .collect();
    assert_eq!(steps, [Some(std::f64::consts::SQRT_2), Some(0.6)]);
    for m in &nf.methods {
        assert_eq!(m.settings.robot.radius, 0.2, "{}", m.name);
        assert_eq!(m.settings.t_max, 200);
        assert_eq!(m.settings.lidar.range, 2.0);
    }
    let ours = &eff.methods[0];
    let mut s = ours.settings.clone();
    assert!(s.stretch_steps && ours.nearest_frontier.is_none());
    s.stretch_steps = false;
    let b = best
        .methods
        .iter()
        .find(|m| m.name == "AR small frontier safe")
        .unwrap();
    assert_eq!(s, b.settings);
    assert_eq!(eff.methods[1..], nf.methods[..]);
    assert_eq!(vs.methods[..3], best.methods[..]);
    assert_eq!(vs.methods[3..], nf.methods[..]);
    for c in [&nf, &eff, &vs] {
        assert_eq!((c.seed, &c.plans), (best.seed, &best.plans), "{}", c.name);
        assert_eq!(c.max_radius(), best.max_radius(), "{}", c.name);
    }
}
