"""Scalar helpers shared by the numba kernels of `graphrt.fast` (quaternions, angles, slerp).

Each helper works on scalars of one float type (float32 stays float32: constants are
cast with `like`, so a float32 kernel does the same float32 arithmetic as the numpy
reference instead of silently promoting to float64). Quaternions are passed as four
scalars ``(w, x, y, z)`` and returned as a tuple, so kernels keep them in registers.

The formulas follow `graphrt.runtime.kernels` step for step (same special cases, same
order of operations where it decides a branch), but the transcendentals are polynomials
instead of libm: sines and cosines from economised series of the half angle on
[−π/2, π/2] (`_sin_cos`; `sincos` reduces any angle to [−π/4, π/4] first) instead of
the reference's ``tan`` half-angle formula, and arccos / atan2 from one economised
arctangent series with a π/6 reduction (`atan2_inv`: one square root and one division
per slerp or power, the costliest instructions in these loops). Helpers are inlined
(``inline="always"``, or small jitted functions LLVM inlines) and branch-free
(conditional expressions become selects), so the loops calling them have no libm call
and LLVM vectorises them — numpy's own arccos/tan are SIMD, and the first version with
scalar libm calls was 2.5× slower than numpy. Measured against exact values: sines and
cosines within 4.4e-16, slerp weights within 1e-15, powers within 6e-16 (float64) —
about 1.6× the error of the earlier Taylor/asin forms, far inside the backend's
tolerances. In float32 (`single`) the polynomials are shorter: ≤ 1.8e-7 for sin/cos and
angles, ≤ 4.6e-7 for slerp weights. Domains: `atan2_inv` forms one product of its
arguments before its reciprocal, so |x|, |y| must stay below about 1e100 (float64) /
1e12 (float32) — unit quaternions are far inside; `sincos`'s float32 range reduction is
accurate for |x| ≲ 50 (the runtime reaches more only with add_scale factors ≳ 25).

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
           "geo_lerp", "atan_twelfth", "atan2_inv"]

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


# `_sin_cos`: the sin/cos of slerps and powers (`qpow_within_one`; `graphrt.fast.sampling`
# and `graphrt.fast.fused` sample with it). Taylor series of sin(h)/h and cos(h) in h² economised
# on h in [0, π/4] (the top terms traded for lower-degree Chebyshev corrections, in exact
# rational arithmetic; coefficients then rounded): fewer terms for the same accuracy.
# float64: 7 coefficients each, within 5e-17 of the true functions before rounding
# (measured 4.5e-16 on [0, π/2] after rounding, as the plain series to h¹⁵ / h¹⁶);
# float32: 4 and 5, within 3e-9 (float32 resolves 6e-8).
# Only FMA contraction is allowed ("contract"): a·b + c fused in one rounding, the same on
# every call site (the helpers are inlined whole), no reordering.
_SC_JIT = dict(JIT, fastmath={"contract"})
_SH1, _SH2, _SH3, _SH4, _SH5, _SH6 = (
    -0.16666666666666616, 0.008333333333320366, -0.00019841269828652975, 2.7557313377234388e-06,
    -2.5050717094062588e-08, 1.589474312036027e-10)
_CH1, _CH2, _CH3, _CH4, _CH5, _CH6 = (
    -0.4999999999999925, 0.04166666666647237, -0.0013888888869983212, 2.480157853998339e-05,
    -2.755523408914088e-07, 2.063046539838029e-09)


@numba.njit(**_SC_JIT)
def _sin_cos64(x: float):
    """sin and cos of x in [−π/2, π/2]: polynomials of the half angle h = x/2 (|h| ≤ π/4) and
    the double-angle formulas. Plain multiply-adds, so the joint loop around it
    vectorises where libm calls would not."""
    h = 0.5 * x
    h2 = h * h
    s = h * (1.0 + h2 * (_SH1 + h2 * (_SH2 + h2 * (_SH3 + h2 * (_SH4 + h2 * (_SH5 + h2 * _SH6))))))
    c = 1.0 + h2 * (_CH1 + h2 * (_CH2 + h2 * (_CH3 + h2 * (_CH4 + h2 * (_CH5 + h2 * _CH6)))))
    return 2.0 * s * c, c * c - s * s


# float32 coefficients as typed globals keep the arithmetic in float32.
_F32 = np.float32
_SH1_32, _SH2_32, _SH3_32 = (
    _F32(-0.16666650686555776), _F32(0.008332036327861742), _F32(-0.00019503962791082917))
_CH1_32, _CH2_32, _CH3_32, _CH4_32 = (
    _F32(-0.49999999615144103), _F32(0.041666616715725045), _F32(-0.001388661860047685),
    _F32(2.437987989509031e-05))
_ONE32, _HALF32, _TWO32 = _F32(1), _F32(0.5), _F32(2)


@numba.njit(**_SC_JIT)
def _sin_cos32(x):
    """`_sin_cos64` in float32 arithmetic (twice the lanes per vector instruction)."""
    h = _HALF32 * x
    h2 = h * h
    s = h * (_ONE32 + h2 * (_SH1_32 + h2 * (_SH2_32 + h2 * _SH3_32)))
    c = _ONE32 + h2 * (_CH1_32 + h2 * (_CH2_32 + h2 * (_CH3_32 + h2 * _CH4_32)))
    return _TWO32 * s * c, c * c - s * s


def _sin_cos(x):
    """sin and cos of x in [−π/2, π/2] in x's precision (compiled code only)."""
    raise NotImplementedError("compiled code only")


@overload(_sin_cos, jit_options={"nogil": True, "fastmath": False, "boundscheck": False})
def _sin_cos_typed(x):
    if isinstance(x, numba.types.Float) and x.bitwidth == 32:
        return lambda x: _sin_cos32(x)
    return lambda x: _sin_cos64(x)


@numba.njit(inline="always", **JIT)
def sincos_half_pi(x):
    """``(sin x, cos x)`` for |x| ≤ π/2 in x's float type (`_sin_cos`, callable from
    Python too)."""
    return _sin_cos(x)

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


# atan x = x + x·y·P(y), y = x², for |x| ≤ tan(π/12): atan's series in y economised on
# [0, tan²(π/12)] as `_sin_cos`'s (from 40 terms, in exact rationals, then rounded); float64
# P of degree 7, within 1.4e-16 of atan relative (0.6 ulp); float32 of degree 3, 6e-8.
_T1, _T2, _T3, _T4, _T5, _T6, _T7, _T8 = (
    -0.3333333333332992, 0.19999999998725432, -0.14285714102369057, 0.11111097872572194,
    -0.09090370369859835, 0.07679355734251349, -0.06483080324126642, 0.044385499970151863)
_T1_32, _T2_32, _T3_32, _T4_32 = (
    _F32(-0.3333331346511841), _F32(0.19997729361057281), _F32(-0.14195670187473297), _F32(0.0962979719042778))
_TAN_PI_12 = 0.2679491924311227
_SQRT3 = 1.7320508075688772
_PI_6 = math.pi / 6.0


@numba.njit(**_SC_JIT)
def atan_twelfth(x):
    """atan x for |x| ≤ tan(π/12) (a hair beyond is fine), in x's float type."""
    y = x * x
    if single(x):
        p = like(x, _T4_32)
        p = p * y + like(x, _T3_32)
        p = p * y + like(x, _T2_32)
        p = p * y + like(x, _T1_32)
    else:
        p = like(x, _T8)
        p = p * y + like(x, _T7)
        p = p * y + like(x, _T6)
        p = p * y + like(x, _T5)
        p = p * y + like(x, _T4)
        p = p * y + like(x, _T3)
        p = p * y + like(x, _T2)
        p = p * y + like(x, _T1)
    return x + x * (y * p)


@numba.njit(**_SC_JIT)
def atan2_inv(y, x, small):
    """``(atan2(y, x), 1/y)`` for y, x ≥ 0 (an angle in [0, π/2]; 0 for (0, 0)); where
    `small` is True 1/y is not computed (y counts as 1 in the shared reciprocal, so a
    tiny or zero y cannot overflow it). The half angle of a quaternion, ``atan2(|v|,
    |w|)``, and a slerp's ``θ = atan2(sin θ, cos θ)``, with the 1/|v| or 1/sin θ both need.

    One division: with a = min(y, x), b = max(y, x), t = a/b ≤ 1 and, above tan(π/12),
    ``atan t = π/6 + atan((√3a − b)/(√3b + a))`` (an argument within ±tan(π/12) again);
    the angle is atan t, or π/2 − atan t when y > x. The three quotients a/b,
    (√3a − b)/(√3b + a) and 1/y come from one reciprocal of b·(√3b + a)·y. The asin forms
    they replace (`atan2(|v|, |w|)` through |q|, ``arccos c = 2·asin √((1 − c)/2)``) took
    two more square roots and one more division, the costliest instructions of a power or
    a slerp (≈ 0.5 and 0.3 ns per float64 value on the bench machine, against 0.03 for a
    multiply-add)."""
    one = like(x, 1.0)
    big = y > x
    a = x if big else y
    b = y if big else x
    yy = one if small else y
    e = like(x, _SQRT3) * b + a
    prod = b * e * yy
    d = np.divide(one, one if prod == like(x, 0.0) else prod)     # (0, 0): angle 0, as atan2
    t = a * (e * yy) * d
    far = t > like(x, _TAN_PI_12)
    at = atan_twelfth((like(x, _SQRT3) * a - b) * (b * yy) * d if far else t)
    ang = like(x, _PI_6) + at if far else at
    return (like(x, HALF_PI) - ang if big else ang), (b * e) * d


@numba.njit(inline="always", **JIT)
def slerp_weights(d, t):
    """``(w0, w1)`` with ``slerp(a, b, t) = w0·a + w1·b`` the short way, from ``d = a·b``
    (`graphrt.runtime.kernels.slerp_weights`): ``θ = arccos|d|`` (as `atan2_inv`(sin θ,
    |d|)), ``w1 = ±sin tθ / sin θ``, ``w0 = cos tθ − |d|·sin tθ / sin θ``; equal inputs
    (sin θ = 0) give ``(1 − t, t)``. t = 0 gives exactly (1, 0). Branch-free for t in
    [0, 1]."""
    one = like(d, 1.0)
    c = np.minimum(abs(d), one)
    sin_theta = np.sqrt((one - c) * (one + c))      # 1 − c is exact where it matters (c > 1/2)
    equal = sin_theta == like(d, 0.0)
    theta, inv_sin = atan2_inv(sin_theta, c, equal)
    s, c_t = _sin_cos(theta * t)                    # tθ in [0, π/2] for t in [0, 1]
    w1 = t if equal else s * inv_sin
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
def _half_angle(w, x, y, z):
    """``(φ, 1/|v|, small)`` of q = (w, v): φ = atan2(|v|, |w|) in [0, π/2], the half
    angle of ±q with w ≥ 0; small: |v| < 1e-12, where 1/|v| is not computed (a power
    takes ``sin fφ/|v|`` as f there)."""
    vn = np.sqrt(x * x + y * y + z * z)
    small = vn < like(w, 1e-12)
    half, inv_vn = atan2_inv(vn, abs(w), small)
    return half, inv_vn, small


@numba.njit(inline="always", **JIT)
def _qpow_scaled(w, x, y, z, f, inv_vn, small, s, c):
    """``(cos fφ, ±sin fφ · v/|v|)`` from s = sin fφ, c = cos fφ (`_half_angle`);
    ``sin fφ/|v| → f`` for |v| < 1e-12; the sign of w taken back."""
    k = f if small else s * inv_vn
    k = k * np.copysign(like(w, 1.0), w)
    return c, k * x, k * y, k * z


@numba.njit(inline="always", **JIT)
def qpow(w, x, y, z, f):
    """``q^f = slerp(1, q, f)`` the short way for any real f (`kernels.qpow`): with half
    angle ``φ = atan2(|v|, |w|)`` (`_half_angle`), ``(cos fφ, ±sin fφ · v/|v|)``, and
    ``sin fφ/|v| → f`` for |v| < 1e-12."""
    half, inv_vn, small = _half_angle(w, x, y, z)
    s, c = sincos(f * half)
    return _qpow_scaled(w, x, y, z, f, inv_vn, small, s, c)


@numba.njit(inline="always", **JIT)
def qpow_within_one(w, x, y, z, f):
    """`qpow` for |f| ≤ 1: fφ then lies in [−π/2, π/2], where `_sin_cos` needs no
    quadrant reduction (values agree with `qpow` to rounding)."""
    half, inv_vn, small = _half_angle(w, x, y, z)
    s, c = _sin_cos(f * half)
    return _qpow_scaled(w, x, y, z, f, inv_vn, small, s, c)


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
