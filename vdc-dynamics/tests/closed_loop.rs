//! Closed-loop checks on the paper's dual-arm robot: adaptive VDC tracks the paper's trajectories with the
//! stability certificate holding (its O(Δt) residual and its failures are in `certificate.rs`), the
//! certificate's per-step increase of ν_total shrinks with the square of the control period,
//! non-adaptive VDC stays bounded, and bad measurements are errors that name the joint.

use std::f64::consts::PI;

use vdc_dynamics::{
    Actuator, BoundRule, ControllerSettings, DesiredState, JointGains, JointTrajectory,
    Parameterization, Plant, Robot, SimulationSettings, SimulationSummary, VdcController, simulate,
};
use vdc_graph::Model;

/// `a - b sin(π t / 5 - π / 2)`, the shape of the paper's Tables 2 and 3.
#[derive(Debug, Clone, Copy)]
struct PaperSinusoid {
    a: f64,
    b: f64,
}

impl JointTrajectory for PaperSinusoid {
    fn evaluate(&self, t: f64) -> DesiredState {
        let w = PI / 5.0;
        let phase = w * t - PI / 2.0;
        DesiredState {
            position: self.a - self.b * phase.sin(),
            velocity: -self.b * w * phase.cos(),
            acceleration: self.b * w * w * phase.sin(),
        }
    }
}

fn paper_robot() -> Robot {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/dual_arm_3link/robot.urdf"
    );
    let model = Model::from_urdf_file(path).unwrap();
    Robot::new(model)
        .with_gravity([0.0; 3])
        .unwrap()
        .with_actuators(Actuator {
            rotor_inertia: 2.0,
            coulomb: 0.4,
            viscous: 0.0,
            coulomb_smoothing: 0.01,
        })
        .unwrap()
}

fn trajectories(model: &Model) -> Vec<Box<dyn JointTrajectory>> {
    model
        .joint_names()
        .map(|name| -> Box<dyn JointTrajectory> {
            let (a, b) = match name {
                "left_joint1" => (3.0 * PI / 8.0, PI / 8.0),
                "right_joint1" | "right_joint3" => (PI / 4.0, PI / 4.0),
                "right_joint2" => (PI / 8.0, PI / 8.0),
                _ => (0.0, 0.0),
            };
            Box::new(PaperSinusoid { a, b })
        })
        .collect()
}

fn run(rate: f64, duration: f64, adaptive: bool) -> SimulationSummary {
    run_with(rate, duration, adaptive, Parameterization::Zhu13)
}

fn run_with(
    rate: f64,
    duration: f64,
    adaptive: bool,
    parameterization: Parameterization,
) -> SimulationSummary {
    let truth = paper_robot();
    let gains = JointGains {
        lambda: 10.0,
        k_joint: 50.0,
        k_body: [200.0; 6],
        rho_body: 5.0,
        rho_joint: 5.0,
    };
    let mut settings = ControllerSettings::uniform(truth.dof(), gains);
    settings.adaptive = adaptive;
    settings.parameterization = parameterization;
    settings.bounds = BoundRule {
        initial_fraction: 0.5,
        lower_fraction: 0.1,
        upper_fraction: 10.0,
    };
    settings.coulomb_smoothing = 0.01;
    let trajectories = trajectories(truth.model());
    let q0: Vec<f64> = trajectories
        .iter()
        .map(|t| t.evaluate(0.0).position)
        .collect();
    let qd0: Vec<f64> = trajectories
        .iter()
        .map(|t| t.evaluate(0.0).velocity)
        .collect();
    let mut controller = VdcController::new(truth.clone(), settings, trajectories).unwrap();
    let mut plant = Plant::new(truth, &q0, &qd0).unwrap();
    let sim = SimulationSettings {
        duration,
        control_rate: rate,
        plant_substeps: 2,
        certify: true,
    };
    simulate(&mut plant, &mut controller, &sim, &mut |_| {}).unwrap()
}

#[test]
fn adaptive_vdc_tracks_the_paper_trajectories() {
    let summary = run(1000.0, 20.0, true);
    let s = summary.stability.unwrap();
    eprintln!("{s:?}");
    for (j, stats) in summary.joints.iter().enumerate() {
        eprintln!("joint {j}: {stats:?}");
    }
    for stats in &summary.joints {
        assert!(stats.max_abs_error_tail < 1e-3, "{stats:?}");
    }
    assert!(s.holds, "{}", s.verdict());
    assert!(s.nu_final < s.nu_initial);
}

#[test]
fn certificate_step_increase_shrinks_with_the_control_period() {
    let slow = run(1000.0, 4.0, true).stability.unwrap();
    let fast = run(4000.0, 4.0, true).stability.unwrap();
    eprintln!("1 kHz: {slow:?}\n4 kHz: {fast:?}");
    assert!(slow.max_step_increase_absolute > 0.0);
    // The increase per step is O(Δt²): four times the rate, sixteen times smaller, as the README says.
    // Measured: 16.1.
    let ratio = slow.max_step_increase_absolute / fast.max_step_increase_absolute;
    assert!(
        (12.0..=20.0).contains(&ratio),
        "ratio {ratio}: 1 kHz {slow:?} vs 4 kHz {fast:?}"
    );
}

#[test]
fn non_adaptive_vdc_stays_bounded_but_tracks_worse() {
    let adaptive = run(1000.0, 20.0, true);
    let fixed = run(1000.0, 20.0, false);
    let worst = |s: &SimulationSummary| {
        s.joints
            .iter()
            .map(|j| j.max_abs_error_tail)
            .fold(0.0, f64::max)
    };
    eprintln!("adaptive {} fixed {}", worst(&adaptive), worst(&fixed));
    // Measured: 6.3e-4 rad non-adaptive, 5.9e-4 rad adaptive.
    assert!(worst(&fixed) < 2e-3);
    assert!(worst(&adaptive) < worst(&fixed));
}

#[test]
fn a_non_finite_measurement_is_an_error_not_a_nan_torque() {
    let truth = paper_robot();
    let settings = ControllerSettings::uniform(truth.dof(), JointGains::default());
    let trajectories = trajectories(truth.model());
    let mut controller = VdcController::new(truth, settings, trajectories).unwrap();
    let mut tau = [0.0; 6];
    let mut q = [0.1; 6];
    let qd = [0.0; 6];
    controller.step(0.0, &q, &qd, &mut tau).unwrap();
    assert!(tau.iter().all(|t| t.is_finite()));
    q[4] = f64::NAN;
    let e = controller.step(0.001, &q, &qd, &mut tau).unwrap_err();
    assert!(e.to_string().contains("right_joint2"), "{e}");
    let message = |e: vdc_dynamics::DynamicsError| e.to_string();
    let e = message(
        controller
            .step(f64::INFINITY, &[0.1; 6], &qd, &mut tau)
            .unwrap_err(),
    );
    assert!(e.contains("time") && e.contains("inf"), "{e}");
    let e = message(
        controller
            .step(0.002, &[0.1; 5], &qd, &mut tau)
            .unwrap_err(),
    );
    assert!(
        e.contains("q:") && e.contains("expected 6") && e.contains("got 5"),
        "{e}"
    );
    let e = message(controller.set_adaptation_gain(0, -1.0).unwrap_err());
    assert!(e.contains("parameter 0") && e.contains("-1"), "{e}");
    let e = message(controller.set_adaptation_gain(10_000, 1.0).unwrap_err());
    assert!(
        e.contains("parameter 10000") && e.contains("parameters"),
        "{e}"
    );
    controller.set_adaptation_gain(0, 3.0).unwrap();
    assert_eq!(controller.parameters().rho[0], 3.0);
}

#[test]
fn physical_parameterization_tracks_and_certifies_too() {
    let summary = run_with(1000.0, 10.0, true, Parameterization::Physical10);
    let s = summary.stability.unwrap();
    for stats in &summary.joints {
        assert!(stats.max_abs_error_tail < 1e-3, "{stats:?}");
    }
    assert!(s.holds, "{}", s.verdict());
    assert!(s.nu_final < s.nu_initial, "{s:?}");
}
