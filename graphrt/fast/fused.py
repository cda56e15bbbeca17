"""A blend space of clips in one compiled pass: sample and weigh without the K poses.

The per-op path samples each of a blend space's K clips into a pose buffer of its own
(`graphrt.fast.sampling`) and then takes their weighted mean (`graphrt.fast.blend.
weighted_pose`). For a 3×3 aim grid at N = 10,000 that writes and reads back nine
full-batch quaternion buffers — far more than the caches hold — so the mean ran slower
per element than the sampling itself. `weighted_clips` does both in one loop over rows:
per row it slerps the keys of each clip with a non-zero coefficient into a few hundred
bytes of scratch and adds them up at once, so only the clips' key tables and the result
touch memory, and one call replaces K + 1.

It covers clips whose quaternion slots are all one LINEAR group (glTF-style samplers:
the common case) and whose floats are rest values plus constant or LINEAR groups, with
the root-motion deltas of the update in the mover columns (as `sample_player` writes
them). The arithmetic is the per-op kernels' own, in their order: each sample is
`fast.sampling._cm_linear`'s / `_floats_linear`'s, the mean
`fast.blend._weighted_kernel`'s (hemisphere of the heaviest input, inputs in index
order, normalised sum), so results are those of the per-op path bit for bit. The caller
keeps the weight rules (`blend.weight_plan`, rest rows) as `blend.weighted`
does.

A blend space that is the one part of a `combine` (an aim grid on the upper body) can
skip its pose altogether: with a `mask`, `weighted_clips` computes only the mask's slots
— from tables cut to them (`mask_tables`), so the slot loops stay contiguous — and does
`blend.combine`'s step for the part (copy, or `fast.blend.combine_part`'s lerp/slerp by
α) straight into the combine's result, again bit for bit.

`blend_plan` does the caller's side in one call as well: the clips' source times from
the players' times and loops, the players' weights and `blend.weight_plan`'s rules
(about 30 numpy calls per blend space before). At N = 1 the Python around a kernel
costs more than the kernel, so `weighted_clips` keeps what it derives from its layout,
tables and mask (`_static_plan`) and hands the tables to numba as a plain tuple.
"""
from __future__ import annotations

from typing import NamedTuple, Sequence

import numba
import numpy as np

from ..pose import Pose
from ..runtime.layout import MaskIndices, PoseLayout
from ._math import JIT, slerp_weights
from .blend import (_DTYPES, _columns, _lerp_floats, _periods, _planes, _weight_plan_kernel, add_floats, add_quats,
                    dead_row, finish_floats,
                    normalized_row)
from .sampling import _CONSTANT, _LINEAR, _component_major_tables, _locate, _plan, _sin_cos

__all__ = ["ClipTables", "clip_tables", "mask_tables", "weighted_clips", "blend_plan"]


class ClipTables(NamedTuple):
    """The LINEAR quaternion tables of K clips, concatenated so one kernel can index any
    clip: clip k's key times are ``times[t_off[k]:t_off[k+1]]`` and its segments rows
    ``seg_off[k]:seg_off[k+1]`` of `inv_dt`, `angles`, `inv_sin`, `cot` ((S, g)) and
    `q0`, `q1` ((S, 4, g), component-major)."""

    times: np.ndarray
    t_off: np.ndarray
    inv_dt: np.ndarray
    seg_off: np.ndarray
    inv_step: np.ndarray
    uniform: np.ndarray
    angles: np.ndarray
    inv_sin: np.ndarray
    cot: np.ndarray
    q0: np.ndarray
    q1: np.ndarray
    #: floats: each clip's (M,) rest values and its sampled float groups — clip k has
    #: groups ``f_goff[k]:f_goff[k+1]``; group G has key times ``f_times[f_toff[G]:
    #: f_toff[G+1]]`` (segments ``f_soff``), layout columns ``f_cols[f_coff[G]:f_coff[G+1]]``
    #: and, from ``f_tab_off[G]``, its flat (S, 2, g) LINEAR table or (constant, one key)
    #: its g values
    rest: np.ndarray
    f_goff: np.ndarray
    f_const: np.ndarray
    f_times: np.ndarray
    f_toff: np.ndarray
    f_inv_dt: np.ndarray
    f_soff: np.ndarray
    f_inv_step: np.ndarray
    f_uniform: np.ndarray
    f_cols: np.ndarray
    f_coff: np.ndarray
    f_tab: np.ndarray
    f_tab_off: np.ndarray
    #: the quaternion slots the tables were cut to (`mask_tables`), None for all slots:
    #: `weighted_clips` takes a mask only with the tables of that mask
    slots: np.ndarray | None = None


def _segment_arrays(plans) -> tuple[np.ndarray, ...]:
    """Concatenated key times and segment reciprocals of the groups' plans, with offsets."""
    t_off = np.cumsum([0] + [p.times.shape[0] for p in plans]).astype(np.intp)
    s_off = np.cumsum([0] + [p.inv_dt.shape[0] for p in plans]).astype(np.intp)
    times = np.concatenate([p.times for p in plans]) if plans else np.zeros(0)
    inv_dt = np.concatenate([p.inv_dt for p in plans]) if plans else np.zeros(0)
    return (times, t_off, inv_dt, s_off, np.array([p.inv_step for p in plans], dtype=np.float64),
            np.array([p.uniform for p in plans], dtype=np.bool_))


def clip_tables(groups: Sequence, dtype, floats: Sequence | None = None, slots: np.ndarray | None = None,
                ) -> ClipTables | None:
    """`ClipTables` of K clips: `groups` their quaternion groups (each a clip's only one,
    covering all its slots), `floats` per clip ``(rest (M,), [(float group, layout
    columns), ...])`` — its rest values and its sampled float groups (None: no floats,
    M = 0); with `slots`, only those quaternion slots (`mask_tables`: for `weighted_clips`
    with a `mask`). None when a clip is not a case of the kernel (a quaternion group not LINEAR
    with two keys or more, a float group neither LINEAR nor constant, tables not in
    `dtype`, widths that differ): the per-op path runs."""
    dtype = np.dtype(dtype)
    plans = [_plan(g) for g in groups]
    if not groups or any(p is None or p.kind != _LINEAR for p in plans):
        return None
    width = groups[0].keys.shape[1]
    if any(g.keys.dtype != dtype or g.keys.shape[1] != width or g.angles is None for g in groups):
        return None
    if floats is None:
        floats = [(np.zeros(0), [])] * len(groups)
    m = floats[0][0].shape[0]
    if len(floats) != len(groups) or any(f[0].shape != (m,) for f in floats):
        return None
    f_groups = [fg for _, fgs in floats for fg in fgs]
    f_plans = [_plan(g) for g, _ in f_groups]
    for p, (g, _) in zip(f_plans, f_groups):
        if p is None or g.keys.dtype != dtype or not (p.kind == _CONSTANT or (p.kind == _LINEAR and g.table is not None)):
            return None
    const = [p.kind == _CONSTANT for p in f_plans]
    tabs = [np.ascontiguousarray(g.keys[0] if c else g.table, dtype=dtype).reshape(-1)
            for (g, _), c in zip(f_groups, const)]
    cols = [np.asarray(c, dtype=np.intp).reshape(-1) for _, c in f_groups]
    offsets = lambda xs: np.cumsum([0] + [x.shape[0] for x in xs]).astype(np.intp)   # noqa: E731
    cm = [_component_major_tables(g, _LINEAR) for g in groups]
    tables = ClipTables(
        *_segment_arrays(plans),
        np.concatenate([g.angles for g in groups]), np.concatenate([g.inv_sin for g in groups]),
        np.concatenate([g.cot for g in groups]),
        np.concatenate([c[0] for c in cm]), np.concatenate([c[1] for c in cm]),
        np.ascontiguousarray(np.stack([f[0] for f in floats]), dtype=dtype).reshape(len(groups), m),
        np.cumsum([0] + [len(fgs) for _, fgs in floats]).astype(np.intp), np.array(const, dtype=np.bool_),
        *_segment_arrays(f_plans),
        np.concatenate(cols) if cols else np.zeros(0, dtype=np.intp), offsets(cols),
        np.concatenate(tabs) if tabs else np.zeros(0, dtype=dtype), offsets(tabs))
    return tables if slots is None else mask_tables(tables, slots)


def mask_tables(tables: ClipTables, slots: np.ndarray) -> ClipTables:
    """`tables` restricted to the quaternion slots `slots` (in that order): what
    `weighted_clips` with a `mask` reads, so its slot loops run over consecutive table
    entries as the whole-pose kernel's do (indexing the full tables through the slots
    made them 2.4× slower). Floats are kept whole."""
    slots = np.asarray(slots, dtype=np.intp)
    return tables._replace(angles=np.ascontiguousarray(tables.angles[:, slots]),
                           inv_sin=np.ascontiguousarray(tables.inv_sin[:, slots]),
                           cot=np.ascontiguousarray(tables.cot[:, slots]),
                           q0=np.ascontiguousarray(tables.q0[:, :, slots]),
                           q1=np.ascontiguousarray(tables.q1[:, :, slots]), slots=slots)


@numba.njit(inline="always", **JIT)
def _clip_floats(c, k, tt, delta, has_delta, mover, r, h, dest):
    """Clip k's floats at time tt into `dest` (M,): rest values, each float group
    (`_floats_constant` / `_floats_linear`'s arithmetic), the root-motion delta of row r."""
    for j in range(dest.shape[0]):
        dest[j] = c.rest[k, j]
    for gi in range(c.f_goff[k], c.f_goff[k + 1]):
        c0 = c.f_coff[gi]
        g = c.f_coff[gi + 1] - c0
        base = c.f_tab_off[gi]
        if c.f_const[gi]:
            for j in range(g):
                dest[c.f_cols[c0 + j]] = c.f_tab[base + j]
            continue
        lo, hi = c.f_toff[gi], c.f_toff[gi + 1]
        s0, s1 = c.f_soff[gi], c.f_soff[gi + 1]
        i, u = _locate(tt, c.f_times[lo:hi], c.f_inv_dt[s0:s1], c.f_inv_step[gi], c.f_uniform[gi])
        h[0] = u
        uu = h[0]                  # u in the table dtype, as the per-op kernel has it
        base += i * 2 * g
        for j in range(g):
            dest[c.f_cols[c0 + j]] = c.f_tab[base + g + j] * uu + c.f_tab[base + j]
    if has_delta[k]:
        for j in range(mover.shape[0]):
            dest[mover[j]] = delta[k, r, j]


@numba.njit(inline="always", **JIT)
def _slerp_weights(c, k, tt, w0, w1) -> int:
    """The segment row of clip k at time tt and its slerp weights per slot in `w0`, `w1`
    (`_cm_linear`'s arithmetic: u in the tables' dtype, polynomial sin/cos)."""
    lo, hi = c.t_off[k], c.t_off[k + 1]
    s0, s1 = c.seg_off[k], c.seg_off[k + 1]
    i, u = _locate(tt, c.times[lo:hi], c.inv_dt[s0:s1], c.inv_step[k], c.uniform[k])
    i += s0
    w0[0] = u
    uu = w0[0]
    for j in range(w0.shape[0]):
        s, cs = _sin_cos(uu * c.angles[i, j])
        w1[j] = c.inv_sin[i, j] * s
        w0[j] = cs - c.cot[i, j] * s
    return i


@numba.njit(inline="always", **JIT)
def _slerp_keys(c, k, tt, w0, w1, dest):
    """Clip k of tables `c` at time tt into `dest` (4, g)."""
    i = _slerp_weights(c, k, tt, w0, w1)
    for q in range(4):
        for j in range(dest.shape[1]):
            dest[q, j] = w0[j] * c.q0[i, q, j] + w1[j] * c.q1[i, q, j]


@numba.njit(**JIT)
def _weighted_clips_kernel(ct, times, delta, has_delta, mover, e, used, heavy, lin, sca, period, inv_period,
                           has_angle, of, oq):
    """Rows of the blend space: each clip sampled from `ct` (a `ClipTables` as a plain
    tuple: `_as_tuple`) at `times` (K, B) into
    scratch — floats with the mover columns' `delta` (K, B, 6) where `has_delta` — and
    summed as `_weighted_kernel` does (quaternions on the heaviest clip's hemisphere). A
    dead row (heaviest coefficient 0) gets the additive identity; the caller writes the
    rest pose there."""
    c = ClipTables(*ct)
    rows, m = of.shape
    g = oq.shape[2]
    acc = np.empty(m, dtype=of.dtype)
    fref = np.empty((1, m), dtype=of.dtype)    # scratch rows as 1-row blocks: the shared
    fk = np.empty((1, m), dtype=of.dtype)      # row steps index (array, row)
    h = np.empty(1, dtype=of.dtype)
    qacc = np.empty((4, g), dtype=oq.dtype)
    qref3 = np.empty((4, 1, g), dtype=oq.dtype)
    qref = qref3[:, 0]
    w0 = np.empty(g, dtype=oq.dtype)
    w1 = np.empty(g, dtype=oq.dtype)
    zero = e.dtype.type(0.0)
    for r in range(rows):
        hk = heavy[r]
        if not e[r, hk] > zero:
            dead_row(of, oq, r, lin, sca)
            continue
        # -- floats: each clip's row sampled into scratch, then `_weighted_kernel`'s sums
        _clip_floats(c, hk, times[hk, r], delta, has_delta, mover, r, h, fref[0])
        for j in range(m):
            acc[j] = zero
        for u in range(used.shape[0]):
            k = used[u]
            ek = e[r, k]
            if ek == zero:
                continue
            if k == hk:
                add_floats(acc, fref, 0, fref, 0, ek, lin, sca, period, inv_period, has_angle)
            else:
                _clip_floats(c, k, times[k, r], delta, has_delta, mover, r, h, fk[0])
                add_floats(acc, fk, 0, fref, 0, ek, lin, sca, period, inv_period, has_angle)
        finish_floats(acc, fref, 0, lin, sca, has_angle, of, r)
        # -- quaternions: normalised Σ e·±q on the heaviest clip's hemisphere
        if g == 0:
            continue
        _slerp_keys(c, hk, times[hk, r], w0, w1, qref)
        for q in range(4):
            for s in range(g):
                qacc[q, s] = zero
        for u in range(used.shape[0]):
            k = used[u]
            ek = e[r, k]
            if ek == zero:
                continue
            if k == hk:
                add_quats(qacc, qref3, 0, qref3, 0, ek)
                continue
            # Sampled and summed in one loop (`add_quats` with the slerp inlined): the
            # sample never leaves registers.
            i = _slerp_weights(c, k, times[k, r], w0, w1)
            for s in range(g):
                a, b = w0[s], w1[s]
                qw = a * c.q0[i, 0, s] + b * c.q1[i, 0, s]
                qx = a * c.q0[i, 1, s] + b * c.q1[i, 1, s]
                qy = a * c.q0[i, 2, s] + b * c.q1[i, 2, s]
                qz = a * c.q0[i, 3, s] + b * c.q1[i, 3, s]
                d = qw * qref[0, s]
                d += qx * qref[1, s]
                d += qy * qref[2, s]
                d += qz * qref[3, s]
                coef = np.copysign(ek, d)
                qacc[0, s] += coef * qw
                qacc[1, s] += coef * qx
                qacc[2, s] += coef * qy
                qacc[3, s] += coef * qz
        normalized_row(qacc, oq, r)


@numba.njit(**JIT)
def _combined_clips_kernel(ct, times, delta, has_delta, mover, e, used, heavy, dead, lin, sca, period, inv_period,
                           has_angle, out_rows, full, alpha, fc_lin, fc_sca, fc, slots, rest_f, rest_q, of, oq):
    """`_weighted_clips_kernel` on a `combine` mask only, combined into the combine's
    result: `ct` holds the mask's `slots` only (`mask_tables`); row r of the blend space
    is computed as `_weighted_clips_kernel` computes it (the additive identity when its
    heaviest coefficient is 0, the rest pose where `dead`) into scratch — all floats (a
    few), the mask's slots — then `blend.combine`'s step into row ``out_rows[r]`` of
    `of` / `oq`: where `full`, the mask's float columns `fc` and slots are copied; else
    rows with ``alpha > 0`` (alpha indexed by the output row) lerp the columns by kind
    (`fc_lin`, `fc_sca`) and slerp the slots from the result to the part (`fast.blend.
    _combine_kernel`'s arithmetic), and the others are left alone."""
    c = ClipTables(*ct)
    rows = out_rows.shape[0]
    m = of.shape[1]
    g = slots.shape[0]
    acc = np.empty(m, dtype=of.dtype)
    fref = np.empty((1, m), dtype=of.dtype)
    fk = np.empty((1, m), dtype=of.dtype)
    pf = np.empty((1, m), dtype=of.dtype)      # the part's row: all floats, the mask's slots
    pq = np.empty((4, 1, g), dtype=oq.dtype)
    h = np.empty(1, dtype=of.dtype)
    qacc = np.empty((4, g), dtype=oq.dtype)
    qref3 = np.empty((4, 1, g), dtype=oq.dtype)
    qref = qref3[:, 0]
    w0 = np.empty(g, dtype=oq.dtype)
    w1 = np.empty(g, dtype=oq.dtype)
    zero = e.dtype.type(0.0)
    a = zero
    for r in range(rows):
        ro = out_rows[r]
        if not full:
            a = alpha[ro]
            if not a > zero:
                continue
        hk = heavy[r]
        if not e[r, hk] > zero:
            dead_row(pf, pq, 0, lin, sca)
            if dead[r]:
                for j in range(m):
                    pf[0, j] = rest_f[j]
                for q in range(4):
                    for s in range(g):
                        pq[q, 0, s] = rest_q[q, s]
        else:
            # -- the part's row: `_weighted_clips_kernel`'s body, into scratch. A copy, not
            # inline helpers shared by both kernels: with those, the whole-pose kernel ran
            # 1.3-1.5x slower (numba 0.68; the same arithmetic, so not kept).
            _clip_floats(c, hk, times[hk, r], delta, has_delta, mover, r, h, fref[0])
            for j in range(m):
                acc[j] = zero
            for u in range(used.shape[0]):
                k = used[u]
                ek = e[r, k]
                if ek == zero:
                    continue
                if k == hk:
                    add_floats(acc, fref, 0, fref, 0, ek, lin, sca, period, inv_period, has_angle)
                else:
                    _clip_floats(c, k, times[k, r], delta, has_delta, mover, r, h, fk[0])
                    add_floats(acc, fk, 0, fref, 0, ek, lin, sca, period, inv_period, has_angle)
            finish_floats(acc, fref, 0, lin, sca, has_angle, pf, 0)
            if g:
                _slerp_keys(c, hk, times[hk, r], w0, w1, qref)
                for q in range(4):
                    for s in range(g):
                        qacc[q, s] = zero
                for u in range(used.shape[0]):
                    k = used[u]
                    ek = e[r, k]
                    if ek == zero:
                        continue
                    if k == hk:
                        add_quats(qacc, qref3, 0, qref3, 0, ek)
                        continue
                    i = _slerp_weights(c, k, times[k, r], w0, w1)
                    for s in range(g):
                        wa, wb = w0[s], w1[s]
                        qw = wa * c.q0[i, 0, s] + wb * c.q1[i, 0, s]
                        qx = wa * c.q0[i, 1, s] + wb * c.q1[i, 1, s]
                        qy = wa * c.q0[i, 2, s] + wb * c.q1[i, 2, s]
                        qz = wa * c.q0[i, 3, s] + wb * c.q1[i, 3, s]
                        d = qw * qref[0, s]
                        d += qx * qref[1, s]
                        d += qy * qref[2, s]
                        d += qz * qref[3, s]
                        coef = np.copysign(ek, d)
                        qacc[0, s] += coef * qw
                        qacc[1, s] += coef * qx
                        qacc[2, s] += coef * qy
                        qacc[3, s] += coef * qz
                normalized_row(qacc, pq, 0)
        # -- `blend.combine`'s step for the part
        if full:
            for j in range(fc.shape[0]):
                of[ro, fc[j]] = pf[0, fc[j]]
            for q in range(4):
                for s in range(g):
                    oq[q, ro, slots[s]] = pq[q, 0, s]
            continue
        _lerp_floats(of, pf, ro, 0, a, fc_lin, fc_sca, period, inv_period, has_angle, of, ro)
        # `fast.blend._slerp_row` from the result's row ro to the part's row
        for s in range(g):
            t = slots[s]
            d = oq[0, ro, t] * pq[0, 0, s]
            d += oq[1, ro, t] * pq[1, 0, s]
            d += oq[2, ro, t] * pq[2, 0, s]
            d += oq[3, ro, t] * pq[3, 0, s]
            w0[s] = d
        for s in range(g):
            u0, u1 = slerp_weights(w0[s], a)
            w0[s] = u0
            w1[s] = u1
        for q in range(4):
            for s in range(g):
                t = slots[s]
                oq[q, ro, t] = w0[s] * oq[q, ro, t] + w1[s] * pq[q, 0, s]


_NO_ALPHA = {np.dtype(t): np.zeros(0, dtype=t) for t in (np.float64, np.float32)}   # `full`: alpha not read


def _mask_plan(layout: PoseLayout, mask: MaskIndices, dtype: np.dtype) -> tuple:
    """A combine mask for `_combined_clips_kernel` (cached on the mask per dtype): its
    float columns and quaternion slots, its columns' lerp kinds (`fast.blend._columns`),
    the rest floats and the rest quaternions of its slots ((4, n) planes)."""
    cache = mask.__dict__.setdefault("_fused_plan", {})
    held = cache.get(dtype)
    if held is None:
        fc = np.ascontiguousarray(mask.floats, dtype=np.intp)
        slots = np.ascontiguousarray(mask.quats, dtype=np.intp)
        c = layout.constants(dtype)
        rest_q = np.ascontiguousarray(np.asarray(c["rest_quats"], dtype=dtype)[slots].T)
        held = cache[dtype] = (fc, slots, *_columns(layout, fc)[:2],
                               np.ascontiguousarray(c["rest_floats"], dtype=dtype), rest_q)
    return held


def weighted_clips(layout: PoseLayout, tables: ClipTables, times: np.ndarray, delta: np.ndarray,
                   has_delta: np.ndarray, e: np.ndarray, used: Sequence[int], heavy: np.ndarray, out: Pose, *,
                   mask: MaskIndices | None = None, rows: np.ndarray | None = None, alpha: np.ndarray | None = None,
                   dead: np.ndarray | None = None) -> bool:
    """The weighted mean of K clips sampled from `tables` at `times` (K, B) source times
    (already wrapped) into `out`; `delta` (K, B, 6) float64 the root-motion change that
    goes to the layout's mover columns of the clips flagged in `has_delta` (K,) — any
    3-D float64 array when none is flagged (it is not read). `e`
    (B, K) effective coefficients in the pose dtype, `heavy` (B,) the heaviest input per
    row, `used` the inputs with any non-zero coefficient; clip k is read only on rows
    where ``e[:, k] > 0``. False (nothing written) for a case it does not handle: the
    caller samples the players instead.

    With `mask`, the blend space is the one part of a `combine`, `out` the combine's
    result (holding the base) and `tables` restricted to the mask's slots
    (`mask_tables`; tables cut to other slots, or uncut, are declined): `blend.combine`'s step for the part is done here, on the mask's
    float columns and quaternion slots only (the others are never computed). Row r of
    the blend space is row ``rows[r]`` (intp (B,)) of `out`; `dead` (B,) marks its
    rest-pose rows. The masked columns are copied where `alpha` is None (α = 1 on every
    row), else lerped / slerped by ``alpha[rows[r]]`` (`out`'s length, the pose dtype)
    where it is > 0 (`fast.blend.combine_part`'s arithmetic) and left alone elsewhere.
    The crowd's aim grid so skips 14 of its 64 slots and the copy of the other 50 into
    the base (docs/performance.md)."""
    dtype = out.floats.dtype
    batch, kk = e.shape
    if not used or out.quats.dtype != dtype or e.dtype != dtype:
        return False
    static = _static_plan(layout, tables, mask, dtype)
    if static is None:
        return False
    width, ct, lin, sca, has_angle, period, inv_period, mover, mask_plan = static
    if (times.shape != (kk, batch) or times.dtype != np.float64 or tables.t_off.shape[0] != kk + 1
            or out.quats.shape[2:] != (4,) or out.floats.shape[1:] != (layout.num_floats,)
            or delta.ndim != 3 or delta.dtype != np.float64 or has_delta.shape != (kk,)
            or (has_delta.any() and (delta.shape != (kk, batch, mover.shape[0]) or (mover < 0).any()))):
        return False
    heavy = np.asarray(heavy)
    if heavy.shape != (batch,) or heavy.dtype.kind not in "iu":
        return False
    used = np.asarray(used, dtype=np.intp)
    has_delta = has_delta.astype(np.bool_)
    if mask is None:
        if out.floats.shape[0] != batch or out.quats.shape[1] != width:
            return False
        _weighted_clips_kernel(ct, times, delta, has_delta, mover, e, used, heavy, lin, sca, period,
                               inv_period, has_angle, out.floats, _planes(out.quats))
        return True
    size = out.floats.shape[0]
    if (rows is None or dead is None or rows.shape != (batch,) or rows.dtype != np.intp
            or out.quats.shape[:2] != (size, layout.num_quats) or dead.shape != (batch,)
            or (alpha is not None and (alpha.shape != (size,) or alpha.dtype != dtype))
            or (batch and (rows.min() < 0 or rows.max() >= size))):
        return False
    fc, slots, fc_lin, fc_sca, rest_f, rest_q = mask_plan
    _combined_clips_kernel(ct, times, delta, has_delta, mover, e, used, heavy, dead.astype(np.bool_),
                           lin, sca, period, inv_period, has_angle, rows, alpha is None,
                           _NO_ALPHA[dtype] if alpha is None else alpha, fc_lin, fc_sca, fc, slots,
                           rest_f, rest_q, out.floats, _planes(out.quats))
    return True


def _static_plan(layout: PoseLayout, tables: ClipTables, mask: MaskIndices | None, dtype: np.dtype) -> tuple | None:
    """What `weighted_clips` checks and derives from its layout, tables and mask alone —
    None when they do not go together (tables in another dtype or of other floats, cut
    to other slots than the mask's, a mask slot out of range) — else ``(width, tables as
    a plain tuple, lin, sca, has_angle, period, inv_period, mover columns, the mask's
    `_mask_plan` or None)``. Kept per layout for the last tables and mask seen with
    them: 9-12 µs of a call at N = 1, and numba types a plain tuple of arrays 4 µs
    faster than the NamedTuple."""
    key = ("fast.fused.static", id(tables), id(mask), dtype)
    held = layout._cache.get(key)
    if held is not None and held[0] is tables and held[1] is mask:
        return held[2]
    plan = None
    width = tables.q0.shape[2]
    ok = (tables.q0.dtype == dtype and tables.rest.dtype == dtype
          and tables.rest.shape == (tables.t_off.shape[0] - 1, layout.num_floats))
    if ok and mask is None:
        ok = tables.slots is None
    elif ok:
        # Tables cut to another mask of as many slots would give that mask's joints here.
        cut = tables.slots
        ok = cut is not None and np.asarray(mask.quats).shape[0] == width and (
            cut is mask.quats or np.array_equal(cut, mask.quats))
    if ok:
        mask_plan = None
        if mask is not None:
            mask_plan = _mask_plan(layout, mask, dtype)
            slots = mask_plan[1]
            ok = not slots.size or (slots.min() >= 0 and slots.max() < layout.num_quats)
        if ok:
            lin, sca, has_angle = _columns(layout)
            period, inv_period = _periods(layout, dtype)
            plan = (width, tuple(tables), lin, sca, has_angle, period, inv_period, layout.mover_columns, mask_plan)
    layout._cache[key] = (tables, mask, plan)
    return plan


# ---------------------------------------------------------------------------------------
# The weight rules of a fused blend space
# ---------------------------------------------------------------------------------------

@numba.njit(**JIT)
def _blend_plan_kernel(p_time, p_loops, p_done, players, rows, start, end, duration, cycle, loops, stops,
                       coeffs, nz, times, ws, ef, out_w, dead, heavy, used):
    """`runtime.evaluate._fused_inputs` (times, weights) and `ws = w.T * nz`, then
    `fast.blend._weight_plan_kernel`; False (as soon as it is seen) where a cycling
    clip's time lies outside its range, which numpy's wrap handles."""
    kk = players.shape[0]
    for k in range(kk):
        pid = players[k]
        s0, e0, dur = start[k], end[k], duration[k]
        lp, cy, stp = loops[k], cycle[k], stops[k]
        for r in range(rows.shape[0]):
            i = rows[r]
            t = p_time[pid, i]
            if lp:
                t = p_loops[pid, i] * dur + t
            t = s0 + t
            if cy and (t < s0 or t > e0):
                return False
            times[k, r] = t
            w = 0.0 if (stp and p_done[pid, i]) else 1.0
            ws[r, k] = w * (1.0 if nz[r, k] else 0.0)
    _weight_plan_kernel(coeffs, ws, ef, out_w, dead, heavy, used)
    return True


def blend_plan(p_time: np.ndarray, p_loops: np.ndarray, p_done: np.ndarray, players: np.ndarray,
               rows: np.ndarray, start: np.ndarray, end: np.ndarray, duration: np.ndarray, cycle: np.ndarray,
               loops: np.ndarray, stops: np.ndarray, coeffs: np.ndarray, nz: np.ndarray, dtype) -> tuple | None:
    """A fused blend space's weight rules on `rows` in one compiled pass:
    ``(times, ws, e, out_weight, dead, used, heavy)`` — the K clips' source times
    (K, m) from the players' times, loops and done flags (`runtime.evaluate.
    _fused_inputs`: loops × duration + time, + start), the players' weights times the
    non-zero mask `nz` (m, K), and `blend.weight_plan` of `coeffs` (m, K) and those
    weights — equal bit for bit (the same operations in the same order; a clip is
    stopped where `stops` and its player is done). None, to be left to numpy, when a
    cycling clip's time lies outside [start, end] (the wrap is numpy's), for more than
    128 inputs, or for arrays not of these kinds. At N = 1 it replaces about 30 numpy
    calls per blend space."""
    dtype = np.dtype(dtype)
    kk = players.shape[0]
    m = rows.shape[0]
    if (dtype not in _DTYPES or kk > 128 or coeffs.shape != (m, kk) or coeffs.dtype != np.float64
            or nz.shape != (m, kk) or nz.dtype != np.bool_ or rows.dtype != np.intp or players.dtype != np.intp
            or p_time.dtype != np.float64 or p_done.dtype != np.bool_ or p_loops.dtype.kind not in "iu"):
        return None
    times = np.empty((kk, m))
    ws = np.empty((m, kk))
    ef = np.empty((m, kk), dtype=dtype)
    out_w = np.empty(m)
    dead = np.empty(m, dtype=np.bool_)
    heavy = np.empty(m, dtype=np.intp)
    used = np.empty(kk, dtype=np.uint8)
    if not _blend_plan_kernel(p_time, p_loops, p_done, players, rows, start, end, duration, cycle, loops, stops,
                              coeffs, nz, times, ws, ef, out_w, dead, heavy, used):
        return None
    cols = np.flatnonzero(used).tolist()
    return times, ws, ef, out_w, dead, cols, heavy if cols else None
