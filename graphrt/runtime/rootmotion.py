"""Root motion: mover channels out of a travelling clip, and their change per update.

**Mover channels** ``mover.tx mover.ty mover.tz mover.rx mover.ry mover.rz`` are
displacement curves: at clip time t they hold the character's ground frame
``C(t) = T(x, 0, z) · R_y(ψ)`` relative to the clip's initial ground frame ``C(start)``
(translation in that initial heading frame, ``mover.ry`` the yaw turned since the start).

**Extraction** (`extract_root_motion`, clip spec ``root_motion: extract``): for a clip
whose root travels (BVH and glTF root translation/rotation, `.anim` root channels with
`cycle_offset`), the root's ground frame C(t) — horizontal position (x, z) and heading
ψ, the twist of the root rotation about +y (``q = R_y(ψ) ⊗ swing``) — moves into the
mover channels ``mover.tx mover.tz mover.ry``, and the root is left on a treadmill:
``root'(t) = C(t)⁻¹ · root(t)``, i.e. horizontal translation 0 and the yaw removed from
its rotation; the height and the tilt stay. So ``C(start) · mover(t) · root'(t) ==
root(t)`` at every key: the character walks the same path in the world. Rotation and
translation tracks are resampled at the root tracks' key times (exact at the keys; BVH
frames stay frames); an `.anim` root whose heading never changes keeps its Hermite
tracks and extrapolation (``cycle_offset`` travel goes on as before), only shifted.

**Per update** (`RootMotion.delta`): the mover moves by ``D = M(t₀)⁻¹ · M(t₁)`` of the
clip's mover-channel frame M over the update's interval, expressed in the heading at
t₀ (what `graphrt.runtime.mover.step` expects as `root_delta`). A loop wrap composes the
full-cycle displacement ``F = M(start)⁻¹ · M(end)`` once per wrap (n wraps: ``Fⁿ``,
negative backwards), so a walk keeps going — and a turning cycle keeps turning — over
any number of loops, with no drift: the player's exact (loops, phase) pairs are used.
Blends blend the deltas (B, 6) of their players with the pose's coefficients.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import quat as Q
from ..clip import Clip, FloatTrack, Interpolation, QuatTrack
from ..rig import Rig
from .layout import MOVER_CHANNELS
from .players import PlayerState

__all__ = ["extract_root_motion", "RootMotion", "mover_delta", "initial_frame", "heading", "compose",
           "invert", "power"]

_TX, _TY, _TZ, _RX, _RY, _RZ = range(6)


# -- planar frames (position as z + i·x, height, yaw) ------------------------------------------

def _frame(values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(c, y, ψ) of mover-channel values (..., 6): c = z + i·x (rotation by ψ is e^{iψ})."""
    return values[..., _TZ] + 1j * values[..., _TX], values[..., _TY], values[..., _RY]


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Mover frame ``a ∘ b`` (b expressed in a's frame) of values (..., 6); rx, rz add."""
    ca, ya, pa = _frame(a)
    cb, yb, pb = _frame(b)
    c = ca + np.exp(1j * pa) * cb
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., _TX], out[..., _TY], out[..., _TZ] = c.imag, ya + yb, c.real
    out[..., _RX] = a[..., _RX] + b[..., _RX]
    out[..., _RY] = pa + pb
    out[..., _RZ] = a[..., _RZ] + b[..., _RZ]
    return out


def invert(a: np.ndarray) -> np.ndarray:
    """The inverse mover frame: ``compose(invert(a), a)`` is the identity."""
    c, y, p = _frame(a)
    ci = -np.exp(-1j * p) * c
    out = np.empty(a.shape)
    out[..., _TX], out[..., _TY], out[..., _TZ] = ci.imag, -y, ci.real
    out[..., _RX], out[..., _RY], out[..., _RZ] = -a[..., _RX], -p, -a[..., _RZ]
    return out


def power(f: np.ndarray, n: np.ndarray) -> np.ndarray:
    """``fⁿ`` of one mover frame f (6,) for integer n (B,) (negative: the inverse's powers)."""
    n = np.asarray(n, dtype=np.float64)
    c, y, p = _frame(np.asarray(f, dtype=np.float64))
    e = np.exp(1j * p)
    if abs(1.0 - e) < 1e-12:
        cn = n * c
    else:
        # Σ_{j<n} e^{ijψ}·c = c·(1 − e^{inψ})/(1 − e^{iψ}); the same formula holds for n < 0.
        cn = c * (1.0 - np.exp(1j * p * n)) / (1.0 - e)
    out = np.empty(n.shape + (6,))
    out[..., _TX], out[..., _TY], out[..., _TZ] = cn.imag, n * y, cn.real
    out[..., _RX], out[..., _RY], out[..., _RZ] = n * f[_RX], n * p, n * f[_RZ]
    return out


def heading(q: np.ndarray) -> np.ndarray:
    """Yaw ψ of rotations q (..., 4): the twist about +y in ``q = R_y(ψ) ⊗ swing``."""
    q = np.asarray(q, dtype=np.float64)
    return 2.0 * np.arctan2(q[..., 2], q[..., 0])


def _yaw_quat(psi: np.ndarray) -> np.ndarray:
    out = np.zeros(np.shape(psi) + (4,))
    out[..., 0] = np.cos(0.5 * psi)
    out[..., 2] = np.sin(0.5 * psi)
    return out


# -- extraction -------------------------------------------------------------------------------

def _root_joint(rig: Rig, root: str | int | None) -> int:
    if root is None:
        for i, j in enumerate(rig.joints):
            if j.parent < 0:
                return i
        raise ValueError("the rig has no root joint")
    if isinstance(root, str):
        return rig.joint_index(root)
    return int(root)


def _track(tracks, name: str):
    return next((t for t in tracks if t.name == name), None)


def _unwrap_euler(angles: np.ndarray) -> np.ndarray:
    return np.unwrap(angles, axis=0)


def extract_root_motion(clip: Clip, rig: Rig, root: str | int | None = None) -> Clip:
    """`clip` with its root's horizontal travel and yaw moved into ``mover.tx``,
    ``mover.tz`` and ``mover.ry`` tracks and the root left in place (see the module
    docstring). `root` names the joint (default: the rig's first root). The clip's
    layout gains the mover channel names it lacks (rest 0). Raises ValueError when the
    root has no animated translation."""
    j = _root_joint(rig, root)
    joint = rig.joints[j]
    names = rig.float_names
    t_names = [names[i] if i >= 0 else None for i in joint.translation]
    if t_names[0] is None or t_names[2] is None:
        raise ValueError(f"root joint {joint.name!r} has no x/z translation channels to extract")
    ftracks = {t.name: t for t in clip.float_tracks}
    tx, tz = ftracks.get(t_names[0]), ftracks.get(t_names[2])
    if tx is None and tz is None:
        raise ValueError(f"clip {clip.name!r} does not animate the root's translation")

    rot_kind, rot_names = "none", []
    if joint.quat >= 0 and _track(clip.quat_tracks, rig.quats[joint.quat].name) is not None:
        rot_kind, rot_names = "quat", [rig.quats[joint.quat].name]
    elif joint.euler and any(names[i] in ftracks for i in joint.euler):
        rot_kind, rot_names = "euler", [names[i] for i in joint.euler]

    root_tracks = [ftracks[n] for n in t_names if n is not None and n in ftracks]
    if rot_kind == "quat":
        root_tracks.append(_track(clip.quat_tracks, rot_names[0]))
    elif rot_kind == "euler":
        root_tracks += [ftracks[n] for n in rot_names if n in ftracks]
    times = np.unique(np.concatenate([np.asarray(t.times, dtype=np.float64) for t in root_tracks]
                                     + [np.array([clip.start, clip.end])]))
    times = times[(times >= clip.start) & (times <= clip.end)]
    hermite = any(Interpolation(t.interpolation) is Interpolation.HERMITE for t in root_tracks)
    if hermite:
        # Hermite curves bend between keys: sample them densely (120 Hz) as well.
        dense = np.linspace(clip.start, clip.end, max(2, int(np.ceil((clip.end - clip.start) * 120)) + 1))
        times = np.unique(np.concatenate([times, dense]))

    pose = clip.evaluate(times)
    f_index = {n: i for i, n in enumerate(clip.float_names)}
    q_index = {n: i for i, n in enumerate(clip.quat_names)}

    def column(name: str | None, rest: float = 0.0) -> np.ndarray:
        if name is None or name not in f_index:
            return np.full(times.shape, rest)
        return pose.floats[:, f_index[name]]

    px, pz = column(t_names[0]), column(t_names[2])
    if rot_kind == "quat":
        q = pose.quats[:, q_index[rot_names[0]]]
    elif rot_kind == "euler":
        angles = np.stack([column(n, rig.floats[rig.float_index(n)].rest) for n in rot_names], axis=-1)
        q = Q.from_euler(angles, joint.euler_order)
    else:
        q = np.tile(np.asarray(joint.rest_rotation, dtype=np.float64), (times.size, 1))
    psi = np.unwrap(heading(q))
    psi0 = psi[0]
    dx, dz = px - px[0], pz - pz[0]
    c0, s0 = np.cos(psi0), np.sin(psi0)
    mover_x = c0 * dx - s0 * dz          # R_y(−ψ0) · (dx, dz)
    mover_z = s0 * dx + c0 * dz
    mover_ry = psi - psi0

    constant_heading = bool(np.max(np.abs(psi - psi0)) < 1e-12 and abs(psi0) < 1e-12)
    new_tracks = dict(ftracks)
    new_quats = {t.name: t for t in clip.quat_tracks}
    mover_tracks: list[FloatTrack] = []
    if constant_heading:
        # Exact: shift the translation tracks (Hermite keys, tangents and extrapolation kept).
        for axis_name, mover_name in ((t_names[0], "mover.tx"), (t_names[2], "mover.tz")):
            src = ftracks.get(axis_name)
            if src is None:
                continue
            first = column(axis_name)[0]
            mover_tracks.append(dataclasses.replace(src, name=mover_name,
                                                    values=np.asarray(src.values, dtype=np.float64) - first))
    else:
        for mover_name, values in (("mover.tx", mover_x), ("mover.tz", mover_z), ("mover.ry", mover_ry)):
            mover_tracks.append(FloatTrack(mover_name, times.copy(), values.copy(), Interpolation.LINEAR))
        # The root without its yaw: q' = R_y(−ψ) ⊗ q.
        q_in = Q.multiply(_yaw_quat(-psi), q)
        if rot_kind == "quat":
            src = new_quats[rot_names[0]]
            new_quats[rot_names[0]] = QuatTrack(src.name, times.copy(), q_in, Interpolation.LINEAR)
        elif rot_kind == "euler":
            order = joint.euler_order
            if len(order) == 3 and len(set(order)) == 3:
                e = _unwrap_euler(Q.to_euler(q_in, order))
                for k, n in enumerate(rot_names):
                    new_tracks[n] = FloatTrack(n, times.copy(), e[:, k].copy(), Interpolation.LINEAR)
    for axis_name in (t_names[0], t_names[2]):
        if axis_name in new_tracks:
            new_tracks[axis_name] = FloatTrack(axis_name, np.array([clip.start]), np.array([0.0]),
                                               Interpolation.LINEAR)
    for t in mover_tracks:
        new_tracks[t.name] = t

    float_names = tuple(clip.float_names) + tuple(n for n in ("mover.tx", "mover.tz", "mover.ry")
                                                  if n not in f_index and any(t.name == n for t in mover_tracks))
    rest = None
    if clip.rest_floats is not None:
        rest = np.concatenate([np.asarray(clip.rest_floats, dtype=np.float64),
                               np.zeros(len(float_names) - len(clip.float_names))])
    order_tracks = [new_tracks[t.name] for t in clip.float_tracks] + [t for t in mover_tracks if t.name not in ftracks]
    out = dataclasses.replace(clip, float_names=float_names, float_tracks=tuple(order_tracks),
                              quat_tracks=tuple(new_quats[t.name] for t in clip.quat_tracks), rest_floats=rest)
    object.__setattr__(out, "_root_motion_start", (float(px[0]), float(pz[0]), float(psi0)))
    return out


def initial_frame(clip: Clip) -> tuple[float, float, float] | None:
    """(x, z, ψ) of the clip's initial ground frame C(start) in the source's world, for
    a clip made by `extract_root_motion` (where to put a mover to replay the source path)."""
    return clip.__dict__.get("_root_motion_start")


# -- per update ----------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class RootMotion:
    """The mover channels of one clip, prepared for per-update deltas (build once)."""

    start: float
    duration: float
    channels: Clip | None          # a clip of only the mover tracks (None: no root motion)
    columns: np.ndarray            # (6,) column of each mover channel in `channels`, -1 absent
    m_start: np.ndarray            # (6,) values at the start
    cycle: np.ndarray              # (6,) F = M(start)⁻¹ ∘ M(end)

    @classmethod
    def build(cls, clip: Clip) -> "RootMotion":
        tracks = [t for t in clip.float_tracks if t.name in MOVER_CHANNELS]
        columns = np.full(6, -1, dtype=np.intp)
        if not tracks:
            zero = np.zeros(6)
            return cls(clip.start, clip.duration, None, columns, zero, zero)
        names = tuple(t.name for t in tracks)
        for k, n in enumerate(MOVER_CHANNELS):
            if n in names:
                columns[k] = names.index(n)
        sub = dataclasses.replace(clip, float_names=names, quat_names=(), float_tracks=tuple(tracks),
                                  quat_tracks=(), rest_floats=np.zeros(len(names)), rest_quats=None, wrap="cycle")
        rm = cls(clip.start, clip.duration, sub, columns, np.zeros(6), np.zeros(6))
        ends = rm.sample(np.array([0.0, clip.duration]))
        object.__setattr__(rm, "m_start", ends[0])
        object.__setattr__(rm, "cycle", compose(invert(ends[0]), ends[1]))
        return rm

    @property
    def has_motion(self) -> bool:
        return self.channels is not None

    def sample(self, phase: np.ndarray) -> np.ndarray:
        """(B, 6) mover-channel values at clip times ``start + phase`` (phase in [0, d])."""
        phase = np.asarray(phase, dtype=np.float64).reshape(-1)
        out = np.zeros((phase.shape[0], 6))
        if self.channels is None:
            return out
        t = self.start + np.clip(phase, 0.0, max(self.duration, 0.0))
        values = self.channels.evaluate(t).floats
        present = self.columns >= 0
        out[:, present] = values[:, self.columns[present]]
        return out

    def delta(self, old: PlayerState, new: PlayerState) -> np.ndarray:
        """(B, 6) local displacement ``tx ty tz rx ry rz`` from player state `old` to `new`
        (expressed in the heading at `old`; loop wraps included)."""
        if self.channels is None:
            return np.zeros((old.phase.shape[0], 6))
        return self.delta_from_values(self.sample(old.phase), self.sample(new.phase),
                                      new.loops.astype(np.int64) - old.loops.astype(np.int64))

    def delta_from_values(self, m0: np.ndarray, m1: np.ndarray, wraps: np.ndarray) -> np.ndarray:
        """The delta from mover-channel values at the old and new phase (B, 6) and the
        number of wraps between them (B,): ``M(φ₀)⁻¹ ∘ M(s) ∘ Fⁿ ∘ M(s)⁻¹ ∘ M(φ₁)``."""
        wraps = np.asarray(wraps, dtype=np.int64).reshape(-1)
        direct = compose(invert(m0), m1)
        if not wraps.any():
            return direct
        rows = np.flatnonzero(wraps)
        s = self.m_start[None, :]
        middle = compose(compose(s, power(self.cycle, wraps[rows])), invert(s))
        direct[rows] = compose(compose(invert(m0[rows]), middle), m1[rows])
        return direct


def mover_delta(clip: Clip, old: PlayerState, new: PlayerState) -> np.ndarray:
    """(B, 6) mover displacement of `clip` from player state `old` to `new` (loop wraps
    included; in the heading at `old`). Builds the clip's `RootMotion` once and caches it
    on the clip."""
    rm = clip.__dict__.get("_root_motion")
    if rm is None:
        rm = RootMotion.build(clip)
        object.__setattr__(clip, "_root_motion", rm)
    return rm.delta(old, new)
