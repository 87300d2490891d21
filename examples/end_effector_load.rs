//! An arm picks up a payload: the plant carries a 1.5 kg mass at the tool through an external load (its
//! weight, in world axes), while the controller's model is the bare arm. Three controllers:
//!
//! - non-adaptive, not told about the payload: the feedback alone holds it, with a large tracking error;
//! - adaptive, not told: the adaptation absorbs the load into the last body's parameter estimates;
//! - non-adaptive, told about the payload (`add_known_load`): its force back-propagation takes the load
//!   off the required cut forces, as a measured wrench would be fed forward.
//!
//! The stability certificate shows the difference too: an unknown load is a boundary term the proof does
//! not cover (`ν_total` may rise), a known one is not.

use vdc::prelude::*;

const PAYLOAD: f64 = 1.5; // kg, held at the tool frame
const DURATION: f64 = 2.0; // s

pub(crate) fn arm() -> Result<Model, GraphError> {
    RobotBuilder::new("arm_with_tool")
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
}

/// What one run gives: the worst joint's RMS and second-half errors, the certificate, and the forearm's
/// mass and first moment `m r_x` estimates every half second.
pub(crate) struct Outcome {
    pub(crate) rms: f64,
    pub(crate) tail: f64,
    pub(crate) stability: StabilityReport,
    pub(crate) estimates: Vec<(f64, f64, f64)>,
}

/// One closed-loop run; the plant always carries the payload.
pub(crate) fn run_case(
    robot: &Robot,
    adaptive: bool,
    told: bool,
) -> Result<Outcome, Box<dyn std::error::Error>> {
    let desired: Vec<(&str, Box<dyn JointTrajectory>)> = vec![
        (
            "waist",
            Box::new(ExpressionTrajectory::parse("0.6*sin(1.5*t)")?),
        ),
        (
            "shoulder",
            Box::new(ExpressionTrajectory::parse("-0.4 + 0.3*sin(2*t)")?),
        ),
        (
            "elbow",
            Box::new(ExpressionTrajectory::parse("0.8 - 0.3*cos(2.5*t)")?),
        ),
    ];
    let gains = JointGains {
        lambda: 10.0,
        k_joint: 5.0,
        rho_body: 30.0,
        rho_joint: 5.0,
        ..JointGains::default()
    };
    let mut settings = ControllerSettings::with_body_bandwidth(robot, gains, 20.0)?;
    // Estimates start at the bare arm's parameters; the bounds leave room for the payload.
    settings.bounds = BoundRule {
        initial_fraction: 1.0,
        lower_fraction: 0.1,
        upper_fraction: 10.0,
    };
    settings.adaptive = adaptive;
    let mut controller = VdcController::with_named_trajectories(robot.clone(), settings, desired)?;

    let payload = ExternalLoad::weight(robot.model(), "tool", PAYLOAD, [0.0; 3], EARTH_GRAVITY)?;
    let mut plant = Plant::new(robot.clone(), &[0.0, -0.4, 0.5], &[0.9, 0.6, 0.0])?;
    plant.add_load(payload)?;
    if told {
        controller.add_known_load(payload)?;
    }

    // The forearm is the body the last joint drives: its mass and the first of its first moments m·r.
    let fore = robot.dof() - 1;
    let (mass, moment) = (
        controller.layout().mass(fore),
        controller.layout().first_moment(fore).start,
    );
    let mut estimates = Vec::new();
    let run = SimulationSettings {
        duration: DURATION,
        ..SimulationSettings::default()
    };
    let summary = simulate(&mut plant, &mut controller, &run, &mut |step| {
        if step.step % 500 == 0 {
            let estimate = &step.controller.parameters().estimate;
            estimates.push((step.time, estimate[mass], estimate[moment]));
        }
    })?;
    let rms = summary
        .joints
        .iter()
        .map(|s| s.rms_error)
        .fold(0.0, f64::max);
    let tail = summary
        .joints
        .iter()
        .map(|s| s.max_abs_error_tail)
        .fold(0.0, f64::max);
    let stability = summary.stability.ok_or("the run was not certified")?;
    Ok(Outcome {
        rms,
        tail,
        stability,
        estimates,
    })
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
    let robot = Robot::new(arm()?).with_actuators(Actuator::with_armature(0.02))?;
    println!(
        "{PAYLOAD} kg payload at the tool of a 1 kg forearm, {DURATION} s at 1 kHz under gravity"
    );
    println!(
        "{:<34} {:>13} {:>19} {:>22}",
        "controller", "rms error", "max error, 2nd half", "largest step of nu_total"
    );
    let cases = [
        ("non-adaptive, payload unknown", false, false),
        ("adaptive, payload unknown", true, false),
        ("non-adaptive, told the payload", false, true),
    ];
    let mut adaptive_estimates = Vec::new();
    for (label, adaptive, told) in cases {
        let outcome = run_case(&robot, adaptive, told)?;
        println!(
            "{label:<34} {:>9.2e} rad {:>15.2e} rad {:>20.2e} J",
            outcome.rms, outcome.tail, outcome.stability.max_step_increase_absolute
        );
        if adaptive {
            adaptive_estimates = outcome.estimates;
        }
    }
    // With the payload the forearm would have m = 2.5 kg and m·r_x = 0.15 + 1.5·0.3 = 0.6 kg·m; the 13
    // parameters are over-parameterized, so the estimates move towards absorbing the load without having
    // to reach those values.
    println!("adaptive run, forearm estimates (bare arm: m = 1 kg, m·r_x = 0.15 kg·m):");
    for (t, m, mx) in adaptive_estimates {
        println!("  t = {t:.1} s: m = {m:.3} kg, m·r_x = {mx:.3} kg·m");
    }
    Ok(())
}
