"""Compiled sampling of a `graphrt.hermite.HermitePack`: every channel in one loop.

`HermitePack.sample` is the numpy reference: per extrapolation-class group it maps the
times into each key set's span on (T, u) arrays, finds the segments by a branchless
binary search, gathers cubic coefficients into (T, g) temporaries and evaluates them
with whole-array operations. `sample_hermite` does the same arithmetic one time (one
character) at a time: the key sets of every group first (local time, whole periods,
segment, u), then every channel's Horner polynomial, then the flat channels, written
straight into the output row. Nothing of size T·n is gathered and the whole pack is one
kernel call, whatever its mix of groups.

Semantics kept exactly (the same formulas in the same order wherever a branch or a
rounding depends on them):

- clamp/clamp key sets clamp the time to [t_0, t_last]; the others compute
  d = t − t_0, periods = ⌊d / span⌋ (0 inside the span), phase = d − periods·span
  clamped to [0, span], bounce reverses odd periods (on the bouncing side only), and
  local = phase + t_0 — or t itself inside the span, t_0 / t_last on a clamped side;
- the segment is the same power-of-two search over the same padded key-time rows, so
  at a key's time the segment (the last key included) and hence the value are the
  reference's: exact key values at key times;
- per channel ((c3·u + c2)·u + c1)·u + c0, then + periods·offset (cycle_offset), then
  + min(t − t_0, 0)·slope_in + max(t − t_last, 0)·slope_out (linear sides), as the
  reference adds them. NaN times give NaN on every keyed channel, as numpy's do; an
  infinite time follows IEEE arithmetic through the same formulas (so ±inf gives NaN
  where the reference's does: cyclic channels, one-sided linear channels).

Arithmetic is float64 (Hermite packs are float64); the output may be float64 or
float32 (rounded once on the store, as numpy's assignment into a float32 array).

`bind_clip(plan, cycle)` binds a whole clip of Hermite tracks (its cycle, rest values and
rest quaternions around the pack) as one kernel call for `Clip.evaluate`.
"""
from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from ..hermite import _BOUNCE, _CLAMP, HermitePack
from ._math import JIT
from .sampling import _wrap_cycle

__all__ = ["sample_hermite"]

_jit = numba.njit(**JIT)

_TABLES_ATTR = "_fast_hermite_tables"
_SLOPED, _OFFSET = 1, 2          # channel flags
_NO_INDEX = np.zeros(0, dtype=np.intp)
_F64, _F32 = np.dtype(np.float64), np.dtype(np.float32)


# ---------------------------------------------------------------------------------------
# Scalar helpers (inlined by LLVM)
# ---------------------------------------------------------------------------------------
@_jit
def _local_time(tt: float, class_in: int, class_out: int, first: float, last: float, span: float,
                safe_span: float):
    """(local time in [t_0, t_last], signed whole periods outside the span, before t_0)
    of one time for one key set: `_Group._local_time` for one element."""
    d = tt - first
    before = d < 0.0
    if class_in == _CLAMP and class_out == _CLAMP:
        local = tt                         # np.minimum(np.maximum(t, first), last); NaN stays
        if local < first:
            local = first
        if local > last:
            local = last
        return local, 0.0, before
    after = tt > last
    outside = before or after
    periods = np.floor(d / safe_span)
    periods *= 1.0 if outside else 0.0     # 0 inside the span (NaN·0 stays NaN, as numpy)
    phase = d - periods * span
    if phase < 0.0:                        # rounding at period ends
        phase = 0.0
    if phase > span:
        phase = span
    if class_in == _BOUNCE or class_out == _BOUNCE:
        odd = np.floor(periods * 0.5) * 2.0 != periods
        if class_in != class_out:
            odd = odd and (before if class_in == _BOUNCE else after)
        if odd:
            phase = span - phase
    local = phase + first
    if not outside:
        local = tt                         # exact times inside the span
    if class_in == _CLAMP and before:
        local = first
    if class_out == _CLAMP and after:
        local = last
    return local, periods, before


@_jit
def _segment(local: float, keys: np.ndarray, row: int, stride: int):
    """(segment relative to the key set's row, u in [0, 1]): the reference's branchless
    search over the padded row keys[row : row + stride, 0] (+inf after the last key)."""
    seg = 0
    step = stride >> 1
    while step >= 1:
        probe = seg + step
        if keys[row + probe, 0] <= local:
            seg = probe
        step >>= 1
    u = (local - keys[row + seg, 0]) * keys[row + seg, 1]
    if u < 0.0:
        u = 0.0
    if u > 1.0:
        u = 1.0
    return seg, u


@_jit
def _indices_fit(index: np.ndarray, used: bool, count: int, bound: int) -> bool:
    """With `used`, whether `index` holds `count` entries, each in [0, bound)."""
    if used:
        if index.shape[0] != count:
            return False
        for i in range(count):
            if index[i] < 0 or index[i] >= bound:
                return False
    return True


# ---------------------------------------------------------------------------------------
# The kernel
# ---------------------------------------------------------------------------------------
@_jit
def _sample_pack(t, rows, mapped, columns, remapped, ks_int, ks_real, keys, ch_int, ch_real, coef,
                 flat_cols, flat_vals, out) -> bool:
    """out[rows[r] or r, columns[c] or c] = channel c at t[r]; False (out untouched) when
    rows or columns do not fit `out`."""
    n = t.shape[0]
    width = ch_int.shape[0] + flat_cols.shape[0]
    if not (_indices_fit(rows, mapped, n, out.shape[0]) and _indices_fit(columns, remapped, width, out.shape[1])):
        return False
    nks = ks_int.shape[0]
    seg = np.empty(nks, dtype=np.intp)
    state = np.empty((nks, 2))             # u, periods
    before = np.empty(nks, dtype=np.bool_)
    for r in range(n):
        o = rows[r] if mapped else r
        tt = t[r]
        for k in range(nks):               # what depends on time only, once per key set
            local, periods, early = _local_time(tt, ks_int[k, 0], ks_int[k, 1], ks_real[k, 0],
                                                ks_real[k, 1], ks_real[k, 2], ks_real[k, 3])
            s, u = _segment(local, keys, ks_int[k, 2], ks_int[k, 3])
            seg[k] = s
            state[k, 0] = u
            state[k, 1] = periods
            before[k] = early
        for c in range(ch_int.shape[0]):
            k = ch_int[c, 1]
            i = ch_int[c, 2] + seg[k]
            u = state[k, 0]
            value = ((coef[i, 0] * u + coef[i, 1]) * u + coef[i, 2]) * u + coef[i, 3]
            flags = ch_int[c, 3]
            if flags & _OFFSET:            # cycle_offset: whole periods of travel
                value += state[k, 1] * (ch_real[c, 4] if before[k] else ch_real[c, 5])
            if flags & _SLOPED:            # linear: continue along the end slopes
                lo = tt - ch_real[c, 0]
                if lo > 0.0:
                    lo = 0.0
                hi = tt - ch_real[c, 1]
                if hi < 0.0:
                    hi = 0.0
                value += lo * ch_real[c, 2] + hi * ch_real[c, 3]
            col = ch_int[c, 0]
            out[o, columns[col] if remapped else col] = value
        for f in range(flat_cols.shape[0]):
            col = flat_cols[f]
            out[o, columns[col] if remapped else col] = flat_vals[f]
    return True


# ---------------------------------------------------------------------------------------
# Python side: the pack's tables (built once, kept on the pack) and the entry point
# ---------------------------------------------------------------------------------------
class _Tables(NamedTuple):
    """Every group of a pack laid end to end, for one kernel.

    Key sets (u of them over all groups) and channels (g, the non-flat ones) are rows:
    ks_int (u, 4) = class in, class out, first row in `keys`, padded row length;
    ks_real (u, 4) = t_0, t_last, span, safe span;
    keys (Σ rows, 2) = key time (+inf padding), 1 / (t_{k+1} − t_k) (0 for the last key);
    ch_int (g, 4) = output column, key set, first row in `coef`, flags (_SLOPED | _OFFSET);
    ch_real (g, 6) = t_0, t_last, slope in, slope out, offset in, offset out;
    coef (Σ rows, 4) = c3, c2, c1, c0 of each segment.
    """

    ks_int: np.ndarray
    ks_real: np.ndarray
    keys: np.ndarray
    ch_int: np.ndarray
    ch_real: np.ndarray
    coef: np.ndarray
    flat_cols: np.ndarray
    flat_vals: np.ndarray
    width: int


def _tables(pack: HermitePack) -> _Tables:
    tables = pack.__dict__.get(_TABLES_ATTR)
    if tables is None:
        tables = _build_tables(pack)
        object.__setattr__(pack, _TABLES_ATTR, tables)    # frozen dataclass: a private cache
    return tables


def _build_tables(pack: HermitePack) -> _Tables:
    ks_int, ks_real, keys, ch_int, ch_real, coef = [], [], [], [], [], []
    key_rows = coef_rows = sets = 0
    for group in pack.groups:
        u, g = group.first.shape[0], group.columns.shape[0]
        stride = group.search.shape[0] // u
        ks_int.append(np.column_stack([np.full(u, group.class_in), np.full(u, group.class_out),
                                       key_rows + group.ks_row, np.full(u, stride)]))
        ks_real.append(np.column_stack([group.first, group.last, group.span, group.safe_span]))
        keys.append(np.column_stack([group.search, group.seg_inv]))
        real = np.zeros((g, 6))
        flags = np.zeros(g, dtype=np.intp)
        flags[group.sloped] |= _SLOPED
        flags[group.offset] |= _OFFSET
        real[group.sloped, 0] = group.sloped_first
        real[group.sloped, 1] = group.sloped_last
        real[group.sloped, 2] = group.slope_in
        real[group.sloped, 3] = group.slope_out
        real[group.offset, 4] = group.offset_in
        real[group.offset, 5] = group.offset_out
        ch_int.append(np.column_stack([group.columns, sets + group.keyset, coef_rows + group.ch_row, flags]))
        ch_real.append(real)
        coef.append(np.column_stack(group.coef))
        key_rows += group.search.shape[0]
        coef_rows += group.coef[0].shape[0]
        sets += u

    def stack(parts: list, width: int, dtype) -> np.ndarray:
        if not parts:
            return np.zeros((0, width), dtype=dtype)
        return np.ascontiguousarray(np.concatenate(parts).astype(dtype, copy=False))

    return _Tables(stack(ks_int, 4, np.intp), stack(ks_real, 4, np.float64), stack(keys, 2, np.float64),
                   stack(ch_int, 4, np.intp), stack(ch_real, 6, np.float64), stack(coef, 4, np.float64),
                   np.array(pack.flat_columns, dtype=np.intp), np.array(pack.flat_values, dtype=np.float64),
                   len(pack.names))


def _index(index, count: int) -> np.ndarray | None:
    """`index` as the kernel takes it (intp, 1-D of `count` entries), or None."""
    if isinstance(index, np.ndarray) and index.dtype == np.intp and index.shape == (count,):
        return index
    return None


def sample_hermite(pack: HermitePack, t: np.ndarray, out: np.ndarray | None = None, *,
                   rows: np.ndarray | None = None, columns: np.ndarray | None = None) -> np.ndarray | None:
    """`pack.sample(t)` compiled: every channel at every time, (T,) → (T, n) float64.

    With `out` (T, n) float64 or float32, any strides, the values go there and `out` is
    returned. With `rows` (T,) intp the values at t[r] go to out[rows[r]] instead, and
    with `columns` (n,) intp channel c goes to out[:, columns[c]] (a pack that is part of
    a wider pose); untouched rows and columns keep their contents, and both need `out`.
    Returns None, `out` untouched, when the case is left to numpy (an unsupported dtype,
    shapes or indices that do not fit).
    """
    tables = _tables(pack)
    if not (isinstance(t, np.ndarray) and t.dtype is _F64 and t.ndim == 1):
        t = np.asarray(t, dtype=np.float64).reshape(-1)
    if out is None:
        if rows is not None or columns is not None:
            return None
        out = np.empty((t.shape[0], tables.width))
    elif not (isinstance(out, np.ndarray) and out.ndim == 2 and (out.dtype is _F64 or out.dtype is _F32)
              and out.flags.writeable
              and (columns is not None or out.shape[1] == tables.width)
              and (rows is not None or out.shape[0] == t.shape[0])):
        return None
    row_index = _NO_INDEX if rows is None else _index(rows, t.shape[0])
    col_index = _NO_INDEX if columns is None else _index(columns, tables.width)
    if row_index is None or col_index is None:
        return None
    if _sample_pack(t, row_index, rows is not None, col_index, columns is not None, tables.ks_int,
                    tables.ks_real, tables.keys, tables.ch_int, tables.ch_real, tables.coef, tables.flat_cols,
                    tables.flat_vals, out):
        return out
    return None


# ---------------------------------------------------------------------------------------
# Whole clips: rest values, every Hermite channel and quaternions at rest in one call
# ---------------------------------------------------------------------------------------
@_jit
def _clip_kernel(meta, rest, rest_cols, rest_quats_t, columns, ks_int, ks_real, keys, ch_int, ch_real, coef,
                 flat_cols, flat_vals, t, rows, mapped, floats, quats_t) -> bool:
    """A clip of Hermite float tracks at times t into floats (B, M) and quats_t (4, B, N):
    the clip-level cycle (``meta[0]``, over [meta[1], meta[2]]), the pack's channels into
    their `columns` by `_sample_pack`, the rest values on `rest_cols` and the rest
    quaternions. False, nothing written, when shapes or rows do not fit."""
    n = t.shape[0]
    if (floats.shape[0] != quats_t.shape[1] or floats.shape[1] != rest.shape[0]
            or quats_t.shape[2] != rest_quats_t.shape[1] or (not mapped and floats.shape[0] != n)):
        return False
    tt = np.empty(n)
    if meta[0] != 0.0:
        _wrap_cycle(t, meta[1], meta[2], tt)
    else:
        tt[:] = t
    if not _sample_pack(tt, rows, mapped, columns, True, ks_int, ks_real, keys, ch_int, ch_real, coef, flat_cols,
                        flat_vals, floats):
        return False
    for r in range(n):
        o = rows[r] if mapped else r
        for j in range(rest_cols.shape[0]):
            floats[o, rest_cols[j]] = rest[rest_cols[j]]
        for c in range(4):
            for j in range(quats_t.shape[2]):
                quats_t[c, o, j] = rest_quats_t[c, j]
    return True


def bind_clip(plan, cycle: tuple[float, float] | None):
    """A `graphrt.fast.sampling.ClipSampler` for a `graphrt.clip._SamplingPlan` whose
    floats are Hermite tracks only (no sampled ones) and whose quaternion slots are all at
    rest (no quaternion tracks); None otherwise. `cycle`: the clip's (start, end) when it
    cycles."""
    from .sampling import ClipSampler
    if plan.hermite is None or plan.sampled is not None or plan.quat_pack is not None:
        return None
    dtype = np.dtype(plan.dtype)
    tables = _tables(plan.hermite)
    columns = np.array(plan.hermite_cols, dtype=np.intp)
    rest_cols = np.setdiff1d(np.arange(plan.num_floats), columns).astype(np.intp)
    start, end = cycle if cycle is not None else (0.0, 0.0)
    meta = np.array([cycle is not None, start, end], dtype=np.float64)
    rest = np.array(plan.rest_floats, dtype=dtype)
    rest_quats_t = np.ascontiguousarray(np.asarray(plan.rest_quats, dtype=dtype).T)     # (4, N)
    return ClipSampler(dtype, _clip_kernel, (meta, rest, rest_cols, rest_quats_t, columns, tables.ks_int,
                                             tables.ks_real, tables.keys, tables.ch_int, tables.ch_real,
                                             tables.coef, tables.flat_cols, tables.flat_vals))
