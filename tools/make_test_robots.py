#!/usr/bin/env python3
"""Writes the project's own test robots into tests/data/urdf/own/: robots that look like real ones the
repository does not carry (a wheeled mobile manipulator with casters and 30 g fingers, a humanoid with
light hands, an arm with massless links and URDF damping/friction on light links). Inertias are those of
solid boxes and cylinders of the stated mass and size."""
import os, sys

OUT = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "urdf", "own")

def box(m, x, y, z):
    return (m * (y*y + z*z) / 12, m * (x*x + z*z) / 12, m * (x*x + y*y) / 12)

def cyl(m, r, h):  # axis along z
    a = m * (3*r*r + h*h) / 12
    return (a, a, m * r * r / 2)

class Robot:
    def __init__(self, name):
        self.name, self.parts = name, []
    def link(self, name, mass=None, com=(0, 0, 0), inertia=(0, 0, 0)):
        if mass is None:
            self.parts.append(f'  <link name="{name}"/>')
        else:
            ixx, iyy, izz = inertia
            self.parts.append(
                f'  <link name="{name}"><inertial><origin xyz="{com[0]} {com[1]} {com[2]}"/>'
                f'<mass value="{mass}"/><inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>'
                f'</inertial></link>')
    def joint(self, name, kind, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=(0, 0, 1),
              limit=None, dynamics=None):
        s = (f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
             f'<origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="{rpy[0]} {rpy[1]} {rpy[2]}"/>')
        if kind != "fixed":
            s += f'<axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>'
        if limit is not None:
            s += f'<limit lower="{limit[0]}" upper="{limit[1]}" effort="100" velocity="2"/>'
        if dynamics is not None:
            s += f'<dynamics damping="{dynamics[0]}" friction="{dynamics[1]}"/>'
        self.parts.append(s + '</joint>')
    def write(self, file):
        text = f'<?xml version="1.0"?>\n<!-- {self.name}: a test robot written for this project (tools/make_test_robots.py). -->\n<robot name="{self.name}">\n' + "\n".join(self.parts) + "\n</robot>\n"
        with open(os.path.join(OUT, file), "w") as f:
            f.write(text)

def arm7(r, prefix, parent, xyz, masses=(3.0, 2.5, 2.0, 1.5, 1.0, 0.7, 0.4), lengths=(0.15, 0.3, 0.1, 0.3, 0.1, 0.1, 0.08),
         dynamics=None):
    axes = [(0, 0, 1), (0, 1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1), (0, 1, 0), (0, 0, 1)]
    prev, at = parent, xyz
    for i in range(7):
        link = f"{prefix}_link{i+1}"
        L, m = lengths[i], masses[i]
        r.link(link, m, (0, 0, L / 2), box(m, 0.08, 0.08, L))
        r.joint(f"{prefix}_joint{i+1}", "revolute", prev, link, at, axis=axes[i], limit=(-2.5, 2.5), dynamics=dynamics)
        prev, at = link, (0, 0, L)
    return prev, at

def fingers(r, prefix, palm, count, joints_per, mass, length, kind="revolute", dynamics=None):
    for f in range(count):
        prev, at = palm, (0.02 * (f - (count - 1) / 2), 0.0, 0.04)
        for k in range(joints_per):
            link = f"{prefix}_finger{f+1}_{k+1}"
            r.link(link, mass, (0, 0, length / 2), box(mass, 0.012, 0.012, length))
            if kind == "prismatic":
                r.joint(f"{prefix}_finger{f+1}_joint{k+1}", "prismatic", prev, link, at, axis=(1 if f % 2 == 0 else -1, 0, 0),
                        limit=(0.0, 0.04), dynamics=dynamics)
            else:
                r.joint(f"{prefix}_finger{f+1}_joint{k+1}", "revolute", prev, link, at, axis=(0, 1, 0),
                        limit=(0.0, 1.4), dynamics=dynamics)
            prev, at = link, (0, 0, length)

def mobile_manipulator():
    r = Robot("wheeled_mobile_manipulator")
    r.link("base_footprint")
    r.link("base_link", 30.0, (0, 0, 0.15), box(30.0, 0.6, 0.5, 0.3))
    r.joint("base_joint", "fixed", "base_footprint", "base_link")
    for side, y in (("left", 0.25), ("right", -0.25)):
        r.link(f"{side}_wheel", 1.2, inertia=cyl(1.2, 0.1, 0.04))
        r.joint(f"{side}_wheel_joint", "continuous", "base_link", f"{side}_wheel", (0, y, 0.1), rpy=(-1.5708, 0, 0))
    for end, x in (("front", 0.25), ("back", -0.25)):
        r.link(f"caster_{end}_swivel", 0.1, (0.0, 0, -0.02), box(0.1, 0.03, 0.03, 0.04))
        r.joint(f"caster_{end}_swivel_joint", "continuous", "base_link", f"caster_{end}_swivel", (x, 0, 0.06))
        # A caster wheel whose mass sits on its axis with an inertia (almost) only about it.
        r.link(f"caster_{end}_wheel", 0.08, inertia=(0.0, 0.0, 1e-5))
        r.joint(f"caster_{end}_wheel_joint", "continuous", f"caster_{end}_swivel", f"caster_{end}_wheel", (-0.02, 0, -0.04), rpy=(-1.5708, 0, 0))
    r.link("torso", 8.0, (0, 0, 0.2), box(8.0, 0.25, 0.25, 0.4))
    r.joint("torso_lift_joint", "prismatic", "base_link", "torso", (0, 0, 0.3), axis=(0, 0, 1), limit=(0.0, 0.35))
    r.link("head_pan_link", 0.5, (0, 0, 0.03), box(0.5, 0.1, 0.1, 0.06))
    r.joint("head_pan_joint", "revolute", "torso", "head_pan_link", (0, 0, 0.45), limit=(-1.2, 1.2))
    r.link("head_camera", 0.0)  # a sensor link declared with mass 0
    r.joint("head_tilt_joint", "revolute", "head_pan_link", "head_camera", (0, 0, 0.06), axis=(0, 1, 0), limit=(-0.8, 0.8))
    tip, at = arm7(r, "arm", "torso", (0.1, 0.0, 0.35))
    r.link("gripper_palm", 0.3, (0, 0, 0.02), box(0.3, 0.08, 0.04, 0.04))
    r.joint("gripper_fixed", "fixed", tip, "gripper_palm", at)
    fingers(r, "gripper", "gripper_palm", 2, 1, 0.03, 0.05, kind="prismatic")
    r.link("gripper_tool_frame")
    r.joint("gripper_tool_joint", "fixed", "gripper_palm", "gripper_tool_frame", (0, 0, 0.1))
    r.write("wheeled_mobile_manipulator.urdf")

def humanoid():
    r = Robot("humanoid_light_hands")
    r.link("pelvis", 8.0, (0, 0, 0.05), box(8.0, 0.25, 0.3, 0.15))
    for side, y in (("l", 0.1), ("r", -0.1)):
        prev, at = "pelvis", (0, y, -0.05)
        spec = [("hip_yaw", (0, 0, 1), 1.0, 0.05), ("hip_roll", (1, 0, 0), 1.0, 0.05), ("hip_pitch", (0, 1, 0), 4.0, -0.4),
                ("knee", (0, 1, 0), 2.5, -0.4), ("ankle_pitch", (0, 1, 0), 0.5, -0.03), ("ankle_roll", (1, 0, 0), 0.8, -0.05)]
        for name, axis, m, L in spec:
            link = f"{side}_{name}_link"
            r.link(link, m, (0, 0, L / 2), box(m, 0.08, 0.08, abs(L)))
            r.joint(f"{side}_{name}", "revolute", prev, link, at, axis=axis, limit=(-1.2, 1.2))
            prev, at = link, (0, 0, L)
    r.link("torso", 15.0, (0, 0, 0.2), box(15.0, 0.3, 0.35, 0.4))
    r.joint("torso_yaw", "revolute", "pelvis", "torso", (0, 0, 0.1), limit=(-1.0, 1.0))
    r.link("neck", 0.3, (0, 0, 0.03), box(0.3, 0.05, 0.05, 0.06))
    r.joint("neck_yaw", "revolute", "torso", "neck", (0, 0, 0.42), limit=(-1.3, 1.3))
    r.link("head", 2.0, (0, 0, 0.08), box(2.0, 0.18, 0.15, 0.2))
    r.joint("neck_pitch", "revolute", "neck", "head", (0, 0, 0.06), axis=(0, 1, 0), limit=(-0.6, 0.6))
    for side, y in (("l", 0.22), ("r", -0.22)):
        tip, at = arm7(r, f"{side}_arm", "torso", (0, y, 0.35), masses=(1.5, 1.2, 1.0, 0.8, 0.5, 0.3, 0.2),
                       lengths=(0.05, 0.25, 0.05, 0.22, 0.05, 0.05, 0.04))
        r.link(f"{side}_hand", 0.15, (0, 0, 0.03), box(0.15, 0.07, 0.03, 0.06))
        r.joint(f"{side}_hand_fixed", "fixed", tip, f"{side}_hand", at)
        fingers(r, f"{side}", f"{side}_hand", 3, 2, 0.02, 0.025)
    r.write("humanoid_light_hands.urdf")

def massless_friction():
    r = Robot("friction_light_links")
    r.link("base")
    dyn = (1.0, 1.0)  # 1 N·m·s/rad and 1 N·m, as real URDFs declare, on light links too
    r.link("shoulder_yaw_link", 0.0)  # mass 0, zero inertia: an intermediate link of a spherical joint
    r.joint("shoulder_yaw", "revolute", "base", "shoulder_yaw_link", (0, 0, 0.3), limit=(-2.0, 2.0), dynamics=dyn)
    r.link("shoulder_roll_link", 0.0)
    r.joint("shoulder_roll", "revolute", "shoulder_yaw_link", "shoulder_roll_link", axis=(1, 0, 0), limit=(-1.5, 1.5), dynamics=dyn)
    r.link("upper_arm", 2.0, (0, 0, 0.15), box(2.0, 0.06, 0.06, 0.3))
    r.joint("shoulder_pitch", "revolute", "shoulder_roll_link", "upper_arm", axis=(0, 1, 0), limit=(-1.5, 1.5), dynamics=dyn)
    r.link("forearm", 1.0, (0, 0, 0.12), box(1.0, 0.05, 0.05, 0.24))
    r.joint("elbow", "revolute", "upper_arm", "forearm", (0, 0, 0.3), axis=(0, 1, 0), limit=(-2.0, 0.2), dynamics=dyn)
    r.link("wrist_link", 0.1, (0, 0, 0.02), box(0.1, 0.03, 0.03, 0.04))
    r.joint("wrist", "revolute", "forearm", "wrist_link", (0, 0, 0.24), limit=(-2.0, 2.0), dynamics=dyn)
    r.link("flange", 0.05, (0, 0, 0.01), box(0.05, 0.03, 0.03, 0.02))
    r.joint("wrist_flex", "revolute", "wrist_link", "flange", (0, 0, 0.04), axis=(0, 1, 0), limit=(-1.5, 1.5), dynamics=dyn)
    fingers(r, "hand", "flange", 2, 1, 0.03, 0.04, dynamics=dyn)
    r.link("sensor_mount", 0.0)
    r.joint("sensor_pan", "revolute", "flange", "sensor_mount", (0, 0.02, 0.01), limit=(-1.0, 1.0), dynamics=(0.1, 0.05))
    r.write("friction_light_links.urdf")

if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    mobile_manipulator()
    humanoid()
    massless_friction()
