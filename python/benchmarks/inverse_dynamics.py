"""One inverse-dynamics call from Python on the Panda: vdc's ``Robot.inverse_dynamics`` beside
Pinocchio's ``pinocchio.rnea``, in the same process, on the same states.

    python python/benchmarks/inverse_dynamics.py [--calls N] [--repeats R]

Needs ``pip install ./python pin``. Both are called the way a Python user calls them: float64 NumPy arrays
in, a new array out. The script first checks that the two agree (by joint name, to 1e-9), then times
``calls`` calls ``repeats`` times on a set of random states and reports the median and the best time
per call of each, and their ratio.
"""

import argparse
import statistics
import timeit
from pathlib import Path

import numpy as np

import vdc

PANDA = Path(__file__).resolve().parents[2] / "tests" / "data" / "urdf" / "panda.urdf"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=20000, help="calls per timing")
    parser.add_argument("--repeats", type=int, default=7, help="timings per library")
    args = parser.parse_args()

    import pinocchio

    robot = vdc.Robot(vdc.Model.from_urdf(PANDA))
    pin_model = pinocchio.buildModelFromUrdf(str(PANDA))
    pin_data = pin_model.createData()
    # Pinocchio orders the joints its own way: map ours onto its velocity indices by name.
    pin_index = [pin_model.joints[pin_model.getJointId(n)].idx_v for n in robot.joint_names]
    assert pin_model.nq == pin_model.nv == robot.dof, "the Panda has one coordinate per joint"

    rng = np.random.default_rng(7)
    states = []
    for _ in range(64):
        q, v, a = (rng.uniform(-1.0, 1.0, robot.dof) for _ in range(3))
        pq, pv, pa = (np.zeros(robot.dof) for _ in range(3))
        for ours, theirs in enumerate(pin_index):
            pq[theirs], pv[theirs], pa[theirs] = q[ours], v[ours], a[ours]
        states.append(((q, v, a), (pq, pv, pa)))

    worst = 0.0
    for (q, v, a), (pq, pv, pa) in states:
        ours = robot.inverse_dynamics(q, v, a)
        theirs = pinocchio.rnea(pin_model, pin_data, pq, pv, pa)[pin_index]
        worst = max(worst, float(np.max(np.abs(ours - theirs) / (1.0 + np.abs(theirs)))))
    print(f"agreement over {len(states)} states: max relative difference {worst:.1e}")
    assert worst < 1e-9

    def run_vdc():
        for (q, v, a), _ in states:
            robot.inverse_dynamics(q, v, a)

    def run_pinocchio():
        for _, (pq, pv, pa) in states:
            pinocchio.rnea(pin_model, pin_data, pq, pv, pa)

    loops = max(1, args.calls // len(states))
    calls = loops * len(states)
    results = {}
    # Interleaved, so that a change of machine load hits both alike.
    times = {"vdc": [], "pinocchio": []}
    for _ in range(args.repeats):
        times["vdc"].append(timeit.timeit(run_vdc, number=loops) / calls)
        times["pinocchio"].append(timeit.timeit(run_pinocchio, number=loops) / calls)
    for name, values in times.items():
        results[name] = (statistics.median(values), min(values))
    print(f"pinocchio {pinocchio.__version__}, vdc, numpy {np.__version__}; {calls} calls x {args.repeats}")
    for name, (median, best) in results.items():
        print(f"{name:>10}: median {median * 1e6:.3f} us per call, best {best * 1e6:.3f} us")
    ratio = results["vdc"][0] / results["pinocchio"][0]
    print(f"vdc / pinocchio (median): {ratio:.2f}")


if __name__ == "__main__":
    main()
