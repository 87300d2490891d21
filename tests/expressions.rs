//! Desired-trajectory formulas through scenario files: the formulas that symbolic differentiation
//! could not take (long products, flat sums, Fourier series) run, and the faulty ones — a derivative
//! that is infinite at the start, a megabyte of text, control characters — give one line naming the
//! file and the key, quoting at most 80 characters and never a control byte.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "vdc-expressions-test-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const JOINTS: [&str; 6] = [
    "left_joint1",
    "left_joint2",
    "left_joint3",
    "right_joint1",
    "right_joint2",
    "right_joint3",
];

/// A scenario for the paper's dual-arm robot running 10 ms, with `desired` for each joint (TOML
/// basic-string content, written as given) and `extra` lines at the top.
fn scenario(dir: &Path, name: &str, extra: &str, desired: &[String; 6]) -> PathBuf {
    let robot = root().join("robots/dual_arm_3link/robot.urdf");
    let mut text = format!(
        "{extra}robot = {:?}\nduration = 0.01\ncontrol_rate = 1000.0\ngravity = [0.0, 0.0, 0.0]\n",
        robot.display().to_string()
    );
    for (joint, formula) in JOINTS.iter().zip(desired) {
        text.push_str(&format!("[joints.{joint}]\ndesired = \"{formula}\"\n"));
    }
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn simulate(dir: &Path, path: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(["simulate", path.to_str().unwrap(), "--no-plots", "--out"])
        .arg(dir.join("out"))
        .output()
        .expect("the vdc binary runs")
}

/// The one error line of a run that must fail with status 2.
fn error_line(dir: &Path, path: &Path) -> String {
    let run = simulate(dir, path);
    let stderr = String::from_utf8(run.stderr).expect("stderr is UTF-8");
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        !stderr.trim_end().chars().any(char::is_control),
        "{stderr:?}"
    );
    stderr.trim_end().to_owned()
}

fn all(formula: &str) -> [String; 6] {
    std::array::from_fn(|_| formula.to_owned())
}

#[test]
fn formulas_that_amplified_symbolic_derivatives_run() {
    let dir = scratch("large");
    // The 21 KB scenario: per joint 0.1 times a product of 250 cosines.
    let products: [String; 6] = std::array::from_fn(|j| {
        let factors: Vec<String> = (1..=250)
            .map(|k| format!("cos({:.4}*t)", 0.001 * k as f64 + 0.0001 * j as f64))
            .collect();
        format!("0.1*{}", factors.join("*"))
    });
    let flat_sum = format!("0.001*({})", vec!["t"; 257].join("+"));
    let fourier = (1..=300)
        .map(|k| format!("0.01/{k}*sin({k}*t)"))
        .collect::<Vec<_>>()
        .join(" + ");
    let cases = [
        ("products", products),
        ("flat_sum", all(&flat_sum)),
        ("fourier", all(&fourier)),
    ];
    for (name, desired) in cases {
        let path = scenario(&dir, name, "", &desired);
        if name == "products" {
            let size = std::fs::metadata(&path).unwrap().len();
            assert!((21_000..23_000).contains(&size), "{size} bytes");
        }
        let run = simulate(&dir, &path);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(run.status.success(), "{name}: {stderr}");
        assert!(dir.join("out/summary.json").is_file(), "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_infinite_initial_velocity_names_the_file_and_the_key() {
    let dir = scratch("sqrt");
    let mut desired = all("0");
    desired[1] = "sqrt(t)".to_owned();
    let path = scenario(&dir, "sqrt", "", &desired);
    assert_eq!(
        error_line(&dir, &path),
        format!(
            "error: {}: line 8: joints.left_joint2.desired: the velocity of expression \"sqrt(t)\" is not \
             finite at t = 0 s (it gives inf)",
            path.display()
        )
    );
    // t^1.5 starts at rest, but its acceleration 0.75/√t is infinite at t = 0.
    desired[1] = "t^1.5".to_owned();
    let path = scenario(&dir, "power", "", &desired);
    assert!(error_line(&dir, &path).ends_with(
        "joints.left_joint2.desired: the acceleration of expression \"t^1.5\" is not finite \
             at t = 0 s (it gives inf)"
    ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_megabyte_expression_is_quoted_by_80_characters_around_the_fault() {
    let dir = scratch("megabyte");
    let mut desired = all("0");
    desired[0] = format!("{}x", "0.5*t + ".repeat(125_000));
    let path = scenario(&dir, "megabyte", "", &desired);
    let line = error_line(&dir, &path);
    let quoted = line
        .split('"')
        .nth(1)
        .unwrap_or_else(|| panic!("no quoted expression in {line}"));
    assert!(quoted.chars().count() <= 80, "{quoted}");
    assert!(
        line.contains(
            ": joints.left_joint1.desired: unknown variable 'x' at column 1000001 in expression \"…"
        ),
        "{line}"
    );
    assert!(
        line.len() < 300 + path.display().to_string().len(),
        "{line}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn control_characters_are_escaped_not_echoed() {
    let dir = scratch("escape");
    // A raw ESC byte in the TOML text (not allowed in a TOML string).
    let path = scenario(&dir, "raw_toml", "name = \"red \u{1b}[31m\"\n", &all("0"));
    let line = error_line(&dir, &path);
    assert!(
        line.contains("line 1 `name = \"red \\u{1b}[31m\"`"),
        "{line}"
    );
    // An ESC written as a TOML escape ends up in the expression itself.
    let mut desired = all("0");
    desired[2] = "t + \\u001b[2J".to_owned();
    let path = scenario(&dir, "in_expression", "", &desired);
    assert_eq!(
        error_line(&dir, &path),
        format!(
            "error: {}: line 10: joints.left_joint3.desired: syntax error in expression \
             \"t + \\u{{1b}}[2J\": unexpected character '\\u{{1b}}' at column 5",
            path.display()
        )
    );
    let _ = std::fs::remove_dir_all(&dir);
}
