# %% [markdown]
# # The VDC paper's dual-arm experiment, from Python
#
# The planar dual-arm, three-link space robot of Wang, Xia, Li and Liang (*Modeling and virtual
# decomposition control with stability analysis for multi-arm-multi-joint space robot*) tracks the
# sinusoids of the paper's Tables 2 and 3 for 20 s under adaptive VDC whose 13 parameters per link and 2
# per joint start at half their true values. The scenario file holds every choice
# (`robots/dual_arm_3link/scenario.toml`); this script runs it twice, adaptive and with the estimates
# frozen, and draws the tracking errors, the torques and the virtual-power certificate.
#
# Run it as a script (`python examples/python/paper_experiment.py [--duration S] [--out DIR]`) or cell
# by cell in an editor that knows `# %%` cells. It needs `pip install ./python matplotlib`.

# %%
import argparse
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # figures go to files; remove this line in a notebook
import matplotlib.pyplot as plt
import numpy as np

import vdc

HERE = Path(__file__).resolve().parent
SCENARIO = HERE.parents[1] / "robots" / "dual_arm_3link" / "scenario.toml"

parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--duration", type=float, default=20.0, help="seconds to simulate (the paper: 20)")
parser.add_argument("--out", type=Path, default=Path("out/python_paper"), help="folder for the figures")
args, _ = parser.parse_known_args()
args.out.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## The robot and its decomposition

# %%
model = vdc.Model.from_urdf(SCENARIO.parent / "robot.urdf")
decomposition = vdc.Decomposition(model)
print(model)
for arm in model.arms:
    print("arm:", " -> ".join(arm["joints"]), "ends at", arm["tip_frame"])
u = decomposition.u_matrices(np.zeros(model.dof))
print(len(u), "U-matrices; across right_joint1 at q = 0:")
print(u[("T_right_joint1", "B_right_joint1")])

# %% [markdown]
# ## Adaptive and non-adaptive runs
#
# A shorter run than the paper's 20 s is a copy of the scenario with another `duration`.

# %%
scenario = SCENARIO
if args.duration != 20.0:
    text = SCENARIO.read_text()
    text = text.replace('robot = "robot.urdf"', f'robot = "{(SCENARIO.parent / "robot.urdf").as_posix()}"')
    text = text.replace("duration = 20.0", f"duration = {args.duration}")
    scenario = Path(tempfile.mkdtemp()) / "scenario.toml"
    scenario.write_text(text)

runs = {
    "adaptive": vdc.simulate(scenario, adaptive=True),
    "non-adaptive": vdc.simulate(scenario, adaptive=False),
}
for label, run in runs.items():
    summary = run["summary"]
    worst = max(summary["joints"].items(), key=lambda kv: kv[1]["max_abs_error_tail"])
    print(f"{label}: largest error over the second half {worst[1]['max_abs_error_tail']:.2e} rad ({worst[0]})")

# %% [markdown]
# ## Tracking errors per arm (the paper's Figs. 5 and 7)

# %%
names = runs["adaptive"]["joint_names"]
fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True, constrained_layout=True)
for column, (label, run) in enumerate(runs.items()):
    error = run["q_desired"] - run["q"]
    for row, side in enumerate(("right", "left")):
        ax = axes[row, column]
        for j, name in enumerate(names):
            if name.startswith(side):
                ax.plot(run["time"], error[:, j], label=name)
        ax.set_title(f"{side} arm, {label}")
        ax.set_ylabel("q_d - q (rad)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small")
for ax in axes[-1]:
    ax.set_xlabel("t (s)")
fig.savefig(args.out / "errors.png", dpi=120)

# %% [markdown]
# ## Joint torques and the stability certificate

# %%
run = runs["adaptive"]
fig, (torques, nu) = plt.subplots(1, 2, figsize=(11, 3.5), constrained_layout=True)
for j, name in enumerate(names):
    torques.plot(run["time"], run["tau"][:, j], label=name)
torques.set_xlabel("t (s)")
torques.set_ylabel("tau (N m)")
torques.legend(fontsize="small", ncol=2)
torques.grid(alpha=0.3)
nu.plot(run["time"], run["nu_total"])
nu.set_xlabel("t (s)")
nu.set_ylabel("nu_total (J)")
nu.set_title("sum of the accompanying functions: non-increasing")
nu.grid(alpha=0.3)
fig.savefig(args.out / "torques_and_certificate.png", dpi=120)

stability = run["summary"].get("stability")
if stability:
    print("certificate:", {k: stability[k] for k in ("nu_initial", "nu_final") if k in stability})
print("figures in", args.out)
