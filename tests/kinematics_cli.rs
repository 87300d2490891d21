//! `vdc kinematics` through the command line: every link's placement and world-aligned Jacobian, the mass
//! centre and its Jacobian equal Pinocchio's (the reference files of `tests/data/reference/`) on robots
//! no code was written against, configurations by name or as arrays in model order give the same lines,
//! `--frames` selects links, and every bad input or option is one line on stderr, naming it, with exit
//! status 2.

mod common;

use std::path::Path;
use std::process::Output;

use common::{root, vdc, vdc_ok};
use serde_json::{Map, Value};

fn reference(name: &str) -> Value {
    let text = std::fs::read_to_string(root().join("tests/data/reference").join(name)).unwrap();
    serde_json::from_str(&text.replace("NaN", "null")).unwrap()
}

fn object<'a>(value: &'a Value, what: &str) -> &'a Map<String, Value> {
    value
        .as_object()
        .unwrap_or_else(|| panic!("{what}: not an object"))
}

fn number(value: &Value, what: &str) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: not a number"))
}

/// |ours − reference| ≤ 1e-9 · (1 + |reference|), the reference files' tolerance.
fn assert_close(what: &str, ours: f64, reference: f64) {
    let err = (ours - reference).abs();
    assert!(
        err <= 1e-9 * (1.0 + reference.abs()),
        "{what}: ours {ours:.15e}, reference {reference:.15e}, error {err:.3e}"
    );
}

/// Runs every sample of a reference file through `vdc kinematics` (all links) and compares placements,
/// Jacobians (a column the reference omits must be zero), mass centre and its Jacobian.
fn check_against_reference(file: &str) {
    let data = reference(file);
    let urdf = root()
        .join("tests/data/reference")
        .join(data["urdf"].as_str().unwrap());
    let samples = data["samples"].as_array().unwrap();
    let input: String = samples
        .iter()
        .map(|s| format!("{{\"q\": {}}}\n", s["q"]))
        .collect();
    let output = vdc_ok(&["kinematics", urdf.to_str().unwrap()], &input);
    let lines: Vec<&str> = output.lines().collect();
    assert_eq!(lines.len(), samples.len(), "{file}: one line per sample");
    for (s, (line, sample)) in lines.iter().zip(samples).enumerate() {
        let doc: Value = serde_json::from_str(line).unwrap();
        let what = format!("{file} sample {s}");
        let frames = object(&doc["frames"], &what);
        let reference_frames = object(&sample["frames"], &what);
        assert_eq!(frames.len(), reference_frames.len(), "{what}: every link");
        for (link, theirs) in reference_frames {
            let ours = &frames[link];
            for i in 0..3 {
                let p = format!("{what} {link} p[{i}]");
                assert_close(&p, number(&ours["p"][i], &p), number(&theirs["p"][i], &p));
                for k in 0..3 {
                    let r = format!("{what} {link} R[{i}][{k}]");
                    assert_close(
                        &r,
                        number(&ours["R"][i][k], &r),
                        number(&theirs["R"][i][k], &r),
                    );
                }
            }
            let columns = object(&sample["frame_jacobians"][link], &what);
            let jacobian = object(&ours["J"], &what);
            assert_eq!(jacobian.len(), data["n_joints"].as_u64().unwrap() as usize);
            for (joint, column) in jacobian {
                for k in 0..6 {
                    let j = format!("{what} {link} J[{joint}][{k}]");
                    let expected = columns.get(joint).map_or(0.0, |c| number(&c[k], &j));
                    assert_close(&j, number(&column[k], &j), expected);
                }
            }
        }
        for i in 0..3 {
            let c = format!("{what} com[{i}]");
            assert_close(
                &c,
                number(&doc["com"][i], &c),
                number(&sample["com"][i], &c),
            );
        }
        for (joint, column) in object(&sample["com_jacobian"], &what) {
            for k in 0..3 {
                let c = format!("{what} com_jacobian[{joint}][{k}]");
                let ours = number(&doc["com_jacobian"][joint][k], &c);
                assert_close(&c, ours, number(&column[k], &c));
            }
        }
    }
}

#[test]
fn kinematics_matches_the_reference_on_tiago() {
    check_against_reference("ref_tiago.json");
}

#[test]
fn kinematics_matches_the_reference_on_the_legged_manipulator() {
    check_against_reference("ref_legged_manipulator.json");
}

fn dual_arm() -> String {
    root()
        .join("robots/dual_arm_3link/robot.urdf")
        .to_string_lossy()
        .into_owned()
}

#[test]
fn arrays_in_model_order_equal_maps_by_name_and_frames_select_links() {
    let arm = dual_arm();
    let by_name = r#"{"q": {"right_joint3": 0.6, "left_joint1": 0.1, "left_joint2": 0.2, "left_joint3": 0.3, "right_joint1": 0.4, "right_joint2": 0.5}}"#;
    let in_order = r#"{"q": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6]}"#;
    let input = format!("{by_name}\n\n{in_order}\n");
    let out = vdc_ok(
        &["kinematics", &arm, "--frames", "right_tool, base"],
        &input,
    );
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2, "the blank line is skipped");
    assert_eq!(lines[0], lines[1]);
    let doc: Value = serde_json::from_str(lines[0]).unwrap();
    let frames = object(&doc["frames"], "frames");
    // The links asked for, in the order asked for.
    assert_eq!(frames.len(), 2);
    assert!(lines[0].find("\"right_tool\"").unwrap() < lines[0].find("\"base\"").unwrap());
    // The base does not move: its Jacobian is zero; the right tool does not depend on the left arm.
    assert!(
        object(&frames["base"]["J"], "J")
            .values()
            .flat_map(|c| c.as_array().unwrap())
            .all(|x| x == 0.0)
    );
    assert_eq!(
        frames["right_tool"]["J"]["left_joint1"],
        serde_json::json!([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    );
    // Planar arm about z: the last joint turns the tool about z at unit rate.
    assert_eq!(frames["right_tool"]["J"]["right_joint3"][5], 1.0);
    assert_eq!(doc["com_jacobian"].as_object().unwrap().len(), 6);
}

#[test]
fn a_massless_robot_has_no_mass_centre() {
    let dir = std::env::temp_dir().join(format!("vdc-kinematics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ghost.urdf");
    std::fs::write(
        &path,
        r#"<robot name="ghost"><link name="a"/><link name="b"/>
        <joint name="j" type="continuous"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/></joint></robot>"#,
    )
    .unwrap();
    let out = vdc_ok(&["kinematics", path.to_str().unwrap()], "{\"q\": [0.5]}\n");
    let doc: Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(doc["com"], Value::Null);
    assert_eq!(doc["com_jacobian"], Value::Null);
    assert_eq!(doc["frames"]["b"]["p"][0], 1.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// One line on stderr, `error: ` first, containing every piece of `expected`; exit status 2, no stdout
/// beyond the lines before the bad one.
fn assert_error(what: &str, out: &Output, expected: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{what}: status; stderr {stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{what}: one line: {stderr}");
    assert!(stderr.starts_with("error: "), "{what}: {stderr}");
    for piece in expected {
        assert!(
            stderr.contains(piece),
            "{what}: '{piece}' missing from: {stderr}"
        );
    }
}

#[test]
fn every_bad_line_is_named() {
    let arm = dual_arm();
    let good = r#"{"q": [0, 0, 0, 0, 0, 0]}"#;
    let cases: [(&str, &[&str]); 14] = [
        ("{\"q\": [0, 0", &["<stdin>: line 2", "not valid JSON"]),
        (
            "[1, 2]",
            &[
                "line 2",
                "expected a JSON object with the key \"q\", found an array",
            ],
        ),
        ("{}", &["line 2", "missing key \"q\""]),
        (
            r#"{"q": [0,0,0,0,0,0], "qd": [0,0,0,0,0,0]}"#,
            &["line 2", "unknown key \"qd\" (expected only \"q\")"],
        ),
        (
            r#"{"q": [0,0,0,0,0,0], "q": [0,0,0,0,0,0]}"#,
            &["line 2", "the key \"q\" is given more than once"],
        ),
        (
            r#"{"q": 3}"#,
            &[
                "line 2",
                "\"q\" must be an object mapping joint names to numbers, or an array",
                "found a number",
            ],
        ),
        (
            r#"{"q": [0, 0, 0]}"#,
            &[
                "line 2",
                "\"q\": an array needs one value per movable joint in model order, 6, found 3",
            ],
        ),
        (
            r#"{"q": [0, 0, "x", 0, 0, 0]}"#,
            &[
                "line 2",
                "\"q\": the value of joint 'left_joint3' is not a finite number: \"x\"",
            ],
        ),
        (
            r#"{"q": {"left_joint1": 0}}"#,
            &[
                "line 2",
                "\"q\": no value for joint 'left_joint2' (and 4 more)",
            ],
        ),
        (
            r#"{"q": {"elbow": 0}}"#,
            &[
                "line 2",
                "robot 'dual_arm_3link' has no movable joint named 'elbow'",
            ],
        ),
        (
            r#"{"q": {"left_tool": 0}}"#,
            &["line 2", "no movable joint named 'left_tool'", "is a link"],
        ),
        (
            r#"{"q": {"left_joint1": 0, "left_joint1": 1}}"#,
            &["line 2", "joint 'left_joint1' is given more than once"],
        ),
        (
            r#"{"q": {"left_joint1": null, "left_joint2": 0, "left_joint3": 0, "right_joint1": 0, "right_joint2": 0, "right_joint3": 0}}"#,
            &["line 2", "joint 'left_joint1' is not a finite number: null"],
        ),
        (
            r#"{"q": [1e400, 0, 0, 0, 0, 0]}"#,
            &["line 2", "not valid JSON (column 12): number out of range"],
        ),
    ];
    for (bad, expected) in cases {
        let out = vdc(&["kinematics", &arm], &format!("{good}\n{bad}\n{good}\n"));
        assert_error(bad, &out, expected);
        // The good line before the bad one was written; nothing after it.
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).lines().count(),
            1,
            "{bad}"
        );
    }
}

#[test]
fn bad_options_and_files_are_named() {
    let arm = dual_arm();
    let missing = root().join("tests/data/no_such_robot.urdf");
    let missing_input = root().join("tests/data/no_such_input.jsonl");
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["--frames", "left_tool,hand"],
            vec![
                "--frames 'left_tool,hand'",
                "robot 'dual_arm_3link' has no link named 'hand'",
            ],
        ),
        (
            vec!["--frames", "left_tool,,base"],
            vec!["--frames", "an empty link name"],
        ),
        (
            vec!["--frames", "base,base"],
            vec!["--frames", "link 'base' is given more than once"],
        ),
        (
            vec!["--frames", "left_joint1"],
            vec![
                "no link named 'left_joint1'",
                "is a joint; give the link it drives",
            ],
        ),
        (
            vec!["--input", missing_input.to_str().unwrap()],
            vec!["no_such_input.jsonl"],
        ),
        (vec!["--speed", "3"], vec!["--speed", "see 'vdc --help'"]),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["kinematics", arm.as_str()];
        args.extend(&extra);
        let out = vdc(&args, "{\"q\": [0, 0, 0, 0, 0, 0]}\n");
        assert_error(&format!("{extra:?}"), &out, &expected);
        assert!(out.stdout.is_empty(), "{extra:?}: no output");
    }
    let out = vdc(&["kinematics", missing.to_str().unwrap()], "");
    assert_error(
        "missing URDF",
        &out,
        &["no_such_robot.urdf", "cannot read the file"],
    );
    assert!(Path::new(&arm).exists());
}
