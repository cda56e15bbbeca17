"""Fused batch kernels for the blend nodes: quaternion and angle math on (..., 4) arrays.

`graphrt.quat` is the general, readable quaternion library. These kernels are the hot
path of every frame, so they differ in three ways:

- they work on the four *components* ``q[..., 0] … q[..., 3]`` one at a time. For an
  array stored component-major (a ``(4, B, N)`` buffer seen as ``(B, N, 4)`` through a
  transposed view, see `PoseLayout.new_pose`) each component is contiguous and every
  operation runs at memory speed; for a plain ``(B, N, 4)`` array they are strided views
  and still correct;
- they never broadcast a ``(B, N, 1)`` factor against a ``(B, N, 4)`` array (numpy's
  inner loop of length 4 is slow); weights are applied per component instead;
- sines and cosines come from one `tan` of the half angle (``sin x = 2u/(1+u²)``,
  ``cos x = (1−u²)/(1+u²)``, ``u = tan(x/2)``), which numpy evaluates faster than
  `sin` and `cos` in float64, to the same accuracy.

Every kernel keeps the dtype of its quaternion inputs (float32 stays float32) and writes
its result into `out` when given (``out`` may be one of the inputs).
"""
from __future__ import annotations

import numpy as np

__all__ = [
    "components", "qdot", "sincos", "slerp_weights", "combine2", "qslerp",
    "qmul", "qconj_mul", "qpow", "qnormalize", "wrap_angle", "TWO_PI", "tune_allocator",
]

TWO_PI = 2.0 * np.pi


def components(q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The views ``(w, x, y, z)`` of a ``(..., 4)`` quaternion array."""
    return q[..., 0], q[..., 1], q[..., 2], q[..., 3]


def _result(out: np.ndarray | None, shape: tuple[int, ...], dtype, like: np.ndarray | None = None) -> np.ndarray:
    """`out`, or a new array; like `like`'s memory order (component-major stays so)."""
    if out is not None:
        return out
    if like is not None and like.shape == tuple(shape):
        return np.empty_like(like, dtype=dtype)
    return np.empty(shape, dtype=dtype)


def qdot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """4D dot product over the last axis: shape ``a.shape[:-1]``."""
    aw, ax, ay, az = components(a)
    bw, bx, by, bz = components(b)
    d = aw * bw
    d += ax * bx
    d += ay * by
    d += az * bz
    return d


def sincos(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(sin x, cos x)`` from one ``tan(x/2)`` (exact to rounding for |x| < π)."""
    u = np.tan(0.5 * x)
    u2 = u * u
    k = 1.0 / (1.0 + u2)
    s = 2.0 * u * k
    c = (1.0 - u2) * k
    return s, c


def wrap_angle(x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``x`` moved by whole turns into [−π, π] (round to the nearest turn)."""
    turns = np.rint(x * (1.0 / TWO_PI))
    turns *= TWO_PI
    return np.subtract(x, turns, out=out)


def slerp_weights(d: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Weights ``(w0, w1)`` with ``slerp(a, b, t) = w0·a + w1·b`` the short way.

    `d` is ``a · b`` (any sign; the sign of b is folded into `w1`), `t` broadcasts
    against it. ``w0 = sin((1−t)θ)/sin θ = cos tθ − cos θ · sin tθ / sin θ`` and
    ``w1 = sin tθ / sin θ`` with ``θ = arccos|d|``; for θ = 0 (equal inputs) the limit
    ``(1 − t, t)``. The weights depend on θ only to second order near 0, so the
    ill-conditioned arccos near |d| = 1 costs no accuracy. About twenty elementwise
    operations: this is the cost of a dissolve.
    """
    dtype = d.dtype
    c = np.abs(d)
    np.minimum(c, 1.0, out=c)
    theta = np.arccos(c)
    sin_theta = (1.0 - c)
    sin_theta *= 1.0 + c
    np.sqrt(sin_theta, out=sin_theta)
    # sin tθ and cos tθ from u = tan(tθ/2).
    u = np.multiply(theta, np.asarray(0.5 * t, dtype=dtype))
    np.tan(u, out=u)
    u2 = u * u
    den = 1.0 + u2
    c_t = np.subtract(1.0, u2, out=u2)
    c_t /= den
    np.divide(2.0, den, out=den)
    w1 = np.multiply(u, den, out=u)                 # sin tθ
    zero = sin_theta == 0.0
    if zero.any():
        # Equal inputs: the limit (1 − t, t).
        np.copyto(sin_theta, 1.0, where=zero)
        w1 /= sin_theta
        tt = np.broadcast_to(np.asarray(t, dtype=dtype), w1.shape)
        np.copyto(w1, tt, where=zero)
        np.copyto(c_t, 1.0, where=zero)
        np.copyto(c, 1.0, where=zero)
    else:
        w1 /= sin_theta
    c *= w1
    w0 = np.subtract(c_t, c, out=c_t)
    np.copysign(w1, d, out=w1)
    return w0.astype(dtype, copy=False), w1.astype(dtype, copy=False)


def combine2(w0: np.ndarray, a: np.ndarray, w1: np.ndarray, b: np.ndarray,
             out: np.ndarray | None = None) -> np.ndarray:
    """``out[..., c] = w0·a[..., c] + w1·b[..., c]`` for the four components.

    `out` may be `a` or `b`: each component is read before it is written.
    """
    out = _result(out, np.broadcast_shapes(a.shape, b.shape), np.result_type(a, b), like=a)
    tmp = np.empty(w0.shape, dtype=out.dtype)
    for i in range(4):
        np.multiply(w1, b[..., i], out=tmp)
        np.multiply(w0, a[..., i], out=out[..., i])
        out[..., i] += tmp
    return out


def qslerp(a: np.ndarray, b: np.ndarray, t: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Slerp the short way, ``t`` in [0, 1] broadcast against ``a.shape[:-1]``.
    t = 0 gives `a` exactly."""
    t = np.asarray(t, dtype=a.dtype)
    w0, w1 = slerp_weights(qdot(a, b), t)
    return combine2(w0, a, w1, b, out)


def qmul(a: np.ndarray, b: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` (b first, then a); `out` may alias an input."""
    aw, ax, ay, az = components(a)
    bw, bx, by, bz = components(b)
    w = aw * bw - ax * bx - ay * by - az * bz
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    out = _result(out, np.broadcast_shapes(a.shape, b.shape), np.result_type(a, b), like=a)
    out[..., 0] = w
    out[..., 1] = x
    out[..., 2] = y
    out[..., 3] = z
    return out


def qconj_mul(a: np.ndarray, b: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``a⁻¹ ⊗ b`` for unit `a` (the conjugate times b); `out` may alias an input."""
    aw, ax, ay, az = components(a)
    bw, bx, by, bz = components(b)
    w = aw * bw + ax * bx + ay * by + az * bz
    x = aw * bx - ax * bw - ay * bz + az * by
    y = aw * by + ax * bz - ay * bw - az * bx
    z = aw * bz - ax * by + ay * bx - az * bw
    out = _result(out, np.broadcast_shapes(a.shape, b.shape), np.result_type(a, b), like=a)
    out[..., 0] = w
    out[..., 1] = x
    out[..., 2] = y
    out[..., 3] = z
    return out


def qpow(q: np.ndarray, f: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``q^f = slerp(identity, q, f)`` the short way, any real f (f > 1 overshoots,
    f < 0 reverses). `f` broadcasts against ``q.shape[:-1]``.

    With q taken with w ≥ 0 (half angle φ in [0, π/2]):
    ``q^f = (cos fφ, sin fφ · v/|v|)``, and ``sin fφ/|v| → f`` as |v| → 0.
    """
    f = np.asarray(f, dtype=q.dtype)
    w, x, y, z = components(q)
    sign = np.copysign(1.0, w).astype(q.dtype, copy=False)
    vn = np.sqrt(x * x + y * y + z * z)
    half = np.arctan2(vn, np.abs(w))
    s, c = sincos(f * half)
    small = vn < 1e-12
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.divide(s, vn)
    if small.any():
        # sin(fφ)/sin(φ) → f, and |v| = sin φ.
        k = np.where(small, f * np.ones_like(vn), k)
    k *= sign
    out = _result(out, np.broadcast_shapes(q.shape, f.shape + (4,)), q.dtype, like=q)
    out[..., 1] = k * x
    out[..., 2] = k * y
    out[..., 3] = k * z
    out[..., 0] = c
    return out


def qnormalize(q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``q / |q|``; a zero quaternion becomes the identity."""
    n2 = qdot(q, q)
    zero = n2 == 0.0
    if zero.any():
        n2 = np.where(zero, 1.0, n2)
    inv = 1.0 / np.sqrt(n2)
    out = _result(out, q.shape, q.dtype, like=q)
    for i in range(4):
        np.multiply(q[..., i], inv, out=out[..., i])
    if zero.any():
        out[zero] = (1.0, 0.0, 0.0, 0.0)
    return out


_ALLOCATOR_TUNED = False


def tune_allocator(mmap_threshold: int = 32 << 20, trim_threshold: int = 1 << 30) -> bool:
    """Keep numpy's large temporaries in the C heap instead of fresh `mmap`s (glibc).

    Every blend allocates temporaries of B·N floats (512 KB at B = 1,000, N = 64). By
    default glibc serves blocks that large with `mmap` and gives them back on `free`, so
    each temporary costs page faults — in a virtual machine more than the arithmetic
    (measured: ``1/(1+x)`` on 64k floats 450 µs instead of 38 µs, a slerp 3.5 ms instead
    of 1 ms). Raising the mmap and trim thresholds lets freed blocks be reused. The
    setting is process-wide, so it is opt-in: the instance set or the host calls it once.
    Returns False where it does not apply (not glibc).
    """
    global _ALLOCATOR_TUNED
    if _ALLOCATOR_TUNED:
        return True
    try:
        import ctypes
        import ctypes.util
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    m_trim_threshold, m_mmap_threshold = -1, -3
    ok = bool(mallopt(m_mmap_threshold, int(mmap_threshold))) and bool(mallopt(m_trim_threshold, int(trim_threshold)))
    _ALLOCATOR_TUNED = ok
    return ok
