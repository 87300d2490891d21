//! Any robot under VDC with the defaults: a scenario that names only the robot, the run and a sinusoid
//! per joint (no `[controller]`, no `[actuators]`) tracks on every robot of the repository — gravity on,
//! 4 s at 1 kHz — once with the nominal estimates and once adaptive from half of them.
//!
//! The sinusoids stay inside each joint's limits: centre at the middle of the range, amplitude a quarter
//! of it (at most 0.3 rad or 0.05 m), a period of its own per joint. The tail error (last 2 s) of every
//! joint must stay below 1e-2 rad (the bound; the measured figures are in each test's message).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use vdc::prelude::*;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The sinusoid of joint `index`, inside its limits.
fn sinusoid(joint: &Joint, index: usize) -> String {
    let (centre, amplitude) = match (&joint.limits, joint.kind) {
        (Some(l), kind) => {
            let cap = if kind == JointKind::Prismatic {
                0.05
            } else {
                0.3
            };
            (
                0.5 * (l.lower + l.upper),
                (0.25 * (l.upper - l.lower)).min(cap),
            )
        }
        (None, _) => (0.0, 0.3),
    };
    let period = 3.0 + 0.37 * (index % 7) as f64;
    let phase = 0.9 * index as f64;
    format!("{centre:.6} + {amplitude:.6} * sin(2 * pi * t / {period:.3} + {phase:.3})")
}

/// Writes the scenario next to nowhere in particular: robot by absolute path, no gains, no actuators.
fn write_scenario(robot: &Path, adaptive_half: bool, tag: &str) -> PathBuf {
    let model = Model::from_urdf_file(robot).unwrap();
    let mut text = String::new();
    writeln!(text, "robot = {:?}", robot.display().to_string()).unwrap();
    writeln!(
        text,
        "duration = 4.0\ncontrol_rate = 1000.0\ngravity = [0.0, 0.0, -9.81]"
    )
    .unwrap();
    if adaptive_half {
        writeln!(text, "[adaptation]\ninitial_fraction = 0.5").unwrap();
    } else {
        writeln!(text, "[adaptation]\nenabled = false").unwrap();
    }
    for (i, joint) in model.joints().iter().enumerate() {
        writeln!(
            text,
            "[joints.{:?}]\ndesired = {:?}",
            joint.name,
            sinusoid(joint, i)
        )
        .unwrap();
    }
    let dir = std::env::temp_dir().join(format!("vdc-default-gains-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!(
        "{tag}-{}.toml",
        if adaptive_half { "adaptive" } else { "nominal" }
    ));
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs the scenario through the same path as `vdc simulate`, with the certificate or without.
fn simulate_scenario(path: &Path, certify: bool) -> SimulationSummary {
    let mut scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    scenario.simulation.certify = certify;
    let mut controller = VdcController::new(
        scenario.plant.clone(),
        scenario.controller.clone(),
        std::mem::take(&mut scenario.trajectories),
    )
    .unwrap();
    let mut plant = Plant::new(
        scenario.plant.clone(),
        &scenario.initial_q,
        &scenario.initial_qd,
    )
    .unwrap();
    for payload in &scenario.payloads {
        plant.add_payload(payload.clone()).unwrap();
    }
    simulate(
        &mut plant,
        &mut controller,
        &scenario.simulation,
        &mut |_| {},
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The scenario's worst tail error and its joint, without the certificate.
fn run(path: &Path) -> (f64, String) {
    let summary = simulate_scenario(path, false);
    let model = Scenario::load(path).unwrap().plant.model().clone();
    let (j, worst) = summary
        .joints
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.max_abs_error_tail.total_cmp(&b.1.max_abs_error_tail))
        .unwrap();
    (worst.max_abs_error_tail, model.joints()[j].name.clone())
}

fn tracks_with_the_defaults(robot: &str) {
    let path = root().join(robot);
    let tag = path.file_stem().unwrap().to_string_lossy().into_owned()
        + &path
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy();
    for adaptive in [false, true] {
        let scenario = write_scenario(&path, adaptive, &tag);
        let (worst, joint) = run(&scenario);
        eprintln!("{robot} adaptive={adaptive}: worst tail error {worst:.3e} (joint '{joint}')");
        assert!(
            worst < 1e-2,
            "{robot} (adaptive from half: {adaptive}): tail error {worst:.3e} rad at joint '{joint}'"
        );
        let _ = std::fs::remove_file(&scenario);
    }
}

#[test]
fn panda() {
    tracks_with_the_defaults("tests/data/urdf/panda.urdf");
}

#[test]
fn ur5() {
    tracks_with_the_defaults("tests/data/urdf/ur5_robot.urdf");
}

#[test]
fn tiago() {
    tracks_with_the_defaults("tests/data/urdf/tiago.urdf");
}

#[test]
fn romeo() {
    tracks_with_the_defaults("tests/data/urdf/romeo.urdf");
}

#[test]
fn dual_arm_3link() {
    tracks_with_the_defaults("robots/dual_arm_3link/robot.urdf");
}

#[test]
fn quad_arm_torso() {
    tracks_with_the_defaults("robots/quad_arm_torso/robot.urdf");
}

#[test]
fn legged_manipulator() {
    tracks_with_the_defaults("robots/legged_manipulator/robot.urdf");
}

/// Robots written for this project that look like real ones the repository does not carry.
#[test]
fn wheeled_mobile_manipulator() {
    tracks_with_the_defaults("tests/data/urdf/own/wheeled_mobile_manipulator.urdf");
}

#[test]
fn humanoid_light_hands() {
    tracks_with_the_defaults("tests/data/urdf/own/humanoid_light_hands.urdf");
}

#[test]
fn friction_light_links() {
    tracks_with_the_defaults("tests/data/urdf/own/friction_light_links.urdf");
}

/// The stability certificate on stiff URDF friction (1 N·m Coulomb and 1 N·m·s/rad viscous on links of
/// 0.1 kg): each control period's defect `ν̇_kin - w` holds neither the plant's accelerations nor its cut
/// forces, so a joint velocity that settles within microseconds of crossing zero (Coulomb's slope
/// `k_c/ε` against a tiny inertia) leaves no residual beyond rounding at 1 kHz or 4 kHz, while what the
/// sampled loop adds beyond the theorem (the hold and the implicit friction step) shrinks with the period.
#[test]
fn the_certificate_holds_to_rounding_under_stiff_friction() {
    let robot = root().join("tests/data/urdf/own/friction_light_links.urdf");
    for adaptive in [false, true] {
        let slow = write_scenario(&robot, adaptive, "certificate-1k");
        let text = std::fs::read_to_string(&slow).unwrap();
        let fast = slow.with_file_name(format!("certificate-4k-{adaptive}.toml"));
        std::fs::write(
            &fast,
            text.replace("control_rate = 1000.0", "control_rate = 4000.0"),
        )
        .unwrap();
        let [slow_report, fast_report] =
            [&slow, &fast].map(|path| simulate_scenario(path, true).stability.unwrap());
        for r in [&slow_report, &fast_report] {
            assert!(r.holds, "{}", r.verdict());
            // Measured: 1.3e-15 and 4.3e-15 non-adaptive, 4.1e-15 and 2.0e-14 adaptive (worst
            // residuals before the defect was integrated: 3.8e-3 and 6.0e-3 on Z1, not shrinking).
            assert!(r.worst_residual < 1e-13, "{r:?}");
        }
        // Measured: 2.9e-4 and 1.8e-5 J non-adaptive (16×), 1.7e-3 and 3.5e-4 J adaptive (4.8×).
        let sampled = |r: &StabilityReport| r.hold_energy + r.integrator_energy;
        assert!(sampled(&slow_report) > 3.0 * sampled(&fast_report));
        let _ = std::fs::remove_file(&slow);
        let _ = std::fs::remove_file(&fast);
    }
}

/// A URDF's `<dynamics damping friction>` is the joints' default friction in a scenario (plant and the
/// controller's model), and the controller then models viscous friction; `[actuators]` keys override it
/// and `urdf_friction = false` ignores it.
#[test]
fn urdf_friction_is_the_default_joint_friction() {
    let robot = root().join("tests/data/urdf/own/friction_light_links.urdf");
    let dir = std::env::temp_dir().join(format!("vdc-urdf-friction-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, extra: &str| {
        let path = dir.join(name);
        let text = format!(
            "robot = {:?}\nduration = 1.0\ncontrol_rate = 1000.0\n{extra}",
            robot.display().to_string()
        );
        std::fs::write(&path, text).unwrap();
        Scenario::load(&path).unwrap()
    };
    let default = write("default.toml", "");
    let elbow = default.plant.model().joint_index("elbow").unwrap();
    let sensor = default.plant.model().joint_index("sensor_pan").unwrap();
    assert_eq!(default.plant.actuators()[elbow].viscous, 1.0);
    assert_eq!(default.plant.actuators()[elbow].coulomb, 1.0);
    assert_eq!(default.plant.actuators()[sensor].viscous, 0.1);
    assert!(default.controller.viscous);
    let overridden = write(
        "override.toml",
        "[actuators]\nviscous = 0.2\n[joints.elbow]\ncoulomb = 0.0\n",
    );
    assert_eq!(overridden.plant.actuators()[elbow].viscous, 0.2);
    assert_eq!(overridden.plant.actuators()[elbow].coulomb, 0.0);
    assert_eq!(overridden.plant.actuators()[sensor].coulomb, 0.05);
    let ignored = write("ignored.toml", "[actuators]\nurdf_friction = false\n");
    assert!(
        ignored
            .plant
            .actuators()
            .iter()
            .all(|a| a.viscous == 0.0 && a.coulomb == 0.0)
    );
    assert!(!ignored.controller.viscous);
    // The sensor mount of mass 0 moves nothing: it got an armature, and the scenario says so.
    assert!(
        default
            .armature_floors
            .iter()
            .any(|(joint, _)| joint == "sensor_pan"),
        "{:?}",
        default.armature_floors
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A payload picked up and released during the run (`[[loads]]`): the plant carries 1 kg in the hand
/// from 1 s to 3 s (the controller is not told); the run stays bounded and tracks again after each
/// switch, adaptive from half the parameters (measured: worst error over the last 2 s, which hold the
/// release at 3 s, 1.38e-2 rad at panda_joint6; bound 5e-2), and a load on a link the robot lacks is an
/// error naming the key.
#[test]
fn a_payload_picked_up_and_released() {
    let robot = root().join("tests/data/urdf/panda.urdf");
    let mut path = write_scenario(&robot, true, "payload");
    let mut text = std::fs::read_to_string(&path).unwrap();
    text.push_str("[[loads]]\nlink = \"panda_hand\"\nmass = 1.0\ncentre = [0.0, 0.0, 0.05]\nfrom = 1.0\nuntil = 3.0\n");
    std::fs::write(&path, &text).unwrap();
    let (worst, joint) = run(&path);
    eprintln!(
        "panda with a payload from 1 s to 3 s: worst tail error {worst:.3e} (joint '{joint}')"
    );
    assert!(worst < 5e-2, "tail error {worst:.3e} at joint '{joint}'");
    let scenario = Scenario::load(&path).unwrap();
    assert_eq!(scenario.payloads.len(), 1);
    assert_eq!(scenario.payloads[0].until, 3.0);
    text = text.replace("link = \"panda_hand\"", "link = \"no_such_link\"");
    let _ = std::fs::remove_file(&path);
    path.set_file_name("payload-bad.toml");
    std::fs::write(&path, &text).unwrap();
    let error = Scenario::load(&path).unwrap_err().to_string();
    assert!(
        error.contains("loads[0].link") && error.contains("no_such_link"),
        "{error}"
    );
    let _ = std::fs::remove_file(&path);
}
