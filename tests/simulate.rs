//! `vdc simulate` end to end: the paper's scenario meets its targets and writes every output; the
//! four-arm spatial robot tracks with the same binary; bad scenarios exit with status 2 and one line that
//! names the key.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vdc-simulate-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn vdc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(args)
        .output()
        .expect("the vdc binary runs")
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn paper_scenario_meets_its_targets_and_writes_every_output() {
    let out = scratch("paper");
    let scenario = root().join("robots/dual_arm_3link/scenario.toml");
    let run = vdc(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let s = summary(&out);
    assert_eq!(s["steps"], 20001);
    assert_eq!(s["duration"], 20.0);
    let joints = s["joints"].as_object().unwrap();
    assert_eq!(joints.len(), 6);
    for (name, stats) in joints {
        let tail = stats["max_abs_error_tail"].as_f64().unwrap();
        assert!(tail < 1e-3, "{name}: tail error {tail}");
        assert!(stats["max_abs_torque"].as_f64().unwrap() > 0.0);
    }
    let stability = &s["stability"];
    let increase = stability["max_step_increase"].as_f64().unwrap();
    assert!(increase <= 1e-3, "max_step_increase {increase}");
    assert!(stability["nu_final"].as_f64().unwrap() < stability["nu_initial"].as_f64().unwrap());
    assert!(stability["max_cut_mismatch"].as_f64().unwrap() < 1e-9);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t [s],left_joint1.q [rad],left_joint1.q_d [rad],left_joint1.error [rad],left_joint1.qd [rad/s],left_joint1.tau [N·m]"));
    assert_eq!(csv.lines().count(), 20002);
    for stem in [
        "tracking_left",
        "tracking_right",
        "errors_left",
        "errors_right",
        "parameters_left",
        "parameters_right",
        "end_effector_paths",
    ] {
        for ext in ["png", "svg"] {
            let f = out.join(format!("{stem}.{ext}"));
            assert!(
                std::fs::metadata(&f)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{f:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn four_spatial_arms_track_with_the_same_binary() {
    let out = scratch("quad");
    let scenario = root().join("robots/quad_arm_torso/scenario.toml");
    let run = vdc(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let s = summary(&out);
    let joints = s["joints"].as_object().unwrap();
    assert_eq!(joints.len(), 28);
    for (name, stats) in joints {
        let tail = stats["max_abs_error_tail"].as_f64().unwrap();
        assert!(tail < 1e-2, "{name}: tail error {tail}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// A scenario that is the paper's with `edit` applied, written next to a copy of the robot.
fn broken(dir: &Path, name: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let original =
        std::fs::read_to_string(root().join("robots/dual_arm_3link/scenario.toml")).unwrap();
    let robot = root().join("robots/dual_arm_3link/robot.urdf");
    let edited = edit(&original);
    assert_ne!(
        edited, original,
        "{name}: the edit must change the scenario"
    );
    let text = edited.replace(
        "robot = \"robot.urdf\"",
        &format!("robot = {:?}", robot.display().to_string()),
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// Turns the paper's scenario text into a broken one.
type Edit = Box<dyn Fn(&str) -> String>;

#[test]
fn bad_scenarios_name_the_key() {
    let dir = scratch("bad");
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "unknown_key",
            Box::new(|s| format!("{s}\nspeed = 3\n")),
            "speed",
        ),
        (
            "unknown_section_key",
            Box::new(|s| s.replace("lambda = 10.0", "lambda = 10.0\nlamda = 3")),
            "lamda",
        ),
        (
            "unknown_joint",
            Box::new(|s| format!("{s}\n[joints.left_joint9]\ndesired = \"0\"\n")),
            "left_joint9",
        ),
        (
            "bad_expression",
            Box::new(|s| s.replace("desired = \"0\"", "desired = \"sin(t\"")),
            "joints.left_joint2.desired",
        ),
        (
            "unknown_variable",
            Box::new(|s| s.replace("desired = \"0\"", "desired = \"x + 1\"")),
            "joints.left_joint2.desired",
        ),
        (
            "negative_duration",
            Box::new(|s| s.replace("duration = 20.0", "duration = -1.0")),
            "duration",
        ),
        (
            "zero_rate",
            Box::new(|s| s.replace("control_rate = 1000.0", "control_rate = 0.0")),
            "control_rate",
        ),
        (
            "short_gain_list",
            Box::new(|s| s.replace("k_body = 50.0", "k_body = [1.0, 2.0]")),
            "controller.k_body",
        ),
        (
            "negative_gain",
            Box::new(|s| s.replace("k_joint = 20.0", "k_joint = -5.0")),
            "controller.k_joint",
        ),
        (
            "bounds_exclude_truth",
            Box::new(|s| s.replace("lower_fraction = 0.1", "lower_fraction = 1.5")),
            "adaptation",
        ),
        (
            "gravity_of_two",
            Box::new(|s| s.replace("gravity = [0.0, 0.0, 0.0]", "gravity = [0.0, 0.0]")),
            "gravity",
        ),
        (
            "negative_rotor_inertia",
            Box::new(|s| s.replace("rotor_inertia = 2.0", "rotor_inertia = -2.0")),
            "actuators.rotor_inertia",
        ),
        (
            "wrong_type",
            Box::new(|s| s.replace("duration = 20.0", "duration = \"long\"")),
            "duration",
        ),
        (
            "missing_robot",
            Box::new(|s| s.replace("robot = \"robot.urdf\"", "robot = \"nowhere.urdf\"")),
            "nowhere.urdf",
        ),
        (
            "short_rho_weights",
            Box::new(|s| {
                s.replace(
                    "rho_joint = 500.0",
                    "rho_joint = 500.0\nrho_body_weights = [1.0, 2.0]",
                )
            }),
            "adaptation.rho_body_weights",
        ),
        (
            "unknown_parameterization",
            Box::new(|s| s.replace("\"zhu13\"", "\"zhu12\"")),
            "controller.parameterization",
        ),
    ];
    for (name, edit, key) in cases {
        let path = broken(&dir, name, edit);
        let run = vdc(&[
            "simulate",
            path.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{name}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
        assert!(
            stderr.contains(key),
            "{name}: expected '{key}' in: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gains_beyond_the_sampled_loop_limit_are_flagged_and_divergence_is_reported() {
    let dir = scratch("gains");
    let path = broken(&dir, "stiff", |s| {
        s.replace("k_body = 50.0", "k_body = 20000.0")
            .replace("duration = 20.0", "duration = 2.0")
    });
    let run = vdc(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
        "--no-plots",
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 2, "{stderr}");
    assert!(
        lines[0].starts_with("warning:") && lines[0].contains("times the control rate"),
        "{stderr}"
    );
    assert!(
        lines[1].starts_with("error:") && lines[1].contains("diverged"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
