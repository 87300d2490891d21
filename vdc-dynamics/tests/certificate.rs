//! The stability certificate on both sides: it holds on the paper's planar dual arm and on a spatial
//! quad-arm torso under gravity, with a residual at rounding and the sampled loop's own inputs (hold,
//! sampled adaptation, implicit friction step) shrinking with the control period; it fails, naming
//! what is wrong, on runs that break the theorem's assumptions (a true parameter outside its bounds, the
//! controller's gravity different from the plant's). Short runs keep the suite cheap.

use std::f64::consts::PI;

use vdc_dynamics::named::body_gain_from_bandwidth;
use vdc_dynamics::{
    Actuator, BoundRule, ControllerSettings, DesiredState, JointGains, JointTrajectory, Plant,
    Robot, SimulationSettings, StabilityReport, VdcController, simulate,
};
use vdc_graph::Model;

/// `offset + amplitude · sin(ω t + phase)`.
#[derive(Debug, Clone, Copy)]
struct Sine {
    offset: f64,
    amplitude: f64,
    omega: f64,
    phase: f64,
}

impl JointTrajectory for Sine {
    fn evaluate(&self, t: f64) -> DesiredState {
        let x = self.omega * t + self.phase;
        DesiredState {
            position: self.offset + self.amplitude * x.sin(),
            velocity: self.amplitude * self.omega * x.cos(),
            acceleration: -self.amplitude * self.omega * self.omega * x.sin(),
        }
    }
}

fn urdf(name: &str) -> Model {
    let path = format!("{}/../robots/{name}/robot.urdf", env!("CARGO_MANIFEST_DIR"));
    Model::from_urdf_file(&path).unwrap()
}

/// The paper's experiment (robots/dual_arm_3link/scenario.toml): zero gravity, I_m = 2, k_c = 0.4, the
/// sinusoids of Tables 2 and 3, estimates from half the true values.
struct Experiment {
    truth: Robot,
    belief: Robot,
    settings: ControllerSettings,
    trajectories: Vec<Sine>,
}

fn paper() -> Experiment {
    let truth = Robot::new(urdf("dual_arm_3link"))
        .with_gravity([0.0; 3])
        .unwrap()
        .with_actuators(Actuator {
            rotor_inertia: 2.0,
            coulomb: 0.4,
            viscous: 0.0,
            coulomb_smoothing: 0.01,
        })
        .unwrap();
    let gains = JointGains {
        lambda: 10.0,
        k_joint: 20.0,
        k_body: [50.0; 6],
        rho_body: 500.0,
        rho_joint: 500.0,
    };
    let mut settings = ControllerSettings::uniform(truth.dof(), gains);
    settings.bounds = BoundRule {
        initial_fraction: 0.5,
        lower_fraction: 0.1,
        upper_fraction: 10.0,
    };
    settings.coulomb_smoothing = 0.01;
    let w = PI / 5.0;
    let trajectories = truth
        .model()
        .joint_names()
        .map(|name| {
            let (a, b) = match name {
                "left_joint1" => (3.0 * PI / 8.0, PI / 8.0),
                "right_joint1" | "right_joint3" => (PI / 4.0, PI / 4.0),
                "right_joint2" => (PI / 8.0, PI / 8.0),
                _ => (0.0, 0.0),
            };
            // a - b sin(w t - π/2) = a + b sin(w t + π/2)
            Sine {
                offset: a,
                amplitude: b,
                omega: w,
                phase: PI / 2.0,
            }
        })
        .collect();
    Experiment {
        belief: truth.clone(),
        truth,
        settings,
        trajectories,
    }
}

/// The quad-arm torso (robots/quad_arm_torso/scenario.toml): 28 revolute joints on 3-D axes under Earth
/// gravity, K = 20/s · diag(M_A), every joint on its own sinusoid, estimates from half the true values.
fn quad_arm() -> Experiment {
    let truth = Robot::new(urdf("quad_arm_torso"))
        .with_gravity([0.0, 0.0, -9.81])
        .unwrap()
        .with_actuators(Actuator {
            rotor_inertia: 0.5,
            coulomb: 0.3,
            viscous: 0.0,
            coulomb_smoothing: 0.01,
        })
        .unwrap();
    let gains: Vec<JointGains> = truth
        .model()
        .joints()
        .iter()
        .map(|joint| JointGains {
            lambda: 10.0,
            k_joint: 10.0,
            k_body: body_gain_from_bandwidth(&truth.inertias()[joint.child_body], 20.0),
            rho_body: 20.0,
            rho_joint: 20.0,
        })
        .collect();
    let mut settings = ControllerSettings::uniform(truth.dof(), JointGains::default());
    settings.gains = gains;
    settings.bounds = BoundRule {
        initial_fraction: 0.5,
        lower_fraction: 0.1,
        upper_fraction: 10.0,
    };
    settings.coulomb_smoothing = 0.01;
    let trajectories = (0..truth.dof())
        .map(|j| {
            let k = (j % 7) as f64;
            Sine {
                offset: if j % 2 == 1 { 0.2 } else { 0.0 },
                amplitude: 0.3 + 0.05 * k,
                omega: 2.0 * PI / (5.5 + 0.5 * k),
                phase: 1.0 + 0.3 * k + 0.1 * (j / 7) as f64,
            }
        })
        .collect();
    Experiment {
        belief: truth.clone(),
        truth,
        settings,
        trajectories,
    }
}

fn certify(experiment: &Experiment, rate: f64, duration: f64) -> StabilityReport {
    let start = |f: fn(&DesiredState) -> f64| -> Vec<f64> {
        experiment
            .trajectories
            .iter()
            .map(|t| f(&t.evaluate(0.0)))
            .collect()
    };
    let trajectories: Vec<Box<dyn JointTrajectory>> = experiment
        .trajectories
        .iter()
        .map(|t| Box::new(*t) as Box<dyn JointTrajectory>)
        .collect();
    let mut controller = VdcController::new(
        experiment.belief.clone(),
        experiment.settings.clone(),
        trajectories,
    )
    .unwrap();
    let mut plant = Plant::new(
        experiment.truth.clone(),
        &start(|d| d.position),
        &start(|d| d.velocity),
    )
    .unwrap();
    let timing = SimulationSettings {
        duration,
        control_rate: rate,
        plant_substeps: 2,
        certify: true,
    };
    let summary = simulate(&mut plant, &mut controller, &timing, &mut |_| {}).unwrap();
    let report = summary.stability.unwrap();
    eprintln!("{rate} Hz, {duration} s: {}\n{report:?}", report.verdict());
    report
}

#[test]
fn holds_on_the_paper_experiment_to_rounding_with_sampled_inputs_of_order_dt() {
    let slow = certify(&paper(), 1000.0, 2.0);
    let fast = certify(&paper(), 4000.0, 2.0);
    for r in [&slow, &fast] {
        assert!(r.holds, "{}", r.verdict());
        assert!(r.theta_in_bounds && r.gains_positive && r.boundary_closed);
    }
    // Measured: worst residual 1.04e-13 at 1 kHz, 5.63e-13 at 4 kHz, rounding (tolerances 1.28e-2 and
    // 3.17e-3): the trapezoid integrates the defect ν̇_kin - w, which holds neither the plant's
    // accelerations nor its cut forces. Integrating w itself against the exact Δν left 1.36e-7 and
    // 8.48e-9, its own quadrature error.
    assert!(slow.worst_residual < 2e-12, "{slow:?}");
    assert!(fast.worst_residual < 2e-12, "{fast:?}");
    // The sampled loop's own inputs are of order Δt: measured hold 1.75e-5 and 4.29e-6 J (4.1×),
    // sampled adaptation 2.34e-5 and 5.81e-6 J (4.0×), implicit friction step 7.72e-6 and 1.92e-6 J.
    assert!(slow.hold_energy > 3.0 * fast.hold_energy && fast.hold_energy > 0.0);
    assert!(slow.adaptation_hold_energy > 3.0 * fast.adaptation_hold_energy);
    assert!(slow.integrator_energy > 3.0 * fast.integrator_energy);
    // ν_total, relative to the largest kinetic error energy (1.56e-3 J): measured largest one-period
    // increase 3.2e-4 at 1 kHz and 2.0e-5 at 4 kHz (Δt²), all increases together 1.24e-3 and 1.47e-4.
    assert!(slow.max_step_increase < 1e-3 && fast.max_step_increase < 6e-5);
    assert!(slow.cumulative_increase < 3.7e-3 && fast.cumulative_increase < 4.4e-4);
    assert!(slow.cumulative_increase > 3.0 * fast.cumulative_increase);
    assert!(slow.nu_final < slow.nu_initial);
}

#[test]
fn holds_on_a_spatial_robot_under_gravity_to_rounding_with_sampled_inputs_of_order_dt() {
    let slow = certify(&quad_arm(), 1000.0, 1.0);
    let fast = certify(&quad_arm(), 4000.0, 1.0);
    for r in [&slow, &fast] {
        assert!(r.holds, "{}", r.verdict());
    }
    // Measured: worst residual 3.54e-15 at 1 kHz, 1.41e-14 at 4 kHz, rounding (tolerances 6.5e-3 and
    // 1.7e-3; integrating w against the exact Δν left 4.64e-8 and 2.22e-9); all increases of ν_total
    // together 2.4e-2 and 3.1e-3 of the largest kinetic error energy.
    assert!(slow.worst_residual < 5e-14 && fast.worst_residual < 5e-14);
    // The sampled loop's inputs: measured hold 2.43e-3 and 4.81e-4 J (5.0×), sampled adaptation
    // 2.46e-3 and 4.97e-4 J (5.0×).
    assert!(slow.hold_energy > 3.0 * fast.hold_energy && fast.hold_energy > 0.0);
    assert!(slow.adaptation_hold_energy > 3.0 * fast.adaptation_hold_energy);
    assert!(slow.cumulative_increase < 7.2e-2 && fast.cumulative_increase < 9.3e-3);
}

#[test]
fn fails_when_a_true_parameter_lies_outside_the_bounds() {
    // The controller believes the right arm's last link weighs half its true mass, with bounds up to
    // 1.5 × its belief: the truth (2 × belief) is out of reach of the projection.
    let mut experiment = paper();
    let path = format!(
        "{}/../robots/dual_arm_3link/robot.urdf",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    let at = text.find("<link name=\"right_link3\">").unwrap();
    let light = text[at..]
        .replacen("<mass value=\"10\"/>", "<mass value=\"5\"/>", 1)
        .replacen(
            "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"",
            "ixx=\"0.005\" ixy=\"0\" ixz=\"0\" iyy=\"0.5\" iyz=\"0\" izz=\"0.5\"",
            1,
        );
    let model =
        Model::from_urdf_str(&format!("{}{light}", &text[..at]), "light right_link3").unwrap();
    experiment.belief = Robot::new(model)
        .with_gravity([0.0; 3])
        .unwrap()
        .with_actuators(experiment.truth.actuators()[0])
        .unwrap();
    experiment.settings.bounds = BoundRule {
        initial_fraction: 1.0,
        lower_fraction: 0.5,
        upper_fraction: 1.5,
    };
    let r = certify(&experiment, 1000.0, 2.0);
    assert!(!r.holds && !r.theta_in_bounds);
    // Mass, first moments and the non-zero second moments of that one body: 2 + 1 + 1 + 3 (m, m rx,
    // m rx², Ixx..Izz; its COM lies on x, its products of inertia are 0 and keep their margins).
    let outside = r.first_parameter_outside.as_ref().unwrap();
    assert_eq!(outside.name, "body right_link3: m");
    assert!(
        r.verdict().contains("body right_link3: m"),
        "{}",
        r.verdict()
    );
}

#[test]
fn fails_when_the_bounds_leave_out_every_true_parameter() {
    // upper_fraction below 1, as a user who sets bounds from nominal values may do.
    let mut experiment = paper();
    experiment.settings.bounds = BoundRule {
        initial_fraction: 0.5,
        lower_fraction: 0.1,
        upper_fraction: 0.9,
    };
    let r = certify(&experiment, 1000.0, 2.0);
    assert!(!r.holds && !r.theta_in_bounds, "{r:?}");
    let first = format!("body {}: m", experiment.truth.model().bodies()[1].name);
    assert_eq!(r.first_parameter_outside.as_ref().unwrap().name, first);
}

#[test]
fn fails_when_the_controller_is_not_told_about_gravity() {
    // The plant under Earth gravity, the controller compensating none.
    let mut experiment = quad_arm();
    experiment.belief = experiment.belief.with_gravity([0.0; 3]).unwrap();
    let r = certify(&experiment, 1000.0, 1.0);
    assert!(!r.holds && r.theta_in_bounds && r.boundary_closed, "{r:?}");
    // Gravity acts on the bodies: a body's inequality is the one that breaks.
    assert!(r.worst_subsystem.starts_with("body "), "{r:?}");
    assert!(r.verdict().contains(&r.worst_subsystem));
}

#[test]
fn fails_on_the_planar_robot_told_a_gravity_in_its_plane() {
    // The paper's robot moves in the x-y plane: a gravity along y does work on its velocity errors.
    let mut experiment = paper();
    experiment.belief = experiment.belief.with_gravity([0.0, -9.81, 0.0]).unwrap();
    let r = certify(&experiment, 1000.0, 2.0);
    assert!(!r.holds && r.theta_in_bounds, "{r:?}");
    assert!(r.worst_subsystem.starts_with("body "), "{r:?}");
}
