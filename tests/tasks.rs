//! Tasks in space (`[tasks.NAME]`) end to end on the four-arm robot: a hand draws a 6-D circle while
//! another holds its pose (adaptive from half the parameters, gravity on, 1 kHz) and the certificate
//! holds; an arm driven out through its stretched, singular configuration and back stays finite, keeps
//! its joint rates bounded and recovers; the same table tracks on robots it was not written for (Panda,
//! Romeo, TIAGo) with the default gains; a run draws each task's paths and pose errors; waypoints with
//! times are followed through; the paper's robot tracks its Fig. 8 end-effector paths given as planar
//! tasks (x, y, yaw); bad task tables are errors naming the key and its line.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;
use vdc::dynamics::task_space::{Task, TaskSettings};
use vdc::dynamics::trajectory::{ClosureTask, TaskState};
use vdc::dynamics::{Plant, VdcController, simulate};
use vdc::graph::KinematicsWorkspace;
use vdc::scenario::Scenario;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn circle_scenario() -> PathBuf {
    root().join("robots/quad_arm_torso/task_circle.toml")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vdc-tasks-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Column `name` of a CSV table.
fn column(header: &[&str], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = header
        .iter()
        .position(|h| h.starts_with(&format!("{name} ")))
        .unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| r[k]).collect()
}

#[test]
fn a_hand_draws_a_circle_while_another_holds_its_pose() {
    let out = scratch("circle");
    let run = Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(["simulate", circle_scenario().to_str().unwrap(), "--out"])
        .arg(&out)
        .arg("--no-plots")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["stability"]["holds"], true,
        "{}",
        summary["stability"]
    );
    let tasks = summary["tasks"].as_object().unwrap();
    assert_eq!(tasks.len(), 2);
    // A joint a task drives names its task and reports no joint errors (its desired position is only
    // the measured one); the other arms' joints keep theirs, and the printed worst joint is one of them.
    let joints = summary["joints"].as_object().unwrap();
    let driven = &joints["arm1_joint4"];
    assert_eq!(driven["task"], "arm1", "{driven}");
    assert!(driven.get("rms_error").is_none(), "{driven}");
    assert!(driven["max_abs_torque"].as_f64().unwrap() > 0.0, "{driven}");
    assert_eq!(joints["arm2_joint1"]["task"], "arm2");
    let free = &joints["arm3_joint4"];
    assert!(free.get("task").is_none(), "{free}");
    assert!(free["max_abs_error_tail"].as_f64().unwrap() > 0.0, "{free}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    let worst = stdout
        .lines()
        .find(|l| l.starts_with("largest tracking error over the second half: "))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        worst.contains("(arm3_") || worst.contains("(arm4_"),
        "the worst joint is one without a task: {worst}"
    );
    // The printed outcome names each task with the summary's tail errors.
    let line = stdout
        .lines()
        .find(|l| l.starts_with("task arm1: over the second half within "))
        .unwrap_or_else(|| panic!("{stdout}"));
    let printed = format!(
        "{:.3e} m",
        tasks["arm1"]["max_position_error_tail_m"].as_f64().unwrap()
    );
    assert!(line.contains(&printed), "{line}");
    for (name, s) in tasks {
        let position = s["max_position_error_tail_m"].as_f64().unwrap();
        let orientation = s["max_orientation_error_tail_rad"].as_f64().unwrap();
        let manipulability = s["min_manipulability"].as_f64().unwrap();
        eprintln!(
            "{name}: tail {position:e} m, {orientation:e} rad, manipulability {manipulability}"
        );
        // The targets: below 1 mm and 1 mrad in the tail (the run's second half). Measured: arm1
        // 3.7e-4 m and 6.1e-4 rad, arm2 1.2e-7 m and 1.8e-7 rad.
        assert!(position < 1e-3 && orientation < 1e-3, "{name}: {s}");
        assert!(manipulability > 0.0);
    }
    // The CSV's desired path is the scenario's circle about the hand's start, and its errors are the
    // summary's.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let time = column(&header, &rows, "t");
    let (x_d, y_d, z_d) = (
        column(&header, &rows, "arm1.x_d"),
        column(&header, &rows, "arm1.y_d"),
        column(&header, &rows, "arm1.z_d"),
    );
    let (x, y, z) = (
        column(&header, &rows, "arm1.x"),
        column(&header, &rows, "arm1.y"),
        column(&header, &rows, "arm1.z"),
    );
    let mut squares = 0.0;
    for k in 0..rows.len() {
        let t = time[k];
        let phi = 2.0 * std::f64::consts::PI / 5.0 * (t - 0.5 * (1.0 - (-2.0 * t).exp()));
        assert!(
            (x_d[k] - x_d[0] - 0.08 * (phi.cos() - 1.0)).abs() < 1e-12,
            "t = {t}"
        );
        assert!(
            (y_d[k] - y_d[0] - 0.08 * phi.sin()).abs() < 1e-12,
            "t = {t}"
        );
        assert!((z_d[k] - z_d[0]).abs() < 1e-12, "t = {t}");
        squares += (x_d[k] - x[k]).powi(2) + (y_d[k] - y[k]).powi(2) + (z_d[k] - z[k]).powi(2);
    }
    // The start is where the hand is.
    assert!((x_d[0] - x[0]).abs() < 1e-12 && (z_d[0] - z[0]).abs() < 1e-12);
    let rms = (squares / rows.len() as f64).sqrt();
    let reported = tasks["arm1"]["rms_position_error_m"].as_f64().unwrap();
    assert!(
        (rms - reported).abs() <= 1e-9 * reported.max(1e-12),
        "{rms} vs {reported}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// `s(t) = 0.5 A (1 − cos(π t / T))` out and back over `2T`, then 0: the distance along the arm.
fn out_and_back(t: f64, amplitude: f64, half: f64) -> [f64; 3] {
    if t >= 2.0 * half {
        return [0.0; 3];
    }
    let w = std::f64::consts::PI / half;
    let (s, c) = (w * t).sin_cos();
    [
        0.5 * amplitude * (1.0 - c),
        0.5 * amplitude * w * s,
        0.5 * amplitude * w * w * c,
    ]
}

/// What a run of arm 1's hand driven `amplitude` metres out along the line from its shoulder and back
/// showed: the largest joint rate of the arm, the smallest manipulability, the largest damping, the
/// largest pose error (m + rad) while out, and after 2 s back.
#[derive(Debug)]
struct Stretch {
    max_rate: f64,
    min_manipulability: f64,
    max_damping: f64,
    error_out: f64,
    error_recovered: f64,
}

fn stretch(amplitude: f64, settings: TaskSettings) -> Stretch {
    let mut scenario = Scenario::load(&circle_scenario()).unwrap();
    scenario.simulation.duration = 12.0;
    let model = scenario.plant.model().clone();
    let mut ws = KinematicsWorkspace::new(&model);
    let start = ws
        .frame_placement(&model, &scenario.initial_q, "arm1_tool")
        .unwrap();
    let shoulder = ws
        .frame_placement(&model, &scenario.initial_q, "arm1_link2")
        .unwrap();
    // Out along the line from the shoulder to the hand, orientation held, back by t = 8 s, then 4 s to
    // recover.
    let along = (start.translation - shoulder.translation).normalize();
    let pose = ClosureTask::new(move |t: f64| {
        let [s, v, a] = out_and_back(t, amplitude, 4.0);
        TaskState {
            position: start.translation + along * s,
            velocity: along * v,
            acceleration: along * a,
            ..TaskState::at_rest(&start)
        }
    });
    let mut controller = VdcController::new(
        scenario.controller_robot(),
        scenario.controller.clone(),
        std::mem::take(&mut scenario.trajectories),
    )
    .unwrap();
    let task = Task::new(&model, "arm1", "arm1_tool", Box::new(pose), settings).unwrap();
    controller.add_task(task, &scenario.initial_q).unwrap();
    let mut plant = Plant::new(
        scenario.plant.clone(),
        &scenario.initial_q,
        &scenario.initial_qd,
    )
    .unwrap();
    let arm: Vec<usize> = controller.tasks()[0].joints().to_vec();
    let mut m = Stretch {
        max_rate: 0.0,
        min_manipulability: f64::INFINITY,
        max_damping: 0.0,
        error_out: 0.0,
        error_recovered: 0.0,
    };
    let summary = simulate(
        &mut plant,
        &mut controller,
        &scenario.simulation,
        &mut |r| {
            let status = r.controller.tasks()[0].status();
            for &j in &arm {
                assert!(r.qd[j].is_finite() && r.controller.snapshot().qdd_r[j].is_finite());
                m.max_rate = m.max_rate.max(r.qd[j].abs());
            }
            m.min_manipulability = m.min_manipulability.min(status.manipulability);
            m.max_damping = m.max_damping.max(status.damping);
            let error = status.position_error.norm() + status.orientation_error.norm();
            if r.time < 8.0 {
                m.error_out = m.error_out.max(error);
            } else if r.time >= 10.0 {
                m.error_recovered = m.error_recovered.max(error);
            }
        },
    )
    .unwrap();
    assert_eq!(summary.steps, 12_001);
    eprintln!("{amplitude} m out, {settings:?}: {m:?}");
    m
}

#[test]
fn an_arm_driven_through_its_stretched_singularity_stays_bounded_and_recovers() {
    // 0.3 m out: past the arm's reach, so the hand stops with the arm stretched straight (the elbow's
    // singular configuration) while the target moves on, and comes back.
    let m = stretch(0.3, TaskSettings::default());
    // It reached the singular configuration: the damping came on (up to its 0.04), the manipulability
    // fell from 0.011 to 5.4e-4, and the target out of reach left 0.15 m of error. Measured so.
    assert!(m.max_damping > 0.02 && m.min_manipulability < 2e-3, "{m:?}");
    assert!(m.error_out > 5e-2, "{m:?}");
    // Bounded joint rates: measured 5.3 rad/s (above the URDF velocity limits of 2.2–3 rad/s, which
    // the simulator does not enforce; the damping bounds the rates along the lost direction by
    // |w| / (2 μ_max)); tolerance 16 rad/s.
    assert!(m.max_rate < 16.0, "{m:?}");
    // Recovered: 2 s after the target is back in reach. Measured 1.0e-4 (m + rad); tolerance 3e-4.
    assert!(m.error_recovered < 3e-4, "{m:?}");
}

/// The circle scenario with `edit` applied to its text, written into `dir` as `name.toml` with the robot's
/// path made absolute; returns its path.
fn write_edited(dir: &Path, name: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let text = std::fs::read_to_string(circle_scenario()).unwrap();
    let text = edit(&text).replace(
        "robot = \"robot.urdf\"",
        &format!(
            "robot = {:?}",
            root()
                .join("robots/quad_arm_torso/robot.urdf")
                .display()
                .to_string()
        ),
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// `vdc simulate SCENARIO --out OUT` plus `extra`; its standard output, once it succeeded.
fn simulate_ok(scenario: &Path, out: &Path, extra: &[&str]) -> String {
    let run = Command::new(env!("CARGO_BIN_EXE_vdc"))
        .args(["simulate", scenario.to_str().unwrap(), "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    String::from_utf8_lossy(&run.stdout).into_owned()
}

/// The header and the rows of numbers of `trajectory.csv` in `out`.
fn read_csv(out: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_run_draws_each_tasks_paths_and_pose_errors() {
    let dir = scratch("figures");
    let scenario = write_edited(&dir, "short", |t| {
        t.replace("duration = 10.0", "duration = 0.4")
    });
    let out = dir.join("out");
    simulate_ok(&scenario, &out, &[]);
    for task in ["arm1", "arm2"] {
        let paths = std::fs::read_to_string(out.join(format!("task_paths_{task}.svg"))).unwrap();
        for plane in ["x–y", "x–z", "y–z"] {
            let title = format!("task {task}: path in the world {plane} plane");
            assert!(paths.contains(&title), "{task}: no panel {title:?}");
        }
        assert!(
            paths.contains(&format!("{task} desired")) && paths.contains(&format!("{task} actual"))
        );
        let errors = std::fs::read_to_string(out.join(format!("task_errors_{task}.svg"))).unwrap();
        assert!(
            errors.contains(&format!("task {task}: position error p_d − p")),
            "{task}"
        );
        assert!(
            errors.contains(&format!("task {task}: orientation error log(R_d Rᵀ)")),
            "{task}"
        );
        for stem in [format!("task_paths_{task}"), format!("task_errors_{task}")] {
            let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
            assert!(
                png.starts_with(b"\x89PNG") && png.len() > 10_000,
                "{stem}: {} bytes",
                png.len()
            );
            // Curves, not only axes: the moving hand's path has many points (the held one's too: its
            // actual path wanders by round-off, which the axes' padding still spreads).
            let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
            assert!(
                svg.matches("<polyline").count() >= 4,
                "{stem}: too few curves"
            );
        }
    }
    // The CSV's orientation errors are the summary's: the largest norm over the second half.
    let (header, rows) = read_csv(&out);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let e: Vec<Vec<f64>> = ["x", "y", "z"]
        .iter()
        .map(|a| column(&header, &rows, &format!("arm1.orientation_error_{a}")))
        .collect();
    let tail = rows.len() / 2;
    let largest = (tail..rows.len())
        .map(|k| (e[0][k].powi(2) + e[1][k].powi(2) + e[2][k].powi(2)).sqrt())
        .fold(0.0, f64::max);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let reported = summary["tasks"]["arm1"]["max_orientation_error_tail_rad"]
        .as_f64()
        .unwrap();
    assert!(
        largest > 0.0 && (largest - reported).abs() <= 1e-12 * reported,
        "{largest} vs {reported}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Arm 1's hand through four waypoints relative to its start (m and rad, world axes).
const WAYPOINTS: &str = r#"relative = true
waypoints = [
    { t = 0.0, position = [0.0, 0.0, 0.0], rpy = [0.0, 0.0, 0.0] },
    { t = 1.5, position = [0.04, 0.02, 0.0], rpy = [0.1, 0.0, 0.0] },
    { t = 3.0, position = [0.06, -0.02, 0.02], rpy = [0.1, -0.08, 0.2] },
    { t = 4.5, position = [0.0, 0.0, 0.0], rpy = [0.0, 0.0, 0.0] },
]
"#;

#[test]
fn a_hand_passes_through_its_waypoints() {
    let dir = scratch("waypoints");
    let scenario = write_edited(&dir, "waypoints", |t| {
        let start = t.find("[tasks.arm1]").unwrap();
        let end = t.find("# No position, no angles").unwrap();
        format!("{}[tasks.arm1]\n{WAYPOINTS}\n{}", &t[..start], &t[end..])
            .replace("duration = 10.0", "duration = 6.0")
    });
    let out = dir.join("out");
    simulate_ok(&scenario, &out, &["--no-plots"]);
    let (header, rows) = read_csv(&out);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let time = column(&header, &rows, "t");
    let desired: Vec<Vec<f64>> = ["x_d", "y_d", "z_d"]
        .iter()
        .map(|a| column(&header, &rows, &format!("arm1.{a}")))
        .collect();
    // The desired path passes through each waypoint, as a displacement from the start.
    for (t, p) in [
        (1.5, [0.04, 0.02, 0.0]),
        (3.0, [0.06, -0.02, 0.02]),
        (4.5, [0.0, 0.0, 0.0]),
    ] {
        let k = time.iter().position(|&x| (x - t).abs() < 1e-9).unwrap();
        for a in 0..3 {
            assert!(
                (desired[a][k] - desired[a][0] - p[a]).abs() < 1e-12,
                "t = {t}, axis {a}"
            );
        }
    }
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let task = &summary["tasks"]["arm1"];
    let position = task["max_position_error_tail_m"].as_f64().unwrap();
    let orientation = task["max_orientation_error_tail_rad"].as_f64().unwrap();
    eprintln!("waypoints: tail {position:e} m, {orientation:e} rad");
    // Measured 2.1e-4 m and 1.41e-3 rad over the second half (the errors peak where the hand accelerates
    // most, near the waypoints, with the parameters still adapting); tolerance 3×.
    assert!(position < 6.3e-4 && orientation < 4.2e-3, "{task}");
    // The path starts and ends at rest: no velocity jump, which the certificate would see.
    assert_eq!(
        summary["stability"]["holds"], true,
        "{}",
        summary["stability"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A copy of the circle scenario with `edit` applied to its text, in a folder of its own (the robot's path
/// resolved from the original folder).
fn parse_edited(edit: impl Fn(&str) -> String) -> String {
    let text = std::fs::read_to_string(circle_scenario()).unwrap();
    let text = edit(&text).replace(
        "robot = \"robot.urdf\"",
        &format!(
            "robot = {:?}",
            root()
                .join("robots/quad_arm_torso/robot.urdf")
                .display()
                .to_string()
        ),
    );
    Scenario::parse(&text, Path::new("edited.toml"))
        .map(|_| "parsed".to_string())
        .unwrap_or_else(|e| e.to_string())
}

#[test]
fn bad_task_tables_name_the_key_and_its_line() {
    let desired = parse_edited(|t| {
        t.replace(
            "[joints.arm1_joint4]\ninitial = -1.2",
            "[joints.arm1_joint4]\ninitial = -1.2\ndesired = \"0.1*t\"",
        )
    });
    assert!(
        desired.contains(
            "joints.arm1_joint4.desired: joint 'arm1_joint4' is driven by task 'arm1' (tasks.arm1)"
        ),
        "{desired}"
    );
    assert!(desired.starts_with("edited.toml: line "), "{desired}");
    let no_arm = parse_edited(|t| t.replace("[tasks.arm2]", "[tasks.arm9]"));
    assert!(
        no_arm.contains("tasks.arm9: no frame given and robot 'quad_arm_torso' has no arm named 'arm9' (its arms: arm1, arm2, arm3, arm4)"),
        "{no_arm}"
    );
    let bad_frame = parse_edited(|t| t.replace("[tasks.arm2]", "[tasks.arm2]\nframe = \"hand\""));
    assert!(
        bad_frame.contains("tasks.arm2.frame: robot 'quad_arm_torso': no link named 'hand'"),
        "{bad_frame}"
    );
    let shared =
        parse_edited(|t| t.replace("[tasks.arm2]", "[tasks.arm2]\nframe = \"arm1_link4\""));
    assert!(
        shared.contains("joint 'arm1_joint1' is driven by task 'arm1' too"),
        "{shared}"
    );
    let two = parse_edited(|t| t.replace("    \"0\",\n]\nrpy", "]\nrpy"));
    assert!(
        two.contains("tasks.arm1.position: needs 3 formulas in t, got 2"),
        "{two}"
    );
    let formula = parse_edited(|t| {
        t.replace(
            "[tasks.arm2]",
            "[tasks.arm2]\nposition = [\"0\", \"sin(\", \"0\"]",
        )
    });
    assert!(
        formula.contains("tasks.arm2.position: entry 2: syntax error"),
        "{formula}"
    );
    let unknown = parse_edited(|t| t.replace("[tasks.arm2]", "[tasks.arm2]\nspeed = 1"));
    assert!(unknown.contains("unknown field `speed`"), "{unknown}");
    let lambda = parse_edited(|t| t.replace("[tasks.arm2]", "[tasks.arm2]\nlambda = -1"));
    assert!(lambda.contains("tasks.arm2.lambda"), "{lambda}");
    let rpy = parse_edited(|t| {
        t.replace(
            "[tasks.arm2]",
            "[tasks.arm2]\norientation = false\nrpy = [\"0\", \"0\", \"0\"]",
        )
    });
    assert!(
        rpy.contains("tasks.arm2.rpy: a position-only task"),
        "{rpy}"
    );
    assert_eq!(parse_edited(|t| t.to_string()), "parsed");
    // Waypoints instead of formulas.
    let with_waypoints = |list: &str| {
        parse_edited(|t| {
            t.replace(
                "[tasks.arm2]",
                &format!("[tasks.arm2]\nwaypoints = [\n{list}\n]"),
            )
        })
    };
    let good = "{ t = 0.0, position = [0.5, 0.0, 0.3] },\n{ t = 1.0, position = [0.5, 0.1, 0.3] },";
    assert_eq!(with_waypoints(good), "parsed");
    let unsorted = with_waypoints(
        "{ t = 0.0, rpy = [0.0, 0.0, 0.0] },\n{ t = 1.0, rpy = [0.0, 0.0, 0.1] },\n{ t = 0.5, rpy = [0.0, 0.0, 0.0] },",
    );
    assert!(
        unsorted
            .contains("tasks.arm2.waypoints[2].t: waypoint times must increase: 0.5 s follows 1 s"),
        "{unsorted}"
    );
    // The line named is the waypoint's own.
    let line = |text: &str| -> usize {
        let after = text.strip_prefix("edited.toml: line ").unwrap();
        after[..after.find(':').unwrap()].parse().unwrap()
    };
    let source = std::fs::read_to_string(circle_scenario()).unwrap();
    let arm2_line = source.lines().position(|l| l == "[tasks.arm2]").unwrap() + 1;
    assert_eq!(line(&unsorted), arm2_line + 4, "{unsorted}");
    let one = with_waypoints("{ t = 0.0, position = [0.5, 0.0, 0.3] },");
    assert!(
        one.contains("tasks.arm2.waypoints: needs at least 2 waypoints"),
        "{one}"
    );
    let both = parse_edited(|t| {
        t.replace(
            "[tasks.arm2]",
            &format!("[tasks.arm2]\nposition = [\"0\", \"0\", \"0\"]\nwaypoints = [\n{good}\n]"),
        )
    });
    assert!(
        both.contains("tasks.arm2.position: give either formulas (position, rpy) or waypoints (tasks.arm2.waypoints), not both"),
        "{both}"
    );
    let length = with_waypoints(
        "{ t = 0.0, position = [0.5, 0.0, 0.3] },\n{ t = 1.0, position = [0.5, 0.1] },",
    );
    assert!(
        length.contains("tasks.arm2.waypoints[1].position: needs 3 numbers, got 2"),
        "{length}"
    );
    let missing = with_waypoints(
        "{ t = 0.0, position = [0.5, 0.0, 0.3], rpy = [0.0, 0.0, 0.0] },\n{ t = 1.0, position = [0.5, 0.1, 0.3] },",
    );
    assert!(
        missing.contains("tasks.arm2.waypoints[1]: waypoint 1 has no rpy but waypoint 0 has one"),
        "{missing}"
    );
    let unknown_key = with_waypoints("{ t = 0.0, speed = 1.0 },\n{ t = 1.0 },");
    assert!(
        unknown_key.contains("unknown field `speed`"),
        "{unknown_key}"
    );
    // Axes.
    let axes = |list: &str| {
        parse_edited(|t| t.replace("[tasks.arm2]", &format!("[tasks.arm2]\naxes = [{list}]")))
    };
    assert_eq!(axes("\"x\", \"y\", \"yaw\""), "parsed");
    let unknown_axis = axes("\"x\", \"w\"");
    assert!(
        unknown_axis.contains("tasks.arm2.axes: unknown axis \"w\""),
        "{unknown_axis}"
    );
    let twice = axes("\"x\", \"x\"");
    assert!(
        twice.contains("tasks.arm2.axes: axis \"x\" is named twice"),
        "{twice}"
    );
    let none = axes("");
    assert!(none.contains("tasks.arm2.axes: names no row"), "{none}");
    let rotation_off = parse_edited(|t| {
        t.replace(
            "[tasks.arm2]",
            "[tasks.arm2]\norientation = false\naxes = [\"x\", \"yaw\"]",
        )
    });
    assert!(
        rotation_off.contains(
            "tasks.arm2.axes: a position-only task (orientation = false) follows no rotation"
        ),
        "{rotation_off}"
    );
    let angles_unused = parse_edited(|t| {
        t.replace(
            "[tasks.arm2]",
            "[tasks.arm2]\naxes = [\"x\", \"y\"]\nrpy = [\"0\", \"0\", \"0\"]",
        )
    });
    assert!(
        angles_unused.contains("tasks.arm2.rpy: a position-only task"),
        "{angles_unused}"
    );
}

/// A 5 cm circle of a hand (roll 0.1 rad with it) as a `[tasks.ARM]` table, from the start pose.
const HAND_CIRCLE: &str = r#"relative = true
position = [
    "0.05 * (cos(1.2566370614359172 * (t - 0.5 * (1 - exp(-2 * t)))) - 1)",
    "0.05 * sin(1.2566370614359172 * (t - 0.5 * (1 - exp(-2 * t))))",
    "0",
]
rpy = ["0.1 * sin(1.2566370614359172 * (t - 0.5 * (1 - exp(-2 * t))))", "0", "0"]
"#;

#[test]
fn unseen_robots_track_with_the_same_scenario_form_and_the_defaults() {
    // (robot, arm by its `vdc inspect` name, a bent start, measured tail position m and orientation rad).
    let cases = [
        (
            "panda",
            "panda",
            "panda_joint2 = -0.4\npanda_joint4 = -2.0\npanda_joint6 = 1.6",
            3.3e-5,
            1.4e-4,
        ),
        (
            "romeo",
            "l_wrist",
            "LElbowRoll = -1.0\nLShoulderPitch = 0.5",
            1.5e-4,
            4.5e-4,
        ),
        (
            "tiago",
            "arm",
            "arm_4_joint = 1.2\narm_2_joint = 0.3\ntorso_lift_joint = 0.15",
            4.5e-4,
            3.7e-4,
        ),
    ];
    let dir = scratch("unseen");
    for (robot, arm, start, position_measured, orientation_measured) in cases {
        let urdf = root().join(format!("tests/data/urdf/{robot}.urdf"));
        let joints: String = start
            .lines()
            .map(|l| {
                let (joint, value) = l.split_once(" = ").unwrap();
                format!("[joints.{joint}]\ninitial = {value}\n")
            })
            .collect();
        let text = format!(
            "robot = {:?}\nduration = 10.0\ncontrol_rate = 1000.0\n[adaptation]\ninitial_fraction = 0.5\n{joints}[tasks.{arm}]\n{HAND_CIRCLE}",
            urdf.display().to_string()
        );
        let scenario = dir.join(format!("{robot}.toml"));
        std::fs::write(&scenario, text).unwrap();
        let out = dir.join(robot);
        let run = Command::new(env!("CARGO_BIN_EXE_vdc"))
            .args([
                "simulate",
                scenario.to_str().unwrap(),
                "--no-plots",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{robot}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let summary: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(
            summary["stability"]["holds"], true,
            "{robot}: {}",
            summary["stability"]
        );
        let task = &summary["tasks"][arm];
        let position = task["max_position_error_tail_m"].as_f64().unwrap();
        let orientation = task["max_orientation_error_tail_rad"].as_f64().unwrap();
        eprintln!("{robot}: tail {position:e} m, {orientation:e} rad");
        // Tolerances: 3 × the measured values written beside each robot above.
        assert!(
            position < 3.0 * position_measured,
            "{robot}: {position:e} m"
        );
        assert!(
            orientation < 3.0 * orientation_measured,
            "{robot}: {orientation:e} rad"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The tool positions and headings the joint trajectories of the paper's Tables 2 and 3 give at `t`:
/// `([x, y, heading] left, [x, y, heading] right)`, from the planar three-link forward kinematics (links
/// of 0.5 m, roots at y = ±0.25 m).
fn paper_tools(t: f64) -> ([f64; 3], [f64; 3]) {
    let pi = std::f64::consts::PI;
    let wave = (pi * t / 5.0 - pi / 2.0).sin();
    let left = [3.0 * pi / 8.0 - pi / 8.0 * wave, 0.0, 0.0];
    let right = [
        pi / 4.0 - pi / 4.0 * wave,
        pi / 8.0 - pi / 8.0 * wave,
        pi / 4.0 - pi / 4.0 * wave,
    ];
    let tool = |q: [f64; 3], root_y: f64| {
        let (mut x, mut y, mut heading) = (0.0, root_y, 0.0);
        for qi in q {
            heading += qi;
            x += 0.5 * heading.cos();
            y += 0.5 * heading.sin();
        }
        [x, y, heading]
    };
    (tool(left, 0.25), tool(right, -0.25))
}

#[test]
fn the_paper_robot_tracks_its_fig8_paths_as_planar_tasks() {
    let dir = scratch("fig8");
    let source = root().join("robots/dual_arm_3link/cartesian.toml");
    let text = std::fs::read_to_string(&source).unwrap();
    // The example's 20 s (the right arm through its stretched configuration at 5 s and 15 s): the test
    // profile is optimized, the run takes about a second.
    let text = text.replace(
        "robot = \"robot.urdf\"",
        &format!(
            "robot = {:?}",
            root()
                .join("robots/dual_arm_3link/robot.urdf")
                .display()
                .to_string()
        ),
    );
    let scenario = dir.join("cartesian.toml");
    std::fs::write(&scenario, text).unwrap();
    let out = dir.join("out");
    simulate_ok(&scenario, &out, &["--no-plots"]);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["stability"]["holds"], true,
        "{}",
        summary["stability"]
    );
    // The example's formulas are the forward kinematics of the paper's joint tables; z is not a row of
    // the task, and the heading is compared through the orientation error below.
    let (header, rows) = read_csv(&out);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let time = column(&header, &rows, "t");
    for (arm, index) in [("left", 0), ("right", 1)] {
        let (x_d, y_d) = (
            column(&header, &rows, &format!("{arm}.x_d")),
            column(&header, &rows, &format!("{arm}.y_d")),
        );
        let (x, y) = (
            column(&header, &rows, &format!("{arm}.x")),
            column(&header, &rows, &format!("{arm}.y")),
        );
        let mut worst: f64 = 0.0;
        for k in 0..rows.len() {
            let tools = paper_tools(time[k]);
            let tool = if index == 0 { tools.0 } else { tools.1 };
            assert!((x_d[k] - tool[0]).abs() < 1e-12, "{arm}, t = {}", time[k]);
            assert!((y_d[k] - tool[1]).abs() < 1e-12, "{arm}, t = {}", time[k]);
            if time[k] >= 10.0 {
                worst = worst.max((x[k] - tool[0]).hypot(y[k] - tool[1]));
            }
        }
        let task = &summary["tasks"][arm];
        let position = task["max_position_error_tail_m"].as_f64().unwrap();
        let heading = task["max_orientation_error_tail_rad"].as_f64().unwrap();
        eprintln!(
            "{arm}: tail {position:e} m (from the paper's kinematics {worst:e} m), {heading:e} rad, manipulability {}",
            task["min_manipulability"]
        );
        // The tail error measured against the paper's kinematics is the summary's.
        assert!((worst - position).abs() <= 1e-9, "{worst} vs {position}");
        // Measured over the second half: left 3.04e-4 m and 1.87e-4 rad (its path on the workspace
        // boundary, the arm stretched straight), right 1.35e-4 m and 1.04e-4 rad. Tolerances: 3 × these.
        let (position_measured, heading_measured) = if index == 0 {
            (3.04e-4, 1.87e-4)
        } else {
            (1.35e-4, 1.04e-4)
        };
        assert!(position < 3.0 * position_measured, "{arm}: {position:e} m");
        assert!(heading < 3.0 * heading_measured, "{arm}: {heading:e} rad");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
