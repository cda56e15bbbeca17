"""BVH (Biovision Hierarchy) motion capture: a `Rig` from HIERARCHY, a sampled `Clip`
from MOTION.

Mapping (see docs/poses-rigs-clips.md, "BVH and glTF"):
- every ROOT/JOINT becomes a joint with its OFFSET (times `scale`) as offset;
- its CHANNELS become floats named ``J.tx|ty|tz`` (Xposition…, kind translation; they
  *replace* the offset, rest value = the offset) and ``J.rx|ry|rz`` (Xrotation…, kind
  angle, radians, rest 0), in file order, so a MOTION line maps onto the floats one to
  one; ``euler_order`` is the rotation channels' order as listed, lowercased (BVH
  composes ``Zrotation Xrotation Yrotation`` as ``Rz·Rx·Ry``, which is the rig's "zxy");
- an ``End Site`` becomes a leaf joint ``<parent>_end`` with its offset and no channels,
  so forward kinematics gives the bone tips for drawing;
- ``quaternions=True`` replaces each joint's rotation channels by one quaternion slot
  named by the joint (rest identity); translations stay floats;
- MOTION: frame i at ``i · frame_time``; duration ``(frames − 1) · frame_time``;
  ``wrap = "cycle"``; one LINEAR track per channel (or per quaternion slot). Angle keys
  are unwrapped at load (consecutive frames never differ by more than π), so linear
  interpolation between frames takes the short way across ±π; values therefore equal
  the file's numbers modulo 2π.

`scale` multiplies offsets and translations. CMU conversions (cgspeed) use
"inches / 0.45" units: ``scale = 0.056444`` gives metres; files in centimetres (iClone /
Character Creator exports) take ``scale = 0.01``.

Mirroring is model-space across the x = 0 plane (BVH joint frames are not mirror
symmetric); `describe` reports the partners and warns when the rest pose is not
symmetric (`graphrt.mirror.check_rest_symmetry`). Errors are `FormatError`s with the
file and line: ``bvh-syntax`` (structure, unknown keyword or channel), ``bvh-count``
(channel or frame counts), ``bvh-number`` (a non-numeric, NaN or infinite value),
``bvh-option`` (an unknown loader option), ``bvh-io`` (unreadable file).
"""
from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from pathlib import Path
import numpy as np

from ..clip import Clip, FloatTrack, Interpolation, QuatTrack
from ..diagnostics import FormatError, format_error
from ..rig import FloatChannel, FloatKind, Joint, MirrorMode, QuatSlot, Rig

__all__ = ["load_rig", "load_clip", "describe", "read", "BvhFile", "BvhJoint", "CMU_SCALE"]

CMU_SCALE = 0.056444
"""Metres per unit of the CMU BVH conversions (inches / 0.45 · 0.0254)."""

_CHANNELS = {
    "xposition": ("t", "x"), "yposition": ("t", "y"), "zposition": ("t", "z"),
    "xrotation": ("r", "x"), "yrotation": ("r", "y"), "zrotation": ("r", "z"),
}
_OPTIONS = ("scale", "quaternions", "animation")


# ---------------------------------------------------------------------------------------
# Parsed file
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BvhJoint:
    """One ROOT/JOINT (or End Site, `end_site=True`) as written in the file."""

    name: str
    parent: int
    offset: tuple[float, float, float]
    channels: tuple[str, ...]        # lowercased channel names in file order
    first_channel: int               # column of its first channel in a MOTION line
    end_site: bool = False
    line: int = 0

    @property
    def rotation_order(self) -> str:
        """Axes of the rotation channels in file order, e.g. "zxy"."""
        return "".join(_CHANNELS[c][1] for c in self.channels if _CHANNELS[c][0] == "r")


@dataclass(frozen=True, eq=False)
class BvhFile:
    """A parsed BVH file: joints in file order, `motion` (frames, channels) as written
    (degrees, file units), `frame_time` in seconds. `motion` is None when only the
    hierarchy was read."""

    path: str
    joints: tuple[BvhJoint, ...]
    num_channels: int
    frame_time: float
    motion: np.ndarray | None

    @property
    def num_frames(self) -> int:
        return 0 if self.motion is None else int(self.motion.shape[0])

    @property
    def duration(self) -> float:
        return max(self.num_frames - 1, 0) * self.frame_time


class _Lines:
    """Tokens of the text with 1-based line and column numbers (CR, LF, CRLF all end a line)."""

    def __init__(self, path: str, text: str):
        self.path = path
        self.lines = text.splitlines()
        self.row = 0                   # index into self.lines
        self.tokens: list[tuple[str, int, int]] = []   # pending tokens of the current line

    def error(self, message: str, line: int, column: int = 0, code: str = "bvh-syntax",
              hint: str | None = None) -> FormatError:
        return format_error(self.path, message, code=code, line=line, column=column, hint=hint)

    def _fill(self) -> bool:
        while not self.tokens:
            if self.row >= len(self.lines):
                return False
            line = self.lines[self.row]
            self.row += 1
            self.tokens = [(m.group(), self.row, m.start() + 1) for m in re.finditer(r"\S+", line)]
        return True

    def peek(self) -> tuple[str, int, int] | None:
        return self.tokens[0] if self._fill() else None

    def next(self, expected: str) -> tuple[str, int, int]:
        if not self._fill():
            raise self.error(f"file ends early: expected {expected}", len(self.lines) or 1,
                             code="bvh-syntax", hint="the file is truncated")
        return self.tokens.pop(0)

    def rest_of_line(self) -> list[tuple[str, int, int]]:
        rest, self.tokens = self.tokens, []
        return rest

    def expect(self, word: str) -> tuple[str, int, int]:
        token = self.next(repr(word))
        if token[0].upper() != word.upper():
            raise self.error(f"expected {word!r}, found {token[0]!r}", token[1], token[2])
        return token

    def number(self, what: str) -> float:
        text, line, col = self.next(what)
        return _parse_number(self, text, line, col, what)


def _parse_number(src: _Lines, text: str, line: int, col: int, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise src.error(f"expected a number for {what}, found {text!r}", line, col, code="bvh-number") from None
    if not np.isfinite(value):
        raise src.error(f"{what} is {text!r}: values must be finite", line, col, code="bvh-number")
    return value


def _read_text(path: Path) -> str:
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise format_error(str(path), f"cannot read the file: {exc.strerror or exc}", code="bvh-io") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _parse_joint(src: _Lines, joints: list[BvhJoint], parent: int, channel_count: int,
                 keyword: tuple[str, int, int]) -> int:
    """Parse one ROOT/JOINT block after its keyword; returns the updated channel count."""
    name_tokens = src.rest_of_line()
    if name_tokens and name_tokens[-1][0] == "{":
        src.tokens = [name_tokens.pop()]
    if not name_tokens:
        raise src.error(f"{keyword[0]} needs a name", keyword[1], keyword[2])
    name = " ".join(t[0] for t in name_tokens)
    if name.endswith("{"):          # "JOINT name{"
        name = name[:-1].rstrip()
        src.tokens = [("{", keyword[1], 0)]
    if any(j.name == name and not j.end_site for j in joints):
        raise src.error(f"joint name {name!r} is used twice", keyword[1], name_tokens[0][2],
                        hint="channel names are built from joint names and must be unique")
    src.expect("{")
    src.expect("OFFSET")
    offset = tuple(src.number(f"OFFSET {axis} of joint {name!r}") for axis in "xyz")
    channels: list[str] = []
    token = src.peek()
    if token is not None and token[0].upper() == "CHANNELS":
        src.next("CHANNELS")
        count_text, line, col = src.next("the number of channels")
        if not count_text.isdigit():
            raise src.error(f"expected the number of CHANNELS of joint {name!r}, found {count_text!r}",
                            line, col, code="bvh-number")
        for k in range(int(count_text)):
            text, cline, ccol = src.next(f"channel {k + 1} of {count_text} of joint {name!r}")
            key = text.lower()
            if key not in _CHANNELS:
                raise src.error(f"joint {name!r} declares CHANNELS {count_text} but channel {k + 1} is {text!r}",
                                cline, ccol, code="bvh-count" if text in ("JOINT", "End", "}", "{") else "bvh-syntax",
                                hint="channels are Xposition Yposition Zposition Xrotation Yrotation Zrotation")
            if key in channels:
                raise src.error(f"channel {text} appears twice in joint {name!r}", cline, ccol)
            channels.append(key)
    index = len(joints)
    joints.append(BvhJoint(name, parent, offset, tuple(channels), channel_count, False, keyword[1]))
    channel_count += len(channels)
    while True:
        token = src.next(f"JOINT, End Site or '}}' closing joint {name!r}")
        word = token[0].upper()
        if word == "}":
            return channel_count
        if word == "JOINT":
            channel_count = _parse_joint(src, joints, index, channel_count, token)
        elif word == "END":
            src.expect("Site")
            src.expect("{")
            src.expect("OFFSET")
            end_offset = tuple(src.number(f"End Site OFFSET {axis} of joint {name!r}") for axis in "xyz")
            src.expect("}")
            joints.append(BvhJoint(f"{name}_end", index, end_offset, (), channel_count, True, token[1]))
        else:
            raise src.error(f"expected JOINT, End Site or '}}' in joint {name!r}, found {token[0]!r}",
                            token[1], token[2])


def _parse_hierarchy(src: _Lines) -> tuple[list[BvhJoint], int]:
    src.expect("HIERARCHY")
    joints: list[BvhJoint] = []
    channels = 0
    while True:
        token = src.peek()
        if token is None:
            raise src.error("file ends before MOTION", len(src.lines) or 1, hint="the file is truncated")
        word = token[0].upper()
        if word == "MOTION":
            break
        if word != "ROOT":
            raise src.error(f"expected ROOT or MOTION, found {token[0]!r}", token[1], token[2])
        src.next("ROOT")
        channels = _parse_joint(src, joints, -1, channels, token)
    if not joints:
        raise src.error("HIERARCHY has no ROOT", token[1], token[2])
    return joints, channels


def _header_value(src: _Lines, pattern: str, label: str) -> tuple[str, int, int]:
    """The value after `label` on the next non-empty line (``Frames: 344``)."""
    while src.row < len(src.lines) and not src.lines[src.row].strip():
        src.row += 1
    if src.row >= len(src.lines):
        raise src.error(f"file ends early: expected '{label} N'", len(src.lines) or 1, hint="the file is truncated")
    line = src.lines[src.row]
    src.row += 1
    match = re.match(pattern, line, re.IGNORECASE)
    if not match:
        raise src.error(f"expected '{label} N', found {line.strip()[:40]!r}", src.row, 1)
    return match.group(1), src.row, match.start(1) + 1


def _parse_motion(src: _Lines, num_channels: int) -> tuple[float, np.ndarray]:
    token = src.next("MOTION")
    if src.rest_of_line():
        raise src.error("unexpected text after MOTION", token[1], token[2] + 6)
    text, line, col = _header_value(src, r"\s*Frames\s*:\s*(\S*)", "Frames:")
    if not text.isdigit():
        raise src.error(f"expected the number of frames after 'Frames:', found {text!r}", line, col, code="bvh-number")
    num_frames = int(text)
    text, line, col = _header_value(src, r"\s*Frame\s+Time\s*:\s*(\S*)", "Frame Time:")
    frame_time = _parse_number(src, text, line, col, "Frame Time")
    if frame_time <= 0:
        raise src.error(f"Frame Time must be positive, found {text}", line, col, code="bvh-number")
    first_row = src.row
    rows = [(k + 1, ln) for k, ln in enumerate(src.lines[first_row:], start=first_row) if ln.strip()]
    if len(rows) != num_frames:
        where = rows[-1][0] if rows else first_row
        raise src.error(f"'Frames: {num_frames}' but the file has {len(rows)} frame lines", where, 1,
                        code="bvh-count", hint="the file is truncated" if len(rows) < num_frames else None)
    if num_frames == 0:
        raise src.error("the clip has no frames ('Frames: 0')", line - 1, 1, code="bvh-count")
    split = [ln.split() for _, ln in rows]
    for (number, ln), parts in zip(rows, split):
        if len(parts) != num_channels:
            raise src.error(f"frame line has {len(parts)} values, the hierarchy declares {num_channels} channels",
                            number, 1, code="bvh-count")
    try:
        motion = np.array(split, dtype=np.float64).reshape(num_frames, num_channels)
    except ValueError:
        motion = None
    if motion is None or not np.all(np.isfinite(motion)):
        _report_bad_value(src, rows, split)
    return frame_time, motion


def _report_bad_value(src: _Lines, rows: list[tuple[int, str]], split: list[list[str]]) -> None:
    """Find the first non-numeric or non-finite value and raise with its line and column."""
    for (number, ln), parts in zip(rows, split):
        columns = [m.start() + 1 for m in re.finditer(r"\S+", ln)]
        for k, (text, col) in enumerate(zip(parts, columns)):
            _parse_number(src, text, number, col, f"channel {k + 1} of the frame")
    raise src.error("bad frame values", rows[0][0])  # pragma: no cover - unreachable


def _unique_end_sites(joints: list[BvhJoint]) -> list[BvhJoint]:
    """End Site names (`<parent>_end`) made unique against every other joint name."""
    taken = {j.name for j in joints if not j.end_site}
    out = []
    for j in joints:
        if j.end_site:
            name = j.name
            while name in taken:
                name += "_end"
            taken.add(name)
            j = dataclasses.replace(j, name=name)
        out.append(j)
    return out


def read(path: str | Path, motion: bool = True) -> BvhFile:
    """Parse a BVH file (the hierarchy only with `motion=False`). Raises FormatError."""
    path = Path(path)
    src = _Lines(str(path), _read_text(path))
    joints, num_channels = _parse_hierarchy(src)
    joints = _unique_end_sites(joints)
    frame_time, frames = (0.0, None)
    if motion:
        frame_time, frames = _parse_motion(src, num_channels)
    return BvhFile(str(path), tuple(joints), num_channels, frame_time, frames)


# ---------------------------------------------------------------------------------------
# Rig and clip
# ---------------------------------------------------------------------------------------
def _check_options(path: str | Path, opts: dict) -> None:
    """An option no BVH reader takes is a programming error: TypeError (as in graphrt.formats)."""
    unknown = sorted(set(opts) - set(_OPTIONS))
    if unknown:
        raise TypeError(f"unknown BVH option(s) {', '.join(unknown)} for {path}; BVH takes {', '.join(_OPTIONS)}")


def _axis_quats(axis: str, angles: np.ndarray) -> np.ndarray:
    """Quaternions (…, 4) of rotations by `angles` (radians) about one axis."""
    q = np.zeros(angles.shape + (4,))
    q[..., 0] = np.cos(angles / 2)
    q[..., "xyz".index(axis) + 1] = np.sin(angles / 2)
    return q


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def euler_to_quats(order: str, angles: np.ndarray) -> np.ndarray:
    """Quaternions of ``R = R_order[0] · R_order[1] · …`` for angles (…, len(order)) in radians."""
    q = np.zeros(angles.shape[:-1] + (4,))
    q[..., 0] = 1.0
    for k, axis in enumerate(order):
        q = _qmul(q, _axis_quats(axis, angles[..., k]))
    return q


def _continuous(q: np.ndarray) -> np.ndarray:
    """Flip signs along axis 0 so consecutive quaternions lie in the same hemisphere."""
    if q.shape[0] < 2:
        return q
    flips = np.sum(q[1:] * q[:-1], axis=-1) < 0
    sign = np.concatenate([np.ones((1,) + flips.shape[1:]), np.cumprod(np.where(flips, -1.0, 1.0), axis=0)])
    return q * sign[..., None]


def _with_mirror_tables(rig: Rig) -> Rig:
    try:
        from ..mirror import with_mirror_tables
    except ImportError:          # graphrt.mirror not written yet: rig without mirror tables
        return rig
    return with_mirror_tables(rig)


def build_rig(bvh: BvhFile, scale: float = 1.0, quaternions: bool = False) -> Rig:
    """The rig of a parsed BVH file (see the module docstring for the mapping)."""
    floats: list[FloatChannel] = []
    quats: list[QuatSlot] = []
    joints: list[Joint] = []
    for index, bj in enumerate(bvh.joints):
        offset = tuple(float(v) * scale for v in bj.offset)
        translation = [-1, -1, -1]
        euler: dict[str, int] = {}
        quat = -1
        for channel in bj.channels:
            kind, axis = _CHANNELS[channel]
            if kind == "t":
                translation["xyz".index(axis)] = len(floats)
                floats.append(FloatChannel(f"{bj.name}.t{axis}", FloatKind.TRANSLATION, axis, index,
                                           rest=offset["xyz".index(axis)]))
            elif not quaternions:
                euler[axis] = len(floats)
                floats.append(FloatChannel(f"{bj.name}.r{axis}", FloatKind.ANGLE, axis, index, rest=0.0))
        order = bj.rotation_order
        if quaternions and order:
            quat = len(quats)
            quats.append(QuatSlot(bj.name, index))
        joints.append(Joint(bj.name, bj.parent, offset, euler_order=order or "zyx",
                            translation=tuple(translation), euler=tuple(euler[a] for a in order) if euler else (),
                            quat=quat))
    rig = Rig(Path(bvh.path).stem, tuple(joints), tuple(floats), tuple(quats),
              mirror_mode=MirrorMode.MODEL_SPACE, mirror_plane="x", source=bvh.path)
    return _with_mirror_tables(rig)


def _tracks(bvh: BvhFile, scale: float, quaternions: bool) -> tuple[list[FloatTrack], list[QuatTrack]]:
    assert bvh.motion is not None
    times = np.arange(bvh.num_frames, dtype=np.float64) * bvh.frame_time
    float_tracks: list[FloatTrack] = []
    quat_tracks: list[QuatTrack] = []
    for bj in bvh.joints:
        rotation_columns: list[int] = []
        for k, channel in enumerate(bj.channels):
            kind, axis = _CHANNELS[channel]
            column = bj.first_channel + k
            if kind == "t":
                float_tracks.append(FloatTrack(f"{bj.name}.t{axis}", times, bvh.motion[:, column] * scale,
                                               Interpolation.LINEAR))
            else:
                rotation_columns.append(column)
        if not rotation_columns:
            continue
        radians = np.radians(bvh.motion[:, rotation_columns])
        if quaternions:
            q = _continuous(euler_to_quats(bj.rotation_order, radians))
            quat_tracks.append(QuatTrack(bj.name, times, q, Interpolation.LINEAR))
        else:
            unwrapped = np.unwrap(radians, axis=0)
            for axis, column in zip(bj.rotation_order, range(unwrapped.shape[1])):
                float_tracks.append(FloatTrack(f"{bj.name}.r{axis}", times, unwrapped[:, column],
                                               Interpolation.LINEAR))
    return float_tracks, quat_tracks


def build_clip(bvh: BvhFile, rig: Rig, scale: float = 1.0, quaternions: bool = False) -> Clip:
    """The clip of a parsed BVH file, laid out as `rig` (the file's own rig, or one whose
    names match)."""
    float_tracks, quat_tracks = _tracks(bvh, scale, quaternions)
    return Clip(
        name=Path(bvh.path).stem,
        float_names=tuple(t.name for t in float_tracks),
        quat_names=tuple(t.name for t in quat_tracks),
        float_tracks=tuple(float_tracks),
        quat_tracks=tuple(quat_tracks),
        start=0.0,
        end=bvh.duration,
        wrap="cycle",
        rest_floats=_rest_floats(rig, float_tracks, bvh, scale),
        rest_quats=np.tile(np.array([1.0, 0.0, 0.0, 0.0]), (len(quat_tracks), 1)),
        source=bvh.path,
    )


def _rest_floats(rig: Rig, tracks: list[FloatTrack], bvh: BvhFile, scale: float) -> np.ndarray:
    """Rest value of each clip float: the rig's when it has the channel, else the BVH rest."""
    lookup = {f.name: f.rest for f in rig.floats}
    own = {f"{j.name}.t{a}": v * scale for j in bvh.joints for a, v in zip("xyz", j.offset)}
    return np.array([lookup.get(t.name, own.get(t.name, 0.0)) for t in tracks], dtype=np.float64)


def _wants_quaternions(bvh: BvhFile, rig: Rig | None, quaternions: bool | None) -> bool:
    """Explicit option first; else match the given rig (quaternion slots named by joints)."""
    if quaternions is not None:
        return bool(quaternions)
    if rig is None:
        return False
    slots = set(rig.quat_names)
    return any(j.rotation_order and j.name in slots for j in bvh.joints)


# ---------------------------------------------------------------------------------------
# Entry points
# ---------------------------------------------------------------------------------------
def load_rig(path: str | Path, scale: float = 1.0, quaternions: bool = False, **opts) -> Rig:
    """The rig of a BVH file: joints, offsets and one float per channel (or a quaternion
    slot per rotating joint with `quaternions=True`). `scale` converts units
    (`CMU_SCALE` for CMU files). Raises FormatError."""
    _check_options(path, opts)
    return build_rig(read(path, motion=False), float(scale), bool(quaternions))


def load_clip(path: str | Path, rig: Rig | None = None, scale: float = 1.0,
              quaternions: bool | None = None, animation: str | int | None = None, **opts) -> Clip:
    """The clip of a BVH file: LINEAR tracks, frame i at i · frame time, wrap "cycle".

    Without `rig` the clip's layout is its own channels in file order; with `rig` it is
    bound to the rig's layout (`Clip.bind`: a channel the rig lacks is a ``clip-channel``
    error) and `quaternions` defaults to the rig's representation (quaternion slots named
    by the file's joints). `animation` may be None, 0 or the file's stem (a BVH file
    holds one clip). Raises FormatError."""
    _check_options(path, opts)
    if animation not in (None, 0, Path(path).stem):
        raise format_error(str(path), f"a BVH file holds one animation, {Path(path).stem!r}; "
                           f"animation={animation!r} does not exist", code="bvh-option",
                           hint="leave animation unset, or give 0")
    bvh = read(path)
    quaternions = _wants_quaternions(bvh, rig, quaternions)
    own_rig = rig if rig is not None else build_rig(bvh, float(scale), quaternions)
    clip = build_clip(bvh, own_rig, float(scale), quaternions)
    return clip if rig is None else clip.bind(rig)


def describe(path: str | Path, rig: Rig | None = None, **opts) -> str:
    """A readable summary for `graphrt inspect`: joints, channels, rotation orders, frames.
    (`rig` and the loader options are accepted for a uniform call and not needed.)"""
    _check_options(path, opts)
    bvh = read(path)
    real = [j for j in bvh.joints if not j.end_site]
    roots = [j.name for j in real if j.parent < 0]
    orders: dict[str, int] = {}
    for j in real:
        if j.rotation_order:
            orders[j.rotation_order] = orders.get(j.rotation_order, 0) + 1
    translated = [j.name for j in real if any(_CHANNELS[c][0] == "t" for c in j.channels)]
    lines = [
        f"BVH {bvh.path}",
        f"  joints: {len(real)} (+ {len(bvh.joints) - len(real)} End Sites as '<joint>_end' leaf joints), "
        f"root {', '.join(roots)}, depth {_depth(bvh)}",
        f"  channels: {bvh.num_channels} (translations on {', '.join(translated) or 'none'})",
        "  rotation orders: " + ", ".join(f"{o} x{n}" for o, n in sorted(orders.items(), key=lambda kv: -kv[1])),
        f"  frames: {bvh.num_frames} at {bvh.frame_time:g} s ({1.0 / bvh.frame_time:.4g} fps), "
        f"duration {bvh.duration:.4f} s, wrap cycle",
    ]
    if bvh.motion is not None and translated:
        root = next(j for j in real if j.name == translated[0])
        cols = [root.first_channel + k for k, c in enumerate(root.channels) if _CHANNELS[c][0] == "t"]
        span = bvh.motion[:, cols]
        lines.append(f"  {root.name} translation range (file units): "
                     + ", ".join(f"{_CHANNELS[root.channels[c - root.first_channel]][1]} "
                                 f"{span[:, k].min():.4g}..{span[:, k].max():.4g}" for k, c in enumerate(cols)))
    lines.append(f"  units: scale=1 keeps file units; CMU files: scale={CMU_SCALE} gives metres, cm files: 0.01")
    lines.append(_mirror_summary(build_rig(bvh)))
    return "\n".join(lines)


def _mirror_summary(rig: Rig) -> str:
    """One line on the mirror partners and the rest pose's symmetry (with the warning
    `graphrt.mirror.check_rest_symmetry` gives when mirrored poses will be visibly off)."""
    from ..mirror import check_rest_symmetry, rest_asymmetry
    partner = rig.joint_mirror
    pairs = sum(1 for i, p in enumerate(partner) if p > i)
    centre = sum(1 for i, p in enumerate(partner) if p == i)
    asym = rest_asymmetry(rig)
    worst = int(np.argmax(asym)) if len(asym) else 0
    text = (f"  mirror: {pairs} left/right pairs, {centre} unpaired (mirror onto themselves); rest asymmetry max "
            f"{asym.max() if len(asym) else 0.0:.4g} ({rig.joints[worst].name if len(asym) else '-'})")
    return "\n".join([text] + [f"  {d.format()}" for d in check_rest_symmetry(rig)])


def _depth(bvh: BvhFile) -> int:
    depth = [0] * len(bvh.joints)
    for k, j in enumerate(bvh.joints):
        depth[k] = depth[j.parent] + 1 if j.parent >= 0 else 1
    return max(depth) if depth else 0
