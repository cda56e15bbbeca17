"""The compiled grid blend-space weights (graphrt.fast.blendspace) against
`Blendspace.weights`, bit for bit: lines, 2D and 3D grids with uneven keys and shuffled
sample order, queries inside, on keys, outside and NaN; and the runtime using them."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

import numba  # noqa: F401  (a test dependency: a missing numba must fail these tests)

import graphrt
from graphrt.bench import measure
from graphrt.fast import blendspace as FB
from graphrt.runtime import advance as A
from graphrt.runtime.blendspace import Blendspace, BlendspaceKind


def _grid(rng, sizes):
    axes = [np.sort(rng.choice(np.arange(-20, 20), size, replace=False) * 0.25 + rng.normal(0, 0.01, size))
            for size in sizes]
    pts = np.array(list(itertools.product(*axes)))
    return pts[rng.permutation(len(pts))], axes


def _queries(rng, axes, b):
    q = np.stack([rng.uniform(a[0] - 1, a[-1] + 1, b) for a in axes], axis=1)
    for d, a in enumerate(axes):                    # exactly on keys, and the ends
        q[2: 2 + len(a), d] = a
    q[1, 0] = np.nan
    return q


@pytest.mark.parametrize("sizes", [(2,), (5,), (3, 3), (2, 4), (4, 3, 2), (2, 2, 2)])
@pytest.mark.parametrize("seed", [0, 1])
def test_grid_weights_are_the_numpy_weights(sizes, seed):
    rng = np.random.default_rng(seed)
    pts, axes = _grid(rng, sizes)
    space = Blendspace.build(pts)
    assert space.kind in (BlendspaceKind.LINE, BlendspaceKind.GRID2, BlendspaceKind.GRID3)
    tables = FB.grid_tables(space)
    q = _queries(rng, axes, 40)
    for rows in (slice(0, 1), slice(1, 2), slice(3, 4), slice(0, 2), slice(0, 40)):     # one row: Python floats in numpy
        ref = space.weights(q[rows])
        got = FB.grid_weights(tables, np.ascontiguousarray(q[rows]))
        assert np.array_equal(got, ref, equal_nan=True), (sizes, rows)
    assert np.array_equal(FB.grid_weights(tables, q), space.weights(q), equal_nan=True)
    ok = np.isfinite(q).all(axis=1)
    np.testing.assert_allclose(FB.grid_weights(tables, q)[ok].sum(axis=1), 1.0, rtol=0, atol=1e-12)


def test_the_runtime_asks_the_kernel_on_the_numba_backend(tmp_path, monkeypatch):
    path = measure.write_graph(tmp_path)
    calls = []
    real = FB.grid_weights
    monkeypatch.setattr(FB, "grid_weights", lambda t, q: calls.append(q.shape) or real(t, q))
    frames = {}
    for backend in ("numpy", "numba"):
        crowd = graphrt.load(path, backend=backend).instantiate(9)
        rng = np.random.default_rng(4)
        out = []
        for k in range(30):
            crowd.set("speed", rng.uniform(0, 3.5, 9))
            crowd.set("aim_x", rng.uniform(-1.0, 1.0, 9))
            crowd.set("aim_y", rng.uniform(-1.0, 1.0, 9))
            crowd.update(1 / 60)
            out.append(crowd._st.p_rate.copy())
        frames[backend] = out
    assert {s[1] for s in calls} == {1, 2}, "the gait (1 axis) and the aim grid (2 axes)"
    for a, b in zip(frames["numpy"], frames["numba"]):
        assert np.array_equal(a, b)                 # synced rates from the weights: the same bits
