"""A delta clip sampled inside its `add`/`add_scale` kernel (`evaluate.FUSED_CLIP_ADD`).

On the compiled backend a clip that only an `add`/`add_scale` reads, as its delta (the
reference crowd's lean), is sampled in the node's own kernel call
(`fast.blend.additive(clip=)` through `blend.layered_clip`). The frames must be those of
the path that samples the clip first and then adds, bit for bit — N = 1 and a larger
crowd, both dtypes, with the state bodies placed in their machine's rows or not — and
the kernel must agree with sampling + `fast.blend.additive` on its own, placed rows
included, and decline what it does not cover.

numba is a test dependency: these tests fail, not skip, without it.
"""
from __future__ import annotations

import numpy as np
import pytest

import numba  # noqa: F401  (a missing numba must fail these tests)

import graphrt
from crowd_frames import assert_frames_equal, crowd_frames
from graphrt.bench.reference import write_reference_graph
from graphrt.fast import blend as FB
from graphrt.pose import Pose
from graphrt.runtime import blend as R
from graphrt.runtime import evaluate as EV
from graphrt.runtime.backend import kernels_for

DTYPES = [np.float64, np.float32]


@pytest.fixture(scope="module")
def crowd_path(tmp_path_factory):
    return write_reference_graph(tmp_path_factory.mktemp("crowd"))


def _frames(path, dtype, fused: bool, monkeypatch, n: int, place: bool = True, frames: int = 120):
    """Every frame (floats, quats, mover) of a numba run of the crowd workload, and how
    many add/add_scale nodes sampled their delta clip in their kernel."""
    monkeypatch.setattr(EV, "FUSED_CLIP_ADD", fused)
    monkeypatch.setattr(EV, "PLACE_BODIES", place)
    taken = [0]
    real = R.layered_clip

    def counting(*args, **kw):
        hit = real(*args, **kw)
        taken[0] += hit is not None
        return hit

    monkeypatch.setattr(R, "layered_clip", counting)
    g = graphrt.load(path, dtype=np.dtype(dtype), backend="numba")
    return crowd_frames(g, n, frames, seed=1), taken[0]


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("n", [1, 48])
def test_fused_delta_clip_gives_the_frames_of_sampling_first(crowd_path, monkeypatch, dtype, n):
    fused, taken = _frames(crowd_path, dtype, True, monkeypatch, n)
    plain, none = _frames(crowd_path, dtype, False, monkeypatch, n)
    assert none == 0
    assert taken > 20, taken               # the locomotion body's lean, most frames
    assert_frames_equal(fused, plain)


def test_fused_delta_clip_without_placed_bodies(crowd_path, monkeypatch):
    fused, taken = _frames(crowd_path, np.float64, True, monkeypatch, 32, place=False)
    plain, _ = _frames(crowd_path, np.float64, False, monkeypatch, 32, place=False)
    assert taken > 20, taken
    assert_frames_equal(fused, plain)


def test_a_declined_fused_delta_clip_samples_the_clip_first(crowd_path, monkeypatch):
    """When the fused call declines, the deferred delta clip is sampled and added as
    usual: the same frames."""
    plain, _ = _frames(crowd_path, np.float64, False, monkeypatch, 16)
    calls = [0]

    def declining(*args, **kw):
        calls[0] += 1
        return None

    fused, _ = _frames(crowd_path, np.float64, True, monkeypatch, 16)
    monkeypatch.setattr(R, "layered_clip", declining)
    monkeypatch.setattr(EV, "FUSED_CLIP_ADD", True)
    g = graphrt.load(crowd_path, dtype=np.dtype(np.float64), backend="numba")
    declined = crowd_frames(g, 16, 120, seed=1)
    assert calls[0] > 20, calls[0]
    assert_frames_equal(declined, plain)
    assert_frames_equal(fused, plain)


def _lean(crowd_path, dtype):
    """The crowd's lean clip, its compiled sampler, the layout and random bases."""
    g = graphrt.load(crowd_path, dtype=np.dtype(dtype), backend="numba")
    kern = kernels_for("numba")
    clip = next(c.clip for c in g.clips if c.clip.name == "lean")
    sampler = clip._compiled_sampler(clip._plan(np.dtype(dtype)), kern)
    assert sampler is not None
    return g.layout, clip, sampler, kern


def _pose(layout, n, dtype, rng):
    p = layout.new_pose(n, dtype, component_major=True)
    p.floats[...] = rng.normal(size=p.floats.shape)
    q = rng.normal(size=p.quats.shape)
    p.quats[...] = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return p


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("scaled", [False, True])
def test_additive_of_a_clip_equals_sampling_then_additive(crowd_path, dtype, scaled):
    layout, clip, sampler, kern = _lean(crowd_path, dtype)
    rng = np.random.default_rng(7)
    n = 9
    base = _pose(layout, n, dtype, rng)
    t = rng.uniform(-0.5, 2.5, size=n)            # outside the clip too: its cycle applies
    f = rng.uniform(-1.5, 1.5, size=n).astype(dtype) if scaled else None
    ref_delta = clip.evaluate(t, dtype=dtype, out=layout.new_pose(n, dtype, component_major=True), kernels=kern)
    ref = layout.new_pose(n, dtype, component_major=True)
    assert FB.additive(layout, base, ref_delta, f, ref)
    scratch, got = layout.new_pose(n, dtype, component_major=True), layout.new_pose(n, dtype, component_major=True)
    assert FB.additive(layout, base, scratch, f, got, clip=(sampler, t))
    np.testing.assert_array_equal(scratch.floats, ref_delta.floats)
    np.testing.assert_array_equal(scratch.quats, ref_delta.quats)
    np.testing.assert_array_equal(got.floats, ref.floats)
    np.testing.assert_array_equal(got.quats, ref.quats)
    # Placed rows (a machine's result and fade sources): the same rows, the others untouched.
    rows, split = np.array([4, 0, 2, 6, 1, 3, 0, 5, 2], dtype=np.intp), 6
    out, second = _pose(layout, 7, dtype, rng), _pose(layout, 6, dtype, rng)
    out0, second0 = out.copy(), second.copy()
    assert FB.additive(layout, base, scratch, f, out, rows=rows, split=split, second=second, clip=(sampler, t))
    np.testing.assert_array_equal(out.floats[rows[:split]], ref.floats[:split])
    np.testing.assert_array_equal(out.quats[rows[:split]], ref.quats[:split])
    np.testing.assert_array_equal(second.floats[rows[split:]], ref.floats[split:])
    np.testing.assert_array_equal(second.quats[rows[split:]], ref.quats[split:])
    for target, before, used in ((out, out0, rows[:split]), (second, second0, rows[split:])):
        other = np.setdiff1d(np.arange(target.batch), used)
        np.testing.assert_array_equal(target.floats[other], before.floats[other])
        np.testing.assert_array_equal(target.quats[other], before.quats[other])


def test_additive_of_a_clip_declines(crowd_path):
    layout, clip, sampler, kern = _lean(crowd_path, np.float64)
    rng = np.random.default_rng(1)
    base = _pose(layout, 4, np.float64, rng)
    scratch = layout.new_pose(4, np.float64, component_major=True)
    out = layout.new_pose(4, np.float64, component_major=True)
    t = np.zeros(4)
    assert not FB.additive(layout, base, scratch, None, out, clip=(sampler, t[:3]))           # times
    assert not FB.additive(layout, base, scratch, None, scratch, clip=(sampler, t))           # out is scratch
    assert not FB.additive(layout, base, scratch, None, out, clip=(sampler, t.astype(np.float32)))
    small = layout.new_pose(3, np.float64, component_major=True)
    assert not FB.additive(layout, base, small, None, out, clip=(sampler, t))                 # scratch rows
    row_major = Pose(scratch.floats, np.ascontiguousarray(scratch.quats))
    assert not FB.additive(layout, base, row_major, None, out, clip=(sampler, t))             # quats layout
    bad = np.array([0, 1, 2, 9], dtype=np.intp)
    assert not FB.additive(layout, base, scratch, None, out, rows=bad, clip=(sampler, t))     # rows outside
    assert not FB.additive(layout, base, scratch, None, out, rows=np.arange(4), second=scratch, clip=(sampler, t))
    # A missing base row: the node's weight rules, so `layered_clip` leaves it to the caller.
    assert R.layered_clip(layout, base, np.array([1.0, 0.0, 1.0, 1.0]), sampler, t, scratch, None, out,
                          kern) is None
    assert R.layered_clip(layout, base, None, sampler, t, scratch, None, out, None) is None
