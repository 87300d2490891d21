//! The library route end to end, through the prelude only: a robot built in code, a controller set up by
//! joint name, a plant with a payload the controller does not know, and the adaptation absorbing it.

use vdc::prelude::*;

fn arm() -> Robot {
    let model = RobotBuilder::new("arm")
        .link("base")
        .body(
            "turret",
            Inertial::solid_cylinder(3.0, [0.0, 0.0, 0.1], 0.08, 0.2),
        )
        .body(
            "upper",
            Inertial::solid_box(2.0, [0.2, 0.0, 0.0], [0.4, 0.06, 0.06]),
        )
        .body(
            "fore",
            Inertial::solid_box(1.0, [0.15, 0.0, 0.0], [0.3, 0.05, 0.05]),
        )
        .revolute("waist", "base", "turret", JointSpec::new())
        .revolute(
            "shoulder",
            "turret",
            "upper",
            JointSpec::new().xyz([0.0, 0.0, 0.2]).axis([0.0, 1.0, 0.0]),
        )
        .revolute(
            "elbow",
            "upper",
            "fore",
            JointSpec::new().xyz([0.4, 0.0, 0.0]).axis([0.0, 1.0, 0.0]),
        )
        .frame("tool", "fore", JointSpec::new().xyz([0.3, 0.0, 0.0]))
        .build()
        .expect("a valid robot");
    Robot::new(model)
        .with_actuators(Actuator::with_armature(0.02))
        .expect("a valid actuator")
}

/// Largest tracking error over the second half of a 2.5 s run with a 1.5 kg payload at the tool.
fn tail_error_with_payload(adaptive: bool) -> (f64, StabilityReport) {
    let robot = arm();
    let desired: Vec<(&str, Box<dyn JointTrajectory>)> = vec![
        (
            "elbow",
            Box::new(ExpressionTrajectory::parse("0.8 - 0.3*cos(2.5*t)").unwrap()),
        ),
        (
            "waist",
            Box::new(ExpressionTrajectory::parse("0.6*sin(1.5*t)").unwrap()),
        ),
        (
            "shoulder",
            Box::new(ExpressionTrajectory::parse("-0.4 + 0.3*sin(2*t)").unwrap()),
        ),
    ];
    let gains = JointGains {
        lambda: 10.0,
        k_joint: 5.0,
        rho_body: 30.0,
        rho_joint: 5.0,
        ..JointGains::default()
    };
    let mut settings = ControllerSettings::with_body_bandwidth(&robot, gains, 20.0).unwrap();
    settings.adaptive = adaptive;
    let mut controller =
        VdcController::with_named_trajectories(robot.clone(), settings, desired).unwrap();
    let q0 = robot
        .model()
        .joint_vector([("shoulder", -0.4), ("elbow", 0.5)])
        .unwrap();
    let mut plant = Plant::new(robot.clone(), &q0, &[0.9, 0.6, 0.0]).unwrap();
    let payload =
        ExternalLoad::weight(robot.model(), "tool", 1.5, [0.0; 3], EARTH_GRAVITY).unwrap();
    plant.add_load(payload).unwrap();
    let timing = SimulationSettings {
        duration: 2.5,
        ..SimulationSettings::default()
    };
    let summary = simulate(&mut plant, &mut controller, &timing, &mut |_| {}).unwrap();
    let tail = summary
        .joints
        .iter()
        .map(|s| s.max_abs_error_tail)
        .fold(0.0, f64::max);
    (tail, summary.stability.expect("certified"))
}

#[test]
fn adaptation_absorbs_an_unknown_payload() {
    let (frozen, _) = tail_error_with_payload(false);
    let (adapted, stability) = tail_error_with_payload(true);
    assert!(
        frozen > 0.03,
        "the payload pulls a frozen controller off: {frozen}"
    );
    assert!(
        adapted < 0.1 * frozen,
        "adaptive {adapted} vs non-adaptive {frozen}"
    );
    // The unknown payload is a boundary term: every subsystem's inequality holds with the environment's
    // flow in its balance, and the telescoping sum closes on that flow.
    assert!(stability.holds, "{}", stability.verdict());
    assert!(stability.boundary_closed, "{stability:?}");
    assert_eq!(stability.steps, 2501, "{stability:?}");
}

#[test]
fn names_at_the_boundary_are_checked() {
    let robot = arm();
    let settings = ControllerSettings::uniform(robot.dof(), JointGains::default());
    let desired: Vec<(&str, Box<dyn JointTrajectory>)> = vec![
        ("waist", Box::new(ConstantTrajectory(0.0))),
        ("shoulder", Box::new(ConstantTrajectory(0.0))),
    ];
    let missing = VdcController::with_named_trajectories(robot.clone(), settings, desired)
        .unwrap_err()
        .to_string();
    assert!(missing.contains("'elbow'"), "{missing}");
    let unknown = ExternalLoad::in_link(robot.model(), "gripper", SpatialVector::zeros())
        .unwrap_err()
        .to_string();
    assert!(unknown.contains("gripper"), "{unknown}");
    assert_eq!(robot.model().joint_indices()["elbow"], 2);
    let bodies: Vec<&str> = robot
        .model()
        .bodies()
        .iter()
        .map(|b| b.name.as_str())
        .collect();
    assert_eq!(bodies, ["base", "turret", "upper", "fore"]);
}
