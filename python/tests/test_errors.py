"""Every error path through Python: the exception class (all under vdc.VdcError, or TypeError for an
argument of the wrong type) and the library's one-line message naming what is at fault. Bad input never
brings the interpreter down."""

import math

import numpy as np
import pytest
import vdc
from conftest import ROBOTS, URDF

PANDA = URDF / "panda.urdf"


@pytest.fixture(scope="module")
def panda():
    return vdc.Robot(vdc.Model.from_urdf(PANDA))


def raises(kind, *fragments):
    """A context checking the class and that the one-line message holds every fragment."""

    class Check:
        def __enter__(self):
            self.context = pytest.raises(kind)
            self.info = self.context.__enter__()
            return self.info

        def __exit__(self, *exc):
            handled = self.context.__exit__(*exc)
            message = str(self.info.value)
            assert "\n" not in message, message
            for fragment in fragments:
                assert fragment in message, f"{fragment!r} not in {message!r}"
            return handled

    return Check()


def test_every_error_class_shares_one_base():
    for kind in (
        vdc.UrdfError,
        vdc.UnknownNameError,
        vdc.DynamicsError,
        vdc.TrajectoryError,
        vdc.ScenarioError,
        vdc.OutputError,
    ):
        assert issubclass(kind, vdc.VdcError) and issubclass(kind, Exception)


# --- robot descriptions ---------------------------------------------------------------------------


def test_a_missing_urdf_file(tmp_path):
    missing = tmp_path / "nothing.urdf"
    with raises(vdc.UrdfError, str(missing), "cannot read the file"):
        vdc.Model.from_urdf(missing)


def test_urdf_text_that_is_not_xml():
    with raises(vdc.UrdfError, "my.urdf"):
        vdc.Model.from_urdf_string("<robot name='x'><link", source="my.urdf")


def test_a_joint_to_a_missing_link():
    text = """<robot name="r"><link name="a"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>
    </robot>"""
    with raises(vdc.UrdfError, "<string>", "joint 'j'", "'b'", "does not exist"):
        vdc.Model.from_urdf_string(text)


def test_a_negative_mass():
    text = """<robot name="r"><link name="a"><inertial><mass value="-1"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"""
    with raises(vdc.UrdfError, "link 'a'", "negative"):
        vdc.Model.from_urdf_string(text)


def bad_urdf_tables():
    """The files of tests/data/urdf/bad by its README's tables: (must be rejected, must load)."""
    rejected, accepted, table = [], [], None
    for line in (URDF / "bad" / "README.md").read_text().splitlines():
        if line.startswith("## "):
            table = rejected if "rejected" in line.lower() else accepted
        elif line.startswith("| `") and table is not None:
            table.append(line.split("`")[1])
    return rejected, accepted


def test_every_bad_urdf_of_the_test_data_is_an_error_not_a_crash():
    rejected, accepted = bad_urdf_tables()
    assert len(rejected) >= 25 and accepted
    on_disk = {p.name for p in (URDF / "bad").glob("*.urdf")}
    assert set(rejected) | set(accepted) == on_disk
    for name in rejected:
        with raises(vdc.UrdfError, name):
            vdc.Model.from_urdf(URDF / "bad" / name)
    for name in accepted:
        model = vdc.Model.from_urdf(URDF / "bad" / name)
        assert all(name in w and "\n" not in w for w in model.warnings)


def test_unknown_names(panda):
    model = panda.model
    with raises(vdc.UnknownNameError, "no movable joint named 'elbow'"):
        model.joint_index("elbow")
    with raises(vdc.UnknownNameError, "no link named 'gripper'"):
        panda.frame_placement("gripper", np.zeros(9))
    with raises(vdc.UnknownNameError, "no movable joint named 'nope'"):
        model.joint_vector({"nope": 1.0})


# --- joint arrays ---------------------------------------------------------------------------------


def test_a_joint_array_of_the_wrong_length(panda):
    with raises(vdc.DynamicsError, "q: expected 9 values", "got 3"):
        panda.inverse_dynamics([0.0, 0.0, 0.0], np.zeros(9), np.zeros(9))


def test_a_non_finite_joint_value_names_the_joint(panda):
    qd = np.zeros(9)
    qd[3] = math.nan
    with raises(vdc.DynamicsError, "qd of joint 'panda_joint4' is not finite"):
        panda.inverse_dynamics(np.zeros(9), qd, np.zeros(9))
    tau = np.zeros(9)
    tau[0] = math.inf
    with raises(vdc.DynamicsError, "tau of joint 'panda_joint1' is not finite"):
        panda.forward_dynamics(np.zeros(9), np.zeros(9), tau)


def test_a_two_dimensional_array(panda):
    with raises(vdc.DynamicsError, "q: expected a 1-D array", "(3, 3)"):
        panda.mass_matrix(np.zeros((3, 3)))


def test_arrays_of_other_types_and_layouts_are_converted(panda):
    q = np.linspace(-1, 1, 18)[::2]  # not contiguous
    expected = panda.inverse_dynamics(np.ascontiguousarray(q), np.zeros(9), np.zeros(9))
    np.testing.assert_array_equal(panda.inverse_dynamics(q, np.zeros(9), np.zeros(9)), expected)
    as_float32 = panda.inverse_dynamics(q.astype(np.float32), np.zeros(9), np.zeros(9))
    assert as_float32.shape == (9,)


def test_an_argument_of_the_wrong_type(panda):
    with raises(TypeError, "q: expected a sequence of numbers"):
        panda.inverse_dynamics("abc", np.zeros(9), np.zeros(9))
    with raises(TypeError, "q: expected a sequence of numbers"):
        panda.inverse_dynamics(None, np.zeros(9), np.zeros(9))


def test_a_mapping_that_misses_or_misnames_joints(panda):
    values = {name: 0.0 for name in panda.joint_names}
    del values["panda_joint2"]
    del values["panda_joint5"]
    with raises(vdc.DynamicsError, "q: no value for joint 'panda_joint2' (and 1 more)"):
        panda.inverse_dynamics(values, np.zeros(9), np.zeros(9))
    values["panda_joint2"] = values["panda_joint5"] = 0.0
    values["panda_joint8"] = 0.0
    with raises(vdc.UnknownNameError, "qdd: ", "no movable joint named 'panda_joint8'"):
        panda.inverse_dynamics(np.zeros(9), np.zeros(9), values)
    del values["panda_joint8"]
    values["panda_joint1"] = "fast"
    with raises(TypeError, "qd: the value of joint 'panda_joint1' must be a number"):
        panda.inverse_dynamics(np.zeros(9), values, np.zeros(9))


# --- robots, actuators, floating base ---------------------------------------------------------------


def test_bad_gravity():
    model = vdc.Model.from_urdf(PANDA)
    with raises(vdc.DynamicsError, "gravity: expected 3 numbers, got 2"):
        vdc.Robot(model, gravity=[0.0, -9.81])
    with raises(vdc.DynamicsError, "gravity", "not a finite number"):
        vdc.Robot(model, gravity=[0.0, 0.0, math.inf])


def test_bad_actuators():
    model = vdc.Model.from_urdf(PANDA)
    with raises(vdc.DynamicsError, "actuator"):
        vdc.Robot(model, actuators=vdc.Actuator(rotor_inertia=-1.0))
    with raises(vdc.DynamicsError, "panda_joint3"):
        vdc.Robot(model, actuators={"panda_joint3": vdc.Actuator(coulomb=math.nan)})
    with raises(vdc.UnknownNameError, "no movable joint named 'wrist'"):
        vdc.Robot(model, actuators={"wrist": vdc.Actuator()})
    with raises(TypeError, "actuators: expected an Actuator"):
        vdc.Robot(model, actuators=0.5)
    with raises(TypeError, "actuators['panda_joint1']: expected an Actuator"):
        vdc.Robot(model, actuators={"panda_joint1": 0.5})


def test_forward_dynamics_of_a_joint_that_moves_no_inertia():
    text = """<robot name="r"><link name="a"/><link name="b"/>
      <joint name="spin" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"""
    robot = vdc.Robot(vdc.Model.from_urdf_string(text))
    with raises(vdc.DynamicsError, "joint 'spin' has no inertia to accelerate"):
        robot.forward_dynamics([0.0], [0.0], [1.0])


def test_a_base_pose_that_is_not_a_pose(panda):
    zeros = np.zeros(9)
    sheared = np.eye(4)
    sheared[0, 1] = 0.5
    with raises(vdc.DynamicsError, "base_pose", "not a rotation matrix"):
        panda.floating_inverse_dynamics(sheared, np.zeros(6), np.zeros(6), zeros, zeros, zeros)
    with raises(vdc.DynamicsError, "base_pose: expected a (4, 4) homogeneous matrix"):
        panda.floating_inverse_dynamics(np.eye(3), np.zeros(6), np.zeros(6), zeros, zeros, zeros)
    bottom = np.eye(4)
    bottom[3, 0] = 1.0
    with raises(vdc.DynamicsError, "base_pose: the last row must be [0, 0, 0, 1]"):
        panda.floating_inverse_dynamics(bottom, np.zeros(6), np.zeros(6), zeros, zeros, zeros)
    with raises(vdc.DynamicsError, "base_velocity: expected 6 numbers, got 3"):
        panda.floating_forward_dynamics(np.eye(4), np.zeros(3), zeros, zeros, np.zeros(6), zeros)
    with raises(vdc.DynamicsError, "base_wrench", "not a finite number"):
        panda.floating_forward_dynamics(
            np.eye(4), np.zeros(6), zeros, zeros, [0, 0, math.nan, 0, 0, 0], zeros
        )


# --- the plant -------------------------------------------------------------------------------------


def test_plant_errors(panda):
    plant = vdc.Plant(panda, np.zeros(9))
    with raises(vdc.DynamicsError, "dt: -0.001 s must be positive"):
        plant.advance(np.zeros(9), -0.001)
    with raises(vdc.DynamicsError, "substeps: must be at least 1"):
        plant.advance(np.zeros(9), 0.001, 0)
    with raises(vdc.DynamicsError, "tau: expected 9 values"):
        plant.advance(np.zeros(2), 0.001)
    with raises(vdc.DynamicsError, "initial q: expected 9 values"):
        vdc.Plant(panda, np.zeros(4))


def test_a_diverging_plant_names_the_joint():
    text = """<robot name="r"><link name="a"/>
      <link name="b"><inertial><mass value="1e-9"/>
        <inertia ixx="1e-12" ixy="0" ixz="0" iyy="1e-12" iyz="0" izz="1e-12"/></inertial></link>
      <joint name="slide" type="prismatic"><parent link="a"/><child link="b"/><axis xyz="1 0 0"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"""
    robot = vdc.Robot(vdc.Model.from_urdf_string(text), gravity=[0, 0, 0])
    plant = vdc.Plant(robot, [0.0])
    with raises(vdc.DynamicsError, "the simulation diverged", "joint 'slide'"):
        for _ in range(100):
            plant.advance([1e300], 1.0)


# --- the controller --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def arm():
    return vdc.Robot(vdc.Model.from_urdf(ROBOTS / "dual_arm_3link" / "robot.urdf"), gravity=[0, 0, 0])


def held(robot, **overrides):
    trajectories = {name: 0.0 for name in robot.joint_names}
    trajectories.update(overrides)
    return trajectories


def test_bad_expressions(arm):
    with raises(vdc.TrajectoryError, "trajectory of joint 'left_joint2'", "syntax error"):
        vdc.Controller(arm, held(arm, left_joint2="sin(t"))
    with raises(vdc.TrajectoryError, "unknown variable 'x'"):
        vdc.Controller(arm, held(arm, left_joint2="2*x"))
    with raises(vdc.TrajectoryError, "unsupported function 'foo'"):
        vdc.Controller(arm, held(arm, left_joint2="foo(t)"))
    with raises(vdc.TrajectoryError, "empty expression"):
        vdc.Controller(arm, held(arm, left_joint2="  "))
    with raises(vdc.TrajectoryError, "trajectory of joint 'left_joint2'", "not a finite number"):
        vdc.Controller(arm, held(arm, left_joint2=math.inf))


def test_trajectories_that_miss_or_misname_joints(arm):
    trajectories = held(arm)
    del trajectories["right_joint3"]
    with raises(vdc.DynamicsError, "trajectory of joint 'right_joint3'", "missing"):
        vdc.Controller(arm, trajectories)
    with raises(vdc.UnknownNameError, "no movable joint named 'neck'"):
        vdc.Controller(arm, held(arm, neck="t"))
    with raises(TypeError, "trajectories['left_joint1']: expected an expression in t"):
        vdc.Controller(arm, held(arm, left_joint1=[1, 2]))


def test_a_callable_that_raises_or_returns_nonsense(arm):
    def broken(t):
        raise ZeroDivisionError("no trajectory here")

    controller = vdc.Controller(arm, held(arm, right_joint1=broken), q0=np.zeros(6))
    with raises(vdc.TrajectoryError, "trajectory of joint 'right_joint1' at t = 0", "no trajectory here") as info:
        controller.step(0.0, np.zeros(6), np.zeros(6))
    assert isinstance(info.value.__cause__, ZeroDivisionError)
    wrong = vdc.Controller(arm, held(arm, right_joint1=lambda t: 1.0), q0=np.zeros(6))
    with raises(vdc.TrajectoryError, "must return (position, velocity, acceleration)", "float"):
        wrong.step(0.0, np.zeros(6), np.zeros(6))
    with raises(vdc.TrajectoryError, "right_joint1"):
        wrong.desired(0.5)
    # Without q0 the trajectories are evaluated at t = 0 for the gain rule: the error surfaces there.
    with raises(vdc.TrajectoryError, "trajectory of joint 'right_joint1' at t = 0", "no trajectory here"):
        vdc.Controller(arm, held(arm, right_joint1=broken), q0=None)
    not_finite = vdc.Controller(
        arm, held(arm, right_joint1=lambda t: (math.nan, 0.0, 0.0)), q0=np.zeros(6)
    )
    with raises(vdc.DynamicsError, "right_joint1"):
        not_finite.step(0.0, np.zeros(6), np.zeros(6))


def test_bad_gains(arm):
    with raises(vdc.DynamicsError, "gains: unknown key 'kp'"):
        vdc.Controller(arm, held(arm), {"kp": 1.0})
    with raises(vdc.DynamicsError, "gains of joint 'left_joint1'", "non-negative"):
        vdc.Controller(arm, held(arm), {"k_joint": -1.0})
    with raises(vdc.DynamicsError, "gains: k_body: expected 6 numbers, got 2"):
        vdc.Controller(arm, held(arm), {"k_body": [1.0, 2.0]})
    with raises(vdc.DynamicsError, "gains: give either k_body or body_bandwidth, not both"):
        vdc.Controller(arm, held(arm), {"k_body": 1.0, "k_body_bandwidth": 20.0})
    with raises(vdc.DynamicsError, "gains: give either k_joint or joint_bandwidth, not both"):
        vdc.Controller(arm, held(arm), {"k_joint": 1.0, "joint_bandwidth": 20.0})
    with raises(vdc.DynamicsError, "body_bandwidth: -2 must be finite and non-negative"):
        vdc.Controller(arm, held(arm), {"body_bandwidth": -2.0})
    with raises(vdc.DynamicsError, "control_rate", "must be positive"):
        vdc.Controller(arm, held(arm), control_rate=0.0)
    with raises(vdc.DynamicsError, "q0: expected 6 values"):
        vdc.Controller(arm, held(arm), q0=[0.0])
    with raises(vdc.UnknownNameError, "no movable joint named 'hip'"):
        vdc.Controller(arm, held(arm), {"joints": {"hip": {"lambda": 1.0}}})
    with raises(vdc.DynamicsError, "gains: joints.left_joint1.gain: unknown key"):
        vdc.Controller(arm, held(arm), {"joints": {"left_joint1": {"gain": 1.0}}})
    with raises(TypeError, "gains: lambda: expected a number"):
        vdc.Controller(arm, held(arm), {"lambda": "fast"})
    with raises(vdc.DynamicsError, "parameterization: 'zhu' is not one of"):
        vdc.Controller(arm, held(arm), parameterization="zhu")
    with raises(vdc.DynamicsError, "bounds: unknown key 'initial'"):
        vdc.Controller(arm, held(arm), bounds={"initial": 0.5})
    with raises(vdc.DynamicsError, "coulomb_smoothing"):
        vdc.Controller(arm, held(arm), coulomb_smoothing=-1.0)


def test_bad_control_steps(arm):
    controller = vdc.Controller(arm, held(arm))
    with raises(vdc.DynamicsError, "time", "not finite"):
        controller.step(math.nan, np.zeros(6), np.zeros(6))
    with raises(vdc.DynamicsError, "q: expected 6 values"):
        controller.step(0.0, np.zeros(5), np.zeros(6))


# --- scenarios -------------------------------------------------------------------------------------


def test_a_missing_scenario(tmp_path):
    with raises(vdc.ScenarioError, "none.toml", "cannot read"):
        vdc.simulate(tmp_path / "none.toml")


def test_a_scenario_with_an_unknown_key_or_a_bad_value(tmp_path):
    path = tmp_path / "bad.toml"
    robot = (ROBOTS / "dual_arm_3link" / "robot.urdf").as_posix()
    path.write_text(f'robot = "{robot}"\nduration = 1.0\ncontrol_rate = 100.0\nspeed = 3\n')
    with raises(vdc.ScenarioError, "bad.toml", "speed"):
        vdc.simulate(path)
    path.write_text(f'robot = "{robot}"\nduration = -1.0\ncontrol_rate = 100.0\n')
    with raises(vdc.ScenarioError, "bad.toml: line 2: duration: -1 must be positive"):
        vdc.simulate(path)
    path.write_text('robot = "missing.urdf"\nduration = 1.0\ncontrol_rate = 100.0\n')
    with raises(vdc.ScenarioError, "bad.toml: robot:", "missing.urdf"):
        vdc.simulate(path)


def test_an_output_folder_that_cannot_be_made(tmp_path):
    scenario = (ROBOTS / "dual_arm_3link" / "scenario.toml").read_text()
    robot = (ROBOTS / "dual_arm_3link" / "robot.urdf").as_posix()
    path = tmp_path / "s.toml"
    path.write_text(scenario.replace('robot = "robot.urdf"', f'robot = "{robot}"').replace("20.0", "0.01", 1))
    blocker = tmp_path / "file"
    blocker.write_text("")
    with raises(vdc.OutputError, str(blocker / "out"), "cannot write"):
        vdc.simulate(path, out=blocker / "out")
