"""A VDC controller driven step by step from a loop of your own.

The loop here closes around vdc's own simulated plant; around MuJoCo, PyBullet or a real robot the loop
is the same: read (q, qd), call ``controller.step(t, q, qd)``, apply the torques for one period.

The robot is the Panda arm of the test data under gravity. The controller's model is the nominal one;
the plant carries a 1 kg payload the controller does not know about (its hand is heavier), which the
adaptation absorbs. Trajectories mix an expression string, a Python callable and constants.

    python examples/python/control_loop.py [--duration S]
"""

import argparse
import math
from pathlib import Path

import numpy as np

import vdc

ROOT = Path(__file__).resolve().parents[2]
PANDA = ROOT / "tests" / "data" / "urdf" / "panda.urdf"

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--duration", type=float, default=3.0, help="seconds to run")
args = parser.parse_args()

model = vdc.Model.from_urdf(PANDA)
actuator = vdc.Actuator(rotor_inertia=0.1, viscous=0.5)
nominal = vdc.Robot(model, gravity=vdc.EARTH_GRAVITY, actuators=actuator)

# The "real" robot: the same arm with a 1 kg payload welded into its hand (a URDF edit, for the example).
urdf = PANDA.read_text().replace(
    '<link name="panda_hand">',
    '<link name="payload"><inertial><origin xyz="0 0 0.1"/><mass value="1.0"/>'
    '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial></link>'
    '<joint name="payload_weld" type="fixed"><parent link="panda_hand"/><child link="payload"/></joint>'
    '<link name="panda_hand">',
    1,
)
truth = vdc.Robot(vdc.Model.from_urdf_string(urdf, "panda_with_payload"), actuators=actuator)


def elbow(t):
    """A smooth elbow swing: position, velocity and acceleration of -1.5 + 0.4 (1 - cos(1.5 t))."""
    w = 1.5
    return (-1.5 + 0.4 * (1 - math.cos(w * t)), 0.4 * w * math.sin(w * t), 0.4 * w * w * math.cos(w * t))


trajectories = {name: 0.0 for name in model.joint_names}
trajectories.update(
    {
        "panda_joint1": "0.6*sin(t)",  # an expression in t, differentiated symbolically
        "panda_joint2": 0.3,  # held
        "panda_joint4": elbow,  # a Python callable
        "panda_joint6": 1.6,
        "panda_finger_joint1": 0.02,
        "panda_finger_joint2": 0.02,
    }
)
rate, substeps = 1000.0, 2
# No gains given: the library derives them from the model at the start of the trajectories and the control
# rate (the rule a scenario's defaults follow); gains={"body_bandwidth": 10.0, ...} would adjust it.
controller = vdc.Controller(nominal, trajectories, control_rate=rate)
dt = 1.0 / rate
q0, qd0, _ = controller.desired(0.0)
plant = vdc.Plant(truth, q0, qd0)
errors = []
for k in range(int(args.duration * rate) + 1):
    t = k * dt
    q, qd = plant.q, plant.qd  # the measurement
    tau = controller.step(t, q, qd)  # the control law
    plant.advance(tau, dt, substeps)  # the torques held for one period
    q_desired, _, _ = controller.desired(t)
    errors.append(q_desired - q)
    if k % 500 == 0:
        print(f"t = {t:4.2f} s   max |q_d - q| = {np.abs(errors[-1]).max():.2e} rad")

errors = np.abs(np.array(errors))
tail = errors[len(errors) // 2 :].max(axis=0)
worst = int(np.argmax(tail))
print(f"largest error over the second half: {tail[worst]:.2e} rad ({model.joint_names[worst]})")
