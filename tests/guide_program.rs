//! A program written from `docs/guide.md` alone, as a newcomer would write it: a URDF of a real robot
//! (the Panda: a 7-joint arm and a two-finger hand), its arms, the kinematics of its tool frame, and a
//! closed-loop run with the gains the guide calls the defaults (derived from the model), every joint on
//! a sinusoid inside its limits. Only `vdc` is used — `vdc::prelude` and the re-exported `vdc::nalgebra` —
//! so the program compiles without a dependency of its own.

use vdc::nalgebra::Matrix6xX;
use vdc::prelude::*;

#[test]
fn a_program_from_the_guide_tracks_with_the_default_gains() -> Result<(), Box<dyn std::error::Error>>
{
    // Section 1: describe the robot.
    let model = Model::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/urdf/panda.urdf"
    ))?;
    for warning in model.warnings() {
        eprintln!("warning: {warning}");
    }
    // Its arms, as people name them: one 7-joint arm whose hand holds the two fingers.
    let decomposition = Decomposition::new(&model);
    let arm = &decomposition.arms()[0];
    assert_eq!(decomposition.arms().len(), 1);
    assert_eq!(
        (arm.name.as_str(), arm.joints.len(), arm.hand.len()),
        ("panda", 7, 2)
    );

    // A sinusoid per joint about the middle of its range, a quarter of the range wide at most 0.3 rad
    // (0.01 m for the fingers).
    let mut centres = Vec::new();
    let mut desired: Vec<(String, Box<dyn JointTrajectory>)> = Vec::new();
    for joint in model.joints() {
        let limits = joint.limits.expect("the Panda's joints have limits");
        let centre = 0.5 * (limits.lower + limits.upper);
        let cap = if joint.kind == JointKind::Prismatic {
            0.01
        } else {
            0.3
        };
        let amplitude = (0.25 * (limits.upper - limits.lower)).min(cap);
        let expression = format!("{centre} + {amplitude} * sin(2 * t)");
        desired.push((
            joint.name.clone(),
            Box::new(ExpressionTrajectory::parse(&expression)?),
        ));
        centres.push((centre, 2.0 * amplitude)); // q(0) and q̇(0)
    }
    let q0: Vec<f64> = centres.iter().map(|c| c.0).collect();
    let qd0: Vec<f64> = centres.iter().map(|c| c.1).collect();

    // Kinematics of the arm's tool frame at the start.
    let mut kinematics = KinematicsWorkspace::new(&model);
    let tool_name = model.frames()[arm.tip_frame].name.clone();
    let tool = kinematics.frame_placement(&model, &q0, &tool_name)?;
    let mut jacobian = Matrix6xX::zeros(model.dof());
    kinematics.frame_jacobian(
        &model,
        arm.tip_frame,
        JacobianFrame::WorldAligned,
        &mut jacobian,
    )?;
    assert!(
        tool.translation.norm() > 0.3,
        "the tool is out in front of the base"
    );
    // The fingers do not move the tool frame; the first joint turns it about the vertical.
    for &finger in &arm.hand {
        assert!(jacobian.column(finger).iter().all(|&x| x == 0.0));
    }
    assert!((jacobian[(5, 0)] - 1.0).abs() < 1e-12);

    // Sections 2, 4 and 5: the robot, the default gains from the model and the control rate, the loop.
    let robot = Robot::new(model);
    let run = SimulationSettings {
        duration: 4.0,
        ..SimulationSettings::default()
    };
    let settings = ControllerSettings::from_model(&robot, &q0, run.control_rate)?;
    let mut controller = VdcController::with_named_trajectories(robot.clone(), settings, desired)?;
    let mut plant = Plant::new(robot.clone(), &q0, &qd0)?;
    let summary = simulate(&mut plant, &mut controller, &run, &mut |_| {})?;
    let mut worst = (0.0_f64, String::new());
    for (name, stats) in robot.model().joint_names().zip(&summary.joints) {
        if stats.max_abs_error_tail > worst.0 {
            worst = (stats.max_abs_error_tail, name.to_string());
        }
    }
    eprintln!("largest tail error: {:.2e} ({})", worst.0, worst.1);
    // Measured 4.3e-5 rad (panda_joint1); the bound is the 1e-3 rad a run with the defaults aims at.
    assert!(worst.0 < 1e-3, "{} tracks to {:.2e} only", worst.1, worst.0);
    let stability = summary.stability.expect("certified by default");
    assert!(stability.nu_final.is_finite());
    Ok(())
}
