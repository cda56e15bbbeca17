"""CSE169 `.skel` skeletons → `Rig`.

A `.skel` file is one `balljoint NAME { ... }` hierarchy; a joint's block holds any of

    offset X Y Z          translation from the parent joint (rest offset)
    boxmin X Y Z          drawing box (kept on the Joint, not used by the pose)
    boxmax X Y Z
    rotxlimit MIN MAX     limits of the x / y / z angle (radians)
    rotylimit MIN MAX
    rotzlimit MIN MAX
    pose X Y Z            the rest angles (radians)
    balljoint CHILD { ... }

The rig's floats, in this order (CSE169 project 3's channel order, so an `.anim` maps
onto them one to one):

- ``ROOT.tx ROOT.ty ROOT.tz`` (kind translation, rest = the root's offset), where ROOT is
  the root joint's name;
- for every joint in file (depth-first) order ``J.rx J.ry J.rz`` (kind angle, rest = its
  `pose` value, min/max from its `rot?limit`, None when the file gives none).

Every joint has ``euler_order = "zyx"``: its local matrix is T(offset)·Rz·Ry·Rx, it
rotates about x, then y, then z, then translates by its offset; ``Joint.euler`` lists
the float indices in that order (rz, ry, rx). There are no quaternion slots. A `pose`
outside the limits is kept as given (test.skel does this): clamping is the `clamp`
node's job. A joint name used before (dragon.skel repeats its knuckle names) gets the
suffix ``~2``, ``~3``, … in order of appearance, so that channel names stay unique.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

from ..mirror import with_mirror_tables
from ..rig import FloatChannel, FloatKind, Joint, Rig
from .tokens import TokenReader, read_text

__all__ = ["load_rig", "parse_skel", "describe", "SkelJoint"]

_VECTOR_FIELDS = ("offset", "boxmin", "boxmax", "pose")
_LIMIT_FIELDS = {"rotxlimit": 0, "rotylimit": 1, "rotzlimit": 2}
_FIELDS = _VECTOR_FIELDS + tuple(_LIMIT_FIELDS)


@dataclass
class SkelJoint:
    """One `balljoint` block as read from the file (before it becomes a `Joint`)."""

    name: str
    parent: int
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    boxmin: tuple[float, float, float] | None = None
    boxmax: tuple[float, float, float] | None = None
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    limits: list[tuple[float, float] | None] = field(default_factory=lambda: [None, None, None])
    line: int = 0


def parse_skel(text: str, file: str | None = None) -> list[SkelJoint]:
    """The joints of a `.skel` text in file (depth-first) order; raises FormatError."""
    reader = TokenReader(text, file, "skel")
    if reader.at_end():
        raise reader.error("the file has no 'balljoint'", code="skel-empty")
    joints: list[SkelJoint] = []
    first = reader.word("'balljoint'")
    if first != "balljoint":
        raise reader.error(f"expected 'balljoint', found '{first}'", index=reader.pos - 1)
    _read_hierarchy(reader, joints)
    if not reader.at_end() and reader.peek() == "balljoint":
        raise reader.error("a second root joint: a .skel file holds one hierarchy",
                           hint="put every joint inside the first balljoint's braces")
    reader.finish(f"the root joint '{joints[0].name}'")
    return joints


def _read_hierarchy(reader: TokenReader, joints: list[SkelJoint]) -> None:
    """The root joint's block and everything inside it (after the first 'balljoint').

    Iterative, with an explicit stack of open joints, so that deep nesting is no
    recursion limit."""
    names: set[str] = set()
    open_joints: list[tuple[int, set[str]]] = []       # (joint index, fields seen)
    _open_joint(reader, joints, names, open_joints, parent=-1)
    while open_joints:
        me, seen = open_joints[-1]
        joint = joints[me]
        index = reader.pos
        token = reader.next(f"a field or '}}' closing joint '{joint.name}'")
        if token == "}":
            open_joints.pop()
        elif token == "balljoint":
            _open_joint(reader, joints, names, open_joints, parent=me)
        elif token not in _FIELDS:
            raise reader.error(f"unknown field '{token}' in joint '{joint.name}'", index=index,
                               hint="expected one of " + ", ".join(_FIELDS + ("balljoint", "}")))
        elif token in seen:
            raise reader.error(f"'{token}' given twice in joint '{joint.name}'", code="skel-duplicate",
                               index=index)
        else:
            seen.add(token)
            _read_field(reader, joint, token, index)


def _open_joint(reader: TokenReader, joints: list[SkelJoint], names: set[str],
                open_joints: list[tuple[int, set[str]]], parent: int) -> None:
    name_index = reader.pos
    name = _unique_name(reader.word("a joint name after 'balljoint'"), names)
    names.add(name)
    joints.append(SkelJoint(name=name, parent=parent, line=reader.location(name_index)[0]))
    reader.expect("{", f"after 'balljoint {name}'")
    open_joints.append((len(joints) - 1, set()))


def _read_field(reader: TokenReader, joint: SkelJoint, field_name: str, index: int) -> None:
    if field_name in _LIMIT_FIELDS:
        lo = reader.number(f"the minimum of '{field_name}' in joint '{joint.name}'")
        hi = reader.number(f"the maximum of '{field_name}' in joint '{joint.name}'")
        if lo > hi:
            raise reader.error(f"'{field_name}' in joint '{joint.name}' has minimum {lo} > maximum {hi}",
                               code="skel-limit", index=index)
        joint.limits[_LIMIT_FIELDS[field_name]] = (lo, hi)
    else:
        xyz = tuple(reader.numbers(3, f"a value of '{field_name}' in joint '{joint.name}' (3 numbers)"))
        setattr(joint, field_name, xyz)


def _unique_name(name: str, taken: set[str]) -> str:
    """`name`, or `name~2`, `name~3`, … when earlier joints already use it (dragon.skel
    repeats knuckle names: channel names must be unique)."""
    if name not in taken:
        return name
    k = 2
    while f"{name}~{k}" in taken:
        k += 1
    return f"{name}~{k}"


def build_rig(joints: list[SkelJoint], name: str, source: str | None, scale: float = 1.0) -> Rig:
    """The `Rig` of parsed `.skel` joints (see the module docstring for the layout)."""
    root = joints[0]
    floats: list[FloatChannel] = [
        FloatChannel(f"{root.name}.t{axis}", FloatKind.TRANSLATION, axis=axis, joint=0,
                     rest=root.offset[i] * scale)
        for i, axis in enumerate("xyz")
    ]
    rig_joints: list[Joint] = []
    for j_index, j in enumerate(joints):
        first = len(floats)
        for i, axis in enumerate("xyz"):
            limit = j.limits[i]
            floats.append(FloatChannel(f"{j.name}.r{axis}", FloatKind.ANGLE, axis=axis, joint=j_index,
                                       rest=j.pose[i], min=limit[0] if limit else None,
                                       max=limit[1] if limit else None))
        rig_joints.append(Joint(
            name=j.name, parent=j.parent,
            offset=_scaled(j.offset, scale),
            euler_order="zyx",
            translation=(0, 1, 2) if j_index == 0 else (-1, -1, -1),
            euler=(first + 2, first + 1, first),          # rz, ry, rx: the factors of Rz·Ry·Rx
            boxmin=_scaled(j.boxmin, scale) if j.boxmin else None,
            boxmax=_scaled(j.boxmax, scale) if j.boxmax else None,
        ))
    rig = Rig(name=name, joints=tuple(rig_joints), floats=tuple(floats), quats=(), source=source)
    return with_mirror_tables(rig)   # partners and signs from joint names (graphrt.mirror)


def _scaled(v: tuple[float, float, float], scale: float) -> tuple[float, float, float]:
    return (v[0] * scale, v[1] * scale, v[2] * scale)


def load_rig(path: str | os.PathLike, *, scale: float = 1.0, name: str | None = None) -> Rig:
    """Read a `.skel` file into a `Rig`.

    `scale` multiplies offsets and boxes (unit conversion); `name` defaults to the
    file's stem. Raises `FormatError` (codes ``skel-*``) on a bad file.
    """
    file = str(path)
    joints = parse_skel(read_text(path, "skel"), file)
    return build_rig(joints, name or Path(path).stem, file, scale)


def describe(path: str | os.PathLike) -> str:
    """A readable summary of a `.skel` file for `graphrt inspect`."""
    file = str(path)
    joints = parse_skel(read_text(path, "skel"), file)
    depth = [0] * len(joints)
    for i, j in enumerate(joints):
        if j.parent >= 0:
            depth[i] = depth[j.parent] + 1
    limited = sum(1 for j in joints if any(j.limits))
    lines = [
        f"{file}: CSE169 skeleton",
        f"  joints: {len(joints)} (root '{joints[0].name}', depth {max(depth) + 1})",
        f"  floats: {3 + 3 * len(joints)} ({joints[0].name}.tx/ty/tz, then rx ry rz per joint)",
        f"  joints with rotation limits: {limited}",
        "  hierarchy (offset | pose | limits):",
    ]
    for i, j in enumerate(joints):
        limits = " ".join(f"{a}[{lim[0]:g},{lim[1]:g}]" for a, lim in zip("xyz", j.limits) if lim)
        pose = " ".join(f"{v:g}" for v in j.pose)
        offset = " ".join(f"{v:g}" for v in j.offset)
        lines.append(f"    {'  ' * depth[i]}{j.name}  ({offset}) | ({pose})" + (f" | {limits}" if limits else ""))
    return "\n".join(lines)
