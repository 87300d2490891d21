//! Bad input to the `vdc` binary: every broken URDF of `tests/data/urdf/bad/`, hostile XML, and misuse of
//! the command line. Each must end with exit status 2 and exactly one line on stderr that names the file
//! and the element (or the option, input line and joint) at fault — never a panic.

mod common;

use common::vdc;
use std::path::{Path, PathBuf};
use std::process::Output;

fn bad_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/bad")
}

fn dual_arm() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/dual_arm_3link/robot.urdf")
}

fn stderr_of(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit status 2, one line on stderr that starts with `error: ` and contains every piece of `names`.
fn assert_one_line_error(what: &str, out: &Output, names: &[&str]) {
    let err = stderr_of(out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{what}: exit status; stderr: {err}"
    );
    assert!(!err.contains("panicked"), "{what}: panicked: {err}");
    assert_eq!(
        err.lines().count(),
        1,
        "{what}: stderr is not one line: {err:?}"
    );
    assert!(
        err.ends_with('\n'),
        "{what}: stderr line unterminated: {err:?}"
    );
    assert!(err.starts_with("error: "), "{what}: {err}");
    for name in names {
        assert!(err.contains(name), "{what}: '{name}' not named in: {err}");
    }
}

/// The files that must be rejected, with what the message must name besides the file (README table).
const REJECTED: [(&str, &[&str]); 29] = [
    ("empty.urdf", &["empty"]),
    ("not_xml.urdf", &["XML"]),
    ("truncated.urdf", &["XML"]),
    ("no_robot_element.urdf", &["<model>", "<robot>"]),
    ("unknown_joint_type.urdf", &["joint 'j1'", "hinge"]),
    ("floating_joint.urdf", &["joint 'j1'", "floating"]),
    ("planar_joint.urdf", &["joint 'j1'", "planar"]),
    ("spherical_joint.urdf", &["joint 'j1'", "spherical"]),
    ("zero_axis.urdf", &["joint 'j1'", "axis"]),
    ("nan_origin.urdf", &["joint 'j1'", "<origin>", "nan"]),
    ("negative_mass.urdf", &["link 'a'", "mass"]),
    ("inf_mass.urdf", &["link 'a'", "<mass>", "inf"]),
    (
        "indefinite_inertia.urdf",
        &["link 'a'", "inertia", "positive"],
    ),
    ("bad_number.urdf", &["link 'a'", "<mass>", "abc"]),
    ("duplicate_link.urdf", &["link 'a'", "more than once"]),
    ("duplicate_joint.urdf", &["joint 'j1'", "more than once"]),
    ("missing_parent.urdf", &["joint 'j1'", "'nowhere'"]),
    ("missing_child.urdf", &["joint 'j1'", "'nowhere'"]),
    ("self_loop.urdf", &["joint 'j2'", "link 'a'"]),
    ("cycle.urdf", &["cycle", "link 'a'"]),
    ("two_parents.urdf", &["link 'c'", "'j2'", "'j3'"]),
    ("two_roots.urdf", &["base", "island"]),
    ("bad_limits.urdf", &["joint 'j1'", "<limit>", "lower"]),
    (
        "short_vector.urdf",
        &["joint 'j1'", "<origin>", "'xyz'", "3"],
    ),
    ("link_without_name.urdf", &["<link>", "line 5", "'name'"]),
    ("joint_without_parent.urdf", &["joint 'j1'", "<parent>"]),
    ("not_utf8.urdf", &["UTF-8"]),
    ("billion_laughs.urdf", &["DTD"]),
    ("external_entity.urdf", &["DTD"]),
];

/// The files that must load, with the element their warning names (`None`: no warning).
const ACCEPTED: [(&str, Option<&str>); 3] = [
    ("texture_without_filename.urdf", None),
    ("mimic_joint.urdf", Some("joint 'j2'")),
    ("triangle_inertia.urdf", Some("link 'a'")),
];

#[test]
fn every_bad_file_is_listed_here() {
    let mut files: Vec<String> = std::fs::read_dir(bad_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f.ends_with(".urdf"))
        .collect();
    files.sort();
    let readme = std::fs::read_to_string(bad_dir().join("README.md")).unwrap();
    for f in &files {
        let listed = REJECTED.iter().any(|(r, _)| r == f) || ACCEPTED.iter().any(|(a, _)| a == f);
        assert!(listed, "{f} is in the bad folder but not in this test");
        assert!(
            readme.contains(&format!("| `{f}` |")),
            "{f} is not in the folder's README table"
        );
    }
    assert_eq!(files.len(), REJECTED.len() + ACCEPTED.len());
}

#[test]
fn bad_files_are_rejected_with_one_line_naming_the_element() {
    for (file, names) in REJECTED {
        let path = bad_dir().join(file);
        let path = path.to_str().unwrap();
        for command in ["inspect", "dynamics"] {
            let out = vdc(&[command, path], "");
            let mut expected = vec![file];
            expected.extend_from_slice(names);
            assert_one_line_error(&format!("vdc {command} {file}"), &out, &expected);
            assert!(out.stdout.is_empty(), "{file}: wrote to stdout");
        }
    }
}

#[test]
fn odd_but_valid_files_load_with_their_warning() {
    for (file, warning) in ACCEPTED {
        let path = bad_dir().join(file);
        let out = vdc(&["inspect", path.to_str().unwrap()], "");
        let err = stderr_of(&out);
        assert_eq!(out.status.code(), Some(0), "{file}: {err}");
        assert!(!out.stdout.is_empty(), "{file}: no listing");
        match warning {
            None => assert!(err.is_empty(), "{file}: unexpected stderr {err}"),
            Some(element) => {
                assert_eq!(err.lines().count(), 1, "{file}: {err}");
                assert!(
                    err.starts_with("warning: ") && err.contains(file) && err.contains(element),
                    "{file}: {err}"
                );
            }
        }
    }
}

#[test]
fn hostile_nesting_is_refused_without_overflowing_the_stack() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("deep_nesting.urdf");
    let depth = 100_000;
    let text = format!(
        "<robot name=\"r\"><link name=\"base\"><visual>{}{}</visual></link></robot>",
        "<g>".repeat(depth),
        "</g>".repeat(depth)
    );
    std::fs::write(&path, text).unwrap();
    let out = vdc(&["inspect", path.to_str().unwrap()], "");
    assert_one_line_error("deep nesting", &out, &["deep_nesting.urdf", "nested"]);
}

#[test]
fn a_missing_file_is_named() {
    let out = vdc(&["inspect", "no/such/robot.urdf"], "");
    assert_one_line_error("missing file", &out, &["no/such/robot.urdf", "cannot read"]);
    let arm = dual_arm();
    let out = vdc(
        &[
            "dynamics",
            arm.to_str().unwrap(),
            "--input",
            "no/such/states.jsonl",
        ],
        "",
    );
    assert_one_line_error("missing input", &out, &["no/such/states.jsonl"]);
}

#[test]
fn bad_inspect_options_are_named() {
    let arm = dual_arm();
    let arm = arm.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 6] = [
        (
            &["--q", "elbow=0.3"],
            &["--q", "'elbow'", "no movable joint"],
        ),
        (
            &["--q", "left_tool_joint=1"],
            &["'left_tool_joint'", "fixed joint"],
        ),
        (
            &["--q", "left_joint1=abc"],
            &["--q", "'abc'", "not a number"],
        ),
        (&["--q", "left_joint1=inf"], &["--q", "finite"]),
        (&["--q", "left_joint1"], &["--q", "NAME=VALUE"]),
        (
            &["--q", "left_joint1=1", "--q", "left_joint1=2"],
            &["left_joint1", "more than once"],
        ),
    ];
    for (extra, names) in cases {
        let mut args = vec!["inspect", arm];
        args.extend_from_slice(extra);
        let out = vdc(&args, "");
        assert_one_line_error(&format!("inspect {extra:?}"), &out, names);
    }
    // A usage error from the argument parser is one line with status 2 as well.
    let out = vdc(&["inspect", arm, "--format", "yaml"], "");
    assert_one_line_error("--format yaml", &out, &["yaml", "--format"]);
    let out = vdc(&["inspect"], "");
    assert_one_line_error("no robot", &out, &["<ROBOT>"]);
    let out = vdc(&["frobnicate"], "");
    assert_one_line_error("unknown subcommand", &out, &["frobnicate"]);
}

const JOINTS: [&str; 6] = [
    "left_joint1",
    "left_joint2",
    "left_joint3",
    "right_joint1",
    "right_joint2",
    "right_joint3",
];

/// `{"left_joint1": v, ...}` for every movable joint of the dual-arm robot.
fn joint_map(v: f64) -> String {
    let items: Vec<String> = JOINTS.iter().map(|j| format!("\"{j}\": {v}")).collect();
    format!("{{{}}}", items.join(", "))
}

/// One complete, valid state line for the dual-arm robot, with `fourth` (`qdd` or `tau`) as third key.
fn state_line(fourth: &str) -> String {
    format!(
        "{{\"q\": {}, \"qd\": {}, \"{fourth}\": {}}}",
        joint_map(0.1),
        joint_map(0.2),
        joint_map(0.3)
    )
}

#[test]
fn bad_dynamics_input_names_the_line_and_the_joint() {
    let arm = dual_arm();
    let arm = arm.to_str().unwrap();
    let good = state_line("qdd");
    let (q, qdd) = (joint_map(0.1), joint_map(0.3));
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            good.replace("\"left_joint2\": 0.2, ", ""),
            vec!["\"qd\"", "'left_joint2'", "no value"],
        ),
        (
            good.replace(
                "\"right_joint3\": 0.3",
                "\"right_joint3\": 0.3, \"wrist\": 1",
            ),
            vec!["\"qdd\"", "'wrist'", "no movable joint"],
        ),
        (
            good.replace(
                "\"left_joint1\": 0.1",
                "\"left_joint1\": 0.1, \"left_tool_joint\": 0",
            ),
            vec!["\"q\"", "'left_tool_joint'", "fixed joint"],
        ),
        (
            good.replace("\"left_joint3\": 0.1", "\"left_joint3\": \"fast\""),
            vec!["\"q\"", "'left_joint3'", "not a finite number", "fast"],
        ),
        (
            good.replace("\"left_joint3\": 0.1", "\"left_joint3\": null"),
            vec!["'left_joint3'", "null"],
        ),
        (
            good.replace("\"left_joint1\": 0.1", "\"left_joint1\": 1e999"),
            vec!["not valid JSON"],
        ),
        ("{\"q\": {".to_string(), vec!["not valid JSON"]),
        ("not json at all".to_string(), vec!["not valid JSON"]),
        ("[1, 2, 3]".to_string(), vec!["an array"]),
        (
            format!("{{\"q\": {q}, \"qd\": 7, \"qdd\": {qdd}}}"),
            vec!["\"qd\" must be an object", "a number"],
        ),
        (
            good.replace("}}", "}, \"tau\": {}}"),
            vec!["both \"qdd\" and \"tau\""],
        ),
        (
            format!("{{\"q\": {q}, \"qd\": {q}}}"),
            vec!["neither \"qdd\" nor \"tau\""],
        ),
        (
            format!("{{\"q\": {q}, \"qdd\": {qdd}}}"),
            vec!["missing key \"qd\""],
        ),
        (
            good.replace("\"qdd\"", "\"torque\""),
            vec!["unknown key \"torque\""],
        ),
        (
            good.replace("\"q\": {", "\"unused\": 5, \"q\": {"),
            vec!["unknown key \"unused\""],
        ),
    ];
    for (bad, names) in cases {
        // A good line first (its result is written), the bad line as line 2, then a blank line.
        let input = format!("{good}\n{bad}\n\n");
        let out = vdc(&["dynamics", arm], &input);
        let mut expected = vec!["<stdin>", "line 2"];
        expected.extend(names.iter());
        assert_one_line_error(&format!("input {bad}"), &out, &expected);
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert_eq!(
            stdout.lines().count(),
            1,
            "the good line's result is written"
        );
    }
    // Blank lines count: the bad line of this file is line 3, and the message names the file.
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("states_with_a_bad_third_line.jsonl");
    std::fs::write(
        &path,
        format!("{good}\n\n{}\n", good.replace("\"q\"", "\"p\"")),
    )
    .unwrap();
    let out = vdc(&["dynamics", arm, "--input", path.to_str().unwrap()], "");
    assert_one_line_error(
        "input file",
        &out,
        &["states_with_a_bad_third_line.jsonl", "line 3", "\"p\""],
    );
}

#[test]
fn bad_dynamics_options_are_named() {
    let arm = dual_arm();
    let arm = arm.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 7] = [
        (&["--gravity", "0,0,inf"], &["--gravity", "'inf'", "finite"]),
        (&["--gravity", "0,0,NaN"], &["--gravity", "finite"]),
        (&["--gravity", "0,0"], &["--gravity", "X,Y,Z"]),
        (&["--gravity", "0,zero,0"], &["--gravity", "'zero'"]),
        (&["--armature", "-1"], &["--armature", "≥ 0"]),
        (&["--armature", "inf"], &["--armature", "'inf'", "finite"]),
        (&["--armature", "heavy"], &["--armature", "not a number"]),
    ];
    for (extra, names) in cases {
        let mut args = vec!["dynamics", arm];
        args.extend_from_slice(extra);
        let out = vdc(&args, &state_line("qdd"));
        assert_one_line_error(&format!("dynamics {extra:?}"), &out, names);
        assert!(out.stdout.is_empty());
    }
}

/// Forward dynamics of a massless leaf without rotor inertia is undefined: an error naming the joint.
#[test]
fn singular_forward_dynamics_names_the_joint() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join("massless_leaf.urdf");
    std::fs::write(
        &path,
        r#"<robot name="leaf"><link name="base"/><link name="tip"/>
        <joint name="spin" type="continuous"><parent link="base"/><child link="tip"/><axis xyz="0 0 1"/></joint></robot>"#,
    )
    .unwrap();
    let line = r#"{"q": {"spin": 0}, "qd": {"spin": 0}, "tau": {"spin": 1}}"#;
    let out = vdc(&["dynamics", path.to_str().unwrap()], line);
    assert_one_line_error("massless leaf", &out, &["line 1", "'spin'"]);
    // With rotor inertia the same line is fine.
    let out = vdc(
        &["dynamics", path.to_str().unwrap(), "--armature", "0.5"],
        line,
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr_of(&out));
    assert!(
        String::from_utf8(out.stdout)
            .unwrap()
            .contains("\"spin\":2.0")
    );
}
