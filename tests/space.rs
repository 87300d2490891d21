//! The space robot: the paper's dual-arm robot on a free-floating base (`robots/dual_arm_3link/space.toml`)
//! tracks its joints while the base turns and drifts, with the momentum that the physics conserves kept by
//! the integration; a floating plant against motions known in closed form; bad `[base]` tables named.

use std::path::{Path, PathBuf};

use serde_json::Value;
use vdc::dynamics::floating::BaseState;
use vdc::dynamics::{Plant, Robot};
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
    // Measured: 1.1e-14 over the 20 s (tail error 4.5e-4 rad, the base turning by 1.05 rad).
    let drift = number(&base["momentum"]["relative_drift"]);
    assert!(drift <= 1e-8, "momentum relative drift {drift:.3e}");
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
            "mode = \"free-flying\"",
            "base.mode",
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
