"""The rig: the pose layout (what each float and quaternion slot means) and the joint
hierarchy used by forward kinematics and skinning.

A rig is built by a loader (`.skel`, BVH, glTF) or from an inline mapping in a graph
document, and is immutable once built. Channel names follow one convention for every
format: ``JOINT.tx|ty|tz`` (translation), ``JOINT.rx|ry|rz`` (angles, radians),
``JOINT.sx|sy|sz`` (scale), anything else is a `scalar`; a quaternion slot is named by
its joint.

Conventions: y up, +z forward, metres; 4x4 matrices act on column vectors.

Joint local transform (column vectors), composed by `forward_kinematics`:

    local = T(translation) · R · S(scale)

- translation: the joint's translation floats when it has them (they *replace* the
  offset; their rest values are the offset), else `offset`;
- R: the joint's quaternion slot when it has one, else the product of its Euler angle
  floats in `euler_order`, else `rest_rotation`;
- S: the joint's scale floats when it has them, else `rest_scale`.

`euler_order` lists the factors of the matrix product left to right: ``"zyx"`` means
``R = Rz · Ry · Rx`` (x applied first: the CSE169 `.skel` convention); a BVH joint whose
CHANNELS read ``Zrotation Xrotation Yrotation`` has ``euler_order = "zxy"``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Mapping, Sequence

import numpy as np

from .pose import DEFAULT_DTYPE, Pose

if TYPE_CHECKING:  # pragma: no cover
    from .masks import ResolvedMask
    from .mirror import MirrorTable
    from .skinning import Skin


class FloatKind(str, Enum):
    TRANSLATION = "translation"
    ANGLE = "angle"
    SCALE = "scale"
    SCALAR = "scalar"


@dataclass(frozen=True)
class FloatChannel:
    """One float of the pose. `axis` is 'x'|'y'|'z' for translation/angle/scale kinds.

    `joint` is the index of the joint it drives (-1 for none). `mirror` is the index of
    the mirror partner float (itself when it has none) and `mirror_sign` the factor
    applied when mirroring (+1 or -1).
    """

    name: str
    kind: FloatKind
    axis: str | None = None
    joint: int = -1
    rest: float = 0.0
    min: float | None = None
    max: float | None = None
    mirror: int = -1
    mirror_sign: float = 1.0


@dataclass(frozen=True)
class Joint:
    """One joint of the hierarchy. Indices refer to the rig's floats / quaternion slots;
    -1 means "not driven by the pose"."""

    name: str
    parent: int
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rest_rotation: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    rest_scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    euler_order: str = "zyx"
    translation: tuple[int, int, int] = (-1, -1, -1)
    euler: tuple[int, ...] = ()          # float indices of the Euler angles, in euler_order
    quat: int = -1                       # quaternion slot
    scale: tuple[int, int, int] = (-1, -1, -1)
    boxmin: tuple[float, float, float] | None = None
    boxmax: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class QuatSlot:
    """One quaternion of the pose; `mirror` is the partner slot (itself when none)."""

    name: str
    joint: int = -1
    rest: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)
    mirror: int = -1


class MirrorMode(str, Enum):
    """How `mirror` treats rotations.

    - `symmetric_frames`: joint frames are mirror-symmetric (CSE169 rigs): partners swap
      and per-axis sign rules of a reflection across the x = 0 plane apply to local values.
    - `model_space`: frames are not symmetric (CMU BVH, glTF): rotations are mirrored in
      model space across `mirror_plane` using the rest rotations.
    """

    SYMMETRIC_FRAMES = "symmetric_frames"
    MODEL_SPACE = "model_space"


@dataclass(frozen=True)
class Rig:
    """Pose layout plus joint hierarchy. Built once, shared by clips, graphs and instances."""

    name: str
    joints: tuple[Joint, ...]
    floats: tuple[FloatChannel, ...]
    quats: tuple[QuatSlot, ...]
    masks: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    mirror_mode: MirrorMode = MirrorMode.SYMMETRIC_FRAMES
    mirror_plane: str = "x"              # the axis normal to the mirror plane
    source: str | None = None
    # Mirror partner of each joint (itself when none); () until `graphrt.mirror.with_mirror_tables` fills it.
    joint_mirror: tuple[int, ...] = ()

    def __repr__(self) -> str:
        # A summary: the generated dataclass repr prints every joint and channel (pages of
        # text for a glTF rig) when a user looks at `graphrt.load_rig(...)` in a REPL.
        source = f", source={self.source!r}" if self.source else ""
        return (f"Rig({self.name!r}: {len(self.joints)} joints, {len(self.floats)} floats, "
                f"{len(self.quats)} quats, mirror {self.mirror_mode.value}{source})")

    # -- layout --------------------------------------------------------------------------
    @property
    def float_names(self) -> list[str]:
        return [f.name for f in self.floats]

    @property
    def quat_names(self) -> list[str]:
        return [q.name for q in self.quats]

    @property
    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints]

    @property
    def num_floats(self) -> int:
        return len(self.floats)

    @property
    def num_quats(self) -> int:
        return len(self.quats)

    def float_index(self, name: str) -> int:
        return self._float_lookup[name]

    def quat_index(self, name: str) -> int:
        return self._quat_lookup[name]

    def joint_index(self, name: str) -> int:
        return self._joint_lookup[name]

    @property
    def _float_lookup(self) -> dict[str, int]:
        cache = self.__dict__.get("_fl")
        if cache is None:
            cache = {f.name: i for i, f in enumerate(self.floats)}
            object.__setattr__(self, "_fl", cache)
        return cache

    @property
    def _quat_lookup(self) -> dict[str, int]:
        cache = self.__dict__.get("_ql")
        if cache is None:
            cache = {q.name: i for i, q in enumerate(self.quats)}
            object.__setattr__(self, "_ql", cache)
        return cache

    @property
    def _joint_lookup(self) -> dict[str, int]:
        cache = self.__dict__.get("_jl")
        if cache is None:
            cache = {j.name: i for i, j in enumerate(self.joints)}
            object.__setattr__(self, "_jl", cache)
        return cache

    def rest_pose(self, batch: int = 1, dtype=DEFAULT_DTYPE) -> Pose:
        """The rig's rest pose (for `.skel`, its `pose` values), tiled `batch` times."""
        floats = np.array([f.rest for f in self.floats], dtype=dtype)
        quats = np.array([q.rest for q in self.quats], dtype=dtype).reshape(-1, 4)
        return Pose.tile(floats, quats, batch)

    # -- kinematics (graphrt.kinematics) ---------------------------------------------------
    def local_matrices(self, pose: Pose) -> np.ndarray:
        """(B, J, 4, 4) joint local matrices T·R·S of `pose` (see the module docstring)."""
        from .kinematics import local_matrices
        return local_matrices(self, pose)

    def forward_kinematics(self, pose: Pose) -> np.ndarray:
        """(B, J, 4, 4) joint world matrices of `pose`, in the character's model space."""
        from .kinematics import forward_kinematics
        return forward_kinematics(self, pose)

    def joint_positions(self, pose: Pose) -> np.ndarray:
        """(B, J, 3) world positions of the joints (the translation column of FK)."""
        return self.forward_kinematics(pose)[..., :3, 3]

    def skin(self, pose: "Pose", skin: "Skin") -> np.ndarray:
        """(B, V, 3) skinned vertex positions of `skin` posed by `pose` (linear blend skinning)."""
        from .skinning import skin_vertices
        if len(skin.bind_matrices) != len(self.joints):  # say it in the user's terms, before FK
            name = f"skin {skin.source!r}" if skin.source else "the skin"
            raise ValueError(f"{name} binds {len(skin.bind_matrices)} joints but rig {self.name!r} has "
                             f"{len(self.joints)}: is this the skin of this rig?")
        return skin_vertices(self.forward_kinematics(pose), skin)

    # -- limits ----------------------------------------------------------------------------
    @property
    def float_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(min (M,), max (M,)) of every float; −inf / +inf where a channel has no limit."""
        cache = self.__dict__.get("_limits")
        if cache is None:
            lo = np.array([-np.inf if f.min is None else f.min for f in self.floats], dtype=np.float64)
            hi = np.array([np.inf if f.max is None else f.max for f in self.floats], dtype=np.float64)
            lo.flags.writeable = False
            hi.flags.writeable = False
            cache = (lo, hi)
            object.__setattr__(self, "_limits", cache)
        return cache

    @property
    def limited_floats(self) -> np.ndarray:
        """Indices of the floats that have a min or a max (the only ones `clamp` touches)."""
        cache = self.__dict__.get("_limited")
        if cache is None:
            cache = np.array([i for i, f in enumerate(self.floats) if f.min is not None or f.max is not None],
                             dtype=np.intp)
            object.__setattr__(self, "_limited", cache)
        return cache

    def clamp(self, pose: Pose) -> Pose:
        """A new pose with every float clamped to its [min, max] (raw values, no angle wrap)."""
        lo, hi = self.float_limits
        idx = self.limited_floats
        floats = pose.floats.copy()
        if idx.size:
            floats[:, idx] = np.clip(floats[:, idx], lo[idx].astype(floats.dtype), hi[idx].astype(floats.dtype))
        return Pose(floats, pose.quats)

    # -- mirror and masks (graphrt.mirror, graphrt.masks) -----------------------------------
    def mirror_table(self) -> "MirrorTable":
        """The rig's cached `graphrt.mirror.MirrorTable` (partners, signs, model-space quats)."""
        from .mirror import mirror_table
        return mirror_table(self)

    def mirror(self, pose: Pose) -> Pose:
        """`pose` mirrored left/right by the rig's mirror tables (see graphrt.mirror)."""
        from .mirror import mirror_pose
        return mirror_pose(self, pose)

    def resolve_mask(self, spec: "str | Sequence[str]") -> "ResolvedMask":
        """Float and quaternion indices selected by a mask name or glob list (graphrt.masks)."""
        from .masks import resolve_mask
        return resolve_mask(self, spec)
