"""Mask resolution: names, joint and channel globs, descendants, exclusions, errors."""
from __future__ import annotations

import numpy as np
import pytest

from graphrt.diagnostics import GraphError
from graphrt.masks import check_mask, resolve_mask, unmatched_patterns
from graphrt.rig import FloatChannel, FloatKind, Joint, QuatSlot, Rig


def humanoid() -> Rig:
    """hips (translation + quat) → spine → chest → {neck → head, arm_l → hand_l, arm_r → hand_r};
    hips → leg_l, leg_r. Euler floats on the arms, quats elsewhere, plus one scalar."""
    names = ["hips", "spine", "chest", "neck", "head", "arm_l", "hand_l", "arm_r", "hand_r", "leg_l", "leg_r"]
    parents = [-1, 0, 1, 2, 3, 2, 5, 2, 7, 0, 0]
    floats = [FloatChannel(f"hips.t{a}", FloatKind.TRANSLATION, a, 0) for a in "xyz"]
    quats = []
    joints = []
    for j, name in enumerate(names):
        if name.startswith("arm"):
            base = len(floats)
            floats += [FloatChannel(f"{name}.r{a}", FloatKind.ANGLE, a, j) for a in "zyx"]
            joints.append(Joint(name, parents[j], euler=(base, base + 1, base + 2),
                                translation=(-1, -1, -1)))
        else:
            quats.append(QuatSlot(name, j))
            joints.append(Joint(name, parents[j], quat=len(quats) - 1,
                                translation=(0, 1, 2) if j == 0 else (-1, -1, -1)))
    floats.append(FloatChannel("blink", FloatKind.SCALAR))
    masks = {"upper": ("spine/**",), "left": ("*_l",), "no_left": ("*", "!*_l")}
    return Rig("h", tuple(joints), tuple(floats), tuple(quats), masks=masks)


def names(rig: Rig, mask) -> tuple[list[str], list[str]]:
    return [rig.float_names[i] for i in mask.floats], [rig.quat_names[i] for i in mask.quats]


def test_joint_glob_selects_all_channels():
    rig = humanoid()
    m = resolve_mask(rig, ["*_l"])
    f, q = names(rig, m)
    assert f == ["arm_l.rz", "arm_l.ry", "arm_l.rx"]
    assert q == ["hand_l", "leg_l"]
    assert m.floats.dtype == np.intp and np.all(np.diff(m.floats) > 0)
    assert rig.joint_names[m.joints[0]] == "arm_l"


def test_channel_globs():
    rig = humanoid()
    f, q = names(rig, resolve_mask(rig, ["*.rx", "hips.t?"]))
    assert f == ["hips.tx", "hips.ty", "hips.tz", "arm_l.rx", "arm_r.rx"]
    assert q == []
    f, q = names(rig, resolve_mask(rig, ["blink"]))
    assert f == ["blink"] and q == []


def test_descendants():
    rig = humanoid()
    m = resolve_mask(rig, "upper")
    f, q = names(rig, m)
    assert q == ["spine", "chest", "neck", "head", "hand_l", "hand_r"]
    assert f == ["arm_l.rz", "arm_l.ry", "arm_l.rx", "arm_r.rz", "arm_r.ry", "arm_r.rx"]
    assert "hips" not in q
    # Without /** only the joint itself.
    assert names(rig, resolve_mask(rig, ["spine"]))[1] == ["spine"]


def test_exclusion_and_named_mask():
    rig = humanoid()
    f, q = names(rig, resolve_mask(rig, "no_left"))
    assert "leg_l" not in q and "hand_l" not in q and "leg_r" in q
    assert all(not n.startswith("arm_l") for n in f) and "blink" in f
    assert resolve_mask(rig, "left").quats.tolist() == resolve_mask(rig, ["*_l"]).quats.tolist()


def test_boolean_views_and_cache():
    rig = humanoid()
    m = resolve_mask(rig, ["head"])
    assert m.quat_selected.sum() == 1 and m.quat_selected[rig.quat_index("head")]
    assert not m.float_selected.any()
    assert resolve_mask(rig, ["head"]) is m
    assert rig.resolve_mask(["head"]) is m


def test_unknown_mask_is_a_diagnostic():
    rig = humanoid()
    with pytest.raises(GraphError) as err:
        resolve_mask(rig, "uper")
    d = err.value.errors[0]
    assert d.code == "unknown-mask" and "upper" in d.hint
    assert [x.code for x in check_mask(rig, "uper")] == ["unknown-mask"]


def test_empty_mask_is_a_diagnostic():
    rig = humanoid()
    with pytest.raises(GraphError) as err:
        resolve_mask(rig, ["spnie*"])
    assert err.value.errors[0].code == "mask-empty"
    assert [x.code for x in check_mask(rig, ["spnie*"])] == ["mask-empty"]
    assert check_mask(rig, ["spine*"]) == []
    assert unmatched_patterns(rig, ["spine*", "hnad_*"]) == ["hnad_*"]
