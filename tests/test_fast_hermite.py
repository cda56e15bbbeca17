"""graphrt.fast.hermite (numba) against the numpy reference `HermitePack.sample`.

Every case builds a real pack (`HermitePack.build`) and samples it with both: values
within 1e-12 (relative, with a 1e-12 floor), NaN exactly where the reference has NaN, and
key values exactly at key times. Outputs are filled with a sentinel first, so an element
the kernel forgets to write fails.
"""
from __future__ import annotations

import dataclasses
import itertools
import warnings
from pathlib import Path

import numba  # noqa: F401  (a test dependency: a missing numba must fail, not skip)
import numpy as np
import pytest
from conftest import shared_file
from hypothesis import given, settings
from hypothesis import strategies as st

import graphrt
from graphrt.clip import Extrapolation, FloatTrack
from graphrt.fast.hermite import bind_clip, sample_hermite
from graphrt.hermite import HermitePack
from graphrt.runtime.backend import kernels_for

E = Extrapolation
MODES = list(Extrapolation)
PROJECT = Path(__file__).resolve().parent.parent
SHARED_ANIMS = ["anim/sample.anim", "anim/wasp_walk.anim", "anim/wasp2_walk.anim"]
PROJECT_ANIMS = sorted((PROJECT / "graphs" / "clips").glob("*.anim"))
SENTINEL = -12345.678


# -- helpers ----------------------------------------------------------------------------
def track(name: str, times, values, tan_in=None, tan_out=None, ein=E.CONSTANT, eout=E.CONSTANT) -> FloatTrack:
    return FloatTrack(name, np.asarray(times, dtype=np.float64), np.asarray(values, dtype=np.float64),
                      tan_in=None if tan_in is None else np.asarray(tan_in, dtype=np.float64),
                      tan_out=None if tan_out is None else np.asarray(tan_out, dtype=np.float64),
                      extrap_in=ein, extrap_out=eout)


def reference(pack: HermitePack, t: np.ndarray) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # inf − inf in the reference
        return pack.sample(t)


def fast(pack: HermitePack, t: np.ndarray, dtype=np.float64) -> np.ndarray:
    out = np.full((t.shape[0], pack.num_tracks), SENTINEL, dtype=dtype)
    assert sample_hermite(pack, t, out) is out
    return out


def assert_matches(pack: HermitePack, t: np.ndarray) -> np.ndarray:
    """Both backends on `t`; returns the reference."""
    want = reference(pack, t)
    got = fast(pack, t)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    return want


def probe_times(tracks, spans: float = 40.0, n: int = 400, seed: int = 0) -> np.ndarray:
    """Random times far before and after every track, every key time, and key times
    moved by whole periods (where cycles wrap and rounding at period ends matters)."""
    rng = np.random.default_rng(seed)
    keys = np.unique(np.concatenate([np.asarray(tr.times, dtype=np.float64) for tr in tracks]))
    lo, hi = keys[0], keys[-1]
    span = max(hi - lo, 1.0)
    shifted = [keys + k * (hi - lo) for k in (-7, -3, -2, -1, 1, 2, 3, 11)]
    return np.concatenate([rng.uniform(lo - spans * span, hi + spans * span, n), keys, *shifted,
                           [lo - 1e-9, hi + 1e-9, -1e6, 1e6, -0.0, 0.0]])


def sample_tracks(ein: Extrapolation, eout: Extrapolation) -> list[FloatTrack]:
    """Non-uniform keys of several lengths, negative key times, non-zero end tangents,
    values whose first and last differ (cycle_offset travels)."""
    return [
        track("a", [0.0, 0.3, 1.1], [0.5, -1.0, 2.0], [1.5, 0.0, -2.0], [0.7, 0.0, 3.0], ein, eout),
        track("b", [-1.0, -0.2, 0.1, 0.9, 2.5], [1.0, 2.0, 0.0, -1.0, 4.0], [3.0, 1.0, -2.0, 0.5, 1.0],
              [3.0, -1.0, -2.0, 0.2, -4.0], ein, eout),
        track("c", [0.25, 0.5], [1.0, 1.0], [0.0, 2.0], [-1.0, 0.0], ein, eout),
        track("d", [0.0, 0.3, 1.1], [0.1, 0.2, 0.3], None, None, ein, eout),  # shares a's key set
        track("e", np.linspace(0.0, 2.0, 17), np.sin(np.linspace(0.0, 6.0, 17)), np.cos(np.linspace(0.0, 6.0, 17)),
              np.cos(np.linspace(0.0, 6.0, 17)) * 1.5, ein, eout),
    ]


# -- every extrapolation pair -----------------------------------------------------------
@pytest.mark.parametrize("ein,eout", list(itertools.product(MODES, MODES)), ids=lambda m: m.value)
def test_every_extrapolation_pair(ein, eout):
    tracks = sample_tracks(ein, eout)
    pack = HermitePack.build(tracks)
    assert assert_matches(pack, probe_times(tracks)).shape[1] == len(tracks)


def test_all_pairs_in_one_pack_with_flat_and_single_key_channels():
    """Many groups, flat channels folded out and single keys: columns keep their order."""
    tracks = []
    for i, (ein, eout) in enumerate(itertools.product(MODES, MODES)):
        base = sample_tracks(ein, eout)
        tracks.append(dataclasses.replace(base[i % len(base)], name=f"pair{i}"))
        if i % 5 == 0:
            tracks.append(track(f"flat{i}", [0.0, 1.0, 2.0], [3.0, 3.0, 3.0], ein=ein, eout=eout))
        if i % 4 == 0:
            tracks.append(track(f"one{i}", [0.4], [float(i)], [0.5], [-0.25], ein, eout))
    pack = HermitePack.build(tracks)
    assert pack.flat_columns.size and len(pack.groups) == 9
    assert_matches(pack, probe_times(tracks, seed=1))


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_single_key_channels(mode):
    tracks = [track("still", [0.5], [2.0], ein=mode, eout=mode),
              track("sloped", [-0.5], [1.0], [2.0], [-3.0], mode, mode),
              track("sloped_in", [0.5], [1.0], [2.0], [-3.0], mode, E.LINEAR),
              track("sloped_out", [0.5], [1.0], [2.0], [-3.0], E.LINEAR, mode)]
    pack = HermitePack.build(tracks)
    want = assert_matches(pack, probe_times(tracks))
    assert np.all(want[:, 0] == 2.0)


def test_flat_channels_are_constant_everywhere():
    tracks = [track("one", [1.0], [0.25]), track("same", [0.0, 0.5, 3.0], [-1.0, -1.0, -1.0], ein=E.BOUNCE,
                                                 eout=E.CYCLE_OFFSET)]
    pack = HermitePack.build(tracks)
    assert pack.flat_columns.size == 2 and not pack.groups
    t = probe_times(tracks)
    np.testing.assert_array_equal(fast(pack, t), np.broadcast_to([0.25, -1.0], (t.shape[0], 2)))


@pytest.mark.parametrize("ein,eout", [(E.CYCLE, E.CYCLE), (E.BOUNCE, E.CYCLE_OFFSET), (E.LINEAR, E.BOUNCE)],
                         ids=lambda m: m.value)
def test_exact_key_values_at_key_times(ein, eout):
    tracks = sample_tracks(ein, eout)
    pack = HermitePack.build(tracks)
    for c, tr in enumerate(tracks):
        np.testing.assert_array_equal(fast(pack, tr.times)[:, c], tr.values)


def test_nan_and_infinite_times_follow_the_reference():
    tracks = [dataclasses.replace(tr, name=f"{tr.name}{ein.value}{eout.value}")
              for ein, eout in itertools.product(MODES, MODES) for tr in sample_tracks(ein, eout)[:2]]
    pack = HermitePack.build(tracks)
    t = np.array([np.nan, np.inf, -np.inf, 0.3])
    assert_matches(pack, t)
    assert np.isnan(fast(pack, t)[0]).all()


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_random_tracks(data):
    n = data.draw(st.integers(1, 6))
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1)))
    tracks = []
    for i in range(n):
        k = data.draw(st.integers(1, 9))
        times = np.cumsum(rng.uniform(0.01, 1.0, k)) + rng.uniform(-3.0, 3.0)
        values = rng.normal(size=k) if data.draw(st.booleans()) else np.full(k, 1.5)
        tangents = [rng.normal(size=k) if data.draw(st.booleans()) else None for _ in range(2)]
        ein, eout = data.draw(st.sampled_from(MODES)), data.draw(st.sampled_from(MODES))
        tracks.append(track(f"c{i}", times, values, *tangents, ein, eout))
    pack = HermitePack.build(tracks)
    assert_matches(pack, probe_times(tracks, spans=10.0, n=60, seed=data.draw(st.integers(0, 1000))))


# -- outputs: dtype, strides, rows, columns, declined cases -----------------------------
@pytest.fixture(scope="module")
def mixed():
    tracks = [dataclasses.replace(tr, name=f"{tr.name}{ein.value}")
              for ein in MODES for tr in sample_tracks(ein, E.CYCLE_OFFSET)]
    tracks.append(track("flat", [0.0], [7.0]))
    pack = HermitePack.build(tracks)
    return pack, probe_times(tracks, n=50)


def test_new_array_without_out(mixed):
    pack, t = mixed
    got = sample_hermite(pack, t)
    assert got.dtype == np.float64 and got.shape == (t.shape[0], pack.num_tracks)
    np.testing.assert_allclose(got, reference(pack, t), rtol=1e-12, atol=1e-12)
    assert sample_hermite(pack, list(t[:3])).shape == (3, pack.num_tracks)      # times as a list
    assert sample_hermite(pack, np.zeros(0)).shape == (0, pack.num_tracks)


def test_float32_out_is_the_rounded_reference(mixed):
    pack, t = mixed
    np.testing.assert_array_equal(fast(pack, t, np.float32), reference(pack, t).astype(np.float32))


def test_strided_and_transposed_out(mixed):
    pack, t = mixed
    want = reference(pack, t)
    transposed = np.full((pack.num_tracks, t.shape[0]), SENTINEL).T
    strided = np.full((2 * t.shape[0], 3 * pack.num_tracks), SENTINEL)[::2, 1::3]
    for out in (transposed, strided):
        assert sample_hermite(pack, t, out) is out
        np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-12)
    t_strided = np.repeat(t, 2)[::2]
    np.testing.assert_allclose(sample_hermite(pack, t_strided), want, rtol=1e-12, atol=1e-12)


def test_rows_and_columns_scatter_into_a_wider_buffer(mixed):
    pack, t = mixed
    n, m = t.shape[0], pack.num_tracks
    rows = np.random.default_rng(3).permutation(n + 5)[:n].astype(np.intp)
    columns = (np.arange(m, dtype=np.intp) * 2 + 1)[::-1].copy()
    out = np.full((n + 5, 2 * m + 1), SENTINEL)
    assert sample_hermite(pack, t, out, rows=rows, columns=columns) is out
    want = np.full_like(out, SENTINEL)
    want[rows[:, None], columns[None, :]] = reference(pack, t)
    np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-12)


def test_declined_cases_leave_out_untouched(mixed):
    pack, t = mixed
    n, m = t.shape[0], pack.num_tracks
    bad = {
        "int dtype": (np.zeros((n, m), dtype=np.int64), {}),
        "float16": (np.zeros((n, m), dtype=np.float16), {}),
        "too few columns": (np.zeros((n, m - 1)), {}),
        "too few rows": (np.zeros((n - 1, m)), {}),
        "rows out of range": (np.zeros((n, m)), {"rows": np.full(n, n, dtype=np.intp)}),
        "negative row": (np.zeros((n, m)), {"rows": np.full(n, -1, dtype=np.intp)}),
        "rows not intp": (np.zeros((n, m)), {"rows": np.arange(n, dtype=np.int32)}),
        "rows wrong length": (np.zeros((n, m)), {"rows": np.arange(n - 1, dtype=np.intp)}),
        "columns out of range": (np.zeros((n, m)), {"columns": np.arange(m, dtype=np.intp) + 1}),
        "columns wrong length": (np.zeros((n, m)), {"columns": np.arange(m - 1, dtype=np.intp)}),
    }
    for label, (out, extra) in bad.items():
        before = out.copy()
        assert sample_hermite(pack, t, out, **extra) is None, label
        np.testing.assert_array_equal(out, before, err_msg=label)
    frozen = np.zeros((n, m))
    frozen.flags.writeable = False
    assert sample_hermite(pack, t, frozen) is None
    assert sample_hermite(pack, t, rows=np.arange(n, dtype=np.intp)) is None          # rows need out


def test_empty_pack():
    pack = HermitePack.build([])
    assert sample_hermite(pack, np.array([0.0, 1.0])).shape == (2, 0)


# -- wiring: HermitePack.sample(kernels=) and the backend -------------------------------
def test_pack_sample_uses_the_backend_kernel(mixed):
    pack, t = mixed
    kernels = kernels_for("numba")
    assert kernels.sample_hermite is sample_hermite
    calls = []

    def spy(p, times, out=None):
        calls.append(times.shape)
        return sample_hermite(p, times, out)

    got = pack.sample(t, kernels=dataclasses.replace(kernels, sample_hermite=spy))
    assert calls == [t.shape]
    np.testing.assert_allclose(got, reference(pack, t), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(pack.sample(t, kernels=kernels), reference(pack, t), rtol=1e-12, atol=1e-12)


def test_pack_sample_falls_back_when_the_kernel_declines(mixed):
    pack, t = mixed
    kernels = kernels_for("numba")
    declining = dataclasses.replace(kernels, sample_hermite=lambda *args, **kw: None)
    np.testing.assert_array_equal(pack.sample(t, kernels=declining), reference(pack, t))
    without = dataclasses.replace(kernels, sample_hermite=None)
    np.testing.assert_array_equal(pack.sample(t, kernels=without), reference(pack, t))


# -- real clips -------------------------------------------------------------------------
def check_clip(clip) -> None:
    t = probe_times(clip.float_tracks, spans=5.0, n=300)
    pack = HermitePack.build(clip.float_tracks)
    want = assert_matches(pack, t)
    kernels = kernels_for("numba")
    np.testing.assert_allclose(pack.sample(t, kernels=kernels), want, rtol=1e-12, atol=1e-12)
    for c, tr in enumerate(clip.float_tracks):           # exact at every key time
        np.testing.assert_array_equal(fast(pack, tr.times)[:, c], tr.values)


@pytest.mark.parametrize("name", SHARED_ANIMS)
def test_shared_anim_clips(name):
    check_clip(graphrt.load_clip(shared_file(name)))


def test_project_anim_clips():
    assert PROJECT_ANIMS, "graphs/clips/*.anim are the example graphs' clips"
    for path in PROJECT_ANIMS:
        check_clip(graphrt.load_clip(path))


@pytest.mark.parametrize("clip_path,rig_path", [
    ("graphs/clips/walk.anim", "graphs/rigs/humanoid.skel"),
    ("graphs/clips/run_travel.anim", "graphs/rigs/humanoid.skel"),
    ("shared:anim/wasp_walk.anim", "shared:anim/wasp.skel"),
    ("shared:anim/wasp2_walk.anim", "shared:anim/wasp2.skel"),
])
def test_bound_clips_through_the_sampling_plan(clip_path, rig_path):
    """The pack a bound clip's sampling plan holds (the one the runtime samples)."""
    def resolve(path: str) -> Path:
        return shared_file(path[7:]) if path.startswith("shared:") else PROJECT / path

    clip = graphrt.load_clip(resolve(clip_path), rig=graphrt.load_rig(resolve(rig_path)))
    pack = clip._plan(np.dtype(np.float64)).hermite
    t = probe_times(clip.float_tracks, spans=3.0, n=200, seed=5)
    assert_matches(pack, t)
    np.testing.assert_allclose(pack.sample(t, kernels=kernels_for("numba")), reference(pack, t),
                               rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("cut", [False, True])
def test_clip_evaluate_writes_hermite_channels_in_place(dtype, cut):
    """`Clip.evaluate` with the kernels into a pose: the Hermite channels go straight
    into their columns (rest values in the others, extra runtime columns included), also
    into rows of a larger pose; the other rows stay as they were."""
    rig = graphrt.load_rig(PROJECT / "graphs" / "rigs" / "humanoid.skel")
    clip = graphrt.load_clip(PROJECT / "graphs" / "clips" / "walk.anim", rig=rig)
    clip = clip.bind(rig, extra_floats=("mover.tx", "mover.velocity"))
    if cut:                     # a cut cycles over its range: the kernel wraps the times
        clip = clip.cut(clip.start + 0.2, clip.end - 0.1)
    plan = clip._plan(np.dtype(dtype))
    assert plan.hermite is not None and not plan.hermite_is_all and plan.sampled is None
    kernels = kernels_for("numba")
    t = np.concatenate([probe_times(clip.float_tracks, spans=3.0, n=60, seed=8), [clip.start, clip.end]])
    rtol = 1e-12 if dtype == np.float64 else 1e-6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        want = clip.evaluate(t, dtype=dtype)
    n_q = len(clip.quat_names)
    out = graphrt.pose.Pose(np.full((t.shape[0], len(clip.float_names)), np.nan, dtype=dtype),
                            np.full((t.shape[0], n_q, 4), np.nan, dtype=dtype))
    assert plan._hermite_into(t, out.floats.copy(), kernels)
    assert bind_clip(plan, None) is not None
    clip.evaluate(t, dtype=dtype, out=out, kernels=kernels)
    np.testing.assert_allclose(out.floats, want.floats, rtol=rtol, atol=rtol)
    np.testing.assert_array_equal(out.quats, want.quats)
    rows = np.random.default_rng(2).permutation(3 * t.shape[0])[:t.shape[0]].astype(np.intp)
    big = graphrt.pose.Pose(np.full((3 * t.shape[0], len(clip.float_names)), np.nan, dtype=dtype),
                            np.full((3 * t.shape[0], n_q, 4), np.nan, dtype=dtype))
    clip.evaluate(t, dtype=dtype, out=big, kernels=kernels, rows=rows)
    np.testing.assert_allclose(big.floats[rows], want.floats, rtol=rtol, atol=rtol)
    np.testing.assert_array_equal(big.quats[rows], want.quats)
    others = np.setdiff1d(np.arange(3 * t.shape[0]), rows)
    assert np.isnan(big.floats[others]).all() and np.isnan(big.quats[others]).all()
