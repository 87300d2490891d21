//! Conformance against an independent oracle: every reference file in `tests/data/reference/` (computed
//! by Pinocchio; see `tests/data/PROVENANCE.md`) is checked, sample by sample and joint by name, for
//! inverse dynamics with and without gravity, the mass matrix, forward dynamics with and without armature,
//! the world pose of every link frame, frame Jacobians, and the mass centre with its Jacobian.

use std::path::{Path, PathBuf};

use serde_json::Value;
use vdc::dynamics::{
    Actuator, DynamicsError, DynamicsWorkspace, Robot, forward_dynamics, inverse_dynamics,
    mass_matrix,
};
use vdc::graph::kinematics::{link_world_poses, update_placements, update_world_poses};
use vdc::graph::{Model, Transform};

/// |error| ≤ TOLERANCE · (1 + |value|).
const TOLERANCE: f64 = 1e-9;

/// The index in `names` of the joint a forward dynamics refused as having no inertia to accelerate.
fn singular_joint(result: Result<(), DynamicsError>, names: &[String], context: &str) -> usize {
    match result {
        Err(DynamicsError::SingularInertia { joint }) => names
            .iter()
            .position(|n| *n == joint)
            .unwrap_or_else(|| panic!("{context}: the error names '{joint}', not a joint")),
        other => panic!("{context}: expected a singular-inertia error, got {other:?}"),
    }
}

fn reference_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/reference")
}

struct Reference {
    file: String,
    data: Value,
    model: Model,
    /// Pinocchio's joint name for each of our joint indices, in our order.
    names: Vec<String>,
}

fn fixed_base_references() -> Vec<Reference> {
    let mut out = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(reference_dir())
        .expect("reference directory")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    entries.sort();
    for path in entries {
        // Python's JSON writer spells undefined results (a singular forward dynamics) as NaN.
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace("NaN", "null");
        let data: Value = serde_json::from_str(&text).unwrap();
        if data["base"] != "fixed" {
            continue;
        }
        let urdf = reference_dir().join(data["urdf"].as_str().unwrap());
        let model = Model::from_urdf_file(&urdf).unwrap_or_else(|e| panic!("{e}"));
        let names = model.joint_names().map(str::to_string).collect();
        out.push(Reference {
            file: path.file_name().unwrap().to_string_lossy().into_owned(),
            data,
            model,
            names,
        });
    }
    assert!(
        out.len() >= 7,
        "expected the reference set, found {}",
        out.len()
    );
    out
}

fn by_name(map: &Value, names: &[String]) -> Vec<f64> {
    let obj = map.as_object().expect("a joint-keyed object");
    assert_eq!(obj.len(), names.len(), "joint sets differ");
    names
        .iter()
        .map(|n| match &obj[n] {
            Value::Null => f64::NAN,
            v => v
                .as_f64()
                .unwrap_or_else(|| panic!("joint {n}: not a number")),
        })
        .collect()
}

fn assert_close(what: &str, ours: f64, theirs: f64) {
    let err = (ours - theirs).abs();
    assert!(
        err <= TOLERANCE * (1.0 + theirs.abs()),
        "{what}: ours {ours:.15e}, reference {theirs:.15e}, error {err:.3e}"
    );
}

#[test]
fn inverse_dynamics_matches_reference() {
    for r in fixed_base_references() {
        let robot = Robot::new(r.model.clone())
            .with_gravity([0.0, 0.0, -9.81])
            .unwrap();
        let weightless = Robot::new(r.model.clone()).with_gravity([0.0; 3]).unwrap();
        let mut ws = DynamicsWorkspace::new(&robot);
        let mut tau = vec![0.0; robot.dof()];
        for (s, sample) in r.data["samples"].as_array().unwrap().iter().enumerate() {
            let q = by_name(&sample["q"], &r.names);
            let v = by_name(&sample["v"], &r.names);
            let a = by_name(&sample["a"], &r.names);
            for (robot, key) in [(&robot, "tau"), (&weightless, "tau0")] {
                inverse_dynamics(robot, &mut ws, &q, &v, &a, &mut tau).unwrap();
                let expected = by_name(&sample[key], &r.names);
                for (j, name) in r.names.iter().enumerate() {
                    assert_close(
                        &format!("{} sample {s} {key}[{name}]", r.file),
                        tau[j],
                        expected[j],
                    );
                }
            }
        }
    }
}

#[test]
fn mass_matrix_matches_reference() {
    for r in fixed_base_references() {
        let robot = Robot::new(r.model.clone());
        let order: Vec<String> = r.data["dof_names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap().to_string())
            .collect();
        let ours_of: Vec<usize> = order
            .iter()
            .map(|n| r.model.joint_index(n).unwrap())
            .collect();
        for (s, sample) in r.data["samples"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
            .take(5)
        {
            let q = by_name(&sample["q"], &r.names);
            let m = mass_matrix(&robot, &q).unwrap();
            let reference = sample["M"].as_array().unwrap();
            for (i, row) in reference.iter().enumerate() {
                for (k, value) in row.as_array().unwrap().iter().enumerate() {
                    assert_close(
                        &format!("{} sample {s} M[{}, {}]", r.file, order[i], order[k]),
                        m[(ours_of[i], ours_of[k])],
                        value.as_f64().unwrap(),
                    );
                }
            }
        }
    }
}

#[test]
fn forward_dynamics_matches_reference() {
    for r in fixed_base_references() {
        let armature = r.data["armature_for_ddq"].as_array().unwrap()[0]
            .as_f64()
            .unwrap();
        let with = Robot::new(r.model.clone())
            .with_gravity([0.0; 3])
            .unwrap()
            .with_actuators(Actuator::with_armature(armature))
            .unwrap();
        let without = Robot::new(r.model.clone()).with_gravity([0.0; 3]).unwrap();
        let mut ws = DynamicsWorkspace::new(&with);
        let mut qdd = vec![0.0; with.dof()];
        for (s, sample) in r.data["samples"].as_array().unwrap().iter().enumerate() {
            let q = by_name(&sample["q"], &r.names);
            let v = by_name(&sample["v"], &r.names);
            let tau = by_name(&sample["tau_in"], &r.names);
            for (robot, key) in [(&with, "ddq"), (&without, "ddq_no_armature")] {
                let result = forward_dynamics(robot, &mut ws, &q, &v, &tau, &mut qdd);
                let expected = by_name(&sample[key], &r.names);
                if expected.iter().any(|x| x.is_nan()) {
                    // The reference is undefined (massless leaf without armature): we must refuse too,
                    // naming a joint whose reference acceleration is undefined (Romeo without armature:
                    // 43 of its joints, the others stay finite, so the name is checked, not just the error).
                    let context = format!("{} sample {s} {key}", r.file);
                    let at = singular_joint(result, &r.names, &context);
                    assert!(expected[at].is_nan(), "{context}: '{}'", r.names[at]);
                    continue;
                }
                result.unwrap();
                for (j, name) in r.names.iter().enumerate() {
                    assert_close(
                        &format!("{} sample {s} {key}[{name}]", r.file),
                        qdd[j],
                        expected[j],
                    );
                }
            }
        }
    }
}

#[test]
fn link_poses_match_reference() {
    for r in fixed_base_references() {
        let model = &r.model;
        let nb = model.bodies().len();
        let mut placements = vec![Transform::identity(); nb];
        let mut world = vec![Transform::identity(); nb];
        let mut links = vec![Transform::identity(); model.frames().len()];
        for (s, sample) in r.data["samples"].as_array().unwrap().iter().enumerate() {
            let q = by_name(&sample["q"], &r.names);
            update_placements(model, &q, &mut placements);
            update_world_poses(model, &placements, &Transform::identity(), &mut world);
            link_world_poses(model, &world, &mut links);
            let frames = sample["frames"].as_object().unwrap();
            assert_eq!(frames.len(), model.frames().len(), "{}: link count", r.file);
            for (name, pose) in frames {
                let ours = &links[model.frame_index(name).unwrap()];
                for i in 0..3 {
                    let what = format!("{} sample {s} link {name}", r.file);
                    assert_close(
                        &format!("{what} p[{i}]"),
                        ours.translation[i],
                        pose["p"][i].as_f64().unwrap(),
                    );
                    for k in 0..3 {
                        assert_close(
                            &format!("{what} R[{i}][{k}]"),
                            ours.rotation[(i, k)],
                            pose["R"][i][k].as_f64().unwrap(),
                        );
                    }
                }
            }
        }
    }
}

/// The kinematics a program asks for by name, against Pinocchio: every link's world placement in one call,
/// its world-aligned Jacobian (`getFrameJacobian`, `LOCAL_WORLD_ALIGNED`; the reference lists the non-zero
/// columns, every other column must be exactly zero), the mass centre of the moving bodies
/// (`centerOfMass`) and its Jacobian (`jacobianCenterOfMass`). Largest error measured over the seven
/// fixed-base files: 7.3e-16 · (1 + |value|) (the tolerance is the file's 1e-9 · (1 + |value|)).
#[test]
fn frame_kinematics_match_reference() {
    use vdc::graph::nalgebra::{Matrix3xX, Matrix6xX};
    use vdc::graph::{JacobianFrame, KinematicsWorkspace};
    let mut worst: f64 = 0.0;
    let mut close = |what: &str, ours: f64, theirs: f64| {
        worst = worst.max((ours - theirs).abs() / (1.0 + theirs.abs()));
        assert_close(what, ours, theirs);
    };
    for r in fixed_base_references() {
        let model = &r.model;
        let mut ws = KinematicsWorkspace::new(model);
        let mut jacobian = Matrix6xX::zeros(model.dof());
        let mut com_jacobian = Matrix3xX::zeros(model.dof());
        let total_mass = r.data["total_mass"].as_f64().unwrap();
        close(
            &format!("{} total mass", r.file),
            model.total_mass(),
            total_mass,
        );
        for (s, sample) in r.data["samples"].as_array().unwrap().iter().enumerate() {
            let q = by_name(&sample["q"], &r.names);
            let jacobians = sample["frame_jacobians"].as_object().unwrap();
            assert_eq!(
                jacobians.len(),
                model.frames().len(),
                "{}: link count",
                r.file
            );
            for (name, columns) in jacobians {
                let what = format!("{} sample {s} link {name}", r.file);
                let pose = ws.frame_placement(model, &q, name).unwrap();
                let reference = &sample["frames"][name];
                for i in 0..3 {
                    close(
                        &format!("{what} p[{i}]"),
                        pose.translation[i],
                        reference["p"][i].as_f64().unwrap(),
                    );
                }
                let frame = model.frame_index(name).unwrap();
                ws.frame_jacobian(model, frame, JacobianFrame::WorldAligned, &mut jacobian)
                    .unwrap();
                let columns = columns.as_object().unwrap();
                for (j, joint) in r.names.iter().enumerate() {
                    match columns.get(joint) {
                        Some(column) => {
                            for k in 0..6 {
                                close(
                                    &format!("{what} J[{k}][{joint}]"),
                                    jacobian[(k, j)],
                                    column[k].as_f64().unwrap(),
                                );
                            }
                        }
                        None => assert!(
                            jacobian.column(j).iter().all(|&x| x == 0.0),
                            "{what}: joint {joint} does not move the link, yet its column is {:?}",
                            jacobian.column(j)
                        ),
                    }
                }
            }
            let com = ws
                .center_of_mass_jacobian(model, &mut com_jacobian)
                .unwrap();
            let what = format!("{} sample {s}", r.file);
            for i in 0..3 {
                close(
                    &format!("{what} com[{i}]"),
                    com[i],
                    sample["com"][i].as_f64().unwrap(),
                );
            }
            let reference = by_name_columns(&sample["com_jacobian"], &r.names);
            for (j, joint) in r.names.iter().enumerate() {
                for k in 0..3 {
                    close(
                        &format!("{what} com_jacobian[{k}][{joint}]"),
                        com_jacobian[(k, j)],
                        reference[j][k],
                    );
                }
            }
        }
    }
    eprintln!("largest relative error: {worst:.2e}");
    assert!(worst > 0.0, "nothing was compared");
}

/// A joint-keyed object of 3-vectors, in our joint order.
fn by_name_columns(map: &Value, names: &[String]) -> Vec<[f64; 3]> {
    let obj = map.as_object().expect("a joint-keyed object");
    assert_eq!(obj.len(), names.len(), "joint sets differ");
    names
        .iter()
        .map(|n| std::array::from_fn(|k| obj[n][k].as_f64().unwrap()))
        .collect()
}
