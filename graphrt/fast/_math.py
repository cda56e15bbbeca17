"""Scalar helpers shared by the numba kernels of `graphrt.fast` (quaternions, angles, slerp).

Each helper works on scalars of one float type (float32 stays float32: constants are
cast with `like`, so a float32 kernel does the same float32 arithmetic as the numpy
reference instead of silently promoting to float64). Quaternions are passed as four
scalars ``(w, x, y, z)`` and returned as a tuple, so kernels keep them in registers.

The formulas follow `graphrt.runtime.kernels` step for step (same special cases, same
order of operations where it matters), but the transcendentals are polynomials instead
of libm: sines and cosines from Taylor polynomials on [−π/2, π/2] (`sincos` reduces any
angle to [−π/4, π/4] first) instead of the reference's ``tan`` half-angle formula, and
arccos / atan2 from one arcsin polynomial. Helpers are inlined (``inline="always"``)
and branch-free (conditional expressions become selects), so the loops calling them
have no libm call and LLVM vectorises them — numpy's own arccos/tan are SIMD, and the
first version with scalar libm calls was 2.5× slower than numpy. They agree with numpy
to ~3e-16 (float64). In float32 (`single`) the polynomials are shorter, their
truncation below float32's rounding (≤ 1.3e-7 against libm, as the full ones).

numba's on-disk cache keys a kernel on its own source file only, so a change here would
leave kernels with stale inlined helpers: importing this module first calls
`graphrt.fast.refresh_kernel_cache`, which drops the cached kernels whenever any
`graphrt/fast/*.py` changed.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import types
from numba.extending import overload

from . import refresh_kernel_cache

refresh_kernel_cache()

__all__ = ["JIT", "like", "single", "wrap", "sincos", "sincos_half_pi", "slerp_weights", "qmul", "qpow", "qpow_within_one", "sign",
           "geo_lerp", "acos01", "asin_half", "atan2_pos"]

#: The options of every kernel and helper of graphrt.fast. With numba's default (Python)
#: error model a float ``a / b`` checks for a zero divisor (ZeroDivisionError), which stops
#: LLVM vectorising the loop: the helpers divide with ``np.divide`` (IEEE: inf/NaN) and
#: keep their constants as module globals.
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


def single(x) -> bool:
    """True when `x` is a float32 scalar. In compiled code a constant of the argument's
    type, so ``if single(x):`` picks a float32 formula at compile time (no branch)."""
    return isinstance(x, np.float32)


@overload(single, inline="always")
def _single_impl(x):
    if isinstance(x, types.Float):
        flag = x.bitwidth == 32

        def impl(x):
            return flag
        return impl
    return None


@numba.njit(inline="always", **JIT)
def wrap(d, period, inv_period):
    """``d − period·rint(d·inv_period)``: an angle difference moved by whole turns into
    [−π, π] (rint rounds half to even, as numpy's); period 0 leaves `d` as it is."""
    return d - period * np.rint(d * inv_period)


# Taylor coefficients of sin (x³ … x¹⁹) and cos (x² … x²⁰), highest first. Constants are
# module globals (frozen by numba), never divisions inside a kernel: see `JIT`.
_S19 = -1.0 / 121645100408832000.0
_S17 = 1.0 / 355687428096000.0
_S15 = -1.0 / 1307674368000.0
_S13 = 1.0 / 6227020800.0
_S11 = -1.0 / 39916800.0
_S9 = 1.0 / 362880.0
_S7 = -1.0 / 5040.0
_S5 = 1.0 / 120.0
_S3 = -1.0 / 6.0
_C20 = -1.0 / 2432902008176640000.0
_C18 = 1.0 / 6402373705728000.0
_C16 = -1.0 / 20922789888000.0
_C14 = 1.0 / 87178291200.0
_C12 = -1.0 / 479001600.0
_C10 = 1.0 / 3628800.0
_C8 = -1.0 / 40320.0
_C6 = 1.0 / 720.0
_C4 = -1.0 / 24.0
_C2 = 0.5


@numba.njit(inline="always", **JIT)
def sincos_half_pi(x):
    """``(sin x, cos x)`` for |x| ≤ π/2: Taylor polynomials to x¹⁹ and x²⁰ (truncation
    error < 3e-16), in `x`'s float type; for float32 to x¹³ and x¹² (truncation < 7e-9,
    below float32's rounding: 7 multiply-adds fewer). Branch-free, so loops calling it
    vectorise."""
    x2 = x * x
    if single(x):
        s = like(x, _S13)
    else:
        s = like(x, _S19)
        s = s * x2 + like(x, _S17)
        s = s * x2 + like(x, _S15)
        s = s * x2 + like(x, _S13)
    s = s * x2 + like(x, _S11)
    s = s * x2 + like(x, _S9)
    s = s * x2 + like(x, _S7)
    s = s * x2 + like(x, _S5)
    s = s * x2 + like(x, _S3)
    s = (s * x2) * x + x
    if single(x):
        c = like(x, _C12)
    else:
        c = like(x, _C20)
        c = c * x2 + like(x, _C18)
        c = c * x2 + like(x, _C16)
        c = c * x2 + like(x, _C14)
        c = c * x2 + like(x, _C12)
    c = c * x2 + like(x, _C10)
    c = c * x2 + like(x, _C8)
    c = c * x2 + like(x, _C6)
    c = c * x2 + like(x, _C4)
    c = c * x2 + like(x, _C2)
    c = like(x, 1.0) - c * x2
    return s, c


# π/2 = _PIO2_HI + _PIO2_LO + _PIO2_LO2, _PIO2_HI with 24 significant bits (a float32): q·_PIO2_HI
# is exact in float64 for |q| < 2²⁹, so the reduction below loses nothing there.
_PIO2_HI = float(np.float32(HALF_PI))
_PIO2_LO = HALF_PI - _PIO2_HI
_PIO2_LO2 = 6.123233995736766e-17             # π/2 − HALF_PI (HALF_PI is π/2 rounded)
_TWO_OVER_PI = 2.0 / math.pi


@numba.njit(inline="always", **JIT)
def sincos(x):
    """``(sin x, cos x)`` for any finite x, branch-free: x = q·π/2 + r with |r| ≤ π/4,
    the polynomials of r, then the quadrant q mod 4 swaps and negates them."""
    q = np.rint(x * like(x, _TWO_OVER_PI))
    r = ((x - q * like(x, _PIO2_HI)) - q * like(x, _PIO2_LO)) - q * like(x, _PIO2_LO2)
    sr, cr = sincos_half_pi(r)
    m = int(q) & 3
    swap = (m & 1) == 1
    s = cr if swap else sr
    c = sr if swap else cr
    s = -s if (m & 2) == 2 else s
    c = -c if ((m + 1) & 2) == 2 else c
    return s, c


# asin(x) = x + x·y·P(y), y = x² ≤ 1/4: P of degree 12 interpolated at Chebyshev nodes of
# [0, 1/4] from asin's Taylor series (all terms positive, so exact to rounding); |error|
# of P < 6e-17, of `acos01` ≤ 2.3e-16 (1 ulp of π/2) against libm over [0, 1].
_A0 = 0.16666666666666669
_A1 = 0.07499999999998179
_A2 = 0.04464285714689284
_A3 = 0.030381944103775645
_A4 = 0.02237217413464853
_A5 = 0.017352367940899876
_A6 = 0.013971544086940523
_A7 = 0.011476240275258084
_A8 = 0.010340299916765043
_A9 = 0.005388412074338341
_A10 = 0.01757475405240187
_A11 = -0.015104160381114534
_A12 = 0.028918495842234482


@numba.njit(inline="always", **JIT)
def asin_half(x):
    """arcsin x for x in [0, 1/2]: ``x + x·y·P(y)``, y = x²; float32 drops P's terms of
    degree 9 to 12 (< 5e-9 at y = 1/4: within float32's rounding, 4 multiply-adds fewer)."""
    y = x * x
    if single(x):
        p = like(x, _A8)
    else:
        p = like(x, _A12)
        p = p * y + like(x, _A11)
        p = p * y + like(x, _A10)
        p = p * y + like(x, _A9)
        p = p * y + like(x, _A8)
    p = p * y + like(x, _A7)
    p = p * y + like(x, _A6)
    p = p * y + like(x, _A5)
    p = p * y + like(x, _A4)
    p = p * y + like(x, _A3)
    p = p * y + like(x, _A2)
    p = p * y + like(x, _A1)
    p = p * y + like(x, _A0)
    return x + x * (y * p)


@numba.njit(inline="always", **JIT)
def acos01(c):
    """arccos c for c in [0, 1], branch-free (vectorisable): ``2·asin √((1−c)/2)`` above
    1/2 (exact argument: 1 − c is exact there), ``π/2 − asin c`` below."""
    big = c > like(c, 0.5)
    a = asin_half(np.sqrt((like(c, 1.0) - c) * like(c, 0.5)) if big else c)
    return like(c, 2.0) * a if big else like(c, HALF_PI) - a


@numba.njit(inline="always", **JIT)
def atan2_pos(y, x):
    """atan2(y, x) for y, x ≥ 0 (an angle in [0, π/2]; 0 for (0, 0)), branch-free: with
    ``s = y/r``, ``c = x/r``: asin s while s ≤ 1/2, else arccos c (`acos01`'s two ways)."""
    one = like(x, 1.0)
    r = np.sqrt(y * y + x * x)
    inv = np.divide(one, one if r == like(x, 0.0) else r)
    s = y * inv
    c = x * inv
    small = s <= like(x, 0.5)
    big_c = c > like(x, 0.5)
    arg = s if small else (np.sqrt((one - c) * like(x, 0.5)) if big_c else c)
    a = asin_half(arg)
    return a if small else (like(x, 2.0) * a if big_c else like(x, HALF_PI) - a)


@numba.njit(inline="always", **JIT)
def slerp_weights(d, t):
    """``(w0, w1)`` with ``slerp(a, b, t) = w0·a + w1·b`` the short way, from ``d = a·b``
    (`graphrt.runtime.kernels.slerp_weights`): ``θ = arccos|d|``, ``w1 = ±sin tθ / sin θ``,
    ``w0 = cos tθ − |d|·sin tθ / sin θ``; equal inputs (sin θ = 0) give ``(1 − t, t)``.
    t = 0 gives exactly (1, 0). Branch-free for t in [0, 1]."""
    one = like(d, 1.0)
    c = np.minimum(abs(d), one)
    theta = acos01(c)
    sin_theta = np.sqrt((one - c) * (one + c))
    s, c_t = sincos_half_pi(theta * t)       # tθ in [0, π/2] for t in [0, 1]
    equal = sin_theta == like(d, 0.0)
    w1 = t if equal else np.divide(s, sin_theta)
    c_t = one if equal else c_t
    c = one if equal else c
    w0 = c_t - c * w1
    return w0, np.copysign(w1, d)


@numba.njit(inline="always", **JIT)
def qmul(aw, ax, ay, az, bw, bx, by, bz):
    """Hamilton product ``a ⊗ b`` (b first, then a)."""
    w = aw * bw - ax * bx - ay * by - az * bz
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    return w, x, y, z


@numba.njit(inline="always", **JIT)
def _qpow_angle(w, x, y, z):
    """``(sign of w, |v|, φ)`` of q = (w, v): φ = atan2(|v|, |w|), the half angle of ±q
    with w ≥ 0, in [0, π/2]."""
    vn = np.sqrt(x * x + y * y + z * z)
    return np.copysign(like(w, 1.0), w), vn, atan2_pos(vn, abs(w))


@numba.njit(inline="always", **JIT)
def _qpow_scaled(sgn, vn, s, c, x, y, z, f):
    """``(cos fφ, ±sin fφ · v/|v|)`` from s = sin fφ, c = cos fφ; ``sin fφ/|v| → f``
    for |v| < 1e-12."""
    k = f if vn < like(x, 1e-12) else np.divide(s, vn)
    k = k * sgn
    return c, k * x, k * y, k * z


@numba.njit(inline="always", **JIT)
def qpow(w, x, y, z, f):
    """``q^f = slerp(1, q, f)`` the short way for any real f (`kernels.qpow`): with half
    angle ``φ = atan2(|v|, |w|)``, ``(cos fφ, ±sin fφ · v/|v|)``, and ``sin fφ/|v| → f``
    for |v| < 1e-12."""
    sgn, vn, half = _qpow_angle(w, x, y, z)
    s, c = sincos(f * half)
    return _qpow_scaled(sgn, vn, s, c, x, y, z, f)


@numba.njit(inline="always", **JIT)
def qpow_within_one(w, x, y, z, f):
    """`qpow` for |f| ≤ 1: fφ then lies in [−π/2, π/2], where `sincos_half_pi` needs
    no quadrant reduction (about 20 % of `qpow`'s cost; values agree with it to
    rounding)."""
    sgn, vn, half = _qpow_angle(w, x, y, z)
    s, c = sincos_half_pi(f * half)
    return _qpow_scaled(sgn, vn, s, c, x, y, z, f)


@numba.njit(inline="always", **JIT)
def sign(x):
    """np.sign: −1, 0 or 1 (NaN stays NaN)."""
    return np.sign(x)


@numba.njit(inline="always", **JIT)
def geo_lerp(a, b, t):
    """``a·(b/a)^t`` where both are positive, else the plain lerp ``a + t·(b − a)``
    (`graphrt.runtime.blend._geo_lerp`). Equal finite values (a constant scale, the usual
    case) give `a` without the pow, as the reference does with ``a·1^t``."""
    if a == b and abs(a) < like(a, math.inf):
        return a
    if a > like(a, 0.0) and b > like(a, 0.0):
        return a * np.power(np.divide(b, a), t)
    return a + t * (b - a)
