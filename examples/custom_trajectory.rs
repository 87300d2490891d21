//! Desired trajectories of one's own: a closure (a minimum-jerk move), a sampled table (a cubic spline
//! through waypoints, as a planner or a recording gives them), and a type implementing `JointTrajectory`
//! (a frequency sweep). A three-joint arm tracks one of each under adaptive VDC.

use std::f64::consts::PI;

use vdc::prelude::*;

/// A sine sweep whose frequency rises linearly from `f0` to `f1` Hz over `duration` s: a custom type only
/// has to give position, velocity and acceleration at `t`, without allocating.
#[derive(Debug)]
struct Chirp {
    amplitude: f64,
    f0: f64,
    f1: f64,
    duration: f64,
}

impl JointTrajectory for Chirp {
    fn evaluate(&self, t: f64) -> DesiredState {
        let k = (self.f1 - self.f0) / self.duration;
        // Phase φ(t) = 2π (f0 t + k t²/2); q = A sin φ.
        let phase = 2.0 * PI * (self.f0 * t + 0.5 * k * t * t);
        let rate = 2.0 * PI * (self.f0 + k * t);
        let (s, c) = phase.sin_cos();
        DesiredState {
            position: self.amplitude * s,
            velocity: self.amplitude * rate * c,
            acceleration: self.amplitude * (2.0 * PI * k * c - rate * rate * s),
        }
    }
}

/// A minimum-jerk move from `from` to `to` between `start` and `start + length`, as a closure.
fn minimum_jerk(from: f64, to: f64, start: f64, length: f64) -> impl JointTrajectory {
    ClosureTrajectory::new(move |t: f64| {
        let s = ((t - start) / length).clamp(0.0, 1.0);
        let d = to - from;
        DesiredState {
            position: from + d * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)),
            velocity: d * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / length,
            acceleration: d * (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3))
                / (length * length),
        }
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
    let chirp = Chirp {
        amplitude: 0.3,
        f0: 0.2,
        f1: 1.0,
        duration: 2.0,
    };
    let reach = minimum_jerk(0.0, 0.8, 0.2, 1.2);
    let waypoints = SampledTrajectory::new(&[0.0, 0.5, 1.0, 1.5, 2.0], &[0.4, 0.6, 0.9, 0.7, 0.5])?;
    println!(
        "{:>5} | {:>26} | {:>26} | {:>26}",
        "t [s]", "chirp: q, qd, qdd", "minimum jerk: q, qd, qdd", "spline: q, qd, qdd"
    );
    for t in [0.0, 0.5, 0.8, 1.4, 2.0] {
        let row = [chirp.evaluate(t), reach.evaluate(t), waypoints.evaluate(t)].map(|d| {
            format!(
                "{:8.4} {:8.4} {:8.4}",
                d.position, d.velocity, d.acceleration
            )
        });
        println!("{t:>5.2} | {} | {} | {}", row[0], row[1], row[2]);
    }

    // A three-joint arm under gravity: waist about z, shoulder and elbow about y.
    let model = RobotBuilder::new("three_joint_arm")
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
        .build()?;
    let robot = Robot::new(model).with_actuators(Actuator::with_armature(0.02))?;
    let start = [
        chirp.evaluate(0.0),
        reach.evaluate(0.0),
        waypoints.evaluate(0.0),
    ];
    let desired: Vec<(&str, Box<dyn JointTrajectory>)> = vec![
        ("waist", Box::new(chirp)),
        ("shoulder", Box::new(reach)),
        ("elbow", Box::new(waypoints)),
    ];

    let gains = JointGains {
        lambda: 10.0,
        k_joint: 5.0,
        rho_body: 10.0,
        rho_joint: 10.0,
        ..JointGains::default()
    };
    let mut settings = ControllerSettings::with_body_bandwidth(&robot, gains, 20.0)?;
    settings.bounds = BoundRule {
        initial_fraction: 0.5,
        lower_fraction: 0.1,
        upper_fraction: 10.0,
    };
    let mut controller = VdcController::with_named_trajectories(robot.clone(), settings, desired)?;
    let q0 = start.map(|d| d.position);
    let qd0 = start.map(|d| d.velocity);
    let mut plant = Plant::new(robot.clone(), &q0, &qd0)?;

    // The observer sees every control step: here it keeps the largest error of each joint after 0.5 s.
    let mut worst = [0.0f64; 3];
    let run = SimulationSettings {
        duration: 2.0,
        ..SimulationSettings::default()
    };
    simulate(&mut plant, &mut controller, &run, &mut |step| {
        if step.time >= 0.5 {
            for (w, (d, q)) in worst.iter_mut().zip(step.desired.iter().zip(step.q)) {
                *w = w.max((d.position - q).abs());
            }
        }
    })?;
    for (name, w) in robot.model().joint_names().zip(worst) {
        println!("{name:<9} largest tracking error after 0.5 s: {w:.2e} rad");
    }
    Ok(())
}
