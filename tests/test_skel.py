"""CSE169 .skel reader: joint counts, layout, limits, rest pose, quirks of the real files,
and line-numbered errors."""
from __future__ import annotations

import random

import numpy as np
import pytest

import graphrt
from conftest import shared_file
from graphrt.diagnostics import FormatError
from graphrt.formats.skel import parse_skel
from graphrt.rig import FloatKind

SKELS = {"anim/wasp.skel": 23, "anim/wasp2.skel": 23, "anim/dragon.skel": 81, "anim/test.skel": 6,
         "anim/tube.skel": 2}


@pytest.mark.parametrize("name, joints", SKELS.items())
def test_every_skel_loads_with_its_joint_count(name, joints):
    path = shared_file(name)
    rig = graphrt.load_rig(path)
    assert len(rig.joints) == joints
    assert rig.num_floats == 3 + 3 * joints and rig.num_quats == 0
    assert rig.source == str(path)
    assert len(set(rig.float_names)) == rig.num_floats          # names are unique
    text = open(path, newline="").read()
    assert text.count("balljoint") == joints                    # every block became a joint


def test_layout_root_translation_then_angles_in_file_order():
    rig = graphrt.load_rig(shared_file("anim/test.skel"))
    assert rig.joint_names == ["root", "head", "hip_l", "knee_l", "hip_r", "knee_r"]
    assert rig.float_names[:6] == ["root.tx", "root.ty", "root.tz", "root.rx", "root.ry", "root.rz"]
    assert rig.float_names[-3:] == ["knee_r.rx", "knee_r.ry", "knee_r.rz"]
    kinds = [f.kind for f in rig.floats]
    assert kinds[:3] == [FloatKind.TRANSLATION] * 3 and set(kinds[3:]) == {FloatKind.ANGLE}
    assert [j.parent for j in rig.joints] == [-1, 0, 0, 2, 0, 4]
    for i, j in enumerate(rig.joints):
        assert j.euler_order == "zyx"
        assert [rig.floats[k].name for k in j.euler] == [f"{j.name}.rz", f"{j.name}.ry", f"{j.name}.rx"]
        assert all(rig.floats[k].joint == i for k in j.euler)
    assert rig.joints[0].translation == (0, 1, 2)
    assert all(j.translation == (-1, -1, -1) for j in rig.joints[1:])


def test_test_skel_limits_and_out_of_limit_pose():
    rig = graphrt.load_rig(shared_file("anim/test.skel"))
    knee = {f.name[-2:]: f for f in rig.floats if f.name.startswith("knee_r.")}
    assert (knee["rx"].min, knee["rx"].max) == (-2.0, 0.0)
    assert (knee["ry"].min, knee["ry"].max) == (0.0, 0.0)
    assert (knee["rz"].min, knee["rz"].max) == (0.0, 0.0)
    assert (knee["rx"].rest, knee["ry"].rest, knee["rz"].rest) == (-3.0, 1.0, 2.0)   # kept as given
    others = [f for f in rig.floats if not f.name.startswith("knee_r.")]
    assert all(f.min is None and f.max is None for f in others)
    assert rig.rest_pose().floats[0, 3:6].tolist() == [0.0, 0.1, 0.0]       # root pose 0 0.1 0
    assert rig.joints[3].offset == (0.0, -0.3, 0.0)
    assert rig.joints[0].boxmin == (-0.2, -0.3, -0.15) and rig.joints[0].boxmax == (0.2, 0.3, 0.15)
    if hasattr(rig, "clamp"):
        clamped = rig.clamp(rig.rest_pose()).floats[0]
        np.testing.assert_array_equal(clamped[-3:], [-2.0, 0.0, 0.0])


def test_root_translation_rest_is_the_root_offset():
    rig = graphrt.load_rig(shared_file("anim/tube.skel"))        # no final newline
    assert [f.rest for f in rig.floats[:3]] == [0.0, 0.5, 0.0]
    assert rig.joints[1].name == "elbow" and rig.floats[-1].rest == 1.0


def test_dragon_crlf_lone_cr_limits_and_repeated_names():
    rig = graphrt.load_rig(shared_file("anim/dragon.skel"))
    assert rig.joints[0].name == "body_1"
    depth = [0] * len(rig.joints)
    for i, j in enumerate(rig.joints):
        depth[i] = depth[j.parent] + 1 if j.parent >= 0 else 1
    assert max(depth) == 13
    shoulder = rig.joints[1]
    assert shoulder.name == "shoulder_right_1" and shoulder.offset == (-2.0, -0.5, 1.0)
    f = {c.name: c for c in rig.floats}
    assert (f["shoulder_right_1.ry"].min, f["shoulder_right_1.ry"].max) == (-1.15, 0.9)
    assert f["shoulder_right_1.rz"].rest == 0.06
    # dragon.skel reuses knuckle names: later ones get ~2, ~3
    assert "knuckle_1_2_right_1~2.rx" in f and "knuckle_1_2_right_1~3.rx" in f


def test_wasp_and_wasp2_share_offsets_and_poses():
    a = graphrt.load_rig(shared_file("anim/wasp.skel"))
    b = graphrt.load_rig(shared_file("anim/wasp2.skel"))
    assert [j.offset for j in a.joints] == [j.offset for j in b.joints]
    np.testing.assert_array_equal(a.rest_pose().floats, b.rest_pose().floats)
    assert a.joints[7].name == "hip_01_r" and b.joints[7].name == "hip_03_r"
    assert b.joints[7].boxmin is None and a.joints[7].boxmin is not None


def test_mirror_partners_from_names():
    rig = graphrt.load_rig(shared_file("anim/test.skel"))
    f = rig.float_names
    assert f[rig.floats[rig.float_index("hip_l.ry")].mirror] == "hip_r.ry"
    assert f[rig.floats[rig.float_index("head.rx")].mirror] == "head.rx"


def test_scale_option():
    rig = graphrt.load_rig(shared_file("anim/test.skel"), scale=100.0)
    assert rig.joints[2].offset == pytest.approx((-10.0, -30.0, 0.0))
    assert rig.joints[0].boxmin == pytest.approx((-20.0, -30.0, -15.0))


def test_forward_kinematics_of_the_rest_pose():
    rig = graphrt.load_rig(shared_file("anim/tube.skel"))
    world = rig.forward_kinematics(rig.rest_pose())
    # shoulder at its offset (0, 0.5, 0), unrotated; elbow rotated 1 rad about z at (0, 0, 0)
    np.testing.assert_allclose(world[0, 0, :3, 3], [0.0, 0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(world[0, 1, :3, 3], [0.0, 0.0, 0.0], atol=1e-12)
    c, s = np.cos(1.0), np.sin(1.0)
    np.testing.assert_allclose(world[0, 1, :3, :3], [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-12)


def test_euler_order_is_x_then_y_then_z():
    rig = graphrt.load_rig(shared_file("anim/tube.skel"))
    pose = rig.rest_pose()
    pose.floats[0, 6:9] = [0.3, 0.5, 0.7]                       # elbow rx ry rz
    world = rig.forward_kinematics(pose)[0, 1, :3, :3]
    rx = np.array([[1, 0, 0], [0, np.cos(0.3), -np.sin(0.3)], [0, np.sin(0.3), np.cos(0.3)]])
    ry = np.array([[np.cos(0.5), 0, np.sin(0.5)], [0, 1, 0], [-np.sin(0.5), 0, np.cos(0.5)]])
    rz = np.array([[np.cos(0.7), -np.sin(0.7), 0], [np.sin(0.7), np.cos(0.7), 0], [0, 0, 1]])
    np.testing.assert_allclose(world, rz @ ry @ rx, atol=1e-12)


# -- errors ------------------------------------------------------------------------------
GOOD = "balljoint root {\n  offset 0 1 0\n  balljoint child {\n    offset 0 -1 0\n  }\n}\n"


def _error(text: str):
    with pytest.raises(FormatError) as err:
        parse_skel(text, "bad.skel")
    return err.value.errors[0]


def test_good_synthetic():
    assert [j.name for j in parse_skel(GOOD)] == ["root", "child"]


@pytest.mark.parametrize("text, code, line, col", [
    (GOOD.replace("offset 0 1 0", "offset 0 one 0"), "skel-number", 2, 12),
    (GOOD.replace("offset 0 1 0", "offset 0 1"), "skel-number", 3, 3),
    (GOOD.replace("offset 0 1 0", "offset 0 nan 0"), "skel-number", 2, 12),
    (GOOD.replace("offset 0 1 0", "ofset 0 1 0"), "skel-syntax", 2, 3),
    (GOOD.replace("offset 0 1 0", "offset 0 1 0 offset 1 1 1"), "skel-duplicate", 2, 16),
    (GOOD.replace("offset 0 1 0", "rotxlimit 1 -1"), "skel-limit", 2, 3),
    (GOOD + "balljoint other { }\n", "skel-syntax", 7, 1),
    (GOOD + "}\n", "skel-syntax", 7, 1),
    (GOOD[:-3], "skel-truncated", 5, 4),
    ("", "skel-empty", 1, 1),
    ("joint root { }", "skel-syntax", 1, 1),
    ("balljoint { }", "skel-syntax", 1, 11),
])
def test_bad_skel_files(text, code, line, col):
    d = _error(text)
    assert (d.code, d.line, d.column) == (code, line, col), d.format()


def test_deep_nesting_is_no_recursion_limit():
    depth = 3000
    joints = parse_skel("".join(f"balljoint j{i} {{ " for i in range(depth)) + "}" * depth)
    assert len(joints) == depth and joints[-1].parent == depth - 2 and joints[-1].name == f"j{depth - 1}"


@pytest.mark.parametrize("name", list(SKELS))
def test_truncated_real_skels_are_format_errors(name):
    text = open(shared_file(name), newline="").read()
    end = text.rindex("}")
    rng = random.Random(name)
    for cut in sorted(rng.sample(range(end), min(60, end))) + [end]:
        with pytest.raises(FormatError) as err:
            parse_skel(text[:cut], name)
        assert err.value.errors[0].code.startswith("skel-")
