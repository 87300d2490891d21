"""Models and decompositions through Python: names, frames, arms, warnings, and U-matrices checked
against their definition ``^A U_B = [[R, 0], [p̃ R, R]]`` from the placements."""

import numpy as np
import pytest
import vdc
from conftest import ROBOTS, URDF

PENDULUM = """<robot name="pendulum">
  <link name="base"/>
  <link name="rod"><inertial><origin xyz="0.5 0 0"/><mass value="1"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08" iyz="0" izz="0.08"/></inertial></link>
  <link name="tip"/>
  <joint name="hinge" type="continuous"><parent link="base"/><child link="rod"/><axis xyz="0 1 0"/></joint>
  <joint name="weld" type="fixed"><parent link="rod"/><child link="tip"/><origin xyz="1 0 0"/></joint>
</robot>"""


def test_a_model_from_a_string_has_names_frames_and_joints():
    model = vdc.Model.from_urdf_string(PENDULUM)
    assert model.name == "pendulum" and model.source == "<string>" and model.dof == 1
    assert model.joint_names == ["hinge"]
    assert model.frames == ["base", "rod", "tip"]
    assert model.bodies == ["base", "rod"]
    (joint,) = model.joints
    assert joint["name"] == "hinge" and joint["type"] == "continuous" and joint["limits"] is None
    assert (joint["parent"], joint["child"]) == ("base", "rod")
    assert np.array_equal(joint["axis"], [0.0, 1.0, 0.0])
    assert model.joint_index("hinge") == 0
    assert np.array_equal(model.joint_vector({"hinge": 0.25}), [0.25])
    assert "pendulum" in repr(model)


def test_holding_the_rod_level_takes_its_weight_times_the_lever():
    robot = vdc.Robot(vdc.Model.from_urdf_string(PENDULUM))
    (tau,) = robot.inverse_dynamics([0.0], [0.0], [0.0])
    assert abs(tau + 0.5 * 9.81) < 1e-12


def test_the_panda_from_a_file():
    model = vdc.Model.from_urdf(URDF / "panda.urdf")
    assert model.dof == 9 and model.joint_names[0] == "panda_joint1"
    assert "panda_hand_tcp" in model.frames
    limits = model.joints[0]["limits"]
    assert limits["lower"] < 0 < limits["upper"] and limits["effort"] > 0
    assert all(isinstance(w, str) and "\n" not in w for w in model.warnings)
    # One 7-joint arm whose hand holds the two fingers.
    (arm,) = model.arms
    assert arm["joints"] == [f"panda_joint{i}" for i in range(1, 8)]
    assert arm["hand"] == ["panda_finger_joint1", "panda_finger_joint2"]


def test_the_dual_arm_robot_has_two_arms_of_three_joints():
    model = vdc.Model.from_urdf(ROBOTS / "dual_arm_3link" / "robot.urdf")
    arms = model.arms
    assert sorted(tuple(a["joints"]) for a in arms) == [
        ("left_joint1", "left_joint2", "left_joint3"),
        ("right_joint1", "right_joint2", "right_joint3"),
    ]
    assert arms == vdc.Decomposition(model).arms
    assert sorted(a["name"] for a in arms) == ["left", "right"]
    assert all(a["hand"] == [] for a in arms)
    assert all(a["tip_frame"] in model.frames for a in arms)


def test_warnings_are_one_line_each():
    text = PENDULUM.replace('<link name="tip"/>', '<link name="tip"/><link name="loose"/>')
    # Two roots: an error naming both, not a warning.
    two_roots = r"^<string>: the robot has 2 root links \(base, loose\); exactly one link"
    with pytest.raises(vdc.UrdfError, match=two_roots):
        vdc.Model.from_urdf_string(text)
    mimic = PENDULUM.replace(
        "</robot>",
        '<link name="arm2"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>'
        '</inertial></link><joint name="follower" type="continuous"><parent link="rod"/><child link="arm2"/>'
        '<mimic joint="hinge"/></joint></robot>',
    )
    model = vdc.Model.from_urdf_string(mimic, "mimic.urdf")
    (warning,) = model.warnings
    assert warning.startswith("mimic.urdf: joint 'follower'") and "mimics 'hinge'" in warning


def u_of(pose):
    """``^A U_B`` of the placement ``^A T_B``: forces [f; m] from frame B to frame A."""
    r, p = pose[:3, :3], pose[:3, 3]
    skew = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    u = np.zeros((6, 6))
    u[:3, :3] = r
    u[3:, 3:] = r
    u[3:, :3] = skew @ r
    return u


def test_u_matrices_follow_from_the_frame_placements():
    model = vdc.Model.from_urdf(URDF / "panda.urdf")
    robot = vdc.Robot(model)
    decomposition = vdc.Decomposition(model)
    q = np.linspace(-0.8, 0.9, model.dof)
    u = decomposition.u_matrices(q)
    world = robot.frame_placements(q)
    cuts = {c["name"]: c for c in decomposition.cuts}
    for (a, b), matrix in u.items():
        assert matrix.shape == (6, 6) and matrix.dtype == np.float64
        if a in world and b in world:  # body frame to a link frame welded to it
            relative = np.linalg.inv(world[a]) @ world[b]
            np.testing.assert_allclose(matrix, u_of(relative), atol=1e-12)
    # Across joint j, from T_j to B_j: the joint's own motion (a rotation about its axis by q_j).
    for j, joint in enumerate(model.joints):
        across = u[(f"T_{joint['name']}", f"B_{joint['name']}")]
        axis = joint["axis"]
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        rotation = np.eye(3) + np.sin(q[j]) * k + (1 - np.cos(q[j])) * k @ k
        if joint["type"] == "prismatic":
            continue
        np.testing.assert_allclose(across[:3, :3], rotation, atol=1e-12)
        np.testing.assert_allclose(across[:3, 3:], 0, atol=0)
        assert cuts[f"T_{joint['name']}"]["side"] == "T"
        assert cuts[f"B_{joint['name']}"]["driving"] == ("joint", joint["name"])


def test_u_matrices_default_to_the_zero_configuration():
    model = vdc.Model.from_urdf(ROBOTS / "dual_arm_3link" / "robot.urdf")
    decomposition = vdc.Decomposition(model)
    at_zero = decomposition.u_matrices()
    assert at_zero.keys() == decomposition.u_matrices(np.zeros(model.dof)).keys()
    for key, matrix in decomposition.u_matrices(np.zeros(model.dof)).items():
        assert np.array_equal(matrix, at_zero[key])
    kinds = {kind for kind, _ in decomposition.subsystems}
    assert kinds == {"object", "joint"}
    assert "digraph" in decomposition.to_dot() and decomposition.to_text()
