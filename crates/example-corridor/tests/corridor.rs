//! The tutorial's claims, checked.

use appraise_affect::{AffectiveController, AksController, ResponseConfig};
use appraise_example_corridor::drive;

#[test]
fn affective_responses_drive_the_cart_to_the_goal() {
    let mut ar = AffectiveController::<1>::new(ResponseConfig::paper()).unwrap();
    let path = drive(&mut ar, 1.0, 12.0, Some(9.0), 30, 7, |_, _| {});
    assert!((path.last().unwrap() - 9.0).abs() < 0.3, "{path:?}");
    assert!(
        path.iter().all(|x| (0.3..=11.7).contains(x)),
        "kept clear of the walls: {path:?}"
    );
}

#[test]
fn aks_explores_towards_the_unknown_end() {
    let mut aks = AksController::new();
    let path = drive(&mut aks, 1.0, 12.0, None, 25, 7, |_, _| {});
    assert!(*path.last().unwrap() > 5.0, "{path:?}");
}
