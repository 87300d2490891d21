"""The controller in a loop of one's own: a closed loop of Plant and Controller stepped from Python
tracks its trajectories, Python callables drive it exactly as the equivalent expressions do, and the
loop gives what the library's own simulation of the same scenario gives, with a fixed base and with a
free-flying one; a floating plant keeps its momentum balance."""

import math

import numpy as np
import pytest
import vdc
from conftest import ROBOTS

DUAL_ARM = ROBOTS / "dual_arm_3link" / "robot.urdf"

# The paper's trajectories (robots/dual_arm_3link/scenario.toml).
DESIRED = {
    "left_joint1": "3 * pi / 8 - pi / 8 * sin(pi * t / 5 - pi / 2)",
    "left_joint2": "0",
    "left_joint3": "0",
    "right_joint1": "pi / 4 - pi / 4 * sin(pi * t / 5 - pi / 2)",
    "right_joint2": "pi / 8 - pi / 8 * sin(pi * t / 5 - pi / 2)",
    "right_joint3": "pi / 4 - pi / 4 * sin(pi * t / 5 - pi / 2)",
}
GAINS = {"lambda": 10.0, "k_joint": 20.0, "k_body": 50.0, "rho": 500.0}
BOUNDS = {"initial_fraction": 0.5, "lower_fraction": 0.1, "upper_fraction": 10.0}


def paper_robot():
    model = vdc.Model.from_urdf(DUAL_ARM)
    actuator = vdc.Actuator(rotor_inertia=2.0, coulomb=0.4, coulomb_smoothing=0.01)
    return vdc.Robot(model, gravity=[0, 0, 0], actuators=actuator)


def run_loop(robot, controller, duration, rate=1000.0, substeps=2):
    """Zero-order hold at ``rate`` Hz: measure, step the controller, hold its efforts for a period."""
    q0, _, _ = controller.desired(0.0)
    _, qd0, _ = controller.desired(0.0)
    plant = vdc.Plant(robot, q0, qd0)
    dt = 1.0 / rate
    errors = []
    for k in range(int(round(duration * rate)) + 1):
        t = k * dt
        tau = controller.step(t, plant.q, plant.qd)
        q_desired, _, _ = controller.desired(t)
        errors.append(q_desired - plant.q)
        plant.advance(tau, dt, substeps)
    return np.array(errors)


def test_a_closed_loop_stepped_from_python_tracks_the_paper_trajectories():
    robot = paper_robot()
    controller = vdc.Controller(
        robot, DESIRED, GAINS, bounds=BOUNDS, coulomb_smoothing=0.01
    )
    errors = run_loop(robot, controller, duration=4.0)
    tail = np.abs(errors[len(errors) // 2 :]).max()
    # Measured: 4.0e-4 rad over the second half of 4 s (the paper's run reaches 4e-4 after 10 s).
    assert tail < 1.2e-3, tail
    # The estimates moved from their initial half of the nominal values.
    assert not np.allclose(controller.parameters, 0.5 * controller.nominal_parameters)


def test_the_loop_gives_what_the_library_simulation_gives(tmp_path):
    """The same scenario run by vdc.simulate and by a loop of Plant and Controller in Python."""
    scenario = (ROBOTS / "dual_arm_3link" / "scenario.toml").read_text()
    scenario = scenario.replace('robot = "robot.urdf"', f'robot = "{DUAL_ARM.as_posix()}"')
    scenario = scenario.replace("duration = 20.0", "duration = 1.0")
    path = tmp_path / "scenario.toml"
    path.write_text(scenario)
    run = vdc.simulate(path, certificate=False)

    robot = paper_robot()
    controller = vdc.Controller(robot, DESIRED, GAINS, bounds=BOUNDS, coulomb_smoothing=0.01)
    plant = vdc.Plant(robot, run["q"][0], run["qd"][0])
    for k, t in enumerate(run["time"]):
        tau = controller.step(t, plant.q, plant.qd)
        np.testing.assert_allclose(plant.q, run["q"][k], rtol=0, atol=1e-12)
        np.testing.assert_allclose(tau, run["tau"][k], rtol=0, atol=1e-9)
        plant.advance(tau, 1e-3, 2)


def test_default_gains_are_the_library_rule_as_a_scenario_applies_it(tmp_path):
    """A scenario that gives no gain, run by vdc.simulate, and a Controller given none, stepped from
    Python: the same efforts at every step, so both take their defaults from the one rule."""
    urdf = DUAL_ARM.as_posix()
    joints = "".join(f'[joints.{name}]\ndesired = "{text}"\n' for name, text in DESIRED.items())
    path = tmp_path / "defaults.toml"
    path.write_text(
        f'robot = "{urdf}"\nduration = 0.5\ncontrol_rate = 500.0\ngravity = [0.0, 0.0, -9.81]\n'
        # The URDF's <dynamics friction> would be the scenario's default: zero it, as the Robot has none.
        "[actuators]\nrotor_inertia = 0.5\ncoulomb = 0.0\nviscous = 0.0\ncoulomb_smoothing = 0.01\n"
        + joints
    )
    run = vdc.simulate(path, certificate=False)
    robot = vdc.Robot(
        vdc.Model.from_urdf(DUAL_ARM),
        gravity=[0, 0, -9.81],
        actuators=vdc.Actuator(rotor_inertia=0.5, coulomb_smoothing=0.01),
    )
    controller = vdc.Controller(robot, DESIRED, control_rate=500.0, coulomb_smoothing=0.01)
    assert controller.gains["right_joint1"]["k_joint"] > 0
    plant = vdc.Plant(robot, run["q"][0], run["qd"][0])
    for k, t in enumerate(run["time"]):
        tau = controller.step(t, plant.q, plant.qd)
        np.testing.assert_allclose(tau, run["tau"][k], rtol=0, atol=1e-9)
        plant.advance(tau, 1.0 / 500.0, 2)
    # And they track: the second half's largest error, measured 4.0e-7 rad over 0.5 s.
    error = np.abs(run["q_desired"] - run["q"])[len(run["time"]) // 2 :].max()
    assert error < 1.2e-6, error


def sinusoid(t):
    return (0.5 * math.sin(2 * t), math.cos(2 * t), -2.0 * math.sin(2 * t))


def test_a_python_callable_drives_the_controller_as_its_expression_does():
    robot = paper_robot()
    as_text = dict(DESIRED, right_joint2="0.5*sin(2*t)")
    as_callable = dict(DESIRED, right_joint2=sinusoid)
    by_text = vdc.Controller(robot, as_text, GAINS)
    by_callable = vdc.Controller(robot, as_callable, GAINS)
    q = np.linspace(0.1, 0.6, 6)
    for k in range(50):
        t = 0.01 * k
        qd = np.cos(t) * np.ones(6)
        np.testing.assert_allclose(
            by_callable.step(t, q, qd), by_text.step(t, q, qd), rtol=1e-12, atol=1e-12
        )
    for a, b in zip(by_callable.desired(0.3), by_text.desired(0.3)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)


def test_constants_and_per_joint_gains():
    robot = paper_robot()
    trajectories = {name: 0.1 for name in robot.joint_names}
    gains = {"body_bandwidth": 20.0, "joints": {"left_joint2": {"lambda": 3.0, "k_joint": 7.0}}}
    controller = vdc.Controller(robot, trajectories, gains, adaptive=False)
    g = controller.gains
    assert g["left_joint2"]["lambda"] == 3.0 and g["left_joint2"]["k_joint"] == 7.0
    assert g["left_joint1"]["lambda"] == 10.0  # the rule's: min(10, control_rate / 50)
    assert g["left_joint1"]["k_body"].shape == (6,) and g["left_joint1"]["k_body"][0] > 0
    q_desired, qd_desired, _ = controller.desired(5.0)
    assert np.array_equal(q_desired, np.full(6, 0.1)) and not qd_desired.any()
    before = controller.parameters.copy()
    controller.step(0.0, np.zeros(6), np.zeros(6))
    controller.step(0.001, np.zeros(6), np.ones(6))
    assert np.array_equal(before, controller.parameters)  # non-adaptive: estimates frozen


@pytest.mark.parametrize("parameterization, per_body", [("zhu13", 13), ("physical10", 10)])
def test_the_parameterization_sets_the_number_of_estimates(parameterization, per_body):
    robot = paper_robot()
    controller = vdc.Controller(
        robot, {n: 0.0 for n in robot.joint_names}, parameterization=parameterization
    )
    assert controller.parameters.shape == (6 * (per_body + 2),)


FLYING_BASE = """mode = "free-flying"
desired_position = ["0.05 * (1 - cos(2 * pi * t / 10))", "0.02 * (1 - cos(2 * pi * t / 5))", "0"]
desired_rpy = ["0", "0", "0.1 * (1 - cos(2 * pi * t / 10))"]
lambda = 5.0
k_body = [400.0, 400.0, 400.0, 20.0, 20.0, 20.0]"""


def test_a_free_flying_loop_gives_what_the_library_simulation_gives(tmp_path):
    """The paper's robot with a free-flying base, run by vdc.simulate and by a loop of a floating Plant
    and a free-flying Controller in Python: measure the base, step, hold the wrench and the efforts."""
    scenario = (ROBOTS / "dual_arm_3link" / "space.toml").read_text()
    scenario = scenario.replace('robot = "robot.urdf"', f'robot = "{DUAL_ARM.as_posix()}"')
    scenario = scenario.replace("duration = 20.0", "duration = 0.5")
    scenario = scenario.replace('mode = "free-floating"', FLYING_BASE)
    path = tmp_path / "flying.toml"
    path.write_text(scenario)
    run = vdc.simulate(path, certificate=False)
    assert run["summary"]["base"]["mode"] == "free-flying"

    robot = paper_robot()
    controller = vdc.Controller(robot, DESIRED, GAINS, bounds=BOUNDS, coulomb_smoothing=0.01)
    controller.set_free_flying(
        ["0.05 * (1 - cos(2 * pi * t / 10))", "0.02 * (1 - cos(2 * pi * t / 5))", 0.0],
        [0.0, 0.0, "0.1 * (1 - cos(2 * pi * t / 10))"],
        gains={"lambda": 5.0, "k_body": [400.0, 400.0, 400.0, 20.0, 20.0, 20.0], "rho": 500.0},
    )
    plant = vdc.Plant(robot, run["q"][0], run["qd"][0], base_pose=np.eye(4))
    for k, t in enumerate(run["time"]):
        pose, velocity = plant.base
        controller.set_base_motion(pose, velocity)
        tau = controller.step(t, plant.q, plant.qd)
        np.testing.assert_allclose(plant.q, run["q"][k], rtol=0, atol=1e-12)
        np.testing.assert_allclose(tau, run["tau"][k], rtol=0, atol=1e-9)
        plant.set_base_wrench(controller.base_wrench)
        if k + 1 < len(run["time"]):
            plant.advance(tau, 1e-3, 2)
    final = run["summary"]["base"]["final_pose"]
    pose, _ = plant.base
    np.testing.assert_allclose(pose[:3, 3], final[:3], rtol=0, atol=1e-12)
    assert controller.base_control["angle_error"] < 1e-2, controller.base_control
    # The torso's estimates are adapted from half the root link's nominal parameters.
    nominal = controller.base_nominal_parameters
    assert nominal[0] == 100.0  # the URDF's base mass, kg
    assert not np.allclose(controller.base_parameters, 0.5 * nominal)
    assert run["summary"]["base"]["estimates"]["base"]["m"]["final"] == controller.base_parameters[0]


def test_a_floating_plant_keeps_its_momentum_balance():
    """A free-floating robot driven by its joints keeps its momentum; with a base wrench, the momentum
    changes by the impulse the plant integrates (Newton's and Euler's laws for the whole robot)."""
    robot = paper_robot()
    plant = vdc.Plant(robot, np.zeros(6), base_velocity=[0.0, 0.0, 0.0, 0.0, 0.0, 0.1])
    assert vdc.Plant(robot, np.zeros(6)).base is None
    assert vdc.Plant(robot, np.zeros(6)).momentum() is None
    start = plant.momentum()
    for k in range(200):
        plant.advance(np.full(6, math.sin(0.05 * k)), 1e-3, 2)
    m = plant.momentum()
    drift = np.abs(m["angular"] - start["angular"]).max() / m["angular_scale"]
    # Measured: 1.6e-15 relative to the bodies' own momenta after 0.2 s.
    assert drift < 5e-15, drift
    assert np.abs(plant.base[1]).max() > 1e-3
    plant.set_base_wrench([5.0, -3.0, 0.0, 0.0, 0.0, 2.0])
    start = plant.momentum()
    for _ in range(200):
        plant.advance(np.zeros(6), 1e-3, 2)
    m = plant.momentum()
    change = m["angular"] - start["angular"]
    impulse = m["angular_impulse"] - start["angular_impulse"]
    assert np.abs(change).max() > 0.1, change
    balance = np.abs(change - impulse).max() / m["angular_scale"]
    # Measured: 7.6e-16 relative, the momentum itself changing by 0.11 of its scale.
    assert balance < 3e-15, balance
    assert plant.base_acceleration.shape == (6,)
    with pytest.raises(vdc.DynamicsError, match="fixed"):
        vdc.Plant(robot, np.zeros(6)).set_base_wrench(np.zeros(6))


def test_bad_free_flying_arguments_name_the_argument():
    controller = vdc.Controller(paper_robot(), DESIRED, GAINS)
    with pytest.raises(vdc.DynamicsError, match="desired_position: expected three trajectories, got 2"):
        controller.set_free_flying(["0", "0"])
    with pytest.raises(vdc.TrajectoryError, match="desired_rpy.pitch"):
        controller.set_free_flying(None, ["0", "sin(", "0"])
    with pytest.raises(vdc.DynamicsError, match="unknown key 'lamda'"):
        controller.set_free_flying(gains={"lamda": 1.0})
    with pytest.raises(vdc.DynamicsError, match="one rho per base parameter"):
        controller.set_free_flying(gains={"rho": [1.0, 2.0]})
    assert controller.base_wrench is None and controller.base_parameters is None
