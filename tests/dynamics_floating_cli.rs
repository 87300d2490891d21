//! `vdc dynamics --base floating` through the command line: every sample of every floating-base
//! reference file (free-flyer root, `base` = `floating`) to |error| ≤ 1e-9 · (1 + |value|), the base
//! wrench and acceleration included, and one clear error line for each bad `"base"` object.

mod common;

use std::path::{Path, PathBuf};

use common::vdc;
use serde_json::{Value, json};

const TOLERANCE: f64 = 1e-9;
const ROOT: &str = "root_joint";

fn reference_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference")
}

fn vdc_lines(args: &[&str], stdin: &str) -> Vec<Value> {
    let out = vdc(args, stdin);
    assert_eq!(
        out.status.code(),
        Some(0),
        "vdc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The reference files with a floating base, with their URDF paths.
fn floating_references() -> Vec<(String, Value, String)> {
    let mut paths: Vec<_> = std::fs::read_dir(reference_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    paths.sort();
    let mut out = Vec::new();
    for path in paths {
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace("NaN", "null");
        let data: Value = serde_json::from_str(&text).unwrap();
        if data["base"] != "floating" {
            continue;
        }
        let urdf = reference_dir().join(data["urdf"].as_str().unwrap());
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        out.push((name, data, urdf.to_str().unwrap().to_string()));
    }
    assert!(out.len() >= 2, "expected the floating-base references");
    out
}

/// The sample's joint map without the root.
fn joints_of(map: &Value) -> Value {
    let mut joints = map.as_object().unwrap().clone();
    joints.remove(ROOT);
    Value::Object(joints)
}

fn close(what: &str, ours: &Value, theirs: &Value) {
    let (ours, theirs) = (ours.as_f64().unwrap(), theirs.as_f64().unwrap());
    let err = (ours - theirs).abs();
    assert!(
        err <= TOLERANCE * (1.0 + theirs.abs()),
        "{what}: ours {ours:.15e}, reference {theirs:.15e}, error {err:.3e}"
    );
}

fn close_six(what: &str, ours: &Value, theirs: &Value) {
    for i in 0..6 {
        close(&format!("{what}[{i}]"), &ours[i], &theirs[i]);
    }
}

fn close_joints(what: &str, ours: &Value, theirs: &Value) {
    let ours = ours.as_object().unwrap();
    assert_eq!(ours.len() + 1, theirs.as_object().unwrap().len(), "{what}");
    for (name, value) in ours {
        close(&format!("{what}[{name}]"), value, &theirs[name]);
    }
}

#[test]
fn floating_dynamics_matches_every_floating_reference() {
    for (file, data, urdf) in floating_references() {
        let samples = data["samples"].as_array().unwrap();
        let mut inverse = String::new();
        let mut forward = String::new();
        for sample in samples {
            let pose = &sample["q"][ROOT];
            let velocity = &sample["v"][ROOT];
            let line = json!({"q": joints_of(&sample["q"]), "qd": joints_of(&sample["v"]),
                "qdd": joints_of(&sample["a"]),
                "base": {"pose": pose, "velocity": velocity, "acceleration": sample["a"][ROOT]}});
            inverse.push_str(&format!("{line}\n"));
            let line = json!({"q": joints_of(&sample["q"]), "qd": joints_of(&sample["v"]),
                "tau": joints_of(&sample["tau_in"]),
                "base": {"pose": pose, "velocity": velocity, "wrench": sample["tau_in"][ROOT]}});
            forward.push_str(&format!("{line}\n"));
        }
        // Gravity on, no armature: the reference's `tau`. No gravity, armature 0.5 on every joint and none
        // on the base: its `ddq`.
        let base = ["--base", "floating"];
        let inverse_out = vdc_lines(&["dynamics", &urdf, base[0], base[1]], &inverse);
        let forward_args = ["dynamics", &urdf, base[0], base[1], "--gravity", "0,0,0"];
        let forward_out = vdc_lines(
            &[&forward_args[..], &["--armature", "0.5"]].concat(),
            &forward,
        );
        assert_eq!(inverse_out.len(), samples.len());
        assert_eq!(forward_out.len(), samples.len());
        for (s, sample) in samples.iter().enumerate() {
            let what = format!("{file} sample {s}");
            let out = &inverse_out[s];
            close_joints(&format!("{what} tau"), &out["tau"], &sample["tau"]);
            close_six(
                &format!("{what} base wrench"),
                &out["base"]["wrench"],
                &sample["tau"][ROOT],
            );
            for (name, pose) in sample["frames"].as_object().unwrap() {
                let ours = &out["links"][name];
                for i in 0..3 {
                    close(
                        &format!("{what} {name} p[{i}]"),
                        &ours["p"][i],
                        &pose["p"][i],
                    );
                    for k in 0..3 {
                        let r = format!("{what} {name} R[{i}][{k}]");
                        close(&r, &ours["R"][i][k], &pose["R"][i][k]);
                    }
                }
            }
            if sample["ddq"][ROOT][0].is_null() {
                continue;
            }
            let out = &forward_out[s];
            close_joints(&format!("{what} qdd"), &out["qdd"], &sample["ddq"]);
            let acceleration = &out["base"]["acceleration"];
            close_six(
                &format!("{what} base acceleration"),
                acceleration,
                &sample["ddq"][ROOT],
            );
        }
    }
}

/// A floating base with no wrench and at rest under zero gravity and zero joint torque stays at rest:
/// the omitted `wrench` is zero.
#[test]
fn the_base_wrench_defaults_to_zero() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/dual_arm_3link/robot.urdf");
    let zeros = "[0, 0, 0, 0, 0, 0]";
    let line = format!(
        r#"{{"q": {zeros}, "qd": {zeros}, "tau": {zeros}, "base": {{"pose": [1, 2, 3, 0, 0, 0, 1], "velocity": {zeros}}}}}"#
    );
    let args = [
        "dynamics",
        urdf.to_str().unwrap(),
        "--base",
        "floating",
        "--gravity",
        "0,0,0",
    ];
    let out = vdc_lines(&args, &format!("{line}\n"));
    assert_eq!(
        out[0]["base"]["acceleration"],
        json!([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    );
    // The links follow the base: the left tool, 1.5 m out along x at y = 0.25, shifted by (1, 2, 3).
    assert_eq!(out[0]["links"]["left_tool"]["p"], json!([2.5, 2.25, 3.0]));
}

#[test]
fn bad_base_objects_are_one_error_line_naming_the_key() {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/dual_arm_3link/robot.urdf");
    let urdf = urdf.to_str().unwrap();
    let zeros = "[0, 0, 0, 0, 0, 0]";
    let state = format!(r#""q": {zeros}, "qd": {zeros}, "qdd": {zeros}"#);
    let rest = format!(r#""velocity": {zeros}, "acceleration": {zeros}"#);
    let cases = [
        (format!(r#"{{{state}}}"#), true, "missing key \"base\""),
        (
            format!(r#"{{{state}, "base": {{"pose": [0, 0, 0, 0, 0, 0, 1], {rest}}}}}"#),
            false,
            "the key \"base\" needs `--base floating`",
        ),
        (
            format!(r#"{{{state}, "base": {{"pose": [0, 0, 0, 0, 0, 0.5, 0.5], {rest}}}}}"#),
            true,
            "\"base.pose\": the quaternion [qx, qy, qz, qw] = [0, 0, 0.5, 0.5] has norm",
        ),
        (
            format!(r#"{{{state}, "base": {{"pose": [0, 0, 0, 1], {rest}}}}}"#),
            true,
            "\"base.pose\": expected an array of 7 finite numbers, found [0,0,0,1]",
        ),
        (
            format!(r#"{{{state}, "base": {{"pose": [0, 0, 0, 0, 0, 0, 1], {rest}, "spin": 1}}}}"#),
            true,
            "unknown key \"base.spin\"",
        ),
        (
            format!(r#"{{{state}, "bass": 1}}"#),
            true,
            "unknown key \"bass\" (expected \"base\"",
        ),
    ];
    for (line, floating, expected) in cases {
        let mut args = vec!["dynamics", urdf];
        if floating {
            args.extend(["--base", "floating"]);
        }
        let out = vdc(&args, &format!("{line}\n"));
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(2), "{line}: {err}");
        assert!(
            err.starts_with(&format!("error: <stdin>: line 1: {expected}")),
            "{line}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}
