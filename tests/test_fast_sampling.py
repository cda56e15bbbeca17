"""graphrt.fast.sampling (numba) against the numpy reference `group.sample_into`.

Every case builds real packs (`FloatPack.build` / `QuatPack.build`), samples each group
with both backends and compares: float64 within 1e-12 (floats relative), float32 within
2e-6. Blocks are filled with NaN first, so an element the kernel forgets to write fails.
"""
from __future__ import annotations

import warnings

import numba  # noqa: F401  (a test dependency: a missing numba must fail, not skip)
import numpy as np
import pytest
from conftest import shared_file
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.clip import Clip, FloatTrack, Interpolation, QuatTrack
from graphrt.fast.sampling import _sin_cos, bind_clip, sample_float_group, sample_quat_group
from graphrt.pose import Pose
from graphrt.runtime.backend import kernels_for
from graphrt.formats import bvh, gltf
from graphrt.sampling import FloatPack, QuatPack, _Workspace

I = Interpolation
MODES = [I.LINEAR, I.STEP, I.CUBICSPLINE]
DTYPES = [np.float64, np.float32]
LAYOUTS = ["contiguous", "component-major", "strided"]


# -- helpers ----------------------------------------------------------------------------
def reference(group, t: np.ndarray, shape: tuple, dtype) -> np.ndarray:
    block = np.empty((t.shape[0],) + shape, dtype=dtype)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # NaN times: numpy's cast warns
        group.sample_into(t, block, _Workspace())
    return block


def empty_block(n: int, shape: tuple, dtype, layout: str) -> np.ndarray:
    """A NaN-filled (n, *shape) block: C order, component-major (the last axis
    outermost in memory, as the runtime's (4, B, N) quaternion buffers) or a strided
    slice of a larger array."""
    if layout == "contiguous":
        block = np.empty((n,) + shape, dtype=dtype)
    elif layout == "component-major":
        block = np.empty(shape[-1:] + (n,) + shape[:-1], dtype=dtype)
        block = np.moveaxis(block, 0, -1)
    else:
        block = np.empty((2 * n + 1,) + tuple(2 * s for s in shape), dtype=dtype)
        block = block[(slice(1, None, 2),) + (slice(None, None, 2),) * len(shape)]
    block[...] = np.nan
    assert block.shape == (n,) + shape
    return block


def fast(group, t: np.ndarray, shape: tuple, dtype, layout: str = "contiguous") -> np.ndarray:
    block = empty_block(t.shape[0], shape, dtype, layout)
    kernel = sample_quat_group if len(shape) == 2 else sample_float_group
    assert kernel(group, t, block) is True
    return block


def assert_close_floats(got: np.ndarray, want: np.ndarray, dtype) -> None:
    tol = 1e-12 if np.dtype(dtype) == np.float64 else 2e-6
    scale = max(1.0, float(np.nanmax(np.abs(want)))) if want.size else 1.0
    np.testing.assert_allclose(got, want, rtol=tol, atol=tol * scale, equal_nan=True)


def assert_close_quats(got: np.ndarray, want: np.ndarray, dtype) -> None:
    tol = 1e-12 if np.dtype(dtype) == np.float64 else 2e-6
    np.testing.assert_allclose(got, want, rtol=0, atol=tol, equal_nan=True)


def check_pack(pack, t: np.ndarray, layout: str = "contiguous") -> int:
    """Every group of a pack, both backends at times t; returns the number of groups."""
    quats = isinstance(pack, QuatPack)
    for group in pack.groups:
        shape = (group.width, 4) if quats else (group.width,)
        want = reference(group, t, shape, pack.dtype)
        got = fast(group, t, shape, pack.dtype, layout)
        (assert_close_quats if quats else assert_close_floats)(got, want, pack.dtype)
    return len(pack.groups)


def probe_times(times: np.ndarray, rng: np.random.Generator, n_random: int = 50) -> np.ndarray:
    """Before, after, exactly at and one ulp either side of every key, midway, random."""
    times = np.asarray(times, dtype=np.float64)
    span = max(float(times[-1] - times[0]), 1.0)
    parts = [times, np.nextafter(times, -np.inf), np.nextafter(times, np.inf),
             np.array([times[0] - span, times[0] - 1e-9, times[-1] + 1e-9, times[-1] + span, -np.inf, np.inf]),
             rng.uniform(times[0] - 0.1 * span, times[-1] + 0.1 * span, n_random)]
    if times.shape[0] > 1:
        parts.append(times[:-1] + 0.5 * np.diff(times))
    return np.concatenate(parts)


def unit(q: np.ndarray) -> np.ndarray:
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def key_times(kind: str, k: int, rng: np.random.Generator) -> np.ndarray:
    if kind == "uniform":
        return 0.25 + np.arange(k) / 30.0                    # BVH-like: frame i at i·Δt
    if kind == "jittered":                                   # uniform within the tolerance
        step = 0.04
        jitter = rng.uniform(-0.2, 0.2, k) * step
        jitter[[0, -1]] = 0.0
        return -1.0 + step * np.arange(k) + jitter
    return np.cumsum(rng.uniform(0.001, 0.3, k)) - 0.5       # no pattern


def float_tracks(times: np.ndarray, mode: I, width: int, rng: np.random.Generator) -> list[FloatTrack]:
    k = times.shape[0]
    cubic = mode is I.CUBICSPLINE
    return [FloatTrack(f"c{j}", times, rng.normal(size=k) * 10.0 ** rng.integers(-2, 3), mode,
                       rng.normal(size=k) if cubic else None, rng.normal(size=k) if cubic else None)
            for j in range(width)]


def quat_tracks(times: np.ndarray, mode: I, width: int, rng: np.random.Generator) -> list[QuatTrack]:
    """Smooth-ish rotations (as clips are) with some exact repeats and sign flips."""
    k = times.shape[0]
    out = []
    for j in range(width):
        q = unit(np.array([1.0, 0.0, 0.0, 0.0]) + np.cumsum(rng.normal(size=(k, 4)) * 0.3, axis=0))
        if k > 2:
            q[1] = q[0]                    # equal keys: θ = 0
        if k > 2 and mode is not I.CUBICSPLINE:
            # antipodal: the short way is no motion (a cubic between ±q would pass
            # through 0 and measure nothing but float32 cancellation)
            q[2] = -q[1]
        if mode is I.CUBICSPLINE:
            out.append(QuatTrack(f"q{j}", times, q, mode, rng.normal(size=(k, 4)) * 0.2,
                                 rng.normal(size=(k, 4)) * 0.2))
        else:
            out.append(QuatTrack(f"q{j}", times, q, mode))
    return out


# -- synthetic tracks ---------------------------------------------------------------------
@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("spacing", ["uniform", "jittered", "irregular"])
@pytest.mark.parametrize("mode", MODES)
def test_floats_match_numpy(mode, spacing, dtype, layout):
    rng = np.random.default_rng([MODES.index(mode), len(spacing)])
    times = key_times(spacing, 40, rng)
    pack = FloatPack.build(float_tracks(times, mode, 7, rng), dtype=dtype)
    assert (pack.groups[0].segments.uniform_step > 0) == (spacing != "irregular")
    assert check_pack(pack, probe_times(times, rng), layout) == 1


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("spacing", ["uniform", "jittered", "irregular"])
@pytest.mark.parametrize("mode", MODES)
def test_quats_match_numpy(mode, spacing, dtype, layout):
    rng = np.random.default_rng([MODES.index(mode), len(spacing), 1])
    times = key_times(spacing, 40, rng)
    pack = QuatPack.build(quat_tracks(times, mode, 9, rng), dtype=dtype)
    assert (pack.groups[0].segments.uniform_step > 0) == (spacing != "irregular")
    assert check_pack(pack, probe_times(times, rng), layout) == 1


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("mode", MODES)
def test_at_key_times_the_value_is_the_key(mode, dtype):
    """Exactly at every key time (also with BVH's i·Δt times) the key's value itself."""
    rng = np.random.default_rng(7)
    times = np.arange(61) * (1.0 / 120.0)
    q = quat_tracks(times, mode, 5, rng)
    f = float_tracks(times, mode, 5, rng)
    group = QuatPack.build(q, dtype=dtype).groups[0]
    got = fast(group, times, (5, 4), dtype)
    keys = unit(np.stack([t.values for t in q], axis=1))
    tol = 1e-12 if dtype == np.float64 else 2e-6
    np.testing.assert_allclose(np.abs(np.sum(got * keys, axis=-1)), 1.0, atol=tol)
    got = fast(FloatPack.build(f, dtype=dtype).groups[0], times, (5,), dtype)
    np.testing.assert_allclose(got, np.stack([t.values for t in f], axis=1), rtol=tol, atol=tol)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("mode", MODES)
def test_single_key_tracks_are_constant(mode, dtype):
    rng = np.random.default_rng(3)
    t = np.array([-5.0, 0.0, 1.0, 1.5, 100.0])
    q = [QuatTrack(f"q{j}", np.array([1.0]), rng.normal(size=(1, 4)), mode,
                   np.zeros((1, 4)), np.zeros((1, 4))) for j in range(3)]
    f = [FloatTrack(f"f{j}", np.array([1.0]), rng.normal(size=1), mode, np.zeros(1), np.zeros(1)) for j in range(3)]
    for pack in (QuatPack.build(q, dtype=dtype), FloatPack.build(f, dtype=dtype)):
        for layout in LAYOUTS:
            check_pack(pack, t, layout)
    got = fast(QuatPack.build(q, dtype=dtype).groups[0], t, (3, 4), dtype)
    want = unit(np.stack([x.values[0] for x in q]))
    np.testing.assert_allclose(got, np.broadcast_to(want, got.shape), atol=2e-7)


@pytest.mark.parametrize("dtype", DTYPES)
def test_two_key_groups_and_mixed_packs(dtype):
    """Packs of several groups (different key times, modes, one-key and two-key tracks)."""
    rng = np.random.default_rng(11)
    a, b = key_times("uniform", 2, rng), key_times("irregular", 5, rng)
    f = (float_tracks(a, I.LINEAR, 2, rng) + float_tracks(b, I.STEP, 3, rng)
         + float_tracks(b, I.CUBICSPLINE, 2, rng) + float_tracks(np.array([0.1]), I.LINEAR, 2, rng))
    q = (quat_tracks(a, I.LINEAR, 2, rng) + quat_tracks(b, I.STEP, 2, rng)
         + quat_tracks(b, I.CUBICSPLINE, 2, rng) + quat_tracks(b, I.LINEAR, 3, rng))
    t = np.concatenate([probe_times(a, rng), probe_times(b, rng)])
    assert check_pack(FloatPack.build(f, dtype=dtype), t) == 4
    assert check_pack(QuatPack.build(q, dtype=dtype), t, "component-major") == 4


@pytest.mark.parametrize("dtype", DTYPES)
def test_slerp_edge_cases(dtype):
    """Equal keys, antipodal keys (no motion the short way), a 180° rotation between keys
    (θ = π/2, the polynomial's end), tiny angles; at u = 0, 1 and between."""
    times = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    q0 = unit(np.array([0.3, -0.5, 0.2, 0.7]))
    perp = unit(np.array([-0.5, -0.3, 0.7, -0.2]))              # q0 · perp = 0
    tiny = unit(q0 + 1e-9 * perp)
    keys = np.stack([q0, q0, -q0, perp, tiny, -tiny])
    track = QuatTrack("edge", times, keys, I.LINEAR)
    t = np.concatenate([times, np.linspace(-1.0, 6.0, 141)])
    group = QuatPack.build([track], dtype=dtype).groups[0]
    got = fast(group, t, (1, 4), dtype)
    assert_close_quats(got, reference(group, t, (1, 4), dtype), dtype)
    np.testing.assert_allclose(np.linalg.norm(got, axis=-1), 1.0, atol=1e-12 if dtype == np.float64 else 1e-6)
    mid = fast(group, np.array([0.5, 1.5, 4.5]), (1, 4), dtype)[:, 0]
    np.testing.assert_allclose(np.abs(mid @ q0), 1.0, atol=1e-6)   # equal and antipodal: no motion
    np.testing.assert_allclose(abs(fast(group, np.array([2.5]), (1, 4), dtype)[0, 0] @ q0), np.sqrt(0.5), atol=1e-6)


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("dtype", DTYPES)
def test_cubic_quaternion_through_zero_is_nan_as_numpy(dtype, layout):
    """A cubic curve at the zero quaternion normalises to NaN (numpy's 0/0), not an error."""
    track = QuatTrack("zero", np.array([0.0, 1.0]), np.zeros((2, 4)), I.CUBICSPLINE, np.zeros((2, 4)),
                      np.zeros((2, 4)))
    group = QuatPack.build([track, track], dtype=dtype).groups[0]
    t = np.array([-1.0, 0.0, 0.5, 1.0])
    got = fast(group, t, (2, 4), dtype, layout)
    assert np.isnan(got).all() and np.isnan(reference(group, t, (2, 4), dtype)).all()


def test_nan_times_land_where_numpy_puts_them():
    rng = np.random.default_rng(5)
    t = np.array([np.nan, 0.5, np.nan])
    for spacing in ("uniform", "irregular"):
        times = key_times(spacing, 6, rng)
        for mode in MODES:
            check_pack(FloatPack.build(float_tracks(times, mode, 3, rng)), t)
            check_pack(QuatPack.build(quat_tracks(times, mode, 3, rng)), t)


@pytest.mark.parametrize("k", [1, 4])
@pytest.mark.parametrize("mode", MODES)
def test_empty_batch(mode, k):
    rng = np.random.default_rng(0)
    times = key_times("uniform", k, rng)
    for layout in LAYOUTS:
        fast(QuatPack.build(quat_tracks(times, mode, 2, rng)).groups[0], np.zeros(0), (2, 4), np.float64, layout)
        fast(FloatPack.build(float_tracks(times, mode, 2, rng)).groups[0], np.zeros(0), (2,), np.float64, layout)


def test_unsupported_cases_leave_the_block_alone():
    rng = np.random.default_rng(0)
    times = key_times("uniform", 4, rng)
    qg = QuatPack.build(quat_tracks(times, I.LINEAR, 2, rng)).groups[0]
    fg = FloatPack.build(float_tracks(times, I.LINEAR, 2, rng)).groups[0]
    t = np.array([0.3, 0.4])
    cases = [(qg, t, np.full((2, 2, 4), 7.0, np.float32)),       # block dtype != tables
             (qg, t, np.full((3, 2, 4), 7.0)),                   # wrong row count
             (qg, t.astype(np.float32), np.full((2, 2, 4), 7.0)),
             (fg, t, np.full((2, 3), 7.0)),
             (fg, t[:, None], np.full((2, 2), 7.0))]
    for group, times_, block in cases:
        kernel = sample_quat_group if block.ndim == 3 else sample_float_group
        assert kernel(group, times_, block) is False
        assert np.all(block == 7.0)


@pytest.mark.parametrize("layout", ["contiguous", "component-major"])
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("mode", MODES + ["constant"])
def test_rows_scatter_into_a_larger_block(mode, dtype, layout):
    """rows=: the value at t[r] lands in block[rows[r]]; every other row is untouched."""
    rng = np.random.default_rng(9)
    times = np.array([0.5]) if mode == "constant" else key_times("irregular", 12, rng)
    mode = I.LINEAR if mode == "constant" else mode
    t = probe_times(times, rng, 10)
    rows = rng.permutation(3 * t.shape[0])[:t.shape[0]].astype(np.intp)
    for pack in (FloatPack.build(float_tracks(times, mode, 3, rng), dtype=dtype),
                 QuatPack.build(quat_tracks(times, mode, 3, rng), dtype=dtype)):
        quats = isinstance(pack, QuatPack)
        group = pack.groups[0]
        shape = (3, 4) if quats else (3,)
        block = empty_block(3 * t.shape[0], shape, dtype, layout if quats else "contiguous")
        kernel = sample_quat_group if quats else sample_float_group
        assert kernel(group, t, block, rows=rows) is True
        (assert_close_quats if quats else assert_close_floats)(block[rows], reference(group, t, shape, dtype), dtype)
        others = np.setdiff1d(np.arange(block.shape[0]), rows)
        assert np.isnan(block[others]).all()


def test_bad_rows_leave_the_block_alone():
    rng = np.random.default_rng(0)
    times = key_times("uniform", 4, rng)
    t = np.array([0.3, 0.4, 0.35])
    groups = [(QuatPack.build(quat_tracks(times, mode, 2, rng)).groups[0], (2, 4)) for mode in MODES]
    groups += [(FloatPack.build(float_tracks(times, mode, 2, rng)).groups[0], (2,)) for mode in MODES]
    bad = [np.array([0, 1, 5]), np.array([0, -1, 2]), np.array([0, 1]), np.array([0, 1, 2], dtype=np.int32),
           [0, 1, 2]]
    for group, shape in groups:
        kernel = sample_quat_group if len(shape) == 2 else sample_float_group
        for rows in bad:
            block = np.full((5,) + shape, 7.0)
            assert kernel(group, t, block, rows=rows) is False
            assert np.all(block == 7.0)


@settings(max_examples=40, deadline=None)
@given(k=st.integers(1, 12), uniform=st.booleans(), mode=st.sampled_from(MODES),
       dtype=st.sampled_from(DTYPES), seed=st.integers(0, 2**31))
def test_random_packs(k, uniform, mode, dtype, seed):
    rng = np.random.default_rng(seed)
    times = key_times("uniform" if uniform else "irregular", k, rng)
    t = probe_times(times, rng, 20)
    check_pack(FloatPack.build(float_tracks(times, mode, 3, rng), dtype=dtype), t)
    check_pack(QuatPack.build(quat_tracks(times, mode, 3, rng), dtype=dtype), t, "component-major")


# -- real clips -------------------------------------------------------------------------
GLTF = ["CesiumMan.gltf", "Fox.glb", "InterpolationTest.glb", "RiggedFigure.gltf", "RiggedSimple.gltf",
        "SimpleSkin.gltf"]
BVH = ["002_03.bvh", "02_01.bvh", "102_01.bvh", "131_01.bvh", "131_03.bvh", "cmu_12_01_walk.bvh"]


def check_clip(clip, rng: np.random.Generator) -> tuple[int, int]:
    """Every group of both packs of a clip's sampling plans, both dtypes, and the whole
    clip through `Clip.evaluate` with the kernels; returns the numbers of float and
    quaternion groups."""
    counts = (0, 0)
    for dtype in DTYPES:
        plan = clip._plan(dtype)
        t = np.concatenate([probe_times(np.array([clip.start, clip.end]), rng, 100)]
                           + [np.asarray(g.segments.times) for pack in (plan.sampled, plan.quat_pack)
                              if pack is not None for g in pack.groups])
        check_whole_clip(clip, t, dtype)
        for layout in ("contiguous", "component-major"):
            n_f = 0 if plan.sampled is None else check_pack(plan.sampled, t, "strided" if layout != "contiguous"
                                                            else layout)
            n_q = 0 if plan.quat_pack is None else check_pack(plan.quat_pack, t, layout)
            counts = (n_f, n_q)
    return counts


@pytest.mark.parametrize("name", GLTF)
def test_gltf_clips(name):
    path = shared_file(f"gltf/{name}")
    rng = np.random.default_rng(1)
    groups = [check_clip(gltf.load_clip(path, animation=a), rng) for a in range(len(gltf.animation_names(path)))]
    assert sum(f + q for f, q in groups) > 0


@pytest.mark.parametrize("name", BVH)
def test_bvh_clips(name):
    path = shared_file(f"bvh/{name}")
    rng = np.random.default_rng(2)
    n_f, n_q = check_clip(bvh.load_clip(path), rng)
    assert n_f >= 1 and n_q == 0
    n_f, n_q = check_clip(bvh.load_clip(path, quaternions=True), rng)
    assert n_q >= 1


# -- whole clips: Clip.evaluate through bind_clip ------------------------------------------
KERNELS = kernels_for("numba")


def component_major_pose(clip: Clip, n: int, dtype) -> Pose:
    """A NaN-filled pose of n rows, quaternions as a (4, n, N) buffer (the runtime's)."""
    floats = np.full((n, len(clip.float_names)), np.nan, dtype=dtype)
    quats = np.full((4, n, len(clip.quat_names)), np.nan, dtype=dtype).transpose(1, 2, 0)
    return Pose(floats, quats)


def check_whole_clip(clip: Clip, t: np.ndarray, dtype, rows: np.ndarray | None = None, n_out: int = 0) -> Pose:
    """`clip.evaluate` with the kernels into a component-major pose (rows `rows` of
    n_out) against the numpy reference; rows not written must stay NaN."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # ±inf and NaN times: numpy's mod warns
        want = clip.evaluate(t, dtype=dtype)
        out = component_major_pose(clip, n_out if rows is not None else t.shape[0], dtype)
        got = clip.evaluate(t, dtype=dtype, out=out, kernels=KERNELS, rows=rows)
    assert got is out
    index = slice(None) if rows is None else rows
    assert_close_floats(out.floats[index], want.floats, dtype)
    assert_close_quats(out.quats[index], want.quats, dtype)
    if rows is not None:
        others = np.setdiff1d(np.arange(n_out), rows)
        assert np.isnan(out.floats[others]).all() and np.isnan(out.quats[others]).all()
    return out


def layout_clip(mode, rng: np.random.Generator, wrap: str = "cycle", k: int = 13, width: int = 5,
                float_columns=(2, 3, 4), start: float = 0.25, end: float | None = None) -> Clip:
    """A clip of 7 float channels (tracks on `float_columns`, rest values elsewhere) and
    `width` quaternion slots, all tracked, with keys from `start`."""
    times = np.array([start]) if mode == "constant" else start + np.arange(k) / 30.0
    mode = I.LINEAR if mode == "constant" else mode
    names = [f"f{j}" for j in range(7)]
    floats = float_tracks(times, mode, len(float_columns), rng)
    floats = [FloatTrack(names[c], tr.times, tr.values, tr.interpolation, tr.tan_in, tr.tan_out)
              for c, tr in zip(float_columns, floats)]
    quats = quat_tracks(times, mode, width, rng)
    end = float(times[-1]) if end is None else end
    return Clip("c", tuple(names), tuple(q.name for q in quats), tuple(floats), tuple(quats), start, end, wrap,
                rest_floats=rng.normal(size=7), rest_quats=unit(rng.normal(size=(width, 4))))


@pytest.mark.parametrize("wrap", ["cycle", "extrapolate"])
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("mode", [I.LINEAR, I.STEP, "constant"])
def test_whole_clip_matches_numpy(mode, dtype, wrap):
    """Rest values, the float group, the quaternion group and the clip's cycle in one
    kernel: every time (outside the range, at keys, NaN, ±inf), with and without rows."""
    rng = np.random.default_rng([3, DTYPES.index(dtype), len(wrap)])
    clip = layout_clip(mode, rng, wrap, end=None if mode == "constant" else 0.25 + 14 / 30.0)
    assert bind_clip(clip._plan(dtype), (clip.start, clip.end)) is not None
    t = np.concatenate([probe_times(np.array([clip.start, clip.end]), rng, 40), [np.nan]])
    check_whole_clip(clip, t, dtype)
    rows = rng.permutation(3 * t.shape[0])[:t.shape[0]].astype(np.intp)
    check_whole_clip(clip, t, dtype, rows, 3 * t.shape[0])
    check_whole_clip(clip, np.array([clip.start + 0.1]), dtype)                 # one time
    check_whole_clip(clip, np.zeros(0), dtype)                                  # no time


@pytest.mark.parametrize("dtype", DTYPES)
def test_whole_clip_float_layouts(dtype):
    """Tracked floats first, last, all of them, none; quaternions only."""
    rng = np.random.default_rng(4)
    t = probe_times(0.25 + np.arange(13) / 30.0, rng, 30)
    for columns in [(0, 1), (5, 6), tuple(range(7)), ()]:
        clip = layout_clip(I.LINEAR, rng, float_columns=columns)
        assert bind_clip(clip._plan(dtype), (clip.start, clip.end)) is not None
        check_whole_clip(clip, t, dtype)


@pytest.mark.parametrize("dtype", DTYPES)
def test_whole_clip_of_no_duration(dtype):
    """start = end: once any time is outside, every time is the start (NaN too), as the
    reference's wrap; with none outside a NaN stays NaN."""
    rng = np.random.default_rng(6)
    clip = layout_clip(I.LINEAR, rng, start=0.25, end=0.25)
    check_whole_clip(clip, np.array([0.25, np.nan, 3.0, -1.0]), dtype)
    check_whole_clip(clip, np.array([0.25, np.nan]), dtype)


def test_shapes_left_to_the_group_path():
    """bind_clip declines what its kernel does not cover; evaluate still agrees with numpy."""
    rng = np.random.default_rng(8)
    t = probe_times(0.25 + np.arange(13) / 30.0, rng, 30)
    base = layout_clip(I.LINEAR, rng)
    cubic = layout_clip(I.CUBICSPLINE, rng)
    hermite = FloatTrack("f0", base.float_tracks[0].times, rng.normal(size=13), I.HERMITE,
                         np.zeros(13), np.zeros(13))
    step = FloatTrack("f6", np.array([0.0, 0.5]), np.array([1.0, 2.0]), I.STEP)
    clips = [cubic,                                                              # cubic quaternions
             layout_clip(I.LINEAR, rng, float_columns=(1, 3)),                   # columns apart
             Clip("c", base.float_names, base.quat_names + ("extra",), base.float_tracks, base.quat_tracks,
                  base.start, base.end, "cycle"),                                # a slot at rest
             Clip("c", base.float_names, base.quat_names, base.float_tracks + (hermite,), base.quat_tracks,
                  base.start, base.end, "cycle"),                                # Hermite floats
             Clip("c", base.float_names, base.quat_names, base.float_tracks + (step,), base.quat_tracks,
                  base.start, base.end, "cycle")]                                # two float groups
    for clip in clips:
        for dtype in DTYPES:
            assert bind_clip(clip._plan(dtype), (clip.start, clip.end)) is None
            check_whole_clip(clip, t, dtype)


def test_whole_clip_declines_outputs_it_does_not_cover():
    """Wrong dtypes, quaternions not component-major, bad rows: False, nothing written."""
    rng = np.random.default_rng(10)
    clip = layout_clip(I.LINEAR, rng)
    sampler = bind_clip(clip._plan(np.float64), (clip.start, clip.end))
    t = np.array([0.3, 0.4, 0.35])
    good = component_major_pose(clip, 5, np.float64)
    f32 = component_major_pose(clip, 3, np.float32)
    plain = np.full((3, 5, 4), np.nan)
    cases = [(t, f32.floats, good.quats[:3], None), (t, good.floats[:3], f32.quats, None),
             (t, good.floats[:3], plain, None), (t.astype(np.float32), good.floats[:3], good.quats[:3], None),
             (t, good.floats, good.quats, None),                                  # 5 rows for 3 times
             (t, good.floats, good.quats, np.array([0, 1, 5])), (t, good.floats, good.quats, np.array([0, -1, 2])),
             (t, good.floats, good.quats, np.array([0, 1])),
             (t, good.floats, good.quats, np.array([0, 1, 2], dtype=np.int32)),
             (t, good.floats[:, :6], good.quats, np.array([0, 1, 2]))]           # a column short
    for times, floats, quats, rows in cases:
        assert sampler(times, floats, quats, rows) is False
        assert np.isnan(floats).all() and np.isnan(quats).all()
    assert sampler(t, good.floats, good.quats, np.array([4, 0, 2])) is True


@numba.njit
def _sin_cos_of(x, s, c):
    for i in range(x.shape[0]):
        s[i], c[i] = _sin_cos(x[i])


@pytest.mark.parametrize("dtype", DTYPES)
def test_slerp_sine_and_cosine_polynomials(dtype):
    """`_sin_cos` (economised polynomials of the half angle) against libm on the whole
    slerp range [0, π/2], in the kernels' precision; exact at 0 (keys at key times)."""
    x = np.concatenate([np.linspace(0.0, np.pi / 2, 200001), [1e-300, 1e-8, np.pi / 2]]).astype(dtype)
    s, c = np.empty_like(x), np.empty_like(x)
    _sin_cos_of(x, s, c)
    tol = 1e-15 if dtype == np.float64 else 2e-7
    x64 = x.astype(np.float64)
    assert np.max(np.abs(s - np.sin(x64))) < tol and np.max(np.abs(c - np.cos(x64))) < tol
    assert s[0] == 0.0 and c[0] == 1.0


def _economised(series: list, degree: int, top: float) -> list:
    """Chebyshev economisation in exact rationals: the power series `series` in x on
    [0, top] cut to `degree` by subtracting multiples of the shifted Chebyshev
    polynomials T*_n(x) = T_n(2x/top − 1) from its highest terms (how the coefficients
    of `_sin_cos` were made)."""
    from fractions import Fraction
    top = Fraction(top)
    c = [Fraction(v) for v in series]
    t_prev, t_cur = [Fraction(1)], [Fraction(-1), 2 / top]          # T*_0, T*_1 in powers of x
    shifted = [t_prev, t_cur]
    while len(shifted) < len(c):                                       # T*_{n+1} = 2(2x/top − 1)T*_n − T*_{n−1}
        lin = [Fraction(-2), 4 / top]
        nxt = [Fraction(0)] * (len(t_cur) + 1)
        for i, v in enumerate(t_cur):
            nxt[i] += v * lin[0]
            nxt[i + 1] += v * lin[1]
        for i, v in enumerate(t_prev):
            nxt[i] -= v
        t_prev, t_cur = t_cur, nxt
        shifted.append(t_cur)
    while len(c) - 1 > degree:
        n = len(c) - 1
        a = c[n] / shifted[n][n]
        c = [ci - a * ti for ci, ti in zip(c, shifted[n])][:n]
    return c


def test_sine_and_cosine_coefficients_are_the_economised_series():
    from fractions import Fraction
    from math import factorial, pi

    import graphrt.fast._math as fm
    top = (pi / 4) ** 2 * 1.000001            # h² up to (π/4)², a hair beyond
    sin_h = [Fraction((-1) ** k, factorial(2 * k + 1)) for k in range(14)]      # sin(h)/h in h²
    cos_h = [Fraction((-1) ** k, factorial(2 * k)) for k in range(14)]
    cases = [(sin_h, 6, (fm._SH1, fm._SH2, fm._SH3, fm._SH4, fm._SH5, fm._SH6), np.float64),
             (cos_h, 6, (fm._CH1, fm._CH2, fm._CH3, fm._CH4, fm._CH5, fm._CH6), np.float64),
             (sin_h, 3, (fm._SH1_32, fm._SH2_32, fm._SH3_32), np.float32),
             (cos_h, 4, (fm._CH1_32, fm._CH2_32, fm._CH3_32, fm._CH4_32), np.float32)]
    for series, degree, coefficients, dtype in cases:
        want = [dtype(float(v)) for v in _economised(series, degree, top)]
        assert want[0] == 1.0                  # the constant term rounds to 1: exact at 0
        assert [dtype(v) for v in coefficients] == want[1:]
