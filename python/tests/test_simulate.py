"""vdc.simulate: a scenario file's run as a dict and arrays, and the same files `vdc simulate` writes."""

import csv
import json

import numpy as np
import vdc
from conftest import ROBOTS


def short_paper_scenario(tmp_path, duration=0.5):
    text = (ROBOTS / "dual_arm_3link" / "scenario.toml").read_text()
    robot = (ROBOTS / "dual_arm_3link" / "robot.urdf").as_posix()
    text = text.replace('robot = "robot.urdf"', f'robot = "{robot}"')
    text = text.replace("duration = 20.0", f"duration = {duration}")
    path = tmp_path / "scenario.toml"
    path.write_text(text)
    return path


def test_simulate_returns_the_summary_and_the_trajectory(tmp_path):
    run = vdc.simulate(short_paper_scenario(tmp_path))
    names = run["joint_names"]
    steps = run["summary"]["steps"]
    assert len(names) == 6 and run["time"].shape == (steps,)
    for key in ("q", "qd", "q_desired", "qd_desired", "tau"):
        assert run[key].shape == (steps, 6) and run[key].dtype == np.float64
    np.testing.assert_allclose(np.diff(run["time"]), 1e-3, rtol=1e-9)
    assert run["nu_total"].shape == (steps,)
    assert run["out"] is None and run["figures"] == []
    # The summary's per-joint statistics are those of the returned arrays.
    summary = run["summary"]
    for j, name in enumerate(names):
        error = run["q_desired"][:, j] - run["q"][:, j]
        stats = summary["joints"][name]
        np.testing.assert_allclose(stats["max_abs_error"], np.abs(error).max(), rtol=1e-12)
        np.testing.assert_allclose(stats["max_abs_torque"], np.abs(run["tau"][:, j]).max(), rtol=1e-12)


def test_simulate_writes_what_the_command_line_writes(tmp_path):
    out = tmp_path / "out"
    run = vdc.simulate(short_paper_scenario(tmp_path), out=out, figures=False)
    assert run["out"] == str(out)
    written = json.loads((out / "summary.json").read_text())
    assert written == run["summary"]
    with open(out / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert len(rows) - 1 == len(run["time"])  # a header, then one row per control step
    header = rows[0]
    for j, name in enumerate(run["joint_names"]):
        for key, unit, array in (("q", "rad", "q"), ("qd", "rad/s", "qd"), ("q_d", "rad", "q_desired")):
            column = header.index(f"{name}.{key} [{unit}]")
            values = np.array([float(r[column]) for r in rows[1:]])
            # The CSV holds the shortest text that reads back as the same number.
            np.testing.assert_array_equal(values, run[array][:, j])
    times = np.array([float(r[header.index("t [s]")]) for r in rows[1:]])
    np.testing.assert_array_equal(times, run["time"])


def test_simulate_non_adaptive_and_without_certificate(tmp_path):
    run = vdc.simulate(short_paper_scenario(tmp_path, 0.2), adaptive=False, certificate=False)
    assert run["nu_total"] is None
    assert run["summary"]["adaptive"] is False


def short_scenario(tmp_path, robot_dir, file, duration):
    text = (ROBOTS / robot_dir / file).read_text()
    robot = (ROBOTS / robot_dir / "robot.urdf").as_posix()
    text = text.replace('robot = "robot.urdf"', f'robot = "{robot}"')
    text = text.replace("duration = 20.0", f"duration = {duration}")
    path = tmp_path / file
    path.write_text(text)
    return path


def test_simulate_runs_the_scenarios_base_as_the_command_line_does(tmp_path):
    # The paper's robot free-floating: the base turns while momentum is kept (the same closed loop as
    # `vdc simulate`, not a base welded to the world).
    run = vdc.simulate(short_scenario(tmp_path, "dual_arm_3link", "space.toml", 1.0), out=tmp_path / "space",
                       figures=False)
    base = run["summary"]["base"]
    assert base["mode"] == "free-floating"
    assert base["max_attitude_change_rad"] > 1e-3, base
    assert base["momentum"]["relative_drift"] < 1e-8, base["momentum"]
    assert base["momentum"]["balance"] == "conserved", base["momentum"]
    assert json.loads((tmp_path / "space" / "summary.json").read_text()) == run["summary"]
    with open(tmp_path / "space" / "trajectory.csv", newline="") as f:
        header = next(csv.reader(f))
    assert any(column.startswith("base.") for column in header), header
    # The quad arm free-flying: the thrusters hold the base's pose.
    run = vdc.simulate(short_scenario(tmp_path, "quad_arm_torso", "free_flying.toml", 0.2), figures=False)
    base = run["summary"]["base"]
    assert base["mode"] == "free-flying"
    assert base["max_position_error_m"] < 1e-3, base
    # The thrusters' impulse enters the momentum balance; the torso's estimates are named by its link.
    assert base["momentum"]["balance"] == "impulse", base["momentum"]
    assert list(base["estimates"]) == ["torso"], base
    assert base["estimates"]["torso"]["m"]["nominal"] == 30.0, base["estimates"]
