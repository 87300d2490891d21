//! Floating-base conformance: the reference files with a free-flyer root (`base` = `floating` in
//! `tests/data/reference/`; state layout in their `base_convention` field) against our floating-base
//! inverse and forward dynamics and link poses, by joint name, to |error| ≤ 1e-9 · (1 + |value|).

use std::path::{Path, PathBuf};

use nalgebra::{Quaternion, UnitQuaternion, Vector3, Vector6};
use serde_json::Value;
use vdc::dynamics::floating::{
    BaseState, FloatingWorkspace, floating_forward_dynamics, floating_inverse_dynamics,
};
use vdc::dynamics::{Actuator, DynamicsError, Robot};
use vdc::graph::kinematics::{link_world_poses, update_placements, update_world_poses};
use vdc::graph::{Model, SpatialVector, Transform};

const TOLERANCE: f64 = 1e-9;
const ROOT: &str = "root_joint";

fn reference_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference")
}

fn floating_references() -> Vec<(String, Value, Model)> {
    let mut out = Vec::new();
    let mut paths: Vec<_> = std::fs::read_dir(reference_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    paths.sort();
    for path in paths {
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace("NaN", "null");
        let data: Value = serde_json::from_str(&text).unwrap();
        if data["base"] != "floating" {
            continue;
        }
        let model =
            Model::from_urdf_file(reference_dir().join(data["urdf"].as_str().unwrap())).unwrap();
        out.push((
            path.file_name().unwrap().to_string_lossy().into_owned(),
            data,
            model,
        ));
    }
    assert!(out.len() >= 2, "expected the floating-base references");
    out
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

fn joints(map: &Value, model: &Model) -> Vec<f64> {
    let obj = map.as_object().unwrap();
    assert_eq!(
        obj.len(),
        model.dof() + 1,
        "the reference keys are the movable joints and the root"
    );
    model
        .joint_names()
        .map(|n| obj[n].as_f64().unwrap_or(f64::NAN))
        .collect()
}

fn six(map: &Value) -> SpatialVector {
    Vector6::from_column_slice(&numbers(&map[ROOT]))
}

fn base_state(sample: &Value) -> BaseState {
    let q = numbers(&sample["q"][ROOT]);
    // [x, y, z, qx, qy, qz, qw]
    let rotation = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
    BaseState {
        pose: Transform::new(
            rotation.to_rotation_matrix().into_inner(),
            Vector3::new(q[0], q[1], q[2]),
        ),
        velocity: six(&sample["v"]),
    }
}

fn close(what: &str, ours: f64, theirs: f64) {
    let err = (ours - theirs).abs();
    assert!(
        err <= TOLERANCE * (1.0 + theirs.abs()),
        "{what}: ours {ours:.15e}, reference {theirs:.15e}, error {err:.3e}"
    );
}

#[test]
fn floating_inverse_dynamics_matches_reference() {
    for (file, data, model) in floating_references() {
        let with = Robot::new(model.clone())
            .with_gravity([0.0, 0.0, -9.81])
            .unwrap();
        let without = Robot::new(model.clone()).with_gravity([0.0; 3]).unwrap();
        let mut ws = FloatingWorkspace::new(&with);
        let mut tau = vec![0.0; model.dof()];
        let mut wrench = SpatialVector::zeros();
        for (s, sample) in data["samples"].as_array().unwrap().iter().enumerate() {
            let base = base_state(sample);
            let (q, v, a) = (
                joints(&sample["q"], &model),
                joints(&sample["v"], &model),
                joints(&sample["a"], &model),
            );
            for (robot, key) in [(&with, "tau"), (&without, "tau0")] {
                floating_inverse_dynamics(
                    robot,
                    &mut ws,
                    &base,
                    &six(&sample["a"]),
                    &q,
                    &v,
                    &a,
                    &mut wrench,
                    &mut tau,
                )
                .unwrap();
                let expected = joints(&sample[key], &model);
                for (j, name) in model.joint_names().enumerate() {
                    close(
                        &format!("{file} sample {s} {key}[{name}]"),
                        tau[j],
                        expected[j],
                    );
                }
                let expected_wrench = six(&sample[key]);
                for i in 0..6 {
                    close(
                        &format!("{file} sample {s} {key}[root {i}]"),
                        wrench[i],
                        expected_wrench[i],
                    );
                }
            }
        }
    }
}

#[test]
fn floating_forward_dynamics_matches_reference() {
    for (file, data, model) in floating_references() {
        // Armature 0.5 on every actuated joint, none on the base; zero gravity (see `gravity_note`).
        let with = Robot::new(model.clone())
            .with_gravity([0.0; 3])
            .unwrap()
            .with_actuators(Actuator::with_armature(0.5))
            .unwrap();
        let without = Robot::new(model.clone()).with_gravity([0.0; 3]).unwrap();
        let mut ws = FloatingWorkspace::new(&with);
        let mut qdd = vec![0.0; model.dof()];
        let mut base_acc = SpatialVector::zeros();
        for (s, sample) in data["samples"].as_array().unwrap().iter().enumerate() {
            let base = base_state(sample);
            let (q, v) = (joints(&sample["q"], &model), joints(&sample["v"], &model));
            let tau = joints(&sample["tau_in"], &model);
            let wrench = six(&sample["tau_in"]);
            for (robot, key) in [(&with, "ddq"), (&without, "ddq_no_armature")] {
                let expected = joints(&sample[key], &model);
                let result = floating_forward_dynamics(
                    robot,
                    &mut ws,
                    &base,
                    &q,
                    &v,
                    &wrench,
                    &tau,
                    &mut base_acc,
                    &mut qdd,
                );
                if expected.iter().any(|x| x.is_nan()) {
                    // Undefined in the reference: refused, naming a joint whose acceleration is undefined.
                    let joint = match result {
                        Err(DynamicsError::SingularInertia { joint }) => joint,
                        other => panic!(
                            "{file} sample {s} {key}: expected a singular-inertia error, got {other:?}"
                        ),
                    };
                    let at = model.joint_names().position(|n| n == joint);
                    assert!(
                        at.is_some_and(|j| expected[j].is_nan()),
                        "{file} sample {s} {key}: '{joint}'"
                    );
                    continue;
                }
                result.unwrap();
                for (j, name) in model.joint_names().enumerate() {
                    close(
                        &format!("{file} sample {s} {key}[{name}]"),
                        qdd[j],
                        expected[j],
                    );
                }
                let expected_base = six(&sample[key]);
                for i in 0..6 {
                    close(
                        &format!("{file} sample {s} {key}[root {i}]"),
                        base_acc[i],
                        expected_base[i],
                    );
                }
            }
        }
    }
}

#[test]
fn floating_link_poses_match_reference() {
    for (file, data, model) in floating_references() {
        let nb = model.bodies().len();
        let mut placements = vec![Transform::identity(); nb];
        let mut world = vec![Transform::identity(); nb];
        let mut links = vec![Transform::identity(); model.frames().len()];
        for (s, sample) in data["samples"].as_array().unwrap().iter().enumerate() {
            let base = base_state(sample);
            update_placements(&model, &joints(&sample["q"], &model), &mut placements);
            update_world_poses(&model, &placements, &base.pose, &mut world);
            link_world_poses(&model, &world, &mut links);
            for (name, pose) in sample["frames"].as_object().unwrap() {
                let ours = &links[model.frame_index(name).unwrap()];
                for i in 0..3 {
                    close(
                        &format!("{file} sample {s} {name} p[{i}]"),
                        ours.translation[i],
                        pose["p"][i].as_f64().unwrap(),
                    );
                    for k in 0..3 {
                        close(
                            &format!("{file} sample {s} {name} R[{i}][{k}]"),
                            ours.rotation[(i, k)],
                            pose["R"][i][k].as_f64().unwrap(),
                        );
                    }
                }
            }
        }
    }
}
