"""Linear blend skinning math on hand-built rigs and skins (file loaders are tested elsewhere)."""
from __future__ import annotations

import numpy as np
import pytest

from graphrt import quat as Q
from graphrt.pose import Pose
from graphrt.rig import FloatChannel, FloatKind, Joint, QuatSlot, Rig
from graphrt.skinning import Skin, skin_normals, skin_vertices, skinning_matrices


def two_bone_rig() -> Rig:
    """A root at the origin and a child 1 along +y, each driven by a quaternion slot."""
    joints = (Joint("root", -1, quat=0), Joint("tip", 0, offset=(0.0, 1.0, 0.0), quat=1))
    return Rig("bones", joints, (), (QuatSlot("root", 0), QuatSlot("tip", 1)))


def bound_skin(rig: Rig, rng: np.random.Generator, v: int = 40) -> Skin:
    """A random mesh bound at the rig's rest pose, two influences per vertex."""
    positions = rng.normal(size=(v, 3))
    normals = rng.normal(size=(v, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    w = rng.uniform(size=v)
    weights = np.stack([w, 1.0 - w], axis=1)
    joints = np.tile([0, 1], (v, 1))
    bind = rig.forward_kinematics(rig.rest_pose(1))[0]
    return Skin(positions, normals, joints, weights, np.zeros((0, 3), int), bind)


def test_world_equal_to_bind_gives_rest_positions():
    rng = np.random.default_rng(0)
    rig = two_bone_rig()
    skin = bound_skin(rig, rng)
    # Bind matrices that are not the identity: some turned, moved joint frames.
    bind = np.stack([np.eye(4), np.eye(4)])
    bind[0, :3, :3] = Q.to_matrix(Q.from_axis_angle([1, 2, 3], 0.7))
    bind[1, :3, :3] = Q.to_matrix(Q.from_axis_angle([0, 1, 0], -1.2))
    bind[:, :3, 3] = [[0.5, 0, 1], [0, 2, -1]]
    skin = Skin(skin.positions, skin.normals, skin.joints, skin.weights, skin.triangles, bind)
    world = np.broadcast_to(bind, (3, 2, 4, 4))
    out = skin_vertices(world, skin)
    assert out.shape == (3, 40, 3)
    np.testing.assert_allclose(out, np.broadcast_to(skin.positions, out.shape), atol=1e-13)
    np.testing.assert_allclose(skin_normals(world, skin), np.broadcast_to(skin.normals, out.shape), atol=1e-13)


def test_rigid_joint_moves_its_vertices_rigidly():
    rng = np.random.default_rng(1)
    rig = two_bone_rig()
    skin = bound_skin(rig, rng)
    only_root = Skin(skin.positions, skin.normals, skin.joints, np.tile([1.0, 0.0], (40, 1)),
                     skin.triangles, skin.bind_matrices)
    pose = rig.rest_pose(1)
    turn = Q.from_axis_angle([0, 0, 1], 0.9)
    pose.quats[0, 0] = turn
    verts = rig.skin(pose, only_root)
    assert np.allclose(verts[0], Q.rotate(turn, skin.positions))
    assert np.allclose(skin_normals(rig.forward_kinematics(pose), only_root)[0], Q.rotate(turn, skin.normals))


def test_blend_is_weighted_sum_of_joint_transforms():
    rng = np.random.default_rng(2)
    rig = two_bone_rig()
    skin = bound_skin(rig, rng)
    pose = rig.rest_pose(2)
    pose.quats[:, 1] = Q.from_axis_angle([1, 0, 0], [0.4, -1.3])
    world = rig.forward_kinematics(pose)
    m = skinning_matrices(world, skin)
    verts = skin_vertices(world, skin)
    for b in range(2):
        for i in (0, 7, 39):
            h = np.append(skin.positions[i], 1.0)
            expected = sum(skin.weights[i, k] * (m[b, skin.joints[i, k]] @ h) for k in range(2))
            assert np.allclose(verts[b, i], expected[:3])
    # The tip joint rotates about its own origin (0, 1, 0): that point stays put.
    tip_only = Skin(np.array([[0.0, 1.0, 0.0]]), np.array([[1.0, 0, 0]]), np.array([[1, 0]]),
                    np.array([[1.0, 0.0]]), skin.triangles, skin.bind_matrices)
    assert np.allclose(skin_vertices(world, tip_only), [[[0, 1, 0]], [[0, 1, 0]]])


def test_normals_under_nonuniform_scale_stay_perpendicular():
    # A scaled joint: a surface tangent t and normal n must stay perpendicular.
    rig = Rig("s", (Joint("j", -1, scale=(0, 1, 2)),),
              tuple(FloatChannel(f"j.s{a}", FloatKind.SCALE, a, 0, rest=1.0) for a in "xyz"), ())
    n = np.array([[1.0, 1.0, 0.0]]) / np.sqrt(2)
    tangent = np.array([1.0, -1.0, 0.0])
    skin = Skin(np.zeros((1, 3)), n, np.array([[0]]), np.array([[1.0]]), np.zeros((0, 3), int), np.eye(4)[None])
    pose = Pose(np.array([[3.0, 1.0, 1.0]]), np.zeros((1, 0, 4)))
    world = rig.forward_kinematics(pose)
    new_n = skin_normals(world, skin)[0, 0]
    new_t = world[0, 0, :3, :3] @ tangent
    assert np.isclose(np.linalg.norm(new_n), 1.0)
    assert abs(new_n @ new_t) < 1e-12


def test_float32_and_bad_shape():
    rng = np.random.default_rng(4)
    rig = two_bone_rig()
    skin = bound_skin(rig, rng)
    world = rig.forward_kinematics(rig.rest_pose(2, dtype=np.float32))
    assert skin_vertices(world, skin).dtype == np.float32
    with pytest.raises(ValueError, match="one per bind matrix"):
        skin_vertices(world[:, :1], skin)
