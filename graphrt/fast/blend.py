"""Compiled arithmetic cores of the blend nodes (`graphrt.runtime.blend` is the reference).

Each public function does the float and quaternion arithmetic of one node in a single
compiled loop over rows (instances) × columns / slots, reading every element of its
inputs once and writing the result straight into `out` (which may be an input: each
element, and each quaternion's four components, is read before it is written):

- `lerp_pose` — `blend._float_lerp` (lerp by kind: angles the short way, scale
  geometrically) and `kernels.qslerp`: the core of dissolve / bilinear / trilinear;
- `additive` — `blend._additive`: base ⊕ f·delta (add, add_scale);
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
1e-12``), its order of operations; sines and cosines come from polynomials
(`graphrt.fast._math`), so results agree with numpy to rounding (1e-12 in float64,
2e-6 in float32).
"""
from __future__ import annotations

import math
from typing import Sequence

import numba
import numpy as np

from ..pose import Pose
from ..runtime.layout import KIND_ANGLE, KIND_SCALE, PoseLayout
from ._math import JIT, geo_lerp, like, qmul, qpow, sign, slerp_weights, wrap

__all__ = ["lerp_pose", "additive", "weighted_pose", "combine_part"]

_DTYPES = (np.dtype(np.float64), np.dtype(np.float32))


# ---------------------------------------------------------------------------------------
# Kernels
# ---------------------------------------------------------------------------------------
@numba.njit(**JIT)
def _lerp_float(av, bv, tt, kind, period, inv_period, has_angle):
    """One float of `_float_lerp`: geometric for scale kind, else ``a + wrap(b − a)·t``."""
    if kind == KIND_SCALE:
        return geo_lerp(av, bv, tt)
    d = bv - av
    if has_angle:
        d = wrap(d, period, inv_period)
    return av + d * tt


@numba.njit(**JIT)
def _slerp_into(a, b, r, ia, ib, io, tt, out):
    """``out[r, io] = slerp(a[r, ia], b[r, ib], tt)`` (every component read first)."""
    aw, ax, ay, az = a[r, ia, 0], a[r, ia, 1], a[r, ia, 2], a[r, ia, 3]
    bw, bx, by, bz = b[r, ib, 0], b[r, ib, 1], b[r, ib, 2], b[r, ib, 3]
    d = aw * bw
    d += ax * bx
    d += ay * by
    d += az * bz
    w0, w1 = slerp_weights(d, tt)
    out[r, io, 0] = w0 * aw + w1 * bw
    out[r, io, 1] = w0 * ax + w1 * bx
    out[r, io, 2] = w0 * ay + w1 * by
    out[r, io, 3] = w0 * az + w1 * bz


@numba.njit(**JIT)
def _lerp_kernel(af, bf, aq, bq, t, kinds, period, inv_period, has_angle, of, oq):
    rows, m = af.shape
    n = aq.shape[1]
    for r in range(rows):
        tt = t[r]
        for j in range(m):
            of[r, j] = _lerp_float(af[r, j], bf[r, j], tt, kinds[j], period[j], inv_period[j], has_angle)
        for s in range(n):
            _slerp_into(aq, bq, r, s, s, s, tt, oq)


@numba.njit(**JIT)
def _additive_kernel(bf, df, bq, dq, f, kinds, of, oq):
    rows, m = bf.shape
    n = bq.shape[1]
    for r in range(rows):
        if f is None:
            for j in range(m):
                if kinds[j] == KIND_SCALE:
                    of[r, j] = bf[r, j] * df[r, j]
                else:
                    of[r, j] = bf[r, j] + df[r, j]
            for s in range(n):
                w, x, y, z = qmul(bq[r, s, 0], bq[r, s, 1], bq[r, s, 2], bq[r, s, 3],
                                  dq[r, s, 0], dq[r, s, 1], dq[r, s, 2], dq[r, s, 3])
                oq[r, s, 0] = w
                oq[r, s, 1] = x
                oq[r, s, 2] = y
                oq[r, s, 3] = z
        else:
            fr = f[r]
            for j in range(m):
                dv = df[r, j]
                if kinds[j] == KIND_SCALE:
                    of[r, j] = bf[r, j] * (np.power(abs(dv), fr) * sign(dv))
                else:
                    of[r, j] = bf[r, j] + dv * fr
            for s in range(n):
                pw, px, py, pz = qpow(dq[r, s, 0], dq[r, s, 1], dq[r, s, 2], dq[r, s, 3], fr)
                w, x, y, z = qmul(bq[r, s, 0], bq[r, s, 1], bq[r, s, 2], bq[r, s, 3], pw, px, py, pz)
                oq[r, s, 0] = w
                oq[r, s, 1] = x
                oq[r, s, 2] = y
                oq[r, s, 3] = z


@numba.njit(**JIT)
def _weighted_kernel(fl, ql, e, used, heavy, kinds, period, inv_period, has_angle, of, oq):
    """`fl` / `ql`: homogeneous tuples of the K inputs' floats and quats. Per row the sums
    run in two small scratch rows (so `out` may be an input); inputs with e = 0 on a
    row are skipped there. A row whose heaviest coefficient is 0 (dead: the caller
    writes the rest pose) gets the additive identity without reading any input."""
    rows, m = of.shape
    n = oq.shape[1]
    acc = np.empty(m, dtype=of.dtype)
    qacc = np.empty((n, 4), dtype=oq.dtype)
    zero = e.dtype.type(0.0)
    for r in range(rows):
        hk = heavy[r]
        if not e[r, hk] > 0:
            for j in range(m):
                of[r, j] = 1.0 if kinds[j] == KIND_SCALE else 0.0
            for s in range(n):
                oq[r, s, 0] = 1.0
                oq[r, s, 1] = 0.0
                oq[r, s, 2] = 0.0
                oq[r, s, 3] = 0.0
            continue
        # -- floats: Σ e·x (linear), Σ e·wrap(x − ref) + ref (with angles), exp Σ e·log x (scale)
        ref = fl[hk]
        for j in range(m):
            acc[j] = zero
        for i in range(used.shape[0]):
            k = used[i]
            ek = e[r, k]
            if ek == zero:
                continue
            x = fl[k]
            for j in range(m):
                v = x[r, j]
                if kinds[j] == KIND_SCALE:
                    if v > zero:
                        acc[j] += ek * math.log(v)
                elif has_angle:
                    d = wrap(v - ref[r, j], period[j], inv_period[j])
                    acc[j] += d * ek
                else:
                    acc[j] += v * ek
        for j in range(m):
            if kinds[j] == KIND_SCALE:
                of[r, j] = math.exp(acc[j])
            elif has_angle:
                of[r, j] = acc[j] + ref[r, j]
            else:
                of[r, j] = acc[j]
        # -- quaternions: normalised Σ e·±q on the heaviest input's hemisphere
        if n == 0:
            continue
        qref = ql[hk]
        for s in range(n):
            qacc[s, 0] = zero
            qacc[s, 1] = zero
            qacc[s, 2] = zero
            qacc[s, 3] = zero
        for i in range(used.shape[0]):
            k = used[i]
            ek = e[r, k]
            if ek == zero:
                continue
            q = ql[k]
            for s in range(n):
                qw, qx, qy, qz = q[r, s, 0], q[r, s, 1], q[r, s, 2], q[r, s, 3]
                d = qw * qref[r, s, 0]
                d += qx * qref[r, s, 1]
                d += qy * qref[r, s, 2]
                d += qz * qref[r, s, 3]
                coef = math.copysign(ek, d)
                qacc[s, 0] += coef * qw
                qacc[s, 1] += coef * qx
                qacc[s, 2] += coef * qy
                qacc[s, 3] += coef * qz
        for s in range(n):
            aw, ax, ay, az = qacc[s, 0], qacc[s, 1], qacc[s, 2], qacc[s, 3]
            n2 = aw * aw
            n2 += ax * ax
            n2 += ay * ay
            n2 += az * az
            if n2 == zero:
                oq[r, s, 0] = 1.0
                oq[r, s, 1] = 0.0
                oq[r, s, 2] = 0.0
                oq[r, s, 3] = 0.0
            else:
                inv = like(n2, 1.0) / math.sqrt(n2)
                oq[r, s, 0] = aw * inv
                oq[r, s, 1] = ax * inv
                oq[r, s, 2] = ay * inv
                oq[r, s, 3] = az * inv


@numba.njit(**JIT)
def _combine_kernel(rf, pf, rq, pq, fc, qc, alpha, kinds, period, inv_period, has_angle):
    rows = rf.shape[0]
    zero = alpha.dtype.type(0.0)
    for r in range(rows):
        a = alpha[r]
        if not a > zero:
            continue
        for i in range(fc.shape[0]):
            j = fc[i]
            rf[r, j] = _lerp_float(rf[r, j], pf[r, j], a, kinds[j], period[j], inv_period[j], has_angle)
        for i in range(qc.shape[0]):
            s = qc[i]
            _slerp_into(rq, pq, r, s, s, s, a, rq)


# ---------------------------------------------------------------------------------------
# Wrappers: checks and dtype-consistent arguments, then one kernel call
# ---------------------------------------------------------------------------------------
def _same(dtype: np.dtype, *arrays: np.ndarray) -> bool:
    """Every array has `dtype` (one of the supported two)."""
    return dtype in _DTYPES and all(a.dtype == dtype for a in arrays)


def _poses_ok(dtype: np.dtype, *poses: Pose) -> bool:
    first = poses[0]
    shape_f, shape_q = first.floats.shape, first.quats.shape
    for p in poses:
        if p.floats.shape != shape_f or p.quats.shape != shape_q:
            return False
        if not _same(dtype, p.floats, p.quats):
            return False
    return True


def _row_vector(x: np.ndarray, batch: int, dtype: np.dtype) -> np.ndarray | None:
    """`x` as a (batch,) array of `dtype` (cast only when needed), None when it is not one."""
    x = np.asarray(x)
    if x.shape != (batch,):
        return None
    return x if x.dtype == dtype else x.astype(dtype)


def _layout_arrays(layout: PoseLayout, dtype: np.dtype) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    c = layout.constants(dtype)
    return layout.kinds, c["period"], c["inv_period"]


def lerp_pose(layout: PoseLayout, a: Pose, b: Pose, t: np.ndarray, out: Pose) -> bool:
    """``out = lerp(a, b, t)``: floats by kind (`blend._float_lerp`), quaternions slerp the
    short way (`kernels.qslerp`). `t` (B,) in [0, 1]; `out` may be `a` or `b`."""
    dtype = a.floats.dtype
    if not _poses_ok(dtype, a, b, out) or a.floats.shape[1] != layout.num_floats:
        return False
    tv = _row_vector(t, a.batch, dtype)
    if tv is None:
        return False
    kinds, period, inv_period = _layout_arrays(layout, dtype)
    _lerp_kernel(a.floats, b.floats, a.quats, b.quats, tv, kinds, period, inv_period,
                 layout.has_angles, out.floats, out.quats)
    return True


def additive(layout: PoseLayout, base: Pose, delta: Pose, f: np.ndarray | None, out: Pose) -> bool:
    """``out = base ⊕ f·delta`` (`blend._additive`; f None means 1): floats
    ``base + f·d`` (scale kind ``base·|d|^f·sign d``), quaternions ``base ⊗ delta^f``.
    `out` may be `base` or `delta`."""
    dtype = base.floats.dtype
    if not _poses_ok(dtype, base, delta, out) or base.floats.shape[1] != layout.num_floats:
        return False
    fv = None
    if f is not None:
        fv = _row_vector(f, base.batch, dtype)
        if fv is None:
            return False
    _additive_kernel(base.floats, delta.floats, base.quats, delta.quats, fv, layout.kinds,
                     out.floats, out.quats)
    return True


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
    ql = _uniform([p.quats for p in poses], used)
    if fl is None or ql is None:
        return False
    kinds, period, inv_period = _layout_arrays(layout, dtype)
    _weighted_kernel(fl, ql, e, np.asarray(used, dtype=np.intp), heavy, kinds, period, inv_period,
                     layout.has_angles, out.floats, out.quats)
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
    kinds, period, inv_period = _layout_arrays(layout, dtype)
    has_angle = bool(np.any(layout.kinds[fc] == KIND_ANGLE)) if fc.size else False
    _combine_kernel(result.floats, part.floats, result.quats, part.quats, fc, qc, av, kinds,
                    period, inv_period, has_angle)
    return True
