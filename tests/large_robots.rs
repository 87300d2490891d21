//! A large generated robot through `vdc simulate`: a 2 000-link chain (the generator of the benchmarks and
//! of `examples/large_robot.rs`) runs a short closed loop with the certificate on and writes a summary of
//! every joint; with figures asked for, the run stops before it starts, since one panel per joint does not
//! fit a figure. (Set-up memory in proportion to the robot: `tests/allocations.rs`.)

#[path = "../benches/common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::process::Command;

const LINKS: usize = 2_000;

/// A fresh folder of this test, with the chain's URDF and a 0.02 s scenario in it.
fn chain_scenario(name: &str) -> (PathBuf, PathBuf) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let robot = dir.join("robot.urdf");
    std::fs::write(&robot, common::chain_urdf(LINKS)).unwrap();
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, common::scenario_toml(&robot, 0.02, "j1")).unwrap();
    (dir, scenario)
}

fn simulate(scenario: &PathBuf, out: &PathBuf, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vdc"))
        .arg("simulate")
        .arg(scenario)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .expect("the vdc binary runs")
}

#[test]
fn a_2000_link_chain_runs_and_summarises_every_joint() {
    let (dir, scenario) = chain_scenario("chain_2000_run");
    let out = dir.join("out");
    let run = simulate(&scenario, &out, &["--no-plots"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    // 0.02 s at 1 kHz: 20 periods, 21 control steps (t = 0 … 0.02 s).
    assert_eq!(summary["steps"], 21, "{stderr}");
    let joints = summary["joints"].as_object().unwrap();
    assert_eq!(joints.len(), LINKS);
    for (name, joint) in joints {
        for key in ["rms_error", "max_abs_error", "max_abs_torque"] {
            assert!(
                joint[key].as_f64().is_some_and(f64::is_finite),
                "{name}.{key}"
            );
        }
    }
    // The moving joint is driven; the certificate observed the run and holds.
    assert!(joints["j1"]["max_abs_torque"].as_f64().unwrap() > 0.0);
    assert_eq!(
        summary["stability"]["holds"], true,
        "{}",
        summary["stability"]
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 21);
    assert_eq!(
        csv.lines().next().unwrap().split(',').count(),
        1 + 5 * LINKS
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn figures_that_cannot_hold_every_joint_stop_the_run_before_it_starts() {
    let (dir, scenario) = chain_scenario("chain_2000_figures");
    let run = simulate(&scenario, &dir.join("out"), &[]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    // 48 panels of 340 pixels fit the largest figure, 16 384 pixels high.
    assert_eq!(
        stderr,
        "error: tracking_arm.png: the 2000 joints of 'arm' need 2000 panels, more than the 48 a figure holds; pass --no-plots (trajectory.csv and summary.json keep every joint)\n"
    );
    // Nothing was written: no results folder, no partial one beside it.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "{left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A 125 m chain turned at its root (`j1 = 0.2 sin 2t`): its far links whirl at up to 100 m/s², a
/// hundred times the 1 m/s² that sizes the regressors in zero gravity. The adaptation gains of the rule
/// are sized by the desired motion's accelerations, so the estimates converge at the rule's bandwidth and
/// the chain tracks adaptively: worst tail error 2.8e-4 rad measured (2.4e-2 with regressors sized by
/// gravity alone, and a 5 000-link chain diverged within 33 ms).
#[test]
fn a_long_chain_whirled_at_its_root_tracks_adaptively() {
    let links = 500;
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("chain_500_whirled");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let robot = dir.join("robot.urdf");
    std::fs::write(&robot, common::chain_urdf(links)).unwrap();
    let scenario = dir.join("scenario.toml");
    std::fs::write(&scenario, common::scenario_toml(&robot, 0.1, "j1")).unwrap();
    let out = dir.join("out");
    let run = simulate(&scenario, &out, &["--no-plots", "--no-certificate"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["adaptive"], true);
    let worst = summary["joints"]
        .as_object()
        .unwrap()
        .values()
        .map(|j| j["max_abs_error_tail"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "worst tail error {worst:.3e} rad");
    std::fs::remove_dir_all(&dir).unwrap();
}
