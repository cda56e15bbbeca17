"""The mover's update as one compiled loop over instances (numba backend).

`graphrt.runtime.mover.step` is the reference: about 35 numpy calls per update, each on
(B,) arrays, so at small B the mover costs tens of microseconds of Python and numpy
dispatch (≈ 38 µs an update at B = 1) for a few hundred flops. This kernel does the
same arithmetic row by row in one call and also writes the (B, 4, 4) mover matrices.

It covers movers on the document's flat ground without walls — the usual crowd — with
speed limits, turn limits, root motion, launches and gravity; `covers(config)` says
whether a config is one (a height function or walls: the numpy reference runs).
`MoverKernel(config)` converts a config's constants once; `step_in_place` is the
one-off form.

Same operations in the same order as the reference, so every value is bit for bit the
reference's except those that go through `sin`/`cos` (numba calls the C library's,
numpy may use its own SIMD versions: they can differ in the last bit): the horizontal
position and the matrices' rotation part. Heights, vertical velocities, speeds, flags
and so NEAR_GROUND are exact, so machines see the same events on both backends.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from ..runtime.mover import MoverConfig, MoverState
from . import refresh_kernel_cache
from ._math import JIT

refresh_kernel_cache()      # before any kernel loads from numba's cache (see graphrt.fast)

__all__ = ["covers", "MoverKernel", "step_in_place"]

_INF = math.inf
_EMPTY1 = np.zeros(0)
_EMPTY2 = np.zeros((0, 6))


def covers(config: MoverConfig) -> bool:
    """True when the kernel computes `config`'s movers: flat ground, no walls."""
    return config.height_fn is None and not config.has_walls


def _limit(value) -> float:
    return _INF if value is None else float(value)


class MoverKernel:
    """The compiled step for one mover config (`covers(config)`), its constants
    converted once: an instance set builds one per config and calls `step` each update."""

    __slots__ = ("constants",)

    def __init__(self, config: MoverConfig):
        if not covers(config):
            raise ValueError("the compiled mover covers flat ground without walls only")
        self.constants = (_limit(config.acceleration), _limit(config.deceleration), _limit(config.max_turn_rate),
                          float(config.gravity), float(config.ground_height), float(config.near_ground))

    def step(self, state: MoverState | dict, dt: float, speed: np.ndarray, turn_rate: np.ndarray | None,
             root_delta: np.ndarray | None, launch: np.ndarray | None, near_ground: np.ndarray,
             matrices: np.ndarray) -> int:
        """`mover.step(config, state, dt, speed=…, turn_rate=…, root_delta=…, launch=…)`
        written into `state`'s own arrays (a `MoverState`, or a dict of its fields: the
        new state replaces the old one), the events' NEAR_GROUND flags into
        `near_ground` (B,) and the mover matrices into `matrices` (B, 4, 4, float32 or
        float64). No instance touches a wall here, so HIT_WALL never fires. Returns how
        many instances send NEAR_GROUND.

        `speed` (B,) target speeds; `turn_rate` (B,) float64 or None (0); `root_delta`
        (B, 6) float64 or None; `launch` (B,) float64 (NaN: no launch) or None."""
        f = state if isinstance(state, dict) else state.__dict__
        return _step_kernel(float(dt), np.ascontiguousarray(speed, dtype=np.float64),
                            _EMPTY1 if turn_rate is None else turn_rate, turn_rate is not None,
                            _EMPTY2 if root_delta is None else root_delta, root_delta is not None,
                            _EMPTY1 if launch is None else launch, launch is not None, *self.constants,
                            f["position"], f["yaw"], f["vertical_velocity"], f["speed"], f["turn_rate"],
                            f["grounded"], f["near_armed"], f["touching"], near_ground, matrices)


def step_in_place(config: MoverConfig, state: MoverState, dt: float, speed: np.ndarray,
                  turn_rate: np.ndarray | None, root_delta: np.ndarray | None, launch: np.ndarray | None,
                  near_ground: np.ndarray, matrices: np.ndarray) -> int:
    """`MoverKernel(config).step(state, …)` (see there), for one call."""
    return MoverKernel(config).step(state, dt, speed, turn_rate, root_delta, launch, near_ground, matrices)


@numba.njit(inline="always", **JIT)
def _clip(x, lo, hi):
    """np.clip of one value (NaN stays NaN, as numpy's minimum(maximum(x, lo), hi))."""
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


@numba.njit(**JIT)
def _step_kernel(dt, speed, turn, has_turn, root, has_root, launch, has_launch, acc, dec, max_turn,
                 gravity, ground, near_threshold, pos, yaw, vy, v, omega, grounded, armed, touching,
                 near_out, mats):
    b = yaw.shape[0]
    # `_speed_profile` returns v0 and v0·dt untouched when every row cruises (the general
    # formula then differs at most in the sign of a zero): decide it the same way.
    cruising = True
    for i in range(b):
        if not speed[i] == v[i]:
            cruising = False
            break
    half_g = 0.5 * gravity
    g_dt = gravity * dt
    any_launch = False
    if has_launch:
        for i in range(b):
            if not np.isnan(launch[i]):
                any_launch = True
                break
    # `step` integrates gravity only when some row is in the air (after the launches).
    flying = False
    for i in range(b):
        if not grounded[i] or (any_launch and not np.isnan(launch[i])):
            flying = True
            break
    hits = 0
    for i in range(b):
        v0 = v[i]
        target = speed[i]
        w = turn[i] if has_turn else 0.0
        w = _clip(w, -max_turn, max_turn)
        # speed profile
        if cruising:
            v1 = v0
            dist = v0 * dt
        else:
            delta = target - v0
            up = (v0 >= 0 and delta > 0) or (v0 <= 0 and delta < 0)
            limit = acc if up else dec
            finite = np.isfinite(limit)
            max_change = limit * dt if finite else _INF
            change = _clip(delta, -max_change, max_change)
            v1 = v0 + change
            ramp = abs(change) / limit if (finite and limit > 0) else 0.0
            ramp = min(ramp, dt) if not np.isnan(ramp) else ramp
            dist = 0.5 * (v0 + v1) * ramp + v1 * (dt - ramp)
        # the arc of the turn
        yaw0 = yaw[i]
        turn_i = w * dt
        mid = yaw0 + 0.5 * turn_i
        x = 0.5 * turn_i
        sinc = 1.0 - x * x / 6.0 if abs(x) < 1e-4 else math.sin(x) / x
        chord = dist * sinc
        px = pos[i, 0] + chord * math.sin(mid)
        py = pos[i, 1]
        pz = pos[i, 2] + chord * math.cos(mid)
        yaw1 = yaw0 + turn_i
        if has_root:
            c, s = math.cos(yaw0), math.sin(yaw0)
            px += c * root[i, 0] + s * root[i, 2]
            pz += -s * root[i, 0] + c * root[i, 2]
            py += root[i, 1]
            yaw1 = yaw1 + root[i, 4]
        # launch, gravity, flat ground
        vyi = vy[i]
        gr = grounded[i]
        ar = armed[i]
        if any_launch and not np.isnan(launch[i]):
            vyi = launch[i]
            gr = False
            ar = True
        if flying:
            if not gr:
                py += vyi * dt - half_g * dt * dt
                vyi = vyi - g_dt
            else:
                py += 0.0
        air = not gr
        landing = air and py <= ground and vyi <= 0
        descending = air and vyi < 0
        stick = gr or landing
        if stick or py < ground:
            py = ground
        height = py - ground
        near = ar and descending and height < near_threshold
        ar = (ar and not near) or height >= near_threshold
        if stick:
            vyi = 0.0
        near_out[i] = near
        if near:
            hits += 1
        pos[i, 0] = px
        pos[i, 1] = py
        pos[i, 2] = pz
        yaw[i] = yaw1
        vy[i] = vyi
        v[i] = v1
        omega[i] = w
        grounded[i] = stick
        armed[i] = ar
        touching[i] = False
        # the matrix T(position) · R_y(yaw)
        c1, s1 = math.cos(yaw1), math.sin(yaw1)
        m = mats[i]
        m[0, 0] = c1
        m[0, 1] = 0.0
        m[0, 2] = s1
        m[0, 3] = px
        m[1, 0] = 0.0
        m[1, 1] = 1.0
        m[1, 2] = 0.0
        m[1, 3] = py
        m[2, 0] = -s1
        m[2, 1] = 0.0
        m[2, 2] = c1
        m[2, 3] = pz
        m[3, 0] = 0.0
        m[3, 1] = 0.0
        m[3, 2] = 0.0
        m[3, 3] = 1.0
    return hits
