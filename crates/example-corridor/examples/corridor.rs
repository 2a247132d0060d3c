//! The corridor tutorial end to end: a cart in a corridor whose far part is unknown, driven by the
//! affective-response controller towards a goal, then by the AKS controller without one.
//! Run: `cargo run --release -p appraise-example-corridor --example corridor`.

use appraise_affect::{AffectiveController, AksController, ResponseConfig};
use appraise_example_corridor::drive;

fn main() {
    let mut ar = AffectiveController::<1>::new(ResponseConfig::paper()).expect("valid config");
    let path = drive(&mut ar, 1.0, 12.0, Some(9.0), 25, 7, |x, d| {
        println!(
            "AR  x={x:5.2} via {:?} chose {}",
            d.record.algorithms, d.record.chosen
        )
    });
    println!("AR: {} decisions to the goal at 9 m", path.len() - 1);
    let mut aks = AksController::new();
    let path = drive(&mut aks, 1.0, 12.0, None, 25, 7, |x, d| {
        println!("AKS x={x:5.2} chose {}", d.record.chosen)
    });
    println!(
        "AKS: reached x = {:.2} after {} decisions",
        path.last().unwrap(),
        path.len() - 1
    );
}
