//! Hostile input, each case as a regression test: absurd numbers that once gave wrong answers with exit 0,
//! endless inputs, repeated keys, errors without a line. The inputs live in `tests/data/hostile/` (the
//! fuzz corpus replays the same files); each test runs the `vdc` binary from the repository root, so the
//! expected one-line errors are exact.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const DUAL_ARM: &str = "robots/dual_arm_3link/robot.urdf";

/// Runs `vdc` from the repository root with `stdin` as its input.
fn vdc(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(args)
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the vdc binary runs");
    let mut input = child.stdin.take().expect("stdin is piped");
    let _ = input.write_all(stdin);
    drop(input);
    child.wait_with_output().expect("vdc finishes")
}

/// Exit status 2 and exactly `expected` as the one line on stderr.
fn assert_error(out: &Output, expected: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err, format!("error: {expected}\n"));
}

#[test]
fn a_huge_axis_is_the_unit_axis() {
    let model =
        vdc::graph::Model::from_urdf_file(root().join("tests/data/hostile/urdf/huge_axis.urdf"))
            .expect("loads");
    assert_eq!(model.joints()[0].axis, nalgebra::Vector3::z());
    // The joint carries its link's weight: gravity along -y gives a torque about z (m g r = 9.81 · 0.1).
    let state = r#"{"q":{"j1":0},"qd":{"j1":0},"qdd":{"j1":0}}"#;
    let out = vdc(
        &[
            "dynamics",
            "tests/data/hostile/urdf/huge_axis.urdf",
            "--gravity",
            "0,-9.81,0",
        ],
        state.as_bytes(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let tau = line["tau"]["j1"].as_f64().unwrap();
    assert!((tau - 0.981).abs() < 1e-12, "tau {tau}");
}

/// Descriptions whose every number is finite but whose derived quantities overflow.
const OVERFLOWING: [(&str, &str); 4] = [
    (
        "far_inertial_origin_fixed_child",
        "link 'tool' (welded to body 'a' by fixed joint 'tool_fix'): the merged mass centre is not finite ([inf, 0, 0]); the numbers given are too large",
    ),
    (
        "two_huge_masses",
        "link 'tool' (welded to body 'a' by fixed joint 'tool_fix'): the merged mass is not finite (inf kg); the numbers given are too large",
    ),
    (
        "far_mass_centre",
        "link 'a': its inertia about the link frame, I_c + m (|c|² 1 - c cᵀ), is not finite (mass 1 kg, mass centre [0, 1e200, 0]); the numbers given are too large",
    ),
    (
        "far_fixed_frames",
        "joint 'f2' <origin>: its frame's placement in body 'base' is not finite ([inf, 0, 0]); the numbers given are too large",
    ),
];

#[test]
fn overflowing_derived_quantities_are_errors_naming_the_element() {
    for (name, message) in OVERFLOWING {
        let file = format!("tests/data/hostile/urdf/{name}.urdf");
        for command in ["inspect", "dynamics"] {
            let out = vdc(&[command, &file], b"");
            assert_error(&out, &format!("{file}: {message}"));
        }
    }
}

#[test]
fn endless_inputs_end_with_a_clear_error() {
    if !Path::new("/dev/zero").exists() {
        return;
    }
    assert_error(
        &vdc(&["inspect", "/dev/zero"], b""),
        "/dev/zero: cannot read the file: the file is larger than 64 MiB (the limit of a URDF file)",
    );
    assert_error(
        &vdc(&["simulate", "/dev/zero", "--out", "unused"], b""),
        "/dev/zero: cannot read: the file is larger than 16 MiB (the limit of a scenario file)",
    );
    assert_error(
        &vdc(&["dynamics", DUAL_ARM, "--input", "/dev/zero"], b""),
        "/dev/zero: line 1: longer than 256 MiB (the limit of one input line)",
    );
}

#[test]
fn a_newline_free_stream_ends_with_a_clear_error() {
    // 300 MB of blanks without a newline, fed through a pipe in pieces: the reader stops at the limit.
    let mut child = Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(["dynamics", DUAL_ARM])
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the vdc binary runs");
    let mut input = child.stdin.take().expect("stdin is piped");
    let writer = std::thread::spawn(move || {
        let piece = vec![b' '; 1 << 20];
        for _ in 0..300 {
            if input.write_all(&piece).is_err() {
                return;
            }
        }
    });
    let out = child.wait_with_output().expect("vdc finishes");
    writer.join().unwrap();
    assert_error(
        &out,
        "<stdin>: line 1: longer than 256 MiB (the limit of one input line)",
    );
}

#[test]
fn repeated_keys_in_a_state_are_errors() {
    for (name, message) in [
        (
            "repeated_joint",
            "line 1: \"q\": joint 'left_joint1' is given more than once",
        ),
        (
            "repeated_q",
            "line 1: the key \"q\" is given more than once",
        ),
        (
            "overflowing_velocity",
            "line 2: the computed tau of joint 'left_joint1' is not finite (the state's values are too large)",
        ),
    ] {
        let file = format!("tests/data/hostile/jsonl/{name}.jsonl");
        let out = vdc(&["dynamics", DUAL_ARM, "--input", &file], b"");
        assert_error(&out, &format!("{file}: {message}"));
    }
}

#[test]
fn scenario_value_errors_name_the_line() {
    for (name, message) in [
        (
            "negative_lambda",
            "line 8: controller.lambda: -1 must be positive",
        ),
        (
            "dotted_joint_key",
            "line 6: joints.left.joint1: robot 'dual_arm_3link' has no movable joint named 'left.joint1'",
        ),
        (
            "bad_bounds",
            "line 6: adaptation: adaptation bounds: need 0 <= lower_fraction <= 1 <= upper_fraction (got lower 0.1, upper 0.5) so that the true parameters lie within the bounds",
        ),
    ] {
        let file = format!("tests/data/hostile/scenario/{name}.toml");
        let out = vdc(&["simulate", &file, "--out", "unused"], b"");
        assert_error(&out, &format!("{file}: {message}"));
    }
}

#[test]
fn help_that_cannot_be_written_is_an_error() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        return;
    };
    let out = Command::new(env!("CARGO_BIN_EXE_vdc"))
        .arg("--help")
        .stdout(full)
        .output()
        .expect("the vdc binary runs");
    assert_error(
        &out,
        "cannot write the help text to the standard output: No space left on device (os error 28)",
    );
}
