"""Compiled sampling of one pack group: `graphrt.sampling`'s rules in one loop.

`graphrt.sampling._FloatGroup.sample_into` / `_QuatGroup.sample_into` are the numpy
reference: they find every time's segment, gather the segment's coefficients into
(T, g[, 4]) temporaries and combine them with whole-array operations. The kernels here
do the same arithmetic for one row (one time) at a time, tracks innermost, so nothing of
size T·g is ever gathered:

- `sample_float_group(group, t, block, *, rows=None)` — `block` (T, g) of a `_FloatGroup`;
- `sample_quat_group(group, t, block, *, rows=None)` — `block` (T, g, 4) of a `_QuatGroup`.

`block` may have any strides (component-major views of (4, B, N) buffers included).
With `rows` (T,) intp the value at t[r] goes to block[rows[r]] and other rows are left
alone (a pruned player writing into a full-batch buffer). Both return True after
writing, or False without touching `block` when the case is not theirs (a dtype that
differs from the group's tables, wrong shapes, rows out of range, an unknown
interpolation); the caller then runs the numpy reference.

Semantics kept exactly (see `graphrt.sampling.Segments.locate`): times clamped to the
key range; uniformly spaced keys found by ``int((t − t₀)·(1/step))`` plus the same
one-step correction (so at a key time the segment, hence the value, is the reference's);
other keys by a binary search with ``searchsorted(side="right") − 1`` semantics; STEP
holds key i on [t_i, t_{i+1}) and the last key from the last key time on; a NaN time
lands where numpy's casts put it (segment 0 for uniform keys, the last one otherwise).

Arithmetic: times, segment search and interpolation parameters are float64; the per-
element products run in the block's dtype (float32 poses cost float32 products). The
slerp weights use the group's precomputed angle tables with a polynomial sin/cos
(`_sin_cos`, in the tables' precision) instead of the reference's tan identity: they
agree within ~1e-15 in float64 and ~3e-7 in float32.
"""
from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numba.extending import overload

from ..clip import Interpolation
from . import refresh_kernel_cache

refresh_kernel_cache()      # before any kernel loads from numba's cache (see graphrt.fast)

__all__ = ["sample_float_group", "sample_quat_group"]

_jit = numba.njit(cache=True, nogil=True, fastmath=False, boundscheck=False)

_CONSTANT, _STEP, _LINEAR, _CUBIC = 0, 1, 2, 3
_KINDS = {Interpolation.STEP: _STEP, Interpolation.LINEAR: _LINEAR, Interpolation.CUBICSPLINE: _CUBIC}
_PLAN_ATTR = "_fast_sampling_plan"
_CM_ATTR = "_fast_sampling_component_major"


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
def _sin_cos64(x: float):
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


# float32 coefficients (typed globals keep the arithmetic in float32): the series to h⁹ /
# h¹⁰ are within 2e-9 on [0, π/4], far below float32's 6e-8 resolution.
_F32 = np.float32
_S3, _S5, _S7, _S9 = _F32(-1 / 6), _F32(1 / 120), _F32(-1 / 5040), _F32(1 / 362880)
_C2, _C4, _C6, _C8, _C10 = _F32(-1 / 2), _F32(1 / 24), _F32(-1 / 720), _F32(1 / 40320), _F32(-1 / 3628800)
_ONE32, _HALF32, _TWO32 = _F32(1), _F32(0.5), _F32(2)


@_jit
def _sin_cos32(x):
    """`_sin_cos64` in float32 arithmetic (twice the lanes per vector instruction)."""
    h = _HALF32 * x
    h2 = h * h
    s = h * (_ONE32 + h2 * (_S3 + h2 * (_S5 + h2 * (_S7 + h2 * _S9))))
    c = _ONE32 + h2 * (_C2 + h2 * (_C4 + h2 * (_C6 + h2 * (_C8 + h2 * _C10))))
    return _TWO32 * s * c, c * c - s * s


def _sin_cos(x):
    """sin and cos of x in [0, π/2] in x's precision (compiled code only)."""
    raise NotImplementedError("compiled code only")


@overload(_sin_cos, jit_options={"nogil": True, "fastmath": False, "boundscheck": False})
def _sin_cos_typed(x):
    if isinstance(x, numba.types.Float) and x.bitwidth == 32:
        return lambda x: _sin_cos32(x)
    return lambda x: _sin_cos64(x)


@_jit
def _rows_fit(n: int, rows: np.ndarray, mapped: bool, rows_out: int) -> bool:
    """With `mapped`, whether rows (n,) are all output rows in [0, rows_out)."""
    if mapped:
        if rows.shape[0] != n:
            return False
        for r in range(n):
            if rows[r] < 0 or rows[r] >= rows_out:
                return False
    return True


# ---------------------------------------------------------------------------------------
# Float kernels: block (T, g)
# ---------------------------------------------------------------------------------------
@_jit
def _floats_constant(t, rows, mapped, keys, block) -> bool:
    """Also quaternion keys seen as (1, 4g) into a (T, 4g) block."""
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block.shape[0]):
        return False
    for r in range(n):
        o = rows[r] if mapped else r
        for j in range(block.shape[1]):
            block[o, j] = keys[0, j]
    return True


@_jit
def _floats_step(t, rows, mapped, times, inv_dt, inv_step, uniform, keys, block) -> bool:
    """Also quaternion keys seen as (K, 4g) into a (T, 4g) block."""
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block.shape[0]):
        return False
    for r in range(n):
        o = rows[r] if mapped else r
        k = _step_key(t[r], times, inv_dt, inv_step, uniform)
        for j in range(block.shape[1]):
            block[o, j] = keys[k, j]
    return True


@_jit
def _floats_linear(t, rows, mapped, times, inv_dt, inv_step, uniform, table, block) -> bool:
    """value = c0 + u·c1 with table (K-1, 2, g) = [v_k, v_{k+1} − v_k]."""
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block.shape[0]):
        return False
    h = np.empty(1, dtype=table.dtype)        # u in the table dtype, as the reference
    for r in range(n):
        o = rows[r] if mapped else r
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        h[0] = u
        uu = h[0]
        for j in range(block.shape[1]):
            block[o, j] = table[i, 1, j] * uu + table[i, 0, j]
    return True


@_jit
def _hermite(h: np.ndarray, u: float) -> None:
    """The four Hermite basis values of u into h (cast to h's dtype)."""
    u2 = u * u
    u3 = u2 * u
    h[0] = 2.0 * u3 - 3.0 * u2 + 1.0
    h[1] = u3 - 2.0 * u2 + u
    h[2] = -2.0 * u3 + 3.0 * u2
    h[3] = u3 - u2


@_jit
def _floats_cubic(t, rows, mapped, times, inv_dt, inv_step, uniform, table, block) -> bool:
    """value = Σ h_c(u)·table[i, c] with the Hermite basis h (glTF CUBICSPLINE)."""
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block.shape[0]):
        return False
    h = np.empty(4, dtype=table.dtype)
    for r in range(n):
        o = rows[r] if mapped else r
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        _hermite(h, u)
        h0, h1, h2, h3 = h[0], h[1], h[2], h[3]
        for j in range(block.shape[1]):
            block[o, j] = (table[i, 0, j] * h0 + table[i, 1, j] * h1
                           + table[i, 2, j] * h2 + table[i, 3, j] * h3)
    return True


# ---------------------------------------------------------------------------------------
# Quaternion kernels: block (T, g, 4) of any strides
# ---------------------------------------------------------------------------------------
@_jit
def _quats_constant(t, rows, mapped, keys, block) -> bool:
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block.shape[0]):
        return False
    for r in range(n):
        o = rows[r] if mapped else r
        for j in range(block.shape[1]):
            for c in range(4):
                block[o, j, c] = keys[0, j, c]
    return True


@_jit
def _quats_step(t, rows, mapped, times, inv_dt, inv_step, uniform, keys, block) -> bool:
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block.shape[0]):
        return False
    for r in range(n):
        o = rows[r] if mapped else r
        k = _step_key(t[r], times, inv_dt, inv_step, uniform)
        for j in range(block.shape[1]):
            for c in range(4):
                block[o, j, c] = keys[k, j, c]
    return True


@_jit
def _quats_linear(t, rows, mapped, times, inv_dt, inv_step, uniform, angles, inv_sin, cot, q0, q1,
                  block) -> bool:
    """Slerp the short way: w0·q0 + w1·q1, w1 = sin(uθ)/sin θ, w0 = cos(uθ) − cot θ·sin(uθ).

    The weights of one row go to two g-long scratch arrays first (a vectorisable loop of
    polynomials), then a second loop combines the keys: two simple loops beat one fused.
    """
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block.shape[0]):
        return False
    g = block.shape[1]
    w0 = np.empty(g, dtype=q0.dtype)
    w1 = np.empty(g, dtype=q0.dtype)
    for r in range(n):
        o = rows[r] if mapped else r
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        w0[0] = u
        uu = w0[0]                     # u in the tables' dtype: the weights' precision
        for j in range(g):
            s, c = _sin_cos(uu * angles[i, j])
            w1[j] = inv_sin[i, j] * s
            w0[j] = c - cot[i, j] * s
        for j in range(g):
            a = w0[j]
            b = w1[j]
            for k in range(4):
                block[o, j, k] = a * q0[i, j, k] + b * q1[i, j, k]
    return True


@_jit
def _quats_cubic(t, rows, mapped, times, inv_dt, inv_step, uniform, v0, b0, v1, a1, block) -> bool:
    """Hermite curve of the stored (unnormalised) keys and tangents, then normalised.

    Tables are the (K-1, 4, g) component-major copies: the curve of one row goes to a
    (4, g) scratch in unit-stride (vectorised) loops, then out to the (T, g, 4) block.
    """
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block.shape[0]):
        return False
    g = block.shape[1]
    h = np.empty(5, dtype=v0.dtype)
    h[4] = 1.0
    one = h[4]                             # 1 in the tables' dtype
    q = np.empty((4, g), dtype=v0.dtype)
    inv = np.empty(g, dtype=v0.dtype)
    for r in range(n):
        o = rows[r] if mapped else r
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        _hermite(h, u)
        h0, h1, h2, h3 = h[0], h[1], h[2], h[3]
        for k in range(4):
            for j in range(g):
                q[k, j] = v0[i, k, j] * h0 + b0[i, k, j] * h1 + v1[i, k, j] * h2 + a1[i, k, j] * h3
        for j in range(g):
            # np.divide: 1/0 = inf (so 0·inf = NaN, as numpy's 0/0) where `/` would raise
            inv[j] = np.divide(one, np.sqrt(q[0, j] * q[0, j] + q[1, j] * q[1, j]
                                            + q[2, j] * q[2, j] + q[3, j] * q[3, j]))
        for j in range(g):
            a = inv[j]
            block[o, j, 0] = q[0, j] * a
            block[o, j, 1] = q[1, j] * a
            block[o, j, 2] = q[2, j] * a
            block[o, j, 3] = q[3, j] * a
    return True


# ---------------------------------------------------------------------------------------
# Component-major quaternion kernels: block seen as (4, T, g) C-contiguous
# ---------------------------------------------------------------------------------------
# The runtime's poses keep quaternions as (4, B, N) buffers; written component by
# component with tables in the same (…, 4, g) order, the joint loop is unit-stride on
# both sides and vectorises (float32 gains the most: 2.5× over the (T, g, 4) loop).
@_jit
def _cm_constant(t, rows, mapped, keys_t, block_t) -> bool:
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block_t.shape[1]):
        return False
    for r in range(n):
        o = rows[r] if mapped else r
        for c in range(4):
            for j in range(block_t.shape[2]):
                block_t[c, o, j] = keys_t[0, c, j]
    return True


@_jit
def _cm_step(t, rows, mapped, times, inv_dt, inv_step, uniform, keys_t, block_t) -> bool:
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block_t.shape[1]):
        return False
    for r in range(n):
        o = rows[r] if mapped else r
        k = _step_key(t[r], times, inv_dt, inv_step, uniform)
        for c in range(4):
            for j in range(block_t.shape[2]):
                block_t[c, o, j] = keys_t[k, c, j]
    return True


@_jit
def _cm_linear(t, rows, mapped, times, inv_dt, inv_step, uniform, angles, inv_sin, cot, q0_t, q1_t,
               block_t) -> bool:
    """`_quats_linear` with (K-1, 4, g) key tables into a (4, T, g) block."""
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block_t.shape[1]):
        return False
    g = block_t.shape[2]
    w0 = np.empty(g, dtype=q0_t.dtype)
    w1 = np.empty(g, dtype=q0_t.dtype)
    for r in range(n):
        o = rows[r] if mapped else r
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        w0[0] = u
        uu = w0[0]
        for j in range(g):
            s, c = _sin_cos(uu * angles[i, j])
            w1[j] = inv_sin[i, j] * s
            w0[j] = c - cot[i, j] * s
        for k in range(4):
            for j in range(g):
                block_t[k, o, j] = w0[j] * q0_t[i, k, j] + w1[j] * q1_t[i, k, j]
    return True


@_jit
def _cm_cubic(t, rows, mapped, times, inv_dt, inv_step, uniform, v0, b0, v1, a1, block_t) -> bool:
    """`_quats_cubic` with (K-1, 4, g) tables into a (4, T, g) block."""
    n = t.shape[0]
    if not _rows_fit(n, rows, mapped, block_t.shape[1]):
        return False
    h = np.empty(5, dtype=v0.dtype)
    h[4] = 1.0
    one = h[4]
    for r in range(n):
        o = rows[r] if mapped else r
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        _hermite(h, u)
        h0, h1, h2, h3 = h[0], h[1], h[2], h[3]
        for j in range(block_t.shape[2]):
            qw = v0[i, 0, j] * h0 + b0[i, 0, j] * h1 + v1[i, 0, j] * h2 + a1[i, 0, j] * h3
            qx = v0[i, 1, j] * h0 + b0[i, 1, j] * h1 + v1[i, 1, j] * h2 + a1[i, 1, j] * h3
            qy = v0[i, 2, j] * h0 + b0[i, 2, j] * h1 + v1[i, 2, j] * h2 + a1[i, 2, j] * h3
            qz = v0[i, 3, j] * h0 + b0[i, 3, j] * h1 + v1[i, 3, j] * h2 + a1[i, 3, j] * h3
            inv = np.divide(one, np.sqrt(qw * qw + qx * qx + qy * qy + qz * qz))
            block_t[0, o, j] = qw * inv
            block_t[1, o, j] = qx * inv
            block_t[2, o, j] = qy * inv
            block_t[3, o, j] = qz * inv
    return True


# ---------------------------------------------------------------------------------------
# Python side: per-group plan (cached on the group) and the two entry points
# ---------------------------------------------------------------------------------------
_NO_ROWS = np.zeros(0, dtype=np.intp)


class _Plan(NamedTuple):
    """What the kernels need of a group beyond its tables, prepared once."""

    kind: int
    times: np.ndarray     # own writeable copies: a loader's read-only key times would
    inv_dt: np.ndarray    # otherwise make numba compile every kernel twice
    inv_step: float
    uniform: bool
    flat_keys: np.ndarray  # keys as (K, g·4) for quaternions: constant/STEP rows are row copies


def _plan(group) -> _Plan | None:
    """The group's `_Plan`, computed once and kept on it; None when the kernels do not
    handle the group."""
    plan = group.__dict__.get(_PLAN_ATTR)
    if plan is None:
        plan = _build_plan(group)
        object.__setattr__(group, _PLAN_ATTR, plan)   # frozen dataclass: a private cache
    return plan or None


def _build_plan(group) -> _Plan | tuple:
    keys = group.keys
    if keys.dtype not in (np.float64, np.float32):
        return ()
    kind = _CONSTANT if keys.shape[0] == 1 else _KINDS.get(Interpolation(group.interpolation))
    if kind is None:
        return ()
    seg = group.segments
    step = seg.uniform_step if kind != _CONSTANT else 0.0
    # The same float64 reciprocal as Segments.locate, so the index guess is the same.
    return _Plan(kind, np.array(seg.times, dtype=np.float64), np.array(seg.inv_dt, dtype=np.float64),
                 (1.0 / step) if step else 0.0, bool(step),
                 np.ascontiguousarray(keys).reshape(keys.shape[0], -1))


def _component_major_tables(group, kind: int) -> tuple[np.ndarray, ...]:
    """The group's key tables as (…, 4, g) copies, built on first use and kept (one more
    copy of the quaternion keys): for component-major blocks, and for every CUBICSPLINE
    block (unit-stride curve loops)."""
    tables = group.__dict__.get(_CM_ATTR)
    if tables is None:
        source = (group.keys,) if kind in (_CONSTANT, _STEP) else group.tables
        tables = tuple(np.ascontiguousarray(np.swapaxes(x, 1, 2)) for x in source)
        object.__setattr__(group, _CM_ATTR, tables)
    return tables


def _prepare(group, t: np.ndarray, block: np.ndarray, rows) -> tuple | None:
    """(plan, rows, mapped) when the kernels take this call, else None."""
    plan = _plan(group)
    if plan is None:
        return None
    keys = group.keys
    if not (isinstance(t, np.ndarray) and isinstance(block, np.ndarray) and t.ndim == 1
            and t.dtype == np.float64 and block.dtype == keys.dtype and block.shape[1:] == keys.shape[1:]
            and block.flags.writeable):
        return None
    if rows is None:
        return (plan, _NO_ROWS, False) if block.shape[0] == t.shape[0] else None
    if not (isinstance(rows, np.ndarray) and rows.dtype == np.intp and rows.shape == t.shape):
        return None
    return plan, rows, True


def sample_float_group(group, t: np.ndarray, block: np.ndarray, *, rows: np.ndarray | None = None) -> bool:
    """`group.sample_into(t, block, ws)` of a `_FloatGroup`, compiled: True when done,
    False (block untouched) when this case is left to numpy.

    `block` (T, g) in the group's dtype, any strides. With `rows` (T,) intp, the value
    at t[r] goes to block[rows[r]] instead (block (R, g), other rows untouched).
    """
    ready = _prepare(group, t, block, rows)
    if ready is None:
        return False
    (kind, times, inv_dt, inv_step, uniform, _), rows, mapped = ready
    if kind == _CONSTANT:
        return _floats_constant(t, rows, mapped, group.keys, block)
    if kind == _STEP:
        return _floats_step(t, rows, mapped, times, inv_dt, inv_step, uniform, group.keys, block)
    kernel = _floats_linear if kind == _LINEAR else _floats_cubic
    return kernel(t, rows, mapped, times, inv_dt, inv_step, uniform, group.table, block)


def sample_quat_group(group, t: np.ndarray, block: np.ndarray, *, rows: np.ndarray | None = None) -> bool:
    """`group.sample_into(t, block, ws)` of a `_QuatGroup`, compiled: True when done,
    False (block untouched) when this case is left to numpy.

    `block` (T, g, 4) in the group's dtype, any strides (component-major views too).
    With `rows` (T,) intp, the value at t[r] goes to block[rows[r]] instead.
    """
    ready = _prepare(group, t, block, rows)
    if ready is None:
        return False
    (kind, times, inv_dt, inv_step, uniform, flat), rows, mapped = ready
    block_t = block.transpose(2, 0, 1)
    if block_t.flags.c_contiguous:         # a view of a (4, T, g) buffer
        tables = _component_major_tables(group, kind)
        if kind == _CONSTANT:
            return _cm_constant(t, rows, mapped, tables[0], block_t)
        if kind == _STEP:
            return _cm_step(t, rows, mapped, times, inv_dt, inv_step, uniform, tables[0], block_t)
        if kind == _LINEAR:
            return _cm_linear(t, rows, mapped, times, inv_dt, inv_step, uniform, group.angles, group.inv_sin,
                              group.cot, tables[0], tables[1], block_t)
        return _cm_cubic(t, rows, mapped, times, inv_dt, inv_step, uniform, *tables, block_t)
    if kind in (_CONSTANT, _STEP):
        if block.flags.c_contiguous:       # copies of whole key rows: (T, 4g) is twice as fast
            block = block.reshape(block.shape[0], flat.shape[1])
            if kind == _CONSTANT:
                return _floats_constant(t, rows, mapped, flat, block)
            return _floats_step(t, rows, mapped, times, inv_dt, inv_step, uniform, flat, block)
        if kind == _CONSTANT:
            return _quats_constant(t, rows, mapped, group.keys, block)
        return _quats_step(t, rows, mapped, times, inv_dt, inv_step, uniform, group.keys, block)
    if kind == _LINEAR:
        return _quats_linear(t, rows, mapped, times, inv_dt, inv_step, uniform, group.angles,
                             group.inv_sin, group.cot, group.tables[0], group.tables[1], block)
    v0, b0, v1, a1 = _component_major_tables(group, kind)
    return _quats_cubic(t, rows, mapped, times, inv_dt, inv_step, uniform, v0, b0, v1, a1, block)
