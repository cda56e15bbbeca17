"""Small hand-built rigs and random poses for the node-math tests (H6).

`mixed_rig()` has every float kind (translations, angles with limits, a scale channel,
a scalar), left/right partners with mirror signs, and quaternion slots with partners,
so one rig exercises every branch of the blend kernels.
"""
from __future__ import annotations

import numpy as np

from graphrt.pose import Pose
from graphrt.rig import FloatChannel, FloatKind, Joint, QuatSlot, Rig
from graphrt.runtime.layout import PoseLayout


def mixed_rig() -> Rig:
    joints = (
        Joint("root", -1, translation=(0, 1, 2), quat=0),
        Joint("hip_l", 0, offset=(0.1, 0, 0), euler=(3, 4, 5), euler_order="zyx"),
        Joint("hip_r", 0, offset=(-0.1, 0, 0), euler=(6, 7, 8), euler_order="zyx"),
        Joint("arm_l", 0, offset=(0.2, 0.5, 0), quat=1, scale=(9, -1, -1)),
        Joint("arm_r", 0, offset=(-0.2, 0.5, 0), quat=2),
        Joint("head", 0, offset=(0, 0.7, 0), quat=3),
    )
    T, A, S, X = FloatKind.TRANSLATION, FloatKind.ANGLE, FloatKind.SCALE, FloatKind.SCALAR
    floats = (
        FloatChannel("root.tx", T, "x", 0, rest=0.0, mirror=0, mirror_sign=-1.0),
        FloatChannel("root.ty", T, "y", 0, rest=0.9, mirror=1, mirror_sign=1.0),
        FloatChannel("root.tz", T, "z", 0, rest=0.0, mirror=2, mirror_sign=1.0),
        FloatChannel("hip_l.rz", A, "z", 1, rest=0.1, min=-1.0, max=1.0, mirror=6, mirror_sign=-1.0),
        FloatChannel("hip_l.ry", A, "y", 1, rest=0.0, mirror=7, mirror_sign=-1.0),
        FloatChannel("hip_l.rx", A, "x", 1, rest=0.2, min=-2.0, max=0.5, mirror=8, mirror_sign=1.0),
        FloatChannel("hip_r.rz", A, "z", 2, rest=-0.1, min=-1.0, max=1.0, mirror=3, mirror_sign=-1.0),
        FloatChannel("hip_r.ry", A, "y", 2, rest=0.0, mirror=4, mirror_sign=-1.0),
        FloatChannel("hip_r.rx", A, "x", 2, rest=0.2, min=-2.0, max=0.5, mirror=5, mirror_sign=1.0),
        FloatChannel("arm_l.sx", S, "x", 3, rest=1.0, min=0.5, max=2.0, mirror=9, mirror_sign=1.0),
        FloatChannel("blink", X, None, -1, rest=0.0, min=0.0, max=1.0, mirror=10, mirror_sign=1.0),
    )
    quats = (QuatSlot("root", 0, mirror=0), QuatSlot("arm_l", 3, mirror=2), QuatSlot("arm_r", 4, mirror=1),
             QuatSlot("head", 5, mirror=3))
    return Rig("mixed", joints, floats, quats, masks={"upper": ("arm_*", "head")}, joint_mirror=(0, 2, 1, 4, 3, 5))


def mixed_layout() -> PoseLayout:
    return PoseLayout.from_rig(mixed_rig())


def random_unit_quats(rng: np.random.Generator, shape) -> np.ndarray:
    q = rng.normal(size=tuple(shape) + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def random_pose(layout: PoseLayout, batch: int, rng: np.random.Generator, dtype=np.float64) -> Pose:
    """Random floats by kind (angles anywhere in ±2π, scales in (0.5, 2)) and unit quats."""
    m = layout.num_floats
    floats = rng.uniform(-2.0, 2.0, size=(batch, m))
    floats[:, layout.angle] = rng.uniform(-2 * np.pi, 2 * np.pi, size=(batch, layout.angle.size))
    floats[:, layout.scale] = rng.uniform(0.5, 2.0, size=(batch, layout.scale.size))
    quats = random_unit_quats(rng, (batch, layout.num_quats))
    return Pose(floats.astype(dtype), quats.astype(dtype))


def wrap(x: np.ndarray) -> np.ndarray:
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi


def same_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a·b| per quaternion: 1 when a and b are the same rotation (q and −q)."""
    return np.abs(np.sum(a * b, axis=-1))
