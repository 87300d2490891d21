//! The numbers the guide quotes from `examples/end_effector_load.rs`, recomputed by the example's own code
//! (included here) and compared at the precision the guide prints them: a change that moves one of them
//! fails here, and the guide has to be updated with it.

#[allow(dead_code)] // the example's `main` and printing are not used here
#[path = "../examples/end_effector_load.rs"]
mod end_effector_load;

use end_effector_load::{arm, run_case};
use vdc::prelude::*;

/// `value` reads as `quoted` at the guide's precision: |value - quoted| ≤ half a unit of its last digit.
fn reads_as(what: &str, value: f64, quoted: f64, last_digit: f64) {
    assert!(
        (value - quoted).abs() <= 0.5 * last_digit,
        "{what}: the guide says {quoted:e}, the example gives {value:e}"
    );
}

#[test]
fn the_payload_example_gives_the_guide_its_numbers() {
    let robot = Robot::new(arm().unwrap())
        .with_actuators(Actuator::with_armature(0.02))
        .unwrap();
    let frozen = run_case(&robot, false, false).unwrap();
    let adaptive = run_case(&robot, true, false).unwrap();
    let told = run_case(&robot, false, true).unwrap();
    // docs/guide.md §5 and §6: the largest error over the second half.
    reads_as("frozen, payload unknown", frozen.tail, 8e-2, 1e-2);
    reads_as("adaptive, payload unknown", adaptive.tail, 1.7e-3, 1e-4);
    reads_as("frozen, told the payload", told.tail, 3e-5, 1e-5);
    // §7: the largest one-step increase of ν_total.
    reads_as(
        "ν step, payload unknown",
        frozen.stability.max_step_increase_absolute,
        3e-3,
        1e-3,
    );
    reads_as(
        "ν step, payload known",
        told.stability.max_step_increase_absolute,
        7e-11,
        1e-11,
    );
    // §7: the forearm's estimates at the end of the adaptive run.
    let &(time, mass, first_moment) = adaptive.estimates.last().unwrap();
    assert_eq!(time, 2.0);
    reads_as("forearm m r_x", first_moment, 0.6, 0.1);
    reads_as("forearm mass", mass, 1.14, 0.01);
}
