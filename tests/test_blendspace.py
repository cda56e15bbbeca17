"""Blendspace weights: 1D, 2D grid, 2D scattered (Delaunay), 3D grid; clamping; errors."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.diagnostics import GraphError
from graphrt.runtime.blendspace import Blendspace, BlendspaceKind, _circumcircle, delaunay

PROPS = settings(max_examples=40, deadline=None)
SEEDS = st.integers(0, 2**32 - 1)


def assert_weights(w: np.ndarray) -> None:
    assert np.all(w >= 0.0)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)


def distinct_coords(rng, n, lo=-3.0, hi=3.0):
    return np.sort(rng.choice(np.linspace(lo, hi, 61), size=n, replace=False))


# -- 1D -----------------------------------------------------------------------------------

@PROPS
@given(SEEDS, st.integers(2, 7))
def test_1d_piecewise_linear_exact_at_samples_and_clamped(seed, k):
    rng = np.random.default_rng(seed)
    xs = rng.permutation(distinct_coords(rng, k))
    bs = Blendspace.build(xs[:, None])
    assert bs.kind is BlendspaceKind.LINE
    np.testing.assert_array_equal(bs.weights(xs[:, None]), np.eye(k))
    q = rng.uniform(xs.min() - 2, xs.max() + 2, size=(50, 1))
    w = bs.weights(q)
    assert_weights(w)
    # Weights reproduce the (clamped) coordinate and use at most two neighbours.
    np.testing.assert_allclose(w @ xs, np.clip(q[:, 0], xs.min(), xs.max()), atol=1e-12)
    assert np.all((w > 0).sum(axis=1) <= 2)
    assert np.all(w[q[:, 0] < xs.min(), np.argmin(xs)] == 1.0)
    assert np.all(w[q[:, 0] > xs.max(), np.argmax(xs)] == 1.0)


def test_1d_midpoint():
    bs = Blendspace.build([[0.0], [1.4], [3.6]])      # idle, walk, run speeds
    idx, w = bs.sparse([[2.5]])
    assert set(idx[0].tolist()) == {1, 2}
    np.testing.assert_allclose(w[0][idx[0] == 1], 0.5)


# -- 2D grid -------------------------------------------------------------------------------

def aim_grid():
    yaw = np.radians(np.arange(-135, 136, 45))
    pitch = np.radians([-45.0, 0.0, 45.0])
    return np.array([(y, p) for p in pitch for y in yaw])


def test_2d_grid_is_bilinear_exact_at_samples_and_clamped():
    pts = aim_grid()
    bs = Blendspace.build(pts)
    assert bs.kind is BlendspaceKind.GRID2 and bs.samples_per_query == 4
    np.testing.assert_array_equal(bs.weights(pts), np.eye(len(pts)))
    rng = np.random.default_rng(0)
    q = rng.uniform([-3, -1.2], [3, 1.2], size=(200, 2))
    w = bs.weights(q)
    assert_weights(w)
    clamped = np.clip(q, pts.min(axis=0), pts.max(axis=0))
    np.testing.assert_allclose(w @ pts, clamped, atol=1e-12)
    # Bilinear: the four corners of the cell with products of the axis fractions.
    idx, sw = bs.sparse([[np.radians(10.0), np.radians(30.0)]])
    u, v = 10 / 45, 30 / 45
    np.testing.assert_allclose(sorted(sw[0]), sorted([(1 - u) * (1 - v), u * (1 - v), (1 - u) * v, u * v]))


# -- 2D scattered ---------------------------------------------------------------------------

def scattered(seed: int, k: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    while True:
        pts = rng.uniform(-2, 2, size=(k, 2)) * [1.0, rng.uniform(0.2, 3.0)]
        if len(np.unique(pts, axis=0)) == k:
            return pts


@PROPS
@given(SEEDS, st.integers(3, 25))
def test_scattered_delaunay_weights(seed, k):
    pts = scattered(seed, k)
    try:
        bs = Blendspace.build(pts)
    except GraphError as err:                      # nearly collinear draws
        assert err.errors[0].code == "blendspace-degenerate"
        return
    if bs.kind is not BlendspaceKind.SCATTERED2:
        return
    np.testing.assert_array_equal(bs.weights(pts), np.eye(k))
    # Delaunay in the unit-box coordinates: no sample inside a triangle's circumcircle.
    unit = (pts - pts.min(axis=0)) / (pts.max(axis=0) - pts.min(axis=0))
    for tri in bs.triangles:
        centre, r2 = _circumcircle(unit[tri])
        others = np.setdiff1d(np.arange(k), tri)
        assert np.all(np.sum((unit[others] - centre) ** 2, axis=1) >= r2 * (1 - 1e-7))
    rng = np.random.default_rng(seed + 1)
    q = rng.uniform(-3, 3, size=(300, 2)) * [1, 4]
    w = bs.weights(q)
    assert_weights(w)
    assert np.all((w > 0).sum(axis=1) <= 3)
    recon = w @ pts
    # Inside the hull the weights reproduce the point; outside, the nearest hull point.
    edges = bs.hull_edges
    p0, p1 = pts[edges[:, 0]], pts[edges[:, 1]]
    seg = p1 - p0
    u = np.clip(np.einsum("bhj,hj->bh", q[:, None] - p0, seg) / np.sum(seg * seg, 1), 0, 1)
    nearest = p0 + u[..., None] * seg
    d = np.sum((q[:, None] - nearest) ** 2, axis=2)
    outside = _outside_hull(q, pts[[e[0] for e in edges]])
    best = nearest[np.arange(len(q)), np.argmin(d, axis=1)]
    expect = np.where(outside[:, None], best, q)
    np.testing.assert_allclose(recon, expect, atol=1e-9)


def _outside_hull(q: np.ndarray, hull_ccw: np.ndarray) -> np.ndarray:
    a, b = hull_ccw, np.roll(hull_ccw, -1, axis=0)
    cross = (b[:, 0] - a[:, 0]) * (q[:, None, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (q[:, None, 0] - a[:, 0])
    return np.any(cross < -1e-12, axis=1)


def test_grid_with_holes_is_triangulated_in_2d():
    pts = np.array([(x, y) for x in range(4) for y in range(3) if (x, y) != (2, 1)], dtype=float)
    bs = Blendspace.build(pts)
    assert bs.kind is BlendspaceKind.SCATTERED2
    # Cocircular grid points: the triangles tile the rectangle exactly once.
    def area2(a, b, c):
        (x1, y1), (x2, y2) = pts[b] - pts[a], pts[c] - pts[a]
        return abs(x1 * y2 - y1 * x2)
    area = sum(area2(*t) / 2 for t in bs.triangles)
    assert abs(area - 3.0 * 2.0) < 1e-12
    w = bs.weights([[2.0, 1.0]])
    np.testing.assert_allclose(w @ pts, [[2.0, 1.0]], atol=1e-12)
    with pytest.raises(GraphError) as err:
        Blendspace.build(pts, mode="grid")
    assert err.value.errors[0].code == "blendspace-grid-holes"


def test_delaunay_of_a_square_has_two_triangles():
    tris = delaunay(np.array([[0, 0], [1, 0], [0, 1], [1, 1.0]]))
    assert tris.shape == (2, 3)


# -- 3D grid ---------------------------------------------------------------------------------

def test_3d_grid_trilinear():
    axes = ([0.0, 1.0, 3.0], [-1.0, 1.0], [0.0, 0.5, 1.0, 2.0])
    pts = np.array([(x, y, z) for z in axes[2] for x in axes[0] for y in axes[1]])
    bs = Blendspace.build(pts)
    assert bs.kind is BlendspaceKind.GRID3 and bs.samples_per_query == 8
    np.testing.assert_array_equal(bs.weights(pts), np.eye(len(pts)))
    rng = np.random.default_rng(4)
    q = rng.uniform([-1, -2, -1], [4, 2, 3], size=(200, 3))
    w = bs.weights(q)
    assert_weights(w)
    np.testing.assert_allclose(w @ pts, np.clip(q, pts.min(0), pts.max(0)), atol=1e-12)


# -- degenerate input ---------------------------------------------------------------------------

@pytest.mark.parametrize("points, code", [
    ([[0.0], [1.0], [1.0]], "blendspace-duplicate"),
    ([[0, 0], [1, 1], [0, 0]], "blendspace-duplicate"),
    ([[0, 0], [1, 1], [2, 2]], "blendspace-degenerate"),
    ([[0, 0], [1, 0], [2, 0]], "blendspace-degenerate"),
    ([[0, 0], [1, 1]], "blendspace-degenerate"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], "blendspace-grid-holes"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], "blendspace-degenerate"),
    ([[0, 0, 0, 0]], "blendspace-arity"),
])
def test_degenerate_samples_are_error_values(points, code):
    problems = Blendspace.check(points)
    assert [d.code for d in problems][:1] == [code]
    assert all(d.message for d in problems)
    with pytest.raises(GraphError):
        Blendspace.build(points)


def test_single_sample():
    bs = Blendspace.build([[0.3, 0.4]])
    np.testing.assert_array_equal(bs.weights([[5.0, 5.0], [0.0, 0.0]]), [[1.0], [1.0]])
