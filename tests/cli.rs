//! The `vdc` binary at work: `vdc dynamics` on robots no code was written against matches the reference
//! oracle through the command line, `vdc inspect --format json` shows the paper robot's arms and
//! U-matrices, and a 20 000-link chain loads and runs without overflowing the stack.

mod common;

use std::path::{Path, PathBuf};

use common::{root, vdc, vdc_ok};
use serde_json::{Map, Value, json};

fn read_reference(name: &str) -> Value {
    let path = root().join("tests/data/reference").join(name);
    // Python's JSON writer spells undefined results as NaN.
    let text = std::fs::read_to_string(path)
        .unwrap()
        .replace("NaN", "null");
    serde_json::from_str(&text).unwrap()
}

/// |ours − reference| ≤ tolerance · (1 + |reference|).
fn assert_close(what: &str, ours: f64, reference: f64, tolerance: f64) {
    let err = (ours - reference).abs();
    assert!(
        err <= tolerance * (1.0 + reference.abs()),
        "{what}: ours {ours:.15e}, reference {reference:.15e}, error {err:.3e}"
    );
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

/// Samples of the reference checked through the command line.
const SAMPLES: usize = 5;

/// For each sample: one inverse-dynamics line (gravity, no armature: the reference's `tau`), checked
/// with its link poses, and one forward-dynamics line (no gravity, the reference's armature: `ddq`).
fn check_against_reference(reference_file: &str, urdf: &str) {
    let reference = read_reference(reference_file);
    let movable: Vec<&str> = reference["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["name"].as_str().unwrap())
        .collect();
    let samples = &reference["samples"].as_array().unwrap()[..SAMPLES];
    let urdf = root().join(urdf);
    let urdf = urdf.to_str().unwrap();

    let mut inverse = String::new();
    let mut forward = String::new();
    for sample in samples {
        let state = |key: &str, value: &str| json!({"q": sample["q"], "qd": sample["v"], key: sample[value]});
        inverse.push_str(&format!("{}\n", state("qdd", "a")));
        forward.push_str(&format!("{}\n", state("tau", "tau_in")));
    }
    let armature = reference["armature_for_ddq"][0]
        .as_f64()
        .unwrap()
        .to_string();
    let inverse_out = vdc_ok(&["dynamics", urdf], &inverse);
    let forward_out = vdc_ok(
        &[
            "dynamics",
            urdf,
            "--gravity",
            "0,0,0",
            "--armature",
            &armature,
        ],
        &forward,
    );

    for (s, (sample, line)) in samples.iter().zip(inverse_out.lines()).enumerate() {
        let what = format!("{reference_file} sample {s}");
        let out: Value = serde_json::from_str(line).unwrap();
        let tau = object(&out["tau"], &what);
        // Exactly the URDF's movable joints, in the model's depth-first order.
        let mut keys: Vec<&str> = tau.keys().map(String::as_str).collect();
        let mut expected: Vec<&str> = movable.clone();
        keys.sort_unstable();
        expected.sort_unstable();
        assert_eq!(keys, expected, "{what}: tau keys");
        for (name, value) in tau {
            let theirs = number(&sample["tau"][name], &what);
            assert_close(
                &format!("{what} tau[{name}]"),
                number(value, &what),
                theirs,
                1e-8,
            );
        }
        let links = object(&out["links"], &what);
        let frames = object(&sample["frames"], &what);
        assert_eq!(links.len(), frames.len(), "{what}: every link is reported");
        for (name, pose) in frames {
            let ours = &links
                .get(name)
                .unwrap_or_else(|| panic!("{what}: link {name} missing"));
            for i in 0..3 {
                let p = format!("{what} link {name} p[{i}]");
                assert_close(
                    &p,
                    number(&ours["p"][i], &p),
                    number(&pose["p"][i], &p),
                    1e-9,
                );
                for k in 0..3 {
                    let r = format!("{what} link {name} R[{i}][{k}]");
                    assert_close(
                        &r,
                        number(&ours["R"][i][k], &r),
                        number(&pose["R"][i][k], &r),
                        1e-9,
                    );
                }
            }
        }
    }
    assert_eq!(inverse_out.lines().count(), SAMPLES);

    for (s, (sample, line)) in samples.iter().zip(forward_out.lines()).enumerate() {
        let what = format!("{reference_file} sample {s} forward");
        let out: Value = serde_json::from_str(line).unwrap();
        let qdd = object(&out["qdd"], &what);
        assert_eq!(qdd.len(), movable.len(), "{what}: qdd keys");
        for (name, value) in qdd {
            let theirs = number(&sample["ddq"][name], &what);
            assert_close(
                &format!("{what} qdd[{name}]"),
                number(value, &what),
                theirs,
                1e-8,
            );
        }
    }
    assert_eq!(forward_out.lines().count(), SAMPLES);
}

#[test]
fn dynamics_matches_the_reference_on_the_legged_manipulator() {
    check_against_reference(
        "ref_legged_manipulator.json",
        "robots/legged_manipulator/robot.urdf",
    );
}

#[test]
fn dynamics_matches_the_reference_on_tiago() {
    check_against_reference("ref_tiago.json", "tests/data/urdf/tiago.urdf");
}

#[test]
fn dynamics_output_follows_the_model_order_and_reads_files() {
    let urdf = root().join("robots/dual_arm_3link/robot.urdf");
    let urdf = urdf.to_str().unwrap();
    // Keys in a shuffled order in, model order out; blank lines skipped; an input file works like stdin.
    let line = r#"{"qdd": {"right_joint3": 0, "left_joint1": 1, "left_joint2": 0, "left_joint3": 0, "right_joint1": 0, "right_joint2": 0},
    "qd": {"left_joint1": 0, "left_joint2": 0, "left_joint3": 0, "right_joint1": 0, "right_joint2": 0, "right_joint3": 0},
    "q": {"left_joint1": 0, "left_joint2": 0, "left_joint3": 0, "right_joint1": 0, "right_joint2": 0, "right_joint3": 0}}"#
        .replace('\n', " ");
    let input = format!("\n{line}\n   \n{line}\n");
    let from_stdin = vdc_ok(&["dynamics", urdf], &input);
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("two_states.jsonl");
    std::fs::write(&path, &input).unwrap();
    let from_file = vdc_ok(&["dynamics", urdf, "--input", path.to_str().unwrap()], "");
    assert_eq!(from_stdin, from_file);
    let lines: Vec<&str> = from_stdin.lines().collect();
    assert_eq!(lines.len(), 2);
    assert!(
        lines[0].starts_with(r#"{"tau":{"left_joint1":"#),
        "{}",
        lines[0]
    );
    let order: Vec<&str> = [
        "left_joint1",
        "left_joint2",
        "left_joint3",
        "right_joint1",
        "right_joint2",
        "right_joint3",
        "\"links\"",
        "\"base\"",
        "\"left_link1\"",
        "\"left_tool\"",
        "\"right_link1\"",
        "\"right_tool\"",
    ]
    .to_vec();
    let positions: Vec<usize> = order
        .iter()
        .map(|k| lines[0].find(k).unwrap_or_else(|| panic!("{k} missing")))
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{positions:?}");
    // From rest, q̈ = e_1: τ_1 is the arm's inertia about joint 1. Links of 10 kg, 0.5 m, I_o = 1 kg·m²,
    // mass centres at 0.25, 0.75, 1.25 m: 3 + 10 (0.25² + 0.75² + 1.25²) = 24.875 kg·m².
    let out: Value = serde_json::from_str(lines[0]).unwrap();
    assert_close(
        "tau[left_joint1]",
        number(&out["tau"]["left_joint1"], "tau"),
        24.875,
        1e-12,
    );
    // The arm is stretched along x: the tool sits 1.5 m out from the left root at y = 0.25.
    let tool = &out["links"]["left_tool"]["p"];
    assert_eq!(tool, &json!([1.5, 0.25, 0.0]));
}

#[test]
fn inspect_json_shows_two_arms_and_geometric_u_matrices() {
    let urdf = root().join("robots/dual_arm_3link/robot.urdf");
    let text = vdc_ok(
        &[
            "inspect",
            urdf.to_str().unwrap(),
            "--format",
            "json",
            "--q",
            "left_joint2=0.5",
        ],
        "",
    );
    let doc: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        doc["arms"],
        json!([
            {"name": "left", "joints": ["left_joint1", "left_joint2", "left_joint3"],
             "root": "base", "tip": "left_link3", "tip_frame": "left_tool", "hand": []},
            {"name": "right", "joints": ["right_joint1", "right_joint2", "right_joint3"],
             "root": "base", "tip": "right_link3", "tip_frame": "right_tool", "hand": []}
        ])
    );
    assert_eq!(doc["joints"].as_array().unwrap().len(), 6);
    let joint = &doc["joints"][1];
    assert_eq!(joint["name"], "left_joint2");
    assert_eq!(joint["type"], "revolute");
    assert_eq!(joint["axis"], json!([0.0, 0.0, 1.0]));
    assert_eq!(joint["parent_body"], "left_link1");
    let u = doc["u_matrices"].as_array().unwrap();
    let find = |from: &str, to: &str| -> Vec<Vec<f64>> {
        let entry = u
            .iter()
            .find(|m| m["from"] == from && m["to"] == to)
            .unwrap_or_else(|| panic!("^{from}U_{to} missing"));
        serde_json::from_value(entry["matrix"].clone()).unwrap()
    };
    // Across joint 2 at q = 0.5: the rotation about z, on both diagonal blocks.
    let across = find("T_left_joint2", "B_left_joint2");
    let (s, c) = 0.5f64.sin_cos();
    for (r, cc, value) in [(0, 0, c), (0, 1, -s), (1, 0, s), (1, 1, c), (2, 2, 1.0)] {
        assert_close("rotation block", across[r][cc], value, 1e-15);
        assert_close("rotation block", across[r + 3][cc + 3], value, 1e-15);
    }
    // Along link 1 to joint 2 (0.5 m along x): the lever (r ×) in the lower-left block.
    let along = find("B_left_joint1", "T_left_joint2");
    assert_eq!(along[5][1], 0.5);
    assert_eq!(along[4][2], -0.5);
    // Text and DOT formats run as well.
    let listing = vdc_ok(&["inspect", urdf.to_str().unwrap()], "");
    assert!(listing.contains("^{T_left_joint2}U_{B_left_joint2}"));
    let dot = vdc_ok(&["inspect", urdf.to_str().unwrap(), "--format", "dot"], "");
    assert!(dot.starts_with("digraph"));
}

/// A serial chain of `n` links with alternating joint axes and small masses, as URDF text.
fn chain_urdf(n: usize) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n");
    let inertial = "<inertial><origin xyz=\"0.005 0 0\"/><mass value=\"0.01\"/><inertia ixx=\"1e-6\" ixy=\"0\" ixz=\"0\" iyy=\"1e-6\" iyz=\"0\" izz=\"1e-6\"/></inertial>";
    s.push_str("  <link name=\"l0\"/>\n");
    for i in 1..=n {
        s.push_str(&format!("  <link name=\"l{i}\">{inertial}</link>\n"));
        let axis = ["1 0 0", "0 1 0", "0 0 1"][i % 3];
        s.push_str(&format!(
            "  <joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><origin xyz=\"0.01 0 0\"/><axis xyz=\"{axis}\"/><limit lower=\"-3\" upper=\"3\" effort=\"10\" velocity=\"1\"/></joint>\n",
            i - 1
        ));
    }
    s.push_str("</robot>\n");
    s
}

fn chain_state(n: usize, last: &str) -> String {
    let map = |v: f64| {
        let items: Vec<String> = (1..=n).map(|i| format!("\"j{i}\":{v}")).collect();
        format!("{{{}}}", items.join(","))
    };
    format!(
        "{{\"q\":{},\"qd\":{},\"{last}\":{}}}\n",
        map(0.001),
        map(0.01),
        map(0.1)
    )
}

#[test]
fn a_20000_link_chain_loads_and_runs() {
    const N: usize = 20_000;
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path: PathBuf = dir.join("chain_20000.urdf");
    std::fs::write(&path, chain_urdf(N)).unwrap();
    let urdf = path.to_str().unwrap();

    let input = format!("{}{}", chain_state(N, "qdd"), chain_state(N, "tau"));
    let out = vdc_ok(&["dynamics", urdf], &input);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2);
    for (line, key) in lines.iter().zip(["tau", "qdd"]) {
        let v: Value = serde_json::from_str(line).unwrap();
        let values = object(&v[key], key);
        assert_eq!(values.len(), N);
        assert!(
            values
                .values()
                .all(|x| x.as_f64().is_some_and(f64::is_finite))
        );
        assert_eq!(object(&v["links"], "links").len(), N + 1);
    }

    // An input line of 45 MB (the size once quoted for this chain's output line; it measures 5.8 MB with
    // every link's pose) passes the bounded reader whole: the state padded with blanks gives the same line.
    let size = 45_000_000;
    assert!(lines[0].len() < size, "{}", lines[0].len());
    let state = chain_state(N, "qdd");
    let state = state.trim_end();
    let padded = format!("{{{}{}\n", " ".repeat(size - state.len()), &state[1..]);
    assert_eq!(padded.len(), size + 1);
    let again = vdc_ok(&["dynamics", urdf], &padded);
    assert!(
        again == format!("{}\n", lines[0]),
        "the padded line gave another result"
    );

    let json = vdc_ok(&["inspect", urdf, "--format", "json"], "");
    let doc: Value = serde_json::from_str(&json).unwrap();
    assert_eq!(doc["joints"].as_array().unwrap().len(), N);
    assert_eq!(doc["arms"].as_array().unwrap().len(), 1);
    assert_eq!(doc["arms"][0]["joints"].as_array().unwrap().len(), N);
    assert_eq!(doc["u_matrices"].as_array().unwrap().len(), 2 * N);
}

#[test]
fn help_and_version_succeed() {
    let help = vdc_ok(&["--help"], "");
    for command in ["inspect", "dynamics"] {
        assert!(help.contains(command), "{help}");
    }
    let version = vdc_ok(&["--version"], "");
    assert!(version.starts_with("vdc "));
    let help = vdc_ok(&["dynamics", "--help"], "");
    assert!(help.contains("--gravity") && help.contains("--armature") && help.contains("--input"));
    assert!(Path::new(env!("CARGO_BIN_EXE_vdc")).exists());
}

/// `vdc dynamics` reads each of `q`, `qd`, `qdd` and `tau` as a map by name or as an array in model order,
/// and gives the same line for both; an array of the wrong length names the key and the counts.
#[test]
fn dynamics_accepts_arrays_in_model_order() {
    let urdf = root().join("robots/dual_arm_3link/robot.urdf");
    let urdf = urdf.to_str().unwrap();
    let names = [
        "left_joint1",
        "left_joint2",
        "left_joint3",
        "right_joint1",
        "right_joint2",
        "right_joint3",
    ];
    let map = |values: [f64; 6]| -> String {
        let entries: Vec<String> = names
            .iter()
            .zip(values)
            .map(|(n, v)| format!("\"{n}\": {v}"))
            .collect();
        format!("{{{}}}", entries.join(", "))
    };
    let q = [0.1, -0.2, 0.3, 0.4, -0.5, 0.6];
    let qd = [1.0, 0.5, -0.5, 0.2, 0.0, -1.0];
    let qdd = [0.3, 0.2, 0.1, -0.1, -0.2, -0.3];
    for last in ["qdd", "tau"] {
        let by_name = format!(
            "{{\"q\": {}, \"qd\": {}, \"{last}\": {}}}",
            map(q),
            map(qd),
            map(qdd)
        );
        let mixed = format!(
            "{{\"q\": {:?}, \"qd\": {}, \"{last}\": {:?}}}",
            q,
            map(qd),
            qdd
        );
        let out = vdc_ok(&["dynamics", urdf], &format!("{by_name}\n{mixed}\n"));
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(
            lines[0], lines[1],
            "{last}: arrays and maps give the same line"
        );
    }
    let out = vdc(
        &["dynamics", urdf],
        "{\"q\": [0, 0], \"qd\": [0, 0, 0, 0, 0, 0], \"qdd\": [0, 0, 0, 0, 0, 0]}\n",
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(
            "line 1: \"q\": an array needs one value per movable joint in model order, 6, found 2"
        ),
        "{stderr}"
    );
}

/// `vdc dynamics --friction urdf` adds each joint's `<dynamics damping friction>` to the rigid-body
/// torque, `b q̇ + k_c tanh(q̇/0.01)`, and leaves it out by default. The robot is a rod turning about its
/// own axis through its mass centre, so the rigid-body torque is `I_zz q̈` whatever the gravity.
#[test]
fn dynamics_friction_urdf_adds_the_described_friction() {
    let urdf = r#"<robot name="rod"><link name="base"/>
      <link name="rod"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.3"/></inertial></link>
      <joint name="spin" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 0 1"/>
        <dynamics damping="0.7" friction="0.3"/></joint></robot>"#;
    let dir = std::env::temp_dir().join(format!("vdc-friction-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("rod.urdf");
    std::fs::write(&path, urdf).unwrap();
    let path = path.to_str().unwrap();
    let (qd, qdd) = (0.004, 1.2);
    let input = format!(
        "{{\"q\": {{\"spin\": 0.2}}, \"qd\": {{\"spin\": {qd}}}, \"qdd\": {{\"spin\": {qdd}}}}}\n"
    );
    let tau = |args: &[&str]| -> f64 {
        let out: Value = serde_json::from_str(vdc_ok(args, &input).trim()).unwrap();
        out["tau"]["spin"].as_f64().unwrap()
    };
    let rigid = tau(&["dynamics", path]);
    let with_friction = tau(&["dynamics", path, "--friction", "urdf"]);
    assert!((rigid - 0.3 * qdd).abs() < 1e-12, "rigid {rigid}");
    // qd = 0.004 rad/s sits inside the smoothing band, so a sign law in place of tanh would show.
    let expected = 0.3 * qdd + 0.7 * qd + 0.3 * (qd / 0.01_f64).tanh();
    assert!(
        (with_friction - expected).abs() < 1e-12,
        "with friction {with_friction}, expected {expected}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `vdc bench --stages --json`: every operation and every stage of the control step is timed and
/// reported under its key, the stages of the adaptive step are listed in their documented order, and
/// without `--stages` they are left out; a measuring time outside (0, 3600] s is refused by name.
#[test]
fn bench_reports_every_operation_and_with_stages_the_step_s_stages() {
    let robot = root().join("robots/dual_arm_3link/robot.urdf");
    let robot = robot.to_str().unwrap();
    let text = vdc_ok(
        &["bench", robot, "--json", "--seconds", "0.01", "--stages"],
        "",
    );
    let report: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(report["dof"], json!(6));
    let results = object(&report["results"], "results");
    let expected = [
        "inverse_dynamics",
        "forward_dynamics",
        "forward_dynamics_floating",
        "control_step_adaptive",
        "control_step_fixed",
        "sim_period",
        "stage_trajectories",
        "stage_required_motion",
        "stage_back_propagation",
    ];
    // In the documented order in the text (the parsed map sorts its keys).
    let positions: Vec<usize> = (expected.iter())
        .map(|key| {
            text.find(&format!("\"{key}\""))
                .unwrap_or_else(|| panic!("{key} missing"))
        })
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{text}");
    assert_eq!(results.len(), expected.len());
    for key in expected {
        let median = number(&results[key]["median_ns"], key);
        assert!(median.is_finite() && median > 0.0, "{key}: {median}");
    }
    let stages = object(&report["adaptive_step_stages_ns"], "stages");
    let names = [
        "trajectories",
        "required_motion",
        "back_propagation",
        "regressor_and_joint_law",
        "adaptation",
    ];
    let section = &text[text.find("adaptive_step_stages_ns").unwrap()..];
    let positions: Vec<usize> = (names.iter())
        .map(|key| {
            section
                .find(&format!("\"{key}\""))
                .unwrap_or_else(|| panic!("{key} missing"))
        })
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "{section}");
    assert_eq!(stages.len(), names.len());
    // Each stage's own time is the median of its operation.
    for (stage, operation) in [
        ("trajectories", "stage_trajectories"),
        ("required_motion", "stage_required_motion"),
        ("back_propagation", "stage_back_propagation"),
    ] {
        assert_eq!(stages[stage], results[operation]["median_ns"], "{stage}");
    }
    let plain: Value = serde_json::from_str(&vdc_ok(
        &["bench", robot, "--json", "--seconds", "0.01"],
        "",
    ))
    .unwrap();
    assert!(plain.get("adaptive_step_stages_ns").is_none());
    assert_eq!(object(&plain["results"], "results").len(), 6);
    let refused = vdc(&["bench", robot, "--seconds", "0"], "");
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--seconds"));
}
