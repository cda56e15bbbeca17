"""Angles in radians: wrapping and blending the short way across ±π.

The lecture's ±180° rule: blending 170° and −170° goes through 180°, not through 0°.
All functions are elementwise, broadcast, and keep float32 as float32.
"""
from __future__ import annotations

import numpy as np

__all__ = ["wrap", "difference", "angle_lerp"]

_TWO_PI = 2.0 * np.pi


def wrap(a) -> np.ndarray:
    """The angle equal to ``a`` modulo 2π in (−π, π]."""
    a = np.asarray(a)
    if not np.issubdtype(a.dtype, np.floating):
        a = a.astype(np.float64)
    r = a - _TWO_PI * np.ceil((a - np.pi) / _TWO_PI)
    # Rounding can land exactly on −π; the interval is open there.
    return np.where(r <= -np.pi, r + _TWO_PI, r)


def difference(a, b) -> np.ndarray:
    """``a − b`` the short way, in (−π, π]: how far to turn from b to reach a."""
    return wrap(np.asarray(a) - np.asarray(b))


def angle_lerp(a, b, t) -> np.ndarray:
    """Interpolate from ``a`` (t = 0) to ``b`` (t = 1) the short way across ±π.

    ``b`` is first moved by a whole number of turns to ``b'`` within π of ``a``; the
    result ``(1 − t)·a + t·b'`` is not wrapped, so it is continuous in t and a continuous
    input stays continuous. ``t = 0`` gives ``a`` exactly; ``t = 1`` gives ``b`` exactly
    when no turn was needed (``|b − a| <= π``), else ``b ± 2πk``.
    """
    a = np.asarray(a)
    b = np.asarray(b)
    raw = b - a
    if not np.issubdtype(raw.dtype, np.floating):
        raw = raw.astype(np.float64)
    turns = np.round((wrap(raw) - raw) / _TWO_PI)
    b_near = b + _TWO_PI * turns
    t = np.asarray(t, dtype=raw.dtype)
    return (1.0 - t) * a + t * b_near
