"""The character mover: where each instance stands in the world, as batch functions.

State (`MoverState`, arrays over the instances B): ``position (B, 3)`` (the feet, on
the ground when grounded), ``yaw (B,)`` (heading about +y), ``vertical_velocity``,
the current forward ``speed`` and ``turn_rate``, and flags ``grounded``,
``near_armed`` (NEAR_GROUND may fire) and ``touching`` (in contact with a wall).

Conventions: y up, +z forward, metres, column vectors. Yaw ψ turns the character about
+y; positive yaw turns **left**, taking +z towards +x (+x is the character's left). The
forward direction is ``(sin ψ, 0, cos ψ)`` and the mover matrix (`matrices`) is

    [[cos ψ, 0, sin ψ, x],
     [0,     1, 0,     y],
     [−sin ψ, 0, cos ψ, z],
     [0,     0, 0,     1]]

One update (`step`, after the pose, dt = the update's length):

1. **Parameters**: the speed moves towards the target speed, by at most
   ``acceleration·dt`` when speeding up and ``deceleration·dt`` when slowing down
   (None: at once); the turn rate is the target clamped to ±``max_turn_rate``. The
   mover travels the exact distance of that speed profile along the arc of the turn
   (a constant speed v covers v·T in T seconds exactly).
2. **Root motion**: the blended displacement deltas ``(tx, ty, tz, rx, ry, rz)`` over
   the update (`graphrt.runtime.rootmotion.RootMotion.delta`; expressed in the
   character's heading at the start of the update, loop wraps included) are turned
   into the world by the current yaw and added; ``ry`` adds to the yaw (rx, rz are
   ignored: the mover stays upright); ``ty`` adds to the height.
3. **Launch** sets the upward velocity (a jump) and leaves the ground; **gravity**
   then integrates the height exactly (``y += v·dt − g·dt²/2``). The ground is a plane
   at ``ground_height`` or a vectorised height function ``f(x, z) -> heights``; a
   grounded mover follows it, a falling one lands on it (vertical velocity 0).
4. **Walls**: planes ``normal · p = offset`` keep the mover on the side the normal
   points to, `radius` away; axis-aligned boxes (expanded by `radius` in x and z) block
   it while its feet are within the box's height. A mover that would enter a wall is
   pushed back out along the wall's normal (the face it came through, for a box): it
   stops against the wall and keeps the motion along it (slides).

Events, (B,) booleans for the caller to deliver in the next update:
``NEAR_GROUND`` once when the height above the ground falls below ``near_ground`` while
descending (armed again by a launch or by rising above the threshold), ``HIT_WALL``
once when contact with a wall begins (armed again after leaving every wall).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["MoverConfig", "MoverState", "MoverEvents", "step", "matrices", "forward", "HeightFunction"]

HeightFunction = Callable[[np.ndarray, np.ndarray], np.ndarray]

_TOUCH = 1e-6      # metres: within this of a wall surface counts as contact

# The clip ufunc np.clip ends in, without its two Python layers (~2 µs a call on
# small arrays); the same results.
_clip = getattr(getattr(np, "_core", None), "umath", None)
_clip = getattr(_clip, "clip", None) or np.clip


def _get(obj, name: str, default=None):
    if obj is None:
        return default
    if isinstance(obj, dict):
        return obj.get(name, default)
    return getattr(obj, name, default)


@dataclass(frozen=True, eq=False)
class MoverConfig:
    """The mover's constant settings (from the document's `mover:`)."""

    acceleration: float | None = None
    deceleration: float | None = None
    max_turn_rate: float | None = None
    gravity: float = 9.81
    ground_height: float = 0.0
    height_fn: HeightFunction | None = None
    near_ground: float = 0.3
    radius: float = 0.3
    root_motion: bool = False
    plane_normals: np.ndarray = None    # (P, 3) unit
    plane_offsets: np.ndarray = None    # (P,)
    box_min: np.ndarray = None          # (Q, 3)
    box_max: np.ndarray = None          # (Q, 3)

    def __post_init__(self):
        def arr(value, shape):
            a = np.zeros(shape) if value is None else np.asarray(value, dtype=np.float64).reshape(shape)
            a.flags.writeable = False
            return a
        normals = arr(self.plane_normals, (-1, 3)) if self.plane_normals is not None else np.zeros((0, 3))
        norm = np.linalg.norm(normals, axis=1, keepdims=True)
        if np.any(norm == 0):
            raise ValueError("a wall plane needs a non-zero normal")
        normals = normals / np.where(norm > 0, norm, 1.0)
        normals.flags.writeable = False
        object.__setattr__(self, "plane_normals", normals)
        object.__setattr__(self, "plane_offsets", arr(self.plane_offsets, (-1,)) if self.plane_offsets is not None
                           else arr(None, (0,)))
        object.__setattr__(self, "box_min", arr(self.box_min, (-1, 3)) if self.box_min is not None else arr(None, (0, 3)))
        object.__setattr__(self, "box_max", arr(self.box_max, (-1, 3)) if self.box_max is not None else arr(None, (0, 3)))
        if self.plane_offsets.shape[0] != self.plane_normals.shape[0]:
            raise ValueError("one offset per wall plane")
        if self.box_min.shape != self.box_max.shape:
            raise ValueError("one min and one max per box")

    @classmethod
    def from_spec(cls, spec, height_fn: HeightFunction | None = None) -> "MoverConfig":
        """From the document's mover spec (`graphrt.document.models.MoverSpec` or the
        same keys in a dict): walls ``{plane: {normal, offset}}`` and ``{box: {min, max}}``."""
        normals, offsets, lo, hi = [], [], [], []
        for wall in _get(spec, "walls", []) or []:
            plane, box = _get(wall, "plane"), _get(wall, "box")
            if plane is not None:
                normals.append(list(_get(plane, "normal")))
                offsets.append(float(_get(plane, "offset", 0.0)))
            elif box is not None:
                lo.append(list(_get(box, "min")))
                hi.append(list(_get(box, "max")))
        ground = _get(spec, "ground")
        return cls(acceleration=_get(spec, "acceleration"), deceleration=_get(spec, "deceleration"),
                   max_turn_rate=_get(spec, "max_turn_rate"), gravity=float(_get(spec, "gravity", 9.81)),
                   ground_height=float(_get(ground, "height", 0.0)), height_fn=height_fn,
                   near_ground=float(_get(spec, "near_ground", 0.3)), radius=float(_get(spec, "radius", 0.3)),
                   root_motion=bool(_get(spec, "root_motion", False)),
                   plane_normals=np.array(normals, dtype=np.float64).reshape(-1, 3),
                   plane_offsets=np.array(offsets, dtype=np.float64),
                   box_min=np.array(lo, dtype=np.float64).reshape(-1, 3),
                   box_max=np.array(hi, dtype=np.float64).reshape(-1, 3))

    @property
    def has_walls(self) -> bool:
        return self.plane_normals.shape[0] > 0 or self.box_min.shape[0] > 0

    def ground(self, x: np.ndarray, z: np.ndarray) -> np.ndarray:
        """(B,) ground heights under (x, z)."""
        if self.height_fn is None:
            return np.full(np.shape(x), self.ground_height)
        return np.asarray(self.height_fn(x, z), dtype=np.float64).reshape(np.shape(x))


@dataclass(frozen=True, eq=False)
class MoverState:
    """(B, …) arrays of the mover (see the module docstring)."""

    position: np.ndarray            # (B, 3)
    yaw: np.ndarray                 # (B,)
    vertical_velocity: np.ndarray   # (B,)
    speed: np.ndarray               # (B,)
    turn_rate: np.ndarray           # (B,)
    grounded: np.ndarray            # (B,) bool
    near_armed: np.ndarray          # (B,) bool
    touching: np.ndarray            # (B,) bool

    @classmethod
    def initial(cls, batch: int, config: MoverConfig | None = None, position=None, yaw=0.0) -> "MoverState":
        """Movers at `position` ((3,) or (B, 3); default the origin) facing `yaw`. A mover
        at or below the ground starts grounded on it."""
        config = config or MoverConfig()
        pos = np.zeros((batch, 3)) if position is None else np.broadcast_to(
            np.asarray(position, dtype=np.float64), (batch, 3)).copy()
        h = config.ground(pos[:, 0], pos[:, 2])
        grounded = pos[:, 1] <= h
        pos[:, 1] = np.where(grounded, h, pos[:, 1])
        armed = (pos[:, 1] - h) >= config.near_ground
        yaw_a = np.broadcast_to(np.asarray(yaw, dtype=np.float64), (batch,)).copy()
        z = np.zeros(batch)
        return cls(pos, yaw_a, z.copy(), z.copy(), z.copy(), grounded, armed, np.zeros(batch, dtype=bool))

    @property
    def batch(self) -> int:
        return int(self.yaw.shape[0])

    def take(self, index) -> "MoverState":
        return MoverState(*(getattr(self, f)[index] for f in _FIELDS))

    def copy(self) -> "MoverState":
        return MoverState(*(getattr(self, f).copy() for f in _FIELDS))


_FIELDS = ("position", "yaw", "vertical_velocity", "speed", "turn_rate", "grounded", "near_armed", "touching")


@dataclass(frozen=True, eq=False)
class MoverEvents:
    """(B,) booleans: which instances send NEAR_GROUND / HIT_WALL (delivered next update)."""

    near_ground: np.ndarray
    hit_wall: np.ndarray


def forward(yaw: np.ndarray) -> np.ndarray:
    """(B, 3) forward directions ``(sin ψ, 0, cos ψ)``."""
    yaw = np.asarray(yaw, dtype=np.float64)
    out = np.zeros(yaw.shape + (3,))
    out[..., 0] = np.sin(yaw)
    out[..., 2] = np.cos(yaw)
    return out


def matrices(state: MoverState, out: np.ndarray | None = None, dtype=np.float64) -> np.ndarray:
    """(B, 4, 4) mover matrices ``T(position) · R_y(yaw)`` (column vectors)."""
    b = state.batch
    if out is None:
        out = np.zeros((b, 4, 4), dtype=dtype)
    else:
        out[...] = 0.0
    c, s = np.cos(state.yaw), np.sin(state.yaw)
    out[:, 0, 0] = c
    out[:, 0, 2] = s
    out[:, 2, 0] = -s
    out[:, 2, 2] = c
    out[:, 1, 1] = 1.0
    out[:, :3, 3] = state.position
    out[:, 3, 3] = 1.0
    return out


def _vec(x, batch: int, default: float = 0.0) -> np.ndarray:
    if x is None:
        return np.full(batch, default)
    a = np.asarray(x, dtype=np.float64)
    return np.full(batch, float(a)) if a.ndim == 0 else a.reshape(batch)


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x)/x, by its series near 0. When every x is on one side of the threshold
    only that side's formula runs (what the np.where of both would pick)."""
    small = np.abs(x) < 1e-4
    k = np.count_nonzero(small)
    if k == 0:
        return np.sin(x) / x
    if k == small.size:
        return 1.0 - x * x / 6.0
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 6.0, np.sin(safe) / safe)


def _speed_profile(config: MoverConfig, v0: np.ndarray, target: np.ndarray, dt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(new speed, distance travelled) moving v0 towards target under the limits."""
    if (target == v0).all():      # cruising: no change, the general formula gives exactly this
        return v0.copy(), v0 * dt
    delta = target - v0
    speeding_up = ((v0 >= 0) & (delta > 0)) | ((v0 <= 0) & (delta < 0))
    acc = np.inf if config.acceleration is None else float(config.acceleration)
    dec = np.inf if config.deceleration is None else float(config.deceleration)
    limit = np.where(speeding_up, acc, dec)
    if 0.0 < acc < np.inf and 0.0 < dec < np.inf:
        # Both limits finite and positive (the usual mover): the np.where guards and the
        # errstate below pick what these lines compute, at a third of the calls.
        max_change = limit * dt
        change = _clip(delta, -max_change, max_change)
        v1 = v0 + change
        ramp = np.minimum(np.abs(change) / limit, dt)
        return v1, 0.5 * (v0 + v1) * ramp + v1 * (dt - ramp)
    finite = np.isfinite(limit)
    max_change = np.where(finite, np.where(finite, limit, 0.0) * dt, np.inf)
    change = _clip(delta, -max_change, max_change)
    v1 = v0 + change
    with np.errstate(invalid="ignore", divide="ignore"):
        ramp = np.where(finite & (limit > 0), np.abs(change) / limit, 0.0)   # time spent changing
    ramp = np.minimum(ramp, dt)
    distance = 0.5 * (v0 + v1) * ramp + v1 * (dt - ramp)
    return v1, distance


def step(config: MoverConfig, state: MoverState, dt, *, speed=None, turn_rate=None, root_delta=None,
         launch=None) -> tuple[MoverState, MoverEvents]:
    """One update of the movers (pure: `state` is not modified; the new state may share
    the arrays of fields that did not change, so treat both as read-only).

    `dt`: the update's length (scalar or (B,)). `speed`, `turn_rate`: target forward speed
    (m/s) and turn rate (rad/s) per instance (None: 0). `root_delta`: (B, 6) blended
    mover-channel deltas ``tx ty tz rx ry rz`` of the update (None: none). `launch`:
    (B,) upward speeds (m/s), NaN where no launch happens; a scalar launches every
    instance. A launch applies at the start of the update.
    """
    b = state.batch
    # A scalar dt stays a Python float: broadcasting it gives the same products as a
    # (B,) array of it, one np.full fewer.
    dt_v = float(dt) if np.ndim(dt) == 0 else _vec(dt, b)
    target = _vec(speed, b)
    omega = _vec(turn_rate, b)
    if config.max_turn_rate is not None:
        omega = _clip(omega, -config.max_turn_rate, config.max_turn_rate)
    elif turn_rate is not None:
        omega = omega.copy()      # stored in the new state: never the caller's array
    v1, dist = _speed_profile(config, state.speed, target, dt_v)

    yaw0 = state.yaw
    turn = omega * dt_v
    mid = yaw0 + 0.5 * turn
    chord = dist * _sinc(0.5 * turn)
    pos = state.position.copy()
    pos[:, 0] += chord * np.sin(mid)
    pos[:, 2] += chord * np.cos(mid)
    yaw = yaw0 + turn
    if root_delta is not None:
        rd = np.asarray(root_delta, dtype=np.float64).reshape(b, 6)
        c, s = np.cos(yaw0), np.sin(yaw0)
        pos[:, 0] += c * rd[:, 0] + s * rd[:, 2]
        pos[:, 2] += -s * rd[:, 0] + c * rd[:, 2]
        pos[:, 1] += rd[:, 1]
        yaw = yaw + rd[:, 4]

    # Vertical: launch, gravity, ground. (Arrays are replaced, never written into.)
    vy = state.vertical_velocity
    grounded = state.grounded
    armed = state.near_armed
    if launch is not None:
        la = np.broadcast_to(np.asarray(launch, dtype=np.float64), (b,))
        go = ~np.isnan(la)
        if go.any():
            vy = np.where(go, la, vy)
            grounded = grounded & ~go
            armed = armed | go
    g = float(config.gravity)
    flying = np.count_nonzero(grounded) < b
    if flying:
        air = ~grounded
        pos[:, 1] += np.where(air, vy * dt_v - 0.5 * g * dt_v * dt_v, 0.0)
        vy = np.where(air, vy - g * dt_v, vy)

    if config.has_walls:
        pos, touching = _walls(config, state.position, pos)
        hit = touching & ~state.touching
    else:
        touching = hit = np.zeros(b, dtype=bool)

    if not flying and config.height_fn is None:
        # Everyone stays on flat ground: what the general case below computes, with the
        # height above the ground exactly 0.
        pos[:, 1] = config.ground_height
        if 0.0 >= config.near_ground:
            armed = np.ones(b, dtype=bool)
        new = MoverState(pos, yaw, np.zeros(b), v1, omega, grounded, armed, touching)
        return new, MoverEvents(np.zeros(b, dtype=bool), hit)

    air = ~grounded
    h = config.ground(pos[:, 0], pos[:, 2])
    # Land when at or below the ground and not rising; a rising mover below the ground
    # (launched on a slope) is lifted onto it and keeps flying.
    landing = air & (pos[:, 1] <= h) & (vy <= 0)
    descending = air & (vy < 0)
    stick = grounded | landing
    pos[:, 1] = np.where(stick | (pos[:, 1] < h), h, pos[:, 1])
    height = pos[:, 1] - h
    near = armed & descending & (height < config.near_ground)
    armed = (armed & ~near) | (height >= config.near_ground)
    vy = np.where(stick, 0.0, vy)

    new = MoverState(pos, yaw, vy, v1, omega, stick, armed, touching)
    return new, MoverEvents(near, hit)


def _walls(config: MoverConfig, old: np.ndarray, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Push positions out of the walls (two passes for corners); contact flags.

    Planes are handled all at once ((B, P) gaps); boxes test (B, Q) containment at once
    and resolve only the boxes someone entered."""
    r = config.radius
    normals = config.plane_normals
    limits = config.plane_offsets + r
    lo = config.box_min - np.array([r, 0.0, r])
    hi = config.box_max + np.array([r, 0.0, r])
    # Contact (within _TOUCH) contains penetration: when nothing touches, nothing moves.
    touching = _touching(pos, normals, limits, lo, hi)
    if not touching.any():
        return pos, touching
    pos = pos.copy()
    for _ in range(2):
        changed = False
        if normals.shape[0]:
            gap = pos @ normals.T - limits                    # (B, P); < 0: inside a wall
            if (gap < 0).any():
                pos -= np.minimum(gap, 0.0) @ normals
                changed = True
        if lo.shape[0]:
            inside = _in_boxes(pos, lo, hi, 0.0)
            if inside.any():
                for q in np.flatnonzero(inside.any(axis=0)):
                    _push_out_of_box(pos, old, inside[:, q], lo[q], hi[q])
                changed = True
        if not changed:
            break
    return pos, _touching(pos, normals, limits, lo, hi)


def _touching(pos: np.ndarray, normals: np.ndarray, limits: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(B,) within _TOUCH of a wall plane or a grown box (or inside one)."""
    touching = np.zeros(pos.shape[0], dtype=bool)
    if normals.shape[0]:
        touching |= ((pos @ normals.T - limits) <= _TOUCH).any(axis=1)
    if lo.shape[0]:
        touching |= _in_boxes(pos, lo, hi, _TOUCH).any(axis=1)
    return touching


def _in_boxes(pos: np.ndarray, lo: np.ndarray, hi: np.ndarray, grow: float) -> np.ndarray:
    """(B, Q): inside the (radius-grown) boxes, open in x and z (closed by `grow` > 0),
    with the feet between the box's bottom and top."""
    x, y, z = pos[:, 0:1], pos[:, 1:2], pos[:, 2:3]
    if grow > 0:
        inside = (x >= lo[:, 0] - grow) & (x <= hi[:, 0] + grow) & (z >= lo[:, 2] - grow) & (z <= hi[:, 2] + grow)
    else:
        inside = (x > lo[:, 0]) & (x < hi[:, 0]) & (z > lo[:, 2]) & (z < hi[:, 2])
    return inside & (y >= lo[:, 1] - _TOUCH) & (y < hi[:, 1])


def _push_out_of_box(pos: np.ndarray, old: np.ndarray, rows: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> None:
    """Move the `rows` inside one grown box out through the face they came in by (the
    shallowest face when they were already inside)."""
    idx = np.flatnonzero(rows)
    p, o = pos[idx], old[idx]
    x0, x1, z0, z1 = lo[0], hi[0], lo[2], hi[2]
    depth = np.stack([p[:, 0] - x0, x1 - p[:, 0], p[:, 2] - z0, z1 - p[:, 2]], axis=1)
    came = np.stack([o[:, 0] <= x0, o[:, 0] >= x1, o[:, 2] <= z0, o[:, 2] >= z1], axis=1)
    face = np.argmin(np.where(came, depth, depth + 1e9), axis=1)      # faces crossed this update first
    p[face == 0, 0] = x0
    p[face == 1, 0] = x1
    p[face == 2, 2] = z0
    p[face == 3, 2] = z1
    pos[idx] = p
