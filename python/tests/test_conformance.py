"""Conformance through Python: every reference robot's inverse dynamics (with and without gravity), mass
matrix, forward dynamics (with and without armature), link poses, and the floating-base inverse and
forward dynamics, against the Pinocchio reference data, joint by name, to 1e-9 relative."""

import math

import numpy as np
import pytest
import vdc
from conftest import REFERENCE, assert_close, references

FIXED = references("fixed")
FLOATING = references("floating")


def by_name(mapping, names):
    return np.array([mapping[n] for n in names], dtype=float)


def model_of(data):
    return vdc.Model.from_urdf(REFERENCE / data["urdf"])


def test_the_reference_set_is_complete():
    assert len(FIXED) >= 7 and len(FLOATING) >= 2


@pytest.mark.parametrize("path, data", FIXED)
def test_inverse_dynamics(path, data):
    model = model_of(data)
    names = model.joint_names
    robots = {
        "tau": vdc.Robot(model, gravity=[0.0, 0.0, -9.81]),
        "tau0": vdc.Robot(model, gravity=[0.0, 0.0, 0.0]),
    }
    for s, sample in enumerate(data["samples"]):
        q, v, a = (by_name(sample[k], names) for k in ("q", "v", "a"))
        for key, robot in robots.items():
            tau = robot.inverse_dynamics(q, v, a)
            assert tau.dtype == np.float64 and tau.shape == (model.dof,)
            assert_close(f"{path.name} sample {s} {key}", tau, by_name(sample[key], names))


@pytest.mark.parametrize("path, data", FIXED)
def test_inverse_dynamics_takes_joint_names(path, data):
    """A mapping by joint name gives the same result as the array in model order."""
    model = model_of(data)
    robot = vdc.Robot(model)
    sample = data["samples"][0]
    names = model.joint_names
    by_array = robot.inverse_dynamics(*(by_name(sample[k], names) for k in ("q", "v", "a")))
    by_mapping = robot.inverse_dynamics(sample["q"], sample["v"], sample["a"])
    by_list = robot.inverse_dynamics(*(list(by_name(sample[k], names)) for k in ("q", "v", "a")))
    assert np.array_equal(by_array, by_mapping) and np.array_equal(by_array, by_list)


@pytest.mark.parametrize("path, data", FIXED)
def test_mass_matrix(path, data):
    model = model_of(data)
    robot = vdc.Robot(model)
    ours_of = [model.joint_index(n) for n in data["dof_names"]]
    for s, sample in enumerate(data["samples"][:5]):
        m = robot.mass_matrix(by_name(sample["q"], model.joint_names))
        assert m.shape == (model.dof, model.dof)
        reordered = m[np.ix_(ours_of, ours_of)]
        assert_close(f"{path.name} sample {s} M", reordered, sample["M"])


@pytest.mark.parametrize("path, data", FIXED)
def test_forward_dynamics(path, data):
    model = model_of(data)
    names = model.joint_names
    armature = data["armature_for_ddq"][0]
    robots = {
        "ddq": vdc.Robot(model, gravity=[0, 0, 0], actuators=vdc.Actuator(rotor_inertia=armature)),
        "ddq_no_armature": vdc.Robot(model, gravity=[0, 0, 0]),
    }
    for s, sample in enumerate(data["samples"]):
        q, v, tau = (by_name(sample[k], names) for k in ("q", "v", "tau_in"))
        for key, robot in robots.items():
            expected = by_name(sample[key], names)
            if np.isnan(expected).any():
                # Undefined in the reference (a massless leaf without armature): we must refuse too.
                with pytest.raises(vdc.DynamicsError, match="has no inertia to accelerate"):
                    robot.forward_dynamics(q, v, tau)
                continue
            assert_close(f"{path.name} sample {s} {key}", robot.forward_dynamics(q, v, tau), expected)


@pytest.mark.parametrize("path, data", FIXED)
def test_link_poses(path, data):
    model = model_of(data)
    robot = vdc.Robot(model)
    for s, sample in enumerate(data["samples"][:5]):
        q = by_name(sample["q"], model.joint_names)
        poses = robot.frame_placements(q)
        for name, pose in sample["frames"].items():
            assert_close(f"{path.name} sample {s} {name} R", poses[name][:3, :3], pose["R"])
            assert_close(f"{path.name} sample {s} {name} p", poses[name][:3, 3], pose["p"])
            assert np.array_equal(robot.frame_placement(name, q), poses[name])


def base_pose(q_root):
    """The 4x4 pose of a free-flyer configuration [x, y, z, qx, qy, qz, qw]."""
    x, y, z, qx, qy, qz, qw = q_root
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    qx, qy, qz, qw = qx / norm, qy / norm, qz / norm, qw / norm
    rotation = np.array(
        [
            [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
        ]
    )
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = [x, y, z]
    return pose


ROOT = "root_joint"


@pytest.mark.parametrize("path, data", FLOATING)
def test_floating_inverse_dynamics(path, data):
    model = model_of(data)
    names = model.joint_names
    robots = {"tau": vdc.Robot(model), "tau0": vdc.Robot(model, gravity=[0, 0, 0])}
    for s, sample in enumerate(data["samples"]):
        pose = base_pose(sample["q"][ROOT])
        q, v, a = (by_name(sample[k], names) for k in ("q", "v", "a"))
        for key, robot in robots.items():
            wrench, tau = robot.floating_inverse_dynamics(
                pose, sample["v"][ROOT], sample["a"][ROOT], q, v, a
            )
            assert_close(f"{path.name} sample {s} {key}", tau, by_name(sample[key], names))
            assert_close(f"{path.name} sample {s} {key} root", wrench, sample[key][ROOT])


@pytest.mark.parametrize("path, data", FLOATING)
def test_floating_forward_dynamics(path, data):
    model = model_of(data)
    names = model.joint_names
    robots = {
        "ddq": vdc.Robot(model, gravity=[0, 0, 0], actuators=vdc.Actuator(rotor_inertia=0.5)),
        "ddq_no_armature": vdc.Robot(model, gravity=[0, 0, 0]),
    }
    for s, sample in enumerate(data["samples"]):
        pose = base_pose(sample["q"][ROOT])
        q, v, tau = (by_name(sample[k], names) for k in ("q", "v", "tau_in"))
        for key, robot in robots.items():
            expected = by_name(sample[key], names)
            args = (pose, sample["v"][ROOT], q, v, sample["tau_in"][ROOT], tau)
            if np.isnan(expected).any():
                with pytest.raises(vdc.DynamicsError, match="has no inertia to accelerate"):
                    robot.floating_forward_dynamics(*args)
                continue
            base_acceleration, qdd = robot.floating_forward_dynamics(*args)
            assert_close(f"{path.name} sample {s} {key}", qdd, expected)
            assert_close(f"{path.name} sample {s} {key} root", base_acceleration, sample[key][ROOT])


@pytest.mark.parametrize("path, data", FLOATING)
def test_floating_link_poses(path, data):
    model = model_of(data)
    robot = vdc.Robot(model)
    for s, sample in enumerate(data["samples"][:5]):
        pose = base_pose(sample["q"][ROOT])
        poses = robot.frame_placements(by_name(sample["q"], model.joint_names), base_pose=pose)
        for name, expected in sample["frames"].items():
            assert_close(f"{path.name} sample {s} {name} R", poses[name][:3, :3], expected["R"])
            assert_close(f"{path.name} sample {s} {name} p", poses[name][:3, 3], expected["p"])
