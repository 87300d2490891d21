//! A robot with no URDF: a torso carrying four three-joint spatial arms, built with `RobotBuilder`,
//! controlled by adaptive VDC under gravity and simulated, with the tracking errors printed per arm.
//!
//! The arms leave the torso in four different directions (mount rotations), so the joint axes point every
//! way in space. The plant's friction is a Stribeck law the controller does not model (it adapts a Coulomb
//! level only), and its estimates start at half the true parameters.

use vdc::prelude::*;

/// Where each arm leaves the torso: origin on the torso (m) and rotation (URDF roll, pitch, yaw).
const MOUNTS: [([f64; 3], [f64; 3]); 4] = [
    ([0.15, 0.15, 0.2], [-1.0, 0.0, 0.4]),
    ([0.15, -0.15, 0.2], [1.0, 0.0, -0.4]),
    ([-0.15, 0.15, -0.2], [-2.2, 0.3, 0.0]),
    ([-0.15, -0.15, -0.2], [2.2, -0.3, 0.0]),
];
/// Link lengths (m), masses (kg) and joint axes of one arm.
const LENGTHS: [f64; 3] = [0.12, 0.3, 0.25];
const MASSES: [f64; 3] = [0.8, 0.5, 0.5];
const AXES: [[f64; 3]; 3] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]];

fn build_robot() -> Result<Model, GraphError> {
    let mut builder = RobotBuilder::new("four_arm_torso")
        .link("world_mount")
        .body("torso", Inertial::solid_box(8.0, [0.0; 3], [0.3, 0.3, 0.4]))
        .fixed(
            "torso_fixed",
            "world_mount",
            "torso",
            JointSpec::new().xyz([0.0, 0.0, 1.0]),
        );
    for (a, (origin, rpy)) in MOUNTS.iter().enumerate() {
        let mut parent = "torso".to_string();
        for k in 0..3 {
            let link = format!("arm{}_link{}", a + 1, k + 1);
            let joint = format!("arm{}_joint{}", a + 1, k + 1);
            // Each link is a slender cylinder along its frame's z axis; the next joint sits at its end.
            let length = LENGTHS[k];
            let inertial =
                Inertial::solid_cylinder(MASSES[k], [0.0, 0.0, length / 2.0], 0.03, length);
            let spec = if k == 0 {
                JointSpec::new().xyz(*origin).rpy(*rpy)
            } else {
                JointSpec::new().xyz([0.0, 0.0, LENGTHS[k - 1]])
            };
            builder = builder.body(link.clone(), inertial).revolute(
                joint,
                parent,
                link.clone(),
                spec.axis(AXES[k]).limits(-2.5, 2.5),
            );
            parent = link;
        }
        builder = builder.frame(
            format!("arm{}_tool", a + 1),
            parent,
            JointSpec::new().xyz([0.0, 0.0, LENGTHS[2]]),
        );
    }
    builder.build()
}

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
    let model = build_robot()?;
    let decomposition = Decomposition::new(&model);
    println!(
        "{}: {} bodies, {} joints, {} cuts, {} arms",
        model.name(),
        model.bodies().len(),
        model.dof(),
        decomposition.cuts().count(),
        decomposition.arms().len()
    );

    // The true robot: rotor inertia and Coulomb level per joint; the plant replaces the Coulomb law by a
    // Stribeck curve (0.3 N·m sliding, 0.45 N·m breakaway).
    let actuator = Actuator {
        rotor_inertia: 0.05,
        coulomb: 0.3,
        viscous: 0.0,
        coulomb_smoothing: 0.01,
    };
    let robot = Robot::new(model).with_actuators(actuator)?;
    let stribeck =
        |_joint: usize, qd: f64| (0.3 + 0.15 * (-(qd / 0.05).powi(2)).exp()) * (qd / 0.01).tanh();

    // Every joint follows its own sinusoid around a bent pose.
    let n = robot.dof();
    let mut desired: Vec<(String, Box<dyn JointTrajectory>)> = Vec::new();
    let mut q0 = vec![0.0; n];
    let mut qd0 = vec![0.0; n];
    for (j, name) in robot.model().joint_names().enumerate() {
        let (offset, amplitude, omega) = (
            0.3 * (j % 3) as f64,
            0.3 + 0.05 * (j % 4) as f64,
            1.5 + 0.2 * j as f64,
        );
        let trajectory = ClosureTrajectory::new(move |t: f64| DesiredState {
            position: offset + amplitude * (omega * t).sin(),
            velocity: amplitude * omega * (omega * t).cos(),
            acceleration: -amplitude * omega * omega * (omega * t).sin(),
        });
        let start = trajectory.evaluate(0.0);
        (q0[j], qd0[j]) = (start.position, start.velocity);
        desired.push((name.to_string(), Box::new(trajectory)));
    }

    // Gains: the body gain K scales with each body's inertia (20/s · diag(M)), which keeps the sampled
    // loop stable on light links; an absolute K large enough for the torso would not be.
    let gains = JointGains {
        lambda: 10.0,
        k_joint: 10.0,
        rho_body: 20.0,
        rho_joint: 20.0,
        ..JointGains::default()
    };
    let mut settings = ControllerSettings::with_body_bandwidth(&robot, gains, 20.0)?;
    settings.bounds = BoundRule {
        initial_fraction: 0.5,
        lower_fraction: 0.1,
        upper_fraction: 10.0,
    };
    settings.coulomb_smoothing = 0.01;
    let mut controller = VdcController::with_named_trajectories(robot.clone(), settings, desired)?;

    let mut plant = Plant::new(robot.clone(), &q0, &qd0)?;
    plant.set_friction_model(stribeck);
    let run = SimulationSettings {
        duration: 2.0,
        ..SimulationSettings::default()
    };
    let summary = simulate(&mut plant, &mut controller, &run, &mut |_| {})?;

    println!(
        "adaptive VDC, {} s at 1 kHz, Stribeck friction in the plant:",
        run.duration
    );
    let model = robot.model();
    for (i, arm) in decomposition.arms().iter().enumerate() {
        let worst_tail = arm
            .joints
            .iter()
            .map(|&j| summary.joints[j].max_abs_error_tail)
            .fold(0.0, f64::max);
        let worst_rms = arm
            .joints
            .iter()
            .map(|&j| summary.joints[j].rms_error)
            .fold(0.0, f64::max);
        let names: Vec<&str> = arm
            .joints
            .iter()
            .map(|&j| model.joints()[j].name.as_str())
            .collect();
        println!(
            "  arm {} ({}): largest rms error {worst_rms:.2e} rad, largest error over the second half {worst_tail:.2e} rad",
            i + 1,
            names.join(", ")
        );
    }
    if let Some(s) = summary.stability {
        println!(
            "nu_total {:.4} -> {:.4}; largest one-step increase {:.2e} (relative)",
            s.nu_initial, s.nu_final, s.max_step_increase
        );
    }
    Ok(())
}
