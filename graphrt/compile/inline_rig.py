"""Build a `Rig` from an inline rig mapping of a graph document (`RigSpec`).

Layout rules (the pose order users see in `rig.float_names`):
- joints in document order (parents first); each joint's float channels in the order
  its `channels` lists them, named ``JOINT.tx`` … ``JOINT.sz``; a ``quat`` channel makes
  a quaternion slot named by the joint;
- translation floats rest at the joint's offset, angles at 0, scales at 1, unless the
  joint's `rest:` gives a value; `limits:` become the floats' min/max;
- `floats:` entries that name an existing channel override its properties (only the
  keys written); other entries are extra floats appended after the joint channels;
- mirror partners come from names (``_l``/``_r`` …, see `graphrt.mirror`), the
  `mirror.patterns`, then `mirror.pairs` and each float's `mirror:`; signs from the
  reflection rule, then `mirror.signs` and each float's `mirror_sign:`.

Problems are returned as (code, message, path-suffix) triples, path relative to the
rig mapping, so the validator can point at the exact key.
"""
from __future__ import annotations

import dataclasses
from typing import Iterable

from ..document import models as m
from ..rig import FloatChannel, FloatKind, Joint, MirrorMode, QuatSlot, Rig

_KIND = {"t": FloatKind.TRANSLATION, "r": FloatKind.ANGLE, "s": FloatKind.SCALE}

Problem = tuple[str, str, tuple]


def build_inline_rig(spec: m.RigSpec, default_name: str) -> tuple[Rig, list[Problem]]:
    """The rig described by `spec`, and the problems found (unknown parents, channels,
    partners). Always returns a usable rig: bad entries are skipped."""
    problems: list[Problem] = []
    joint_index: dict[str, int] = {}
    joints: list[Joint] = []
    floats: list[FloatChannel] = []
    quats: list[QuatSlot] = []
    for jname, js in spec.joints.items():
        index = len(joints)
        parent = -1
        if js.parent is not None:
            if js.parent in joint_index:
                parent = joint_index[js.parent]
            else:
                later = js.parent in spec.joints
                problems.append(("unknown-joint",
                                 f"joint '{jname}' has parent '{js.parent}', "
                                 + ("which is declared after it (parents come first)" if later
                                    else "which is not a joint of the rig"),
                                 ("joints", jname, "parent")))
        elif index > 0:
            pass  # a second root is allowed (several hierarchies)
        joint_index[jname] = index
        offset = tuple(float(v) for v in js.offset)
        translation = [-1, -1, -1]
        scale = [-1, -1, -1]
        euler: dict[str, int] = {}
        quat = -1
        for ch in js.channels:
            if ch == "quat":
                rest = tuple(js.rest_rotation) if js.rest_rotation else (1.0, 0.0, 0.0, 0.0)
                quat = len(quats)
                quats.append(QuatSlot(jname, index, rest=rest))
                continue
            kind, axis = _KIND[ch[0]], ch[1]
            default = {"t": offset["xyz".index(axis)], "r": 0.0, "s": 1.0}[ch[0]]
            lo, hi = (js.limits.get(ch) or (None, None))
            fi = len(floats)
            floats.append(FloatChannel(f"{jname}.{ch}", kind, axis, index, rest=float(js.rest.get(ch, default)),
                                       min=lo, max=hi))
            if ch[0] == "t":
                translation["xyz".index(axis)] = fi
            elif ch[0] == "s":
                scale["xyz".index(axis)] = fi
            else:
                euler[axis] = fi
        for key, what in ((js.rest, "rest"), (js.limits, "limits")):
            for ch in key:
                if ch not in js.channels:
                    problems.append(("unknown-channel",
                                     f"joint '{jname}' has no channel '{ch}' (its channels: "
                                     f"{', '.join(js.channels) or 'none'})", ("joints", jname, what, ch)))
        rest_rotation = tuple(js.rest_rotation) if js.rest_rotation else (1.0, 0.0, 0.0, 0.0)
        joints.append(Joint(jname, parent, offset, rest_rotation=rest_rotation,  # type: ignore[arg-type]
                            euler_order=js.euler_order, translation=tuple(translation),  # type: ignore[arg-type]
                            euler=tuple(euler[a] for a in js.euler_order if a in euler), quat=quat,
                            scale=tuple(scale)))  # type: ignore[arg-type]

    overrides: dict[str, str | None] = {}
    signs: dict[str, float] = {}
    names = {f.name: i for i, f in enumerate(floats)}
    for fname, fs in spec.floats.items():
        given = fs.model_fields_set
        joint = -1
        if fs.joint is not None:
            if fs.joint in joint_index:
                joint = joint_index[fs.joint]
            else:
                problems.append(("unknown-joint", f"float '{fname}' names joint '{fs.joint}', which is not a joint "
                                 "of the rig", ("floats", fname, "joint")))
        if fname in names:
            i = names[fname]
            changes = {k: getattr(fs, k) for k in ("rest", "min", "max") if k in given}
            if "kind" in given:
                changes["kind"] = FloatKind(fs.kind)
            if "axis" in given:
                changes["axis"] = fs.axis
            floats[i] = dataclasses.replace(floats[i], **changes)
        else:
            names[fname] = len(floats)
            floats.append(FloatChannel(fname, FloatKind(fs.kind), fs.axis, joint, rest=fs.rest,
                                       min=fs.min, max=fs.max))
        if fs.mirror is not None:
            overrides[fname] = fs.mirror
        if fs.mirror_sign is not None:
            signs[fname] = float(fs.mirror_sign)
    for fname, fs in spec.floats.items():
        if fs.mirror is not None and fs.mirror not in names:
            problems.append(("unknown-channel", f"float '{fname}' mirrors onto '{fs.mirror}', which is not a "
                             "channel of the rig", ("floats", fname, "mirror")))

    mode = MirrorMode.SYMMETRIC_FRAMES
    plane = "x"
    if spec.mirror is not None:
        ms = spec.mirror
        if ms.mode is not None:
            mode = MirrorMode(ms.mode)
        plane = ms.plane
        known = set(joint_index) | set(names) | {q.name for q in quats}
        for jname in joint_index:
            for a, b in ms.patterns:
                if a and a in jname:
                    other = jname.replace(a, b, 1)
                    if other != jname and other in joint_index and jname not in overrides:
                        overrides.setdefault(jname, other)
                        break
        for a, b in ms.pairs.items():
            for n in (a, b):
                if n not in known:
                    problems.append(("unknown-channel", f"mirror pair names '{n}', which is neither a joint nor a "
                                     "channel of the rig", ("mirror", "pairs", a)))
            overrides[a] = b
        for n, sgn in ms.signs.items():
            if n not in names:
                problems.append(("unknown-channel", f"mirror sign for '{n}', which is not a float channel of the rig",
                                 ("mirror", "signs", n)))
            signs[n] = float(sgn)

    rig = Rig(spec.name or default_name, tuple(joints), tuple(floats), tuple(quats),
              masks={k: tuple(v) for k, v in spec.masks.items()}, mirror_mode=mode, mirror_plane=plane,
              source=None)
    rig = _with_mirror(rig, overrides, signs)
    return rig, problems


def _with_mirror(rig: Rig, overrides: dict, signs: dict) -> Rig:
    try:
        from ..mirror import with_mirror_tables
    except ImportError:  # pragma: no cover - a partial build without graphrt.mirror
        return rig
    return with_mirror_tables(rig, overrides, signs=signs)


def channel_names(rig: Rig) -> Iterable[str]:
    return list(rig.float_names) + list(rig.quat_names)
