"""Compiled arithmetic cores of the blend nodes (`graphrt.runtime.blend` is the reference).

Each public function does the float and quaternion arithmetic of one node in a single
compiled loop over rows (instances) × columns / slots, row by row, writing the result
straight into `out` — no temporaries of the batch's size. `out` may be an input: every
element of a row, and every quaternion's four components, is read before it is written.

- `lerp_pose` — `blend._float_lerp` (lerp by kind: angles the short way, scale
  geometrically) and `kernels.qslerp`: the core of dissolve / bilinear / trilinear;
- `additive` — `blend._additive`: base ⊕ f·delta (add, add_scale); with `clip=` the
  delta is a clip sampled in the same call (the crowd's lean);
- `weighted_pose` — `_weighted_floats` and `_weighted_quats` of `blend.weighted`
  (the blendspace mean, angles about the heaviest input, quaternions on its hemisphere);
- `combine_part` — the partial-alpha branch of `blend.combine` for one masked part.

Every function returns True when it has written the result, or False without writing
anything when the case is not one it handles (a dtype other than float32/float64, arrays
of different dtypes or shapes, inputs of different memory layouts for `weighted_pose`);
the caller then runs the numpy reference. The weight rules (absent inputs, dead rows)
stay with the caller.

Arithmetic runs in the pose dtype with the reference's special cases and, where it
decides a branch (angle wrap ``d − period·rint(d·inv_period)``, ``sin θ = 0``, ``|v| <
1e-12``), its order of operations; arccos, atan2, sines and cosines come from
polynomials (`graphrt.fast._math`), so results agree with numpy to rounding (1e-12 in
float64, 2e-6 in float32). Slerp factors (`lerp_pose` t, `combine_part` alpha) must lie
in [0, 1], as the nodes clamp them: the slerp polynomial covers tθ in [0, π/2] only.
Scale-kind columns call libm (pow, log, exp) per value unless the values are constant
or 1, so layouts with many animated scales gain little.

A call costs about 4 µs of dispatch (10 µs for `weighted_pose`, which builds the
tuples of its inputs); each distinct combination of dtype, memory orders and (for
`weighted_pose`) K is compiled once and cached on disk.
"""
from __future__ import annotations

import math
from typing import Sequence

import numba
import numpy as np

from ..pose import Pose
from ..runtime.layout import KIND_ANGLE, KIND_SCALE, PoseLayout
from ._math import JIT, geo_lerp, qmul, qpow, qpow_within_one, sign, slerp_weights, wrap
from .sampling import ClipSampler, _clip_kernel

__all__ = ["lerp_pose", "additive", "weighted_pose", "combine_part", "normalize_coefficients", "weight_plan"]

_DTYPES = (np.dtype(np.float64), np.dtype(np.float32))


# ---------------------------------------------------------------------------------------
# Kernels
# ---------------------------------------------------------------------------------------
# Float columns reach the kernels as two index arrays: `lin` (linear and angle kinds:
# ``a + wrap(b − a)·t``, the wrap applied to every one of them when the layout has
# angles, as the reference does — period 0 leaves linear columns alone) and `sca` (scale
# kind: geometric). Loops over one kind have no per-column branch, so they vectorise.

@numba.njit(inline="always", **JIT)
def _lerp_floats(af, bf, ra, rb, tt, lin, sca, period, inv_period, has_angle, of, ro):
    """Row `ro` of `of` = the by-kind lerp of row `ra` of `af` and `rb` of `bf`."""
    for i in range(lin.shape[0]):
        j = lin[i]
        av = af[ra, j]
        d = bf[rb, j] - av
        if has_angle:
            d = wrap(d, period[j], inv_period[j])
        of[ro, j] = av + d * tt
    for i in range(sca.shape[0]):
        j = sca[i]
        of[ro, j] = geo_lerp(af[ra, j], bf[rb, j], tt)


# Quaternion arrays reach the kernels as component planes ``q[c, r, s]`` (the (4, B, N)
# view `_planes`): C-contiguous for component-major poses, so numba compiles unit-stride
# loops for them. Each slerp runs in three passes over a row's slots — dot products,
# weights (branch-free, vectorised: the expensive part), combination — through scratch
# rows allocated once per call.

@numba.njit(inline="always", **JIT)
def _slerp_row(aq, bq, r, rb, slots, tt, oq, dots, w0s, w1s):
    """``oq[:, rb, s] = slerp(aq[:, r, s], bq[:, rb, s], tt)`` for the slots `slots` (an
    index array, or None for all): row r of a with row rb of b (often r) into row rb.
    `oq` may be `aq` or `bq`."""
    n = dots.shape[0] if slots is None else slots.shape[0]
    for i in range(n):
        s = i if slots is None else slots[i]
        d = aq[0, r, s] * bq[0, rb, s]
        d += aq[1, r, s] * bq[1, rb, s]
        d += aq[2, r, s] * bq[2, rb, s]
        d += aq[3, r, s] * bq[3, rb, s]
        dots[i] = d
    for i in range(n):
        w0, w1 = slerp_weights(dots[i], tt)
        w0s[i] = w0
        w1s[i] = w1
    for c in range(4):
        for i in range(n):
            s = i if slots is None else slots[i]
            oq[c, rb, s] = w0s[i] * aq[c, r, s] + w1s[i] * bq[c, rb, s]


@numba.njit(**JIT)
def _lerp_kernel(af, bf, aq, bq, t, lin, sca, period, inv_period, has_angle, of, oq):
    rows = af.shape[0]
    n = aq.shape[2]
    dots = np.empty(n, dtype=oq.dtype)
    w0s = np.empty(n, dtype=oq.dtype)
    w1s = np.empty(n, dtype=oq.dtype)
    for r in range(rows):
        tt = t[r]
        _lerp_floats(af, bf, r, r, tt, lin, sca, period, inv_period, has_angle, of, r)
        _slerp_row(aq, bq, r, r, None, tt, oq, dots, w0s, w1s)


@numba.njit(**JIT)
def _lerp_rows_kernel(af, bf, aq, bq, t, brow, lin, sca, period, inv_period, has_angle, of, oq):
    """`_lerp_kernel` of row r of a with row ``brow[r]`` of b into row ``brow[r]`` of
    the output (which may be b): `_slerp_row` with b's and the output's row rb."""
    n = aq.shape[2]
    dots = np.empty(n, dtype=oq.dtype)
    w0s = np.empty(n, dtype=oq.dtype)
    w1s = np.empty(n, dtype=oq.dtype)
    for r in range(af.shape[0]):
        tt = t[r]
        rb = brow[r]
        _lerp_floats(af, bf, r, rb, tt, lin, sca, period, inv_period, has_angle, of, rb)
        _slerp_row(aq, bq, r, rb, None, tt, oq, dots, w0s, w1s)


@numba.njit(inline="always", **JIT)
def _qmul_row(bq, br, pq, pr, oq, ro, n):
    """``oq[:, ro, s] = bq[:, br, s] ⊗ pq[:, pr, s]`` for every slot s (inputs read first)."""
    for s in range(n):
        w, x, y, z = qmul(bq[0, br, s], bq[1, br, s], bq[2, br, s], bq[3, br, s],
                          pq[0, pr, s], pq[1, pr, s], pq[2, pr, s], pq[3, pr, s])
        oq[0, ro, s] = w
        oq[1, ro, s] = x
        oq[2, ro, s] = y
        oq[3, ro, s] = z


@numba.njit(inline="always", **JIT)
def _additive_row(bf, df, bq, dq, f, r, lin, sca, of, oq, ro, powed):
    """Row `ro` of `of`/`oq` = row `r` of base ⊕ f·delta. With a factor, the row's
    ``delta^f`` goes to the scratch row `powed` first (the branch-free, vectorised
    pass), then ``base ⊗`` it."""
    n = bq.shape[2]
    if f is None:
        for i in range(lin.shape[0]):
            j = lin[i]
            of[ro, j] = bf[r, j] + df[r, j]
        for i in range(sca.shape[0]):
            j = sca[i]
            of[ro, j] = bf[r, j] * df[r, j]
        _qmul_row(bq, r, dq, r, oq, ro, n)
    else:
        fr = f[r]
        for i in range(lin.shape[0]):
            j = lin[i]
            of[ro, j] = bf[r, j] + df[r, j] * fr
        for i in range(sca.shape[0]):
            j = sca[i]
            dv = df[r, j]
            # |d|^f·sign d; d = 1 (an unscaled delta) gives the base exactly without pow
            of[ro, j] = bf[r, j] if dv == 1.0 else bf[r, j] * (np.power(abs(dv), fr) * sign(dv))
        if abs(fr) <= 1.0:          # the usual factor: the cheaper sines (`qpow_within_one`)
            for s in range(n):
                pw, px, py, pz = qpow_within_one(dq[0, r, s], dq[1, r, s], dq[2, r, s], dq[3, r, s], fr)
                powed[0, 0, s] = pw
                powed[1, 0, s] = px
                powed[2, 0, s] = py
                powed[3, 0, s] = pz
        else:
            for s in range(n):
                pw, px, py, pz = qpow(dq[0, r, s], dq[1, r, s], dq[2, r, s], dq[3, r, s], fr)
                powed[0, 0, s] = pw
                powed[1, 0, s] = px
                powed[2, 0, s] = py
                powed[3, 0, s] = pz
        _qmul_row(bq, r, powed, 0, oq, ro, n)


@numba.njit(**JIT)
def _additive_kernel(bf, df, bq, dq, f, lin, sca, of, oq, orow, split, of2, oq2):
    """Rows ``r < split`` go to row ``orow[r]`` of `of`/`oq` (row r when `orow` is None),
    the others to row ``orow[r]`` of `of2`/`oq2`."""
    rows = bf.shape[0]
    powed = np.empty((4, 1, bq.shape[2]), dtype=oq.dtype)
    if orow is None:
        for r in range(rows):
            _additive_row(bf, df, bq, dq, f, r, lin, sca, of, oq, r, powed)
    else:
        for r in range(split):
            _additive_row(bf, df, bq, dq, f, r, lin, sca, of, oq, orow[r], powed)
        for r in range(split, rows):
            _additive_row(bf, df, bq, dq, f, r, lin, sca, of2, oq2, orow[r], powed)


@numba.njit(**JIT)
def _additive_clip_kernel(meta, layout, rest, f_times, f_inv_dt, f_keys, f_table, q_times, q_inv_dt, q_keys_t,
                          q_seg, t, no_rows, bf, df, bq, dq, f, lin, sca, of, oq, orow, split, of2, oq2):
    """`_clip_kernel` into the scratch delta df/dq, then `_additive_kernel` (its
    arguments follow the clip's tables and times): one dispatch for a clip played into
    add/add_scale. False, nothing written, when the clip kernel declines."""
    if not _clip_kernel(meta, layout, rest, f_times, f_inv_dt, f_keys, f_table, q_times, q_inv_dt, q_keys_t,
                        q_seg, t, no_rows, False, df, dq):
        return False
    _additive_kernel(bf, df, bq, dq, f, lin, sca, of, oq, orow, split, of2, oq2)
    return True


# The row steps of a weighted mean (blend spaces), shared with `graphrt.fast.fused`: the
# sums run in scratch rows, inputs in index order, quaternions on the heaviest input's
# hemisphere — the order `blend._weighted_floats` / `_weighted_quats` fix.

@numba.njit(inline="always", **JIT)
def dead_row(of, oq, r, lin, sca):
    """Row r of a mean with no weight: the additive identity (0 linear and angle floats,
    1 scale floats, identity quaternions; the caller writes the rest pose there)."""
    for i in range(lin.shape[0]):
        of[r, lin[i]] = 0.0
    for i in range(sca.shape[0]):
        of[r, sca[i]] = 1.0
    for s in range(oq.shape[2]):
        oq[0, r, s] = 1.0
        oq[1, r, s] = 0.0
        oq[2, r, s] = 0.0
        oq[3, r, s] = 0.0


@numba.njit(inline="always", **JIT)
def add_floats(acc, x, xr, ref, rr, ek, lin, sca, period, inv_period, has_angle):
    """``acc += e·x[xr]`` for one input's float row: linear columns Σ e·x, with angles
    Σ e·wrap(x − ref[rr]), scale columns Σ e·log x (log 1 = 0 adds nothing). Rows are
    passed as (array, row) so no view is made per row (views cost 2× in this loop)."""
    zero = acc.dtype.type(0.0)
    if has_angle:
        for i in range(lin.shape[0]):
            j = lin[i]
            acc[j] += wrap(x[xr, j] - ref[rr, j], period[j], inv_period[j]) * ek
    else:
        for i in range(lin.shape[0]):
            j = lin[i]
            acc[j] += x[xr, j] * ek
    for i in range(sca.shape[0]):
        j = sca[i]
        v = x[xr, j]
        if v > zero and v != 1.0:
            acc[j] += ek * math.log(v)


@numba.njit(inline="always", **JIT)
def finish_floats(acc, ref, rr, lin, sca, has_angle, of, r):
    """Row r of the mean's floats from the sums: `ref[rr]` added back where angles were
    taken relative to it, exp of the scale columns' log sums (exp 0 = 1 exactly)."""
    zero = acc.dtype.type(0.0)
    for i in range(lin.shape[0]):
        j = lin[i]
        of[r, j] = acc[j] + ref[rr, j] if has_angle else acc[j]
    for i in range(sca.shape[0]):
        j = sca[i]
        lg = acc[j]
        of[r, j] = 1.0 if lg == zero else math.exp(lg)


@numba.njit(inline="always", **JIT)
def add_quats(qacc, q, qr, qref, rr, ek):
    """``qacc += ±e·q[:, qr]`` per slot, each on `qref[:, rr]`'s hemisphere (planes
    (4, B, n); rows passed with their arrays, as in `add_floats`)."""
    for s in range(qacc.shape[1]):
        qw, qx, qy, qz = q[0, qr, s], q[1, qr, s], q[2, qr, s], q[3, qr, s]
        d = qw * qref[0, rr, s]
        d += qx * qref[1, rr, s]
        d += qy * qref[2, rr, s]
        d += qz * qref[3, rr, s]
        coef = np.copysign(ek, d)
        qacc[0, s] += coef * qw
        qacc[1, s] += coef * qx
        qacc[2, s] += coef * qy
        qacc[3, s] += coef * qz


@numba.njit(inline="always", **JIT)
def normalized_row(qacc, oq, r):
    """Row r of the mean's quaternions: each slot's sum normalised (identity where it
    is 0)."""
    zero = qacc.dtype.type(0.0)
    one = qacc.dtype.type(1.0)
    for s in range(qacc.shape[1]):
        aw, ax, ay, az = qacc[0, s], qacc[1, s], qacc[2, s], qacc[3, s]
        n2 = aw * aw
        n2 += ax * ax
        n2 += ay * ay
        n2 += az * az
        empty = n2 == zero
        inv = np.divide(one, np.sqrt(one if empty else n2))
        oq[0, r, s] = one if empty else aw * inv
        oq[1, r, s] = zero if empty else ax * inv
        oq[2, r, s] = zero if empty else ay * inv
        oq[3, r, s] = zero if empty else az * inv


@numba.njit(**JIT)
def _weighted_kernel(fl, ql, e, used, heavy, lin, sca, period, inv_period, has_angle, of, oq):
    """`fl` / `ql`: homogeneous tuples of the K inputs' floats and quaternion planes. Per
    row the sums run in small scratch rows (so `out` may be an input); inputs with e = 0
    on a row are skipped there. A row whose heaviest coefficient is 0 (dead: the caller
    writes the rest pose) gets the additive identity without reading any input."""
    rows, m = of.shape
    n = oq.shape[2]
    acc = np.empty(m, dtype=of.dtype)
    qacc = np.empty((4, n), dtype=oq.dtype)
    zero = e.dtype.type(0.0)
    for r in range(rows):
        hk = heavy[r]
        if not e[r, hk] > zero:
            dead_row(of, oq, r, lin, sca)
            continue
        ref = fl[hk]
        for j in range(m):
            acc[j] = zero
        for u in range(used.shape[0]):
            k = used[u]
            ek = e[r, k]
            if ek != zero:
                add_floats(acc, fl[k], r, ref, r, ek, lin, sca, period, inv_period, has_angle)
        finish_floats(acc, ref, r, lin, sca, has_angle, of, r)
        if n == 0:
            continue
        qref = ql[hk]
        for c in range(4):
            for s in range(n):
                qacc[c, s] = zero
        for u in range(used.shape[0]):
            k = used[u]
            ek = e[r, k]
            if ek != zero:
                add_quats(qacc, ql[k], r, qref, r, ek)
        normalized_row(qacc, oq, r)


@numba.njit(**JIT)
def _combine_kernel(rf, pf, rq, pq, lin, sca, qc, alpha, period, inv_period, has_angle):
    rows = rf.shape[0]
    n = qc.shape[0]
    dots = np.empty(n, dtype=rq.dtype)
    w0s = np.empty(n, dtype=rq.dtype)
    w1s = np.empty(n, dtype=rq.dtype)
    zero = alpha.dtype.type(0.0)
    for r in range(rows):
        a = alpha[r]
        if not a > zero:
            continue
        _lerp_floats(rf, pf, r, r, a, lin, sca, period, inv_period, has_angle, rf, r)
        _slerp_row(rq, pq, r, r, qc, a, rq, dots, w0s, w1s)


# The weight rule of the K-input nodes (`blend.normalize_coefficients`), bit for bit: the
# same clips, products and divisions, and row sums in numpy's order (its pairwise sum:
# one running sum below 8 terms, else 8 interleaved partial sums, combined pairwise, then
# the remainder), so pruned and unpruned runs, and both backends, see equal coefficients.

@numba.njit(inline="always", **JIT)
def _row_sum(x, r):
    """``x[r].sum()`` as numpy adds it (`numpy.add.reduce`'s pairwise sum, K ≤ 128)."""
    kk = x.shape[1]
    if kk < 8:
        s = 0.0
        for k in range(kk):
            s += x[r, k]
        return s
    p0, p1, p2, p3 = x[r, 0], x[r, 1], x[r, 2], x[r, 3]
    p4, p5, p6, p7 = x[r, 4], x[r, 5], x[r, 6], x[r, 7]
    i = 8
    while i + 8 <= kk:
        p0 += x[r, i]
        p1 += x[r, i + 1]
        p2 += x[r, i + 2]
        p3 += x[r, i + 3]
        p4 += x[r, i + 4]
        p5 += x[r, i + 5]
        p6 += x[r, i + 6]
        p7 += x[r, i + 7]
        i += 8
    s = ((p0 + p1) + (p2 + p3)) + ((p4 + p5) + (p6 + p7))
    while i < kk:
        s += x[r, i]
        i += 1
    return 0.0 + s


@numba.njit(inline="always", **JIT)
def _normalize_row(c, w, r, wc, e, re, out_w, dead):
    """Row r of `blend.normalize_coefficients`: its e into row `re` of `e`, the output
    weight and dead into row r; `wc` scratch for the row's clipped weights."""
    kk = c.shape[1]
    for k in range(kk):
        # np.clip(x, 0, None): negatives and −0 become +0, NaN stays NaN
        wk = w[r, k]
        wk = 0.0 if wk <= 0.0 else wk
        wc[k] = wk
        ck = c[r, k]
        e[re, k] = (0.0 if ck <= 0.0 else ck) * wk
    total = _row_sum(e, re)
    if total <= 0.0:                 # nothing asked for is present: share by weight
        for k in range(kk):
            e[re, k] = wc[k]
        total = _row_sum(e, re)
    gone = total <= 0.0
    dead[r] = gone
    div = 1.0 if gone else total
    best = 0.0
    for k in range(kk):
        ek = e[re, k] / div
        e[re, k] = ek
        v = wc[k] if ek > 0.0 else 0.0
        best = v if (k == 0 or v > best) else best
    out_w[r] = best


@numba.njit(**JIT)
def _normalize_kernel(c, w, e, out_w, dead):
    wc = np.empty(c.shape[1])
    for r in range(c.shape[0]):
        _normalize_row(c, w, r, wc, e, r, out_w, dead)


@numba.njit(**JIT)
def _weight_plan_kernel(c, w, ef, out_w, dead, heavy, used):
    """`_normalize_kernel` with each row's e in a scratch row (no float64 (B, K) array
    to allocate), written out in the pose dtype (`ef`); plus ``np.argmax`` per row (the
    first largest; the first NaN if any) and the columns with a non-zero (or NaN) e."""
    rows, kk = c.shape
    wc = np.empty(kk)
    e = np.empty((1, kk))
    for k in range(kk):
        used[k] = False
    for r in range(rows):
        _normalize_row(c, w, r, wc, e, 0, out_w, dead)
        nan = False
        for k in range(kk):
            ek = e[0, k]
            ef[r, k] = ek
            used[k] |= ek != 0.0
            nan |= ek != ek
        hk = 0
        if nan:                          # np.argmax: the first NaN
            while e[0, hk] == e[0, hk]:
                hk += 1
        else:
            best = e[0, 0] if kk else 0.0
            for k in range(1, kk):
                if e[0, k] > best:
                    best = e[0, k]
                    hk = k
        heavy[r] = hk


# ---------------------------------------------------------------------------------------
# Wrappers: checks and dtype-consistent arguments, then one kernel call
# ---------------------------------------------------------------------------------------
def _same(dtype: np.dtype, *arrays: np.ndarray) -> bool:
    """Every array has `dtype` (one of the supported two)."""
    return dtype in _DTYPES and all(a.dtype == dtype for a in arrays)


def _poses_ok(dtype: np.dtype, *poses: Pose) -> bool:
    """All poses have the first one's shapes and `dtype` (one of the supported two).
    Plain loops: this runs before every kernel call, where a generator cost 1 µs."""
    if dtype not in _DTYPES:
        return False
    first = poses[0]
    shape_f, shape_q = first.floats.shape, first.quats.shape
    for p in poses:
        f, q = p.floats, p.quats
        if f.shape != shape_f or q.shape != shape_q or f.dtype != dtype or q.dtype != dtype:
            return False
    return True


def _row_vector(x: np.ndarray, batch: int, dtype: np.dtype) -> np.ndarray | None:
    """`x` as a (batch,) array of `dtype` (cast only when needed), None when it is not one."""
    x = np.asarray(x)
    if x.shape != (batch,):
        return None
    return x if x.dtype == dtype else x.astype(dtype)


def _planes(q: np.ndarray) -> np.ndarray:
    """The (4, B, N) component planes of a (B, N, 4) quaternion array (a view)."""
    return q.transpose(2, 0, 1)


def _columns(layout: PoseLayout, cols: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, bool]:
    """``(lin, sca, has_angle)`` of all float columns or of the subset `cols`: the linear
    and angle columns, the scale columns, whether any is an angle. Cached on the layout
    (per subset, by its contents)."""
    key = ("fast.blend.columns", None if cols is None else cols.tobytes())
    hit = layout._cache.get(key)
    if hit is None:
        idx = np.arange(layout.num_floats, dtype=np.intp) if cols is None else cols
        kinds = layout.kinds[idx]
        hit = (np.ascontiguousarray(idx[kinds != KIND_SCALE]), np.ascontiguousarray(idx[kinds == KIND_SCALE]),
               bool(np.any(kinds == KIND_ANGLE)))
        layout._cache[key] = hit
    return hit


def _periods(layout: PoseLayout, dtype: np.dtype) -> tuple[np.ndarray, np.ndarray]:
    c = layout.constants(dtype)
    return c["period"], c["inv_period"]


def lerp_pose(layout: PoseLayout, a: Pose, b: Pose, t: np.ndarray, out: Pose, *,
              rows: np.ndarray | None = None) -> bool:
    """``out = lerp(a, b, t)``: floats by kind (`blend._float_lerp`), quaternions slerp the
    short way (`kernels.qslerp`). `t` (B,) in [0, 1]; `out` may be `a` or `b`.

    With `rows` (intp (B,), distinct), row r of `a` goes with row ``rows[r]`` of `b`
    into row ``rows[r]`` of `out` (which may be `b`, not `a` — an overlap declines;
    both may have any number of rows): a machine's fading rows dissolved in place in its result, without
    gathering them and scattering them back (`blend.dissolve(rows=)`)."""
    dtype = a.floats.dtype
    if rows is None:
        if not _poses_ok(dtype, a, b, out) or a.floats.shape[1] != layout.num_floats:
            return False
    elif (not _poses_ok(dtype, b, out) or not _targets_ok(dtype, a, rows, b)
            or a.floats.shape[1] != layout.num_floats or rows.shape != (a.batch,) or rows.dtype != np.intp
            or a.quats.dtype != dtype or _overlap(out, a)):
        return False
    tv = _row_vector(t, a.batch, dtype)
    if tv is None:
        return False
    lin, sca, has_angle = _columns(layout)
    period, inv_period = _periods(layout, dtype)
    aq, bq, oq = _planes(a.quats), _planes(b.quats), _planes(out.quats)
    if rows is None:
        _lerp_kernel(a.floats, b.floats, aq, bq, tv, lin, sca, period, inv_period, has_angle, out.floats, oq)
    else:
        _lerp_rows_kernel(a.floats, b.floats, aq, bq, tv, rows, lin, sca, period, inv_period, has_angle,
                          out.floats, oq)
    return True


def additive(layout: PoseLayout, base: Pose, delta: Pose, f: np.ndarray | None, out: Pose, *,
             rows: np.ndarray | None = None, split: int | None = None, second: Pose | None = None,
             clip: tuple[ClipSampler, np.ndarray] | None = None) -> bool:
    """``out = base ⊕ f·delta`` (`blend._additive`; f None means 1): floats
    ``base + f·d`` (scale kind ``base·|d|^f·sign d``), quaternions ``base ⊗ delta^f``.
    `out` may be `base` or `delta`.

    With `rows` (intp (B,)), row r of the result goes to row ``rows[r]`` of `out` for
    r < `split` (default B) and of `second` for the others — a state body's output
    straight into its machine's result and fade sources (`blend.Rows`), no scatter
    afterwards. `out` and `second` may have any number of rows then, and must not be
    `base` or `delta` (an overlap declines).

    With `clip` = (sampler, t) the delta is a clip: `sampler` (`graphrt.fast.sampling.
    bind_clip`) at source times t (float64 (B,), before the clip's cycle, as
    `Clip.evaluate` takes them), sampled into `delta` (a component-major scratch pose,
    not `out` nor `second`) in the same compiled call — the values of `Clip.evaluate`
    into `delta` and then this, one dispatch instead of two."""
    dtype = base.floats.dtype
    if not _poses_ok(dtype, base, delta) or base.floats.shape[1] != layout.num_floats:
        return False
    kernel, pre = _additive_kernel, ()
    if clip is not None:
        pre = _clip_arguments(clip, base, delta, out, second)
        if pre is None:
            return False
        kernel = _additive_clip_kernel
    fv = None
    if f is not None:
        fv = _row_vector(f, base.batch, dtype)
        if fv is None:
            return False
    lin, sca, _ = _columns(layout)
    bq, dq = _planes(base.quats), _planes(delta.quats)
    if rows is None:
        if not _poses_ok(dtype, base, out):
            return False
        # (`_additive_kernel` returns None, `_additive_clip_kernel` whether it wrote)
        return kernel(*pre, base.floats, delta.floats, bq, dq, fv, lin, sca, out.floats, _planes(out.quats), None,
                      base.batch, out.floats, _planes(out.quats)) is not False
    batch = base.batch
    split = batch if split is None else split
    second = out if second is None else second
    if (rows.shape != (batch,) or rows.dtype != np.intp or not 0 <= split <= batch
            or not _targets_ok(dtype, base, rows[:split], out) or not _targets_ok(dtype, base, rows[split:], second)
            or _overlap(out, base, delta) or _overlap(second, base, delta)):
        return False
    return kernel(*pre, base.floats, delta.floats, bq, dq, fv, lin, sca, out.floats, _planes(out.quats), rows, split,
                  second.floats, _planes(second.quats)) is not False


def _clip_arguments(clip: tuple[ClipSampler, np.ndarray], base: Pose, delta: Pose, out: Pose,
                    second: Pose | None) -> tuple | None:
    """The leading arguments of `_additive_clip_kernel` for `additive(clip=)`, or None
    when the sampler, its times or the scratch `delta` are not its case."""
    sampler, t = clip
    dq = _planes(delta.quats)
    if (sampler.kernel is not _clip_kernel or sampler.dtype != base.floats.dtype or out is delta
            or second is delta or type(t) is not np.ndarray or t.dtype != np.float64 or t.shape != (base.batch,)
            or not (dq.flags.c_contiguous and dq.flags.writeable and delta.floats.flags.writeable)):
        return None
    return (*sampler.tables, t, _NO_ROWS)


_NO_ROWS = np.zeros(0, dtype=np.intp)


def _overlap(target: Pose, *sources: Pose) -> bool:
    """Whether `target`'s arrays may share memory with a source's (numpy's bounds test:
    cheap, and a false alarm only declines to numpy). A row-targeted kernel writes row
    ``rows[r]`` while it still reads later rows of its sources, so they must not alias."""
    return any(np.may_share_memory(t, x) for src in sources for t in (target.floats, target.quats)
               for x in (src.floats, src.quats))


def _targets_ok(dtype: np.dtype, like: Pose, rows: np.ndarray, target: Pose) -> bool:
    """`target` has `like`'s columns, slots and `dtype`, and `rows` are rows of it."""
    f, q = target.floats, target.quats
    if f.dtype != dtype or q.dtype != dtype or f.shape[1:] != like.floats.shape[1:] \
            or q.shape[1:] != like.quats.shape[1:] or q.shape[0] != f.shape[0]:
        return False
    return rows.shape[0] == 0 or (int(rows.min()) >= 0 and int(rows.max()) < f.shape[0])


def _numba_layout(a: np.ndarray) -> tuple:
    """What numba's type of an array depends on besides dtype and ndim."""
    flags = a.flags
    return ("C" if flags.c_contiguous else "F" if flags.f_contiguous else "A"), flags.writeable, flags.aligned


def _uniform(arrays: list[np.ndarray], used: Sequence[int]) -> tuple[np.ndarray, ...] | None:
    """The K arrays as a tuple numba can index at run time (one array type), or None.
    Inputs outside `used` are never read, so they are replaced by a used one."""
    kind = _numba_layout(arrays[used[0]])
    used_set = set(used)
    items = []
    for k, x in enumerate(arrays):
        if k not in used_set:
            x = arrays[used[0]]
        elif _numba_layout(x) != kind:
            return None
        items.append(x)
    return tuple(items)


def weighted_pose(layout: PoseLayout, poses: Sequence[Pose], e: np.ndarray, used: list[int],
                  heavy: np.ndarray, out: Pose) -> bool:
    """The weighted mean of `blend.weighted` (floats `_weighted_floats`, quaternions
    `_weighted_quats`) written into `out`. `e` (B, K) effective coefficients in the pose
    dtype, `heavy` (B,) the heaviest input of each row, `used` the inputs with any
    non-zero coefficient. Input k is read only on rows where ``e[:, k] > 0``. Rows
    whose coefficients are all 0 get the additive identity (the caller writes the rest
    pose there). Inputs of mixed memory layouts are not handled (False)."""
    if not used:
        return False
    first = poses[used[0]]
    dtype = first.floats.dtype
    batch, kk = first.batch, len(poses)
    if not _poses_ok(dtype, *(poses[k] for k in used), out) or first.floats.shape[1] != layout.num_floats:
        return False
    e = np.asarray(e)
    if e.shape != (batch, kk) or e.dtype != dtype:
        return False
    heavy = np.asarray(heavy)
    if heavy.shape != (batch,) or heavy.dtype.kind not in "iu":
        return False
    fl = _uniform([p.floats for p in poses], used)
    ql = _uniform([_planes(p.quats) for p in poses], used)
    if fl is None or ql is None:
        return False
    lin, sca, has_angle = _columns(layout)
    period, inv_period = _periods(layout, dtype)
    _weighted_kernel(fl, ql, e, np.asarray(used, dtype=np.intp), heavy, lin, sca, period, inv_period,
                     has_angle, out.floats, _planes(out.quats))
    return True


def combine_part(layout: PoseLayout, result: Pose, part: Pose, fc: np.ndarray, qc: np.ndarray,
                 alpha: np.ndarray) -> bool:
    """One part of `blend.combine` with partial alpha, in place in `result`: float columns
    `fc` lerp by kind from result to part by alpha, quaternion slots `qc` slerp; rows with
    ``alpha <= 0`` are left alone and `part` is not read there."""
    dtype = result.floats.dtype
    if not _poses_ok(dtype, result, part) or result.floats.shape[1] != layout.num_floats:
        return False
    av = _row_vector(alpha, result.batch, dtype)
    if av is None:
        return False
    fc = np.asarray(fc, dtype=np.intp)
    qc = np.asarray(qc, dtype=np.intp)
    lin, sca, has_angle = _columns(layout, fc)
    period, inv_period = _periods(layout, dtype)
    _combine_kernel(result.floats, part.floats, _planes(result.quats), _planes(part.quats), lin, sca, qc, av,
                    period, inv_period, has_angle)
    return True


def normalize_coefficients(c: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """`blend.normalize_coefficients` of float64 (B, K) coefficients `c` and weights `w`
    in one pass: ``(e, out_weight, dead)``, equal bit for bit. None (left to numpy) for
    other shapes or dtypes, or K > 128 (numpy's pairwise sum recurses there)."""
    if c.ndim != 2 or c.shape != w.shape or c.dtype != np.float64 or w.dtype != np.float64 or c.shape[1] > 128:
        return None
    batch, kk = c.shape
    e = np.empty((batch, kk))
    out_w = np.empty(batch)
    dead = np.empty(batch, dtype=np.bool_)
    _normalize_kernel(c, w, e, out_w, dead)
    return e, out_w, dead


def weight_plan(c: np.ndarray, w: np.ndarray, dtype: np.dtype) -> tuple | None:
    """`blend.weight_plan` in one pass: ``(coefficients in dtype, out_weight, dead,
    used, heavy)``, equal bit for bit; None where `normalize_coefficients` declines or
    for a dtype other than float32/float64."""
    dtype = np.dtype(dtype)
    if (c.ndim != 2 or c.shape != w.shape or c.dtype != np.float64 or w.dtype != np.float64
            or c.shape[1] > 128 or dtype not in _DTYPES):
        return None
    batch, kk = c.shape
    ef = np.empty((batch, kk), dtype=dtype)
    out_w = np.empty(batch)
    dead = np.empty(batch, dtype=np.bool_)
    heavy = np.empty(batch, dtype=np.intp)
    used = np.empty(kk, dtype=np.bool_)
    _weight_plan_kernel(c, w, ef, out_w, dead, heavy, used.view(np.uint8))
    cols = np.flatnonzero(used).tolist()
    return ef, out_w, dead, cols, heavy if cols else None
