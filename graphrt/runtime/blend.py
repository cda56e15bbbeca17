"""The blend nodes as pure batch functions: dissolve, add, subtract, scale, add_scale,
bilinear, trilinear, weighted (blendspace), combine, mirror, clamp.

Every function takes a `PoseLayout`, its input poses (`Pose`, batch axis B) each with a
**weight** array (B,), its control values ((B,) arrays or scalars), and an optional
``out`` pose to write into (which may be one of the inputs); it returns
``(pose, weight)``. Nothing is kept between calls. The nodes with compiled cores
(dissolve, add, add_scale, bilinear, trilinear, multilinear, weighted, combine) also take
``kernels=`` (`graphrt.runtime.backend.Kernels`): the arithmetic then runs in numba where
the kernel takes the case; the weight rules stay here, so results are the same.

Channel rules (per float kind of the layout; quaternions are unit, (w, x, y, z)):

| node      | linear float   | angle float                | scale float      | quaternion                    |
|-----------|----------------|----------------------------|------------------|-------------------------------|
| dissolve  | (1−t)a + t b   | a + t·wrap(b − a)          | a·(b/a)^t        | slerp(a, b, t), short way     |
| add       | a + b          | a + b                      | a·b              | qa ⊗ qb                       |
| subtract  | a − b          | wrap(a − b)                | a / b            | qb⁻¹ ⊗ qa                     |
| scale     | f·a            | f·a                        | a^f              | slerp(1, q, f) = q^f          |
| add_scale | base + f·d     | base + f·d                 | base·d^f         | q_base ⊗ q_d^f                |

so that ``add(b, subtract(a, b)) == a`` (angles modulo 2π). ``wrap`` moves an angle by
whole turns into [−π, π]; results are never wrapped, so a continuous input stays
continuous. `bilinear` / `trilinear` are nested dissolves (s first, then t, then u);
`weighted` (blendspace) is the weighted mean: linear floats Σ cᵢxᵢ, angles the mean of
the short-way differences from the heaviest sample, scale floats the weighted geometric
mean, quaternions the normalised Σ cᵢ·±qᵢ (each on the heaviest sample's hemisphere).
t, s, u are clamped to [0, 1]; f may be any real.

Weight rules (the weight of a pose input says how present it is: a stopped player has
weight 0, a playing one 1):

- a blend node multiplies each input's blend coefficient by the input's weight and
  renormalises; when that leaves nothing (only stopped inputs were asked for), the
  present inputs share by weight: ``dissolve(a, 1, b, 0, t) == a`` for every t (the
  stopped input drops out, the other fills in). An input whose effective coefficient
  is 0 is never read: its rows may hold anything, even NaN;
- when every input weight is 0 the output is the rest pose with weight 0;
- the output weight is the largest weight among the contributing inputs, so weights
  0 and 1 stay 0 and 1;
- `add` / `add_scale`: a missing delta (weight 0) adds nothing, a missing base is the
  rest pose; `subtract`: a missing input is the rest pose; `combine`: a missing base is
  the rest pose and a missing part is skipped; `scale`, `mirror`, `clamp`: a missing
  input gives the rest pose. Their output weight is the largest input weight.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple, Sequence

import numpy as np

from ..pose import Pose
from . import kernels as K
from .layout import MaskIndices, PoseLayout

if TYPE_CHECKING:
    from .backend import Kernels

__all__ = [
    "dissolve", "add", "subtract", "scale", "add_scale", "bilinear", "trilinear", "multilinear",
    "weighted", "combine", "CombinePart", "mirror", "clamp", "normalize_coefficients", "weight_plan",
    "dissolve_coefficients", "new_like", "Rows",
]

Weights = "np.ndarray | float"

# np.clip without its two Python layers (about 1.5 µs a call on small arrays): for
# ``np.clip(x, lo, None)`` it calls ``np.maximum(x, lo)``, for both bounds the clip ufunc,
# so these give the same results bit for bit.
_clip = getattr(getattr(np, "_core", None), "umath", None)
_clip = getattr(_clip, "clip", None) or np.clip


# -- small helpers ------------------------------------------------------------------------

def new_like(pose: Pose) -> Pose:
    """An uninitialised pose of the same shape, dtype and quaternion memory order."""
    floats = np.empty_like(pose.floats)
    q = pose.quats
    if q.ndim == 3 and q.strides[-1] > q.strides[0] and q.shape[0] > 1:
        quats = np.empty((4,) + q.shape[:2], dtype=q.dtype).transpose(1, 2, 0)
    else:
        quats = np.empty(q.shape, dtype=q.dtype)
    return Pose(floats, quats)


def _out(out: Pose | None, like: Pose) -> Pose:
    return new_like(like) if out is None else out


def _vec(x, batch: int, dtype) -> np.ndarray:
    """A (B,) array of `dtype` from a scalar or an array."""
    a = np.asarray(x, dtype=dtype)
    if a.ndim == 0:
        return np.full(batch, a, dtype=dtype)
    return a.reshape(batch)


def _unit(x, batch: int, dtype) -> np.ndarray:
    v = _vec(x, batch, dtype)
    return _clip(v, 0.0, 1.0)


def _copy_rows(dst: Pose, src: Pose, rows: np.ndarray) -> None:
    dst.floats[rows] = src.floats[rows]
    dst.quats[rows] = src.quats[rows]


def _rest_rows(layout: PoseLayout, out: Pose, rows: np.ndarray) -> None:
    """Rows `rows` (boolean (B,)) of `out` set to the rest pose."""
    if rows.any():
        c = layout.constants(out.floats.dtype)
        out.floats[rows] = c["rest_floats"]
        out.quats[rows] = c["rest_quats"].astype(out.quats.dtype)


# -- float kernels ------------------------------------------------------------------------

def _float_lerp(layout: PoseLayout, a: np.ndarray, b: np.ndarray, t: np.ndarray, out: np.ndarray,
                cols: np.ndarray | None = None) -> None:
    """out = lerp of float rows by kind; `t` (B,). `cols` restricts kinds to a column subset
    (the arrays are then already that subset)."""
    c = layout.constants(a.dtype)
    period, inv_period = c["period"], c["inv_period"]
    kinds = layout.kinds
    if cols is not None:
        period, inv_period, kinds = period[cols], inv_period[cols], kinds[cols]
        has_angle = bool(np.any(inv_period))
        scale_cols = np.flatnonzero(kinds == 2)
    else:
        has_angle = layout.has_angles
        scale_cols = layout.scale
    d = b - a
    if has_angle:
        d -= period * np.rint(d * inv_period)
    tt = t[:, None]
    sc_a = sc_b = None
    if scale_cols.size:
        sc_a, sc_b = a[:, scale_cols], b[:, scale_cols]
    d *= tt
    np.add(a, d, out=out)
    if sc_a is not None:
        out[:, scale_cols] = _geo_lerp(sc_a, sc_b, tt)


def _geo_lerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """a·(b/a)^t for positive values; the plain lerp where a value is not positive."""
    pos = (a > 0) & (b > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        geo = a * np.power(np.where(pos, b / np.where(pos, a, 1.0), 1.0), t)
    if pos.all():
        return geo
    return np.where(pos, geo, a + t * (b - a))


def _lerp_pose(layout: PoseLayout, a: Pose, b: Pose, t: np.ndarray, out: Pose,
               a_absent: np.ndarray | None = None, b_absent: np.ndarray | None = None,
               kernels: Kernels | None = None) -> Pose:
    """Dissolve without weights: floats by kind, quats slerp (t = 0 gives `a` exactly).

    Rows flagged `b_absent` (`a_absent`) become exact copies of `a` (`b`): the absent
    input's values there only reach rows that are overwritten, so they may hold
    anything (NaN included).
    """
    fix_a = a_absent is not None and bool(a_absent.any())
    fix_b = b_absent is not None and bool(b_absent.any())
    if not (fix_a or fix_b):
        _lerp_values(layout, a, b, t, out, kernels)
        return out
    # Saved before `out` (which may be an input) is written.
    keep_b = (b.floats[a_absent], b.quats[a_absent]) if fix_a else None
    keep_a = (a.floats[b_absent], a.quats[b_absent]) if fix_b else None
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        _lerp_values(layout, a, b, t, out, kernels)
    if keep_b is not None:
        out.floats[a_absent], out.quats[a_absent] = keep_b
    if keep_a is not None:
        out.floats[b_absent], out.quats[b_absent] = keep_a
    return out


def _lerp_values(layout: PoseLayout, a: Pose, b: Pose, t: np.ndarray, out: Pose, kernels: Kernels | None) -> None:
    """Floats by kind and quaternion slerp, compiled when `kernels` takes the case."""
    if kernels is not None and kernels.lerp_pose(layout, a, b, t, out):
        return
    _float_lerp(layout, a.floats, b.floats, t, out.floats)
    if out.quats.shape[1]:
        K.qslerp(a.quats, b.quats, t[:, None], out=out.quats)


# -- coefficients -------------------------------------------------------------------------

def normalize_coefficients(coeffs: np.ndarray, weights: np.ndarray, kernels: Kernels | None = None,
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Effective blend coefficients of K inputs: ``e = c·w / Σ c·w``.

    `coeffs` and `weights` are (B, K). Where no input with a non-zero coefficient is
    present (``Σ c·w = 0``) but some input is, the present inputs share by weight
    (``e = w / Σ w``): a stopped input drops out and the others fill in. Returns
    ``(e (B, K), out_weight (B,), dead (B,))`` where `out_weight` is the largest weight
    among inputs with ``e > 0`` and `dead` marks rows where every weight is 0 (e is 0
    there and the node outputs the rest pose). H7 can call this alone to know which
    inputs to sample. With the numba backend's `kernels` one compiled pass computes the
    same arrays bit for bit (`graphrt.fast.blend.normalize_coefficients`): about 2 µs
    instead of ten numpy calls (12 µs at B = 1, 120 µs at B = 2,048 × 9).
    """
    c = np.asarray(coeffs, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if kernels is not None and kernels.normalize_coefficients is not None:
        hit = kernels.normalize_coefficients(c, w)
        if hit is not None:
            return hit
    w = np.maximum(w, 0.0)
    e = np.maximum(c, 0.0)
    if e.shape == w.shape:
        e *= w                       # in place: each (B, K) temporary costs page faults at large B
    else:
        e = e * w
    total = e.sum(axis=1)
    empty = total <= 0.0
    if empty.any():
        e[empty] = w[empty]
        total = np.where(empty, w.sum(axis=1), total)
        dead = total <= 0.0
    else:
        dead = empty
    e /= np.where(dead, 1.0, total)[:, None]
    return e, _largest_present(e, w), dead


def weight_plan(coeffs: np.ndarray, weights: np.ndarray, dtype, kernels: Kernels | None = None,
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[int], np.ndarray | None]:
    """What a blend space needs from its weight rules: ``(coefficients, out_weight,
    dead, used, heavy)`` — `normalize_coefficients`' e in the pose `dtype`, its
    out_weight and dead, the inputs with a non-zero coefficient on some row (the ones to
    read) and each row's heaviest input (``argmax e`` in float64, the angle and
    hemisphere reference; None when no input is used). The numba backend computes all
    in one compiled pass, bit for bit (5 µs instead of 19-26 at B = 1, 100 instead of
    180 at B = 2,048 × 9)."""
    c = np.asarray(coeffs, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if kernels is not None and kernels.weight_plan is not None:
        hit = kernels.weight_plan(c, w, dtype)
        if hit is not None:
            return hit
    e, out_w, dead = normalize_coefficients(c, w)
    used = [k for k in range(e.shape[1]) if e[:, k].any()]
    heavy = np.argmax(e, axis=1) if used else None
    return e.astype(dtype), out_w, dead, used, heavy


def _largest_present(e: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Per row, the largest weight among inputs with ``e > 0`` (0 when none). Large
    batches take the maximum column by column: a ``max(axis=1)`` over K ≈ 9 columns
    runs a short inner loop per row, 4× slower at B = 2,048 (same values: no NaN can be
    selected, as e is NaN wherever w is)."""
    batch, kk = e.shape
    if kk == 0:
        return np.zeros(batch)
    chosen = np.where(e > 0.0, w, 0.0)
    if batch < 64:
        return chosen.max(axis=1)
    out = chosen[:, 0].copy()
    for k in range(1, kk):
        np.maximum(out, chosen[:, k], out=out)
    return out


def dissolve_coefficients(wa, wb, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For a dissolve: ``(t_eff (B,), out_weight (B,), dead (B,))`` — the renormalised
    factor (``t`` itself where both weights are equal and non-zero), the output weight
    and the rows that output the rest pose (both weights 0). A stopped input drops out
    whatever t is: ``dissolve(a, 1, b, 0, t) == a``."""
    t = _clip(np.asarray(t, dtype=np.float64), 0.0, 1.0)
    wa = np.maximum(np.asarray(wa, dtype=np.float64), 0.0)
    wb = np.maximum(np.asarray(wb, dtype=np.float64), 0.0)
    t, wa, wb = np.broadcast_arrays(t, wa, wb)
    ea = (1.0 - t) * wa
    eb = t * wb
    total = ea + eb
    empty = total <= 0.0
    if empty.any():
        ea, eb = np.where(empty, wa, ea), np.where(empty, wb, eb)
        total = ea + eb
    dead = total <= 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        t_eff = np.where((wa == wb) & ~empty, t, eb / np.where(dead, 1.0, total))
    t_eff = np.where(dead, 0.0, t_eff)
    out_w = np.where(dead, 0.0, np.maximum(np.where(ea > 0, wa, 0.0), np.where(eb > 0, wb, 0.0)))
    return t_eff, out_w, dead


# -- nodes --------------------------------------------------------------------------------

def dissolve(layout: PoseLayout, a: Pose, wa, b: Pose, wb, t, *, out: Pose | None = None,
             kernels: Kernels | None = None, rows: np.ndarray | None = None) -> tuple[Pose, np.ndarray]:
    """Cross dissolve from `a` (t = 0) to `b` (t = 1); t clamped to [0, 1].

    Floats lerp (angles the short way, scale geometrically), quaternions slerp the short
    way. Weights: the factor is renormalised over the inputs present
    (``t_eff = t·wb / ((1−t)·wa + t·wb)``); rest pose with weight 0 when neither is.
    ``wa = wb = None`` means both present (the fast path).

    With `rows` (distinct intp indices, one per row of `a`), `b` and `out` (required;
    it may be `b`) are larger poses: row k of `a` dissolves with row ``rows[k]`` of `b`
    into row ``rows[k]`` of `out`, the other rows are left alone, and the weight is
    that of the k rows (a machine's fading rows, in place in its result).
    """
    if rows is not None:
        return _dissolve_rows(layout, a, wa, b, wb, t, out, kernels, rows)
    batch, dtype = a.batch, a.floats.dtype
    result = _out(out, a)
    if wa is None and wb is None:
        t_eff = _clip(_vec(t, batch, dtype), 0.0, 1.0)
        _lerp_pose(layout, a, b, t_eff, result, kernels=kernels)
        return result, np.ones(batch)
    wa_v, wb_v = _weight(wa, batch), _weight(wb, batch)
    t64 = _vec(t, batch, np.float64)
    w_both = _same_presence(wa_v, wb_v)
    if w_both is not None:
        # Both present with the same weight on every row (a fade between playing
        # players): `dissolve_coefficients` gives t itself and weight w there, unless t is
        # NaN (weight 0); 4 numpy calls instead of 25.
        t_eff = _clip(t64, 0.0, 1.0)
        if t_eff.min() >= 0.0:           # False for a NaN
            _lerp_pose(layout, a, b, t_eff.astype(dtype), result, kernels=kernels)
            return result, w_both
    t_eff, out_w, dead = dissolve_coefficients(wa_v, wb_v, t64)
    _lerp_pose(layout, a, b, t_eff.astype(dtype), result, a_absent=wa_v <= 0,
               b_absent=(wb_v <= 0), kernels=kernels)
    _rest_rows(layout, result, dead)
    return result, out_w


def _dissolve_rows(layout: PoseLayout, a: Pose, wa, b: Pose, wb, t, out: Pose, kernels: Kernels | None,
                   rows: np.ndarray) -> tuple[Pose, np.ndarray]:
    """`dissolve` with `rows`: the both-present case straight in `out`'s rows (the
    compiled `lerp_pose(rows=)`), any other by gathering the rows and scattering them."""
    batch = a.batch
    if kernels is not None:
        w_both = _same_presence(_weight(wa, batch), _weight(wb, batch))
        if w_both is not None:
            t_eff = _clip(_vec(t, batch, np.float64), 0.0, 1.0)
            if t_eff.min() >= 0.0 and kernels.lerp_pose(layout, a, b, t_eff.astype(a.floats.dtype), out,
                                                        rows=rows):
                return out, w_both
    sub = Pose(b.floats[rows], b.quats[rows])
    mixed, w = dissolve(layout, a, wa, sub, wb, t, out=sub, kernels=kernels)
    out.floats[rows], out.quats[rows] = mixed.floats, mixed.quats
    return out, w


def _weight(w, batch: int) -> np.ndarray:
    """A (B,) float64 weight array; None means present (1)."""
    if w is None:
        return np.ones(batch)
    return np.maximum(_vec(w, batch, np.float64), 0.0)


#: A weight at least this large keeps ``(1 − t)·w + t·w`` above 0 for every t in [0, 1]
#: (smaller ones may round both terms to 0, and the weight rules then share by weight).
_SAFE_WEIGHT = 1e-300


def _same_presence(wa: np.ndarray, wb: np.ndarray) -> np.ndarray | None:
    """`wa` when both (B,) weight arrays are equal on every row and every row is
    clearly present (≥ `_SAFE_WEIGHT`; never for a NaN), else None: the case where
    the weight rules leave every coefficient as it is."""
    if wa.size == 0 or not wa.min() >= _SAFE_WEIGHT:
        return None
    return wa if wa is wb or (wa == wb).all() else None


def _all_present(w: np.ndarray) -> bool:
    """Every row of a (B,) weight array is present (> 0; False for a NaN): one
    reduction instead of a comparison and an ``all``."""
    return w.size == 0 or bool(w.min() > 0.0)


def _present(w, batch: int) -> tuple[np.ndarray, np.ndarray]:
    w = _weight(w, batch)
    return w, w > 0.0


def _additive(layout: PoseLayout, base: Pose, delta: Pose, f: np.ndarray | None, out: Pose,
              kernels: Kernels | None = None) -> Pose:
    """out = base ⊕ f·delta (f None: f = 1). `out` may be base or delta."""
    if kernels is not None and kernels.additive(layout, base, delta, f, out):
        return out
    dtype = base.floats.dtype
    scale_cols = layout.scale
    d = delta.floats if f is None else delta.floats * f[:, None]
    sc = None
    if scale_cols.size:
        db = delta.floats[:, scale_cols]
        sc = base.floats[:, scale_cols] * (db if f is None else np.power(np.abs(db), f[:, None]) * np.sign(db))
    np.add(base.floats, d, out=out.floats)
    if sc is not None:
        out.floats[:, scale_cols] = sc
    if out.quats.shape[1]:
        dq = delta.quats if f is None else K.qpow(delta.quats, f[:, None].astype(dtype))
        K.qmul(base.quats, dq, out=out.quats)
    return out


def _fix_missing(layout: PoseLayout, result: Pose, base: Pose, delta: Pose, f, has_base: np.ndarray,
                 has_delta: np.ndarray) -> None:
    """Rows with a missing base: rest ⊕ f·delta; rows with a missing delta: the base."""
    no_delta = ~has_delta & has_base
    if no_delta.any():
        _copy_rows(result, base, no_delta)
    no_base = ~has_base & has_delta
    if no_base.any():
        rows = np.flatnonzero(no_base)
        rest = layout.rest_pose(rows.size, base.floats.dtype)
        part = _additive(layout, rest, delta.take(rows), None if f is None else f[rows], new_like(rest))
        result.floats[rows], result.quats[rows] = part.floats, part.quats
    _rest_rows(layout, result, ~has_base & ~has_delta)


def add(layout: PoseLayout, a: Pose, wa, b: Pose, wb, *, out: Pose | None = None,
        kernels: Kernels | None = None) -> tuple[Pose, np.ndarray]:
    """a + b: floats add (scale kind multiplies), quaternions ``qa ⊗ qb`` (b applied first,
    in a's frame: b is a delta on top of a). Missing b adds nothing; missing a is rest."""
    return _layered(layout, a, wa, b, wb, None, out, kernels)


def subtract(layout: PoseLayout, a: Pose, wa, b: Pose, wb, *, out: Pose | None = None) -> tuple[Pose, np.ndarray]:
    """a − b, the delta that `add` puts back: floats subtract (angles the short way,
    wrapped into [−π, π]; scale kind divides), quaternions ``qb⁻¹ ⊗ qa``.
    A missing input is the rest pose."""
    batch, dtype = a.batch, a.floats.dtype
    wa, pa = _present(wa, batch)
    wb, pb = _present(wb, batch)
    if not (pa.all() and pb.all()):
        rest = layout.rest_pose(batch, dtype)
        a = Pose(np.where(pa[:, None], a.floats, rest.floats), np.where(pa[:, None, None], a.quats, rest.quats))
        b = Pose(np.where(pb[:, None], b.floats, rest.floats), np.where(pb[:, None, None], b.quats, rest.quats))
    result = _out(out, a)
    c = layout.constants(dtype)
    sc = None
    if layout.scale.size:
        cols = layout.scale
        with np.errstate(divide="ignore", invalid="ignore"):
            sc = a.floats[:, cols] / b.floats[:, cols]
    np.subtract(a.floats, b.floats, out=result.floats)
    if layout.has_angles:
        result.floats -= c["period"] * np.rint(result.floats * c["inv_period"])
    if sc is not None:
        result.floats[:, layout.scale] = sc
    if result.quats.shape[1]:
        K.qconj_mul(b.quats, a.quats, out=result.quats)
    w = np.maximum(wa, wb)
    _rest_rows(layout, result, w <= 0.0)
    return result, w


def scale(layout: PoseLayout, a: Pose, wa, f, *, out: Pose | None = None) -> tuple[Pose, np.ndarray]:
    """f·a: linear and angle floats multiply by f, scale kind raises to the power f,
    quaternions ``slerp(identity, q, f) = q^f`` the short way (any real f: f > 1
    overshoots, f < 0 turns the other way). ``scale(a, 0)`` is the additive identity,
    ``scale(a, 1) == a``. A missing input gives the rest pose."""
    batch, dtype = a.batch, a.floats.dtype
    wa, pa = _present(wa, batch)
    fv = _vec(f, batch, dtype)
    result = _out(out, a)
    sc = None
    if layout.scale.size:
        cols = layout.scale
        v = a.floats[:, cols]
        sc = np.sign(v) * np.power(np.abs(v), fv[:, None])
    np.multiply(a.floats, fv[:, None], out=result.floats)
    if sc is not None:
        result.floats[:, layout.scale] = sc
    if result.quats.shape[1]:
        K.qpow(a.quats, fv[:, None], out=result.quats)
    _rest_rows(layout, result, ~pa)
    return result, wa


class Rows(NamedTuple):
    """Where `add` / `add_scale` may put their result instead of a pose of their own:
    row r goes to row ``rows[r]`` of `pose` for r < `split`, of `second` for the others
    (a state body's output straight into its machine's result and fade sources,
    `runtime.evaluate._evaluate_machine`). A node that cannot (no compiled kernel, a
    missing input on some row) returns a pose of its own instead, with the same values;
    the caller checks whether the result *is* its `Rows`."""

    pose: Pose
    rows: np.ndarray
    split: int
    second: Pose


def add_scale(layout: PoseLayout, base: Pose, wbase, delta: Pose, wdelta, f, *,
              out: Pose | None = None, kernels: Kernels | None = None) -> tuple[Pose, np.ndarray]:
    """base + f·delta in one pass (the lecture's precomputed body-turn blender):
    floats ``base + f·d`` (scale kind ``base·d^f``), quaternions ``q_base ⊗ q_d^f``.
    Equal to ``add(base, scale(delta, f))``. Missing delta: base; missing base: rest."""
    return _layered(layout, base, wbase, delta, wdelta, _vec(f, base.batch, base.floats.dtype), out, kernels)


def layered_clip(layout: PoseLayout, base: Pose, wbase, sampler, times: np.ndarray, scratch: Pose, f,
                 out: "Pose | Rows", kernels: Kernels | None) -> tuple["Pose | Rows", np.ndarray] | None:
    """`add` (f None) or `add_scale` of `base` and a delta that is a clip always present
    (weight 1): the clip's compiled sampler `sampler` at source times `times`, sampled
    into `scratch` by the same kernel call (`Kernels.additive(clip=)`: one dispatch, and
    no separate sampling of the clip). The same values as sampling the clip into
    `scratch` and calling `add`/`add_scale`; None, nothing written, when the kernel
    declines or a base row is missing (the caller then does just that)."""
    if kernels is None:
        return None
    wb = _weight(wbase, base.batch)
    if not _all_present(wb):
        return None
    fv = None if f is None else _vec(f, base.batch, base.floats.dtype)
    if type(out) is Rows:
        done = kernels.additive(layout, base, scratch, fv, out.pose, rows=out.rows, split=out.split,
                                second=out.second, clip=(sampler, times))
    else:
        done = kernels.additive(layout, base, scratch, fv, out, clip=(sampler, times))
    return (out, np.maximum(wb, 1.0)) if done else None


def _layered(layout: PoseLayout, base: Pose, wbase, delta: Pose, wdelta, fv, out: Pose | None,
             kernels: Kernels | None = None) -> tuple[Pose, np.ndarray]:
    """`add` (fv None) and `add_scale` (fv the factors): base with delta layered on top,
    rows missing an input fixed afterwards by the weight rules."""
    wb, wd = _weight(wbase, base.batch), _weight(wdelta, base.batch)
    if type(out) is Rows:
        if (kernels is not None and _all_present(wb) and _all_present(wd)
                and kernels.additive(layout, base, delta, fv, out.pose, rows=out.rows, split=out.split,
                                     second=out.second)):
            return out, np.maximum(wb, wd)
        out = None                   # declined: a pose of its own, which the caller places
    if _all_present(wb) and _all_present(wd):
        # Every row has both inputs (the common case): no missing rows to fix, and the
        # compiled kernel, which never warns, runs without numpy's error-state context.
        result = _out(out, base)
        if kernels is None or not kernels.additive(layout, base, delta, fv, result):
            with np.errstate(invalid="ignore", over="ignore"):
                _additive(layout, base, delta, fv, result)
        return result, np.maximum(wb, wd)
    pb, pd = wb > 0.0, wd > 0.0
    complete = False
    if out is base or out is delta:
        base, delta = base.copy(), delta.copy()
    with np.errstate(invalid="ignore", over="ignore"):
        result = _additive(layout, base, delta, fv, _out(out, base), kernels)
    if not complete:
        _fix_missing(layout, result, base, delta, fv, pb, pd)
    return result, np.maximum(wb, wd)


def multilinear(layout: PoseLayout, poses: Sequence[Pose], weights: Sequence, factors: Sequence, *,
                out: Pose | None = None, kernels: Kernels | None = None) -> tuple[Pose, np.ndarray]:
    """Nested dissolves over 2^D corner poses (D = len(factors)) in binary corner order:
    corner i has bit d of i set where factor d is 1 (bilinear: p00, p10, p01, p11).

    Dissolve along factor 0 first (pairs 0-1, 2-3, …), then factor 1, … Each inner
    factor is renormalised by the weights of the corners below it, so the effective
    coefficient of every corner is exactly ``Π(factor or 1 − factor)·w / Σ``.
    """
    d = len(factors)
    n = 1 << d
    if weights is None:
        weights = [None] * n
    if len(poses) != n or len(weights) != n:
        raise ValueError(f"{d} factors need {n} corner poses and weights, got {len(poses)} and {len(weights)}")
    batch, dtype = poses[0].batch, poses[0].floats.dtype
    f = [_clip(_vec(x, batch, np.float64), 0.0, 1.0) for x in factors]
    w = [_weight(x, batch) for x in weights]
    coeff = np.ones((batch, n))
    for i in range(n):
        for k in range(d):
            coeff[:, i] *= f[k] if (i >> k) & 1 else 1.0 - f[k]
    wmat = np.stack(w, axis=1)
    e, out_w, dead = normalize_coefficients(coeff, wmat, kernels)

    level_poses = list(poses)
    level_mass = [e[:, i] for i in range(n)]      # Σ of e over each sub-cube
    level_present = [w[i] > 0 for i in range(n)]  # any corner of the sub-cube present
    # Rows where every corner has the same non-zero weight use the factors as given.
    uniform = np.all(wmat == wmat[:, :1], axis=1) & (wmat[:, 0] > 0)
    for k in range(d):
        next_poses, next_mass, next_present = [], [], []
        last = k == d - 1
        for j in range(0, len(level_poses), 2):
            m0, m1 = level_mass[j], level_mass[j + 1]
            total = m0 + m1
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(uniform, f[k], m1 / np.where(total > 0, total, 1.0))
            t = np.where(uniform | (total > 0), t, 0.0)
            target = _out(out, poses[0]) if last else new_like(poses[0])
            p0, p1 = level_present[j], level_present[j + 1]
            _lerp_pose(layout, level_poses[j], level_poses[j + 1], t.astype(dtype), target, a_absent=~p0,
                       b_absent=~p1, kernels=kernels)
            next_poses.append(target)
            next_mass.append(total)
            next_present.append(p0 | p1)
        level_poses, level_mass, level_present = next_poses, next_mass, next_present
    result = level_poses[0]
    _rest_rows(layout, result, dead)
    return result, out_w


def bilinear(layout: PoseLayout, poses: Sequence[Pose], weights: Sequence, s, t, *,
             out: Pose | None = None, kernels: Kernels | None = None) -> tuple[Pose, np.ndarray]:
    """Four corner poses ``[p00, p10, p01, p11]`` at (s, t) = (0,0) (1,0) (0,1) (1,1):
    ``dissolve(dissolve(p00, p10, s), dissolve(p01, p11, s), t)``, s and t in [0, 1]."""
    return multilinear(layout, poses, weights, (s, t), out=out, kernels=kernels)


def trilinear(layout: PoseLayout, poses: Sequence[Pose], weights: Sequence, s, t, u, *,
              out: Pose | None = None, kernels: Kernels | None = None) -> tuple[Pose, np.ndarray]:
    """Eight corner poses in binary order 000, 100, 010, 110, 001, 101, 011, 111 of
    (s, t, u): nested dissolves along s, then t, then u."""
    return multilinear(layout, poses, weights, (s, t, u), out=out, kernels=kernels)


def weighted(layout: PoseLayout, poses: Sequence[Pose], weights, coeffs, *,
             out: Pose | None = None, kernels: Kernels | None = None) -> tuple[Pose, np.ndarray]:
    """The weighted mean of K poses (blendspace): `coeffs` (B, K) blend coefficients
    (e.g. `Blendspace.weights`), `weights` (B, K) or K arrays (B,) the inputs' weights.

    Effective coefficients ``e = c·w / Σ c·w`` (`normalize_coefficients`). Inputs whose
    column of e is all zero are skipped (never read). Exact at a sample: a row whose
    e is one-hot returns that input (quaternions normalised).
    """
    kk = len(poses)
    batch, dtype = poses[0].batch, poses[0].floats.dtype
    c = np.asarray(coeffs, dtype=np.float64).reshape(batch, kk)
    if weights is None:
        w = np.ones((batch, kk))
    elif isinstance(weights, np.ndarray) and weights.shape == (batch, kk):
        w = weights
    else:
        w = np.stack([_weight(x, batch) for x in weights], axis=1)
    ef, out_w, dead, used, heavy = weight_plan(c, w, dtype, kernels)
    result = _out(out, poses[0])
    if not used:
        _rest_rows(layout, result, np.ones(batch, dtype=bool))
        return result, out_w
    if (kernels is not None and not any(result is poses[k] for k in used)
            and kernels.weighted_pose(layout, poses, ef, used, heavy, result)):
        _rest_rows(layout, result, dead)
        return result, out_w
    floats, quats = _weighted_floats(layout, poses, ef, used, heavy), None
    if result.quats.shape[1]:
        quats = _weighted_quats(poses, ef, used, heavy)
    result.floats[...] = floats
    if quats is not None:
        result.quats[...] = quats
    _rest_rows(layout, result, dead)
    return result, out_w


def _select_rows(poses: Sequence[Pose], used: list[int], heavy: np.ndarray, attr: str) -> np.ndarray:
    ref = getattr(poses[used[0]], attr).copy(order="K")
    for k in used[1:]:
        rows = heavy == k
        if rows.any():
            ref[rows] = getattr(poses[k], attr)[rows]
    return ref


def _weighted_floats(layout: PoseLayout, poses: Sequence[Pose], e: np.ndarray, used: list[int],
                     heavy: np.ndarray) -> np.ndarray:
    c = layout.constants(e.dtype)
    acc = np.zeros_like(poses[used[0]].floats)
    ref = _select_rows(poses, used, heavy, "floats") if layout.has_angles else None
    for k in used:
        x = poses[k].floats
        ek = e[:, k:k + 1]
        if ref is not None:
            d = x - ref
            # Linear columns: d + ref == x, so the sum is Σ e·x; angles: short-way differences.
            d -= c["period"] * np.rint(d * c["inv_period"])
            d *= ek
            acc += d
        else:
            acc += x * ek
    if ref is not None:
        acc += ref
    if layout.scale.size:
        cols = layout.scale
        logs = np.zeros((acc.shape[0], cols.size), dtype=acc.dtype)
        for k in used:
            v = poses[k].floats[:, cols]
            with np.errstate(divide="ignore"):
                logs += e[:, k:k + 1] * np.log(np.where(v > 0, v, 1.0))
        acc[:, cols] = np.exp(logs)
    return acc


# An input used by fewer rows than this share of the batch is blended on those rows only
# (gathered), so a 2D grid of nine samples costs about its four corners per row.
_SPARSE_SHARE = 0.6


def _weighted_quats(poses: Sequence[Pose], e: np.ndarray, used: list[int], heavy: np.ndarray) -> np.ndarray:
    ref = _select_rows(poses, used, heavy, "quats")
    acc = np.zeros_like(ref)
    batch = e.shape[0]
    for k in used:
        q = poses[k].quats
        ek = e[:, k]
        rows = np.flatnonzero(ek) if batch > 1 else None
        if rows is not None and rows.size < _SPARSE_SHARE * batch:
            qk = q[rows]
            coef = np.copysign(ek[rows][:, None], K.qdot(qk, ref[rows]))   # on ref's hemisphere
            for i in range(4):
                qk[..., i] *= coef
            acc[rows] += qk
            continue
        coef = np.copysign(ek[:, None], K.qdot(q, ref))     # (B, N): weight on ref's hemisphere
        for i in range(4):
            acc[..., i] += coef * q[..., i]
    return K.qnormalize(acc)


class CombinePart:
    """One part of a `combine`: a pose, its weight (presence), the columns it writes and
    a blend weight in [0, 1] (an expression's values).

    A part may instead come with `direct` and ``pose=None``: a callable
    ``direct(result, alpha) -> Pose | None`` that combines its own masked columns into
    `result` (which holds the base and the earlier parts) — copied where `alpha` is None
    (α = 1 on every row), else dissolved by `alpha` ((B,) in the pose dtype) on the rows
    where it is > 0, with this function's arithmetic — and returns None; or returns the
    part's pose when it cannot, and that pose is combined as usual. The weight rules stay
    here (`direct` is called only when some α > 0 and the mask is not empty): a blend
    space of clips computes just the mask's slots into the base this way
    (`graphrt.fast.fused.weighted_clips` with `mask=`, from `runtime.evaluate._combine_fused`)."""

    __slots__ = ("pose", "input_weight", "mask", "weight", "direct")

    def __init__(self, pose: Pose | None, input_weight, mask: MaskIndices, weight=1.0, direct=None):
        self.pose = pose
        self.input_weight = input_weight
        self.mask = mask
        self.weight = weight
        self.direct = direct


def combine(layout: PoseLayout, base: Pose | None, wbase, parts: Sequence[CombinePart], *,
            out: Pose | None = None, kernels: Kernels | None = None) -> tuple[Pose, np.ndarray]:
    """Assemble a pose from parts: start from `base` (the rest pose when None or missing)
    and, in order, dissolve each part's masked columns in by ``α = clip(weight)·w_part``
    (α = 1 replaces them). Unmasked columns keep the base (or an earlier part)."""
    first = base if base is not None else parts[0].pose
    if first is None:
        raise ValueError("combine: a part with `direct` needs a base pose")
    batch, dtype = first.batch, first.floats.dtype
    wb = np.zeros(batch) if base is None else _weight(wbase, batch)
    result = _out(out, first)
    if base is None:
        rest = layout.rest_pose(batch, dtype)
        result.floats[...], result.quats[...] = rest.floats, rest.quats
    else:
        if result is not base:
            result.floats[...], result.quats[...] = base.floats, base.quats
        if not _all_present(wb):
            _rest_rows(layout, result, wb <= 0.0)
    out_w = wb.copy()
    for part in parts:
        wp = _weight(part.input_weight, batch)
        if np.ndim(part.weight) == 0 and part.weight >= 1.0 and wp.size and wp.min() >= 1.0:
            # α = 1 on every row (a constant weight of 1, the part present): the part
            # replaces its columns; the same result as below in 2 numpy calls, not 10.
            out_w = np.maximum(out_w, wp)
            if part.mask.empty:
                continue
            alpha, full = None, True
        else:
            alpha = _clip(_vec(part.weight, batch, np.float64), 0.0, 1.0) * np.minimum(wp, 1.0)
            out_w = np.maximum(out_w, np.where(alpha > 0, wp, 0.0))
            if not alpha.any() or part.mask.empty:
                continue
            full = bool((alpha >= 1.0).all())
        fc, qc = part.mask.floats, part.mask.quats
        pose = part.pose
        if pose is None:
            pose = part.direct(result, None if full else alpha.astype(dtype))
            if pose is None:
                continue
        if not full and kernels is not None and pose is not result and \
                kernels.combine_part(layout, result, pose, fc, qc, alpha.astype(dtype)):
            continue
        if fc.size:
            if full:
                for run in _runs(part.mask, "floats"):
                    result.floats[:, run] = pose.floats[:, run]
            else:
                cur = result.floats[:, fc]
                new = np.empty_like(cur)
                _float_lerp(layout, cur, pose.floats[:, fc], alpha.astype(dtype), new, cols=fc)
                keep = alpha <= 0.0
                new[keep] = cur[keep]
                result.floats[:, fc] = new
        if qc.size:
            if full:
                for run in _runs(part.mask, "quats"):
                    result.quats[:, run] = pose.quats[:, run]
            else:
                cur = result.quats[:, qc]
                new = K.qslerp(cur, np.where((alpha > 0)[:, None, None], pose.quats[:, qc], cur),
                               alpha.astype(dtype)[:, None])
                result.quats[:, qc] = new
    return result, out_w


def _runs(mask: MaskIndices, kind: str) -> list[slice]:
    """A mask's float or quaternion indices as runs of consecutive indices (slices),
    cached on the mask: copying a few slices is several times faster than a fancy index
    (an upper-body mask is two runs of joints in depth-first order)."""
    cache = mask.__dict__.setdefault("_runs", {})
    runs = cache.get(kind)
    if runs is None:
        idx = getattr(mask, kind)
        breaks = np.flatnonzero(np.diff(idx) != 1) + 1
        runs = [slice(int(r[0]), int(r[-1]) + 1) for r in np.split(idx, breaks) if r.size]
        cache[kind] = runs
    return runs


def mirror(layout: PoseLayout, a: Pose, wa, *, out: Pose | None = None) -> tuple[Pose, np.ndarray]:
    """Swap left/right partners and flip signs by the rig's mirror table (mover
    extras mirror across the same plane: ``mover.tx``, ``mover.ry``, ``mover.rz`` flip for
    plane x). Mirroring twice gives the input back. A missing input gives the rest pose."""
    batch = a.batch
    wa, pa = _present(wa, batch)
    dtype = a.floats.dtype
    c = layout.constants(dtype)
    floats = a.floats[:, layout.float_mirror]
    floats *= c["float_mirror_sign"]
    table = layout.mirror_table
    result = _out(out, a)
    if table is not None:
        # Model-space rigs: H1's table does the rest-frame corrections on the rig's part.
        rig_part = table.apply(Pose(a.floats[:, : layout.num_rig_floats], a.quats))
        floats[:, : layout.num_rig_floats] = rig_part.floats
        result.quats[...] = rig_part.quats
    elif result.quats.shape[1]:
        # Per component: gather the partner slots and flip the sign the plane asks for
        # (no (…, 4) broadcast, contiguous for component-major buffers).
        qm = layout.quat_mirror
        same = layout._cache.get("quat_mirror_is_identity")
        if same is None:
            same = layout._cache["quat_mirror_is_identity"] = bool(np.all(qm == np.arange(qm.size)))
        comps = [a.quats[..., i] if same else a.quats[..., i][:, qm] for i in range(4)]
        for i, comp in enumerate(comps):
            if layout.quat_reflect[i] < 0:
                np.negative(comp, out=result.quats[..., i])
            else:
                result.quats[..., i] = comp
    result.floats[...] = floats
    _rest_rows(layout, result, ~pa)
    return result, wa


def clamp(layout: PoseLayout, a: Pose, wa, *, out: Pose | None = None) -> tuple[Pose, np.ndarray]:
    """Every float with a rig limit clamped to [min, max] (raw values: an angle is not
    wrapped first). Quaternions pass through. Idempotent. Missing input: rest pose."""
    batch = a.batch
    wa, pa = _present(wa, batch)
    result = _out(out, a)
    if result is not a:
        result.floats[...] = a.floats
        result.quats[...] = a.quats
    cols = layout.limited
    if cols.size:
        c = layout.constants(a.floats.dtype)
        result.floats[:, cols] = np.clip(result.floats[:, cols], c["lo"][cols], c["hi"][cols])
    _rest_rows(layout, result, ~pa)
    return result, wa
