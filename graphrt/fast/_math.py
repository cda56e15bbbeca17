"""Scalar helpers shared by the numba kernels of `graphrt.fast` (quaternions, angles, slerp).

Each helper works on scalars of one float type (float32 stays float32: constants are
cast with `like`, so a float32 kernel does the same float32 arithmetic as the numpy
reference instead of silently promoting to float64). Quaternions are passed as four
scalars ``(w, x, y, z)`` and returned as a tuple, so kernels keep them in registers.

The formulas follow `graphrt.runtime.kernels` step for step (same special cases, same
order of operations where it matters); sines and cosines of angles in [−π/2, π/2] come
from Taylor polynomials instead of the reference's ``tan`` half-angle formula (the same
values to ~1e-15, several times cheaper than libm).
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from numba.extending import overload

__all__ = ["JIT", "like", "wrap", "sincos", "sincos_half_pi", "slerp_weights", "qmul", "qpow", "sign",
           "geo_lerp"]

#: The options of every kernel and helper of graphrt.fast.
JIT = dict(cache=True, nogil=True, fastmath=False, boundscheck=False)

HALF_PI = 0.5 * math.pi


def like(x, value):
    """`value` as a scalar of `x`'s float type (plain Python: the float itself)."""
    return type(x)(value)


@overload(like, inline="always")
def _like_impl(x, value):
    if isinstance(x, types.Float):
        target = x

        def impl(x, value):
            return target(value)
        return impl
    return None


@numba.njit(**JIT)
def wrap(d, period, inv_period):
    """``d − period·rint(d·inv_period)``: an angle difference moved by whole turns into
    [−π, π] (rint rounds half to even, as numpy's); period 0 leaves `d` as it is."""
    return d - period * np.rint(d * inv_period)


@numba.njit(**JIT)
def sincos_half_pi(x):
    """``(sin x, cos x)`` for |x| ≤ π/2: Taylor polynomials to x¹⁹ and x²⁰ (truncation
    error < 3e-16), in `x`'s float type."""
    x2 = x * x
    s = like(x, -1.0 / 121645100408832000.0)       # −1/19!
    s = s * x2 + like(x, 1.0 / 355687428096000.0)  # 1/17!
    s = s * x2 - like(x, 1.0 / 1307674368000.0)    # 1/15!
    s = s * x2 + like(x, 1.0 / 6227020800.0)       # 1/13!
    s = s * x2 - like(x, 1.0 / 39916800.0)
    s = s * x2 + like(x, 1.0 / 362880.0)
    s = s * x2 - like(x, 1.0 / 5040.0)
    s = s * x2 + like(x, 1.0 / 120.0)
    s = s * x2 - like(x, 1.0 / 6.0)
    s = (s * x2) * x + x
    c = like(x, -1.0 / 2432902008176640000.0)      # −1/20!
    c = c * x2 + like(x, 1.0 / 6402373705728000.0)  # 1/18!
    c = c * x2 - like(x, 1.0 / 20922789888000.0)   # 1/16!
    c = c * x2 + like(x, 1.0 / 87178291200.0)      # 1/14!
    c = c * x2 - like(x, 1.0 / 479001600.0)
    c = c * x2 + like(x, 1.0 / 3628800.0)
    c = c * x2 - like(x, 1.0 / 40320.0)
    c = c * x2 + like(x, 1.0 / 720.0)
    c = c * x2 - like(x, 1.0 / 24.0)
    c = c * x2 + like(x, 0.5)
    c = like(x, 1.0) - c * x2
    return s, c


@numba.njit(**JIT)
def sincos(x):
    """``(sin x, cos x)`` for any x: the polynomial on [−π/2, π/2], libm beyond."""
    if abs(x) <= like(x, HALF_PI):
        return sincos_half_pi(x)
    return math.sin(x), math.cos(x)


@numba.njit(**JIT)
def slerp_weights(d, t):
    """``(w0, w1)`` with ``slerp(a, b, t) = w0·a + w1·b`` the short way, from ``d = a·b``
    (`graphrt.runtime.kernels.slerp_weights`): ``θ = arccos|d|``, ``w1 = ±sin tθ / sin θ``,
    ``w0 = cos tθ − |d|·sin tθ / sin θ``; equal inputs (sin θ = 0) give ``(1 − t, t)``.
    t = 0 gives exactly (1, 0)."""
    one = like(d, 1.0)
    c = min(abs(d), one)
    theta = math.acos(c)
    sin_theta = math.sqrt((one - c) * (one + c))
    s, c_t = sincos_half_pi(theta * t)       # tθ in [0, π/2] for t in [0, 1]
    if sin_theta == like(d, 0.0):
        w1 = t
        c_t = one
        c = one
    else:
        w1 = s / sin_theta
    w0 = c_t - c * w1
    return w0, math.copysign(w1, d)


@numba.njit(**JIT)
def qmul(aw, ax, ay, az, bw, bx, by, bz):
    """Hamilton product ``a ⊗ b`` (b first, then a)."""
    w = aw * bw - ax * bx - ay * by - az * bz
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    return w, x, y, z


@numba.njit(**JIT)
def qpow(w, x, y, z, f):
    """``q^f = slerp(1, q, f)`` the short way for any real f (`kernels.qpow`): with half
    angle ``φ = atan2(|v|, |w|)``, ``(cos fφ, ±sin fφ · v/|v|)``, and ``sin fφ/|v| → f``
    for |v| < 1e-12."""
    sgn = math.copysign(like(w, 1.0), w)
    vn = math.sqrt(x * x + y * y + z * z)
    half = math.atan2(vn, abs(w))
    s, c = sincos(f * half)
    if vn < like(w, 1e-12):
        k = f
    else:
        k = s / vn
    k = k * sgn
    return c, k * x, k * y, k * z


@numba.njit(**JIT)
def sign(x):
    """np.sign: −1, 0 or 1 (NaN stays NaN)."""
    if x > like(x, 0.0):
        return like(x, 1.0)
    if x < like(x, 0.0):
        return like(x, -1.0)
    return x * like(x, 0.0)    # ±0 → 0 (as np.sign), NaN → NaN


@numba.njit(**JIT)
def geo_lerp(a, b, t):
    """``a·(b/a)^t`` where both are positive, else the plain lerp ``a + t·(b − a)``
    (`graphrt.runtime.blend._geo_lerp`)."""
    if a > like(a, 0.0) and b > like(a, 0.0):
        return a * np.power(b / a, t)
    return a + t * (b - a)
