//! The VDC paper's experiment through the library: the planar dual-arm, three-link space robot of
//! `robots/dual_arm_3link` (Table 1), both arms tracking the sinusoids of Tables 2 and 3, adaptive VDC whose
//! estimates start at half the true parameters, the simulated plant with rotor inertia and Coulomb friction.
//!
//! `cargo run --release --example paper_dual_arm -- 20` runs the paper's 20 s; without an argument it runs
//! 4 s (the first rise of the sinusoids, quick even in a debug build). It prints the tracking errors and
//! the stability certificate.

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
    let duration: f64 = match std::env::args().nth(1) {
        Some(text) => text.parse()?,
        None => 4.0,
    };
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/dual_arm_3link/robot.urdf"
    );
    let model = Model::from_urdf_file(urdf)?;

    // Table 1: every joint has I_m = 2 kg·m² and k_c = 0.4 N·m (smoothed over 0.01 rad/s); no gravity.
    let actuator = Actuator {
        rotor_inertia: 2.0,
        coulomb: 0.4,
        viscous: 0.0,
        coulomb_smoothing: 0.01,
    };
    let robot = Robot::new(model)
        .with_gravity([0.0; 3])?
        .with_actuators(actuator)?;

    // Tables 2 and 3.
    let tables = [
        ("left_joint1", "3*pi/8 - pi/8*sin(pi*t/5 - pi/2)"),
        ("left_joint2", "0"),
        ("left_joint3", "0"),
        ("right_joint1", "pi/4 - pi/4*sin(pi*t/5 - pi/2)"),
        ("right_joint2", "pi/8 - pi/8*sin(pi*t/5 - pi/2)"),
        ("right_joint3", "pi/4 - pi/4*sin(pi*t/5 - pi/2)"),
    ];
    let mut desired: Vec<(&str, Box<dyn JointTrajectory>)> = Vec::new();
    let mut start = Vec::new();
    for (joint, formula) in tables {
        let trajectory = ExpressionTrajectory::parse(formula)?;
        start.push((joint, trajectory.evaluate(0.0).position));
        desired.push((joint, Box::new(trajectory)));
    }

    // Adaptive VDC (the paper gives no gains; these are the repository scenario's).
    let gains = JointGains {
        lambda: 10.0,
        k_joint: 20.0,
        k_body: [50.0; 6],
        rho_body: 500.0,
        rho_joint: 500.0,
    };
    let mut settings = ControllerSettings::uniform(robot.dof(), gains);
    settings.bounds = BoundRule {
        initial_fraction: 0.5,
        lower_fraction: 0.1,
        upper_fraction: 10.0,
    };
    settings.coulomb_smoothing = 0.01;
    let mut controller = VdcController::with_named_trajectories(robot.clone(), settings, desired)?;

    // The plant starts on the desired trajectory, at rest (every desired velocity is 0 at t = 0).
    let q0 = robot.model().joint_vector(start)?;
    let mut plant = Plant::new(robot.clone(), &q0, &vec![0.0; robot.dof()])?;
    let run = SimulationSettings {
        duration,
        control_rate: 1000.0,
        plant_substeps: 2,
        certify: true,
    };
    let summary = simulate(&mut plant, &mut controller, &run, &mut |_| {})?;

    println!(
        "dual_arm_3link, adaptive VDC at 1 kHz, {duration} s ({} control steps)",
        summary.steps
    );
    println!(
        "{:<14} {:>12} {:>14} {:>12}",
        "joint", "rms error", "max (2nd half)", "max |tau|"
    );
    for (name, s) in robot.model().joint_names().zip(&summary.joints) {
        println!(
            "{name:<14} {:>12.3e} {:>14.3e} {:>12.2}",
            s.rms_error, s.max_abs_error_tail, s.max_abs_torque
        );
    }
    if let Some(s) = summary.stability {
        println!("stability certificate (virtual power flows with the plant's true cut forces):");
        println!(
            "  nu_total: {:.6} -> {:.6} (largest {:.6})",
            s.nu_initial, s.nu_final, s.nu_max
        );
        println!(
            "  largest one-step increase of nu_total: {:.3e}, all increases together {:.3e} (relative to the largest kinetic error energy, {:.3e} J)",
            s.max_step_increase, s.cumulative_increase, s.max_kinetic_error_energy
        );
        println!("  {}", s.verdict());
    }
    Ok(())
}
