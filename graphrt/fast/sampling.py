"""Compiled sampling of one pack group: `graphrt.sampling`'s rules in one loop.

`graphrt.sampling._FloatGroup.sample_into` / `_QuatGroup.sample_into` are the numpy
reference: they find every time's segment, gather the segment's coefficients into
(T, g[, 4]) temporaries and combine them with whole-array operations. The kernels here
do the same arithmetic for one row (one time) at a time, tracks innermost, so nothing of
size T·g is ever gathered:

- `sample_float_group(group, t, block)` — `block` (T, g) of a `_FloatGroup`;
- `sample_quat_group(group, t, block)` — `block` (T, g, 4) of a `_QuatGroup`.

Both return True after writing every element of `block`, or False without touching it
when the case is not theirs (an unknown interpolation, a dtype that differs from the
group's tables, wrong shapes); the caller then runs the numpy reference.

Semantics kept exactly (see `graphrt.sampling.Segments.locate`): times clamped to the
key range; uniformly spaced keys found by ``int((t − t₀)·(1/step))`` plus the same
one-step correction (so at a key time the segment, hence the value, is the reference's);
other keys by a binary search with ``searchsorted(side="right") − 1`` semantics; STEP
holds key i and takes the last key at or after the last key time; a NaN time lands where
numpy's casts put it (segment 0 for uniform keys, the last segment otherwise).

Arithmetic: times, segment search and interpolation parameters are float64; the per-
element products run in the block's dtype (float32 poses cost float32 products). The
slerp weights use the group's precomputed angle tables with a polynomial sin/cos (see
`_sin_cos`) instead of the reference's tan identity; they agree to ~1e-15.
"""
from __future__ import annotations

import numba
import numpy as np

from ..clip import Interpolation

__all__ = ["sample_float_group", "sample_quat_group"]

_jit = numba.njit(cache=True, nogil=True, fastmath=False, boundscheck=False)

_CONSTANT, _STEP, _LINEAR, _CUBIC = 0, 1, 2, 3
_KINDS = {Interpolation.STEP: _STEP, Interpolation.LINEAR: _LINEAR, Interpolation.CUBICSPLINE: _CUBIC}
_PLAN_ATTR = "_fast_sampling_plan"


# ---------------------------------------------------------------------------------------
# Scalar helpers (inlined by LLVM)
# ---------------------------------------------------------------------------------------
@_jit
def _locate(tt: float, times: np.ndarray, inv_dt: np.ndarray, inv_step: float, uniform: bool):
    """Segment i in [0, K-2] and fraction u in [0, 1] of one time: `Segments.locate`."""
    kmax = times.shape[0] - 2
    lo = times[0]
    hi = times[kmax + 1]
    if tt != tt:
        # numpy: NaN cast to an index clips to 0; searchsorted sorts NaN last.
        return (0 if uniform else kmax), tt
    if tt < lo:
        tt = lo
    elif tt > hi:
        tt = hi
    if uniform:
        i = int((tt - lo) * inv_step)
        if i > kmax:
            i = kmax
        # Exact at key times: step back on an overshoot, forward when short.
        if tt < times[i]:
            i -= 1
        if tt >= times[i + 1] and i < kmax:
            i += 1
    else:
        a = 0
        b = kmax + 2
        while a < b:                      # first key time > tt
            m = (a + b) >> 1
            if times[m] <= tt:
                a = m + 1
            else:
                b = m
        i = a - 1
        if i > kmax:
            i = kmax
        elif i < 0:
            i = 0
    u = (tt - times[i]) * inv_dt[i]
    if u < 0.0:
        u = 0.0
    elif u > 1.0:
        u = 1.0
    return i, u


@_jit
def _step_key(tt: float, times: np.ndarray, inv_dt: np.ndarray, inv_step: float, uniform: bool) -> int:
    """`Segments.key_index`: the key a STEP track holds at one time."""
    i, _ = _locate(tt, times, inv_dt, inv_step, uniform)
    if tt >= times[times.shape[0] - 1]:
        i += 1
    return i


@_jit
def _sin_cos(x: float):
    """sin and cos of x in [0, π/2]: Taylor polynomials of the half angle (≤ π/4, where
    the series to h¹⁵ / h¹⁶ are within 1e-16) and the double-angle formulas. Plain
    multiply-adds, so the joint loop around it vectorises where libm calls would not."""
    h = 0.5 * x
    h2 = h * h
    s = h * (1.0 + h2 * (-1.0 / 6.0 + h2 * (1.0 / 120.0 + h2 * (-1.0 / 5040.0 + h2 * (
        1.0 / 362880.0 + h2 * (-1.0 / 39916800.0 + h2 * (
            1.0 / 6227020800.0 + h2 * (-1.0 / 1307674368000.0))))))))
    c = 1.0 + h2 * (-0.5 + h2 * (1.0 / 24.0 + h2 * (-1.0 / 720.0 + h2 * (1.0 / 40320.0 + h2 * (
        -1.0 / 3628800.0 + h2 * (1.0 / 479001600.0 + h2 * (
            -1.0 / 87178291200.0 + h2 * (1.0 / 20922789888000.0))))))))
    return 2.0 * s * c, c * c - s * s


# ---------------------------------------------------------------------------------------
# Float kernels: block (T, g)
# ---------------------------------------------------------------------------------------
@_jit
def _floats_constant(keys: np.ndarray, block: np.ndarray) -> None:
    for r in range(block.shape[0]):
        for j in range(block.shape[1]):
            block[r, j] = keys[0, j]


@_jit
def _floats_step(t, times, inv_dt, inv_step, uniform, keys, block) -> None:
    for r in range(block.shape[0]):
        k = _step_key(t[r], times, inv_dt, inv_step, uniform)
        for j in range(block.shape[1]):
            block[r, j] = keys[k, j]


@_jit
def _floats_linear(t, times, inv_dt, inv_step, uniform, table, block) -> None:
    """value = c0 + u·c1 with table (K-1, 2, g) = [v_k, v_{k+1} − v_k]."""
    h = np.empty(1, dtype=table.dtype)        # u in the table dtype, as the reference
    for r in range(block.shape[0]):
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        h[0] = u
        uu = h[0]
        for j in range(block.shape[1]):
            block[r, j] = table[i, 1, j] * uu + table[i, 0, j]


@_jit
def _floats_cubic(t, times, inv_dt, inv_step, uniform, table, block) -> None:
    """value = Σ h_c(u)·table[i, c] with the Hermite basis h (glTF CUBICSPLINE)."""
    h = np.empty(4, dtype=table.dtype)
    for r in range(block.shape[0]):
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        u2 = u * u
        u3 = u2 * u
        h[0] = 2.0 * u3 - 3.0 * u2 + 1.0
        h[1] = u3 - 2.0 * u2 + u
        h[2] = -2.0 * u3 + 3.0 * u2
        h[3] = u3 - u2
        h0, h1, h2, h3 = h[0], h[1], h[2], h[3]
        for j in range(block.shape[1]):
            block[r, j] = (table[i, 0, j] * h0 + table[i, 1, j] * h1
                           + table[i, 2, j] * h2 + table[i, 3, j] * h3)


# ---------------------------------------------------------------------------------------
# Quaternion kernels: block (T, g, 4)
# ---------------------------------------------------------------------------------------
@_jit
def _quats_constant(keys: np.ndarray, block: np.ndarray) -> None:
    for r in range(block.shape[0]):
        for j in range(block.shape[1]):
            for c in range(4):
                block[r, j, c] = keys[0, j, c]


@_jit
def _quats_step(t, times, inv_dt, inv_step, uniform, keys, block) -> None:
    for r in range(block.shape[0]):
        k = _step_key(t[r], times, inv_dt, inv_step, uniform)
        for j in range(block.shape[1]):
            for c in range(4):
                block[r, j, c] = keys[k, j, c]


@_jit
def _quats_linear(t, times, inv_dt, inv_step, uniform, angles, inv_sin, cot, q0, q1, block) -> None:
    """Slerp the short way: w0·q0 + w1·q1, w1 = sin(uθ)/sin θ, w0 = cos(uθ) − cot θ·sin(uθ).

    The weights of one row go to two g-long scratch arrays first (a vectorisable loop of
    polynomials), then a second loop combines the keys: two simple loops beat one fused.
    """
    g = block.shape[1]
    w0 = np.empty(g, dtype=q0.dtype)
    w1 = np.empty(g, dtype=q0.dtype)
    for r in range(block.shape[0]):
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        for j in range(g):
            s, c = _sin_cos(u * angles[i, j])
            w1[j] = inv_sin[i, j] * s
            w0[j] = c - cot[i, j] * s
        for j in range(g):
            a = w0[j]
            b = w1[j]
            for k in range(4):
                block[r, j, k] = a * q0[i, j, k] + b * q1[i, j, k]


@_jit
def _quats_cubic(t, times, inv_dt, inv_step, uniform, v0, b0, v1, a1, block) -> None:
    """Hermite curve of the stored (unnormalised) keys and tangents, then normalised."""
    h = np.empty(4, dtype=v0.dtype)
    for r in range(block.shape[0]):
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        u2 = u * u
        u3 = u2 * u
        h[0] = 2.0 * u3 - 3.0 * u2 + 1.0
        h[1] = u3 - 2.0 * u2 + u
        h[2] = -2.0 * u3 + 3.0 * u2
        h[3] = u3 - u2
        h0, h1, h2, h3 = h[0], h[1], h[2], h[3]
        for j in range(block.shape[1]):
            qw = v0[i, j, 0] * h0 + b0[i, j, 0] * h1 + v1[i, j, 0] * h2 + a1[i, j, 0] * h3
            qx = v0[i, j, 1] * h0 + b0[i, j, 1] * h1 + v1[i, j, 1] * h2 + a1[i, j, 1] * h3
            qy = v0[i, j, 2] * h0 + b0[i, j, 2] * h1 + v1[i, j, 2] * h2 + a1[i, j, 2] * h3
            qz = v0[i, j, 3] * h0 + b0[i, j, 3] * h1 + v1[i, j, 3] * h2 + a1[i, j, 3] * h3
            norm = np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
            block[r, j, 0] = qw / norm
            block[r, j, 1] = qx / norm
            block[r, j, 2] = qy / norm
            block[r, j, 3] = qz / norm


# ---------------------------------------------------------------------------------------
# Python side: per-group plan (cached on the group) and the two entry points
# ---------------------------------------------------------------------------------------
def _plan(group) -> tuple | None:
    """(kind, inv_step, uniform) of a group, computed once and kept on it; None when the
    group is not one the kernels handle."""
    plan = group.__dict__.get(_PLAN_ATTR)
    if plan is None:
        plan = _build_plan(group)
        object.__setattr__(group, _PLAN_ATTR, plan)   # frozen dataclass: a private cache
    return plan or None


def _build_plan(group) -> tuple:
    keys = group.keys
    if keys.dtype not in (np.float64, np.float32):
        return ()
    if keys.shape[0] == 1:
        return (_CONSTANT, 0.0, False)
    kind = _KINDS.get(Interpolation(group.interpolation))
    if kind is None:
        return ()
    step = group.segments.uniform_step
    # The same float64 reciprocal as Segments.locate, so the index guess is the same.
    return (kind, (1.0 / step) if step else 0.0, bool(step))


def _fits(t: np.ndarray, block: np.ndarray, shape: tuple, dtype: np.dtype) -> bool:
    return (isinstance(t, np.ndarray) and isinstance(block, np.ndarray) and t.ndim == 1
            and t.dtype == np.float64 and block.dtype == dtype and block.shape == (t.shape[0],) + shape
            and block.flags.writeable)


def sample_float_group(group, t: np.ndarray, block: np.ndarray) -> bool:
    """`group.sample_into(t, block, ws)` of a `_FloatGroup` compiled: True when done,
    False (block untouched) when this case is left to numpy."""
    plan = _plan(group)
    keys = group.keys
    if plan is None or not _fits(t, block, keys.shape[1:], keys.dtype):
        return False
    kind, inv_step, uniform = plan
    seg = group.segments
    if kind == _CONSTANT:
        _floats_constant(keys, block)
    elif kind == _STEP:
        _floats_step(t, seg.times, seg.inv_dt, inv_step, uniform, keys, block)
    elif kind == _LINEAR:
        _floats_linear(t, seg.times, seg.inv_dt, inv_step, uniform, group.table, block)
    else:
        _floats_cubic(t, seg.times, seg.inv_dt, inv_step, uniform, group.table, block)
    return True


def sample_quat_group(group, t: np.ndarray, block: np.ndarray) -> bool:
    """`group.sample_into(t, block, ws)` of a `_QuatGroup` compiled: True when done,
    False (block untouched) when this case is left to numpy."""
    plan = _plan(group)
    keys = group.keys
    if plan is None or not _fits(t, block, keys.shape[1:], keys.dtype):
        return False
    kind, inv_step, uniform = plan
    seg = group.segments
    if kind == _CONSTANT:
        _quats_constant(keys, block)
    elif kind == _STEP:
        _quats_step(t, seg.times, seg.inv_dt, inv_step, uniform, keys, block)
    elif kind == _LINEAR:
        _quats_linear(t, seg.times, seg.inv_dt, inv_step, uniform, group.angles, group.inv_sin, group.cot,
                      group.tables[0], group.tables[1], block)
    else:
        v0, b0, v1, a1 = group.tables
        _quats_cubic(t, seg.times, seg.inv_dt, inv_step, uniform, v0, b0, v1, a1, block)
    return True
