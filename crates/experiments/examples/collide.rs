//! Diagnostic: replay one exploration run (same seed, same start as `explore`) and print every
//! step whose motion was stopped by an obstacle, with the decision that caused it:
//! `cargo run --release -p appraise-experiments --example collide -- CONFIG.json METHOD PLAN_ID`.
use appraise_experiments::explore::{load_explore, load_plan, plan_list, run_seed, shared_start};
use appraise_gridworld::World;
use appraise_nav::run_episode;
use std::path::Path;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() != 4 {
        eprintln!("usage: collide CONFIG.json METHOD PLAN_ID");
        std::process::exit(2);
    }
    let (cfg, base, _) = load_explore(Some(Path::new(&a[1]))).unwrap();
    let plans = plan_list(&cfg, &base).unwrap();
    let p = plans
        .iter()
        .find(|p| p.id == a[3])
        .expect("no such plan id");
    let plan = load_plan(&cfg, p).unwrap();
    let m = cfg
        .methods
        .iter()
        .find(|m| m.name == a[2])
        .expect("no such method");
    let start = shared_start(&cfg, &plan).unwrap();
    let seed = run_seed(&cfg, &plan.id, &m.name);
    let mut world = World::new(
        plan.grid.clone(),
        m.settings.world_config(),
        start,
        None,
        seed,
    )
    .unwrap();
    let mut c = m.settings.controller.build::<2, 2>().unwrap();
    run_episode(&mut world, &m.settings, c.as_mut(), seed, |r| {
        if r.collided {
            let rec = &r.decision.record;
            let ch = rec
                .mechanisms
                .iter()
                .find(|x| x.name == rec.chosen)
                .unwrap();
            eprintln!(
                "step {} at [{:.2},{:.2}] {:?} {} act [{:.2},{:.2}] ac {:.3} -> now [{:.2},{:.2}]",
                r.step,
                r.position[0],
                r.position[1],
                rec.algorithms,
                rec.chosen,
                rec.action[0],
                rec.action[1],
                ch.expected.accumulated_constraints,
                r.world.position()[0],
                r.world.position()[1]
            );
        }
    });
}
