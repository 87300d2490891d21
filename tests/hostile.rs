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

/// `text` padded with blanks to exactly `size` bytes, as the file `name` in `dir`.
fn padded(dir: &Path, name: &str, text: &str, size: u64) -> String {
    let path = dir.join(name);
    let mut bytes = text.as_bytes().to_vec();
    bytes.resize(usize::try_from(size).unwrap(), b' ');
    std::fs::write(&path, bytes).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn a_urdf_file_at_the_limit_loads_one_byte_more_is_an_error() {
    let urdf = std::fs::read_to_string(root().join(DUAL_ARM)).unwrap();
    let limit = vdc::graph::urdf::MAX_URDF_BYTES;
    let scratch = Scratch::new("urdf-limit");
    let at = padded(&scratch.0, "at_limit.urdf", &urdf, limit);
    let model = vdc::graph::Model::from_urdf_file(&at).expect("a URDF of 64 MiB loads");
    assert_eq!(model.dof(), 6);
    std::fs::remove_file(&at).unwrap();
    let over = padded(&scratch.0, "over_limit.urdf", &urdf, limit + 1);
    assert_error(
        &vdc(&["inspect", &over], b""),
        &format!(
            "{over}: cannot read the file: the file is larger than 64 MiB (the limit of a URDF file)"
        ),
    );
}

#[test]
fn a_scenario_file_at_the_limit_runs_one_byte_more_is_an_error() {
    let robot = root().join(DUAL_ARM);
    let scenario = format!(
        "robot = {:?}\nduration = 0.01\ncontrol_rate = 1000.0\n[joints.left_joint1]\ndesired = \"0.1 * t\"\n",
        robot.to_str().unwrap()
    );
    let limit = vdc::scenario::MAX_SCENARIO_BYTES;
    let scratch = Scratch::new("scenario-limit");
    let out_dir = scratch.0.join("out");
    let at = padded(&scratch.0, "at_limit.toml", &scenario, limit);
    let out = out_dir.to_str().unwrap();
    let run = vdc(&["simulate", &at, "--out", out, "--no-plots"], b"");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["duration"], 0.01, "{summary}");
    std::fs::remove_file(&at).unwrap();
    let over = padded(&scratch.0, "over_limit.toml", &scenario, limit + 1);
    assert_error(
        &vdc(&["simulate", &over, "--out", "unused"], b""),
        &format!(
            "{over}: cannot read: the file is larger than 16 MiB (the limit of a scenario file)"
        ),
    );
}

#[test]
fn a_state_line_at_the_limit_is_read_one_byte_more_is_an_error() {
    // Line 1: a state padded with blanks to exactly the limit, line 2 one byte longer; fed through a pipe
    // in pieces, so that neither is ever whole in this process.
    let limit = vdc::cli::json_lines::MAX_LINE_BYTES;
    let state = r#"{"q":[0,0,0,0,0,0],"qd":[0,0,0,0,0,0],"qdd":[1,0,0,0,0,0]}"#;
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
        let blanks = vec![b' '; 1 << 20];
        for length in [limit, limit + 1] {
            let mut left = length - state.len();
            let _ = input.write_all(b"{");
            while left > 0 {
                let piece = left.min(blanks.len());
                if input.write_all(&blanks[..piece]).is_err() {
                    return;
                }
                left -= piece;
            }
            let _ = input.write_all(&state.as_bytes()[1..]);
            let _ = input.write_all(b"\n");
        }
    });
    let out = child.wait_with_output().expect("vdc finishes");
    writer.join().unwrap();
    assert_error(
        &out,
        "<stdin>: line 2: longer than 256 MiB (the limit of one input line)",
    );
    let first: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one result line");
    assert!(first["tau"].is_object(), "{first}");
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
            "line 6: adaptation: adaptation bounds: need finite 0 <= lower_fraction <= upper_fraction (got lower 0.5, upper 0.2)",
        ),
        (
            "sqrt_start",
            "line 7: joints.left_joint1.desired: the velocity of expression \"sqrt(t)\" is not finite at t = 0 s (it gives inf)",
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

/// A scratch folder of this test process, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("vdc-hostile-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

fn simulate(scenario: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "simulate",
        scenario,
        "--out",
        out.to_str().unwrap(),
        "--no-certificate",
    ];
    args.extend_from_slice(extra);
    vdc(&args, b"")
}

#[test]
fn a_failed_run_keeps_the_previous_results_and_says_where_its_output_is() {
    let scratch = Scratch::new("failed-run");
    let out = scratch.0.join("results");
    let first = simulate(
        "tests/data/hostile/scenario/short_run.toml",
        &out,
        &["--no-plots"],
    );
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let summary = std::fs::read(out.join("summary.json")).unwrap();
    let failed = simulate(
        "tests/data/hostile/scenario/diverges.toml",
        &out,
        &["--no-plots"],
    );
    let err = String::from_utf8_lossy(&failed.stderr);
    let error_line = err.lines().last().unwrap();
    let partial = scratch
        .0
        .join(format!(".results.partial-{}", failed_pid(error_line)));
    assert_eq!(
        error_line,
        format!(
            "error: the simulation diverged at t = 0.03 s: qd of joint 'left_joint1' is no longer finite or bounded; cause: the gains: the velocity feedback acts at 2781846 1/s, 27818.46 times the control rate (the sampled loop diverges above 2), limited by the k_joint of joint 'right_joint3' (1.000e6; safe below 3.595e1); scale every velocity gain by 3.6e-5 or raise control_rate to 2781846 Hz (the partial output is in {}; {} is unchanged)",
            partial.display(),
            out.display()
        )
    );
    assert_eq!(failed.status.code(), Some(2));
    // The previous results are intact; the partial CSV is beside them, not mixed in.
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), summary);
    assert_eq!(names_in(&partial), ["trajectory.csv"]);
}

/// The process id in a partial folder's name, `.results.partial-<pid>; ...`.
fn failed_pid(line: &str) -> String {
    let start = line.find(".results.partial-").unwrap() + ".results.partial-".len();
    line[start..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect()
}

#[test]
fn a_run_without_figures_leaves_no_earlier_figures() {
    let scratch = Scratch::new("no-plots");
    let out = scratch.0.join("results");
    let with = simulate("tests/data/hostile/scenario/short_run.toml", &out, &[]);
    assert!(
        with.status.success(),
        "{}",
        String::from_utf8_lossy(&with.stderr)
    );
    assert!(names_in(&out).iter().any(|n| n.ends_with(".png")));
    let without = simulate(
        "tests/data/hostile/scenario/short_run.toml",
        &out,
        &["--no-plots"],
    );
    assert!(
        without.status.success(),
        "{}",
        String::from_utf8_lossy(&without.stderr)
    );
    assert_eq!(
        names_in(&out),
        [".vdc-results", "summary.json", "trajectory.csv"]
    );
    assert_eq!(names_in(&scratch.0), ["results"]);
}

#[test]
fn a_folder_this_program_did_not_write_is_refused_unless_forced() {
    let scratch = Scratch::new("foreign");
    std::fs::write(scratch.0.join("notes.txt"), "mine").unwrap();
    let refused = simulate(
        "tests/data/hostile/scenario/short_run.toml",
        &scratch.0,
        &["--no-plots"],
    );
    assert_error(
        &refused,
        &format!(
            "{}: cannot write: holds 'notes.txt', which an earlier run of this program did not write; choose another folder, or pass --force to replace the folder and everything in it",
            scratch.0.display()
        ),
    );
    assert_eq!(
        std::fs::read_to_string(scratch.0.join("notes.txt")).unwrap(),
        "mine"
    );
    let forced = simulate(
        "tests/data/hostile/scenario/short_run.toml",
        &scratch.0,
        &["--no-plots", "--force"],
    );
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
    assert_eq!(
        names_in(&scratch.0),
        [".vdc-results", "summary.json", "trajectory.csv"]
    );
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_as_the_results_folder_is_refused() {
    let scratch = Scratch::new("link");
    let real = scratch.0.join("real");
    std::fs::create_dir(&real).unwrap();
    let link = scratch.0.join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    for extra in [&["--no-plots"][..], &["--no-plots", "--force"]] {
        let out = simulate("tests/data/hostile/scenario/short_run.toml", &link, extra);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("symbolic link") || err.contains("not a folder"),
            "{err}"
        );
    }
    assert!(names_in(&real).is_empty());
}

#[test]
fn a_name_with_a_line_break_is_refused_in_one_line() {
    let file = "tests/data/hostile/urdf/name_with_line_break.urdf";
    assert_error(
        &vdc(&["inspect", file], b""),
        &format!(
            "{file}: <link> at line 5: attribute 'name' = \"a\\u{{a}}b\" holds a control character (a line break, tab or other) or an entity, which a name may not"
        ),
    );
}

/// Resident memory of a process in kB, from `/proc/<pid>/status`.
fn resident_kb(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
fn a_long_stream_runs_in_constant_memory() {
    // 200 000 states (about 90 MB of input and 300 MB of output) through one `vdc dynamics`; the
    // resident memory after 20 000 states and at the end must agree within 2 MB (measured: 6372 kB at both).
    let mut child = Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(["dynamics", DUAL_ARM])
        .current_dir(root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the vdc binary runs");
    let pid = child.id();
    if resident_kb(pid).is_none() {
        let _ = child.kill();
        let _ = child.wait();
        return;
    }
    let mut input = child.stdin.take().expect("stdin is piped");
    let mut output = child.stdout.take().expect("stdout is piped");
    let reader = std::thread::spawn(move || {
        let mut buffer = vec![0u8; 1 << 16];
        let mut lines = 0usize;
        loop {
            match std::io::Read::read(&mut output, &mut buffer) {
                Ok(0) | Err(_) => return lines,
                Ok(n) => lines += buffer[..n].iter().filter(|&&b| b == b'\n').count(),
            }
        }
    });
    let joints = [
        "left_joint1",
        "left_joint2",
        "left_joint3",
        "right_joint1",
        "right_joint2",
        "right_joint3",
    ];
    let mut early = 0;
    for k in 0..200_000u32 {
        let value = |offset: u32| f64::from((k + offset) % 1000) / 500.0 - 1.0;
        let map = |offset: u32| {
            joints
                .iter()
                .enumerate()
                .map(|(j, name)| format!("\"{name}\":{}", value(offset + j as u32)))
                .collect::<Vec<_>>()
                .join(",")
        };
        let line = format!(
            "{{\"q\":{{{}}},\"qd\":{{{}}},\"qdd\":{{{}}}}}\n",
            map(0),
            map(7),
            map(13)
        );
        input.write_all(line.as_bytes()).unwrap();
        if k == 20_000 {
            input.flush().unwrap();
            std::thread::sleep(std::time::Duration::from_millis(200));
            early = resident_kb(pid).unwrap_or(0);
        }
    }
    input.flush().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(200));
    let late = resident_kb(pid).unwrap_or(0);
    drop(input);
    let lines = reader.join().unwrap();
    let status = child.wait().unwrap();
    assert!(status.success());
    assert_eq!(lines, 200_000);
    eprintln!("resident memory: {early} kB after 20 000 states, {late} kB after 200 000");
    assert!(early > 0);
    assert!(
        late <= early + 2048,
        "resident memory grew from {early} kB to {late} kB"
    );
}
