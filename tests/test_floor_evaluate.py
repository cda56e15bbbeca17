"""The runtime's per-frame bookkeeping outside the kernels (issue 6, "the floor"):
shortcuts that must not change a result.

- `Blendspace.weights` of one query (Python floats) and of a batch (numpy) give the
  same bits, zero signs included, and agree with the sparse form;
- the reference crowd (fades, jumps, sync, the 3x3 aim grid) gives the same frames
  pruned and unpruned, in chunks and in one pass, on one instance and in a batch.
"""
from __future__ import annotations

import numpy as np
import pytest

import graphrt
from graphrt.bench.reference import write_reference_graph
from graphrt.bench.workload import CrowdHost, Workload
from graphrt.runtime import evaluate
from graphrt.runtime.blendspace import Blendspace

LAYOUTS = {
    "line": np.array([0.0, 1.4, 3.5]),
    "unsorted line": np.array([3.0, -1.0, 0.5, 7.0]),
    "grid 3x3": np.array([[x, y] for x in (-1.0, 0.0, 1.0) for y in (-1.0, 0.0, 1.0)]),
    "grid 3x2": np.array([[x, y] for y in (0.0, 1.0) for x in (0.0, 1.0, 2.5)]),
    "grid 2x3x2": np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 2.0, 3.0) for z in (-1.0, 1.0)]),
}


def _queries(points: np.ndarray, rng: np.random.Generator, count: int = 400) -> np.ndarray:
    lo, hi = points.min(axis=0), points.max(axis=0)
    q = rng.uniform(lo - 1.0, hi + 1.0, (count, points.shape[1]))
    at_sample = rng.random(q.shape) < 0.3
    q[at_sample] = points[rng.integers(0, points.shape[0], count)][at_sample]
    q[rng.random(q.shape) < 0.1] = -0.0
    q[rng.random(q.shape) < 0.05] = 0.0
    q[::37] = np.nan
    q[5] = np.inf
    return q


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_one_query_gives_the_bits_of_the_batch(name):
    space = Blendspace.build(LAYOUTS[name])
    q = _queries(space.points, np.random.default_rng(7))
    batch = space.weights(q)
    for i in range(q.shape[0]):
        one = space.weights(q[i:i + 1])
        assert one.shape == (1, space.num_samples) and one.dtype == np.float64
        assert np.array_equal(one[0], batch[i], equal_nan=True), (q[i], one[0], batch[i])
        assert np.array_equal(np.signbit(one[0]), np.signbit(batch[i])), q[i]


@pytest.mark.parametrize("name", list(LAYOUTS))
def test_dense_weights_are_the_sparse_ones_scattered(name):
    space = Blendspace.build(LAYOUTS[name])
    q = _queries(space.points, np.random.default_rng(8))
    idx, w = space.sparse(q)
    dense = np.zeros((q.shape[0], space.num_samples))
    np.put_along_axis(dense, idx, w, axis=1)
    assert np.array_equal(space.weights(q), dense, equal_nan=True)
    finite = np.isfinite(q).all(axis=1)
    np.testing.assert_allclose(dense[finite].sum(axis=1), 1.0, rtol=0, atol=1e-12)
    assert (dense[finite] >= 0).all()
    # At a sample, that sample alone.
    assert np.array_equal(space.weights(space.points), np.eye(space.num_samples))


@pytest.fixture(scope="module")
def crowd_path(tmp_path_factory):
    return write_reference_graph(tmp_path_factory.mktemp("crowd"))


def _frames(path, count: int, frames: int, *, backend: str = "numpy", prune: bool = True,
            dtype=np.float64):
    g = graphrt.load(path, dtype=np.dtype(dtype), backend=backend)
    crowd = g.instantiate(count)
    crowd._st.prune = prune
    host = CrowdHost(crowd, Workload.build(count, frames, seed=3, change_every=20, jump_rate=0.03))
    out = []
    for k in range(frames):
        host.apply(k)
        f = crowd.update(1 / 60 if k % 5 else 1 / 30)
        out.append((f.pose.floats, f.pose.quats, f.mover, crowd._st.cur.copy(), crowd._st.src.copy()))
    return out


def _same(a, b):
    for k, (x, y) in enumerate(zip(a, b)):
        for u, v in zip(x, y):
            assert np.array_equal(u, v), f"frame {k}"


@pytest.mark.parametrize("backend", ["numpy", "numba"])
def test_crowd_pruned_and_unpruned_are_identical(crowd_path, backend):
    frames = _frames(crowd_path, 40, 90, backend=backend)
    states = np.concatenate([s for *_, s, _ in frames], axis=1)
    fading = np.concatenate([src for *_, src in frames], axis=1)
    assert len(np.unique(states)) == 3 and (fading >= 0).any(), "the run should visit every state and fade"
    _same(frames, _frames(crowd_path, 40, 90, backend=backend, prune=False))


def test_crowd_in_chunks_is_the_crowd_in_one_pass(crowd_path, monkeypatch):
    whole = _frames(crowd_path, 40, 60, dtype=np.float32)
    monkeypatch.setattr(evaluate, "ROOT_CHUNK", 7)      # 6 chunks, the last one short
    _same(whole, _frames(crowd_path, 40, 60, dtype=np.float32))


def test_one_instance_is_row_zero_of_a_batch_with_the_same_inputs(crowd_path):
    """The single-row shortcuts (Python bools for masks, Python floats for weights)
    against the batch code on the same inputs: instance 0 of a 40-crowd."""
    g = graphrt.load(crowd_path)
    wl = Workload.build(40, 90, seed=3, change_every=20, jump_rate=0.03)
    batch, one = g.instantiate(40), g.instantiate(1)
    hb, ho = CrowdHost(batch, wl), CrowdHost(one, _first(wl))
    for k in range(90):
        hb.apply(k)
        ho.apply(k)
        fb, fo = batch.update(1 / 60), one.update(1 / 60)
        assert np.array_equal(fb.pose.floats[:1], fo.pose.floats), k
        assert np.array_equal(fb.pose.quats[:1], fo.pose.quats), k
        assert np.array_equal(batch._st.cur[:, :1], one._st.cur), k


def _first(wl: Workload) -> Workload:
    """The workload of instance 0 alone."""
    from graphrt.bench.workload import FrameInput
    frames = []
    for f in wl.frames:
        sel = f.rows == 0
        frames.append(FrameInput(f.rows[sel], f.values[:, sel], f.jumps[f.jumps == 0]))
    return Workload(1, wl.initial[:, :1], tuple(frames))
