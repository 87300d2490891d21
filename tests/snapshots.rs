//! Snapshot tests: every U-matrix of the paper's dual-arm robot at two configurations, as 6×6 and in the
//! planar 3×3 form, the decomposition listing of three robots and the arms of the shared robots. The snapshots live in
//! `tests/snapshots/`; each was read and checked against the geometry before it was committed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use approx::assert_relative_eq;
use nalgebra::Matrix3;
use vdc::graph::decomposition::format_matrix;
use vdc::graph::spatial::planar_u;
use vdc::graph::{Decomposition, Model};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load(relative: &str) -> Model {
    let path = root().join(relative);
    Model::from_urdf_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn dual_arm() -> Model {
    load("robots/dual_arm_3link/robot.urdf")
}

/// The non-zero configuration of the snapshots, by joint name.
const MOVED: [(&str, f64); 6] = [
    ("left_joint1", 0.3),
    ("left_joint2", 0.6),
    ("left_joint3", -0.4),
    ("right_joint1", -0.2),
    ("right_joint2", 0.5),
    ("right_joint3", 0.9),
];

fn moved_configuration(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.dof()];
    for (name, value) in MOVED {
        q[model.joint_index(name).unwrap()] = value;
    }
    q
}

/// Every U-matrix at `q`: its frames, the 6×6 block, and the planar block on `[v_x, v_y, ω_z]`.
fn u_matrix_report(model: &Model, q: &[f64]) -> String {
    let decomposition = Decomposition::new(model);
    let mut s = String::new();
    let config: Vec<String> = model
        .joint_names()
        .zip(q)
        .map(|(n, x)| format!("{n} = {x}"))
        .collect();
    let _ = writeln!(s, "configuration (rad): {}", config.join(", "));
    for nt in decomposition.u_matrices(model, q) {
        let u = nt.transform.u_matrix();
        let _ = writeln!(s, "\n{}", nt.u_matrix_title());
        s.push_str("  6x6, rows and columns [v_x, v_y, v_z, ω_x, ω_y, ω_z] / [f; m]:\n");
        s.push_str(&format_matrix(&u, "    "));
        s.push_str("  planar 3x3, rows and columns [v_x, v_y, ω_z]:\n");
        s.push_str(&format_matrix(&planar_u(&u), "    "));
    }
    s
}

#[test]
fn dual_arm_u_matrices_at_zero() {
    let model = dual_arm();
    let q = vec![0.0; model.dof()];
    insta::assert_snapshot!(u_matrix_report(&model, &q));
}

#[test]
fn dual_arm_u_matrices_at_a_moved_configuration() {
    let model = dual_arm();
    let q = moved_configuration(&model);
    insta::assert_snapshot!(u_matrix_report(&model, &q));
}

/// What the snapshots must show, checked by computation as well as by eye: across a revolute joint
/// about z the planar U is the rotation, and on a link from `B_i` to `T_(i+1)` (0.5 m along x) the lever
/// 0.5 sits in the ω_z row.
#[test]
fn planar_u_matrices_equal_the_geometry() {
    let model = dual_arm();
    let q = moved_configuration(&model);
    let decomposition = Decomposition::new(&model);
    let mut across = 0;
    let mut along = 0;
    for nt in decomposition.u_matrices(&model, &q) {
        let p = planar_u(&nt.transform.u_matrix());
        if nt.across_joint {
            let joint = nt.from.strip_prefix("T_").unwrap();
            let angle = q[model.joint_index(joint).unwrap()];
            let (s, c) = angle.sin_cos();
            let expected = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
            assert_relative_eq!(p, expected, epsilon = 1e-15);
            across += 1;
        } else if nt.from.starts_with("B_") {
            // Link i to the next joint (or the tool frame): 0.5 m along the link's x axis.
            let expected = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 1.0);
            assert_relative_eq!(p, expected, epsilon = 1e-15);
            along += 1;
        } else {
            // Base to an arm root at y = ±0.25: m_z = -y f_x.
            let y = if nt.to.contains("left") { 0.25 } else { -0.25 };
            let expected = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -y, 0.0, 1.0);
            assert_relative_eq!(p, expected, epsilon = 1e-15);
        }
    }
    assert_eq!((across, along), (6, 6));
}

#[test]
fn dual_arm_decomposition() {
    let model = dual_arm();
    insta::assert_snapshot!(Decomposition::new(&model).to_text(&model));
}

#[test]
fn ur5_decomposition() {
    let model = load("tests/data/urdf/ur5_robot.urdf");
    insta::assert_snapshot!(Decomposition::new(&model).to_text(&model));
}

#[test]
fn tiago_decomposition() {
    let model = load("tests/data/urdf/tiago.urdf");
    let text = Decomposition::new(&model).to_text(&model);
    // The listing starts with the robot's file-independent name, never a machine path.
    assert!(!text.contains(Path::new(env!("CARGO_MANIFEST_DIR")).to_str().unwrap()));
    insta::assert_snapshot!(text);
}

/// The arms of the shared robots as `vdc inspect` lists them: Panda's and TIAGo's 7-joint arms are one
/// arm each with the fingers as their hands, Romeo has two legs, a head and two arms with 12-joint hands,
/// TIAGo's lift is a trunk (no arm) and its wheels and head are arms of their own.
#[test]
fn shared_robot_arms() {
    let mut s = String::new();
    for file in ["panda", "ur5_robot", "tiago", "romeo"] {
        let model = load(&format!("tests/data/urdf/{file}.urdf"));
        let _ = writeln!(s, "robot {}:", model.name());
        s.push_str(&Decomposition::new(&model).arms_text(&model));
    }
    insta::assert_snapshot!(s);
}
