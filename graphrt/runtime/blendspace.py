"""Blendspace weights: which samples blend, and how much, at a query point.

`Blendspace.build(points (K, D))` looks at the sample coordinates once, at load time,
and picks the scheme:

| D | samples | scheme | samples per query |
|---|---|---|---|
| any | one | that sample, weight 1 | 1 |
| 1 | ≥ 2 distinct x | piecewise linear between the two neighbours | 2 |
| 2 | a full rectilinear grid (every x × every y present) | bilinear in the cell around the point | 4 |
| 2 | anything else, not all on a line | Delaunay triangulation (Bowyer–Watson), barycentric weights | 3 |
| 3 | a full rectilinear grid | trilinear in the cell around the point | 8 |

Scattered samples are triangulated in coordinates scaled to the unit box, so axes in
different units (m/s against radians) count alike. Points outside the samples clamp: 1D and grids clamp each coordinate to the sample
range; scattered 2D moves the point to the nearest point of the convex hull (the
weights of the hull edge's two ends). Weights are ≥ 0 and sum to 1; at a sample the
weight of that sample is exactly 1.

Degenerate input is an error value (a `GraphError` carrying `Diagnostic`s; `check`
returns them without raising): two samples at one point (``blendspace-duplicate``),
2D samples all on one line or 3D grids that are flat (``blendspace-degenerate``), 3D
samples that are not a full grid, or `mode="grid"` for 2D samples that are not
(``blendspace-grid-holes``).

`weights(query)` gives dense (B, K) weights; `sparse(query)` gives (B, S) sample indices
and weights (S from the table; indices in a row are distinct), which
`graphrt.runtime.blend.weighted` accepts in dense form.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass
from enum import Enum

import numpy as np

from ..diagnostics import Diagnostic, GraphError

__all__ = ["Blendspace", "BlendspaceKind", "delaunay"]

# The ufunc behind np.clip (same results, zero signs included), without np.clip's Python
# wrapper: weights are computed every frame, often for a handful of rows.
_clip = getattr(getattr(np, "_core", None), "umath", None)
_clip = getattr(_clip, "clip", None) or np.clip


class BlendspaceKind(str, Enum):
    SINGLE = "single"
    LINE = "line"
    GRID2 = "grid2"
    SCATTERED2 = "scattered2"
    GRID3 = "grid3"


def _diag(code: str, message: str, hint: str | None = None) -> Diagnostic:
    return Diagnostic(code=code, message=message, hint=hint)


# -- Delaunay (Bowyer–Watson) ---------------------------------------------------------------

def _circumcircle(p: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre and squared radius of the circle through the three points p (3, 2)."""
    (ax, ay), (bx, by), (cx, cy) = p
    d = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by))
    a2, b2, c2 = ax * ax + ay * ay, bx * bx + by * by, cx * cx + cy * cy
    ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / d
    uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / d
    centre = np.array([ux, uy])
    return centre, float(np.sum((p[0] - centre) ** 2))


def _orient(p: np.ndarray, tri: tuple[int, int, int]) -> tuple[int, int, int]:
    a, b, c = tri
    cross = (p[b, 0] - p[a, 0]) * (p[c, 1] - p[a, 1]) - (p[b, 1] - p[a, 1]) * (p[c, 0] - p[a, 0])
    return (a, b, c) if cross > 0 else (a, c, b)


def _bowyer_watson(points: np.ndarray, margin: float) -> list[tuple[int, int, int]]:
    n = points.shape[0]
    # Super triangle around the unit box, `margin` times its size.
    s = margin
    supers = np.array([[-s, -s], [2 * s + 1, -s], [0.5, 2 * s + 1]], dtype=np.float64)
    p = np.vstack([points, supers])
    tris: dict[tuple[int, int, int], tuple[np.ndarray, float]] = {}
    first = (n, n + 1, n + 2)
    tris[first] = _circumcircle(p[list(first)])
    # A point on a circumcircle (cocircular samples, e.g. grid corners) counts as outside:
    # either choice gives a valid triangulation, a consistent one avoids overlaps.
    shrink = 1.0 - 1e-10
    for i in range(n):
        x = p[i]
        bad = [t for t, (c, r2) in tris.items() if float(np.sum((x - c) ** 2)) < r2 * shrink]
        # Boundary of the cavity: edges used by exactly one bad triangle.
        count: dict[tuple[int, int], int] = {}
        for t in bad:
            for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                key = (min(e), max(e))
                count[key] = count.get(key, 0) + 1
        for t in bad:
            del tris[t]
        for (a, b), c in count.items():
            if c == 1:
                tri = _orient(p, (a, b, i))
                area2 = abs((p[tri[1], 0] - p[tri[0], 0]) * (p[tri[2], 1] - p[tri[0], 1])
                            - (p[tri[1], 1] - p[tri[0], 1]) * (p[tri[2], 0] - p[tri[0], 0]))
                if area2 <= 1e-18:
                    continue
                tris[tri] = _circumcircle(p[list(tri)])
    return [t for t in tris if max(t) < n]


def _hull(points: np.ndarray) -> list[int]:
    """Convex hull vertex indices, counter-clockwise (Andrew's monotone chain, no collinear)."""
    order = sorted(range(points.shape[0]), key=lambda i: (points[i, 0], points[i, 1]))

    def cross(o, a, b):
        return ((points[a, 0] - points[o, 0]) * (points[b, 1] - points[o, 1])
                - (points[a, 1] - points[o, 1]) * (points[b, 0] - points[o, 0]))

    lower: list[int] = []
    for i in order:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], i) <= 1e-15:
            lower.pop()
        lower.append(i)
    upper: list[int] = []
    for i in reversed(order):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], i) <= 1e-15:
            upper.pop()
        upper.append(i)
    return lower[:-1] + upper[:-1]


def _area(points: np.ndarray, poly: list[int]) -> float:
    x, y = points[poly, 0], points[poly, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def delaunay(points: np.ndarray) -> np.ndarray:
    """Delaunay triangles (T, 3) of 2D points (K, 2), counter-clockwise sample indices.

    Bowyer–Watson on the points scaled to the unit box; the super triangle is enlarged
    until the triangles cover the convex hull (a super triangle too close to the points
    can leave hull triangles out). Raises ValueError when the points are all on a line.
    """
    pts = np.asarray(points, dtype=np.float64)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = np.where(hi - lo > 0, hi - lo, 1.0)
    unit = (pts - lo) / span
    hull = _hull(unit)
    if len(hull) < 3:
        raise ValueError("the points are all on one line")
    hull_area = _area(unit, hull)
    for margin in (10.0, 100.0, 1000.0, 10000.0):
        tris = _bowyer_watson(unit, margin)
        covered = sum(_area(unit, list(t)) for t in tris)
        if abs(covered - hull_area) <= 1e-9 * max(1.0, hull_area):
            return np.asarray(tris, dtype=np.intp).reshape(-1, 3)
    raise ValueError("triangulation failed to cover the convex hull")  # pragma: no cover


# -- the blendspace ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Blendspace:
    """Sample layout of a blendspace, built once (see the module docstring)."""

    kind: BlendspaceKind
    points: np.ndarray                   # (K, D) as given
    axes: tuple[np.ndarray, ...] = ()    # grids and 1D: sorted distinct coordinates per axis
    grid: np.ndarray | None = None       # grids and 1D: sample index at each grid node
    triangles: np.ndarray | None = None  # scattered: (T, 3)
    tri_origin: np.ndarray | None = None     # (T, 2) first vertex of each triangle
    tri_inverse: np.ndarray | None = None    # (T, 2, 2) inverse of [b − a, c − a]
    hull_edges: np.ndarray | None = None     # (H, 2) sample indices, counter-clockwise
    hull_third: np.ndarray | None = None     # (H,) a third sample (distinct index, weight 0)
    bary_linear: np.ndarray | None = None    # (2, 3T) barycentric coordinates = q @ linear + offset
    bary_offset: np.ndarray | None = None    # (3T,)

    @property
    def num_samples(self) -> int:
        return int(self.points.shape[0])

    @property
    def dimensions(self) -> int:
        return int(self.points.shape[1])

    @property
    def samples_per_query(self) -> int:
        return {BlendspaceKind.SINGLE: 1, BlendspaceKind.LINE: 2, BlendspaceKind.GRID2: 4,
                BlendspaceKind.SCATTERED2: 3, BlendspaceKind.GRID3: 8}[self.kind]

    # -- building ---------------------------------------------------------------------------
    @classmethod
    def check(cls, points, mode: str = "auto") -> list[Diagnostic]:
        """Problems that keep `build` from making a blendspace of `points` (empty: fine)."""
        try:
            cls._build(points, mode)
        except GraphError as err:
            return list(err.errors)
        return []

    @classmethod
    def build(cls, points, mode: str = "auto") -> "Blendspace":
        """A blendspace over sample coordinates `points` (K, D), D in 1..3.

        `mode`: ``"auto"`` (a full grid is blended as a grid, other 2D samples are
        triangulated), ``"grid"`` (must be a full grid) or ``"scattered"`` (2D only:
        always triangulate). Raises `GraphError` for degenerate samples.
        """
        return cls._build(points, mode)

    @classmethod
    def _build(cls, points, mode: str) -> "Blendspace":
        pts = np.asarray(points, dtype=np.float64)
        if pts.ndim == 1:
            pts = pts[:, None]
        if pts.ndim != 2 or pts.shape[0] == 0 or not 1 <= pts.shape[1] <= 3:
            raise GraphError(_diag("blendspace-arity", f"blendspace samples must be (K, 1..3) coordinates, got shape {pts.shape}"))
        if not np.all(np.isfinite(pts)):
            raise GraphError(_diag("blendspace-arity", "blendspace sample coordinates must be finite numbers"))
        pts.flags.writeable = False
        k, dim = pts.shape
        dupes = _duplicates(pts)
        if dupes:
            raise GraphError([_diag("blendspace-duplicate", f"samples {i} and {j} are both at {pts[i].tolist()}",
                                    "move one of the samples") for i, j in dupes])
        if k == 1:
            return cls(BlendspaceKind.SINGLE, pts)
        if dim == 1:
            order = np.argsort(pts[:, 0], kind="stable")
            return cls(BlendspaceKind.LINE, pts, axes=(pts[order, 0].copy(),), grid=order.astype(np.intp))
        grid = _as_grid(pts)
        if grid is not None and mode != "scattered":
            axes, index = grid
            if any(a.size < 2 for a in axes):
                raise GraphError(_diag("blendspace-degenerate",
                                       f"all {dim}D blendspace samples lie on one {'line' if dim == 2 else 'plane'}",
                                       "spread the samples over every axis, or use fewer axes"))
            return cls(BlendspaceKind.GRID2 if dim == 2 else BlendspaceKind.GRID3, pts, axes=axes, grid=index)
        if dim == 3 or mode == "grid":
            raise GraphError(_diag("blendspace-grid-holes",
                                   f"the {dim}D blendspace samples are not a full grid: "
                                   f"{_grid_size(pts)} grid points, {k} samples",
                                   "give a sample at every combination of the axis values"
                                   + ("" if dim == 3 else ", or let 2D samples be triangulated")))
        try:
            tris = delaunay(pts)
        except ValueError:
            raise GraphError(_diag("blendspace-degenerate", "all 2D blendspace samples lie on one line",
                                   "use a 1D blendspace, or move a sample off the line")) from None
        return cls._scattered(pts, tris)

    @classmethod
    def _scattered(cls, pts: np.ndarray, tris: np.ndarray) -> "Blendspace":
        a = pts[tris[:, 0]]
        m = np.stack([pts[tris[:, 1]] - a, pts[tris[:, 2]] - a], axis=2)   # (T, 2, 2) columns b−a, c−a
        inv = np.linalg.inv(m)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        span = np.where(hi - lo > 0, hi - lo, 1.0)
        hull = _hull((pts - lo) / span)
        edges = np.array([[hull[i], hull[(i + 1) % len(hull)]] for i in range(len(hull))], dtype=np.intp)
        third = []
        for e0, e1 in edges:
            t = next((t for t in tris if e0 in t and e1 in t), tris[0])
            third.append(next(int(v) for v in t if v != e0 and v != e1))
        # λ_b, λ_c = inv @ (q − a); λ_a = 1 − λ_b − λ_c: affine maps of q, stacked (2, 3T).
        lin = np.empty((2, tris.shape[0], 3))
        off = np.empty((tris.shape[0], 3))
        lin[:, :, 1] = inv[:, 0, :].T
        lin[:, :, 2] = inv[:, 1, :].T
        lin[:, :, 0] = -(lin[:, :, 1] + lin[:, :, 2])
        off[:, 1] = -np.einsum("tj,tj->t", inv[:, 0, :], a)
        off[:, 2] = -np.einsum("tj,tj->t", inv[:, 1, :], a)
        off[:, 0] = 1.0 - off[:, 1] - off[:, 2]
        return cls(BlendspaceKind.SCATTERED2, pts, triangles=tris, tri_origin=a, tri_inverse=inv,
                   hull_edges=edges, hull_third=np.asarray(third, dtype=np.intp),
                   bary_linear=lin.reshape(2, -1), bary_offset=off.reshape(-1))

    # -- queries ----------------------------------------------------------------------------
    def sparse(self, query) -> tuple[np.ndarray, np.ndarray]:
        """(B, S) sample indices and (B, S) float64 weights at query points (B, D)."""
        q = np.asarray(query, dtype=np.float64)
        if q.ndim == 1:
            q = q[:, None] if self.dimensions == 1 else q[None, :]
        b = q.shape[0]
        kind = self.kind
        if kind is BlendspaceKind.SINGLE:
            return np.zeros((b, 1), dtype=np.intp), np.ones((b, 1))
        if kind in (BlendspaceKind.LINE, BlendspaceKind.GRID2, BlendspaceKind.GRID3):
            return self._multilinear(q)
        return self._barycentric(q)

    def weights(self, query) -> np.ndarray:
        """Dense (B, K) weights at query points (B, D): ≥ 0, rows sum to 1."""
        q = np.asarray(query, dtype=np.float64)
        if q.ndim == 1:
            q = q[:, None] if self.dimensions == 1 else q[None, :]
        kind = self.kind
        if kind in (BlendspaceKind.LINE, BlendspaceKind.GRID2, BlendspaceKind.GRID3):
            if q.shape[0] == 1:
                return self._multilinear_one(q)
            # Straight into the dense array: one scatter of the cell corners' weights.
            idx, w = self._multilinear(q)
            b, k = q.shape[0], self.num_samples
            out = np.zeros((b, k))
            idx += np.arange(0, b * k, k)[:, None]
            out.reshape(-1)[idx] = w
            return out
        idx, w = self.sparse(q)
        out = np.zeros((idx.shape[0], self.num_samples))
        np.put_along_axis(out, idx, w, axis=1)
        return out

    def _grid_plan(self) -> tuple:
        """Per axis: (first, last, key widths, flat stride); per corner: the axis bits
        and the flat offset of its grid node from the cell's; the flat sample grid.
        Built on first use (a blendspace is never changed)."""
        plan = self.__dict__.get("_plan")
        if plan is None:
            strides = [s // self.grid.itemsize for s in self.grid.strides]
            axes = tuple((float(ax[0]), float(ax[-1]), np.diff(ax), strides[d]) for d, ax in enumerate(self.axes))
            n = 1 << len(self.axes)
            bits = [np.array([(c >> d) & 1 for c in range(n)], dtype=np.intp) for d in range(len(self.axes))]
            offsets = sum(b * strides[d] for d, b in enumerate(bits))
            plan = (axes, bits, np.asarray(offsets, dtype=np.intp), np.ascontiguousarray(self.grid).reshape(-1))
            object.__setattr__(self, "_plan", plan)
        return plan

    def _multilinear_one(self, q: np.ndarray) -> np.ndarray:
        """Dense (1, K) weights of one query point, in Python floats: the same IEEE
        operations as `_multilinear` (clip, search, (x − a)/width, products in axis
        order), so the same bits, at a fraction of the cost of numpy calls on one row."""
        plan = self.__dict__.get("_plan_one")
        if plan is None:
            axes, bits, offsets, flat = self._grid_plan()
            plan = ([(lo, hi, [float(a) for a in ax], [float(w) for w in widths], stride)
                     for (lo, hi, widths, stride), ax in zip(axes, self.axes)],
                    [[int(b[c]) for b in bits] for c in range(offsets.shape[0])],
                    [int(o) for o in offsets], [int(k) for k in flat])
            object.__setattr__(self, "_plan_one", plan)
        axes, corner_bits, offsets, flat = plan
        base = 0
        pairs = []
        for d, (lo, hi, ax, widths, stride) in enumerate(axes):
            x = float(q[0, d])
            x = lo if x < lo else hi if x > hi else x            # np.clip, NaN passes
            i = bisect.bisect_right(ax, x) - 1
            i = 0 if i < 0 else len(ax) - 2 if i > len(ax) - 2 else i
            u = (x - ax[i]) / widths[i]
            u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
            pairs.append((1.0 - u, u))
            base += i * stride
        row = [0.0] * self.num_samples
        for c, cb in enumerate(corner_bits):
            w = pairs[0][cb[0]]
            for d in range(1, len(cb)):
                w = w * pairs[d][cb[d]]
            row[flat[base + offsets[c]]] = w
        return np.array([row])

    def _multilinear(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(B, 2^D) grid-corner sample indices and weights, corners in binary order
        (bit d set: the upper neighbour along axis d); a corner's weight is the product
        over the axes, in axis order, of u_d or 1 − u_d."""
        axes, bits, offsets, flat = self._grid_plan()
        base = None
        w = None
        for d, (lo, hi, widths, stride) in enumerate(axes):
            ax = self.axes[d]
            x = _clip(q[:, d], lo, hi)
            i = np.searchsorted(ax, x, side="right")
            i -= 1
            _clip(i, 0, ax.size - 2, out=i)
            u = (x - ax[i]) / widths[i]
            _clip(u, 0.0, 1.0, out=u)
            pair = np.empty((q.shape[0], 2))
            np.subtract(1.0, u, out=pair[:, 0])
            pair[:, 1] = u
            f = pair if len(axes) == 1 else pair[:, bits[d]]       # (B, 2^D): 1 − u or u per corner
            if w is None:
                w, base = f, i * stride
            else:
                w *= f
                base += i * stride
        idx = flat[base[:, None] + offsets]
        return idx, w

    def _barycentric(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # Barycentric coordinates are affine in q: one (B, 2) @ (2, 3T) product gives
        # all of them for every triangle.
        lam = (q @ self.bary_linear + self.bary_offset).reshape(q.shape[0], -1, 3)   # (B, T, 3)
        worst = lam.min(axis=2)                                                      # (B, T)
        best = np.argmax(worst, axis=1)
        rows = np.arange(q.shape[0])
        inside = worst[rows, best] >= -1e-12
        idx = self.triangles[best]
        w = lam[rows, best]
        # Rounding leaves ~1e-16 where a weight is 0 (at a sample, on an edge): snap it,
        # so a query at a sample gives exactly that sample.
        w[w < 1e-12] = 0.0
        w /= w.sum(axis=1, keepdims=True)
        if not inside.all():
            out_rows = np.flatnonzero(~inside)
            e_idx, e_w = self._clamp_to_hull(q[out_rows])
            idx[out_rows] = e_idx
            w[out_rows] = e_w
        return idx, w

    def _clamp_to_hull(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p0 = self.points[self.hull_edges[:, 0]]           # (H, 2)
        p1 = self.points[self.hull_edges[:, 1]]
        seg = p1 - p0
        u = np.einsum("bhj,hj->bh", q[:, None, :] - p0[None], seg) / np.sum(seg * seg, axis=1)[None]
        np.clip(u, 0.0, 1.0, out=u)
        nearest = p0[None] + u[..., None] * seg[None]      # (B, H, 2)
        dist = np.sum((q[:, None, :] - nearest) ** 2, axis=2)
        e = np.argmin(dist, axis=1)
        rows = np.arange(q.shape[0])
        ue = u[rows, e]
        idx = np.stack([self.hull_edges[e, 0], self.hull_edges[e, 1], self.hull_third[e]], axis=1)
        w = np.stack([1.0 - ue, ue, np.zeros_like(ue)], axis=1)
        return idx, w


def _duplicates(pts: np.ndarray) -> list[tuple[int, int]]:
    seen: dict[tuple[float, ...], int] = {}
    out = []
    for i, p in enumerate(map(tuple, pts.tolist())):
        if p in seen:
            out.append((seen[p], i))
        else:
            seen[p] = i
    return out


def _grid_size(pts: np.ndarray) -> int:
    return int(np.prod([np.unique(pts[:, d]).size for d in range(pts.shape[1])]))


def _as_grid(pts: np.ndarray) -> tuple[tuple[np.ndarray, ...], np.ndarray] | None:
    """(axes, index grid) when the points are every combination of their axis values."""
    axes = tuple(np.unique(pts[:, d]) for d in range(pts.shape[1]))
    if int(np.prod([a.size for a in axes])) != pts.shape[0]:
        return None
    index = np.full(tuple(a.size for a in axes), -1, dtype=np.intp)
    for i, p in enumerate(pts):
        node = tuple(int(np.searchsorted(a, p[d])) for d, a in enumerate(axes))
        index[node] = i
    if np.any(index < 0):
        return None
    return axes, index
