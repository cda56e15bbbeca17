"""Rig methods: forward kinematics on hand-built rigs, local matrices, limits and clamping."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt import quat as Q
from graphrt.pose import Pose
from graphrt.rig import FloatChannel, FloatKind, Joint, QuatSlot, Rig


def rot(axis: str, a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    m = {"x": [[1, 0, 0], [0, c, -s], [0, s, c]],
         "y": [[c, 0, s], [0, 1, 0], [-s, 0, c]],
         "z": [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]
    return np.array(m, dtype=float)


def euler_arm() -> Rig:
    """root (translates, rotates zyx) → elbow (offset 1 along x, rotates zyx) → hand (offset 1 along x).

    Floats: root.tx ty tz, then rx ry rz of root and elbow (CSE169 layout).
    """
    floats = [FloatChannel(f"root.t{a}", FloatKind.TRANSLATION, a, 0) for a in "xyz"]
    for j, name in enumerate(("root", "elbow")):
        floats += [FloatChannel(f"{name}.r{a}", FloatKind.ANGLE, a, j) for a in "xyz"]
    # euler_order "zyx": the floats listed in that order are rz, ry, rx.
    joints = (
        Joint("root", -1, translation=(0, 1, 2), euler=(5, 4, 3), euler_order="zyx"),
        Joint("elbow", 0, offset=(1.0, 0.0, 0.0), euler=(8, 7, 6), euler_order="zyx"),
        Joint("hand", 1, offset=(1.0, 0.0, 0.0)),
    )
    return Rig("arm", joints, tuple(floats), ())


def quat_chain() -> Rig:
    """Three quaternion joints listed child-first (FK must not depend on joint order)."""
    joints = (
        Joint("tip", 2, offset=(0.0, 2.0, 0.0)),
        Joint("mid", 2, offset=(0.0, 0.0, 3.0), quat=1, rest_scale=(2.0, 2.0, 2.0)),
        Joint("base", -1, offset=(5.0, 0.0, 0.0), quat=0),
    )
    quats = (QuatSlot("base", 2), QuatSlot("mid", 1))
    return Rig("chain", joints, (), quats)


def test_fk_euler_arm_known_pose():
    rig = euler_arm()
    pose = rig.rest_pose(2)
    # Instance 0: elbow bent 90° about z, root moved to (0, 1, 0).
    pose.floats[0, rig.float_index("root.ty")] = 1.0
    pose.floats[0, rig.float_index("elbow.rz")] = np.pi / 2
    # Instance 1: root turned 90° about y.
    pose.floats[1, rig.float_index("root.ry")] = np.pi / 2
    pos = rig.joint_positions(pose)
    assert pos.shape == (2, 3, 3)
    assert np.allclose(pos[0], [[0, 1, 0], [1, 1, 0], [1, 2, 0]])
    # Ry(90°) takes +x to −z.
    assert np.allclose(pos[1], [[0, 0, 0], [0, 0, -1], [0, 0, -2]])


def test_fk_translation_floats_replace_offset():
    rig = euler_arm()
    pose = rig.rest_pose(1)
    pose.floats[0, :3] = (3.0, 4.0, 5.0)
    assert np.allclose(rig.joint_positions(pose)[0, 0], [3, 4, 5])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=9, max_size=9))
def test_fk_matches_matrix_products(values):
    rig = euler_arm()
    pose = Pose(np.array([values]), np.zeros((1, 0, 4)))
    tx, ty, tz, rx0, ry0, rz0, rx1, ry1, rz1 = values
    root = np.eye(4)
    root[:3, :3] = rot("z", rz0) @ rot("y", ry0) @ rot("x", rx0)
    root[:3, 3] = (tx, ty, tz)
    elbow = np.eye(4)
    elbow[:3, :3] = rot("z", rz1) @ rot("y", ry1) @ rot("x", rx1)
    elbow[:3, 3] = (1, 0, 0)
    hand = np.eye(4)
    hand[:3, 3] = (1, 0, 0)
    world = rig.forward_kinematics(pose)[0]
    assert np.allclose(world[0], root)
    assert np.allclose(world[1], root @ elbow)
    assert np.allclose(world[2], root @ elbow @ hand)


def test_fk_quat_chain_with_scale_and_any_joint_order():
    rig = quat_chain()
    pose = rig.rest_pose(1)
    pose.quats[0, 0] = Q.from_axis_angle([0, 0, 1], np.pi / 2)   # base: +x → +y, +y → −x
    world = rig.forward_kinematics(pose)[0]
    pos = world[:, :3, 3]
    assert np.allclose(pos[2], [5, 0, 0])
    # mid offset (0, 0, 3) is along the z axis, unchanged by the z turn.
    assert np.allclose(pos[1], [5, 0, 3])
    # tip hangs off base directly: (0, 2, 0) turned to (−2, 0, 0).
    assert np.allclose(pos[0], [3, 0, 0])
    # mid's rest scale 2 shows in its matrix.
    assert np.allclose(np.linalg.norm(world[1, :3, 0]), 2.0)


def test_rest_rotation_used_without_floats():
    j = (Joint("a", -1, rest_rotation=tuple(Q.from_axis_angle([1, 0, 0], 0.5))), Joint("b", 0, offset=(0, 1, 0)))
    rig = Rig("r", j, (), ())
    pos = rig.joint_positions(rig.rest_pose(1))
    assert np.allclose(pos[0, 1], [0, np.cos(0.5), np.sin(0.5)])


def test_bvh_order_and_scale_floats():
    floats = (FloatChannel("j.rz", FloatKind.ANGLE, "z", 0), FloatChannel("j.rx", FloatKind.ANGLE, "x", 0),
              FloatChannel("j.ry", FloatKind.ANGLE, "y", 0), FloatChannel("j.sx", FloatKind.SCALE, "x", 0, rest=1.0))
    rig = Rig("bvh", (Joint("j", -1, euler_order="zxy", euler=(0, 1, 2), scale=(3, -1, -1)),), floats, ())
    pose = Pose(np.array([[0.3, -0.4, 1.2, 2.0]]), np.zeros((1, 0, 4)))
    local = rig.local_matrices(pose)[0, 0]
    expected = rot("z", 0.3) @ rot("x", -0.4) @ rot("y", 1.2) @ np.diag([2.0, 1.0, 1.0])
    assert np.allclose(local[:3, :3], expected)
    assert np.allclose(local[3], [0, 0, 0, 1])


def test_fk_batched_float32():
    rig = euler_arm()
    rng = np.random.default_rng(3)
    pose = Pose(rng.normal(size=(7, 9)).astype(np.float32), np.zeros((7, 0, 4), np.float32))
    world = rig.forward_kinematics(pose)
    assert world.dtype == np.float32 and world.shape == (7, 3, 4, 4)
    single = [rig.forward_kinematics(pose.astype(np.float64).take([i]))[0] for i in range(7)]
    assert np.allclose(world, np.stack(single), atol=1e-5)


def test_cycle_is_an_error():
    rig = Rig("bad", (Joint("a", 1), Joint("b", 0)), (), ())
    with pytest.raises(ValueError, match="cycle"):
        rig.forward_kinematics(rig.rest_pose(1))


def test_limits_and_clamp():
    floats = (FloatChannel("knee.rx", FloatKind.ANGLE, "x", 0, min=-2.0, max=0.0),
              FloatChannel("knee.ry", FloatKind.ANGLE, "y", 0, max=0.5),
              FloatChannel("knee.rz", FloatKind.ANGLE, "z", 0))
    rig = Rig("r", (Joint("knee", -1, euler=(2, 1, 0)),), floats, ())
    lo, hi = rig.float_limits
    assert np.array_equal(lo, [-2.0, -np.inf, -np.inf])
    assert np.array_equal(hi, [0.0, 0.5, np.inf])
    pose = Pose(np.array([[-3.0, 1.0, 2.0], [-1.0, -9.0, -9.0]]), np.zeros((2, 0, 4)))
    clamped = rig.clamp(pose)
    assert np.array_equal(clamped.floats, [[-2.0, 0.5, 2.0], [-1.0, -9.0, -9.0]])
    assert np.array_equal(pose.floats[0], [-3.0, 1.0, 2.0])    # the input is untouched


def test_pose_of_another_layout_is_a_clear_error():
    """A pose that is not in the rig's layout (e.g. a glTF clip loaded without `rig=`)
    is a ValueError naming both layouts, not an IndexError from deep inside FK."""
    rig = euler_arm()
    short = Pose.identity(2, len(rig.floats) - 3, 0)
    extra_quat = Pose.identity(2, len(rig.floats), 1)
    for pose in (short, extra_quat):
        for fk in (rig.forward_kinematics, rig.local_matrices, rig.joint_positions):
            with pytest.raises(ValueError, match=r"rig 'arm' lays out 9 floats and 0 quaternions.*rig=rig"):
                fk(pose)


def test_repr_is_a_summary_not_every_channel():
    rig = euler_arm()
    assert repr(rig) == "Rig('arm': 3 joints, 9 floats, 0 quats, mirror symmetric_frames)"


def test_skin_of_another_rig_is_a_clear_error():
    """A skin whose bind matrices do not match the rig's joints names both counts."""
    from graphrt.skinning import Skin

    rig = euler_arm()
    eye = np.tile(np.eye(4), (2, 1, 1))
    skin = Skin(np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 1), int), np.ones((1, 1)),
                np.zeros((0, 3), int), eye, source="two.skin")
    with pytest.raises(ValueError, match=r"skin 'two.skin' binds 2 joints but rig 'arm' has 3"):
        rig.skin(rig.rest_pose(1), skin)
