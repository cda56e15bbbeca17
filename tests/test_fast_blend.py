"""graphrt.fast.blend against the numpy reference (graphrt.runtime.blend / kernels).

Every kernel is compared with the reference on random poses (float64 to 1e-12, float32
to 2e-6), plain and component-major quaternion buffers, with `out` aliasing an input,
on edge cases (equal and antipodal quaternions, t = 0 / 1, f = 0 / 1 / negative / > 1,
angles near ±π, non-positive scale values, NaN in rows a kernel must not read), on the
layouts of real rigs (the reference crowd, an example graph, BVH and glTF rigs) and on
poses sampled from real clips.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import numba  # noqa: F401  (a test dependency: a missing numba must fail these tests)

from conftest import PROJECT, shared_file
from node_rigs import mixed_layout, random_unit_quats

import graphrt
from graphrt.fast import _math as M
from graphrt.fast import blend as F
from graphrt.pose import Pose
from graphrt.runtime import blend as R
from graphrt.runtime import kernels as K
from graphrt.runtime.layout import MOVER_EXTRAS, PoseLayout

DTYPES = [np.float64, np.float32]
LAYOUTS = ["plain", "component-major"]


# -- reference and helpers ----------------------------------------------------------------

def tolerance(dtype) -> dict:
    return dict(rtol=1e-12, atol=1e-12) if np.dtype(dtype) == np.float64 else dict(rtol=2e-6, atol=2e-6)


def assert_pose_close(got: Pose, want: Pose, dtype, rows=None) -> None:
    gf, gq, wf, wq = got.floats, got.quats, want.floats, want.quats
    if rows is not None:
        gf, gq, wf, wq = gf[rows], gq[rows], wf[rows], wq[rows]
    np.testing.assert_allclose(gf, wf, **tolerance(dtype))
    np.testing.assert_allclose(gq, wq, **tolerance(dtype))


def buffer(layout: PoseLayout, batch: int, dtype, memory: str) -> Pose:
    return layout.new_pose(batch, dtype, component_major=memory == "component-major")


def random_pose(layout: PoseLayout, batch: int, rng: np.random.Generator, dtype, memory: str) -> Pose:
    """Random floats by kind (angles in ±2π, scales in (0.5, 2)) and unit quaternions."""
    m = layout.num_floats
    floats = rng.uniform(-2.0, 2.0, size=(batch, m))
    floats[:, layout.angle] = rng.uniform(-2 * np.pi, 2 * np.pi, size=(batch, layout.angle.size))
    floats[:, layout.scale] = rng.uniform(0.5, 2.0, size=(batch, layout.scale.size))
    pose = buffer(layout, batch, dtype, memory)
    pose.floats[...] = floats
    pose.quats[...] = random_unit_quats(rng, (batch, layout.num_quats))
    return pose


def copy_as(pose: Pose, memory: str) -> Pose:
    q = pose.quats
    if memory == "component-major":
        quats = np.empty((4,) + q.shape[:2], dtype=q.dtype).transpose(1, 2, 0)
        quats[...] = q
    else:
        quats = q.copy()
    return Pose(pose.floats.copy(), quats)


def ref_lerp(layout, a: Pose, b: Pose, t) -> Pose:
    out = R.new_like(a)
    R._float_lerp(layout, a.floats, b.floats, t, out.floats)
    K.qslerp(a.quats, b.quats, t[:, None], out=out.quats)
    return out


def ref_weighted(layout, poses, e, used, heavy) -> Pose:
    floats = R._weighted_floats(layout, poses, e, used, heavy)
    quats = R._weighted_quats(poses, e, used, heavy)
    return Pose(floats, quats)


def ref_combine_part(layout, result: Pose, part: Pose, fc, qc, alpha) -> Pose:
    """The partial-alpha branch of `blend.combine` for one part, on a copy of `result`."""
    res = result.copy()
    if fc.size:
        cur = res.floats[:, fc]
        new = np.empty_like(cur)
        R._float_lerp(layout, cur, part.floats[:, fc], alpha, new, cols=fc)
        keep = alpha <= 0.0
        new[keep] = cur[keep]
        res.floats[:, fc] = new
    if qc.size:
        cur = res.quats[:, qc]
        res.quats[:, qc] = K.qslerp(cur, np.where((alpha > 0)[:, None, None], part.quats[:, qc], cur),
                                    alpha[:, None])
    return res


def set_edge_rows(layout: PoseLayout, a: Pose, b: Pose) -> None:
    """Rows 0..5 of (a, b): equal, antipodal and nearly equal quaternions, angles across
    ±π, scale values that are zero or negative."""
    if a.batch < 6:
        return
    b.quats[0] = a.quats[0]
    b.quats[1] = -a.quats[1]
    near = a.quats[2] + 1e-9
    b.quats[2] = near / np.linalg.norm(near, axis=-1, keepdims=True)
    for col in layout.angle:
        a.floats[3, col], b.floats[3, col] = np.pi - 0.01, -np.pi + 0.01
        a.floats[4, col], b.floats[4, col] = -np.pi + 0.02, np.pi - 0.03
    for col in layout.scale:
        a.floats[2, col] = b.floats[2, col] = 1.3         # a constant scale
        a.floats[4, col], b.floats[4, col] = 0.0, 1.5
        a.floats[5, col], b.floats[5, col] = -0.5, 2.0


# -- layouts ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def crowd_layout(tmp_path_factory) -> PoseLayout:
    from graphrt.bench.reference import write_reference_graph
    return graphrt.load(write_reference_graph(tmp_path_factory.mktemp("crowd"))).layout


@pytest.fixture(scope="module")
def graph_layout() -> PoseLayout:
    return graphrt.load(PROJECT / "graphs" / "locomotion.yaml").layout


@pytest.fixture(params=["mixed", "crowd", "graph"])
def layout(request) -> PoseLayout:
    if request.param == "mixed":
        return mixed_layout()
    return request.getfixturevalue(f"{request.param}_layout")


# -- scalar helpers -----------------------------------------------------------------------

def test_sincos_polynomial_matches_numpy():
    """Within 2 ulp of libm (the half-angle polynomials and the double-angle step each
    round once)."""
    x = np.linspace(-np.pi / 2, np.pi / 2, 2001)
    got = np.array([M.sincos_half_pi(float(v)) for v in x])
    np.testing.assert_allclose(got[:, 0], np.sin(x), rtol=0, atol=5e-16)
    np.testing.assert_allclose(got[:, 1], np.cos(x), rtol=0, atol=5e-16)
    wide = np.linspace(-20.0, 20.0, 801)
    got = np.array([M.sincos(float(v)) for v in wide])
    np.testing.assert_allclose(got, np.stack([np.sin(wide), np.cos(wide)], axis=1), rtol=0, atol=4.5e-16)


@pytest.mark.parametrize("dtype", DTYPES)
def test_atan2_inv_matches_libm(dtype):
    """`atan2_inv`: atan2(y, x) and 1/y for y, x ≥ 0 of any ratio and scale: both
    branches of the π/6 reduction, y = x, tiny and zero y, (0, 0); as a quaternion's
    half angle (`_half_angle`) and a slerp's angle."""
    rng = np.random.default_rng(0)
    y = np.concatenate([rng.uniform(0, 1, 3000), np.logspace(-20, 0, 100), np.ones(100),
                        [0.0, 1.0, 0.0, 0.5, math.tan(math.pi / 12), 3.0]])
    x = np.concatenate([rng.uniform(0, 1, 3000), np.ones(100), np.logspace(-20, 0, 100),
                        [0.0, 0.0, 2.0, 0.5, 1.0, 3.0]])
    scale = rng.uniform(0.2, 5.0, y.size)
    y, x = (y * scale).astype(dtype), (x * scale).astype(dtype)
    small = y < 1e-12
    got = np.array([M.atan2_inv(u, v, s) for u, v, s in zip(y, x, small)], dtype=np.float64)
    y64, x64 = y.astype(np.float64), x.astype(np.float64)
    tol = 5e-16 if dtype == np.float64 else 3e-7
    np.testing.assert_allclose(got[:, 0], np.arctan2(y64, x64), rtol=0, atol=tol)
    np.testing.assert_allclose(got[~small, 1] * y64[~small], 1.0, rtol=0, atol=8 * np.finfo(dtype).eps)
    assert got[-6, 0] == 0.0 and got[-4, 0] == 0.0            # (0, 0) and y = 0
    q = random_unit_quats(np.random.default_rng(1), (500,)).astype(dtype)
    half = np.array([M._half_angle(*row)[0] for row in q], dtype=np.float64)
    q64 = q.astype(np.float64)
    np.testing.assert_allclose(half, np.arctan2(np.linalg.norm(q64[:, 1:], axis=1), np.abs(q64[:, 0])),
                               rtol=0, atol=tol)


def test_atan_coefficients_are_the_economised_series():
    """`atan_twelfth`'s polynomials: atan's series economised on [0, tan²(π/12)] (as the
    slerp's sines, `test_fast_sampling._economised`), within float rounding of libm."""
    from fractions import Fraction

    from test_fast_sampling import _economised
    top = math.tan(math.pi / 12) ** 2 * 1.0001
    series = [Fraction((-1) ** k, 2 * k + 1) for k in range(40)]       # atan(x)/x in x²
    for degree, coefficients, dtype in ((8, (M._T1, M._T2, M._T3, M._T4, M._T5, M._T6, M._T7, M._T8), np.float64),
                                        (4, (M._T1_32, M._T2_32, M._T3_32, M._T4_32), np.float32)):
        want = [dtype(float(v)) for v in _economised(series, degree, top)]
        assert want[0] == 1.0 and [dtype(v) for v in coefficients] == want[1:]
        x = np.linspace(-math.sqrt(top), math.sqrt(top), 4001).astype(dtype)
        got = np.array([M.atan_twelfth(v) for v in x], dtype=np.float64)
        tol = 2.5e-16 if dtype == np.float64 else 8e-8                 # ≈ 1 ulp
        np.testing.assert_allclose(got, np.arctan(x.astype(np.float64)), rtol=tol, atol=0)


def test_wrap_rounds_half_to_even_like_numpy():
    d = np.arange(-7, 8) * np.pi
    c = mixed_layout().constants(np.float64)
    col = int(mixed_layout().angle[0])
    period, inv = float(c["period"][col]), float(c["inv_period"][col])
    want = d - period * np.rint(d * inv)
    got = np.array([M.wrap(float(v), period, inv) for v in d])
    np.testing.assert_array_equal(got, want)


def test_slerp_weights_special_cases():
    assert M.slerp_weights(1.0, 0.3) == (0.7, 0.3)           # equal inputs: (1 − t, t)
    assert M.slerp_weights(0.2, 0.0) == (1.0, 0.0)           # t = 0 gives a exactly
    w0, w1 = M.slerp_weights(-0.6, 0.25)                     # antipodal side: b's sign folded in
    r0, r1 = K.slerp_weights(np.array([-0.6]), np.array([0.25]))
    assert w1 < 0 and abs(w0 - r0[0]) < 1e-15 and abs(w1 - r1[0]) < 1e-15


# -- lerp_pose ----------------------------------------------------------------------------

@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("memory", LAYOUTS)
@pytest.mark.parametrize("alias", [None, "a", "b"])
def test_lerp_pose_matches_reference(layout, dtype, memory, alias):
    rng = np.random.default_rng(1)
    batch = 40
    a, b = random_pose(layout, batch, rng, dtype, memory), random_pose(layout, batch, rng, dtype, memory)
    set_edge_rows(layout, a, b)
    t = rng.uniform(0, 1, batch).astype(dtype)
    t[[0, 6]] = 0.0
    t[[1, 7]] = 1.0
    want = ref_lerp(layout, a, b, t)
    out = {"a": a, "b": b}.get(alias) or buffer(layout, batch, dtype, memory)
    assert F.lerp_pose(layout, a, b, t, out)
    assert_pose_close(out, want, dtype)
    if alias is None:
        np.testing.assert_array_equal(out.quats[[0, 6]], a.quats[[0, 6]])   # t = 0 is a exactly


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), batch=st.integers(0, 9), dtype=st.sampled_from(DTYPES),
       memory=st.sampled_from(LAYOUTS))
def test_lerp_pose_random_batches(seed, batch, dtype, memory):
    layout = mixed_layout()
    rng = np.random.default_rng(seed)
    a, b = random_pose(layout, batch, rng, dtype, memory), random_pose(layout, batch, rng, dtype, memory)
    t = rng.choice([0.0, 1.0, 0.5, rng.uniform()], size=batch).astype(dtype)
    out = buffer(layout, batch, dtype, memory)
    assert F.lerp_pose(layout, a, b, t, out)
    assert_pose_close(out, ref_lerp(layout, a, b, t), dtype)


def test_lerp_pose_mixed_memory_orders():
    layout = mixed_layout()
    rng = np.random.default_rng(2)
    a = random_pose(layout, 12, rng, np.float64, "plain")
    b = random_pose(layout, 12, rng, np.float64, "component-major")
    t = rng.uniform(0, 1, 12)
    out = buffer(layout, 12, np.float64, "component-major")
    assert F.lerp_pose(layout, a, b, t, out)
    assert_pose_close(out, ref_lerp(layout, a, b, t), np.float64)


def test_unsupported_cases_return_false_without_writing():
    layout = mixed_layout()
    rng = np.random.default_rng(3)
    a, b = random_pose(layout, 5, rng, np.float64, "plain"), random_pose(layout, 5, rng, np.float64, "plain")
    out = Pose(np.full_like(a.floats, 7.0), np.full_like(a.quats, 7.0))
    half = Pose(a.floats.astype(np.float16), a.quats.astype(np.float16))
    assert not F.lerp_pose(layout, half, half, np.zeros(5, np.float16), half)
    assert not F.lerp_pose(layout, a, b.astype(np.float32), np.zeros(5), out)     # mixed dtypes
    assert not F.lerp_pose(layout, a, b, np.zeros(4), out)                        # wrong t shape
    assert not F.additive(layout, a, b, np.zeros((5, 1)), out)
    assert not F.combine_part(layout, a, b.astype(np.float32), np.arange(2), np.arange(2), np.ones(5))
    assert not F.weighted_pose(layout, [a, b], np.ones((5, 2)), [], np.zeros(5, int), out)
    assert (out.floats == 7.0).all() and (out.quats == 7.0).all()


def test_float32_t_is_cast_for_float64_poses():
    layout = mixed_layout()
    rng = np.random.default_rng(4)
    a, b = random_pose(layout, 6, rng, np.float64, "plain"), random_pose(layout, 6, rng, np.float64, "plain")
    t = rng.uniform(0, 1, 6).astype(np.float32)
    out = R.new_like(a)
    assert F.lerp_pose(layout, a, b, t, out)
    assert_pose_close(out, ref_lerp(layout, a, b, t.astype(np.float64)), np.float64)


# -- additive -----------------------------------------------------------------------------

@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("memory", LAYOUTS)
@pytest.mark.parametrize("alias", [None, "base", "delta"])
@pytest.mark.parametrize("factor", ["none", "random"])
def test_additive_matches_reference(layout, dtype, memory, alias, factor):
    rng = np.random.default_rng(5)
    batch = 30
    base, delta = random_pose(layout, batch, rng, dtype, memory), random_pose(layout, batch, rng, dtype, memory)
    set_edge_rows(layout, base, delta)
    delta.quats[6] = (1.0, 0.0, 0.0, 0.0)                   # identity: |v| = 0
    delta.quats[7] = (-1.0, 1e-14, 0.0, 0.0)                # |v| < 1e-12, w < 0
    delta.quats[8] *= -1.0                                  # the other hemisphere
    for col in layout.scale:
        delta.floats[9, col], delta.floats[10, col], delta.floats[11, col] = 0.0, -1.5, 1.0
    f = None
    if factor == "random":
        f = rng.uniform(-3.0, 3.0, batch).astype(dtype)
        f[:6] = (0.0, 1.0, -1.0, 2.5, -0.3, 0.5)
        f[9] = 2.0                                          # 0^2 on a scale column
    want = R._additive(layout, base.copy(), delta.copy(), f, R.new_like(base))
    out = {"base": base, "delta": delta}.get(alias) or buffer(layout, batch, dtype, memory)
    assert F.additive(layout, base, delta, f, out)
    assert_pose_close(out, want, dtype)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("factor", ["none", "random"])
def test_additive_into_rows_equals_additive_then_scatter(dtype, factor):
    """`rows=` / `split=` / `second=` (a state body written straight into its machine's
    result and fade sources): row r lands in row rows[r] of `out` (r < split) or of
    `second`, bit for bit the plain call's row r; other rows are left alone. Rows out of
    range, a wrong index dtype or a target of other slots decline without writing."""
    layout = mixed_layout()
    rng = np.random.default_rng(11)
    batch = 12
    base = random_pose(layout, batch, rng, dtype, "component-major")
    delta = random_pose(layout, batch, rng, dtype, "component-major")
    f = None if factor == "none" else rng.uniform(-1.5, 1.5, batch).astype(dtype)
    plain = buffer(layout, batch, dtype, "component-major")
    assert F.additive(layout, base, delta, f, plain)
    out, second = buffer(layout, 20, dtype, "component-major"), buffer(layout, 5, dtype, "component-major")
    out.floats[...], out.quats[...] = 7.0, 7.0
    second.floats[...], second.quats[...] = 9.0, 9.0
    split = 8
    rows = np.concatenate((rng.permutation(20)[:split], rng.permutation(5)[: batch - split])).astype(np.intp)
    assert F.additive(layout, base, delta, f, out, rows=rows, split=split, second=second)
    np.testing.assert_array_equal(out.floats[rows[:split]], plain.floats[:split])
    np.testing.assert_array_equal(out.quats[rows[:split]], plain.quats[:split])
    np.testing.assert_array_equal(second.floats[rows[split:]], plain.floats[split:])
    np.testing.assert_array_equal(second.quats[rows[split:]], plain.quats[split:])
    untouched = np.setdiff1d(np.arange(20), rows[:split])
    assert (out.floats[untouched] == 7.0).all() and (out.quats[untouched] == 7.0).all()
    assert (second.floats[np.setdiff1d(np.arange(5), rows[split:])] == 9.0).all()
    # one target (split = B, no second): the same as a scatter into `out`
    whole = buffer(layout, 20, dtype, "component-major")
    at = rng.permutation(20)[:batch].astype(np.intp)
    assert F.additive(layout, base, delta, f, whole, rows=at)
    np.testing.assert_array_equal(whole.quats[at], plain.quats)
    np.testing.assert_array_equal(whole.floats[at], plain.floats)
    for bad in (np.where(np.arange(batch) == 3, 20, at), at.astype(np.int32), at[:-1]):
        before = whole.quats.copy()
        assert not F.additive(layout, base, delta, f, whole, rows=bad)
        np.testing.assert_array_equal(whole.quats, before)
    narrow = Pose(whole.floats, whole.quats[:, :-1])
    assert not F.additive(layout, base, delta, f, narrow, rows=at)
    # a target that is (a view of) an input: the kernel would read rows it has written
    keep = (base.floats.copy(), base.quats.copy())
    assert not F.additive(layout, base, delta, f, base, rows=np.arange(batch, dtype=np.intp)[::-1].copy())
    fine = buffer(layout, 5, dtype, "component-major")
    assert F.additive(layout, base, delta, f, out, rows=rows, split=split, second=fine)
    assert not F.additive(layout, base, delta, f, out, rows=rows, split=split,
                          second=Pose(delta.floats[:5], delta.quats[:5]))
    np.testing.assert_array_equal(base.floats, keep[0])
    np.testing.assert_array_equal(base.quats, keep[1])


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("weights", ["equal", "mixed"])
def test_dissolve_into_rows_equals_gather_dissolve_scatter(dtype, weights):
    """`blend.dissolve(rows=)` (a machine's fading rows, in place in its result): row k
    of `a` with row rows[k] of `b` into row rows[k] of `out` = `b` — the compiled
    `lerp_pose(rows=)` when both inputs are present with equal weights, else gathered
    and scattered — bit for bit the dissolve of the gathered rows, on both backends;
    other rows are left alone. `lerp_pose(rows=)` declines rows out of range."""
    from graphrt.runtime import backend
    layout = mixed_layout()
    rng = np.random.default_rng(17)
    k, size = 9, 25
    a = random_pose(layout, k, rng, dtype, "component-major")
    rows = rng.permutation(size)[:k].astype(np.intp)
    t = rng.uniform(0, 1, k)
    t[:2] = (0.0, 1.0)
    wa = np.ones(k)
    wb = np.ones(k) if weights == "equal" else np.where(rng.random(k) < 0.4, 0.0, 1.0)
    for kernels in (None, backend.kernels_for("numba")):
        b = random_pose(layout, size, rng, dtype, "component-major")
        sub = Pose(b.floats[rows], b.quats[rows])
        want, want_w = R.dissolve(layout, a, wa, sub, wb, t, out=R.new_like(sub), kernels=kernels)
        before = Pose(b.floats.copy(), b.quats.copy())
        got, got_w = R.dissolve(layout, a, wa, b, wb, t, out=b, rows=rows, kernels=kernels)
        assert got is b
        np.testing.assert_array_equal(got_w, want_w)
        np.testing.assert_array_equal(b.floats[rows], want.floats)
        np.testing.assert_array_equal(b.quats[rows], want.quats)
        others = np.setdiff1d(np.arange(size), rows)
        np.testing.assert_array_equal(b.floats[others], before.floats[others])
        np.testing.assert_array_equal(b.quats[others], before.quats[others])
    assert F.lerp_pose(layout, a, b, t.astype(dtype), b, rows=rows)
    bad = rows.copy()
    bad[0] = size
    assert not F.lerp_pose(layout, a, b, t.astype(dtype), b, rows=bad)
    assert not F.lerp_pose(layout, a, b, t.astype(dtype), b, rows=rows.astype(np.int32))
    # `out` may be `b` (row rows[k] is read and written by row k alone) but not `a`
    assert not F.lerp_pose(layout, a, a, t.astype(dtype), a, rows=np.arange(k, dtype=np.intp)[::-1].copy())


# -- weighted -----------------------------------------------------------------------------

def weighted_case(layout, kk: int, dtype, memory: str, seed: int):
    """K poses, coefficients with zero columns and zero entries, NaN in every row an input
    has e = 0 (and everywhere in unused inputs). Returns poses, clean copies, e, used, heavy."""
    rng = np.random.default_rng(seed)
    batch = 24
    poses = [random_pose(layout, batch, rng, dtype, memory) for _ in range(kk)]
    for p in poses:
        p.floats[3, layout.scale] = 1.0                      # unit scales: log 0, exp 0
        p.floats[4, layout.scale] = -1.0                     # non-positive: left out of the mean
    clean = [p.copy() for p in poses]
    c = rng.uniform(0, 1, (batch, kk))
    c[rng.uniform(size=(batch, kk)) < 0.3] = 0.0
    if kk > 2:
        c[:, 1] = 0.0                                        # an unused input
    c[0] = 0.0                                               # a dead row
    c[1] = 0.0
    c[1, 0] = 1.0                                            # one-hot on input 0
    e, _, _ = R.normalize_coefficients(c, np.ones((batch, kk)))
    used = [k for k in range(kk) if e[:, k].any()]
    heavy = np.argmax(e, axis=1)
    e = e.astype(dtype)
    # the reference reads every row of a used input; feed it the clean copies
    for k, p in enumerate(poses):
        rows = e[:, k] == 0
        p.floats[rows] = np.nan
        p.quats[rows] = np.nan
    return poses, clean, e, used, heavy


# Every K is its own compiled specialisation (a tuple of K arrays): all of 1..9 in one
# dtype and memory order, a few in the others, to keep the cold-cache compile short.
WEIGHTED_CASES = ([(np.float64, "component-major", k) for k in range(1, 10)]
                  + [(d, m, k) for d in DTYPES for m in LAYOUTS for k in (2, 3)
                     if (d, m) != (np.float64, "component-major")])


@pytest.mark.parametrize("dtype, memory, kk", WEIGHTED_CASES)
def test_weighted_matches_reference(dtype, memory, kk):
    layout = mixed_layout()
    poses, clean, e, used, heavy = weighted_case(layout, kk, dtype, memory, seed=kk)
    want = ref_weighted(layout, clean, e, used, heavy)
    out = buffer(layout, e.shape[0], dtype, memory)
    assert F.weighted_pose(layout, poses, e, used, heavy, out)
    live = e.max(axis=1) > 0
    assert_pose_close(out, want, dtype, rows=live)
    assert np.isfinite(out.floats).all() and np.isfinite(out.quats).all()
    # dead rows: the additive identity (the caller writes the rest pose there)
    np.testing.assert_array_equal(out.quats[~live], np.broadcast_to([1.0, 0.0, 0.0, 0.0], out.quats[~live].shape))


@pytest.mark.parametrize("dtype", DTYPES)
def test_weighted_real_layouts_and_alias(layout, dtype):
    poses, clean, e, used, heavy = weighted_case(layout, 4, dtype, "component-major", seed=11)
    want = ref_weighted(layout, clean, e, used, heavy)
    out = poses[heavy[5]]                                    # out aliasing an input
    assert F.weighted_pose(layout, poses, e, used, heavy, out)
    live = e.max(axis=1) > 0
    assert_pose_close(out, want, dtype, rows=live)


def test_weighted_edge_quaternions():
    """Antipodal inputs land on the heaviest one's hemisphere; opposite equal weights
    cancel to zero and normalise to the identity."""
    layout = mixed_layout()
    rng = np.random.default_rng(12)
    a = random_pose(layout, 3, rng, np.float64, "plain")
    b = a.copy()
    b.quats *= -1.0
    e = np.array([[0.7, 0.3], [0.5, 0.5], [0.2, 0.8]])
    heavy = np.argmax(e, axis=1)
    want = ref_weighted(layout, [a, b], e, [0, 1], heavy)
    out = R.new_like(a)
    assert F.weighted_pose(layout, [a, b], e, [0, 1], heavy, out)
    assert_pose_close(out, want, np.float64)


def test_weighted_mixed_memory_orders_fall_back():
    layout = mixed_layout()
    rng = np.random.default_rng(13)
    a = random_pose(layout, 4, rng, np.float64, "plain")
    b = random_pose(layout, 4, rng, np.float64, "component-major")
    e = np.full((4, 2), 0.5)
    out = R.new_like(a)
    before = out.floats.copy()
    assert not F.weighted_pose(layout, [a, b], e, [0, 1], np.zeros(4, dtype=np.intp), out)
    np.testing.assert_array_equal(out.floats, before)
    # an unused input of another memory order is never read: fine
    e[:, 0], e[:, 1] = 1.0, 0.0
    assert F.weighted_pose(layout, [a, b], e, [0], np.zeros(4, dtype=np.intp), out)
    np.testing.assert_allclose(out.floats, a.floats, rtol=1e-15)


# -- combine_part -------------------------------------------------------------------------

@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("memory", LAYOUTS)
def test_combine_part_matches_reference(layout, dtype, memory):
    rng = np.random.default_rng(21)
    batch = 30
    result, part = random_pose(layout, batch, rng, dtype, memory), random_pose(layout, batch, rng, dtype, memory)
    set_edge_rows(layout, result, part)
    fc = np.flatnonzero(rng.uniform(size=layout.num_floats) < 0.5)
    qc = np.flatnonzero(rng.uniform(size=layout.num_quats) < 0.5)
    alpha = rng.uniform(0, 1, batch).astype(dtype)
    alpha[[6, 7, 8]] = 0.0
    alpha[[1, 9]] = 1.0
    want = ref_combine_part(layout, result, part, fc, qc, alpha)
    part.floats[[6, 7, 8]] = np.nan                          # alpha = 0: never read
    part.quats[[6, 7, 8]] = np.nan
    assert F.combine_part(layout, result, part, fc, qc, alpha)
    assert_pose_close(result, want, dtype)


def test_combine_part_empty_selections():
    layout = mixed_layout()
    rng = np.random.default_rng(22)
    result, part = random_pose(layout, 5, rng, np.float64, "plain"), random_pose(layout, 5, rng, np.float64, "plain")
    before = result.copy()
    empty = np.zeros(0, dtype=np.intp)
    assert F.combine_part(layout, result, part, empty, empty, np.full(5, 0.5))
    assert_pose_close(result, before, np.float64)
    qc = np.arange(layout.num_quats)
    assert F.combine_part(layout, result, part, empty, qc, np.full(5, 0.5))
    np.testing.assert_array_equal(result.floats, before.floats)


# -- real rigs and clips ------------------------------------------------------------------

def clip_poses(rig, clip, times: np.ndarray, dtype, memory: str) -> tuple[PoseLayout, Pose]:
    layout = PoseLayout.from_rig(rig)
    bound = clip.bind(rig, [n for n in MOVER_EXTRAS if n not in set(rig.float_names)], strict=False)
    sampled = bound.evaluate(times, dtype)
    pose = buffer(layout, times.size, dtype, memory)
    pose.floats[...] = sampled.floats
    pose.quats[...] = sampled.quats
    return layout, pose


REAL = [("bvh/02_01.bvh", {}), ("bvh/02_01.bvh", {"quaternions": True}), ("gltf/CesiumMan.gltf", {})]


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("source", REAL, ids=["bvh-euler", "bvh-quat", "gltf"])
def test_real_clip_poses(source, dtype):
    from graphrt.formats import load_clip, load_rig
    relative, options = source
    path = shared_file(relative)
    rig = load_rig(path, **options)
    clip = load_clip(path, rig=rig, **options)
    rng = np.random.default_rng(31)
    batch = 48
    span = clip.end - clip.start
    times_a = clip.start + rng.uniform(0, 1, batch) * span
    times_b = clip.start + rng.uniform(0, 1, batch) * span
    times_b[:4] = times_a[:4]                                # equal poses
    layout, a = clip_poses(rig, clip, times_a, dtype, "component-major")
    _, b = clip_poses(rig, clip, times_b, dtype, "plain")
    t = rng.uniform(0, 1, batch).astype(dtype)
    out = buffer(layout, batch, dtype, "component-major")
    assert F.lerp_pose(layout, a, b, t, out)
    assert_pose_close(out, ref_lerp(layout, a, b, t), dtype)

    f = rng.uniform(-1.5, 2.5, batch).astype(dtype)
    out = buffer(layout, batch, dtype, "component-major")
    assert F.additive(layout, a, b, f, out)
    assert_pose_close(out, R._additive(layout, a, b, f, R.new_like(a)), dtype)

    _, c = clip_poses(rig, clip, clip.start + rng.uniform(0, 1, batch) * span, dtype, "component-major")
    b2 = copy_as(b, "component-major")
    e, _, _ = R.normalize_coefficients(rng.uniform(0, 1, (batch, 3)), np.ones((batch, 3)))
    e = e.astype(dtype)
    heavy = np.argmax(e, axis=1)
    out = buffer(layout, batch, dtype, "component-major")
    assert F.weighted_pose(layout, [a, b2, c], e, [0, 1, 2], heavy, out)
    assert_pose_close(out, ref_weighted(layout, [a, b2, c], e, [0, 1, 2], heavy), dtype)

    fc = np.arange(0, layout.num_floats, 3)
    qc = np.arange(0, layout.num_quats, 2)
    alpha = rng.uniform(-0.2, 1, batch).clip(0, 1).astype(dtype)
    want = ref_combine_part(layout, a, b2, fc, qc, alpha)
    assert F.combine_part(layout, a, b2, fc, qc, alpha)
    assert_pose_close(a, want, dtype)


@pytest.mark.parametrize("dtype", DTYPES)
def test_nan_rows_stay_in_their_rows(dtype):
    """NaN rows (an absent input that the caller overwrites) raise nothing and leave the
    other rows exact: no division by zero or domain error inside the kernels."""
    layout = mixed_layout()
    rng = np.random.default_rng(41)
    a, b = random_pose(layout, 8, rng, dtype, "component-major"), random_pose(layout, 8, rng, dtype, "plain")
    t = rng.uniform(0, 1, 8).astype(dtype)
    f = rng.uniform(-2, 2, 8).astype(dtype)
    want_lerp = ref_lerp(layout, a, b, t)
    want_add = R._additive(layout, a, b, f, R.new_like(a))
    for pose in (a, b):
        pose.floats[[2, 5]] = np.nan
        pose.quats[[2, 5]] = np.nan
    b.floats[3] = np.inf
    b.quats[3] = 0.0
    ok = np.array([0, 1, 4, 6, 7])
    out = buffer(layout, 8, dtype, "component-major")
    assert F.lerp_pose(layout, a, b, t, out)
    assert_pose_close(out, want_lerp, dtype, rows=ok)
    assert np.isnan(out.quats[[2, 5]]).all()
    assert F.additive(layout, a, b, f, out)
    assert_pose_close(out, want_add, dtype, rows=ok)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), batch=st.integers(0, 9), dtype=st.sampled_from(DTYPES),
       memory=st.sampled_from(LAYOUTS), with_factor=st.booleans())
def test_additive_and_combine_random_batches(seed, batch, dtype, memory, with_factor):
    layout = mixed_layout()
    rng = np.random.default_rng(seed)
    a, b = random_pose(layout, batch, rng, dtype, memory), random_pose(layout, batch, rng, dtype, memory)
    f = rng.choice([0.0, 1.0, -1.0, 2.0, rng.uniform(-4, 4)], size=batch).astype(dtype) if with_factor else None
    out = buffer(layout, batch, dtype, memory)
    assert F.additive(layout, a, b, f, out)
    assert_pose_close(out, R._additive(layout, a, b, f, R.new_like(a)), dtype)
    fc = np.flatnonzero(rng.uniform(size=layout.num_floats) < 0.5)
    qc = np.flatnonzero(rng.uniform(size=layout.num_quats) < 0.5)
    alpha = rng.choice([0.0, 1.0, rng.uniform()], size=batch).astype(dtype)
    want = ref_combine_part(layout, a, b, fc, qc, alpha)
    assert F.combine_part(layout, a, b, fc, qc, alpha)
    assert_pose_close(a, want, dtype)


# -- weight rules -------------------------------------------------------------------------

def _bitwise_equal(got: np.ndarray, want: np.ndarray) -> bool:
    """Equal values, dtypes and signs of zero (any NaN equals any NaN)."""
    if got.dtype != want.dtype or got.shape != want.shape:
        return False
    if got.dtype == np.bool_:
        return bool(np.array_equal(got, want))
    return bool(np.array_equal(got, want, equal_nan=True)
                and np.array_equal(np.signbit(got) | np.isnan(got), np.signbit(want) | np.isnan(want)))


def random_coefficients(rng: np.random.Generator, batch: int, kk: int) -> tuple[np.ndarray, np.ndarray]:
    """(B, K) coefficients and weights with the special values the weight rules meet:
    zeros of both signs, negatives, NaN, inf, tiny weights, rows with nothing present."""
    c = rng.random((batch, kk)) * 10.0 ** rng.integers(-5, 5, (batch, kk))
    w = (rng.random((batch, kk)) < 0.6) * rng.choice([1.0, 0.5, 2.0, 1e-300], (batch, kk))
    pick = rng.random((batch, kk))
    c[pick < 0.1] = 0.0
    c[(pick > 0.1) & (pick < 0.15)] = -0.0
    c[(pick > 0.15) & (pick < 0.2)] = -1.0
    w[(pick > 0.2) & (pick < 0.22)] = -0.0
    w[(pick > 0.22) & (pick < 0.24)] = -0.5
    w[(pick > 0.3) & (pick < 0.31)] = np.nan
    c[(pick > 0.4) & (pick < 0.41)] = np.nan
    w[(pick > 0.5) & (pick < 0.505)] = np.inf
    w[rng.random(batch) < 0.1] = 0.0
    c[rng.random(batch) < 0.1] = 0.0
    return c, w


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), batch=st.integers(0, 90), kk=st.integers(0, 20))
def test_normalize_coefficients_kernel_is_bit_for_bit(seed, batch, kk):
    c, w = random_coefficients(np.random.default_rng(seed), batch, kk)
    with np.errstate(all="ignore"):
        want = R.normalize_coefficients(c, w)
        got = F.normalize_coefficients(c, w)
    assert got is not None
    assert all(_bitwise_equal(g, x) for g, x in zip(got, want))


def test_normalize_coefficients_kernel_through_the_backend():
    from graphrt.runtime.backend import kernels_for
    kern = kernels_for("numba")
    c, w = random_coefficients(np.random.default_rng(7), 300, 9)
    with np.errstate(all="ignore"):
        got, want = R.normalize_coefficients(c, w, kern), R.normalize_coefficients(c, w)
    assert all(_bitwise_equal(g, x) for g, x in zip(got, want))
    # Cases the kernel leaves to numpy: other dtypes, shapes that only broadcast.
    assert F.normalize_coefficients(c.astype(np.float32), w.astype(np.float32)) is None
    assert F.normalize_coefficients(c, w[:1]) is None


def test_float32_polynomials_are_within_float32_rounding():
    """The shorter float32 series of `sincos_half_pi` and `atan_twelfth` (and so
    `atan2_inv`) stay within a few float32 ulps of libm."""
    x = np.linspace(0.0, math.pi / 2, 2001).astype(np.float32)
    got = np.array([M.sincos_half_pi(v) for v in x])
    np.testing.assert_allclose(got[:, 0], np.sin(x.astype(np.float64)), rtol=0, atol=2.5e-7)
    np.testing.assert_allclose(got[:, 1], np.cos(x.astype(np.float64)), rtol=0, atol=2.5e-7)
    c = np.linspace(0.0, 1.0, 2001).astype(np.float32)
    s = np.sqrt((1 - c) * (1 + c))
    got = [M.atan2_inv(u, v, u == 0)[0] for u, v in zip(s, c)]
    np.testing.assert_allclose(got, np.arccos(c.astype(np.float64)), rtol=0, atol=4e-7)
    assert M.single(np.float32(1.0)) and not M.single(1.0)


def test_additive_factors_within_one_and_beyond_agree():
    """`additive` takes the cheaper sines on rows with |f| ≤ 1 and the reduced ones
    elsewhere: both match the reference, also at the switch (|f| = 1 ± ulp)."""
    layout = mixed_layout()
    rng = np.random.default_rng(11)
    for dtype in DTYPES:
        f = np.array([1.0, -1.0, np.nextafter(1.0, 2.0), -np.nextafter(1.0, 2.0), 0.999, -3.5, 1.5, 0.0],
                     dtype=dtype)
        base, delta = (random_pose(layout, f.size, rng, dtype, "component-major") for _ in range(2))
        out = buffer(layout, f.size, dtype, "component-major")
        assert F.additive(layout, base, delta, f, out)
        assert_pose_close(out, R._additive(layout, base, delta, f, R.new_like(base)), dtype)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), batch=st.integers(0, 90), kk=st.integers(0, 20),
       dtype=st.sampled_from(DTYPES))
def test_weight_plan_kernel_is_bit_for_bit(seed, batch, kk, dtype):
    """e in the pose dtype, out weight, dead, used inputs and argmax (NaN rows included)."""
    c, w = random_coefficients(np.random.default_rng(seed), batch, kk)
    with np.errstate(all="ignore"):
        want = R.weight_plan(c, w, dtype)
        got = F.weight_plan(c, w, dtype)
    assert got is not None
    for g, x in zip(got[:3], want[:3]):
        assert _bitwise_equal(g, x)
    assert got[3] == want[3] and all(type(k) is int for k in got[3])
    if want[4] is None:
        assert got[4] is None
    else:
        assert got[4].dtype == want[4].dtype and np.array_equal(got[4], want[4])
