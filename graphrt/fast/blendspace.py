"""Dense weights of a grid blend space (1, 2 or 3 axes) in one compiled call (numba
backend).

`graphrt.runtime.blendspace.Blendspace.weights` costs ≈ 14 µs (a line) and ≈ 28 µs (a
3 × 3 grid) at 100 queries in numpy — clip, search, interpolate and scatter per axis —
and a blend space's weights are asked for by the advance phase (sync rates) and the pose
phase. This kernel does the same per query: the same clip, the same search (side
"right", NaN after every key), ``u = (x − a_i) / width_i`` clipped to [0, 1], the corner
products in axis order and the same scatter (a later corner wins), so the weights are
bit for bit those of `Blendspace.weights`. Scattered (triangulated) spaces stay in numpy.
"""
from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from . import refresh_kernel_cache
from ._math import JIT

refresh_kernel_cache()      # before any kernel loads from numba's cache (see graphrt.fast)

__all__ = ["GridTables", "grid_tables", "grid_weights"]


class GridTables(NamedTuple):
    """A grid space's constants for the kernel (built once per space)."""

    keys: np.ndarray       # (sum of axis sizes,) the axes' key values, axis after axis
    starts: np.ndarray     # (D + 1,) intp: axis d's keys are keys[starts[d]:starts[d + 1]]
    widths: np.ndarray     # like keys: key widths (the last of each axis unused)
    lo: np.ndarray         # (D,) first key
    hi: np.ndarray         # (D,) last key
    strides: np.ndarray    # (D,) intp: flat grid stride of each axis
    bits: np.ndarray       # (2^D, D) intp: 1 = the upper neighbour along d
    offsets: np.ndarray    # (2^D,) intp: flat offset of each corner from the cell's node
    flat: np.ndarray       # (nodes,) intp: sample index of each grid node
    samples: int


def grid_tables(space) -> GridTables:
    """The kernel's tables of a grid `Blendspace` (from its `_grid_plan`)."""
    axes, bits, offsets, flat = space._grid_plan()
    keys = np.concatenate([np.asarray(a, dtype=np.float64) for a in space.axes])
    widths = np.concatenate([np.append(np.asarray(w, dtype=np.float64), 0.0) for _, _, w, _ in axes])
    starts = np.cumsum([0] + [len(a) for a in space.axes]).astype(np.intp)
    return GridTables(keys, starts, widths, np.array([a[0] for a in axes], dtype=np.float64),
                      np.array([a[1] for a in axes], dtype=np.float64),
                      np.array([a[3] for a in axes], dtype=np.intp), np.stack(bits, axis=1).astype(np.intp),
                      np.asarray(offsets, dtype=np.intp), np.asarray(flat, dtype=np.intp), int(space.num_samples))


def grid_weights(tables: GridTables, query: np.ndarray) -> np.ndarray:
    """Dense (B, K) weights at query points (B, D) float64."""
    out = np.zeros((query.shape[0], tables.samples))
    _grid_kernel(query, tables.keys, tables.starts, tables.widths, tables.lo, tables.hi, tables.strides,
                 tables.bits, tables.offsets, tables.flat, out)
    return out


@numba.njit(**JIT)
def _grid_kernel(q, keys, starts, widths, lo, hi, strides, bits, offsets, flat, out):
    dims = lo.shape[0]
    corners = offsets.shape[0]
    u = np.empty(dims)
    for b in range(q.shape[0]):
        base = 0
        for d in range(dims):
            x = q[b, d]
            if x < lo[d]:                        # np.clip (NaN passes)
                x = lo[d]
            elif x > hi[d]:
                x = hi[d]
            a0 = starts[d]
            size = starts[d + 1] - a0
            i = 0                                # searchsorted side "right": keys ≤ x
            while i < size and not x < keys[a0 + i]:
                i += 1
            i -= 1
            if i < 0:
                i = 0
            elif i > size - 2:
                i = size - 2
            t = (x - keys[a0 + i]) / widths[a0 + i]
            if t < 0.0:
                t = 0.0
            elif t > 1.0:
                t = 1.0
            u[d] = t
            base += i * strides[d]
        for c in range(corners):
            w = u[0] if bits[c, 0] else 1.0 - u[0]
            for d in range(1, dims):
                w = w * (u[d] if bits[c, d] else 1.0 - u[d])
            out[b, flat[base + offsets[c]]] = w
