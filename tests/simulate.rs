//! `vdc simulate` end to end: the paper's scenario meets its targets and writes every output; the
//! four-arm spatial robot tracks with the same binary; bad scenarios exit with status 2 and one line that
//! names the key.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The paper scenario's worst certificate residual, measured.
const MEASURED_PAPER_RESIDUAL: f64 = 1.44e-13;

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

/// `trajectory.csv` as numbers, with its header split into column names.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

fn parse_csv(csv: &str) -> Table {
    let mut lines = csv.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|line| line.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    Table { header, rows }
}

/// The CSV and the summary come from two code paths (the recorder formats every step; the simulator
/// keeps running statistics): per joint, `error = q_d - q` in every row (numbers are written shortest
/// round-trip, so exactly), rows one control period apart, and the summary's maxima, tail maximum (second
/// half of the run) and RMS error are those of the CSV's columns.
fn check_csv_against_summary(csv: &str, summary: &Value, period: f64) {
    let table = parse_csv(csv);
    let duration = summary["duration"].as_f64().unwrap();
    assert_eq!(table.rows.len() as u64, summary["steps"].as_u64().unwrap());
    for (k, row) in table.rows.iter().enumerate() {
        assert_eq!(row.len(), table.header.len(), "row {k}");
        assert!(
            (row[0] - k as f64 * period).abs() < 1e-9,
            "row {k}: t = {}",
            row[0]
        );
    }
    for (name, stats) in summary["joints"].as_object().unwrap() {
        let column = |field: &str| {
            table
                .header
                .iter()
                .position(|h| h.starts_with(&format!("{name}.{field} ")))
                .unwrap_or_else(|| panic!("no column {name}.{field}"))
        };
        let (q, q_d, error, tau) = (column("q"), column("q_d"), column("error"), column("tau"));
        let (mut max_error, mut max_tail, mut max_tau, mut squares) = (0.0f64, 0.0f64, 0.0f64, 0.0);
        for row in &table.rows {
            assert_eq!(row[error], row[q_d] - row[q], "{name} at t = {}", row[0]);
            max_error = max_error.max(row[error].abs());
            if row[0] >= 0.5 * duration {
                max_tail = max_tail.max(row[error].abs());
            }
            max_tau = max_tau.max(row[tau].abs());
            squares += row[error] * row[error];
        }
        let field = |key: &str| stats[key].as_f64().unwrap();
        assert_eq!(field("max_abs_error"), max_error, "{name}");
        assert_eq!(field("max_abs_error_tail"), max_tail, "{name}");
        assert_eq!(field("max_abs_torque"), max_tau, "{name}");
        let rms = (squares / table.rows.len() as f64).sqrt();
        assert!(
            (field("rms_error") - rms).abs() <= 1e-12 * rms,
            "{name}: {rms}"
        );
    }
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
    assert_eq!(stability["holds"], true, "{stability}");
    assert_eq!(stability["theta_in_bounds"], true);
    assert!(stability["first_parameter_outside"].is_null());
    // Measured on this scenario: worst residual 1.44e-13 (body right_link2, t = 7.7 s), rounding,
    // against a tolerance of 1.28e-2 (2.57e-7 when the bound itself was integrated against the exact
    // Δν); all increases of ν_total together 1.26e-3 of the largest kinetic error energy.
    let worst = stability["worst_residual"].as_f64().unwrap();
    assert!(
        worst < 3.0 * MEASURED_PAPER_RESIDUAL,
        "worst_residual {worst}"
    );
    assert!(worst < stability["residual_tolerance"].as_f64().unwrap());
    let cumulative = stability["cumulative_increase"].as_f64().unwrap();
    assert!(
        (0.0..3.7e-3).contains(&cumulative),
        "cumulative_increase {cumulative}"
    );
    assert!(stability["nu_final"].as_f64().unwrap() < stability["nu_initial"].as_f64().unwrap());
    let verdict = String::from_utf8_lossy(&run.stdout);
    assert!(
        verdict
            .lines()
            .last()
            .unwrap()
            .contains("certificate holds"),
        "{verdict}"
    );
    let nu = |key: &str| stability[key].as_f64().unwrap();
    assert!(nu("nu_final") < nu("nu_initial"));
    assert!(nu("nu_max") >= nu("nu_initial") && nu("nu_max") >= nu("nu_final"));
    // The relative increases are the absolute ones over the largest kinetic error energy.
    let energy = nu("max_kinetic_error_energy");
    assert!(
        (nu("max_step_increase") * energy - nu("max_step_increase_absolute")).abs()
            <= 1e-12 * energy
    );
    assert!(
        (nu("cumulative_increase") * energy - nu("cumulative_increase_absolute")).abs()
            <= 1e-12 * energy
    );
    assert_eq!(stability["steps"], 20001);
    assert!(nu("max_gross_power") > 0.0);
    assert_eq!(s["robot"], "dual_arm_3link");
    assert_eq!(s["adaptive"], true);
    assert_eq!(s["control_rate"], 1000.0);
    assert_eq!(s["scenario"], "dual_arm_3link paper experiment");
    assert!(s["wall_time_s"].as_f64().unwrap() > 0.0);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t [s],left_joint1.q [rad],left_joint1.q_d [rad],left_joint1.error [rad],left_joint1.qd [rad/s],left_joint1.tau [N·m]"));
    assert_eq!(csv.lines().count(), 20002);
    check_csv_against_summary(&csv, &s, 0.001);
    // The desired column is the scenario's formula, evaluated here.
    let pi = std::f64::consts::PI;
    let table = parse_csv(&csv);
    let column = |name: &str| table.header.iter().position(|h| h == name).unwrap();
    let (t, q_d) = (column("t [s]"), column("right_joint2.q_d [rad]"));
    for row in &table.rows {
        let expected = pi / 8.0 - pi / 8.0 * (pi * row[t] / 5.0 - pi / 2.0).sin();
        assert!((row[q_d] - expected).abs() < 1e-12, "t = {}", row[t]);
    }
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

/// `--non-adaptive` freezes the estimates whatever the scenario says, and `--no-certificate` drops the
/// certificate without touching the run: the same trajectory file, bit for bit, as the certified run.
#[test]
fn the_non_adaptive_and_no_certificate_flags_do_what_they_say() {
    let dir = scratch("flags");
    let short = broken(&dir, "short", |s| {
        s.replace("duration = 20.0", "duration = 2.0")
    });
    let run = |name: &str, flags: &[&str]| -> (Value, String) {
        let out = dir.join(name);
        let mut args = vec![
            "simulate",
            short.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ];
        args.extend_from_slice(flags);
        let result = vdc(&args);
        assert!(
            result.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&result.stderr)
        );
        let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        (summary(&out), csv)
    };
    let (adaptive, adaptive_csv) = run("adaptive", &[]);
    let (frozen, frozen_csv) = run("frozen", &["--non-adaptive"]);
    let (uncertified, uncertified_csv) = run("uncertified", &["--no-certificate"]);
    assert_eq!(adaptive["adaptive"], true);
    assert_eq!(frozen["adaptive"], false);
    assert_eq!(uncertified["stability"], Value::Null);
    assert!(adaptive["stability"].is_object());
    assert_eq!(uncertified_csv, adaptive_csv);
    check_csv_against_summary(&frozen_csv, &frozen, 0.001);
    // Frozen estimates leave the parameter term Σ (θ - θ̂)²/(2ρ) out of ν: the runs start on the same
    // trajectory with the same velocity errors, so ν(0) differs by exactly that term, which is positive
    // for estimates that start at half the true values.
    let nu = |s: &Value| s["stability"]["nu_initial"].as_f64().unwrap();
    assert!(
        nu(&adaptive) > nu(&frozen),
        "{} vs {}",
        nu(&adaptive),
        nu(&frozen)
    );
    assert_ne!(frozen_csv, adaptive_csv);
    let _ = std::fs::remove_dir_all(&dir);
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
            "initial_outside_bounds",
            Box::new(|s| s.replace("lower_fraction = 0.1", "lower_fraction = 1.5")),
            "adaptation",
        ),
        (
            "gravity_of_two",
            Box::new(|s| s.replace("gravity = [0.0, 0.0, 0.0]", "gravity = [0.0, 0.0]")),
            "gravity",
        ),
        (
            "controller_gravity_of_two",
            Box::new(|s| {
                s.replace(
                    "parameterization = ",
                    "gravity = [1.0, 2.0]\nparameterization = ",
                )
            }),
            "controller.gravity",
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

/// Runs a 2 s variant of the paper's scenario; returns (stderr, last line of stdout, summary).
fn certify_variant(
    dir: &Path,
    name: &str,
    edit: impl Fn(&str) -> String,
) -> (String, String, Value) {
    let path = broken(dir, name, |s| {
        edit(&s.replace("duration = 20.0", "duration = 2.0"))
    });
    let out = dir.join(name);
    let run = vdc(&[
        "simulate",
        path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr).to_string();
    assert!(run.status.success(), "{name}: {stderr}");
    let stdout = String::from_utf8_lossy(&run.stdout).to_string();
    let last = stdout.lines().last().unwrap_or("").to_string();
    (stderr, last, summary(&out)["stability"].clone())
}

#[test]
fn the_certificate_verdict_names_what_breaks_the_theorem() {
    let dir = scratch("verdict");
    // Bounds that leave out the true parameters: accepted with a warning, and the certificate fails on
    // the first parameter outside.
    let (stderr, last, stability) = certify_variant(&dir, "narrow", |s| {
        s.replace("upper_fraction = 10.0", "upper_fraction = 0.9")
    });
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("warning: ") && stderr.contains("adaptation"),
        "{stderr}"
    );
    assert!(last.contains("certificate fails"), "{last}");
    assert!(last.contains("body left_link1: m"), "{last}");
    assert_eq!(stability["holds"], false);
    assert_eq!(stability["theta_in_bounds"], false);
    assert_eq!(
        stability["first_parameter_outside"]["name"],
        "body left_link1: m"
    );
    // The controller told of a gravity in the robot's plane that the plant does not have.
    let (stderr, last, stability) = certify_variant(&dir, "gravity", |s| {
        s.replace(
            "parameterization = ",
            "gravity = [0.0, -9.81, 0.0]\nparameterization = ",
        )
    });
    assert!(stderr.is_empty(), "{stderr}");
    assert!(
        last.contains("certificate fails at subsystem body "),
        "{last}"
    );
    assert_eq!(stability["holds"], false);
    assert_eq!(stability["theta_in_bounds"], true);
    // The same scenario with the controller's gravity equal to the plant's holds.
    let (_, last, stability) = certify_variant(&dir, "same_gravity", |s| {
        s.replace(
            "parameterization = ",
            "gravity = [0.0, 0.0, 0.0]\nparameterization = ",
        )
    });
    assert!(last.contains("certificate holds"), "{last}");
    assert_eq!(stability["holds"], true);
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
    // The warning names the gain that limits the loop and a safe value; the error names the cause.
    assert!(
        lines[0].contains("limited by the k_body of link") && lines[0].contains("safe below"),
        "{stderr}"
    );
    assert!(lines[1].contains("cause: the gains"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
