#!/usr/bin/env python3
"""Author graphrt's own humanoid rig and clips in the CSE169 formats.

    python tools/make_assets.py                 # writes graphs/rigs/humanoid.skel, graphs/clips/*.anim
    python tools/make_assets.py --out DIR       # the same files under DIR/rigs, DIR/clips

The example graphs in `graphs/` must run on a fresh clone, so the project makes its own
rig and clips instead of shipping someone else's. Nothing here is a hand-typed table of
channel values: the rig is built from a few body measurements, and every clip is
computed from a motion model —

- legs are placed by two-bone inverse kinematics from foot trajectories (planted feet
  slide back at exactly the walking speed, heel and forefoot rockers, swing arcs), so
  the feet stay on the ground and the knees never hyper-extend;
- the pelvis height of a gait is solved so that the legs reach (a bisection on the
  largest leg extension over the cycle);
- looping clips are sampled at regular keys with numeric tangents taken from the
  motion's own derivative (exact, periodic loops), one-off clips are sampled from
  Catmull-Rom blends of key poses and written with `smooth` tangents and `flat` ends,
  single poses with `flat` keys, the travelling walk's root with `linear` keys and
  `cycle_offset` extrapolation.

Conventions (docs/examples.md): y up, +z forward, metres, radians; the character's
left is +x; `.skel` Euler angles are R = Rz·Ry·Rx. A positive `rx` turns +y towards +z
(hips: the leg swings back; knees: flexion; elbows: -rx is flexion; ankles: toes down).

The output is deterministic (fixed decimals), and tests/test_graphs.py regenerates it
into a temporary folder and checks that the committed files are identical.
"""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

Vec = np.ndarray
Params = dict[str, float]
DECIMALS = 6

# ----------------------------------------------------------------------------- math


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def euler_matrix(rx: float, ry: float, rz: float) -> np.ndarray:
    """The CSE169 joint rotation R = Rz·Ry·Rx (x applied first)."""
    return rot_z(rz) @ rot_y(ry) @ rot_x(rx)


def euler_angles(m: np.ndarray) -> tuple[float, float, float]:
    """(rx, ry, rz) with Rz·Ry·Rx == m (|ry| < π/2 branch)."""
    ry = -math.asin(max(-1.0, min(1.0, m[2, 0])))
    rx = math.atan2(m[2, 1], m[2, 2])
    rz = math.atan2(m[1, 0], m[0, 0])
    return rx, ry, rz


def smoothstep(u: float) -> float:
    u = min(1.0, max(0.0, u))
    return u * u * (3.0 - 2.0 * u)


def hermite(p0: float, p1: float, m0: float, m1: float, s: float) -> float:
    """Cubic Hermite on s in [0, 1] with tangents already scaled to the interval."""
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0
            + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1)


def frame(primary: Vec, secondary: Vec) -> np.ndarray:
    """Orthonormal basis (columns) whose first axis is `primary` and whose second is
    `secondary` made orthogonal to it."""
    e1 = primary / np.linalg.norm(primary)
    e2 = secondary - np.dot(secondary, e1) * e1
    e2 /= np.linalg.norm(e2)
    return np.column_stack([e1, e2, np.cross(e1, e2)])


# ----------------------------------------------------------------------------- the rig


@dataclass(frozen=True)
class Body:
    """Body measurements (metres) of a 1.75 m adult; the rig is built from these."""

    pelvis_height: float = 0.95
    hip_half_width: float = 0.09
    hip_drop: float = 0.07
    thigh: float = 0.41
    shin: float = 0.39
    ankle_height: float = 0.08      # so that thigh + shin + ankle_height + hip_drop = pelvis_height
    foot_forward: float = 0.13      # ankle to the ball of the foot
    heel_back: float = 0.05
    toe_length: float = 0.06
    spine: float = 0.11             # pelvis to the spine joint
    chest: float = 0.15             # spine to chest
    neck: float = 0.22              # chest to the base of the neck
    head: float = 0.09              # neck to the head joint (skull base)
    clavicle_rise: float = 0.19     # chest to the sternal end of the clavicle
    clavicle: float = 0.16          # clavicle to the shoulder joint
    upper_arm: float = 0.29
    forearm: float = 0.26
    hand: float = 0.09


@dataclass(frozen=True)
class JointSpec:
    name: str
    parent: str | None
    offset: tuple[float, float, float]
    boxmin: tuple[float, float, float]
    boxmax: tuple[float, float, float]
    limits: tuple[tuple[float, float], tuple[float, float], tuple[float, float]] | None = None
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)


def _mirror_x(v: tuple[float, float, float]) -> tuple[float, float, float]:
    return (-v[0], v[1], v[2])


def _mirror_box(lo: tuple[float, float, float], hi: tuple[float, float, float]):
    return (-hi[0], lo[1], lo[2]), (-lo[0], hi[1], hi[2])


def _mirror_limits(limits):
    """A reflection across x = 0 keeps rx and negates ry and rz."""
    if limits is None:
        return None
    (x0, x1), (y0, y1), (z0, z1) = limits
    return ((x0, x1), (-y1, -y0), (-z1, -z0))


def _bone_box(vector: tuple[float, float, float], half: float) -> tuple[tuple, tuple]:
    """A box around the bone from the joint to `vector` (its child), `half` thick."""
    lo = tuple(min(0.0, c) - half for c in vector)
    hi = tuple(max(0.0, c) + half for c in vector)
    return lo, hi


def humanoid_joints(b: Body = Body()) -> list[JointSpec]:
    """The joint hierarchy in `.skel` order (depth first). Left side is +x."""
    j: list[JointSpec] = []
    pelvis_box = ((-0.15, -0.10, -0.10), (0.15, 0.10, 0.10))
    j.append(JointSpec("root", None, (0.0, b.pelvis_height, 0.0), *pelvis_box))
    j.append(JointSpec("spine", "root", (0.0, b.spine, 0.0), (-0.13, 0.0, -0.09), (0.13, b.chest, 0.08),
                       ((-0.5, 0.8), (-0.7, 0.7), (-0.4, 0.4))))
    j.append(JointSpec("chest", "spine", (0.0, b.chest, 0.0), (-0.16, 0.0, -0.10), (0.16, b.neck, 0.10),
                       ((-0.5, 0.6), (-0.9, 0.9), (-0.4, 0.4))))
    j.append(JointSpec("neck", "chest", (0.0, b.neck, 0.0), (-0.05, 0.0, -0.05), (0.05, b.head, 0.05),
                       ((-0.8, 0.8), (-0.9, 0.9), (-0.5, 0.5))))
    j.append(JointSpec("head", "neck", (0.0, b.head, 0.0), (-0.08, -0.04, -0.10), (0.08, 0.22, 0.11),
                       ((-0.6, 0.6), (-0.6, 0.6), (-0.4, 0.4))))
    left: list[JointSpec] = []
    left.append(JointSpec("clavicle_l", "chest", (0.02, b.clavicle_rise, 0.0),
                          *_bone_box((b.clavicle, 0.0, -0.01), 0.03),
                          ((-0.3, 0.3), (-0.3, 0.3), (-0.2, 0.4))))
    left.append(JointSpec("shoulder_l", "clavicle_l", (b.clavicle, 0.0, -0.01),
                          *_bone_box((0.0, -b.upper_arm, 0.0), 0.05),
                          ((-3.1, 1.2), (-1.6, 1.6), (-0.5, 2.8)), (0.0, 0.0, 0.08)))
    left.append(JointSpec("elbow_l", "shoulder_l", (0.0, -b.upper_arm, 0.0),
                          *_bone_box((0.0, -b.forearm, 0.0), 0.04),
                          ((-2.6, 0.0), (-1.6, 1.6), (0.0, 0.0)), (-0.12, 0.0, 0.0)))
    left.append(JointSpec("wrist_l", "elbow_l", (0.0, -b.forearm, 0.0),
                          (-0.02, -b.hand, -0.04), (0.02, 0.0, 0.04),
                          ((-1.2, 1.2), (-0.3, 0.3), (-0.5, 0.5))))
    left.append(JointSpec("hip_l", "root", (b.hip_half_width, -b.hip_drop, 0.0),
                          *_bone_box((0.0, -b.thigh, 0.0), 0.07),
                          ((-2.2, 0.6), (-0.8, 0.8), (-0.4, 0.9))))
    left.append(JointSpec("knee_l", "hip_l", (0.0, -b.thigh, 0.0),
                          *_bone_box((0.0, -b.shin, 0.0), 0.05),
                          ((0.0, 2.5), (0.0, 0.0), (0.0, 0.0))))
    ankle_to_sole = b.ankle_height
    left.append(JointSpec("ankle_l", "knee_l", (0.0, -b.shin, 0.0),
                          (-0.045, -ankle_to_sole, -b.heel_back), (0.045, 0.02, b.foot_forward),
                          ((-0.8, 1.0), (-0.4, 0.4), (-0.4, 0.4))))
    left.append(JointSpec("toe_l", "ankle_l", (0.0, -(ankle_to_sole - 0.02), b.foot_forward),
                          (-0.045, -0.02, 0.0), (0.045, 0.02, b.toe_length),
                          ((-1.2, 0.5), (0.0, 0.0), (0.0, 0.0))))
    arms, legs = left[:4], left[4:]

    def mirrored(spec: JointSpec) -> JointSpec:
        lo, hi = _mirror_box(spec.boxmin, spec.boxmax)
        return JointSpec(spec.name[:-2] + "_r", spec.parent if spec.parent in (None, "root", "chest")
                         else spec.parent[:-2] + "_r", _mirror_x(spec.offset), lo, hi,
                         _mirror_limits(spec.limits), (spec.pose[0], -spec.pose[1], -spec.pose[2]))

    j += arms + [mirrored(s) for s in arms]       # chest's children, depth first
    j += legs + [mirrored(s) for s in legs]       # root's remaining children
    return _depth_first(j)


def _depth_first(specs: list[JointSpec]) -> list[JointSpec]:
    children: dict[str | None, list[JointSpec]] = {}
    for s in specs:
        children.setdefault(s.parent, []).append(s)
    out: list[JointSpec] = []

    def visit(s: JointSpec) -> None:
        out.append(s)
        for c in children.get(s.name, []):
            visit(c)

    for root in children[None]:
        visit(root)
    return out


class Rig:
    """The authored joint list plus the channel layout of CSE169 project 3:
    root tx ty tz, then rx ry rz of every joint in `.skel` order."""

    def __init__(self, joints: list[JointSpec], body: Body):
        self.joints = joints
        self.body = body
        self.index = {s.name: i for i, s in enumerate(joints)}
        self.channel_names = ["root.tx", "root.ty", "root.tz"] + [
            f"{s.name}.{a}" for s in joints for a in ("rx", "ry", "rz")]
        self.channel = {n: i for i, n in enumerate(self.channel_names)}

    def rest(self) -> np.ndarray:
        v = np.zeros(len(self.channel_names))
        v[0:3] = self.joints[0].offset
        for s in self.joints:
            i = self.channel[f"{s.name}.rx"]
            v[i:i + 3] = s.pose
        return v

    def spec(self, name: str) -> JointSpec:
        return self.joints[self.index[name]]

    def euler(self, v: np.ndarray, joint: str) -> tuple[float, float, float]:
        i = self.channel[f"{joint}.rx"]
        return float(v[i]), float(v[i + 1]), float(v[i + 2])

    def set_euler(self, v: np.ndarray, joint: str, angles: Iterable[float]) -> None:
        i = self.channel[f"{joint}.rx"]
        v[i:i + 3] = list(angles)

    def world(self, v: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """Forward kinematics of one channel vector: (rotation, position) per joint.
        Used to check the authored motion (feet on the ground, reach); the project's
        own FK is `graphrt.rig.Rig.forward_kinematics`."""
        out: list[tuple[np.ndarray, np.ndarray]] = []
        for s in self.joints:
            r = euler_matrix(*self.euler(v, s.name))
            if s.parent is None:
                out.append((r, v[0:3].copy()))
            else:
                pr, pp = out[self.index[s.parent]]
                out.append((pr @ r, pp + pr @ np.array(s.offset)))
        return out

    def limits_violated(self, v: np.ndarray, tolerance: float = 1e-6) -> list[str]:
        bad = []
        for s in self.joints:
            if s.limits is None:
                continue
            for axis, (lo, hi), value in zip("xyz", s.limits, self.euler(v, s.name)):
                if value < lo - tolerance or value > hi + tolerance:
                    bad.append(f"{s.name}.r{axis}={value:.3f} not in [{lo}, {hi}]")
        return bad


def write_skel(rig: Rig) -> str:
    lines: list[str] = []
    depth: dict[str, int] = {}

    def num(x: float) -> str:
        return f"{x:.6f}"

    open_stack: list[str] = []
    for s in rig.joints:
        d = 0 if s.parent is None else depth[s.parent] + 1
        depth[s.name] = d
        while len(open_stack) > d:
            open_stack.pop()
            lines.append("  " * len(open_stack) + "}")
        pad = "  " * d
        lines.append(f"{pad}balljoint {s.name} {{")
        lines.append(f"{pad}  offset {' '.join(num(c) for c in s.offset)}")
        lines.append(f"{pad}  boxmin {' '.join(num(c) for c in s.boxmin)}")
        lines.append(f"{pad}  boxmax {' '.join(num(c) for c in s.boxmax)}")
        if s.limits is not None:
            for axis, (lo, hi) in zip("xyz", s.limits):
                lines.append(f"{pad}  rot{axis}limit {num(lo)} {num(hi)}")
        lines.append(f"{pad}  pose {' '.join(num(c) for c in s.pose)}")
        open_stack.append(s.name)
    while open_stack:
        open_stack.pop()
        lines.append("  " * len(open_stack) + "}")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- posing

SIDES = ("l", "r")
SIGN = {"l": 1.0, "r": -1.0}          # the left side is +x


def stand_params(b: Body) -> Params:
    """The neutral standing pose as pose parameters (see `build_pose`)."""
    p: Params = {"root.tx": 0.0, "root.ty": b.pelvis_height - 0.012, "root.tz": 0.0,
                 "root.rx": 0.0, "root.ry": 0.0, "root.rz": 0.0}
    for side in SIDES:
        sg = SIGN[side]
        p[f"foot_{side}.x"] = sg * (b.hip_half_width + 0.01)
        p[f"foot_{side}.y"] = b.ankle_height
        p[f"foot_{side}.z"] = 0.0
        p[f"foot_{side}.pitch"] = 0.0
        p[f"foot_{side}.yaw"] = sg * 0.08          # toes turned slightly out
        p[f"toe_{side}.rx"] = 0.0
        p[f"shoulder_{side}.rz"] = sg * 0.10
        p[f"shoulder_{side}.rx"] = 0.02
        p[f"elbow_{side}.rx"] = -0.18
        p[f"wrist_{side}.rz"] = sg * 0.05
    return p


def lerp_params(a: Params, b: Params, u: float) -> Params:
    keys = set(a) | set(b)
    return {k: (1.0 - u) * a.get(k, 0.0) + u * b.get(k, 0.0) for k in keys}


def add_params(a: Params, delta: Params, f: float = 1.0) -> Params:
    out = dict(a)
    for k, v in delta.items():
        out[k] = out.get(k, 0.0) + f * v
    return out


def solve_leg(rig: Rig, side: str, root_p: Vec, root_r: np.ndarray, ankle: Vec,
              foot_r: np.ndarray) -> tuple[tuple, tuple, tuple]:
    """Two-bone IK: hip, knee and ankle Euler angles that put the ankle at `ankle`
    (world) with the foot's world rotation `foot_r`. The knee is a hinge about its x
    axis; the thigh's hinge axis is kept as close as possible to the pelvis' x axis."""
    hip, knee, ank = (rig.spec(f"{n}_{side}") for n in ("hip", "knee", "ankle"))
    l1 = float(np.linalg.norm(knee.offset))
    l2 = float(np.linalg.norm(ank.offset))
    target = root_r.T @ (ankle - (root_p + root_r @ np.array(hip.offset)))   # pelvis frame
    dist = min(float(np.linalg.norm(target)), (l1 + l2) * 0.99995)
    cos_inner = (l1 * l1 + l2 * l2 - dist * dist) / (2.0 * l1 * l2)
    flex = math.pi - math.acos(max(-1.0, min(1.0, cos_inner)))
    reach = np.array(knee.offset) + rot_x(flex) @ np.array(ank.offset)       # hip frame, unrotated
    x_axis = np.array([1.0, 0.0, 0.0])
    hip_r = frame(target, x_axis) @ frame(reach, x_axis).T
    knee_world = root_r @ hip_r @ rot_x(flex)
    return euler_angles(hip_r), (flex, 0.0, 0.0), euler_angles(knee_world.T @ foot_r)


def build_pose(rig: Rig, p: Params) -> np.ndarray:
    """Channel vector from pose parameters.

    Parameters: `root.tx..rz`; per side `foot_S.x/y/z` (ankle position, world),
    `foot_S.pitch` (world, + = toes down), `foot_S.yaw`, `toe_S.rx`; and any
    `JOINT.rx|ry|rz` of the upper body (replacing the rest pose's value). Legs are
    solved by IK.
    """
    v = rig.rest()
    for axis_i, axis in enumerate(("tx", "ty", "tz")):
        v[axis_i] = p.get(f"root.{axis}", v[axis_i])
    root_e = (p.get("root.rx", 0.0), p.get("root.ry", 0.0), p.get("root.rz", 0.0))
    rig.set_euler(v, "root", root_e)
    for name, value in p.items():
        joint, _, axis = name.partition(".")
        if joint in rig.index and joint != "root" and axis in ("rx", "ry", "rz") \
                and not joint.startswith(("hip_", "knee_", "ankle_")):
            v[rig.channel[name]] = value
    root_r = euler_matrix(*root_e)
    for side in SIDES:
        ankle = np.array([p[f"foot_{side}.x"], p[f"foot_{side}.y"], p[f"foot_{side}.z"]])
        foot_r = rot_y(p.get(f"foot_{side}.yaw", 0.0)) @ rot_x(p.get(f"foot_{side}.pitch", 0.0))
        h, k, a = solve_leg(rig, side, v[0:3], root_r, ankle, foot_r)
        rig.set_euler(v, f"hip_{side}", h)
        rig.set_euler(v, f"knee_{side}", k)
        rig.set_euler(v, f"ankle_{side}", a)
    return v


def leg_extension(rig: Rig, p: Params) -> float:
    """Largest hip-to-ankle distance over leg length for these parameters (IK reach)."""
    root_p = np.array([p["root.tx"], p["root.ty"], p["root.tz"]])
    root_r = euler_matrix(p.get("root.rx", 0.0), p.get("root.ry", 0.0), p.get("root.rz", 0.0))
    b = rig.body
    worst = 0.0
    for side in SIDES:
        hip = root_p + root_r @ np.array(rig.spec(f"hip_{side}").offset)
        ankle = np.array([p[f"foot_{side}.x"], p[f"foot_{side}.y"], p[f"foot_{side}.z"]])
        worst = max(worst, float(np.linalg.norm(ankle - hip)) / (b.thigh + b.shin))
    return worst


def rocker_ankle(b: Body, anchor_x: float, anchor_z: float, pitch: float, ground: float = 0.0) -> Vec:
    """Ankle position of a foot on the ground at `anchor` (the ankle's ground point when
    flat), pitched by `pitch`: toes up rolls about the heel, heel up about the ball."""
    pivot = np.array([0.0, -b.ankle_height, -b.heel_back if pitch < 0 else b.foot_forward])
    centre = np.array([anchor_x, ground + b.ankle_height, anchor_z])
    return centre + pivot - rot_x(pitch) @ pivot


# ----------------------------------------------------------------------------- gaits


@dataclass(frozen=True)
class Gait:
    """A periodic gait. Left heel strike at `offset`, the right half a cycle later."""

    name: str
    duration: float
    speed: float
    duty: float                # stance fraction of each foot
    offset: float              # time of the left heel strike (the clip's sync offset)
    lead: float                # fraction of the stance travel in front of the hip at contact
    stretch: float             # largest leg extension (sets the pelvis height)
    bob: float                 # pelvis up/down amplitude
    heel_pitch: float          # foot pitch at contact (negative: toes up)
    toe_off_pitch: float       # foot pitch at toe-off (heel up)
    flat_from: float           # stance fraction where the foot is flat
    heel_rise: float           # stance fraction where the heel starts to rise
    lift: float                # swing clearance of the ankle
    swing_tangent: float       # how much of the stance velocity the swing keeps at its ends
    lean: float                # trunk forward lean
    pelvis_yaw: float
    pelvis_roll: float
    chest_counter: float
    sway: float
    arm_swing: float
    arm_forward: float
    elbow_bend: float
    elbow_swing: float
    foot_x: float = 0.085
    run: bool = False


WALK = Gait("walk", duration=1.05, speed=1.4, duty=0.6, offset=0.0, lead=0.38, stretch=0.99,
            bob=0.018, heel_pitch=-0.28, toe_off_pitch=0.95, flat_from=0.14, heel_rise=0.45,
            lift=0.035, swing_tangent=0.5, lean=0.04, pelvis_yaw=0.09, pelvis_roll=0.04,
            chest_counter=0.14, sway=0.018, arm_swing=0.32, arm_forward=-0.05, elbow_bend=0.25,
            elbow_swing=0.25)
RUN = Gait("run", duration=0.7, speed=3.5, duty=0.33, offset=0.1, lead=0.33, stretch=0.975,
           bob=0.035, heel_pitch=-0.08, toe_off_pitch=1.1, flat_from=0.08, heel_rise=0.35,
           lift=0.16, swing_tangent=0.35, lean=0.16, pelvis_yaw=0.12, pelvis_roll=0.03,
           chest_counter=0.2, sway=0.01, arm_swing=0.6, arm_forward=-0.25, elbow_bend=1.35,
           elbow_swing=0.3, foot_x=0.07, run=True)


def stance_pitch(g: Gait, s: float) -> float:
    if s < g.flat_from:
        return g.heel_pitch * (1.0 - smoothstep(s / g.flat_from))
    if s > g.heel_rise:
        u = (s - g.heel_rise) / (1.0 - g.heel_rise)
        return g.toe_off_pitch * u * u
    return 0.0


def foot_cycle(b: Body, g: Gait, phase: float, x: float) -> tuple[Vec, float, float]:
    """Ankle position (pelvis-relative z, world y), foot pitch and toe angle of one foot
    at `phase` of its own cycle (0 = heel strike)."""
    d = g.duration
    travel = g.speed * g.duty * d
    contact_z = g.lead * travel

    def stance(ph: float) -> tuple[Vec, float]:
        pitch = stance_pitch(g, ph / g.duty)
        return rocker_ankle(b, x, contact_z - g.speed * ph * d, pitch), pitch

    if phase < g.duty:
        ankle, pitch = stance(phase)
        return ankle, pitch, (-pitch if pitch > 0 else 0.0)
    eps = 1e-4
    p0, pitch0 = stance(g.duty)
    v0 = (p0 - stance(g.duty - eps)[0]) / (eps * d)
    p1, pitch1 = stance(0.0)
    v1 = (stance(eps)[0] - p1) / (eps * d)
    span = (1.0 - g.duty) * d
    s = (phase - g.duty) / (1.0 - g.duty)
    k = g.swing_tangent * span
    ankle = np.array([x,
                      hermite(p0[1], p1[1], v0[1] * k, v1[1] * k, s) + g.lift * math.sin(math.pi * s) ** 0.8
                      * (1.0 + (0.8 if g.run else 0.3) * (1.0 - s)),
                      hermite(p0[2], p1[2], v0[2] * k, v1[2] * k, s)])
    pitch = pitch0 + (pitch1 - pitch0) * smoothstep(s) - 0.12 * math.sin(math.pi * s)
    toe = -pitch0 * (1.0 - smoothstep(s / 0.4))
    return ankle, pitch, toe


def gait_params(b: Body, g: Gait, t: float, pelvis: float) -> Params:
    """Pose parameters of gait `g` at clip time `t` with pelvis base height `pelvis`."""
    phase = ((t - g.offset) / g.duration) % 1.0
    two_pi = 2.0 * math.pi
    p = stand_params(b)
    if g.run:   # lowest at mid-stance, highest in flight
        p["root.ty"] = pelvis - g.bob * math.cos(2 * two_pi * (phase - g.duty / 2))
    else:       # lowest just after heel strike, highest at mid-stance
        p["root.ty"] = pelvis - g.bob * math.cos(2 * two_pi * (phase - 0.06))
    p["root.tx"] = g.sway * math.sin(two_pi * (phase - 0.05))
    yaw = -g.pelvis_yaw * math.cos(two_pi * phase)             # left hip forward at left contact
    p["root.ry"] = yaw
    p["root.rz"] = g.pelvis_roll * math.sin(two_pi * (phase - 0.05))
    p["root.rx"] = g.lean * 0.5
    p["spine.rx"] = g.lean * 0.3
    p["chest.rx"] = g.lean * 0.2 + (0.01 * math.cos(2 * two_pi * phase) if g.run else 0.0)
    p["neck.rx"] = -g.lean * 0.6
    p["head.rx"] = -g.lean * 0.4
    counter = g.chest_counter * math.cos(two_pi * phase)
    p["spine.ry"] = -yaw * 0.5 + counter * 0.4
    p["chest.ry"] = -yaw * 0.5 + counter * 0.6
    p["neck.ry"] = -counter * 0.7
    p["head.ry"] = -counter * 0.3
    p["spine.rz"] = -p["root.rz"] * 0.6
    p["chest.rz"] = -p["root.rz"] * 0.4
    for side, ph in (("l", phase), ("r", (phase + 0.5) % 1.0)):
        sg = SIGN[side]
        ankle, pitch, toe = foot_cycle(b, g, ph, sg * g.foot_x)
        p[f"foot_{side}.x"], p[f"foot_{side}.y"], p[f"foot_{side}.z"] = ankle
        p[f"foot_{side}.pitch"] = pitch
        p[f"foot_{side}.yaw"] = sg * 0.06
        p[f"toe_{side}.rx"] = toe
        swing = math.cos(two_pi * ph)       # +1 when this side's leg is forward: its arm is back
        p[f"shoulder_{side}.rx"] = g.arm_forward + g.arm_swing * swing
        p[f"shoulder_{side}.rz"] = sg * (0.12 if not g.run else 0.2)
        p[f"elbow_{side}.rx"] = -(g.elbow_bend + g.elbow_swing * 0.5 * (1.0 - swing))
        p[f"clavicle_{side}.rx"] = -0.03 * swing
    return p


def gait_pelvis(rig: Rig, g: Gait, samples: int = 64) -> float:
    """The pelvis base height at which the legs reach `g.stretch` of their length."""
    lo, hi = 0.5, 1.1
    times = [g.duration * i / samples for i in range(samples)]
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        ext = max(leg_extension(rig, gait_params(rig.body, g, t, mid)) for t in times)
        lo, hi = (mid, hi) if ext < g.stretch else (lo, mid)
    return round(lo, 4)


# ----------------------------------------------------------------------------- clips


@dataclass
class Channel:
    times: list[float]
    values: list[float]
    tangents: list[tuple[str, str]]      # per key: (in, out) as keywords or numbers
    extrapolate: tuple[str, str] = ("constant", "constant")


@dataclass
class AnimClip:
    name: str
    start: float
    end: float
    channels: list[Channel]
    note: str = ""


def _fmt(x: float) -> str:
    r = round(float(x), DECIMALS)
    return f"{0.0 if r == 0 else r:.{DECIMALS}f}"


def write_anim(clip: AnimClip) -> str:
    lines = ["animation {", f"  range {_fmt(clip.start)} {_fmt(clip.end)}",
             f"  numchannels {len(clip.channels)}"]
    for ch in clip.channels:
        lines += ["  channel {", f"    extrapolate {ch.extrapolate[0]} {ch.extrapolate[1]}",
                  f"    keys {len(ch.times)} {{"]
        for t, v, (ti, to) in zip(ch.times, ch.values, ch.tangents):
            lines.append(f"      {_fmt(t)} {_fmt(v)} {ti} {to}")
        lines += ["    }", "  }"]
    lines.append("}")
    return "\n".join(lines) + "\n"


def _constant(values: np.ndarray) -> bool:
    return float(np.max(values) - np.min(values)) < 0.5 * 10.0 ** -DECIMALS


def looping_clip(name: str, rig: Rig, pose_at: Callable[[float], np.ndarray], duration: float,
                 keys: int, travel: dict[str, float] | None = None) -> AnimClip:
    """A loop sampled at `keys` regular keys per cycle, with numeric tangents from the
    motion's own derivative: the last key equals the first, so `cycle` is seamless.
    `travel` maps root translation channels to a per-cycle advance: those channels are
    written as a `linear` ramp with `cycle_offset` (the root travels, loop after loop)."""
    times = [duration * i / keys for i in range(keys + 1)]
    h = 1e-4
    values = np.array([pose_at(t) for t in times])
    slopes = np.array([(pose_at(t + h) - pose_at(t - h)) / (2 * h) for t in times])
    values[-1] = values[0]
    slopes[-1] = slopes[0]
    slopes = _limit_slopes(values, slopes, duration / keys)
    channels = []
    for c, cname in enumerate(rig.channel_names):
        if travel and cname in travel:
            start = float(values[0, c])
            channels.append(Channel([0.0, duration], [start, start + travel[cname]],
                                    [("linear", "linear")] * 2, ("cycle_offset", "cycle_offset")))
        elif _constant(values[:, c]):
            channels.append(Channel([0.0], [float(values[0, c])], [("flat", "flat")]))
        else:
            tans = [(_fmt(s), _fmt(s)) for s in slopes[:, c]]
            channels.append(Channel(times, list(values[:, c]), tans, ("cycle", "cycle")))
    return AnimClip(name, 0.0, duration, channels)


def _limit_slopes(values: np.ndarray, slopes: np.ndarray, step: float) -> np.ndarray:
    """Tangents of a periodic key sequence that cannot overshoot (Fritsch–Carlson):
    zero at a key that is a local extremum of its neighbours, at most three times the
    neighbouring secants elsewhere. Curves then stay inside the range of their keys
    (a knee sampled at 0 never bends the wrong way between keys)."""
    v = values[:-1]
    before = (v - np.roll(v, 1, axis=0)) / step
    after = (np.roll(v, -1, axis=0) - v) / step
    m = slopes[:-1].copy()
    extremum = before * after <= 0
    m[extremum] = 0.0
    bound = 3.0 * np.minimum(np.abs(before), np.abs(after))
    m = np.clip(m, -bound, bound)
    return np.vstack([m, m[:1]])


def sampled_clip(name: str, rig: Rig, pose_at: Callable[[float], np.ndarray], duration: float,
                 step: float = 0.05) -> AnimClip:
    """A one-off clip sampled every `step` seconds: `smooth` tangents inside, `flat` at
    both ends (it eases out of its first pose and into its end pose, which it holds)."""
    n = max(2, int(round(duration / step)))
    times = [duration * i / n for i in range(n + 1)]
    values = np.array([pose_at(t) for t in times])
    channels = []
    for c in range(values.shape[1]):
        if _constant(values[:, c]):
            channels.append(Channel([0.0], [float(values[0, c])], [("flat", "flat")]))
        else:
            tans = [("flat", "flat")] + [("smooth", "smooth")] * (n - 1) + [("flat", "flat")]
            channels.append(Channel(times, list(values[:, c]), tans))
    return AnimClip(name, 0.0, duration, channels)


def pose_clip(name: str, rig: Rig, pose: np.ndarray) -> AnimClip:
    """A single pose: one `flat` key per channel at time 0 (range 0…1, constant)."""
    channels = [Channel([0.0], [float(x)], [("flat", "flat")]) for x in pose]
    return AnimClip(name, 0.0, 1.0, channels)


def catmull_rom_params(keys: list[tuple[float, Params]], t: float) -> Params:
    """Key poses blended by a Catmull-Rom spline through them (zero slope at the first
    and last key)."""
    times = [k[0] for k in keys]
    if t <= times[0]:
        return dict(keys[0][1])
    if t >= times[-1]:
        return dict(keys[-1][1])
    i = max(j for j in range(len(times) - 1) if times[j] <= t)
    t0, t1 = times[i], times[i + 1]
    span = t1 - t0
    s = (t - t0) / span
    names = set().union(*(k[1] for k in keys))

    def slope(j: int, n: str) -> float:
        if j == 0 or j == len(keys) - 1:
            return 0.0
        return (keys[j + 1][1].get(n, 0.0) - keys[j - 1][1].get(n, 0.0)) / (times[j + 1] - times[j - 1])

    return {n: hermite(keys[i][1].get(n, 0.0), keys[i + 1][1].get(n, 0.0),
                       slope(i, n) * span, slope(i + 1, n) * span, s) for n in names}


# ----------------------------------------------------------------------------- key poses


def crouch_params(b: Body, depth: float) -> Params:
    """Standing → crouched by `depth` in [0, 1] (feet planted)."""
    p = stand_params(b)
    p["root.ty"] -= 0.26 * depth
    p["root.tz"] = -0.06 * depth
    p["root.rx"] = 0.25 * depth
    p["spine.rx"] = 0.15 * depth
    p["chest.rx"] = 0.12 * depth
    p["neck.rx"] = -0.25 * depth
    p["head.rx"] = -0.12 * depth
    for side in SIDES:
        sg = SIGN[side]
        p[f"shoulder_{side}.rx"] = 0.02 + 0.7 * depth          # arms swing back
        p[f"shoulder_{side}.rz"] = sg * (0.10 + 0.05 * depth)
        p[f"elbow_{side}.rx"] = -0.18 - 0.25 * depth
    return p


def extended_params(b: Body, arms: float = 1.0) -> Params:
    """The instant of leaving the ground: legs straight, on the toes, arms swung up."""
    p = stand_params(b)
    for side in SIDES:
        sg = SIGN[side]
        pitch = 0.65
        ankle = rocker_ankle(b, sg * (b.hip_half_width + 0.01), 0.0, pitch)
        p[f"foot_{side}.x"], p[f"foot_{side}.y"], p[f"foot_{side}.z"] = ankle
        p[f"foot_{side}.pitch"] = pitch
        p[f"toe_{side}.rx"] = -pitch
        p[f"shoulder_{side}.rx"] = -1.9 * arms
        p[f"shoulder_{side}.rz"] = sg * 0.2
        p[f"elbow_{side}.rx"] = -0.3
    # the pelvis as high as the extended legs allow
    hip_y = b.hip_drop
    ankle_y = p["foot_l.y"]
    p["root.ty"] = ankle_y + hip_y + math.sqrt(((b.thigh + b.shin) * 0.985) ** 2 - (0.01) ** 2)
    p["root.rx"] = 0.04
    p["neck.rx"] = -0.1
    return p


def air_params(b: Body, tuck: float = 1.0) -> Params:
    """In the air: knees drawn up, toes pointed, arms up and out."""
    p = stand_params(b)
    for side in SIDES:
        sg = SIGN[side]
        p[f"foot_{side}.x"] = sg * (b.hip_half_width + 0.02)
        p[f"foot_{side}.y"] = b.ankle_height + 0.22 * tuck
        p[f"foot_{side}.z"] = -0.05 * tuck
        p[f"foot_{side}.pitch"] = 0.45
        p[f"shoulder_{side}.rx"] = -1.5
        p[f"shoulder_{side}.rz"] = sg * 0.45
        p[f"elbow_{side}.rx"] = -0.5
    p["root.rx"] = 0.05
    p["spine.rx"] = 0.05
    return p


def land_params(b: Body) -> Params:
    """The impact of landing: knees bent, arms forward for balance."""
    p = crouch_params(b, 0.7)
    for side in SIDES:
        sg = SIGN[side]
        p[f"shoulder_{side}.rx"] = -0.8
        p[f"shoulder_{side}.rz"] = sg * 0.35
        p[f"elbow_{side}.rx"] = -0.6
    return p


def hit_params(b: Body) -> Params:
    """A flinch from a blow on the right shoulder: the right side twists back, the head
    snaps away, the hands come up, the knees give."""
    p = crouch_params(b, 0.25)
    p["root.rx"] = -0.05
    p["root.ry"] = -0.12
    p["spine.rx"] = -0.15
    p["chest.rx"] = -0.12
    p["chest.ry"] = -0.3
    p["chest.rz"] = 0.12
    p["neck.rx"] = -0.15
    p["neck.ry"] = 0.25
    p["head.rz"] = 0.2
    p["shoulder_r.rx"] = -0.9
    p["shoulder_r.rz"] = -0.5
    p["elbow_r.rx"] = -1.9
    p["shoulder_l.rx"] = -0.6
    p["shoulder_l.rz"] = 0.3
    p["elbow_l.rx"] = -1.5
    p["clavicle_r.rz"] = 0.15
    return p


AIM_YAWS = (-135, -90, -45, 0, 45, 90, 135)
AIM_PITCHES = (-45, 0, 45)


def aim_label(yaw: int, pitch: int) -> str:
    """`aim_l90_u45`: l = left (+yaw), r = right, u = up (+pitch), d = down, 0 = centre."""
    y = "0" if yaw == 0 else f"{'l' if yaw > 0 else 'r'}{abs(yaw)}"
    p = "0" if pitch == 0 else f"{'u' if pitch > 0 else 'd'}{abs(pitch)}"
    return f"aim_{y}_{p}"


def aim_params(b: Body, yaw_deg: float, pitch_deg: float) -> Params:
    """Both arms pointing a pistol in direction (yaw, pitch); the twist is spread over
    pelvis, spine, chest, neck and head, the feet stay planted. `aim_pose` corrects
    the inputs so that the arms point exactly at the named direction."""
    yaw, pitch = math.radians(yaw_deg), math.radians(pitch_deg)
    p = stand_params(b)
    p["root.ry"] = 0.10 * yaw
    p["spine.ry"] = 0.20 * yaw
    p["chest.ry"] = 0.30 * yaw
    p["neck.ry"] = 0.25 * yaw
    p["head.ry"] = 0.15 * yaw
    p["spine.rx"] = -0.15 * pitch
    p["chest.rx"] = -0.20 * pitch
    p["neck.rx"] = -0.40 * pitch
    p["head.rx"] = -0.25 * pitch
    elbow = 0.2
    # the bent elbow lifts the shoulder→wrist line by this much above the upper arm
    lift = math.atan2(b.forearm * math.sin(elbow), b.upper_arm + b.forearm * math.cos(elbow))
    for side in SIDES:
        sg = SIGN[side]
        p[f"shoulder_{side}.rx"] = -(math.pi / 2 - lift) - 0.65 * pitch
        p[f"shoulder_{side}.ry"] = -sg * 0.3 + 0.40 * yaw
        p[f"shoulder_{side}.rz"] = 0.0
        p[f"elbow_{side}.rx"] = -elbow
        p[f"wrist_{side}.rz"] = 0.0
    return p


def aim_direction(rig: Rig, v: np.ndarray) -> tuple[float, float]:
    """(yaw, pitch) in degrees of the arms (shoulder → wrist, both arms summed)."""
    world = rig.world(v)
    at = {s.name: world[i][1] for i, s in enumerate(rig.joints)}
    d = (at["wrist_l"] - at["shoulder_l"]) + (at["wrist_r"] - at["shoulder_r"])
    return math.degrees(math.atan2(d[0], d[2])), math.degrees(math.atan2(d[1], math.hypot(d[0], d[2])))


def aim_pose(rig: Rig, yaw: float, pitch: float, rounds: int = 12) -> np.ndarray:
    """The aim pose whose arms point exactly at (yaw, pitch): the twist and pitch shared
    by joints that also bend mix the two, so the inputs are corrected until they do."""
    y_in, p_in = float(yaw), float(pitch)
    for _ in range(rounds):
        v = build_pose(rig, aim_params(rig.body, y_in, p_in))
        y_out, p_out = aim_direction(rig, v)
        y_in += yaw - y_out
        p_in += pitch - p_out
    return build_pose(rig, aim_params(rig.body, y_in, p_in))


# ----------------------------------------------------------------------------- all clips


def make_clips(rig: Rig) -> tuple[list[AnimClip], dict[str, float]]:
    """Every clip, and facts the graphs and docs use (pelvis heights, speeds, offsets)."""
    b = rig.body
    facts: dict[str, float] = {}
    clips: list[AnimClip] = []
    stand = stand_params(b)

    # stand: breathing (4 s) and a slow weight shift (loop)
    def stand_at(t: float) -> np.ndarray:
        breath = math.sin(2 * math.pi * t / 4.0)
        shift = math.sin(2 * math.pi * t / 8.0)
        p = dict(stand)
        p["root.ty"] += 0.003 * breath
        p["root.tx"] = 0.012 * shift
        p["root.rz"] = -0.01 * shift
        p["chest.rx"] = -0.02 * breath
        p["neck.rx"] = 0.015 * breath
        p["spine.rz"] = 0.012 * shift
        for side in SIDES:
            p[f"clavicle_{side}.rz"] = SIGN[side] * 0.015 * breath
            p[f"shoulder_{side}.rz"] += SIGN[side] * 0.01 * breath
        return build_pose(rig, p)

    clips.append(looping_clip("stand", rig, stand_at, 8.0, 16))

    # walk and run: treadmill loops, plus travelling versions (root tz ramps, cycle_offset)
    for g in (WALK, RUN):
        pelvis = gait_pelvis(rig, g)
        facts[f"{g.name}_pelvis"] = pelvis
        pose_at = lambda t, g=g, pelvis=pelvis: build_pose(rig, gait_params(b, g, t, pelvis))
        keys = 16 if not g.run else 14
        clips.append(looping_clip(g.name, rig, pose_at, g.duration, keys))
        clips.append(looping_clip(f"{g.name}_travel", rig, pose_at, g.duration, keys,
                                  travel={"root.tz": g.speed * g.duration}))

        # turning while walking: the walk leaning into the turn (same cycle, same phase)
        if not g.run:
            for name, sign in (("turn_left", 1.0), ("turn_right", -1.0)):
                def turn_at(t: float, sign=sign, g=g, pelvis=pelvis) -> np.ndarray:
                    p = gait_params(b, g, t, pelvis)
                    p["root.rz"] -= sign * 0.14          # lean into the turn (left is -rz)
                    p["root.ty"] -= 0.015                # the tilted pelvis lifts one hip: keep the reach
                    p["root.ry"] += sign * 0.10
                    p["root.tx"] += sign * 0.02
                    p["spine.rz"] += sign * 0.04
                    p["chest.ry"] += sign * 0.10
                    p["neck.ry"] += sign * 0.25
                    p["head.ry"] += sign * 0.10
                    p["head.rz"] = sign * 0.06
                    inner, outer = ("l", "r") if sign > 0 else ("r", "l")
                    p[f"shoulder_{outer}.rz"] -= SIGN[outer] * -0.12   # outer arm out
                    p[f"foot_{inner}.x"] += SIGN[inner] * 0.02
                    return build_pose(rig, p)
                clips.append(looping_clip(name, rig, turn_at, g.duration, keys))

    # aim grid: 7 yaws × 3 pitches, single poses
    for pitch in AIM_PITCHES:
        for yaw in AIM_YAWS:
            clips.append(pose_clip(aim_label(yaw, pitch), rig, aim_pose(rig, yaw, pitch)))

    # the lecture's complex jump: stand2crouch, crouch, takeoff, hop, float, land
    crouch = crouch_params(b, 1.0)
    half = crouch_params(b, 0.5)
    ext = extended_params(b)
    air = air_params(b)
    land = land_params(b)

    def keyed(keys: list[tuple[float, Params]]) -> Callable[[float], np.ndarray]:
        return lambda t: build_pose(rig, catmull_rom_params(keys, t))

    clips.append(sampled_clip("stand2crouch", rig, keyed([(0.0, stand), (0.2, crouch_params(b, 0.6)),
                                                          (0.4, crouch)]), 0.4))

    def crouch_at(t: float) -> np.ndarray:        # holding the crouch, a slight settle (loop)
        return build_pose(rig, crouch_params(b, 1.0 + 0.04 * math.sin(2 * math.pi * t)))

    clips.append(looping_clip("crouch", rig, crouch_at, 1.0, 8))
    clips.append(sampled_clip("takeoff", rig, keyed([(0.0, crouch), (0.12, lerp_params(crouch, ext, 0.55)),
                                                     (0.25, ext)]), 0.25))
    clips.append(sampled_clip("hop", rig, keyed([(0.0, half), (0.18, extended_params(b, 0.5))]), 0.18))
    clips.append(sampled_clip("float", rig, keyed([(0.0, ext), (0.3, air), (0.5, air_params(b, 0.8))]), 0.5))
    clips.append(sampled_clip("land", rig, keyed([(0.0, air_params(b, 0.6)), (0.12, extended_params(b, 0.3)),
                                                  (0.22, land), (0.55, stand)]), 0.55))

    # the simple jump: crouch, push, a ballistic flight of the root, land, recover
    t_off, t_land, g = 0.42, 0.92, 9.81
    flight = t_land - t_off
    v0 = 0.5 * g * flight
    facts["jump_height"] = v0 * v0 / (2 * g)
    jump_keys = [(0.0, stand), (0.3, crouch), (t_off, ext), (0.5 * (t_off + t_land), air),
                 (t_land, extended_params(b, 0.3)), (1.02, land), (1.4, stand)]

    def jump_at(t: float) -> np.ndarray:
        p = catmull_rom_params(jump_keys, t)
        if t_off < t < t_land:
            rise = v0 * (t - t_off) - 0.5 * g * (t - t_off) ** 2
            for n in ("root.ty", "foot_l.y", "foot_r.y"):
                p[n] += rise
        return build_pose(rig, p)

    clips.append(sampled_clip("jump", rig, jump_at, 1.4))

    # hit (a flinch from the right) and dead (knees buckle, fall on the back)
    hit = hit_params(b)
    clips.append(sampled_clip("hit", rig, keyed([(0.0, stand), (0.1, hit), (0.25, lerp_params(hit, stand, 0.2)),
                                                 (0.7, stand)]), 0.7))
    buckle = crouch_params(b, 1.1)
    buckle["root.rx"] = 0.1
    buckle["chest.rx"] = -0.2
    buckle["neck.rx"] = -0.35
    buckle_pose = build_pose(rig, buckle)
    lying = rig.rest()
    lying[1] = 0.11
    lying[2] = -0.35
    rig.set_euler(lying, "root", (-1.52, 0.1, 0.0))
    for side in SIDES:
        sg = SIGN[side]
        rig.set_euler(lying, f"hip_{side}", (-0.15, sg * 0.1, sg * 0.12))
        rig.set_euler(lying, f"knee_{side}", (0.25, 0.0, 0.0))
        rig.set_euler(lying, f"ankle_{side}", (0.6, 0.0, 0.0))
        rig.set_euler(lying, f"shoulder_{side}", (-0.3, 0.0, sg * 0.9))
        rig.set_euler(lying, f"elbow_{side}", (-0.4, 0.0, 0.0))
    rig.set_euler(lying, "neck", (-0.2, 0.4, 0.0))
    rig.set_euler(lying, "head", (0.0, 0.3, 0.0))
    falling = 0.55 * buckle_pose + 0.45 * lying
    falling[1] = 0.45

    def dead_at(t: float) -> np.ndarray:      # pose-to-pose on channels (the fall is not planted)
        if t <= 0.35:
            return build_pose(rig, catmull_rom_params([(0.0, stand), (0.35, buckle)], t))
        if t <= 0.8:
            u = smoothstep((t - 0.35) / 0.45)
            return (1 - u) * buckle_pose + u * falling
        u = smoothstep((t - 0.8) / 0.4)
        return (1 - u) * falling + u * lying

    clips.append(sampled_clip("dead", rig, dead_at, 1.2))
    return clips, facts


def make_rig() -> Rig:
    body = Body()
    return Rig(humanoid_joints(body), body)


def write_assets(out: Path, check: bool = True) -> list[Path]:
    """Write rigs/humanoid.skel and clips/*.anim under `out`; returns the written paths."""
    rig = make_rig()
    clips, _facts = make_clips(rig)
    written = []
    (out / "rigs").mkdir(parents=True, exist_ok=True)
    (out / "clips").mkdir(parents=True, exist_ok=True)
    skel = out / "rigs" / "humanoid.skel"
    skel.write_text(write_skel(rig))
    written.append(skel)
    for clip in clips:
        if check and clip.name != "dead":      # the fall is authored pose to pose, unplanted
            _check_clip(rig, clip)
        path = out / "clips" / f"{clip.name}.anim"
        path.write_text(write_anim(clip))
        written.append(path)
    return written


def _check_clip(rig: Rig, clip: AnimClip) -> None:
    """Authoring checks at the keys: joint limits hold."""
    n = max(len(ch.times) for ch in clip.channels)
    for k in range(n):
        v = np.array([ch.values[min(k, len(ch.values) - 1)] for ch in clip.channels])
        bad = rig.limits_violated(v, tolerance=1e-3)
        if bad:
            raise SystemExit(f"{clip.name}: key {k} outside the rig's limits: {', '.join(bad[:4])}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent.parent / "graphs",
                        help="folder that receives rigs/ and clips/ (default: graphs/)")
    parser.add_argument("--facts", action="store_true", help="print pelvis heights and other derived numbers")
    args = parser.parse_args(argv)
    if args.facts:
        rig = make_rig()
        for k, v in make_clips(rig)[1].items():
            print(f"{k} = {v:.4f}")
        return 0
    for path in write_assets(args.out):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
