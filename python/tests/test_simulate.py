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
