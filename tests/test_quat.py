"""Quaternion math: properties checked against independent routes (matrices, axis-angle)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from graphrt import quat as Q

finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
vec4 = arrays(np.float64, (4,), elements=finite).filter(lambda v: np.linalg.norm(v) > 0.1)
vec3 = arrays(np.float64, (3,), elements=st.floats(-5.0, 5.0, allow_nan=False))
unit_q = vec4.map(lambda v: v / np.linalg.norm(v))
fraction = st.floats(0.0, 1.0)
angle = st.floats(-np.pi, np.pi)

# Per-test settings (not a global profile: other test modules keep their own).
quick = settings(max_examples=80, deadline=None)


def same_rotation(a, b, atol=1e-9) -> bool:
    """q and −q are the same rotation."""
    return np.allclose(a, b, atol=atol) or np.allclose(a, -np.asarray(b), atol=atol)


def elementary_matrix(axis: str, a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rodrigues(axis: np.ndarray, a: float) -> np.ndarray:
    """Rotation matrix by Rodrigues' formula: an independent route from quaternions."""
    k = axis / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * kx + (1 - np.cos(a)) * kx @ kx


# -- algebra ------------------------------------------------------------------------------

@quick
@given(unit_q, unit_q)
def test_multiply_matches_matrix_product(a, b):
    assert np.allclose(Q.to_matrix(Q.multiply(a, b)), Q.to_matrix(a) @ Q.to_matrix(b), atol=1e-12)


@quick
@given(unit_q, unit_q)
def test_multiply_keeps_unit_norm(a, b):
    assert np.isclose(np.linalg.norm(Q.multiply(a, b)), 1.0, atol=1e-12)


@quick
@given(unit_q)
def test_inverse_and_conjugate(q):
    assert np.allclose(Q.multiply(q, Q.conjugate(q)), Q.identity(), atol=1e-12)
    assert np.allclose(Q.multiply(Q.inverse(2.0 * q), 2.0 * q), Q.identity(), atol=1e-12)


@quick
@given(vec4)
def test_normalize(v):
    n = Q.normalize(v)
    assert np.isclose(np.linalg.norm(n), 1.0)
    assert np.allclose(n * np.linalg.norm(v), v)


def test_normalize_zero_is_identity():
    assert np.array_equal(Q.normalize(np.zeros((2, 4))), Q.identity(2))


@quick
@given(unit_q, vec3)
def test_rotate_matches_matrix(q, v):
    assert np.allclose(Q.rotate(q, v), Q.to_matrix(q) @ v, atol=1e-12)


@quick
@given(vec3.filter(lambda v: np.linalg.norm(v) > 1e-3), angle, vec3)
def test_axis_angle_matches_rodrigues(axis, a, v):
    q = Q.from_axis_angle(axis, a)
    assert np.allclose(Q.to_matrix(q), rodrigues(axis, a), atol=1e-12)
    assert np.allclose(Q.rotate(q, v), rodrigues(axis, a) @ v, atol=1e-10)


@quick
@given(unit_q)
def test_axis_angle_round_trip(q):
    axis, a = Q.to_axis_angle(q)
    assert 0.0 <= a <= np.pi + 1e-12
    assert same_rotation(Q.from_axis_angle(axis, a), q)


@quick
@given(unit_q)
def test_rotation_vector_round_trip(q):
    assert same_rotation(Q.from_rotation_vector(Q.to_rotation_vector(q)), q)


@quick
@given(unit_q)
def test_matrix_round_trip(q):
    m = Q.to_matrix(q)
    assert np.allclose(m @ m.T, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(m), 1.0)
    assert same_rotation(Q.from_matrix(m), q, atol=1e-12)


def test_from_matrix_near_half_turns():
    # Rotations by π about each axis: the trace pivot is -1, the other pivots must be used.
    for axis in np.eye(3):
        q = Q.from_axis_angle(axis, np.pi)
        assert same_rotation(Q.from_matrix(Q.to_matrix(q)), q, atol=1e-12)


@quick
@given(unit_q.filter(lambda q: q[0] > -0.999))   # log(−1) has no axis: a full turn
def test_log_exp_round_trip(q):
    assert np.allclose(Q.exp(Q.log(q)), q, atol=1e-12)


# -- Euler --------------------------------------------------------------------------------

@pytest.mark.parametrize("order", Q.EULER_ORDERS)
@quick
@given(a=angle, b=st.floats(-1.5, 1.5), c=angle)
def test_from_euler_is_product_of_elementary_matrices(order, a, b, c):
    angles = np.array([a, b, c])
    expected = (elementary_matrix(order[0], a) @ elementary_matrix(order[1], b)
                @ elementary_matrix(order[2], c))
    assert np.allclose(Q.to_matrix(Q.from_euler(angles, order)), expected, atol=1e-12)


@pytest.mark.parametrize("order", Q.EULER_ORDERS)
@quick
@given(a=angle, b=st.floats(-1.5, 1.5), c=angle)
def test_euler_round_trip(order, a, b, c):
    angles = np.array([a, b, c])
    back = Q.to_euler(Q.from_euler(angles, order), order)
    assume(abs(abs(a) - np.pi) > 1e-6 and abs(abs(c) - np.pi) > 1e-6)   # ±π are the same angle
    assert np.allclose(back, angles, atol=1e-8)


@pytest.mark.parametrize("order", Q.EULER_ORDERS)
@quick
@given(q=unit_q)
def test_to_euler_reproduces_any_rotation(order, q):
    # Also at and near gimbal lock the angles must rebuild the rotation.
    assert same_rotation(Q.from_euler(Q.to_euler(q, order), order), q, atol=1e-7)


@pytest.mark.parametrize("order", Q.EULER_ORDERS)
def test_euler_gimbal_lock(order):
    angles = np.array([0.4, np.pi / 2, -0.3])
    q = Q.from_euler(angles, order)
    back = Q.to_euler(q, order)
    assert np.isclose(back[1], np.pi / 2)
    assert back[2] == 0.0
    assert same_rotation(Q.from_euler(back, order), q)


def test_bvh_order_zxy():
    # BVH "Zrotation Xrotation Yrotation": R = Rz · Rx · Ry, y applied first.
    z, x, y = 0.3, -0.7, 1.1
    m = elementary_matrix("z", z) @ elementary_matrix("x", x) @ elementary_matrix("y", y)
    assert np.allclose(Q.to_matrix(Q.from_euler(np.array([z, x, y]), "zxy")), m)


def test_partial_euler_orders():
    assert np.allclose(Q.from_euler(np.array([0.5]), "y"), Q.from_axis_angle([0, 1, 0], 0.5))
    m = elementary_matrix("x", 0.2) @ elementary_matrix("z", 0.9)
    assert np.allclose(Q.to_matrix(Q.from_euler(np.array([0.2, 0.9]), "xz")), m)
    with pytest.raises(ValueError):
        Q.from_euler(np.zeros(3), "xy")
    with pytest.raises(ValueError):
        Q.to_euler(Q.identity(), "xyx")


# -- blends -------------------------------------------------------------------------------

@quick
@given(unit_q, unit_q)
def test_slerp_endpoints(a, b):
    assert np.allclose(Q.slerp(a, b, 0.0), a, atol=1e-12)
    assert same_rotation(Q.slerp(a, b, 1.0), b, atol=1e-12)


@quick
@given(unit_q, unit_q, fraction)
def test_slerp_against_axis_angle_route(a, b, t):
    # Independent route: the relative rotation a⁻¹b as axis-angle (via its matrix),
    # scaled by t, applied after a.
    rel = Q.to_matrix(Q.conjugate(a)) @ Q.to_matrix(b)
    axis = np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0], rel[1, 0] - rel[0, 1]])
    ang = np.arctan2(np.linalg.norm(axis) / 2, (np.trace(rel) - 1) / 2)
    assume(ang < np.pi - 1e-3)              # at a half turn the short way is ambiguous
    if np.linalg.norm(axis) == 0.0:
        expected = Q.to_matrix(a)
    else:
        expected = Q.to_matrix(a) @ rodrigues(axis, t * ang)
    assert np.allclose(Q.to_matrix(Q.slerp(a, b, t)), expected, atol=1e-8)


@quick
@given(unit_q, unit_q, fraction)
def test_slerp_keeps_unit_norm_and_constant_speed(a, b, t):
    s = Q.slerp(a, b, t)
    assert np.isclose(np.linalg.norm(s), 1.0, atol=1e-12)
    total = Q.angle_between(a, b)
    assert np.isclose(Q.angle_between(a, s), t * total, atol=1e-8)


@quick
@given(unit_q, unit_q, fraction)
def test_q_and_minus_q_blend_identically(a, b, t):
    assert np.allclose(Q.slerp(a, b, t), Q.slerp(a, -b, t), atol=1e-12)
    assert np.allclose(Q.nlerp(a, b, t), Q.nlerp(a, -b, t), atol=1e-12)
    assert same_rotation(Q.slerp(-a, b, t), Q.slerp(a, b, t), atol=1e-12)


def test_slerp_nearly_equal_is_smooth():
    a = Q.from_axis_angle([0, 1, 0], 0.3)
    for eps in (1e-4, 1e-8, 1e-12, 0.0):
        b = Q.from_axis_angle([0, 1, 0], 0.3 + eps)
        mid = Q.slerp(a, b, 0.5)
        assert np.all(np.isfinite(mid))
        assert np.allclose(mid, Q.from_axis_angle([0, 1, 0], 0.3 + eps / 2), atol=1e-15)


@quick
@given(unit_q, unit_q, fraction)
def test_nlerp_same_plane_as_slerp(a, b, t):
    n = Q.nlerp(a, b, t)
    assert np.isclose(np.linalg.norm(n), 1.0)
    # nlerp and slerp agree at the ends and at the middle.
    for tt in (0.0, 0.5, 1.0):
        assert same_rotation(Q.nlerp(a, b, tt), Q.slerp(a, b, tt), atol=1e-9)


def test_slerp_batch_broadcast():
    rng = np.random.default_rng(1)
    a = Q.normalize(rng.normal(size=(5, 3, 4)))
    b = Q.normalize(rng.normal(size=(5, 3, 4)))
    t = rng.uniform(size=(5, 1))
    out = Q.slerp(a, b, t)
    assert out.shape == (5, 3, 4)
    for i in range(5):
        for j in range(3):
            assert np.allclose(out[i, j], Q.slerp(a[i, j], b[i, j], t[i, 0]))


@quick
@given(unit_q, st.floats(-3.0, 3.0))
def test_power(q, f):
    assert np.allclose(Q.power(q, 0.0), Q.identity(), atol=1e-15)
    assert same_rotation(Q.power(q, 1.0), q, atol=1e-12)
    assert same_rotation(Q.power(q, 2.0), Q.multiply(q, q), atol=1e-12)
    assert same_rotation(Q.power(q, -1.0), Q.conjugate(q), atol=1e-12)
    if abs(q[0]) > 1e-9:    # a half turn has two short ways
        assert np.allclose(Q.power(q, f), Q.slerp(Q.identity(), q, f), atol=1e-9)
    assert np.isclose(np.linalg.norm(Q.power(q, f)), 1.0)


def test_power_takes_the_short_way():
    q = Q.from_axis_angle([0, 0, 1], 1.0)
    assert np.allclose(Q.power(-q, 0.5), Q.from_axis_angle([0, 0, 1], 0.5))


# -- dtypes -------------------------------------------------------------------------------

def test_float32_stays_float32():
    rng = np.random.default_rng(0)
    a = Q.normalize(rng.normal(size=(4, 3, 4)).astype(np.float32))
    b = Q.normalize(rng.normal(size=(4, 3, 4)).astype(np.float32))
    v = rng.normal(size=(4, 3, 3)).astype(np.float32)
    assert a.dtype == np.float32
    results = [Q.multiply(a, b), Q.conjugate(a), Q.inverse(a), Q.slerp(a, b, 0.3), Q.nlerp(a, b, 0.3),
               Q.power(a, 1.5), Q.log(a), Q.exp(Q.log(a)), Q.rotate(a, v), Q.to_matrix(a),
               Q.from_matrix(Q.to_matrix(a)), Q.to_euler(a, "zxy"), Q.from_euler(v, "zxy"),
               Q.from_axis_angle(v, np.float32(0.3)), Q.to_axis_angle(a)[0], Q.canonical(a),
               Q.slerp(a, b, np.full((4, 3), 0.2, np.float32))]
    for r in results:
        assert r.dtype == np.float32, r
    assert np.allclose(Q.slerp(a, b, 0.3), Q.slerp(a.astype(np.float64), b.astype(np.float64), 0.3), atol=1e-5)
