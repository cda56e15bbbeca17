"""Vectorised unit-quaternion math over any leading batch shape.

Quaternions are arrays of shape ``(..., 4)`` in ``(w, x, y, z)`` order (w first); the
rotation they stand for acts on column vectors, and ``multiply(a, b)`` is the rotation
``b`` followed by ``a`` (the same order as the matrix product ``A @ B``).

Every function broadcasts over leading axes and keeps the input's floating dtype:
float32 in gives float32 out (blend factors and angles given as Python floats or
arrays are cast to it). The runtime calls `multiply`, `slerp`, `nlerp`, `normalize`
and `rotate` every frame on ``(B, N, 4)`` arrays, so those write their components into
one preallocated result instead of stacking temporaries.

Conventions:
- `log(q)` is the 3-vector ``u`` with ``q = exp(u) = (cos|u|, sin|u| · u/|u|)``: half
  the rotation vector. `to_rotation_vector` / `from_rotation_vector` use the full angle.
- Blends (`slerp`, `nlerp`) take the short way: ``b`` is negated when ``a · b < 0``, so
  ``q`` and ``-q`` blend identically.
- Euler angles: ``order`` is a string such as ``"zyx"`` naming the factors of the
  product left to right, ``R = Rz(angles[..., 0]) · Ry(angles[..., 1]) · Rx(angles[..., 2])``
  (x applied first, CSE169). A BVH joint with CHANNELS ``Zrotation Xrotation Yrotation``
  has order ``"zxy"``. ``angles[..., k]`` is the angle about axis ``order[k]``.
"""
from __future__ import annotations

import numpy as np

__all__ = [
    "identity", "multiply", "conjugate", "inverse", "normalize", "dot", "canonical",
    "slerp", "nlerp", "power", "log", "exp", "rotate",
    "from_axis_angle", "to_axis_angle", "from_rotation_vector", "to_rotation_vector",
    "from_matrix", "to_matrix", "from_euler", "to_euler", "angle_between", "EULER_ORDERS",
]

#: The six Tait-Bryan orders (all three axes, each once).
EULER_ORDERS: tuple[str, ...] = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")

_AXIS = {"x": 0, "y": 1, "z": 2}


def _float_dtype(*arrays: np.ndarray) -> np.dtype:
    dtype = np.result_type(*arrays)
    return dtype if np.issubdtype(dtype, np.floating) else np.dtype(np.float64)


def _asquat(q) -> np.ndarray:
    q = np.asarray(q)
    if not np.issubdtype(q.dtype, np.floating):
        q = q.astype(np.float64)
    return q


def _sinc(x: np.ndarray) -> np.ndarray:
    """sin(x)/x, exact to rounding near 0 (a Taylor series below 1e-4)."""
    small = np.abs(x) < 1e-4
    safe = np.where(small, 1.0, x)
    x2 = x * x
    return np.where(small, 1.0 - x2 / 6.0 + x2 * x2 / 120.0, np.sin(safe) / safe)


# -- algebra ------------------------------------------------------------------------------

def identity(shape: int | tuple[int, ...] = (), dtype=np.float64) -> np.ndarray:
    """Identity quaternions of batch shape `shape`: an array ``shape + (4,)``."""
    shape = (shape,) if isinstance(shape, int) else tuple(shape)
    q = np.zeros(shape + (4,), dtype=dtype)
    q[..., 0] = 1.0
    return q


def multiply(a, b) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` (rotate by b, then by a), broadcast over batch axes."""
    a = _asquat(a)
    b = _asquat(b)
    aw, ax, ay, az = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bw, bx, by, bz = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape), dtype=_float_dtype(a, b))
    out[..., 0] = aw * bw - ax * bx - ay * by - az * bz
    out[..., 1] = aw * bx + ax * bw + ay * bz - az * by
    out[..., 2] = aw * by - ax * bz + ay * bw + az * bx
    out[..., 3] = aw * bz + ax * by - ay * bx + az * bw
    return out


def conjugate(q) -> np.ndarray:
    """``(w, -x, -y, -z)``: the inverse of a unit quaternion."""
    out = np.array(_asquat(q), copy=True)
    out[..., 1:] *= -1.0
    return out


def inverse(q) -> np.ndarray:
    """``conj(q) / |q|²``: the inverse also of a non-unit quaternion."""
    q = _asquat(q)
    return conjugate(q) / np.sum(q * q, axis=-1, keepdims=True)


def dot(a, b) -> np.ndarray:
    """4D dot product ``a · b`` over the last axis (shape ``(...)``)."""
    a = _asquat(a)
    b = _asquat(b)
    return (a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]
            + a[..., 2] * b[..., 2] + a[..., 3] * b[..., 3])


def normalize(q, eps: float = 1e-12) -> np.ndarray:
    """``q / |q|``; a (near-)zero quaternion becomes the identity rather than NaN."""
    q = _asquat(q)
    norm = np.sqrt(dot(q, q))
    zero = norm < eps
    out = q / np.where(zero, 1.0, norm)[..., None]
    if np.any(zero):
        out[zero] = (1.0, 0.0, 0.0, 0.0)
    return out


def canonical(q) -> np.ndarray:
    """The sign of each quaternion chosen with ``w >= 0`` (the same rotation)."""
    q = _asquat(q)
    return np.where((q[..., :1] < 0.0), -q, q)


def angle_between(a, b) -> np.ndarray:
    """Rotation angle (radians, in [0, π]) of ``a⁻¹ ⊗ b``: how far apart two rotations are."""
    a = _asquat(a)
    b = _asquat(b)
    b = np.where((dot(a, b) < 0.0)[..., None], -b, b)
    diff = a - b
    summ = a + b
    # 4·atan2(|a−b|, |a+b|) stays accurate for nearly equal rotations (arccos does not).
    return 4.0 * np.arctan2(np.sqrt(dot(diff, diff)), np.sqrt(dot(summ, summ)))


# -- blends -------------------------------------------------------------------------------

def _blend_factor(t, dtype) -> np.ndarray:
    return np.asarray(t, dtype=dtype)[..., None]


def nlerp(a, b, t) -> np.ndarray:
    """Normalised lerp the short way: ``normalize((1 − t)·a + t·(±b))``. Cheap, not constant speed."""
    a = _asquat(a)
    b = _asquat(b)
    dtype = _float_dtype(a, b)
    t = np.asarray(t, dtype=dtype)
    sign = np.copysign(dtype.type(1.0), dot(a, b))      # −1 takes the short way
    out = a * (1.0 - t)[..., None]
    out += b * (t * sign)[..., None]
    norm = np.sqrt(dot(out, out))
    out /= np.where(norm > 0.0, norm, dtype.type(1.0))[..., None]
    return out


def slerp(a, b, t) -> np.ndarray:
    """Spherical linear interpolation the short way, ``t`` in [0, 1] (beyond extrapolates).

    ``t`` broadcasts against the batch shape. Inputs are unit quaternions. Below a 4D
    angle of 1e-6 between them the weights become the plain lerp's (the two agree there
    to rounding), so nearly equal quaternions never divide by ~0; above it the angle's
    rounding error is bounded by the weights' sensitivity, which shrinks with the angle.
    """
    a = _asquat(a)
    b = _asquat(b)
    dtype = _float_dtype(a, b)
    t = np.asarray(t, dtype=dtype)
    d = dot(a, b)
    sign = np.copysign(dtype.type(1.0), d)              # −1 takes the short way
    theta = np.arccos(np.minimum(np.abs(d), 1.0))       # 4D angle, half the rotation between them
    small = theta < 1e-6
    inv_sin = 1.0 / np.where(small, 1.0, np.sin(theta))
    one_minus_t = 1.0 - t
    w0 = np.where(small, one_minus_t, np.sin(one_minus_t * theta) * inv_sin)
    w1 = np.where(small, t, np.sin(t * theta) * inv_sin) * sign
    out = a * w0[..., None]
    out += b * w1[..., None]
    return out


def log(q) -> np.ndarray:
    """Logarithm of a unit quaternion: the 3-vector ``θ/2 · axis`` (not taking the short way)."""
    q = _asquat(q)
    v = q[..., 1:]
    half = np.arctan2(np.sqrt(np.sum(v * v, axis=-1)), q[..., 0])
    return v / _sinc(half)[..., None]


def exp(u) -> np.ndarray:
    """Exponential of a pure quaternion ``(0, u)``: ``(cos|u|, sin|u| · u/|u|)``."""
    u = _asquat(u)
    half = np.sqrt(np.sum(u * u, axis=-1))
    out = np.empty(u.shape[:-1] + (4,), dtype=u.dtype)
    out[..., 0] = np.cos(half)
    out[..., 1:] = u * _sinc(half)[..., None]
    return out


def power(q, f) -> np.ndarray:
    """``q^f``: the rotation scaled by ``f`` from the identity the short way.

    ``f`` may be any real (``> 1`` overshoots, ``< 0`` reverses), broadcast against the
    batch shape. ``power(q, 0)`` is the identity, ``power(q, 1) == ±q``,
    ``power(q, 2) == q ⊗ q``. Equal to ``slerp(identity, q, f)``.
    """
    q = _asquat(q)
    f = np.asarray(f, dtype=q.dtype)
    w = q[..., 0]
    v = q[..., 1:]
    vn = np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1] + v[..., 2] * v[..., 2])
    half = np.arctan2(vn, np.abs(w))                    # |w|: from the identity the short way
    angle = f * half
    out = np.empty(np.broadcast_shapes(q.shape, f.shape + (4,)), dtype=q.dtype)
    out[..., 0] = np.cos(angle)
    # sin(f·θ)/sin(θ) along the unit axis v/|v|; v = 0 gives 0 whatever the factor.
    k = np.sin(angle) / np.where(vn > 0.0, vn, 1.0) * np.copysign(q.dtype.type(1.0), w)
    out[..., 1:] = v * k[..., None]
    return out


# -- acting on vectors --------------------------------------------------------------------

def rotate(q, v) -> np.ndarray:
    """Rotate 3-vectors ``v (..., 3)`` by unit quaternions ``q (..., 4)`` (broadcast)."""
    q = _asquat(q)
    v = np.asarray(v)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    vx, vy, vz = v[..., 0], v[..., 1], v[..., 2]
    # t = 2 (u × v); v' = v + w t + u × t
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    out = np.empty(np.broadcast_shapes(q.shape[:-1], v.shape[:-1]) + (3,), dtype=_float_dtype(q, v))
    out[..., 0] = vx + w * tx + (y * tz - z * ty)
    out[..., 1] = vy + w * ty + (z * tx - x * tz)
    out[..., 2] = vz + w * tz + (x * ty - y * tx)
    return out


# -- conversions --------------------------------------------------------------------------

def from_axis_angle(axis, angle) -> np.ndarray:
    """Rotation by ``angle`` radians about ``axis (..., 3)`` (normalised here)."""
    axis = _asquat(axis)
    angle = np.asarray(angle, dtype=axis.dtype)
    norm = np.sqrt(np.sum(axis * axis, axis=-1, keepdims=True))
    unit = axis / np.where(norm > 0.0, norm, 1.0)
    half = 0.5 * angle
    shape = np.broadcast_shapes(axis.shape[:-1], angle.shape)
    out = np.empty(shape + (4,), dtype=axis.dtype)
    out[..., 0] = np.cos(half)
    out[..., 1:] = unit * np.sin(half)[..., None]
    return out


def to_axis_angle(q) -> tuple[np.ndarray, np.ndarray]:
    """``(axis (..., 3), angle (...))`` with ``angle`` in [0, π] (the short way).

    The identity gives axis ``(1, 0, 0)`` and angle 0.
    """
    q = canonical(q)
    v = q[..., 1:]
    s = np.sqrt(np.sum(v * v, axis=-1))
    angle = 2.0 * np.arctan2(s, q[..., 0])
    tiny = s < 1e-300
    axis = v / np.where(tiny, 1.0, s)[..., None]
    if np.any(tiny):
        axis[tiny] = (1.0, 0.0, 0.0)
    return axis, angle


def from_rotation_vector(r) -> np.ndarray:
    """From a rotation vector ``angle · axis (..., 3)``: ``exp(r / 2)``."""
    return exp(0.5 * _asquat(r))


def to_rotation_vector(q) -> np.ndarray:
    """The rotation vector ``angle · axis`` with angle in [0, π] (the short way)."""
    return 2.0 * log(canonical(q))


def to_matrix(q, out: np.ndarray | None = None) -> np.ndarray:
    """Rotation matrices ``(..., 3, 3)`` of unit quaternions (``R @ v == rotate(q, v)``).

    `out` may be a view to write into, e.g. the rotation block ``M[..., :3, :3]`` of 4x4
    matrices (saves a copy in forward kinematics).
    """
    q = _asquat(q)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    m = np.empty(q.shape[:-1] + (3, 3), dtype=q.dtype) if out is None else out
    m[..., 0, 0] = 1.0 - 2.0 * (yy + zz)
    m[..., 0, 1] = 2.0 * (xy - wz)
    m[..., 0, 2] = 2.0 * (xz + wy)
    m[..., 1, 0] = 2.0 * (xy + wz)
    m[..., 1, 1] = 1.0 - 2.0 * (xx + zz)
    m[..., 1, 2] = 2.0 * (yz - wx)
    m[..., 2, 0] = 2.0 * (xz - wy)
    m[..., 2, 1] = 2.0 * (yz + wx)
    m[..., 2, 2] = 1.0 - 2.0 * (xx + yy)
    return m


def from_matrix(m) -> np.ndarray:
    """Unit quaternions (``w >= 0``) of rotation matrices ``(..., 3, 3)``.

    Shepperd's method: of the four ways to solve for the components, each matrix uses
    the one with the largest pivot, so no branch divides by a small number.
    """
    m = _asquat(m)
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    # Candidate k has 4·q_k² = pivot_k.
    pivots = np.stack([1.0 + trace, 1.0 + 2 * m00 - trace, 1.0 + 2 * m11 - trace, 1.0 + 2 * m22 - trace], axis=-1)
    k = np.argmax(pivots, axis=-1)
    s21, s12 = m[..., 2, 1], m[..., 1, 2]
    s02, s20 = m[..., 0, 2], m[..., 2, 0]
    s10, s01 = m[..., 1, 0], m[..., 0, 1]
    # Each candidate's components, unnormalised (all scaled by 4·q_k).
    cands = np.stack([
        np.stack([pivots[..., 0], s21 - s12, s02 - s20, s10 - s01], axis=-1),
        np.stack([s21 - s12, pivots[..., 1], s01 + s10, s02 + s20], axis=-1),
        np.stack([s02 - s20, s01 + s10, pivots[..., 2], s12 + s21], axis=-1),
        np.stack([s10 - s01, s02 + s20, s12 + s21, pivots[..., 3]], axis=-1),
    ], axis=-2)
    q = np.take_along_axis(cands, k[..., None, None], axis=-2)[..., 0, :]
    return canonical(normalize(q))


def _times_axis(w, x, y, z, axis: str, c, s):
    """Components of ``(w, x, y, z) ⊗ (c, s·e_axis)``: a product with an elementary rotation,
    written out (8 products instead of 16)."""
    if axis == "x":
        return w * c - x * s, x * c + w * s, y * c + z * s, z * c - y * s
    if axis == "y":
        return w * c - y * s, x * c - z * s, y * c + w * s, z * c + x * s
    return w * c - z * s, x * c + y * s, y * c - x * s, z * c + w * s


def _check_order(order: str, angles_len: int | None = None) -> str:
    order = order.lower()
    if not order or any(c not in _AXIS for c in order):
        raise ValueError(f"Euler order {order!r}: expected letters from 'xyz', e.g. 'zyx'")
    if angles_len is not None and angles_len != len(order):
        raise ValueError(f"Euler order {order!r} names {len(order)} axes but angles have {angles_len}")
    return order


def from_euler(angles, order: str = "zyx") -> np.ndarray:
    """Quaternion of ``R = R_{order[0]}(angles[..., 0]) · R_{order[1]}(angles[..., 1]) · …``.

    ``order`` has one to three letters (a joint may rotate about fewer axes); axes may
    repeat. The default ``"zyx"`` is CSE169's x-then-y-then-z.
    """
    angles = _asquat(angles)
    order = _check_order(order, angles.shape[-1])
    half = 0.5 * angles
    c = np.cos(half)
    s = np.sin(half)
    zero = np.zeros(angles.shape[:-1], dtype=angles.dtype)
    comps = [c[..., 0], zero, zero, zero]
    comps[1 + _AXIS[order[0]]] = s[..., 0]
    w, x, y, z = comps
    for k in range(1, len(order)):
        w, x, y, z = _times_axis(w, x, y, z, order[k], c[..., k], s[..., k])
    out = np.empty(angles.shape[:-1] + (4,), dtype=angles.dtype)
    out[..., 0] = w
    out[..., 1] = x
    out[..., 2] = y
    out[..., 3] = z
    return out


def to_euler(q, order: str = "zyx") -> np.ndarray:
    """Angles ``(..., 3)`` with ``from_euler(to_euler(q, order), order)`` the rotation of q.

    ``order`` is one of the six Tait-Bryan orders (`EULER_ORDERS`). The middle angle
    lies in [−π/2, π/2], the others in (−π, π]. At gimbal lock (middle angle ±π/2) the
    last angle is set to 0 and the first carries the whole remaining rotation.
    """
    order = _check_order(order)
    if len(order) != 3 or len(set(order)) != 3:
        raise ValueError(f"to_euler needs one of {EULER_ORDERS}, got {order!r}")
    i, j, k = (_AXIS[c] for c in order)
    # R = Ri(a) Rj(b) Rk(c): R[i, k] = s·sin b, where s = +1 for cyclic orders (xyz, yzx, zxy).
    s = 1.0 if (j - i) % 3 == 1 else -1.0
    m = to_matrix(normalize(q))
    sin_b = np.clip(s * m[..., i, k], -1.0, 1.0)
    b = np.arcsin(sin_b)
    cos_b = np.sqrt(m[..., i, i] ** 2 + m[..., i, j] ** 2)
    locked = cos_b < 1e-7
    a = np.where(locked,
                 np.arctan2(s * m[..., k, j], m[..., j, j]),
                 np.arctan2(-s * m[..., j, k], m[..., k, k]))
    c = np.where(locked, 0.0, np.arctan2(-s * m[..., i, j], m[..., i, i]))
    out = np.empty(m.shape[:-2] + (3,), dtype=m.dtype)
    out[..., 0] = a
    out[..., 1] = b
    out[..., 2] = c
    return out
