"""Blend nodes: the lecture's channel rules, the weight rules and the layout behind them."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.pose import Pose
from graphrt.runtime import blend as B
from graphrt.runtime.layout import KIND_ANGLE, KIND_LINEAR, KIND_SCALE, MOVER_EXTRAS, PoseLayout
from node_rigs import mixed_layout, mixed_rig, random_pose, same_rotation, wrap

LAYOUT = mixed_layout()
SEEDS = st.integers(0, 2**32 - 1)
BATCH = st.integers(1, 6)
UNIT = st.floats(0.0, 1.0)
DTYPES = st.sampled_from([np.float64, np.float32])
PROPS = settings(max_examples=40, deadline=None)


def tol(dtype) -> float:
    return 1e-10 if dtype == np.float64 else 2e-5


def poses(seed: int, batch: int, n: int, dtype=np.float64) -> list[Pose]:
    rng = np.random.default_rng(seed)
    return [random_pose(LAYOUT, batch, rng, dtype) for _ in range(n)]


def assert_same_pose(p: Pose, q: Pose, atol: float) -> None:
    """Equal as poses: angles modulo 2π, quaternions up to sign."""
    lin = LAYOUT.kinds != KIND_ANGLE
    np.testing.assert_allclose(p.floats[:, lin], q.floats[:, lin], atol=atol, rtol=atol)
    ang = LAYOUT.angle
    np.testing.assert_allclose(wrap(p.floats[:, ang] - q.floats[:, ang]), 0.0, atol=atol)
    np.testing.assert_allclose(same_rotation(p.quats, q.quats), 1.0, atol=atol)


def assert_unit(q: np.ndarray, atol: float) -> None:
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=atol)


# -- layout ---------------------------------------------------------------------------------

def test_layout_kinds_extras_and_limits():
    L = LAYOUT
    assert L.float_names[-len(MOVER_EXTRAS):] == MOVER_EXTRAS
    assert L.num_rig_floats == len(mixed_rig().floats)
    assert L.kinds[L.float_index("root.tx")] == KIND_LINEAR
    assert L.kinds[L.float_index("hip_l.rz")] == KIND_ANGLE
    assert L.kinds[L.float_index("arm_l.sx")] == KIND_SCALE
    assert L.kinds[L.float_index("mover.ry")] == KIND_ANGLE
    assert L.kinds[L.float_index("mover.tz")] == KIND_LINEAR
    assert L.kinds[L.float_index("mover.velocity")] == KIND_LINEAR
    assert L.lo[L.float_index("hip_l.rx")] == -2.0 and L.hi[L.float_index("hip_l.rx")] == 0.5
    assert np.isinf(L.lo[L.float_index("mover.tx")])
    # Mover extras mirror across the x = 0 plane: tx, ry, rz flip.
    signs = dict(zip(L.float_names, L.float_mirror_sign))
    assert (signs["mover.tx"], signs["mover.tz"], signs["mover.ry"], signs["mover.rx"]) == (-1, 1, -1, 1)
    assert list(L.mover_columns) == [L.float_index(n) for n in MOVER_EXTRAS[:6]]


def test_mask_indices_from_rig_masks_and_globs():
    L = LAYOUT
    upper = L.mask_indices("upper")
    assert set(upper.quats.tolist()) == {L.quat_index("arm_l"), L.quat_index("arm_r"), L.quat_index("head")}
    assert L.float_index("arm_l.sx") in upper.floats
    assert not any(L.float_names[i].startswith("mover.") for i in upper.floats)
    legs = L.mask_indices(["hip_*"])
    assert sorted(L.float_names[i] for i in legs.floats) == sorted(
        n for n in L.float_names if n.startswith("hip_"))
    assert L.float_index("mover.tx") in L.mask_indices(["hip_*", "mover.*"]).floats


def test_component_major_buffers_blend_the_same():
    rng = np.random.default_rng(3)
    a, b = random_pose(LAYOUT, 7, rng), random_pose(LAYOUT, 7, rng)
    out = LAYOUT.new_pose(7, component_major=True)
    assert out.quats.strides[-1] > out.quats.strides[0]
    r1, _ = B.dissolve(LAYOUT, a, None, b, None, 0.3, out=out)
    r2, _ = B.dissolve(LAYOUT, a, None, b, None, 0.3)
    np.testing.assert_allclose(r1.quats, r2.quats, atol=1e-15)
    np.testing.assert_allclose(r1.floats, r2.floats, atol=1e-15)


# -- dissolve -------------------------------------------------------------------------------

@PROPS
@given(SEEDS, BATCH, DTYPES)
def test_dissolve_at_0_and_1_returns_inputs(seed, batch, dtype):
    a, b = poses(seed, batch, 2, dtype)
    r0, w0 = B.dissolve(LAYOUT, a, 1.0, b, 1.0, 0.0)
    np.testing.assert_array_equal(r0.floats, a.floats)
    np.testing.assert_array_equal(r0.quats, a.quats)
    r1, w1 = B.dissolve(LAYOUT, a, 1.0, b, 1.0, 1.0)
    assert_same_pose(r1, b, tol(dtype))
    assert r0.floats.dtype == dtype and r1.quats.dtype == dtype
    np.testing.assert_array_equal(w0, 1.0)


@PROPS
@given(SEEDS, BATCH, UNIT, DTYPES)
def test_dissolve_is_unit_and_between(seed, batch, t, dtype):
    a, b = poses(seed, batch, 2, dtype)
    r, _ = B.dissolve(LAYOUT, a, None, b, None, t)
    assert_unit(r.quats, tol(dtype))
    lin = LAYOUT.linear
    lo = np.minimum(a.floats[:, lin], b.floats[:, lin]) - tol(dtype)
    hi = np.maximum(a.floats[:, lin], b.floats[:, lin]) + tol(dtype)
    assert np.all((r.floats[:, lin] >= lo) & (r.floats[:, lin] <= hi))
    # Angles move by t of the short-way difference.
    ang = LAYOUT.angle
    d = wrap(b.floats[:, ang].astype(np.float64) - a.floats[:, ang])
    np.testing.assert_allclose(r.floats[:, ang], a.floats[:, ang] + t * d, atol=10 * tol(dtype))


def test_dissolve_angles_take_the_short_way_across_pi():
    a = LAYOUT.rest_pose(1)
    b = LAYOUT.rest_pose(1)
    i = LAYOUT.float_index("hip_l.ry")
    a.floats[0, i] = np.radians(170.0)
    b.floats[0, i] = np.radians(-170.0)
    r, _ = B.dissolve(LAYOUT, a, 1, b, 1, 0.5)
    assert abs(abs(wrap(r.floats[0, i])) - np.pi) < 1e-12


def test_dissolve_quaternions_take_the_short_way():
    a = LAYOUT.rest_pose(1)
    b = LAYOUT.rest_pose(1)
    half = np.radians(80.0)
    b.quats[0, 1] = [-np.cos(half / 2), 0.0, -np.sin(half / 2), 0.0]    # −q: the same 80° turn
    r, _ = B.dissolve(LAYOUT, a, 1, b, 1, 0.5)
    angle = 2 * np.arccos(min(1.0, abs(r.quats[0, 1, 0])))
    assert abs(angle - np.radians(40.0)) < 1e-12


def test_dissolve_scale_kind_is_geometric():
    a, b = LAYOUT.rest_pose(1), LAYOUT.rest_pose(1)
    i = LAYOUT.float_index("arm_l.sx")
    a.floats[0, i], b.floats[0, i] = 0.5, 2.0
    r, _ = B.dissolve(LAYOUT, a, 1, b, 1, 0.5)
    assert abs(r.floats[0, i] - 1.0) < 1e-12


# -- weights --------------------------------------------------------------------------------

@PROPS
@given(SEEDS, BATCH, UNIT)
def test_stopped_input_is_left_out(seed, batch, t):
    a, b = poses(seed, batch, 2)
    b.floats[:] = np.nan          # a stopped input is never read
    b.quats[:] = np.nan
    r, w = B.dissolve(LAYOUT, a, 1.0, b, 0.0, t)
    np.testing.assert_array_equal(r.floats, a.floats)
    np.testing.assert_array_equal(r.quats, a.quats)
    np.testing.assert_array_equal(w, 1.0)


def test_no_input_gives_rest_with_weight_zero():
    a, b = poses(5, 3, 2)
    r, w = B.dissolve(LAYOUT, a, [0, 1, 0], b, [0, 1, 1], [0.5, 0.5, 0.0])
    rest = LAYOUT.rest_pose(1)
    np.testing.assert_array_equal(w, [0.0, 1.0, 1.0])
    np.testing.assert_array_equal(r.floats[0], rest.floats[0])
    np.testing.assert_array_equal(r.quats[0], rest.quats[0])
    # t = 0 asks for a only, but a is stopped: the present input b fills in.
    np.testing.assert_array_equal(r.floats[2], b.floats[2])
    for fn, args in ((B.scale, (a, 0.0, 2.0)), (B.mirror, (a, 0.0)), (B.clamp, (a, 0.0))):
        out, wo = fn(LAYOUT, *args)
        np.testing.assert_array_equal(out.floats, np.tile(rest.floats, (3, 1)))
        np.testing.assert_array_equal(wo, 0.0)


def test_renormalised_coefficients_in_bilinear():
    corners = poses(11, 4, 4)
    weights = [1.0, 1.0, 1.0, 0.0]             # p11 stopped
    s, t = 0.3, 0.6
    r, w = B.bilinear(LAYOUT, corners, weights, s, t)
    c = np.array([(1 - s) * (1 - t), s * (1 - t), (1 - s) * t, 0.0])
    c /= c.sum()
    lin = LAYOUT.linear
    expect = sum(ck * p.floats[:, lin] for ck, p in zip(c, corners))
    np.testing.assert_allclose(r.floats[:, lin], expect, atol=1e-12)
    np.testing.assert_array_equal(w, 1.0)
    assert_unit(r.quats, 1e-12)


def test_normalize_coefficients():
    e, w, dead = B.normalize_coefficients([[0.5, 0.5, 0.0], [1.0, 0.0, 0.0], [0.2, 0.8, 0.0]],
                                          [[1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 1.0, 1.0]])
    np.testing.assert_allclose(e, [[1.0, 0, 0], [0, 0.5, 0.5], [0.2, 0.8, 0]])
    np.testing.assert_array_equal(w, [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(dead, [False, False, False])
    e, w, dead = B.normalize_coefficients([[0.5, 0.5]], [[0.0, 0.0]])
    np.testing.assert_array_equal(e, 0.0)
    assert dead[0] and w[0] == 0.0


# -- add, subtract, scale, add_scale ----------------------------------------------------------

@PROPS
@given(SEEDS, BATCH, DTYPES)
def test_add_undoes_subtract(seed, batch, dtype):
    a, b = poses(seed, batch, 2, dtype)
    d, _ = B.subtract(LAYOUT, a, 1, b, 1)
    r, _ = B.add(LAYOUT, b, 1, d, 1)
    assert_same_pose(r, a, 10 * tol(dtype))
    # The delta's angles are the short way.
    assert np.all(np.abs(d.floats[:, LAYOUT.angle]) <= np.pi + 1e-6)


@PROPS
@given(SEEDS, BATCH, DTYPES)
def test_scale_by_0_and_1(seed, batch, dtype):
    (a,) = poses(seed, batch, 1, dtype)
    zero, _ = B.scale(LAYOUT, a, 1, 0.0)
    ident = LAYOUT.identity_pose(batch, dtype)
    np.testing.assert_allclose(zero.floats, ident.floats, atol=tol(dtype))
    np.testing.assert_allclose(same_rotation(zero.quats, ident.quats), 1.0, atol=tol(dtype))
    one, _ = B.scale(LAYOUT, a, 1, 1.0)
    assert_same_pose(one, a, tol(dtype))


@PROPS
@given(SEEDS, BATCH, st.floats(-3.0, 3.0))
def test_scale_beyond_one_and_negative(seed, batch, f):
    (a,) = poses(seed, batch, 1)
    r, _ = B.scale(LAYOUT, a, 1, f)
    assert_unit(r.quats, 1e-12)
    # q^f has f times the rotation angle of q (taken the short way).
    half = np.arccos(np.clip(np.abs(a.quats[..., 0]), 0, 1))
    expect = np.abs(np.cos(f * half))
    np.testing.assert_allclose(np.abs(r.quats[..., 0]), expect, atol=1e-9)
    two, _ = B.scale(LAYOUT, a, 1, 2.0)
    aa, _ = B.add(LAYOUT, a, 1, a, 1)
    assert_same_pose(two, aa, 1e-9)
    inv, _ = B.scale(LAYOUT, a, 1, -1.0)
    back, _ = B.add(LAYOUT, a, 1, inv, 1)
    np.testing.assert_allclose(same_rotation(back.quats, LAYOUT.identity_pose(batch).quats), 1.0, atol=1e-9)


@PROPS
@given(SEEDS, BATCH, st.floats(-1.5, 1.5))
def test_add_scale_equals_add_of_scale(seed, batch, f):
    base, delta = poses(seed, batch, 2)
    fused, _ = B.add_scale(LAYOUT, base, 1, delta, 1, f)
    scaled, _ = B.scale(LAYOUT, delta, 1, f)
    ref, _ = B.add(LAYOUT, base, 1, scaled, 1)
    assert_same_pose(fused, ref, 1e-9)


def test_body_turn_both_ways_give_the_same_pose():
    stand, turn = poses(21, 5, 2)
    delta, _ = B.subtract(LAYOUT, turn, 1, stand, 1)
    half_a, _ = B.add(LAYOUT, stand, 1, B.scale(LAYOUT, delta, 1, 0.5)[0], 1)
    half_b, _ = B.add_scale(LAYOUT, stand, 1, delta, 1, 0.5)
    assert_same_pose(half_a, half_b, 1e-12)
    full, _ = B.add_scale(LAYOUT, stand, 1, delta, 1, 1.0)
    assert_same_pose(full, turn, 1e-9)


def test_add_with_a_missing_delta_keeps_the_base():
    a, b = poses(2, 3, 2)
    b.floats[1] = np.nan
    r, w = B.add(LAYOUT, a, 1, b, [1, 0, 1])
    np.testing.assert_array_equal(r.floats[1], a.floats[1])
    np.testing.assert_array_equal(w, 1.0)


# -- bilinear, trilinear, weighted ------------------------------------------------------------

@PROPS
@given(SEEDS, BATCH)
def test_bilinear_corners_and_edges(seed, batch):
    corners = poses(seed, batch, 4)
    for i, (s, t) in enumerate([(0, 0), (1, 0), (0, 1), (1, 1)]):
        r, _ = B.bilinear(LAYOUT, corners, [1, 1, 1, 1], s, t)
        assert_same_pose(r, corners[i], 1e-10)
    edge, _ = B.bilinear(LAYOUT, corners, None, 0.4, 0.0)
    ref, _ = B.dissolve(LAYOUT, corners[0], 1, corners[1], 1, 0.4)
    assert_same_pose(edge, ref, 1e-12)
    mid, _ = B.bilinear(LAYOUT, corners, None, 0.25, 0.75)
    assert_unit(mid.quats, 1e-12)


@PROPS
@given(SEEDS)
def test_trilinear_corners(seed):
    corners = poses(seed, 2, 8)
    for i in range(8):
        s, t, u = i & 1, (i >> 1) & 1, (i >> 2) & 1
        r, _ = B.trilinear(LAYOUT, corners, [1] * 8, s, t, u)
        assert_same_pose(r, corners[i], 1e-10)


@PROPS
@given(SEEDS, BATCH, st.integers(2, 6))
def test_weighted_exact_at_a_sample_and_unit(seed, batch, k):
    inputs = poses(seed, batch, k)
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, k, size=batch)
    onehot = np.eye(k)[pick]
    r, w = B.weighted(LAYOUT, inputs, None, onehot)
    for row in range(batch):
        np.testing.assert_allclose(r.floats[row], inputs[pick[row]].floats[row], atol=1e-12)
        np.testing.assert_allclose(same_rotation(r.quats[row], inputs[pick[row]].quats[row]), 1.0, atol=1e-12)
    coeffs = rng.random((batch, k))
    coeffs /= coeffs.sum(axis=1, keepdims=True)
    r, _ = B.weighted(LAYOUT, inputs, None, coeffs)
    assert_unit(r.quats, 1e-12)
    lin = LAYOUT.linear
    expect = sum(coeffs[:, [j]] * p.floats[:, lin] for j, p in enumerate(inputs))
    np.testing.assert_allclose(r.floats[:, lin], expect, atol=1e-12)


# -- combine, mirror, clamp -------------------------------------------------------------------

def test_combine_takes_masked_columns_from_parts():
    base, upper = poses(8, 4, 2)
    mask = LAYOUT.mask_indices("upper")
    r, w = B.combine(LAYOUT, base, 1, [B.CombinePart(upper, 1, mask, 1.0)])
    np.testing.assert_array_equal(r.quats[:, mask.quats], upper.quats[:, mask.quats])
    others = np.setdiff1d(np.arange(LAYOUT.num_quats), mask.quats)
    np.testing.assert_array_equal(r.quats[:, others], base.quats[:, others])
    np.testing.assert_array_equal(r.floats[:, mask.floats], upper.floats[:, mask.floats])
    rest_f = np.setdiff1d(np.arange(LAYOUT.num_floats), mask.floats)
    np.testing.assert_array_equal(r.floats[:, rest_f], base.floats[:, rest_f])
    half, _ = B.combine(LAYOUT, base, 1, [B.CombinePart(upper, 1, mask, [0.5, 0.5, 0.0, 1.0])])
    ref, _ = B.dissolve(LAYOUT, base, 1, upper, 1, 0.5)
    np.testing.assert_allclose(half.quats[:2][:, mask.quats], ref.quats[:2][:, mask.quats], atol=1e-12)
    np.testing.assert_array_equal(half.quats[2], base.quats[2])
    stopped, w = B.combine(LAYOUT, base, 1, [B.CombinePart(upper, 0.0, mask, 1.0)])
    np.testing.assert_array_equal(stopped.quats, base.quats)


@PROPS
@given(SEEDS, BATCH)
def test_mirror_twice_is_identity_and_swaps_partners(seed, batch):
    (a,) = poses(seed, batch, 1)
    m, _ = B.mirror(LAYOUT, a, 1)
    mm, _ = B.mirror(LAYOUT, m, 1)
    np.testing.assert_allclose(mm.floats, a.floats, atol=1e-15)
    np.testing.assert_allclose(mm.quats, a.quats, atol=1e-15)
    L = LAYOUT
    np.testing.assert_array_equal(m.floats[:, L.float_index("hip_r.rz")], -a.floats[:, L.float_index("hip_l.rz")])
    np.testing.assert_array_equal(m.floats[:, L.float_index("hip_r.rx")], a.floats[:, L.float_index("hip_l.rx")])
    np.testing.assert_array_equal(m.floats[:, L.float_index("mover.tx")], -a.floats[:, L.float_index("mover.tx")])
    ql, qr = L.quat_index("arm_l"), L.quat_index("arm_r")
    np.testing.assert_array_equal(m.quats[:, qr], a.quats[:, ql] * [1, 1, -1, -1])


def test_mirror_model_space_rig_twice_is_identity(shared):
    import graphrt
    rig = graphrt.load_rig(shared("bvh/cmu_12_01_walk.bvh"), scale=0.056444)
    clip = graphrt.load_clip(shared("bvh/cmu_12_01_walk.bvh"), rig=rig, scale=0.056444)
    layout = PoseLayout.from_rig(rig)
    p = clip.evaluate(np.linspace(0, clip.duration, 9))
    pose = Pose(np.concatenate([p.floats, np.zeros((9, layout.num_floats - rig.num_floats))], axis=1), p.quats)
    m, _ = B.mirror(layout, pose, 1)
    mm, _ = B.mirror(layout, m, 1)
    # Euler angles come back as the same rotations: compare joint positions.
    back = rig.forward_kinematics(layout.rig_pose(mm))[..., :3, 3]
    orig = rig.forward_kinematics(layout.rig_pose(pose))[..., :3, 3]
    np.testing.assert_allclose(back, orig, atol=1e-9)
    # The hips reflect across x = 0; the left foot of the mirror is the reflected right
    # foot of the original (within 3 cm: CMU's left and right legs differ that much).
    mir = rig.forward_kinematics(layout.rig_pose(m))[..., :3, 3]
    hips = rig.joint_index("Hips")
    np.testing.assert_allclose(mir[:, hips], orig[:, hips] * [-1, 1, 1], atol=1e-12)
    lf, rf = rig.joint_index("LeftFoot"), rig.joint_index("RightFoot")
    np.testing.assert_allclose(mir[:, lf], orig[:, rf] * [-1, 1, 1], atol=0.03)


@PROPS
@given(SEEDS, BATCH)
def test_clamp_is_idempotent_and_within_limits(seed, batch):
    (a,) = poses(seed, batch, 1)
    a.floats *= 3.0
    c1, _ = B.clamp(LAYOUT, a, 1)
    c2, _ = B.clamp(LAYOUT, c1, 1)
    np.testing.assert_array_equal(c1.floats, c2.floats)
    assert np.all(c1.floats >= LAYOUT.lo) and np.all(c1.floats <= LAYOUT.hi)
    free = np.setdiff1d(np.arange(LAYOUT.num_floats), LAYOUT.limited)
    np.testing.assert_array_equal(c1.floats[:, free], a.floats[:, free])
    np.testing.assert_array_equal(c1.quats, a.quats)


# -- out= -------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["dissolve", "add", "subtract", "add_scale"])
def test_out_may_be_an_input(name):
    a, b = poses(31, 4, 2)
    fn = getattr(B, name)
    args = {"dissolve": (a, 1, b, 1, 0.3), "add": (a, 1, b, 1), "subtract": (a, 1, b, 1),
            "add_scale": (a, 1, b, 1, 0.7)}[name]
    ref, _ = fn(LAYOUT, *[x.copy() if isinstance(x, Pose) else x for x in args])
    got, _ = fn(LAYOUT, *args, out=a)
    assert got is a
    np.testing.assert_allclose(got.floats, ref.floats, atol=1e-15)
    np.testing.assert_allclose(got.quats, ref.quats, atol=1e-15)
