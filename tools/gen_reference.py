#!/usr/bin/env python3
"""Reference data generator: Pinocchio as an independent oracle.

Run from any directory with a Python that has pin==4.1.0 and numpy (a venv
outside the repository):
    python tools/gen_reference.py [--out DIR] [--samples N]
                                  [--robot NAME ...] [--urdf NAME=PATH ...]

Defaults: DIR = tests/data/reference; ROBOTS = the real URDFs under
tests/data/urdf/ plus the project's own robots under robots/*/robot.urdf.
--robot NAME restricts the run to the named entries of ROBOTS; --urdf NAME=PATH
(repeatable) replaces ROBOTS by the given files.  NAME picks the output file
name and the RNG seed, so the same NAME always gives the same samples.

For every URDF in ROBOTS it writes DIR/ref_<name>.json (fixed base: the URDF
root link is welded to the world, pinocchio.buildModelFromUrdf without a root
joint), and for the robots in FLOATING also DIR/ref_<name>_floating.json (a
pinocchio.JointModelFreeFlyer root joint named "root_joint").

Per sample (all deterministic: the RNG seed is derived from the robot name):
  q, v, a      dicts keyed by joint name.  For every 1-DoF joint q is ONE number,
               the joint angle (revolute, continuous) or displacement (prismatic).
               Continuous joints (Pinocchio nq=2) are fed to Pinocchio as
               [cos(angle), sin(angle)].  q is uniform within the URDF limits when
               they are finite and lower<upper, else uniform in [-pi, pi].
               v, a uniform in [-1, 1].
  tau          rnea(q, v, a) with gravity [0, 0, -9.81]
  tau0         rnea(q, v, a) with zero gravity
  M            crba(q), armature 0, full symmetric, rows/cols in "dof_names" order
  tau_in       random in [-5, 5]
  ddq          aba(q, v, tau_in), zero gravity, armature 0.5 on every joint DoF
  ddq_no_armature   same with armature 0 (extra)
  frames       world placement {R (3x3, row major), p} of every URDF link
               (Pinocchio BODY frames, fixed-joint child links included) after
               forwardKinematics + updateFramePlacements at q.
  frame_jacobians   fixed base only: per URDF link, its frame Jacobian
               (getFrameJacobian, LOCAL_WORLD_ALIGNED: rows [v; w], v the frame
               origin's velocity and w the angular velocity, both in world
               coordinates) as {joint: [vx, vy, vz, wx, wy, wz]} listing only
               the joints whose column is not exactly zero (the joints between
               the root and the link).
  com          fixed base only: centerOfMass(q), the mass centre of every body
               in world coordinates
  com_jacobian fixed base only: jacobianCenterOfMass(q) as {joint: [3]}, every
               joint listed.
Vectors (tau, tau0, tau_in, ddq, ...) are dicts keyed by joint name too.

Floating base (ref_<name>_floating.json): see the "base_convention" entry that
is written into the file.
"""
import argparse
import json
import math
import os
import sys
import zlib

import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, ".."))
URDF_DIR = os.path.join(REPO, "tests", "data", "urdf")
ROBOTS_DIR = os.path.join(REPO, "robots")
DEFAULT_OUT = os.path.join(REPO, "tests", "data", "reference")
# (name, urdf path); extend with more robots, or pass --urdf NAME=PATH
ROBOTS = [
    ("panda", os.path.join(URDF_DIR, "panda.urdf")),
    ("ur5_robot", os.path.join(URDF_DIR, "ur5_robot.urdf")),
    ("tiago", os.path.join(URDF_DIR, "tiago.urdf")),
    ("romeo", os.path.join(URDF_DIR, "romeo.urdf")),
    ("dual_arm_3link", os.path.join(ROBOTS_DIR, "dual_arm_3link", "robot.urdf")),
    ("quad_arm_torso", os.path.join(ROBOTS_DIR, "quad_arm_torso", "robot.urdf")),
    ("legged_manipulator", os.path.join(ROBOTS_DIR, "legged_manipulator", "robot.urdf")),
]
FLOATING = ["panda", "dual_arm_3link"]

GRAVITY = np.array([0.0, 0.0, -9.81])
ARMATURE = 0.5
TAU_IN_RANGE = 5.0
N_SAMPLES = 20

# Pinocchio joint model short names -> URDF-like type
TYPE_MAP = {
    "JointModelRX": "revolute", "JointModelRY": "revolute", "JointModelRZ": "revolute",
    "JointModelRevoluteUnaligned": "revolute",
    "JointModelRUBX": "continuous", "JointModelRUBY": "continuous",
    "JointModelRUBZ": "continuous",
    "JointModelRevoluteUnboundedUnaligned": "continuous",
    "JointModelPX": "prismatic", "JointModelPY": "prismatic", "JointModelPZ": "prismatic",
    "JointModelPrismaticUnaligned": "prismatic",
    "JointModelFreeFlyer": "floating",
}
AXIS_OF = {"X": [1.0, 0.0, 0.0], "Y": [0.0, 1.0, 0.0], "Z": [0.0, 0.0, 1.0]}
BASE_DOF_SUFFIX = ["vx", "vy", "vz", "wx", "wy", "wz"]


def seed_of(name):
    return zlib.crc32(name.encode()) & 0x7FFFFFFF


def joint_axis(jm):
    s = jm.shortname()
    if s in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        return [float(x) for x in jm.extract().axis]
    if s == "JointModelRevoluteUnboundedUnaligned":
        # the Python binding exposes no .axis for this model: read the axis off the
        # motion subspace S (angular part) at angle 0, i.e. (cos, sin) = (1, 0)
        jd = jm.createData()
        q = np.zeros(jm.idx_q + jm.nq)
        q[jm.idx_q] = 1.0
        jm.calc(jd, q)
        return [float(x) for x in np.asarray(jd.S).reshape(6, -1)[3:6, 0]]
    if s[-1] in AXIS_OF and TYPE_MAP.get(s) in ("revolute", "continuous", "prismatic"):
        return AXIS_OF[s[-1]]
    return None


def describe_joints(model):
    joints = []
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        s = jm.shortname()
        t = TYPE_MAP.get(s)
        if t is None:
            raise RuntimeError(f"unsupported joint type {s} for {model.names[jid]}")
        lo = model.lowerPositionLimit[jm.idx_q:jm.idx_q + jm.nq]
        hi = model.upperPositionLimit[jm.idx_q:jm.idx_q + jm.nq]
        e = {
            "name": model.names[jid],
            "type": t,
            "pinocchio_type": s,
            "parent": model.names[model.parents[jid]],
            "idx_q": int(jm.idx_q), "nq": int(jm.nq),
            "idx_v": int(jm.idx_v), "nv": int(jm.nv),
            "axis": joint_axis(jm),
            "placement_in_parent": {
                "R": model.jointPlacements[jid].rotation.tolist(),
                "p": model.jointPlacements[jid].translation.tolist()},
        }
        if t in ("revolute", "prismatic"):
            l, h = float(lo[0]), float(hi[0])
            e["lower"], e["upper"] = l, h
            if math.isfinite(l) and math.isfinite(h) and abs(l) < 1e10 and abs(h) < 1e10 and l < h:
                e["q_sample_range"] = [l, h]
            else:
                e["q_sample_range"] = [-math.pi, math.pi]
                e["q_sample_note"] = ("URDF limits degenerate or infinite "
                                      f"(lower={l}, upper={h}); sampled in [-pi, pi]")
        elif t == "continuous":
            e["lower"], e["upper"] = None, None
            e["q_sample_range"] = [-math.pi, math.pi]
        joints.append(e)
    return joints


def dof_names(joints):
    out = []
    for j in joints:
        if j["nv"] == 1:
            out.append(j["name"])
        else:
            out += [f'{j["name"]}/{s}' for s in BASE_DOF_SUFFIX]
    return out


def body_frames(model):
    return [(fid, f.name) for fid, f in enumerate(model.frames)
            if f.type == pin.FrameType.BODY]


def random_unit_quat_xyzw(rng):
    x = rng.normal(size=4)
    x /= np.linalg.norm(x)
    if x[3] < 0:
        x = -x
    return x


def sample_state(model, joints, rng):
    """Returns (qdict, qpin, vdict, vpin, adict, apin)."""
    qpin = np.zeros(model.nq)
    vpin = np.zeros(model.nv)
    apin = np.zeros(model.nv)
    qd, vd, ad = {}, {}, {}
    for j in joints:
        iq, iv = j["idx_q"], j["idx_v"]
        if j["type"] == "floating":
            pos = rng.uniform(-1.0, 1.0, 3)
            quat = random_unit_quat_xyzw(rng)
            qpin[iq:iq + 3] = pos
            qpin[iq + 3:iq + 7] = quat
            qd[j["name"]] = qpin[iq:iq + 7].tolist()
            vpin[iv:iv + 6] = rng.uniform(-1.0, 1.0, 6)
            apin[iv:iv + 6] = rng.uniform(-1.0, 1.0, 6)
            vd[j["name"]] = vpin[iv:iv + 6].tolist()
            ad[j["name"]] = apin[iv:iv + 6].tolist()
            continue
        lo, hi = j["q_sample_range"]
        ang = float(rng.uniform(lo, hi))
        if j["type"] == "continuous":
            qpin[iq] = math.cos(ang)
            qpin[iq + 1] = math.sin(ang)
        else:
            qpin[iq] = ang
        qd[j["name"]] = ang
        vpin[iv] = rng.uniform(-1.0, 1.0)
        apin[iv] = rng.uniform(-1.0, 1.0)
        vd[j["name"]] = float(vpin[iv])
        ad[j["name"]] = float(apin[iv])
    return qd, qpin, vd, vpin, ad, apin


def vec_to_dict(joints, x):
    d = {}
    for j in joints:
        iv, nv = j["idx_v"], j["nv"]
        d[j["name"]] = float(x[iv]) if nv == 1 else x[iv:iv + nv].tolist()
    return d


def set_gravity(model, g):
    model.gravity = pin.Motion(np.concatenate([g, np.zeros(3)]))


def sym(M):
    M = np.array(M)
    return np.triu(M) + np.triu(M, 1).T


def kinematics_fields(model, data, joints, frames, q):
    """Frame Jacobians (LOCAL_WORLD_ALIGNED), mass centre and its Jacobian at q (fixed base)."""
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jac = {}
    for fid, fname in frames:
        J = pin.getFrameJacobian(model, data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        jac[fname] = {j["name"]: J[:, j["idx_v"]].tolist()
                      for j in joints if np.any(J[:, j["idx_v"]] != 0.0)}
    com = pin.centerOfMass(model, data, q).copy()
    Jc = pin.jacobianCenterOfMass(model, data, q).copy()
    return {"frame_jacobians": jac,
            "com": com.tolist(),
            "com_jacobian": {j["name"]: Jc[:, j["idx_v"]].tolist() for j in joints}}


def generate(name, urdf, floating, n_samples, out_dir):
    if floating:
        model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
    else:
        model = pin.buildModelFromUrdf(urdf)
    data = model.createData()
    joints = describe_joints(model)
    dofs = dof_names(joints)
    frames = body_frames(model)
    rng = np.random.default_rng(seed_of(name + ("_floating" if floating else "")))

    arm = np.full(model.nv, ARMATURE)
    if floating:
        arm[:6] = 0.0  # no rotor inertia on the unactuated free-flyer base DoFs

    total_mass = float(sum(model.inertias[i].mass for i in range(model.njoints)))
    samples = []
    worst = {"rnea_vs_M_a_plus_nle": 0.0, "aba_residual": 0.0}
    for k in range(n_samples):
        qd, q, vd, v, ad, a = sample_state(model, joints, rng)
        tau_in = rng.uniform(-TAU_IN_RANGE, TAU_IN_RANGE, model.nv)
        if floating and k % 2 == 0:
            tau_in[:6] = 0.0  # even samples: free-floating (no base wrench)

        model.armature = np.zeros(model.nv)
        set_gravity(model, GRAVITY)
        tau = pin.rnea(model, data, q, v, a).copy()
        set_gravity(model, np.zeros(3))
        tau0 = pin.rnea(model, data, q, v, a).copy()
        M = sym(pin.crba(model, data, q))
        nle0 = pin.nonLinearEffects(model, data, q, v).copy()
        ddq_noarm = pin.aba(model, data, q, v, tau_in).copy()
        model.armature = arm
        ddq = pin.aba(model, data, q, v, tau_in).copy()
        model.armature = np.zeros(model.nv)

        # self checks (numpy only, independent of the algorithms' internals)
        worst["rnea_vs_M_a_plus_nle"] = max(worst["rnea_vs_M_a_plus_nle"],
                                            float(np.abs(tau0 - (M @ a + nle0)).max()))
        worst["aba_residual"] = max(worst["aba_residual"], float(np.abs(
            (M + np.diag(arm)) @ ddq + nle0 - tau_in).max()))

        set_gravity(model, GRAVITY)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        fr = {}
        for fid, fname in frames:
            T = data.oMf[fid]
            fr[fname] = {"R": T.rotation.tolist(), "p": T.translation.tolist()}

        extra = {}
        if not floating:
            extra = kinematics_fields(model, data, joints, frames, q)

        s = {"q": qd, "v": vd, "a": ad,
             "q_pinocchio": q.tolist(),
             "tau": vec_to_dict(joints, tau),
             "tau0": vec_to_dict(joints, tau0),
             "M": M.tolist(),
             "tau_in": vec_to_dict(joints, tau_in),
             "ddq": vec_to_dict(joints, ddq),
             "ddq_no_armature": vec_to_dict(joints, ddq_noarm),
             "frames": fr}
        s.update(extra)
        if floating:
            iq = joints[0]["idx_q"]
            pos = q[iq:iq + 3]
            Rb = pin.Quaternion(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]).toRotationMatrix()
            vl, wl = v[0:3], v[3:6]
            al, alp = a[0:3], a[3:6]
            dl, dw = ddq[0:3], ddq[3:6]
            s["base_world"] = {
                "p": pos.tolist(), "R": Rb.tolist(),
                "v_origin_world": (Rb @ vl).tolist(),
                "omega_world": (Rb @ wl).tolist(),
                "a_origin_world_classical": (Rb @ (al + np.cross(wl, vl))).tolist(),
                "alpha_world": (Rb @ alp).tolist(),
                "ddq_origin_world_classical": (Rb @ (dl + np.cross(wl, vl))).tolist(),
                "ddq_alpha_world": (Rb @ dw).tolist(),
            }
        samples.append(s)

    set_gravity(model, GRAVITY)
    doc = {
        "robot": name,
        "urdf": os.path.relpath(os.path.abspath(urdf), os.path.abspath(out_dir)),
        "base": "floating" if floating else "fixed",
        "generator": "tools/gen_reference.py",
        "oracle": f"pinocchio {pin.__version__} (pip 'pin' wheel)",
        "seed": seed_of(name + ("_floating" if floating else "")),
        "units": "SI: m, kg, s, rad, N, N m",
        "gravity": GRAVITY.tolist(),
        "gravity_note": "tau uses gravity; tau0, M, ddq, ddq_no_armature use zero gravity",
        "armature_for_ddq": arm.tolist(),
        "tau_in_range": [-TAU_IN_RANGE, TAU_IN_RANGE],
        "nq_pinocchio": int(model.nq), "nv": int(model.nv),
        "n_joints": len(joints),
        "n_links": len(frames),
        "total_mass": total_mass,
        "mimic_note": "URDF <mimic> tags ignored (pinocchio mimic=False): mimic joints are independent DoFs",
        "joints": joints,
        "dof_names": dofs,
        "dof_note": "row/column order of M and order of the velocity vector; equals joint order "
                    "(each joint has nv=1 except a free-flyer root with 6 DoFs)",
        "links": [n for _, n in frames],
        "frames_note": "world placement of each link's body frame: p = translation, R = rotation "
                       "matrix (row major, columns are the link axes in world coordinates)",
        "self_check_max_abs": worst,
        "samples": samples,
    }
    if floating:
        doc["base_convention"] = (
            "root joint 'root_joint' = pinocchio JointModelFreeFlyer. q['root_joint'] = "
            "[x, y, z, qx, qy, qz, qw]: position of the base (URDF root link) frame origin in world "
            "and its orientation as a unit quaternion in xyzw order (scalar last). "
            "v['root_joint'] = [vx, vy, vz, wx, wy, wz] = LOCAL (base-frame) coordinates: linear "
            "velocity of the base origin R^T*pdot, then angular velocity R^T*omega. "
            "a['root_joint'] and ddq['root_joint'] = time derivative of that local 6-vector "
            "(Pinocchio's spatial acceleration in the base frame, NOT the classical linear "
            "acceleration: classical = R*(a_lin + w x v_lin); see sample['base_world']). "
            "tau['root_joint'] = [fx, fy, fz, mx, my, mz] = base wrench in the base frame, moment "
            "about the base origin. M rows/cols 0..5 = base DoFs in the same order. "
            "tau_in['root_joint'] is zero on even samples (free-floating) and random in [-5,5] on "
            "odd samples. armature is 0 on the 6 base DoFs and 0.5 on every actuated joint."
        )
    suffix = "_floating" if floating else ""
    path = os.path.join(out_dir, f"ref_{name}{suffix}.json")
    with open(path, "w") as f:
        json.dump(doc, f)
    return path, model, worst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=DEFAULT_OUT)
    ap.add_argument("--samples", type=int, default=N_SAMPLES)
    ap.add_argument("--robot", action="append", default=[], metavar="NAME",
                    help="only this entry of ROBOTS (repeatable)")
    ap.add_argument("--urdf", action="append", default=[], metavar="NAME=PATH",
                    help="use this URDF instead of ROBOTS (repeatable)")
    args = ap.parse_args()
    robots = list(ROBOTS)
    if args.urdf:
        robots = []
        for spec in args.urdf:
            name, sep, path = spec.partition("=")
            if not sep or not name or not path:
                ap.error(f"--urdf expects NAME=PATH, got {spec!r}")
            robots.append((name, path))
    if args.robot:
        known = {n for n, _ in robots}
        unknown = [n for n in args.robot if n not in known]
        if unknown:
            ap.error(f"unknown robot(s) {unknown}; known: {sorted(known)}")
        robots = [(n, u) for n, u in robots if n in args.robot]
    os.makedirs(args.out, exist_ok=True)
    summary = []
    for name, urdf in robots:
        for floating in ([False, True] if name in FLOATING else [False]):
            try:
                path, model, worst = generate(name, urdf, floating, args.samples, args.out)
            except Exception as e:  # report and go on
                print(f"SKIP {name}{' floating' if floating else ''}: {type(e).__name__}: {e}")
                continue
            nlinks = sum(1 for f in model.frames if f.type == pin.FrameType.BODY)
            print(f"{os.path.basename(path):36s} nq={model.nq:3d} nv={model.nv:3d} "
                  f"joints={model.njoints - 1:3d} links={nlinks:3d} "
                  f"checks={json.dumps(worst)}")
            summary.append(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
