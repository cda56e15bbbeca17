"""Mirror tables and mirroring poses, in both modes, on hand-built rigs."""
from __future__ import annotations

import numpy as np
import pytest
from conftest import shared_file

import graphrt
from graphrt import quat as Q
from graphrt.mirror import (MirrorTable, channel_sign, mirror_pose, mirror_table, partner_name, reflect,
                            side_swaps, with_mirror_tables)
from graphrt.pose import Pose
from graphrt.rig import FloatChannel, FloatKind, Joint, MirrorMode, QuatSlot, Rig

M = np.diag([-1.0, 1.0, 1.0])     # reflection across x = 0

# -- names --------------------------------------------------------------------------------


@pytest.mark.parametrize("name, partner", [
    ("hip_l", "hip_r"), ("Hand_L", "Hand_R"), ("arm.L", "arm.R"), ("l_hand", "r_hand"),
    ("L_Foot", "R_Foot"), ("CC_Base_L_Thigh", "CC_Base_R_Thigh"), ("LeftArm", "RightArm"),
    ("mixamorig:RightHand", "mixamorig:LeftHand"), ("shoulder_left_1", "shoulder_right_1"),
    ("LHipJoint", "RHipJoint"), ("RThumb", "LThumb"), ("lhand", "rhand"), ("hip_01_l", "hip_01_r"),
    ("b_LeftLeg01_015", "b_RightLeg01_015"),
])
def test_side_swaps(name, partner):
    assert partner in side_swaps(name)
    assert partner_name(name, {name, partner, "other"}) == partner
    assert partner_name(partner, {name, partner}) == name


def test_names_pair_only_when_partner_exists():
    assert partner_name("lowerback", {"lowerback", "Hips"}) is None
    assert partner_name("root", {"root", "loot"}) == "loot"   # the rules are about names only
    assert side_swaps("LowerBack") == [] and side_swaps("Spine") == []


def test_channel_sign_rules():
    assert channel_sign("translation", "x") == -1.0
    assert channel_sign("translation", "y") == 1.0
    assert channel_sign("angle", "x") == 1.0
    assert channel_sign("angle", "y") == -1.0 and channel_sign("angle", "z") == -1.0
    assert channel_sign("scale", "x") == 1.0 and channel_sign("scalar", None) == 1.0
    assert channel_sign("angle", "z", plane="z") == 1.0
    assert np.array_equal(reflect(np.array([0.1, 0.2, 0.3, 0.4])), [0.1, 0.2, -0.3, -0.4])


# -- CSE169-style rig (symmetric frames) --------------------------------------------------

def cse169_rig(**kwargs) -> Rig:
    """root (translation + xyz angles), head, hip/knee on each side; frames symmetric."""
    names = ["root", "head", "hip_l", "knee_l", "hip_r", "knee_r"]
    parents = [-1, 0, 0, 2, 0, 4]
    offsets = [(0, 1, 0), (0, 0.5, 0.1), (0.3, -0.1, 0), (0.1, -0.5, 0.05), (-0.3, -0.1, 0), (-0.1, -0.5, 0.05)]
    floats = [FloatChannel(f"root.t{a}", FloatKind.TRANSLATION, a, 0, rest=offsets[0][k]) for k, a in enumerate("xyz")]
    joints = []
    for j, name in enumerate(names):
        base = len(floats)
        floats += [FloatChannel(f"{name}.r{a}", FloatKind.ANGLE, a, j) for a in "xyz"]
        joints.append(Joint(name, parents[j], offset=offsets[j], euler_order="zyx",
                            euler=(base + 2, base + 1, base), translation=(0, 1, 2) if j == 0 else (-1, -1, -1)))
    return Rig("cse", tuple(joints), tuple(floats), (), **kwargs)


def random_pose(rig: Rig, batch: int, rng: np.random.Generator) -> Pose:
    floats = rng.uniform(-1.2, 1.2, size=(batch, rig.num_floats))
    quats = Q.normalize(rng.normal(size=(batch, rig.num_quats, 4)))
    return Pose(floats, quats)


def test_tables_from_names_swap_a_pair():
    rig = with_mirror_tables(cse169_rig())
    hip_l, hip_r = rig.float_index("hip_l.ry"), rig.float_index("hip_r.ry")
    assert rig.floats[hip_l].mirror == hip_r and rig.floats[hip_r].mirror == hip_l
    assert rig.floats[hip_l].mirror_sign == -1.0
    assert rig.floats[rig.float_index("knee_l.rx")].mirror_sign == 1.0
    head = rig.float_index("head.rz")
    assert rig.floats[head].mirror == head
    assert rig.floats[rig.float_index("root.tx")].mirror_sign == -1.0
    assert rig.joint_mirror == (0, 1, 4, 5, 2, 3)

    pose = rig.rest_pose(1)
    pose.floats[0, rig.float_index("hip_l.rx")] = 0.7
    pose.floats[0, rig.float_index("hip_l.rz")] = 0.2
    out = mirror_pose(rig, pose)
    assert out.floats[0, rig.float_index("hip_r.rx")] == 0.7
    assert out.floats[0, rig.float_index("hip_r.rz")] == -0.2
    assert out.floats[0, rig.float_index("hip_l.rx")] == 0.0


def test_mirror_twice_is_identity_symmetric_frames():
    rig = with_mirror_tables(cse169_rig())
    pose = random_pose(rig, 16, np.random.default_rng(0))
    once = mirror_pose(rig, pose)
    assert not np.allclose(once.floats, pose.floats)
    twice = mirror_pose(rig, once)
    assert np.array_equal(twice.floats, pose.floats)


def test_symmetric_frames_mirror_reflects_world_positions():
    rig = cse169_rig()
    pose = random_pose(rig, 8, np.random.default_rng(1))
    pos = rig.joint_positions(pose)
    mirrored = rig.joint_positions(rig.mirror(pose))
    partner = [0, 1, 4, 5, 2, 3]
    assert np.allclose(mirrored, pos[:, partner] @ M.T)


def test_symmetric_frames_quaternions():
    joints = (Joint("spine", -1, quat=0), Joint("arm_L", 0, offset=(0.5, 0, 0), quat=1),
              Joint("arm_R", 0, offset=(-0.5, 0, 0), quat=2))
    quats = (QuatSlot("spine", 0), QuatSlot("arm_L", 1), QuatSlot("arm_R", 2))
    rig = with_mirror_tables(Rig("q", joints, (), quats))
    assert [q.mirror for q in rig.quats] == [0, 2, 1]
    pose = random_pose(rig, 5, np.random.default_rng(2))
    out = mirror_pose(rig, pose)
    w, x, y, z = np.moveaxis(pose.quats[:, 1], -1, 0)
    assert np.array_equal(out.quats[:, 2], np.stack([w, x, -y, -z], axis=-1))
    assert np.array_equal(mirror_pose(rig, out).quats, pose.quats)
    assert np.allclose(rig.joint_positions(out), rig.joint_positions(pose)[:, [0, 2, 1]] @ M.T)


def test_overrides_and_signs():
    rig = cse169_rig()
    out = with_mirror_tables(rig, {"hip_l": "knee_r", "head": None, "root.rx": "root.ry"},
                             signs={"root.rx": -1.0})
    assert out.joint_mirror[2] == 5 and out.joint_mirror[5] == 2
    assert out.floats[out.float_index("hip_l.rx")].mirror == out.float_index("knee_r.rx")
    # knee_l and hip_r lost their name partners to the override: they mirror onto themselves.
    assert out.joint_mirror[3] == 3 and out.joint_mirror[4] == 4
    rx, ry = out.float_index("root.rx"), out.float_index("root.ry")
    assert out.floats[rx].mirror == ry and out.floats[ry].mirror == rx
    assert out.floats[rx].mirror_sign == out.floats[ry].mirror_sign == -1.0
    pose = random_pose(out, 4, np.random.default_rng(3))
    assert np.array_equal(mirror_pose(out, mirror_pose(out, pose)).floats, pose.floats)


def test_table_is_cached_and_float32_kept():
    rig = with_mirror_tables(cse169_rig())
    table = mirror_table(rig)
    assert isinstance(table, MirrorTable) and mirror_table(rig) is table
    assert table.is_signed_permutation
    pose = random_pose(rig, 3, np.random.default_rng(4)).astype(np.float32)
    out = mirror_pose(rig, pose)
    assert out.floats.dtype == np.float32 and out.quats.dtype == np.float32


# -- model space (frames not symmetric) ---------------------------------------------------

def asymmetric_rig(kind: str, rng: np.random.Generator, translations: bool = True) -> tuple[Rig, list[int]]:
    """A rig whose rest *positions* are mirror-symmetric but whose joint frames are random.

    kind 'quat': one quaternion slot per joint; 'euler': xyz angles in a random order per joint.
    Returns the rig (model_space mode) and the joint partner list.
    """
    names = ["root", "spine", "arm_l", "hand_l", "arm_r", "hand_r", "leg_l", "leg_r"]
    parents = [-1, 0, 1, 2, 1, 4, 0, 0]
    partner = [0, 1, 4, 5, 2, 3, 7, 6]
    pos = np.array([[0, 1, 0], [0, 1.5, 0], [0.3, 1.6, 0.1], [0.8, 1.4, 0.2], [0, 0, 0], [0, 0, 0],
                    [0.2, 0.9, 0.0], [0, 0, 0]], dtype=float)
    for i, p in enumerate(partner):
        if p < i:
            pos[i] = M @ pos[p]
    world = Q.normalize(rng.normal(size=(len(names), 4)))    # arbitrary frames, no symmetry
    floats: list[FloatChannel] = []
    quats: list[QuatSlot] = []
    joints = []
    orders = [str(o) for o in rng.choice(Q.EULER_ORDERS, size=len(names))]
    for j, name in enumerate(names):
        par = parents[j]
        if par >= 0:
            local = Q.multiply(Q.conjugate(world[par]), world[j])
            offset = Q.rotate(Q.conjugate(world[par]), pos[j] - pos[par])
        else:
            local, offset = world[j], pos[j]
        trans = (-1, -1, -1)
        if translations or j == 0:
            base = len(floats)
            floats += [FloatChannel(f"{name}.t{a}", FloatKind.TRANSLATION, a, j, rest=float(offset[k]))
                       for k, a in enumerate("xyz")]
            trans = (base, base + 1, base + 2)
        if kind == "quat":
            quats.append(QuatSlot(name, j, rest=tuple(local)))
            joints.append(Joint(name, par, offset=tuple(offset), translation=trans, quat=len(quats) - 1))
        else:
            order = orders[j]
            rest = Q.to_euler(local, order)
            base = len(floats)
            floats += [FloatChannel(f"{name}.r{a}", FloatKind.ANGLE, a, j, rest=float(rest[k]))
                       for k, a in enumerate(order)]
            joints.append(Joint(name, par, offset=tuple(offset), translation=trans, euler_order=order,
                                euler=(base, base + 1, base + 2)))
    rig = Rig("asym", tuple(joints), tuple(floats), tuple(quats), mirror_mode=MirrorMode.MODEL_SPACE)
    return with_mirror_tables(rig), partner


def random_canonical_pose(rig: Rig, batch: int, rng: np.random.Generator) -> Pose:
    """Random poses whose Euler angles lie in to_euler's ranges (middle angle within ±π/2)."""
    floats = np.empty((batch, rig.num_floats))
    for i, ch in enumerate(rig.floats):
        if ch.kind is FloatKind.TRANSLATION:
            floats[:, i] = ch.rest + rng.uniform(-0.3, 0.3, size=batch)
        else:
            joint = rig.joints[ch.joint]
            middle = joint.euler.index(i) == 1
            floats[:, i] = rng.uniform(-1.4, 1.4, size=batch) if middle else rng.uniform(-3.0, 3.0, size=batch)
    quats = Q.normalize(rng.normal(size=(batch, rig.num_quats, 4)))
    return Pose(floats, quats)


@pytest.mark.parametrize("kind", ["quat", "euler"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_model_space_mirror_reflects_world(kind, seed):
    rng = np.random.default_rng(seed)
    rig, partner = asymmetric_rig(kind, rng)
    assert rig.joint_mirror == tuple(partner)
    table = mirror_table(rig)
    assert not table.is_signed_permutation
    # The rest pose mirrors onto itself.
    rest = rig.rest_pose(1)
    assert np.allclose(rig.forward_kinematics(rig.mirror(rest)), rig.forward_kinematics(rest), atol=1e-9)
    pose = random_canonical_pose(rig, 6, rng)
    world = rig.forward_kinematics(pose)
    mirrored = rig.forward_kinematics(rig.mirror(pose))
    # Positions reflect onto the partners'.
    assert np.allclose(mirrored[..., :3, 3], world[:, partner][..., :3, 3] @ M.T, atol=1e-9)
    # Rotations: the partner's change from rest, reflected, applied to the joint's rest frame.
    rest_world = rig.forward_kinematics(rest)[0, :, :3, :3]
    delta = world[:, partner][..., :3, :3] @ np.swapaxes(rest_world[partner], -1, -2)
    expected = M @ delta @ M @ rest_world
    assert np.allclose(mirrored[..., :3, :3], expected, atol=1e-9)


@pytest.mark.parametrize("kind", ["quat", "euler"])
def test_model_space_mirror_twice_is_identity(kind):
    rng = np.random.default_rng(7)
    rig, _ = asymmetric_rig(kind, rng)
    pose = random_canonical_pose(rig, 20, rng)
    twice = mirror_pose(rig, mirror_pose(rig, pose))
    assert np.allclose(twice.floats, pose.floats, atol=1e-8)
    if kind == "quat":
        assert np.allclose(Q.canonical(twice.quats), Q.canonical(pose.quats), atol=1e-12)


def test_model_space_with_identity_rest_frames_is_signed_permutation():
    # CMU BVH: every rest rotation is the identity, so model space needs only signs.
    rig = cse169_rig(mirror_mode=MirrorMode.MODEL_SPACE)
    table = mirror_table(rig)
    assert table.is_signed_permutation
    pose = random_pose(rig, 4, np.random.default_rng(5))
    assert np.array_equal(mirror_pose(rig, pose).floats, mirror_pose(cse169_rig(), pose).floats)


def test_model_space_translation_only_on_root():
    rng = np.random.default_rng(11)
    rig, partner = asymmetric_rig("quat", rng, translations=False)
    pose = random_canonical_pose(rig, 4, rng)
    world = rig.forward_kinematics(pose)
    mirrored = rig.forward_kinematics(rig.mirror(pose))
    assert np.allclose(mirrored[..., :3, 3], world[:, partner][..., :3, 3] @ M.T, atol=1e-9)


# -- real rigs (loaders by the formats helpers) -------------------------------------------

def _relative_positions(world: np.ndarray) -> np.ndarray:
    return world[..., :3, 3] - world[:, :1, :3, 3]


def test_wasp_walk_mirror_reflects_world_exactly():
    rig = graphrt.load_rig(shared_file("anim/wasp2.skel"))
    clip = graphrt.load_clip(shared_file("anim/wasp2_walk.anim"), rig=rig).bind(rig)
    assert rig.mirror_mode is MirrorMode.SYMMETRIC_FRAMES
    partner = list(rig.joint_mirror)
    assert rig.joint_names[partner[rig.joint_index("hip_01_l")]] == "hip_01_r"
    pose = clip.evaluate(np.linspace(clip.start, clip.end, 9))
    world = rig.forward_kinematics(pose)
    mirrored = rig.forward_kinematics(rig.mirror(pose))
    assert np.allclose(mirrored[..., :3, 3], world[:, partner][..., :3, 3] @ M.T, atol=1e-12)
    assert np.array_equal(mirror_pose(rig, mirror_pose(rig, pose)).floats, pose.floats)


def test_fox_model_space_mirror_reflects_world():
    path = shared_file("gltf/Fox.glb")
    rig = graphrt.load_rig(path)
    assert rig.mirror_mode is MirrorMode.MODEL_SPACE
    partner = list(rig.joint_mirror)
    names = rig.joint_names
    assert names[partner[names.index("b_LeftLeg01_015")]] == "b_RightLeg01_019"
    assert not mirror_table(rig).is_signed_permutation       # the Fox's joint frames are not symmetric
    clip = graphrt.load_clip(path, rig=rig).bind(rig)
    pose = clip.evaluate(np.linspace(clip.start, clip.end, 9))
    world = rig.forward_kinematics(pose)
    mirrored = rig.forward_kinematics(rig.mirror(pose))
    size = np.abs(_relative_positions(world)).max()
    err = np.abs(_relative_positions(mirrored) - _relative_positions(world)[:, partner] @ M.T).max()
    assert err < 1e-9 * size
    twice = mirror_pose(rig, mirror_pose(rig, pose))
    assert np.allclose(twice.floats, pose.floats, atol=1e-9 * size)
    assert np.allclose(Q.canonical(twice.quats), Q.canonical(pose.quats), atol=1e-12)


# -- an asymmetric rest pose (CMU BVH): the limit of model-space mirroring -------------------

CMU_WALK = "bvh/cmu_12_01_walk.bvh"


def _cmu_walk(rig=None):
    path = shared_file(CMU_WALK)
    rig = rig or graphrt.load_rig(path)
    clip = graphrt.load_clip(path, rig=rig).bind(rig)
    return rig, clip.evaluate(np.linspace(clip.start, clip.end, 25))


def test_cmu_mirror_is_exact_in_rotations_and_its_position_error_is_the_rest_asymmetry():
    """CMU skeletons are not symmetric at rest (LeftForeArm 4.92 long, RightForeArm 4.64),
    so no pose of the rig puts its joints at the reflected positions. Model-space mirroring
    is exact in world rotations (each joint's change from rest is the reflected partner's),
    and the position error is exactly the rest asymmetry of the bones along the chain,
    carried by the mirrored rotations: x'_i − M·x_p = Σ_k G'_parent(k) · (o_k − M·o_partner(k))
    (positions relative to the root, CMU's rest rotations being the identity)."""
    rig, pose = _cmu_walk()
    assert mirror_table(rig).is_signed_permutation                    # identity rest frames
    partner = np.asarray(rig.joint_mirror)
    parents = [j.parent for j in rig.joints]
    assert all(parents[partner[i]] == (partner[parents[i]] if parents[i] >= 0 else -1)
               for i in range(len(parents)))                           # a symmetric hierarchy
    world = rig.forward_kinematics(pose)
    mirrored = rig.forward_kinematics(rig.mirror(pose))
    np.testing.assert_allclose(mirrored[..., :3, :3], M @ world[:, partner][..., :3, :3] @ M, atol=1e-12)

    rel = lambda w: w[..., :3, 3] - w[:, :1, :3, 3]                   # noqa: E731
    error = rel(mirrored) - rel(world)[:, partner] @ M.T
    offsets = np.array([j.offset for j in rig.joints])
    asymmetry = offsets - offsets[partner] @ M.T                       # (J, 3), zero for a symmetric rig
    expected = np.zeros_like(error)
    for i in range(1, len(parents)):                                   # parents come first
        p = parents[i]
        carried = np.einsum("bij,j->bi", mirrored[:, p, :3, :3], asymmetry[i])
        expected[:, i] = (expected[:, p] if p > 0 else 0.0) + carried
    size = np.ptp(rel(world).reshape(-1, 3), axis=0).max()
    np.testing.assert_allclose(error, expected, atol=1e-9 * size)
    worst = np.linalg.norm(error, axis=-1).max()
    assert 0.01 * size < worst < 0.05 * size                           # about 0.49 on a 25-unit rig


def test_cmu_motion_on_a_symmetrised_skeleton_mirrors_exactly():
    """The same motion on the rig with each bone pair's offsets averaged into mirror
    images: every joint lands on its partner's reflected position."""
    import dataclasses
    rig = graphrt.load_rig(shared_file(CMU_WALK))
    partner = rig.joint_mirror
    joints = []
    for i, j in enumerate(rig.joints):
        mirrored_partner = M @ np.asarray(rig.joints[partner[i]].offset)
        offset = j.offset if j.parent < 0 else tuple((np.asarray(j.offset) + mirrored_partner) / 2)
        joints.append(dataclasses.replace(j, offset=offset))
    symmetric = dataclasses.replace(rig, joints=tuple(joints))
    _, pose = _cmu_walk(symmetric)
    world = symmetric.forward_kinematics(pose)
    mirrored = symmetric.forward_kinematics(symmetric.mirror(pose))
    rel = lambda w: w[..., :3, 3] - w[:, :1, :3, 3]                   # noqa: E731
    size = np.ptp(rel(world).reshape(-1, 3), axis=0).max()
    assert np.abs(rel(mirrored) - rel(world)[:, list(partner)] @ M.T).max() < 1e-9 * size


# -- a rest pose that is not the bind pose (iClone / Character Creator BVH) ------------------

ICLONE_RUN = "bvh/002_03.bvh"


def _face_on_bind(rig, pose):
    """`rig` with the rest values of the face's angles set to the clip's first frame: the
    file's face bones carry their bind orientation in their channels (CC_Base_FacialBone
    Zrotation 90, Xrotation 90 in every frame), so its all-zero pose has the face turned 90°."""
    import dataclasses
    names = rig.joint_names
    face = {names.index("CC_Base_FacialBone")}
    for i, j in enumerate(rig.joints):
        if j.parent in face:
            face.add(i)
    floats = tuple(dataclasses.replace(ch, rest=float(pose.floats[0, k]))
                   if ch.joint in face and ch.kind is FloatKind.ANGLE else ch
                   for k, ch in enumerate(rig.floats))
    return dataclasses.replace(rig, floats=floats)


def _position_error(rig, pose):
    rel = lambda w: w[..., :3, 3] - w[:, :1, :3, 3]                   # noqa: E731
    world = rig.forward_kinematics(pose)
    mirrored = rig.forward_kinematics(MirrorTable.build(rig).apply(pose))
    return np.linalg.norm(rel(mirrored) - rel(world)[:, list(rig.joint_mirror)] @ M.T, axis=-1)


def test_iclone_rig_pairs_every_side_joint_and_its_error_is_the_face_rest_pose():
    """002_03's 142 joints: every CC_Base_L_* pairs with its CC_Base_R_* (61 pairs), the
    20 centre joints mirror onto themselves. The mirror error is the face's: its all-zero
    pose is not symmetric (eyes 17.7 apart from their reflected partners), the body is
    (under 0.2 on a 177-unit rig); check_rest_symmetry says so."""
    from graphrt.mirror import check_rest_symmetry, rest_asymmetry
    path = shared_file(ICLONE_RUN)
    rig = graphrt.load_rig(path)
    names = rig.joint_names
    partner = list(rig.joint_mirror)
    sided = [i for i, n in enumerate(names) if "_L_" in n or "_R_" in n]
    assert len(sided) == 122
    for i in sided:
        left = "_L_" in names[i]
        assert names[partner[i]] == names[i].replace("_L_" if left else "_R_", "_R_" if left else "_L_")
    assert all(partner[i] == i for i in range(len(names)) if i not in sided)

    clip = graphrt.load_clip(path, rig=rig).bind(rig)
    pose = clip.evaluate(np.linspace(clip.start, clip.end, 12))
    error = _position_error(rig, pose).max(axis=0)
    face = {"CC_Base_FacialBone"}
    for j in rig.joints:
        if j.parent >= 0 and names[j.parent] in face:
            face.add(j.name)
    body = [i for i, n in enumerate(names) if n not in face]
    assert error[body].max() < 0.25
    assert error[names.index("CC_Base_R_Eye")] > 15.0
    asym = rest_asymmetry(rig)
    np.testing.assert_allclose(error[names.index("CC_Base_L_Eye")], asym[names.index("CC_Base_L_Eye")], rtol=1e-3)

    (warning,) = check_rest_symmetry(rig)
    assert warning.code == "mirror-rest-asymmetric" and warning.severity.value == "warning"
    assert "'CC_Base_R_Eye'" in warning.message and "below 'CC_Base_FacialBone'" in warning.message
    assert "'CC_Base_FacialBone' and below" in warning.hint and "bind values" in warning.hint


def test_iclone_face_on_its_bind_pose_mirrors_like_the_body():
    """With the face's rest angles set to its bind values (the clip's constant face
    channels) the rest pose is symmetric and every joint mirrors within 0.2."""
    from graphrt.mirror import check_rest_symmetry, rest_asymmetry
    path = shared_file(ICLONE_RUN)
    rig = graphrt.load_rig(path)
    clip = graphrt.load_clip(path, rig=rig).bind(rig)
    pose = clip.evaluate(np.linspace(clip.start, clip.end, 12))
    bound = _face_on_bind(rig, pose)
    assert rest_asymmetry(bound).max() < 0.25 < rest_asymmetry(rig).max()
    assert check_rest_symmetry(bound) == []
    assert _position_error(bound, pose).max() < 0.25
    twice = MirrorTable.build(bound).apply(MirrorTable.build(bound).apply(pose))
    np.testing.assert_allclose(bound.forward_kinematics(twice), bound.forward_kinematics(pose), atol=1e-9)


def test_check_rest_symmetry_quiet_on_cmu_and_names_unpaired_joints():
    from graphrt.mirror import check_rest_symmetry
    assert check_rest_symmetry(graphrt.load_rig(shared_file(CMU_WALK))) == []    # 1.9 % < 5 %
    rig = graphrt.load_rig(shared_file("gltf/RiggedFigure.gltf"))                # joints named nodeN
    (warning,) = check_rest_symmetry(rig)
    assert "no partner by name" in warning.hint and "overrides" in warning.hint


def test_rest_symmetry_of_a_small_rig_and_of_one_with_a_longer_shin():
    """`rest_asymmetry` is zero on a rig symmetric at rest and `check_rest_symmetry` stays
    quiet; lengthen one shin and both knees are off by the difference, and the warning
    names a knee and the hip below which the asymmetry starts (no shared data needed)."""
    import dataclasses
    from graphrt.mirror import check_rest_symmetry, rest_asymmetry
    rig = cse169_rig()
    assert np.allclose(rest_asymmetry(rig), 0.0, atol=1e-12)
    assert check_rest_symmetry(rig) == []
    joints = list(rig.joints)
    k = [j.name for j in joints].index("knee_r")
    joints[k] = dataclasses.replace(joints[k], offset=(-0.1, -0.9, 0.05))
    longer = dataclasses.replace(rig, joints=tuple(joints))
    asym = rest_asymmetry(longer)
    names = [j.name for j in longer.joints]
    assert asym[names.index("knee_l")] == pytest.approx(0.4) and asym[names.index("knee_r")] == pytest.approx(0.4)
    assert np.allclose(np.delete(asym, [names.index("knee_l"), names.index("knee_r")]), 0.0, atol=1e-12)
    (warning,) = check_rest_symmetry(longer)
    assert warning.code == "mirror-rest-asymmetric"
    assert "'knee_" in warning.message and "below 'hip_" in warning.message, warning.message
    assert check_rest_symmetry(longer, tolerance=0.5) == []     # within a looser tolerance
