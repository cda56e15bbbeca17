"""Compiled sampling of one pack group: `graphrt.sampling`'s rules in one loop.

`graphrt.sampling._FloatGroup.sample_into` / `_QuatGroup.sample_into` are the numpy
reference: they find every time's segment, gather the segment's coefficients into
(T, g[, 4]) temporaries and combine them with whole-array operations. The kernels here
do the same arithmetic for one row (one time) at a time, tracks innermost, so nothing of
size T·g is ever gathered:

- `sample_float_group(group, t, block, *, rows=None)` — `block` (T, g) of a `_FloatGroup`;
- `sample_quat_group(group, t, block, *, rows=None)` — `block` (T, g, 4) of a `_QuatGroup`;
- `bind_clip(plan, cycle)` — a whole clip (its cycle, rest values, one float group, one
  quaternion group) as one kernel call, for `Clip.evaluate` into the runtime's buffers.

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
from ..clip import Interpolation
from . import refresh_kernel_cache
from ._math import _sin_cos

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
    h = np.empty(1, dtype=q0_t.dtype)
    for r in range(n):
        o = rows[r] if mapped else r
        i, u = _locate(t[r], times, inv_dt, inv_step, uniform)
        h[0] = u
        uu = h[0]
        # One loop, weights in registers (as `_clip_kernel`): unit stride on every side
        for j in range(g):
            s, c = _sin_cos(uu * angles[i, j])
            b = inv_sin[i, j] * s
            a = c - cot[i, j] * s
            block_t[0, o, j] = a * q0_t[i, 0, j] + b * q1_t[i, 0, j]
            block_t[1, o, j] = a * q0_t[i, 1, j] + b * q1_t[i, 1, j]
            block_t[2, o, j] = a * q0_t[i, 2, j] + b * q1_t[i, 2, j]
            block_t[3, o, j] = a * q0_t[i, 3, j] + b * q1_t[i, 3, j]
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


# ---------------------------------------------------------------------------------------
# Whole clips: floats (rest values and one sampled group) and quaternions in one call
# ---------------------------------------------------------------------------------------
# A player samples its clip through `Clip.evaluate`: the clip-level wrap, the rest values
# of untracked floats, then each pack group through the entries above. At small batches
# those Python steps and numpy calls cost several times the arithmetic (≈ 7.5 µs per
# clip at N = 1, of which 1.5 µs compiled), so for the common shape of a clip — sampled
# float tracks on consecutive columns in at most one group, every quaternion slot in one
# group — `bind_clip` prepares the tables once and each call is one kernel.
_NO_FLOATS = -1
_SEG_ANGLE, _SEG_INV_SIN, _SEG_COT, _SEG_Q0, _SEG_Q1 = 0, 1, 2, 3, 7


def _segment_table(group) -> np.ndarray:
    """A LINEAR group's slerp tables as one (K-1, 11, g) array: per segment the angle,
    1/sin, cot, then q0 and q1 component-major — a segment's data is contiguous."""
    q0, q1 = _component_major_tables(group, _LINEAR)
    return np.ascontiguousarray(np.concatenate(
        [group.angles[:, None], group.inv_sin[:, None], group.cot[:, None], q0, q1], axis=1))


@_jit
def _wrap_cycle(t, start, end, tt_out) -> None:
    """`Clip.wrap_times` for ``"cycle"`` into tt_out: t outside [start, end] becomes
    start + ((t − start) mod duration) (numpy's and Python's float mod agree); with
    duration ≤ 0 every time becomes start once any is outside."""
    n = t.shape[0]
    duration = end - start
    if duration <= 0.0:
        outside = False
        for r in range(n):
            if t[r] < start or t[r] > end:
                outside = True
        for r in range(n):
            tt_out[r] = start if outside else t[r]
        return
    for r in range(n):
        tt = t[r]
        tt_out[r] = start + (tt - start) % duration if (tt < start or tt > end) else tt


@_jit
def _clip_kernel(meta, layout, rest, f_times, f_inv_dt, f_keys, f_table, q_times, q_inv_dt, q_keys_t, q_seg,
                 t, rows, mapped, floats, quats_t) -> bool:
    """One clip at times t into floats (B, M) and quats_t (4, B, N): the clip-level cycle
    (``layout[0]``), rest values outside the float group's columns [c0, c0 + g), the float
    group (kind ``layout[2]``, or none) and the quaternion group (kind ``layout[4]``),
    each with its group kernel's arithmetic. False, nothing written, when shapes or rows
    do not fit."""
    n = t.shape[0]
    cycle, c0, f_kind, f_uniform, q_kind, q_uniform = (layout[0] != 0, layout[1], layout[2], layout[3] != 0,
                                                       layout[4], layout[5] != 0)
    start, end, f_inv_step, q_inv_step = meta[0], meta[1], meta[2], meta[3]
    m = floats.shape[1]
    g = quats_t.shape[2]
    gf = f_keys.shape[1] if f_kind != _NO_FLOATS else 0
    if (floats.shape[0] != quats_t.shape[1] or m != rest.shape[0] or c0 + gf > m or g != q_keys_t.shape[2]
            or (not mapped and floats.shape[0] != n) or not _rows_fit(n, rows, mapped, floats.shape[0])):
        return False
    tt_all = np.empty(n, dtype=np.float64)
    if cycle:
        _wrap_cycle(t, start, end, tt_all)
    else:
        tt_all[:] = t
    h = np.empty(1, dtype=floats.dtype)           # (floats and quaternions share the dtype)
    for r in range(n):
        o = rows[r] if mapped else r
        tt = tt_all[r]
        # -- floats: rest values, then the sampled group's columns
        for j in range(c0):
            floats[o, j] = rest[j]
        for j in range(c0 + gf, m):
            floats[o, j] = rest[j]
        if f_kind == _CONSTANT:
            for j in range(gf):
                floats[o, c0 + j] = f_keys[0, j]
        elif f_kind == _STEP:
            k = _step_key(tt, f_times, f_inv_dt, f_inv_step, f_uniform)
            for j in range(gf):
                floats[o, c0 + j] = f_keys[k, j]
        elif f_kind == _LINEAR:
            i, u = _locate(tt, f_times, f_inv_dt, f_inv_step, f_uniform)
            h[0] = u
            uu = h[0]                       # u in the table dtype, as `_floats_linear`
            for j in range(gf):
                floats[o, c0 + j] = f_table[i, 1, j] * uu + f_table[i, 0, j]
        # -- quaternions
        if q_kind == _CONSTANT:
            for c in range(4):
                for j in range(g):
                    quats_t[c, o, j] = q_keys_t[0, c, j]
        elif q_kind == _STEP:
            k = _step_key(tt, q_times, q_inv_dt, q_inv_step, q_uniform)
            for c in range(4):
                for j in range(g):
                    quats_t[c, o, j] = q_keys_t[k, c, j]
        else:                               # LINEAR: `_cm_linear`'s arithmetic
            i, u = _locate(tt, q_times, q_inv_dt, q_inv_step, q_uniform)
            h[0] = u
            uu = h[0]
            seg = q_seg[i]
            # One loop, weights kept in registers: 8-12 % cheaper than weights to scratch
            # rows and a second pass (the same operations, so the same values).
            for j in range(g):
                s, cs = _sin_cos(uu * seg[_SEG_ANGLE, j])
                b = seg[_SEG_INV_SIN, j] * s
                a = cs - seg[_SEG_COT, j] * s
                quats_t[0, o, j] = a * seg[_SEG_Q0, j] + b * seg[_SEG_Q1, j]
                quats_t[1, o, j] = a * seg[_SEG_Q0 + 1, j] + b * seg[_SEG_Q1 + 1, j]
                quats_t[2, o, j] = a * seg[_SEG_Q0 + 2, j] + b * seg[_SEG_Q1 + 2, j]
                quats_t[3, o, j] = a * seg[_SEG_Q0 + 3, j] + b * seg[_SEG_Q1 + 3, j]
    return True


class ClipSampler:
    """A whole-clip kernel with its tables bound: ``sampler(t, floats, quats, rows)`` is
    `Clip.evaluate(t, out=Pose(floats, quats), rows=rows)` for t float64 (T,) as given
    (the kernel applies the clip's cycle), floats (B, M) and quats (B, N, 4) a view of a
    (4, B, N) buffer, both in the clip's dtype. Returns False, nothing written, for any
    other case. The kernel is called as ``kernel(*tables, t, rows, mapped, floats,
    quats_t)`` with quats_t the (4, B, N) buffer (`_clip_kernel`, or
    `graphrt.fast.hermite._clip_kernel` for Hermite clips)."""

    __slots__ = ("dtype", "kernel", "tables")

    def __init__(self, dtype: np.dtype, kernel, tables: tuple):
        self.dtype = dtype
        self.kernel = kernel
        self.tables = tables

    def __call__(self, t: np.ndarray, floats: np.ndarray, quats: np.ndarray, rows: np.ndarray | None = None) -> bool:
        dtype = self.dtype
        quats_t = quats.transpose(2, 0, 1)
        if not (quats_t.flags.c_contiguous and quats.dtype == dtype and floats.dtype == dtype
                and floats.ndim == 2 and floats.flags.writeable and quats_t.flags.writeable
                and type(t) is np.ndarray and t.dtype == _F64 and t.ndim == 1):
            return False
        if rows is None:
            return self.kernel(*self.tables, t, _NO_ROWS, False, floats, quats_t)
        if not (type(rows) is np.ndarray and rows.dtype == np.intp and rows.ndim == 1):
            return False
        return self.kernel(*self.tables, t, rows, True, floats, quats_t)


_NO_TIMES = np.zeros(1, dtype=np.float64)
_F64 = np.dtype(np.float64)


def bind_clip(plan, cycle: tuple[float, float] | None) -> ClipSampler | None:
    """A `ClipSampler` for a `graphrt.clip._SamplingPlan` (with `cycle` = the clip's
    (start, end) when it cycles), or None when the plan is not of the shape it covers:
    no Hermite tracks; sampled float tracks, if any, on consecutive columns in one
    constant, STEP or LINEAR group; every quaternion slot in order in one constant, STEP
    or LINEAR group; tables of float64 or float32. Clips of Hermite float tracks only
    (and quaternions at rest) go to `graphrt.fast.hermite.bind_clip`."""
    dtype = np.dtype(plan.dtype)
    if dtype not in (np.float64, np.float32):
        return None
    if plan.hermite is not None:
        from .hermite import bind_clip as bind_hermite_clip
        return bind_hermite_clip(plan, cycle)
    quat_pack = plan.quat_pack
    if not plan.quats_whole or len(quat_pack.groups) != 1:
        return None
    q_group = quat_pack.groups[0]
    q_plan = _plan(q_group)
    if q_plan is None or q_plan.kind == _CUBIC or q_group.keys.dtype != dtype:
        return None
    dummy2 = np.zeros((1, 1), dtype=dtype)
    dummy3 = np.zeros((1, 1, 1), dtype=dtype)
    f_kind, c0, f_times, f_inv_dt, f_inv_step, f_uniform = _NO_FLOATS, 0, _NO_TIMES, _NO_TIMES, 0.0, False
    f_keys, f_table = dummy2, dummy3
    if plan.sampled is not None:
        groups = plan.sampled.groups
        if plan.sampled_span is None or len(groups) != 1:
            return None
        f_plan = _plan(groups[0])
        if f_plan is None or f_plan.kind == _CUBIC or groups[0].keys.dtype != dtype:
            return None
        f_kind, c0 = f_plan.kind, plan.sampled_span.start
        f_times, f_inv_dt, f_inv_step, f_uniform = f_plan.times, f_plan.inv_dt, f_plan.inv_step, f_plan.uniform
        f_keys = np.ascontiguousarray(groups[0].keys)
        if f_plan.kind == _LINEAR:
            f_table = groups[0].table
    if q_plan.kind == _LINEAR:       # (keys only give the kernel the width g)
        q_keys_t, q_seg = _component_major_tables(q_group, _LINEAR)[0][:1], _segment_table(q_group)
    else:
        q_keys_t, q_seg = _component_major_tables(q_group, q_plan.kind)[0], dummy3
    start, end = cycle if cycle is not None else (0.0, 0.0)
    meta = np.array([start, end, f_inv_step, q_plan.inv_step], dtype=np.float64)
    layout = np.array([cycle is not None, c0, f_kind, f_uniform, q_plan.kind, q_plan.uniform], dtype=np.intp)
    rest = np.array(plan.rest_floats, dtype=dtype)   # own writeable copy: one compiled signature
    return ClipSampler(dtype, _clip_kernel, (meta, layout, rest, f_times, f_inv_dt, f_keys, f_table, q_plan.times,
                                             q_plan.inv_dt, q_keys_t, q_seg))

