"""Forward kinematics: joint local and world matrices of a batch of poses.

The convention is the one in `graphrt.rig`'s docstring (column vectors):

    local_j = T(translation) · R · S(scale),    world_j = world_parent(j) · local_j

- translation: each axis from the joint's translation float when it has one (it
  *replaces* that component of the offset), else the offset;
- R: the joint's quaternion slot, else its Euler floats composed in ``euler_order``
  (``"zyx"`` = Rz·Ry·Rx), else ``rest_rotation``;
- S: each axis from the joint's scale float, else ``rest_scale``.

Everything a rig needs for this (index arrays, rest values, joints grouped by Euler
order, joints grouped by depth) is gathered once into a `KinematicLayout`, cached on the
rig. Per frame the work is a few gathers, one quaternion-to-matrix conversion over all
joints, and one batched matrix product per hierarchy level (not per joint).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import quat as Q
from .pose import Pose

if TYPE_CHECKING:  # pragma: no cover
    from .rig import Rig


@dataclass(frozen=True, eq=False)
class EulerGroup:
    """Joints whose rotation is the same Euler order: R = from_euler(floats[:, floats_idx], order)."""

    order: str
    joints: np.ndarray        # (G,) joint indices
    floats_idx: np.ndarray    # (G, len(order)) float indices, -1 = that angle stays 0


@dataclass(frozen=True, eq=False)
class KinematicLayout:
    """Index arrays of one rig for batched FK (built once per rig by `build`)."""

    num_joints: int
    parents: np.ndarray           # (J,)
    translation_idx: np.ndarray   # (J, 3) float index per axis, -1 = from offset
    offsets: np.ndarray           # (J, 3)
    scale_idx: np.ndarray         # (J, 3) float index per axis, -1 = from rest_scale
    rest_scales: np.ndarray       # (J, 3)
    rest_rotations: np.ndarray    # (J, 4)
    quat_joints: np.ndarray       # joints driven by a quaternion slot
    quat_slots: np.ndarray        # their slots
    euler_groups: tuple[EulerGroup, ...]
    levels: tuple[tuple[np.ndarray, np.ndarray], ...]   # (joints, their parents) per depth >= 1
    roots: np.ndarray
    has_scale: bool               # scale floats, or a rest scale other than 1

    @classmethod
    def build(cls, rig: "Rig") -> "KinematicLayout":
        joints = rig.joints
        n = len(joints)
        parents = np.array([j.parent for j in joints], dtype=np.intp).reshape(n)
        translation_idx = np.array([j.translation for j in joints], dtype=np.intp).reshape(n, 3)
        scale_idx = np.array([j.scale for j in joints], dtype=np.intp).reshape(n, 3)
        groups: dict[str, tuple[list[int], list[tuple[int, ...]]]] = {}
        quat_joints: list[int] = []
        quat_slots: list[int] = []
        for i, j in enumerate(joints):
            if j.quat >= 0:
                quat_joints.append(i)
                quat_slots.append(j.quat)
            elif j.euler:
                order = j.euler_order.lower()
                if len(j.euler) != len(order):
                    raise ValueError(f"joint {j.name!r}: {len(j.euler)} Euler floats but euler_order {order!r}")
                members, idx = groups.setdefault(order, ([], []))
                members.append(i)
                idx.append(tuple(j.euler))
        euler_groups = tuple(EulerGroup(order, np.array(m, dtype=np.intp), np.array(ix, dtype=np.intp))
                             for order, (m, ix) in groups.items())
        depth = _depths(parents, [j.name for j in joints])
        levels = tuple((np.flatnonzero(depth == d), parents[depth == d]) for d in range(1, int(depth.max(initial=0)) + 1))
        return cls(
            num_joints=n,
            parents=parents,
            translation_idx=translation_idx,
            offsets=np.array([j.offset for j in joints], dtype=np.float64).reshape(n, 3),
            scale_idx=scale_idx,
            rest_scales=np.array([j.rest_scale for j in joints], dtype=np.float64).reshape(n, 3),
            rest_rotations=Q.normalize(np.array([j.rest_rotation for j in joints], dtype=np.float64).reshape(n, 4)),
            quat_joints=np.array(quat_joints, dtype=np.intp),
            quat_slots=np.array(quat_slots, dtype=np.intp),
            euler_groups=euler_groups,
            levels=levels,
            roots=np.flatnonzero(depth == 0),
            has_scale=bool(np.any(scale_idx >= 0) or np.any(np.array([j.rest_scale for j in joints]) != 1.0)),
        )

    # -- per frame ------------------------------------------------------------------------
    def local_rotations(self, pose: Pose) -> np.ndarray:
        """(B, J, 4) local rotation quaternion of every joint."""
        dtype = pose.floats.dtype
        rot = np.broadcast_to(self.rest_rotations.astype(dtype, copy=False), (pose.batch, self.num_joints, 4)).copy()
        if self.quat_joints.size:
            rot[:, self.quat_joints] = pose.quats[:, self.quat_slots]
        for g in self.euler_groups:
            angles = _gather(pose.floats, g.floats_idx, 0.0)
            rot[:, g.joints] = Q.from_euler(angles, g.order)
        return rot

    def local_matrices(self, pose: Pose) -> np.ndarray:
        """(B, J, 4, 4) local matrices T·R·S."""
        dtype = pose.floats.dtype
        local = np.empty((pose.batch, self.num_joints, 4, 4), dtype=dtype)
        Q.to_matrix(self.local_rotations(pose), out=local[..., :3, :3])
        if self.has_scale:
            scale = _gather(pose.floats, self.scale_idx, self.rest_scales.astype(dtype))
            local[..., :3, :3] *= scale[:, :, None, :]          # R · S scales the columns
        local[..., :3, 3] = _gather(pose.floats, self.translation_idx, self.offsets.astype(dtype))
        local[..., 3, :3] = 0.0
        local[..., 3, 3] = 1.0
        return local

    def world_matrices(self, pose: Pose) -> np.ndarray:
        """(B, J, 4, 4) world matrices, one batched product per hierarchy level."""
        world = self.local_matrices(pose)
        for joints, parents in self.levels:
            world[:, joints] = np.matmul(world[:, parents], world[:, joints])
        return world


def _gather(floats: np.ndarray, idx: np.ndarray, default) -> np.ndarray:
    """floats[:, idx] with entries where idx == -1 taken from `default` (broadcast)."""
    safe = np.where(idx >= 0, idx, 0)
    values = floats[:, safe] if floats.shape[1] else np.zeros((floats.shape[0],) + idx.shape, floats.dtype)
    return np.where(idx >= 0, values, default)


def _depths(parents: np.ndarray, names: list[str]) -> np.ndarray:
    """Depth of each joint (roots 0); parents may come in any order, cycles are an error."""
    n = parents.size
    depth = np.full(n, -1, dtype=np.intp)
    for start in range(n):
        chain = []
        j = start
        while j >= 0 and depth[j] < 0:
            if j in chain or len(chain) > n:
                raise ValueError(f"joint hierarchy has a cycle through {names[j]!r}")
            chain.append(j)
            p = int(parents[j])
            if p >= n:
                raise ValueError(f"joint {names[j]!r} has parent index {p} out of range")
            j = p
        base = -1 if j < 0 else depth[j]
        for k, joint in enumerate(reversed(chain)):
            depth[joint] = base + 1 + k
    return depth


def layout(rig: "Rig") -> KinematicLayout:
    """The rig's cached `KinematicLayout` (built on first use)."""
    cached = rig.__dict__.get("_kinematics")
    if cached is None:
        cached = KinematicLayout.build(rig)
        object.__setattr__(rig, "_kinematics", cached)
    return cached


def check_pose_fits(rig: "Rig", pose: Pose) -> None:
    """A ValueError saying what to do when `pose` is not in `rig`'s layout.

    The common case is a clip loaded without `rig=` (a glTF or BVH clip then holds only
    its animated channels); indexing such a pose would fail deep inside with an IndexError."""
    floats, quats = pose.floats.shape[-1], pose.quats.shape[-2]
    if floats == len(rig.floats) and quats == len(rig.quats):
        return
    raise ValueError(
        f"the pose has {floats} floats and {quats} quaternions per instance, but rig {rig.name!r} "
        f"lays out {len(rig.floats)} floats and {len(rig.quats)} quaternions: evaluate a clip "
        f"in this rig's layout (graphrt.load_clip(path, rig=rig) or clip.bind(rig))")


def local_matrices(rig: "Rig", pose: Pose) -> np.ndarray:
    """(B, J, 4, 4) local matrices of `pose` on `rig`."""
    check_pose_fits(rig, pose)
    return layout(rig).local_matrices(pose)


def forward_kinematics(rig: "Rig", pose: Pose) -> np.ndarray:
    """(B, J, 4, 4) world matrices of `pose` on `rig` (the character's model space)."""
    check_pose_fits(rig, pose)
    return layout(rig).world_matrices(pose)
