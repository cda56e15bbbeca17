"""The runtime pose layout: what every column of a runtime pose is and how it blends.

A runtime pose is the rig's pose plus extra float channels, by default the mover
channels ``mover.tx mover.ty mover.tz mover.rx mover.ry mover.rz mover.velocity``
(root-motion displacement and the blended clip velocity). `PoseLayout` turns the rig's
per-channel descriptions into the index and value arrays the blend kernels use, once at
load time:

- kinds: `linear` (translation and scalar floats: lerp, add), `angle` (radians: lerp
  the short way across ±π, add), `scale` (multiplicative: lerp geometrically, add
  multiplies, subtract divides, scale raises to a power). The mover extras are
  translations (``mover.tx|ty|tz``), angles (``mover.rx|ry|rz``) and a scalar
  (``mover.velocity``);
- `period` / `inv_period`: 2π and 1/2π on angle columns, 0 elsewhere, so one
  expression ``d − period·rint(d·inv_period)`` wraps exactly the angle columns;
- limits `lo` / `hi` (−inf / +inf where none) and the limited columns;
- mirror tables: a signed permutation of floats and of quaternion slots with the
  reflection factors of the rig's mirror plane, plus H1's `graphrt.mirror.MirrorTable`
  for rigs whose mirror is not a signed permutation (model-space rigs whose rest frames
  are not the model axes);
- rest values, and `mask_indices` for `combine`.

The first ``num_rig_floats`` floats are the rig's, in rig order; `Frame.pose` exposes
only those.
"""
from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from ..pose import DEFAULT_DTYPE, Pose
from ..rig import FloatKind, Rig

__all__ = ["PoseLayout", "MaskIndices", "MOVER_CHANNELS", "MOVER_EXTRAS", "KIND_LINEAR",
           "KIND_ANGLE", "KIND_SCALE"]

#: The mover displacement channels, in the order mover functions use them.
MOVER_CHANNELS: tuple[str, ...] = ("mover.tx", "mover.ty", "mover.tz", "mover.rx", "mover.ry", "mover.rz")
#: The default extra floats of a runtime layout.
MOVER_EXTRAS: tuple[str, ...] = MOVER_CHANNELS + ("mover.velocity",)

KIND_LINEAR = 0
KIND_ANGLE = 1
KIND_SCALE = 2

_KIND_CODE = {FloatKind.TRANSLATION: KIND_LINEAR, FloatKind.SCALAR: KIND_LINEAR,
              FloatKind.ANGLE: KIND_ANGLE, FloatKind.SCALE: KIND_SCALE}
_AXES = "xyz"


def _extra_kind(name: str) -> tuple[int, str | None]:
    """Kind code and axis of an extra float from its name (``X.tx`` → translation x …)."""
    _, _, suffix = name.rpartition(".")
    if len(suffix) == 2 and suffix[1] in _AXES:
        if suffix[0] == "t":
            return KIND_LINEAR, suffix[1]
        if suffix[0] == "r":
            return KIND_ANGLE, suffix[1]
        if suffix[0] == "s":
            return KIND_SCALE, suffix[1]
    return KIND_LINEAR, None


def _extra_mirror_sign(kind: int, axis: str | None, plane: str) -> float:
    """Reflection across the plane normal to `plane`: a translation along the normal and
    the rotations about the two other axes flip."""
    if axis is None or kind == KIND_SCALE:
        return 1.0
    if kind == KIND_LINEAR:
        return -1.0 if axis == plane else 1.0
    return 1.0 if axis == plane else -1.0


def _indices(values) -> np.ndarray:
    out = np.asarray(list(values), dtype=np.intp)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, eq=False)
class MaskIndices:
    """The columns a mask selects: float indices and quaternion slot indices."""

    floats: np.ndarray
    quats: np.ndarray

    @property
    def empty(self) -> bool:
        return self.floats.size == 0 and self.quats.size == 0


@dataclass(frozen=True, eq=False)
class PoseLayout:
    """Index and value arrays describing a runtime pose (see the module docstring).

    Build with `PoseLayout.from_rig`. Every array is read-only and float64; kernels cast
    to the pose dtype where needed (`constants(dtype)` caches the casts).
    """

    float_names: tuple[str, ...]
    quat_names: tuple[str, ...]
    num_rig_floats: int
    kinds: np.ndarray            # (M,) KIND_* codes
    linear: np.ndarray           # float indices of kind linear
    angle: np.ndarray            # float indices of kind angle
    scale: np.ndarray            # float indices of kind scale
    period: np.ndarray           # (M,) 2π on angle columns, else 0
    inv_period: np.ndarray       # (M,) 1/2π on angle columns, else 0
    lo: np.ndarray               # (M,) lower limits, -inf where none
    hi: np.ndarray               # (M,) upper limits, +inf where none
    limited: np.ndarray          # float indices with a limit
    rest_floats: np.ndarray      # (M,)
    rest_quats: np.ndarray       # (N, 4)
    float_mirror: np.ndarray     # (M,) partner of each float (itself when none)
    float_mirror_sign: np.ndarray  # (M,)
    quat_mirror: np.ndarray      # (N,) partner slot of each slot
    quat_reflect: np.ndarray     # (4,) reflection factors of the mirror plane
    mirror_table: object | None = None   # graphrt.mirror.MirrorTable when not a signed permutation
    rig: Rig | None = None
    _cache: dict = field(default_factory=dict, repr=False)

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def from_rig(cls, rig: Rig, extra_floats: Sequence[str] = MOVER_EXTRAS) -> "PoseLayout":
        """The layout of `rig`'s floats followed by `extra_floats` (skipping names the rig
        already has), and the rig's quaternion slots."""
        rig_names = rig.float_names
        extras = [n for n in extra_floats if n not in set(rig_names)]
        names = tuple(rig_names) + tuple(extras)
        kinds = [_KIND_CODE[FloatKind(f.kind)] for f in rig.floats]
        axes = [f.axis for f in rig.floats]
        for name in extras:
            kind, axis = _extra_kind(name)
            kinds.append(kind)
            axes.append(axis)
        kinds_arr = np.asarray(kinds, dtype=np.int8)
        m = len(names)
        period = np.where(kinds_arr == KIND_ANGLE, 2.0 * np.pi, 0.0)
        inv_period = np.where(kinds_arr == KIND_ANGLE, 1.0 / (2.0 * np.pi), 0.0)

        lo = np.full(m, -np.inf)
        hi = np.full(m, np.inf)
        for i, f in enumerate(rig.floats):
            if f.min is not None:
                lo[i] = f.min
            if f.max is not None:
                hi[i] = f.max
        limited = np.flatnonzero(np.isfinite(lo) | np.isfinite(hi))

        rest = np.zeros(m)
        rest[: len(rig.floats)] = [f.rest for f in rig.floats]
        for j, name in enumerate(extras):
            if kinds[len(rig.floats) + j] == KIND_SCALE:
                rest[len(rig.floats) + j] = 1.0
        rest_q = np.array([q.rest for q in rig.quats], dtype=np.float64).reshape(-1, 4)

        plane = (rig.mirror_plane or "x").lower()
        fm, fs, qm, table = cls._mirror_arrays(rig)
        for j, name in enumerate(extras):
            i = len(rig.floats) + j
            fm.append(i)
            fs.append(_extra_mirror_sign(kinds[i], axes[i], plane))
        reflect = np.array([1.0, -1.0, -1.0, -1.0])
        reflect[1 + _AXES.index(plane)] = 1.0

        arrays = dict(
            kinds=kinds_arr, linear=np.flatnonzero(kinds_arr == KIND_LINEAR),
            angle=np.flatnonzero(kinds_arr == KIND_ANGLE), scale=np.flatnonzero(kinds_arr == KIND_SCALE),
            period=period, inv_period=inv_period, lo=lo, hi=hi, limited=limited,
            rest_floats=rest, rest_quats=rest_q,
            float_mirror=np.asarray(fm, dtype=np.intp), float_mirror_sign=np.asarray(fs, dtype=np.float64),
            quat_mirror=np.asarray(qm, dtype=np.intp), quat_reflect=reflect)
        for a in arrays.values():
            a.flags.writeable = False
        return cls(float_names=names, quat_names=tuple(rig.quat_names), num_rig_floats=len(rig.floats),
                   mirror_table=table, rig=rig, **arrays)

    @staticmethod
    def _mirror_arrays(rig: Rig) -> tuple[list[int], list[float], list[int], object | None]:
        """Signed permutation of the rig's floats and slots; H1's MirrorTable when the
        rig's mirror needs more (model space with rest-frame corrections)."""
        try:
            from ..mirror import MirrorTable
        except ImportError:  # pragma: no cover - graphrt.mirror is part of the package
            MirrorTable = None
        table = None
        if MirrorTable is not None and (rig.joints or rig.floats or rig.quats):
            try:
                table = rig.mirror_table() if hasattr(rig, "mirror_table") else MirrorTable.build(rig)
            except (ValueError, IndexError, KeyError):
                table = None    # a rig the mirror module cannot pair: use its own fields
        if table is not None:
            fm = [int(i) for i in table.float_source]
            fs = [float(s) for s in table.float_sign]
            qm = [int(i) for i in table.quat_source]
            general = None if table.is_signed_permutation else table
            return fm, fs, qm, general
        fm = [f.mirror if f.mirror >= 0 else i for i, f in enumerate(rig.floats)]
        fs = [float(f.mirror_sign) for f in rig.floats]
        qm = [q.mirror if q.mirror >= 0 else i for i, q in enumerate(rig.quats)]
        return fm, fs, qm, None

    # -- sizes and lookups ------------------------------------------------------------------
    @property
    def num_floats(self) -> int:
        return len(self.float_names)

    @property
    def num_quats(self) -> int:
        return len(self.quat_names)

    @property
    def has_angles(self) -> bool:
        return self.angle.size > 0

    @property
    def has_scales(self) -> bool:
        return self.scale.size > 0

    def float_index(self, name: str) -> int:
        """Column of a float by name (KeyError when absent)."""
        lookup = self._cache.get("float_lookup")
        if lookup is None:
            lookup = self._cache["float_lookup"] = {n: i for i, n in enumerate(self.float_names)}
        return lookup[name]

    def quat_index(self, name: str) -> int:
        lookup = self._cache.get("quat_lookup")
        if lookup is None:
            lookup = self._cache["quat_lookup"] = {n: i for i, n in enumerate(self.quat_names)}
        return lookup[name]

    @property
    def mover_columns(self) -> np.ndarray:
        """(6,) columns of ``mover.tx ty tz rx ry rz`` (-1 where the layout lacks one)."""
        cols = self._cache.get("mover_columns")
        if cols is None:
            names = {n: i for i, n in enumerate(self.float_names)}
            cols = _indices(names.get(n, -1) for n in MOVER_CHANNELS)
            self._cache["mover_columns"] = cols
        return cols

    @property
    def velocity_column(self) -> int:
        """Column of ``mover.velocity`` (-1 when absent)."""
        try:
            return self.float_index("mover.velocity")
        except KeyError:
            return -1

    # -- per-dtype constants ----------------------------------------------------------------
    def constants(self, dtype) -> dict[str, np.ndarray]:
        """Row vectors cast to `dtype` (cached): period, inv_period, lo, hi, rest_floats,
        rest_quats, float_mirror_sign, quat_reflect."""
        dtype = np.dtype(dtype)
        key = ("const", dtype)
        out = self._cache.get(key)
        if out is None:
            out = {name: np.asarray(getattr(self, name), dtype=dtype)
                   for name in ("period", "inv_period", "lo", "hi", "rest_floats", "rest_quats",
                                "float_mirror_sign", "quat_reflect")}
            out["identity_floats"] = np.where(self.kinds == KIND_SCALE, 1.0, 0.0).astype(dtype)
            for a in out.values():
                a.flags.writeable = False
            self._cache[key] = out
        return out

    # -- poses ------------------------------------------------------------------------------
    def new_pose(self, batch: int, dtype=DEFAULT_DTYPE, *, component_major: bool = True) -> Pose:
        """An uninitialised pose buffer of this layout.

        With `component_major` the quaternions live in a ``(4, B, N)`` buffer and
        ``pose.quats`` is its ``(B, N, 4)`` transposed view, so the kernels of
        `graphrt.runtime.kernels` read each component contiguously (2–4× faster).
        """
        floats = np.empty((batch, self.num_floats), dtype=dtype)
        if component_major:
            quats = np.empty((4, batch, self.num_quats), dtype=dtype).transpose(1, 2, 0)
        else:
            quats = np.empty((batch, self.num_quats, 4), dtype=dtype)
        return Pose(floats, quats)

    def rest_pose(self, batch: int = 1, dtype=DEFAULT_DTYPE, *, component_major: bool = False) -> Pose:
        """The rest pose (rig rest values; extras 0, or 1 for scale-kind extras)."""
        pose = self.new_pose(batch, dtype, component_major=component_major)
        c = self.constants(dtype)
        pose.floats[...] = c["rest_floats"]
        pose.quats[...] = c["rest_quats"]
        return pose

    def identity_pose(self, batch: int = 1, dtype=DEFAULT_DTYPE, *, component_major: bool = False) -> Pose:
        """The additive identity: 0 on linear and angle floats, 1 on scale floats,
        identity quaternions. ``add(a, identity) == a``."""
        pose = self.new_pose(batch, dtype, component_major=component_major)
        pose.floats[...] = self.constants(dtype)["identity_floats"]
        pose.quats[...] = 0.0
        pose.quats[..., 0] = 1.0
        return pose

    def rig_pose(self, pose: Pose) -> Pose:
        """The rig's part of a runtime pose (a view: the first `num_rig_floats` floats)."""
        return Pose(pose.floats[:, : self.num_rig_floats], pose.quats)

    # -- masks ------------------------------------------------------------------------------
    def mask_indices(self, mask: str | Sequence[str]) -> MaskIndices:
        """The float columns and quaternion slots a mask selects (cached per mask).

        `mask` is a rig mask name or a list of globs over channel and joint names,
        resolved by the rig (`Rig.resolve_mask`, graphrt.masks). Extra floats
        (``mover.*``) are selected only by a glob that names them (``"mover.*"``), so a
        body-part mask leaves root motion to the base pose.
        """
        key = ("mask", mask if isinstance(mask, str) else tuple(mask))
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        floats, quats = self._resolve_rig_mask(mask)
        globs = [mask] if isinstance(mask, str) else list(mask)
        extra = [i for i in range(self.num_rig_floats, self.num_floats)
                 if any(fnmatch.fnmatchcase(self.float_names[i], g) for g in globs)]
        result = MaskIndices(_indices(sorted(set(floats) | set(extra))), _indices(sorted(set(quats))))
        self._cache[key] = result
        return result

    def _resolve_rig_mask(self, mask: str | Sequence[str]) -> tuple[list[int], list[int]]:
        rig = self.rig
        if rig is None:
            return [], []
        resolver = getattr(rig, "resolve_mask", None)
        if resolver is not None:
            try:
                resolved = resolver(mask)
            except ImportError:
                resolved = None
            if resolved is not None:
                return ([int(i) for i in np.asarray(resolved.floats).ravel()],
                        [int(i) for i in np.asarray(resolved.quats).ravel()])
        return _glob_mask(rig, mask)


def _glob_mask(rig: Rig, mask: str | Sequence[str]) -> tuple[list[int], list[int]]:
    """Fallback resolution (used only without graphrt.masks): a mask name from
    `rig.masks`, or globs matched against channel names and joint names (a joint selects
    its floats and its quaternion slot)."""
    globs = list(rig.masks.get(mask, [mask])) if isinstance(mask, str) else list(mask)
    floats, quats = set(), set()
    joint_hit = [any(fnmatch.fnmatchcase(j.name, g) for g in globs) for j in rig.joints]
    for i, f in enumerate(rig.floats):
        if any(fnmatch.fnmatchcase(f.name, g) for g in globs) or (0 <= f.joint < len(joint_hit) and joint_hit[f.joint]):
            floats.add(i)
    for s, q in enumerate(rig.quats):
        if any(fnmatch.fnmatchcase(q.name, g) for g in globs) or (0 <= q.joint < len(joint_hit) and joint_hit[q.joint]):
            quats.add(s)
    return sorted(floats), sorted(quats)
