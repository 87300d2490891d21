//! The space robot: the paper's dual-arm robot on a free-floating base (`robots/dual_arm_3link/space.toml`)
//! tracks its joints while the base turns and drifts, with the momentum that the physics conserves kept by
//! the integration; a floating plant against motions known in closed form; a free-flying base whose
//! controller reproduces the inverse dynamics' base wrench on its desired motion, whose required velocity
//! has the derivative that finite differences give, and which holds or follows its pose in closed loop
//! (the paper's robot and the quad-arm torso); bad `[base]` tables named.

use std::path::{Path, PathBuf};

use serde_json::Value;
use vdc::dynamics::floating::{BaseState, FloatingWorkspace, floating_inverse_dynamics};
use vdc::dynamics::trajectory::{
    BasePoseTarget, BaseTrajectory, ExpressionTrajectory, JointTrajectory, RpyPoseTrajectory,
};
use vdc::dynamics::{
    BaseGains, BoundRule, ControllerSettings, JointGains, Plant, Robot, VdcController,
};
use vdc::graph::{Model, SpatialVector, Transform};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("space_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn vdc(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(args)
        .output()
        .expect("the vdc binary runs")
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

#[test]
fn the_space_robot_tracks_while_its_base_floats_and_momentum_is_kept() {
    let dir = scratch("paper");
    let scenario = root().join("robots/dual_arm_3link/space.toml");
    let run = vdc(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(0), "{stderr}");
    let s = summary(&dir);
    for (name, joint) in s["joints"].as_object().unwrap() {
        let tail = number(&joint["max_abs_error_tail"]);
        assert!(tail < 1e-3, "{name}: tail error {tail:.3e} rad");
    }
    let base = &s["base"];
    assert_eq!(base["mode"], "free-floating");
    // The arms' motion turns the 100 kg platform by a visible angle and moves its origin.
    let turned = number(&base["max_attitude_change_rad"]);
    assert!(turned > 1e-2, "the base turned by only {turned:.3e} rad");
    assert!(number(&base["max_position_drift_m"]) > 1e-3);
    // Zero gravity, no base wrench: the physics conserves both momenta; the number measures RK4.
    // Measured: 1.5e-14 over the 20 s (tail error 4.5e-4 rad, the base turning by 1.05 rad).
    let momentum = &base["momentum"];
    assert_eq!(momentum["balance"], "conserved", "{momentum}");
    assert_eq!(
        momentum["linear_impulse"],
        serde_json::json!([0.0, 0.0, 0.0])
    );
    let drift = number(&momentum["relative_drift"]);
    assert!(drift <= 1e-8, "momentum relative drift {drift:.3e}");
    // Nothing is free-flying: no base estimates.
    assert!(base.get("estimates").is_none(), "{base}");
    // The certificate with the base-acceleration estimate's error as a known input of every body:
    // measured worst residual 3.1e-13 (body right_link3), rounding (4.0e-5 when the bounds themselves
    // were integrated against the exact Δν), the estimate's energy 1.0e-4 J, nu_total 0.1692 -> 0.1468 J.
    let stability = &s["stability"];
    assert_eq!(stability["holds"], true, "{}", stability["verdict"]);
    let worst = number(&stability["worst_residual"]);
    assert!(worst < 1e-12, "worst residual {worst:.3e}");
    let estimate = number(&stability["base_estimate_energy"]);
    assert!(
        estimate.abs() > 1e-6,
        "the estimate's energy is {estimate:.3e} J"
    );
    // The base's state is in the CSV and its motion is drawn.
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with("base.wx [rad/s],base.wy [rad/s],base.wz [rad/s]"),
        "{header}"
    );
    let columns = header.split(',').count();
    assert!(csv.lines().skip(1).all(|l| l.split(',').count() == columns));
    assert!(dir.join("base_motion.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

const TWO_BODIES: &str = r#"<robot name="pair">
  <link name="base"><inertial><origin xyz="0.1 0 0"/><mass value="5"/><inertia ixx="0.2" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.4"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.3 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <joint name="hinge" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>"#;

fn pair() -> Robot {
    Robot::new(Model::from_urdf_str(TWO_BODIES, "<string>").unwrap())
        .with_gravity([0.0; 3])
        .unwrap()
}

/// With the joints at rest, no torque and no gravity, a base set moving without rotation carries the
/// whole robot along a straight line at constant speed: p(t) = p0 + R v t, attitude and joints unchanged.
#[test]
fn a_translating_floating_robot_moves_in_a_straight_line() {
    let start = BaseState {
        pose: Transform::from_xyz_rpy([1.0, -2.0, 0.5], [0.3, -0.2, 0.7]),
        velocity: SpatialVector::new(0.4, -0.1, 0.25, 0.0, 0.0, 0.0),
    };
    let mut plant = Plant::new(pair(), &[0.6], &[0.0])
        .unwrap()
        .with_floating_base(&start)
        .unwrap();
    for _ in 0..2000 {
        plant.advance(&[0.0], 1e-3, 2).unwrap();
    }
    let base = plant.base().unwrap();
    let expected = start.pose.translation
        + start.pose.rotation * nalgebra::Vector3::new(0.4, -0.1, 0.25) * 2.0;
    // Measured: 4.8e-13 m after 2 s and 4000 steps (rounding only: the motion has no curvature for RK4
    // to miss), the attitude 1.1e-16, the joint exactly.
    assert!((base.pose.translation - expected).norm() < 1e-11);
    assert!((base.pose.rotation - start.pose.rotation).abs().max() < 1e-12);
    assert!((plant.q()[0] - 0.6).abs() < 1e-12);
}

/// An internal torque spins the arm one way and the base the other: the total angular momentum about the
/// mass centre stays at its initial value (here zero) and so does the linear momentum.
#[test]
fn an_internal_torque_keeps_the_momentum() {
    let start = BaseState {
        pose: Transform::from_xyz_rpy([0.0; 3], [0.1, 0.2, 0.3]),
        velocity: SpatialVector::zeros(),
    };
    let mut plant = Plant::new(pair(), &[0.0], &[0.0])
        .unwrap()
        .with_floating_base(&start)
        .unwrap();
    let before = plant.momentum().unwrap();
    assert!(before.linear.norm() == 0.0 && before.angular.norm() == 0.0);
    let mut largest = 0.0f64;
    for k in 0..1000 {
        let torque = 2.0 * (k as f64 * 1e-2).sin();
        plant.advance(&[torque], 1e-3, 2).unwrap();
        let m = plant.momentum().unwrap();
        largest = largest.max(
            (m.linear.norm() / m.linear_scale.max(1e-300))
                .max(m.angular.norm() / m.angular_scale.max(1e-300)),
        );
    }
    let base = plant.base().unwrap();
    assert!(base.velocity.norm() > 1e-2, "the base must react");
    // Measured: 1.7e-12 relative to the bodies' own momenta, the base turning at 0.82 rad/s.
    assert!(largest < 1e-9, "relative momentum drift {largest:.3e}");
}

/// Each bad `[base]` table is one error line naming its key.
#[test]
fn bad_base_tables_name_the_key() {
    let dir = scratch("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let original =
        std::fs::read_to_string(root().join("robots/dual_arm_3link/space.toml")).unwrap();
    let robot = root().join("robots/dual_arm_3link/robot.urdf");
    let cases = [
        (
            "mode = \"free-floating\"",
            "mode = \"floating\"",
            "base.mode",
        ),
        (
            "mode = \"free-floating\"",
            "mode = \"free-floating\"\ndesired_position = [\"0\", \"0\", \"0\"]",
            "base.desired_position",
        ),
        (
            "mode = \"free-floating\"",
            "mode = \"fixed\"\nlambda = 5.0",
            "base.lambda",
        ),
        (
            "mode = \"free-floating\"",
            "mode = \"free-flying\"\ndesired_position = [\"0\", \"0\"]",
            "base.desired_position",
        ),
        (
            "mode = \"free-floating\"",
            "mode = \"free-flying\"\ndesired_rpy = [\"0\", \"sin(\", \"0\"]",
            "base.desired_rpy",
        ),
        (
            "mode = \"free-floating\"",
            "mode = \"free-flying\"\ndesired_rpy = [\"0\", \"sqrt(t)\", \"0\"]",
            "base.desired_rpy",
        ),
        (
            "mode = \"free-floating\"",
            "mode = \"free-flying\"\nlambda = -1.0",
            "base.lambda",
        ),
        (
            "mode = \"free-floating\"",
            "mode = \"free-flying\"\nk_body = [1.0, 2.0]",
            "base.k_body",
        ),
        ("rpy = [0.0, 0.0, 0.0]", "rpy = [0.0, 0.0]", "base.rpy"),
        (
            "rpy = [0.0, 0.0, 0.0]",
            "quaternion = [0.0, 0.0, 0.5, 0.5]",
            "base.quaternion",
        ),
        (
            "rpy = [0.0, 0.0, 0.0]",
            "rpy = [0.0, 0.0, 0.0]\nquaternion = [0.0, 0.0, 0.0, 1.0]",
            "base.quaternion",
        ),
        (
            "velocity = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
            "velocity = [0.0, 0.0, 0.0, 0.0, 0.0]",
            "base.velocity",
        ),
        (
            "position = [0.0, 0.0, 0.0]",
            "positon = [0.0, 0.0, 0.0]",
            "positon",
        ),
        (
            "mode = \"free-floating\"",
            "mode = \"fixed\"",
            "base.position",
        ),
    ];
    for (from, to, key) in cases {
        assert!(original.contains(from), "{from}");
        let text = original.replace(from, to).replace(
            "robot = \"robot.urdf\"",
            &format!("robot = {:?}", robot.display().to_string()),
        );
        let path = dir.join("bad.toml");
        std::fs::write(&path, text).unwrap();
        let run = vdc(&[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{to}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{to}: {stderr}");
        assert!(stderr.contains(key), "{to}: expected '{key}' in {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn expr(text: &str) -> Box<dyn JointTrajectory> {
    Box::new(ExpressionTrajectory::parse(text).unwrap())
}

/// A base path that moves and turns on every axis.
fn base_path(offset: f64) -> RpyPoseTrajectory {
    RpyPoseTrajectory::new(
        [
            expr("0.3 * sin(t)"),
            expr("0.1 * t * t"),
            expr("-0.2 * cos(0.5 * t)"),
        ],
        [
            expr(&format!("{offset} + 0.2 * sin(0.7 * t)")),
            expr("0.1 + 0.3 * t"),
            expr(&format!("0.4 * cos(t) - {offset}")),
        ],
    )
}

/// The base state on a pose path: `V = [Rᵀ ṗ; Rᵀ ω]` (base frame, linear first).
fn state_on(target: &BasePoseTarget) -> BaseState {
    let rt = target.rotation.transpose();
    let (v, w) = (rt * target.velocity, rt * target.angular_velocity);
    BaseState {
        pose: Transform::new(target.rotation, target.position),
        velocity: SpatialVector::new(v.x, v.y, v.z, w.x, w.y, w.z),
    }
}

fn flying_controller(robot: &Robot, hinge: &str, lambda: f64) -> VdcController {
    let settings = ControllerSettings {
        bounds: BoundRule {
            initial_fraction: 1.0,
            ..BoundRule::default()
        },
        adaptive: false,
        ..ControllerSettings::uniform(1, JointGains::default())
    };
    let mut controller = VdcController::new(robot.clone(), settings, vec![expr(hinge)]).unwrap();
    let gains = BaseGains {
        lambda,
        k_body: [100.0; 6],
        rho: vec![1.0; 13],
    };
    controller
        .set_free_flying(Box::new(base_path(0.0)), gains)
        .unwrap();
    controller
}

/// Oracle: the floating-base inverse dynamics (Newton–Euler from the base's motion, its acceleration by
/// central differences of the path). On its desired motion with the true parameters, the required
/// velocities are the actual ones everywhere, so the base wrench command is the wrench that makes the
/// robot move so, gravity included.
#[test]
fn on_its_desired_motion_the_free_flying_base_wrench_is_the_inverse_dynamics_one() {
    let robot = Robot::new(Model::from_urdf_str(TWO_BODIES, "<string>").unwrap());
    let hinge = "0.5 * sin(2 * t)";
    let mut controller = flying_controller(&robot, hinge, 5.0);
    let path = base_path(0.0);
    let (t, h) = (0.7, 1e-5);
    let state = state_on(&path.evaluate(t));
    let acceleration = (state_on(&path.evaluate(t + h)).velocity
        - state_on(&path.evaluate(t - h)).velocity)
        / (2.0 * h);
    let joint = ExpressionTrajectory::parse(hinge).unwrap().evaluate(t);
    // The acceleration reading is not used by a free-flying base: give a wrong one.
    let reading = SpatialVector::from_element(7.0);
    controller.set_base_motion(&state, &reading).unwrap();
    let mut tau = [0.0];
    controller
        .step(t, &[joint.position], &[joint.velocity], &mut tau)
        .unwrap();
    let control = *controller.base_control().unwrap();
    assert!(control.position_error.norm() < 1e-15, "{control:?}");
    assert!(control.angle_error < 1e-7, "{control:?}");
    let mut ws = FloatingWorkspace::new(&robot);
    let (mut expected, mut tau_id) = (SpatialVector::zeros(), [0.0]);
    floating_inverse_dynamics(
        &robot,
        &mut ws,
        &state,
        &acceleration,
        &[joint.position],
        &[joint.velocity],
        &[joint.acceleration],
        &mut expected,
        &mut tau_id,
    )
    .unwrap();
    let wrench = controller.base_wrench().unwrap();
    let error = (wrench - expected).norm() / expected.norm();
    eprintln!("base wrench: relative error {error:.3e}");
    // Measured: 1.4e-12 relative (the differences' truncation and round-off at h = 1e-5).
    assert!(error < 5e-12, "{wrench:?} vs {expected:?}: {error:.3e}");
}

/// Oracle: central differences of `^{B_0}V_r` over three control steps, with the base away from its
/// desired pose (0.5 rad about two axes, metres off) and moving on a path of its own.
#[test]
fn the_free_flying_required_velocity_has_the_exact_derivative() {
    let robot = Robot::new(Model::from_urdf_str(TWO_BODIES, "<string>").unwrap());
    let hinge = "0.5 * sin(2 * t)";
    let mut controller = flying_controller(&robot, hinge, 3.0);
    let actual = RpyPoseTrajectory::new(
        [expr("1 + 0.2 * t"), expr("-0.5"), expr("0.3 * sin(2 * t)")],
        [expr("0.5"), expr("0.3 * cos(t)"), expr("-0.2 + 0.5 * t")],
    );
    let (t, h) = (1.1, 1e-5);
    let joint = ExpressionTrajectory::parse(hinge).unwrap();
    let mut samples = Vec::new();
    for time in [t - h, t, t + h] {
        let state = state_on(&actual.evaluate(time));
        controller
            .set_base_motion(&state, &SpatialVector::zeros())
            .unwrap();
        let d = joint.evaluate(time);
        let mut tau = [0.0];
        controller
            .step(time, &[d.position + 0.1], &[d.velocity], &mut tau)
            .unwrap();
        samples.push(*controller.base_control().unwrap());
    }
    let angle = samples[1].angle_error;
    assert!(angle > 0.3, "the attitude error is {angle}");
    let differences = (samples[2].velocity_r - samples[0].velocity_r) / (2.0 * h);
    let error = (differences - samples[1].acceleration_r).norm();
    let scale = samples[1].acceleration_r.norm();
    eprintln!("d/dt V_r: error {:.3e} relative", error / scale);
    // Measured: 2.8e-11 relative (the differences' round-off at h = 1e-5).
    assert!(
        error < 1e-10 * scale,
        "{differences:?} vs {:?}",
        samples[1].acceleration_r
    );
}

fn run_scenario(name: &str, scenario: &Path) -> Value {
    let dir = scratch(name);
    let run = vdc(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(0), "{stderr}");
    let s = summary(&dir);
    eprintln!("{name}: {}", s["base"]);
    eprintln!("{name}: {}", s["stability"]);
    // The base is a subsystem of the certificate like every body (its own ν and the root cuts' flows).
    assert_eq!(
        s["stability"]["holds"], true,
        "{}",
        s["stability"]["verdict"]
    );
    for (joint, stats) in s["joints"].as_object().unwrap() {
        eprintln!("{name}: {joint} tail {}", stats["max_abs_error_tail"]);
    }
    assert!(dir.join("base_motion.svg").exists());
    // The base's estimates are drawn like the bodies'.
    assert!(dir.join("parameters_base.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
    s
}

/// A free-flying base's estimates in `summary.json`, addressed by the root link's URDF name: one entry
/// per parameter of the parameterization, each adapted (its final value not its initial one) within its
/// bounds; the mass and the first moment with the URDF's values as the nominal ones and starting from
/// `fraction` of them. Returns the mass's `(initial, final, URDF)`.
fn check_base_estimates(s: &Value, urdf: &Path, fraction: f64) -> (f64, f64, f64) {
    let model = Model::from_urdf_file(urdf).unwrap();
    let root = &model.bodies()[0];
    let (mass, com) = (root.inertial.mass, root.inertial.com);
    let estimates = s["base"]["estimates"][root.name.as_str()]
        .as_object()
        .unwrap_or_else(|| panic!("no estimates for '{}': {}", root.name, s["base"]));
    assert_eq!(estimates.len(), 13, "{estimates:?}");
    for (name, e) in estimates {
        let (initial, last) = (number(&e["initial"]), number(&e["final"]));
        assert!(last != initial, "{name}: not adapted, {e}");
        assert!(
            number(&e["lower"]) <= last && last <= number(&e["upper"]),
            "{name}: {e}"
        );
    }
    let truths = [
        ("m", mass),
        ("m*rx", mass * com.x),
        ("m*ry", mass * com.y),
        ("m*rz", mass * com.z),
    ];
    for (name, truth) in truths {
        let e = &estimates[name];
        let (nominal, initial) = (number(&e["nominal"]), number(&e["initial"]));
        assert!((nominal - truth).abs() <= 1e-12 * mass, "{name}: {e}");
        assert!(
            (initial - fraction * truth).abs() <= 1e-12 * mass,
            "{name}: {e}"
        );
    }
    let m = &estimates["m"];
    (number(&m["initial"]), number(&m["final"]), mass)
}

fn tail_errors(s: &Value) -> (f64, f64, f64) {
    let joints = s["joints"]
        .as_object()
        .unwrap()
        .values()
        .map(|j| number(&j["max_abs_error_tail"]))
        .fold(0.0f64, f64::max);
    let base = &s["base"];
    assert_eq!(base["mode"], "free-flying");
    (
        joints,
        number(&base["max_position_error_tail_m"]),
        number(&base["max_orientation_error_tail_rad"]),
    )
}

/// The paper's dual arm, free-flying: the base follows a small planar motion (x, y and yaw) while the
/// arms track the paper's trajectories.
#[test]
fn the_free_flying_paper_robot_follows_its_base_motion_while_the_arms_track() {
    let dir = scratch("flying_paper_input");
    std::fs::create_dir_all(&dir).unwrap();
    let original =
        std::fs::read_to_string(root().join("robots/dual_arm_3link/space.toml")).unwrap();
    let robot = root().join("robots/dual_arm_3link/robot.urdf");
    let text = original
        .replace(
            "mode = \"free-floating\"",
            "mode = \"free-flying\"\ndesired_position = [\"0.05 * (1 - cos(2 * pi * t / 10))\", \"0.02 * (1 - cos(2 * pi * t / 5))\", \"0\"]\ndesired_rpy = [\"0\", \"0\", \"0.1 * (1 - cos(2 * pi * t / 10))\"]",
        )
        .replace(
            "robot = \"robot.urdf\"",
            &format!("robot = {:?}", robot.display().to_string()),
        );
    let path = dir.join("flying.toml");
    std::fs::write(&path, text).unwrap();
    let s = run_scenario("flying_paper", &path);
    let (joints, position, orientation) = tail_errors(&s);
    // Measured: joints 5.3e-4 rad (left_joint1), base 1.5e-4 m and 3.0e-4 rad over the second half.
    assert!(joints < 1e-3, "joint tail error {joints:.3e} rad");
    assert!(
        position < 4.5e-4,
        "base position tail error {position:.3e} m"
    );
    assert!(
        orientation < 9e-4,
        "base attitude tail error {orientation:.3e} rad"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The quad-arm torso, free-flying: holding its pose while the four arms move, and following a small
/// base motion.
#[test]
fn the_free_flying_quad_arm_torso_holds_and_follows_its_pose_while_the_arms_track() {
    // Measured over the second half: holding, joints 8.2e-4 rad, base 4.7e-5 m and 1.1e-4 rad (its
    // attitude never more than 2.3e-4 rad from the start); following, joints 9.4e-4 rad, base 6.4e-5 m
    // and 1.7e-4 rad, the base turning by up to 0.219 rad (0.2 about z and 0.1 about x at once).
    let hold = (
        "flying_quad_hold",
        "free_flying.toml",
        [1.5e-4, 3.5e-4],
        [0.0, 7e-4],
    );
    let motion = (
        "flying_quad_motion",
        "free_flying_motion.toml",
        [2e-4, 5e-4],
        [0.2, 0.23],
    );
    for (name, file, [position_limit, orientation_limit], turn) in [hold, motion] {
        let s = run_scenario(name, &root().join("robots/quad_arm_torso").join(file));
        if name == "flying_quad_hold" {
            // The torso's estimates start from half the URDF's (`initial_fraction = 0.5`) and the mass
            // moves toward the URDF's 30 kg. Measured: 15 -> 15.000018 kg; the base hardly moves (its
            // pose error is 1e-4), so its regressor, and its adaptation, stay small.
            let urdf = root().join("robots/quad_arm_torso/robot.urdf");
            let (initial, last, truth) = check_base_estimates(&s, &urdf, 0.5);
            eprintln!("{name}: torso mass {initial} -> {last} kg (URDF {truth} kg)");
            assert!(
                initial < last && last < truth,
                "{name}: the torso mass went from {initial} to {last} kg, the URDF's is {truth} kg"
            );
            // The thrusters change the momentum (measured: by 4.5 kg·m/s and 6.1 kg·m²/s, 0.89 and 1.04
            // of the bodies' own momenta): what is measured is its balance against their impulse.
            // Measured: 5.7e-14 relative drift over the 20 s.
            let momentum = &s["base"]["momentum"];
            assert_eq!(momentum["balance"], "impulse", "{momentum}");
            let change = number(&momentum["linear_change"]) / number(&momentum["scale"]["linear"]);
            assert!(
                change > 0.3,
                "the momentum changed by {change:.3e} of its scale"
            );
            let drift = number(&momentum["relative_drift"]);
            assert!(drift < 2e-13, "momentum balance relative drift {drift:.3e}");
        }
        let (joints, position, orientation) = tail_errors(&s);
        assert!(joints < 1e-3, "{name}: joint tail error {joints:.3e} rad");
        assert!(
            position < position_limit,
            "{name}: base position tail error {position:.3e} m"
        );
        assert!(
            orientation < orientation_limit,
            "{name}: base attitude tail error {orientation:.3e} rad"
        );
        let turned = number(&s["base"]["max_attitude_change_rad"]);
        assert!(
            (turn[0]..turn[1]).contains(&turned),
            "{name}: the base turned by {turned:.3e} rad"
        );
    }
}

/// The certificate counts a free-flying base as a subsystem: its true parameters are part of the
/// theorem's assumption, checked against its adaptation bounds and named by its link.
#[test]
fn the_certificate_checks_a_free_flying_base_s_parameters() {
    let robot = Robot::new(Model::from_urdf_str(TWO_BODIES, "<string>").unwrap());
    let heavy = TWO_BODIES.replace("<mass value=\"5\"/>", "<mass value=\"500\"/>");
    let truth = Robot::new(Model::from_urdf_str(&heavy, "<string>").unwrap());
    let controller = flying_controller(&robot, "0.5 * sin(2 * t)", 5.0);
    let fine = vdc::dynamics::StabilityMonitor::new(&controller, &robot).report();
    assert!(fine.theta_in_bounds, "{:?}", fine.first_parameter_outside);
    // 500 kg against bounds [0.1, 10] × 5 kg.
    let report = vdc::dynamics::StabilityMonitor::new(&controller, &truth).report();
    let outside = report
        .first_parameter_outside
        .expect("the base's mass is outside");
    assert_eq!(outside.name, "body base (free-flying base): m");
    assert_eq!(outside.value, 500.0);
}
