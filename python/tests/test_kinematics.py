"""Kinematics through Python against the Pinocchio reference data: frame Jacobians (world-aligned, i.e.
LOCAL_WORLD_ALIGNED) of every link frame, the mass centre and its Jacobian, the total mass, to 1e-9
relative; local Jacobians from the world-aligned ones and the frame's rotation; random configurations
within the limits."""

import numpy as np
import pytest
import vdc
from conftest import REFERENCE, assert_close, references

FIXED = references("fixed")


def by_name(mapping, names):
    return np.array([mapping[n] for n in names], dtype=float)


@pytest.mark.parametrize("path, data", FIXED)
def test_frame_jacobians(path, data):
    model = vdc.Model.from_urdf(REFERENCE / data["urdf"])
    robot = vdc.Robot(model)
    names = model.joint_names
    for s, sample in enumerate(data["samples"][:5]):
        q = by_name(sample["q"], names)
        jacobians = sample["frame_jacobians"]
        assert set(jacobians) == set(model.frames)
        for frame, columns in jacobians.items():
            # Only the joints that move the link have a column in the reference; the others are zero.
            expected = np.array([columns.get(n, [0.0] * 6) for n in names]).T  # (6, n), rows [v; w]
            ours = robot.frame_jacobian(frame, q)
            assert ours.shape == (6, model.dof)
            assert_close(f"{path.name} sample {s} J[{frame}]", ours, expected)
            for j, name in enumerate(names):
                if name not in columns:
                    assert not ours[:, j].any(), f"{frame}: joint {name} does not move it"
            # Local coordinates: both halves rotated into the frame, [R^T v; R^T w].
            rotation = robot.frame_placement(frame, q)[:3, :3]
            local = robot.frame_jacobian(frame, q, expressed="local")
            np.testing.assert_allclose(local[:3], rotation.T @ ours[:3], atol=1e-12)
            np.testing.assert_allclose(local[3:], rotation.T @ ours[3:], atol=1e-12)


@pytest.mark.parametrize("path, data", FIXED)
def test_mass_centre_and_its_jacobian(path, data):
    model = vdc.Model.from_urdf(REFERENCE / data["urdf"])
    robot = vdc.Robot(model)
    names = model.joint_names
    assert_close(f"{path.name} total mass", model.total_mass, data["total_mass"])
    for s, sample in enumerate(data["samples"][:5]):
        q = by_name(sample["q"], names)
        com = robot.center_of_mass(q)
        assert_close(f"{path.name} sample {s} com", com, sample["com"])
        com_again, jacobian = robot.center_of_mass_jacobian(q)
        assert np.array_equal(com, com_again)
        expected = np.array([sample["com_jacobian"][n] for n in names]).T  # (3, n)
        assert_close(f"{path.name} sample {s} com Jacobian", jacobian, expected)


def test_random_configurations_are_seeded_and_within_the_limits():
    model = vdc.Model.from_urdf(REFERENCE / "../urdf/panda.urdf")
    q = model.random_configuration(7)
    assert q.shape == (model.dof,) and np.array_equal(q, model.random_configuration(7))
    assert not np.array_equal(q, model.random_configuration(8))
    for value, joint in zip(q, model.joints):
        assert joint["limits"]["lower"] <= value <= joint["limits"]["upper"]


def test_kinematics_errors():
    model = vdc.Model.from_urdf(REFERENCE / "../urdf/panda.urdf")
    robot = vdc.Robot(model)
    with pytest.raises(vdc.UnknownNameError, match="no link named 'paw'"):
        robot.frame_jacobian("paw", np.zeros(9))
    with pytest.raises(vdc.DynamicsError, match="expressed: 'body' is not one of 'world', 'local'"):
        robot.frame_jacobian("panda_hand", np.zeros(9), expressed="body")
    with pytest.raises(vdc.DynamicsError, match="q: expected 9 values"):
        robot.center_of_mass(np.zeros(4))
    q = np.zeros(9)
    q[2] = np.inf
    with pytest.raises(vdc.DynamicsError, match="q of joint 'panda_joint3' is inf, not a finite number"):
        robot.center_of_mass_jacobian(q)
    massless = vdc.Model.from_urdf_string(
        '<robot name="ghost"><link name="a"/><link name="b"/>'
        '<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>'
    )
    with pytest.raises(vdc.DynamicsError, match="robot 'ghost': the bodies that move have no mass"):
        vdc.Robot(massless).center_of_mass([0.0])
