//! Robots for the benchmarks: the paper's dual arm, a 7-joint arm, a humanoid, and synthetic chains and
//! multi-arm trees generated here as URDF text (also used by `examples/large_robot.rs` and
//! `tests/large_robots.rs`, with a scenario that runs them).

#![allow(dead_code)]

use std::fmt::Write as _;
use std::path::Path;

use vdc::graph::Model;

/// The repository's root.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The paper's planar dual-arm robot (2 × 3 joints).
pub fn paper_robot() -> Model {
    Model::from_urdf_file(root().join("robots/dual_arm_3link/robot.urdf")).expect("paper robot")
}

/// The Panda arm without its gripper: 7 revolute joints.
pub fn arm7_urdf() -> String {
    let panda = std::fs::read_to_string(root().join("tests/data/urdf/panda.urdf")).expect("panda");
    let cut = panda
        .find("<link name=\"panda_leftfinger\">")
        .expect("the gripper's fingers");
    let arm = panda[..cut].replacen("name=\"panda\"", "name=\"panda_arm7\"", 1);
    format!("{arm}</robot>\n")
}

/// A 7-joint arm.
pub fn arm7() -> Model {
    Model::from_urdf_str(&arm7_urdf(), "panda_arm7").expect("7-joint arm")
}

/// A humanoid: Romeo, 55 joints (the finger joints that mimic the hands are independent coordinates).
pub fn humanoid() -> Model {
    Model::from_urdf_file(root().join("tests/data/urdf/romeo.urdf")).expect("humanoid")
}

/// One link with a plausible inertia: mass `m`, a rod of `length` along x.
fn link(out: &mut String, name: &str, m: f64, length: f64) {
    let i_long = m * 0.002;
    let i_across = m * length * length / 12.0 + i_long;
    let _ = writeln!(
        out,
        r#"  <link name="{name}"><inertial><origin xyz="{:.4} 0.01 0"/><mass value="{m:.4}"/><inertia ixx="{i_long:.6}" ixy="0" ixz="0" iyy="{i_across:.6}" iyz="0" izz="{i_across:.6}"/></inertial></link>"#,
        0.5 * length
    );
}

/// One revolute joint; every other one turns its frame by a quarter turn about x, so that the chain is
/// spatial and has both plain and rotated joint frames.
fn joint(out: &mut String, name: &str, parent: &str, child: &str, k: usize, xyz: [f64; 3]) {
    let rpy = if k % 2 == 1 {
        "1.5707963267948966 0 0"
    } else {
        "0 0 0"
    };
    let axis = if k % 3 == 2 { "0 1 0" } else { "0 0 1" };
    let _ = writeln!(
        out,
        r#"  <joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{} {} {}" rpy="{rpy}"/><axis xyz="{axis}"/><limit lower="-2.9" upper="2.9" effort="100" velocity="3"/></joint>"#,
        xyz[0], xyz[1], xyz[2]
    );
}

/// A serial chain of `n` revolute joints.
pub fn chain_urdf(n: usize) -> String {
    let mut s = format!("<robot name=\"chain_{n}\">\n");
    link(&mut s, "l0", 5.0, 0.2);
    for k in 1..=n {
        let child = format!("l{k}");
        link(&mut s, &child, 1.0 + 0.1 * (k % 5) as f64, 0.25);
        let parent = format!("l{}", k - 1);
        let xyz = if k == 1 {
            [0.0, 0.0, 0.1]
        } else {
            [0.25, 0.0, 0.0]
        };
        joint(&mut s, &format!("j{k}"), &parent, &child, k, xyz);
    }
    s.push_str("</robot>\n");
    s
}

/// A torso carrying `arms` arms of `joints` revolute joints each.
pub fn tree_urdf(arms: usize, joints: usize) -> String {
    let mut s = format!("<robot name=\"tree_{arms}x{joints}\">\n");
    link(&mut s, "torso", 20.0, 0.4);
    for a in 0..arms {
        let angle = std::f64::consts::TAU * a as f64 / arms as f64;
        for k in 1..=joints {
            let child = format!("a{a}_l{k}");
            link(&mut s, &child, 1.0 + 0.1 * (k % 5) as f64, 0.25);
            let (parent, xyz) = if k == 1 {
                (
                    "torso".to_string(),
                    [0.2 * angle.cos(), 0.2 * angle.sin(), 0.3],
                )
            } else {
                (format!("a{a}_l{}", k - 1), [0.25, 0.0, 0.0])
            };
            joint(&mut s, &format!("a{a}_j{k}"), &parent, &child, k, xyz);
        }
    }
    s.push_str("</robot>\n");
    s
}

/// A scenario running the URDF at `robot` for `duration` seconds at 1 kHz in zero gravity with the default
/// gains: joint `moving` follows `0.2 sin(2t)` rad, every other joint holds its start at 0.
pub fn scenario_toml(robot: &Path, duration: f64, moving: &str) -> String {
    format!(
        "robot = {:?}\nduration = {duration:?}\ncontrol_rate = 1000.0\ngravity = [0.0, 0.0, 0.0]\n\n[joints.{moving}]\ndesired = \"0.2 * sin(2 * t)\"\n",
        robot.display().to_string()
    )
}

/// A chain of `n` joints as a model.
pub fn chain(n: usize) -> Model {
    Model::from_urdf_str(&chain_urdf(n), &format!("chain_{n}")).expect("chain")
}

/// A tree of `arms` × `joints` as a model.
pub fn tree(arms: usize, joints: usize) -> Model {
    Model::from_urdf_str(&tree_urdf(arms, joints), &format!("tree_{arms}x{joints}")).expect("tree")
}

/// Chain lengths of the scaling runs.
pub const CHAINS: [usize; 8] = [3, 6, 15, 30, 60, 120, 180, 240];
/// Trees (arms, joints per arm) of the scaling runs.
pub const TREES: [(usize, usize); 5] = [(2, 3), (4, 6), (8, 10), (12, 12), (16, 15)];
