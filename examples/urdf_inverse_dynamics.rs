//! From a URDF file to joint torques: load and validate the robot, look at its decomposition, then compute
//! inverse dynamics (the torques a motion needs), the gravity torques, and check the result against the
//! forward dynamics.
//!
//! `cargo run --example urdf_inverse_dynamics -- path/to/robot.urdf`; without an argument it uses the
//! four-arm robot `robots/quad_arm_torso/robot.urdf` (28 revolute joints on 3-D axes).

use vdc::prelude::*;

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/robots/quad_arm_torso/robot.urdf"
        )
        .to_string()
    });
    let model = Model::from_urdf_file(&path)?;
    for warning in model.warnings() {
        eprintln!("warning: {warning}");
    }
    let decomposition = Decomposition::new(&model);
    println!(
        "robot {}: {} rigid bodies, {} movable joints, {} cutting points, {} arms",
        model.name(),
        model.bodies().len(),
        model.dof(),
        decomposition.cuts().count(),
        decomposition.arms().len()
    );
    for (i, arm) in decomposition.arms().iter().enumerate() {
        let names: Vec<&str> = arm
            .joints
            .iter()
            .map(|&j| model.joints()[j].name.as_str())
            .collect();
        println!(
            "  arm {i}: {} -> tip frame {}",
            names.join(", "),
            model.frames()[arm.tip_frame].name
        );
    }

    // A motion: every joint at its own angle, speed and acceleration (model order, see joint_names()).
    let robot = Robot::new(model).with_actuators(Actuator::with_armature(0.05))?;
    let n = robot.dof();
    let q: Vec<f64> = (0..n).map(|j| 0.4 * (0.7 * j as f64).sin()).collect();
    let qd: Vec<f64> = (0..n).map(|j| 0.5 * (1.3 * j as f64).cos()).collect();
    let qdd: Vec<f64> = (0..n).map(|j| (0.9 * j as f64 + 0.4).sin()).collect();

    let mut ws = DynamicsWorkspace::new(&robot);
    let mut tau = vec![0.0; n];
    inverse_dynamics(&robot, &mut ws, &q, &qd, &qdd, &mut tau)?;
    let mut gravity = vec![0.0; n];
    inverse_dynamics(
        &robot,
        &mut ws,
        &q,
        &vec![0.0; n],
        &vec![0.0; n],
        &mut gravity,
    )?;

    println!(
        "{:<16} {:>9} {:>12} {:>14}",
        "joint", "q [rad]", "tau [N·m]", "gravity [N·m]"
    );
    for (j, name) in robot.model().joint_names().enumerate() {
        println!(
            "{name:<16} {:>9.4} {:>12.4} {:>14.4}",
            q[j], tau[j], gravity[j]
        );
    }

    // The forward dynamics of these torques gives the accelerations back.
    let mut back = vec![0.0; n];
    forward_dynamics(&robot, &mut ws, &q, &qd, &tau, &mut back)?;
    let worst = back
        .iter()
        .zip(&qdd)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("forward dynamics of these torques reproduces q̈ to {worst:.2e} rad/s²");
    Ok(())
}
