"""CSE169 `.anim` clips → `Clip` of cubic Hermite float tracks.

Format (whitespace-separated; CR, tabs and braces glued to words are tolerated):

    animation {
      range START END
      numchannels N
      channel [INDEX] {                  # the optional INDEX (`channel 14{`) must be its position
        extrapolate IN OUT               # constant | linear | cycle | cycle_offset | bounce
        keys K {
          TIME VALUE TANGENT_IN TANGENT_OUT     # tangent: flat | linear | smooth | a number
          ...
        }
      }
      ...
    }

`range` and `numchannels` may come in either order before the channels; in a channel
`extrapolate` is optional (constant constant) and may follow `keys`.

Tangent rules, resolved to slopes (value per second) at load time:
- a number is the slope itself;
- flat: 0;
- linear: the slope of the straight line to the neighbouring key on that side (in: the
  previous key, out: the next key); at the first key's in side / the last key's out side,
  which have no neighbour, the slope of the one adjacent segment;
- smooth: Catmull-Rom, (v_next − v_prev) / (t_next − t_prev); at the first and last key it
  behaves as linear (so two smooth keys give a straight line);
- a channel with one key is constant: its word tangents are 0.

Without a rig the clip's floats are named ``channel0 … channel{N-1}`` in file order.
With a rig (a `.skel` rig: root tx ty tz, then rx ry rz per joint) channel i drives the
rig's float i, and the clip is bound to the rig's layout. The clip's range is its
`start`/`end`, `wrap = "extrapolate"`.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..clip import Clip, Extrapolation, FloatTrack, Interpolation
from ..diagnostics import format_error
from ..rig import Rig
from .tokens import TokenReader, read_text

__all__ = ["load_clip", "parse_anim", "describe", "AnimChannel", "AnimFile", "resolve_tangents",
           "channel_name"]

_TANGENT_WORDS = ("flat", "linear", "smooth")
_EXTRAPOLATIONS = tuple(e.value for e in Extrapolation)


def channel_name(index: int) -> str:
    """The float name of channel `index` in a clip loaded without a rig."""
    return f"channel{index}"


@dataclass
class AnimChannel:
    """One channel as read: key times/values, tangents as words or numbers, and the
    resolved slopes."""

    extrap_in: Extrapolation
    extrap_out: Extrapolation
    times: np.ndarray
    values: np.ndarray
    tangent_rules: list[tuple[str | float, str | float]]
    tan_in: np.ndarray
    tan_out: np.ndarray
    line: int


@dataclass
class AnimFile:
    start: float
    end: float
    channels: list[AnimChannel]


def parse_anim(text: str, file: str | None = None) -> AnimFile:
    """Read an `.anim` text; raises FormatError (codes ``anim-*``) on a bad file."""
    reader = TokenReader(text, file, "anim")
    if reader.at_end():
        raise reader.error("the file is empty: expected 'animation {'", code="anim-truncated")
    head = reader.word("'animation'")
    if head != "animation":
        raise reader.error(f"expected 'animation', found '{head}'", index=reader.pos - 1)
    reader.expect("{", "after 'animation'")
    rng: tuple[float, float] | None = None
    declared: int | None = None
    declared_at = 0
    channels: list[AnimChannel] = []
    while True:
        index = reader.pos
        token = reader.next("'range', 'numchannels', 'channel' or '}' closing 'animation'")
        if token == "}":
            break
        if token == "range" and rng is None and not channels:
            start = reader.number("the start of 'range'")
            end = reader.number("the end of 'range'")
            if end < start:
                raise reader.error(f"'range {start:g} {end:g}' ends before it starts", code="anim-range",
                                   index=index)
            rng = (start, end)
        elif token == "numchannels" and declared is None and not channels:
            declared_at = index
            declared = reader.integer("the channel count after 'numchannels'")
        elif token == "channel":
            channels.append(_read_channel(reader, len(channels), index))
        else:
            raise reader.error(f"unexpected '{token}' in 'animation'", index=index,
                               hint="expected 'range A B' and 'numchannels N' once each, then 'channel { ... }' blocks")
    reader.finish("the 'animation' block")
    if rng is None:
        raise reader.error("the animation has no 'range START END'", code="anim-syntax", index=0)
    if declared is None:
        raise reader.error("the animation has no 'numchannels N'", code="anim-syntax", index=0)
    if declared != len(channels):
        raise reader.error(f"'numchannels {declared}' but the file has {len(channels)} channel blocks",
                           code="anim-count", index=declared_at)
    return AnimFile(rng[0], rng[1], channels)


def _read_channel(reader: TokenReader, number: int, at: int) -> AnimChannel:
    what = f"channel {number}"
    if reader.peek() not in ("{", None):
        idx_at = reader.pos
        given = reader.integer(f"'{{' or the channel's index after 'channel'")
        if given != number:
            raise reader.error(f"channel header says {given} but this is channel {number} (counting from 0)",
                               code="anim-channel-index", index=idx_at)
    reader.expect("{", f"opening {what}")
    extrap = (Extrapolation.CONSTANT, Extrapolation.CONSTANT)
    seen: set[str] = set()
    keys = None
    while True:
        index = reader.pos
        token = reader.next(f"'extrapolate', 'keys' or '}}' closing {what}")
        if token == "}":
            break
        if token in seen:
            raise reader.error(f"'{token}' given twice in {what}", index=index)
        if token == "extrapolate":
            extrap = (_extrapolation(reader, what, "in"), _extrapolation(reader, what, "out"))
        elif token == "keys":
            keys = _read_keys(reader, what)
        else:
            raise reader.error(f"unexpected '{token}' in {what}", index=index,
                               hint="expected 'extrapolate IN OUT' and 'keys K { ... }'")
        seen.add(token)
    line = reader.location(at)[0]
    if keys is None or keys[0].shape[0] == 0:
        raise reader.error(f"{what} has no keys", code="anim-empty", index=at,
                           hint="every channel needs 'keys K { ... }' with K >= 1")
    times, values, rules = keys
    tan_in, tan_out = resolve_tangents(times, values, rules)
    return AnimChannel(extrap[0], extrap[1], times, values, rules, tan_in, tan_out, line)


def _extrapolation(reader: TokenReader, what: str, side: str) -> Extrapolation:
    word = reader.word(f"the {side} extrapolation of {what}")
    if word not in _EXTRAPOLATIONS:
        raise reader.error(f"unknown {side} extrapolation '{word}' in {what}", code="anim-extrapolation",
                           index=reader.pos - 1, hint="expected one of " + ", ".join(_EXTRAPOLATIONS))
    return Extrapolation(word)


def _read_keys(reader: TokenReader, what: str):
    count = reader.integer(f"the key count after 'keys' in {what}")
    reader.expect("{", f"after 'keys {count}' in {what}")
    times = np.empty(reader.room(count, 4))
    values = np.empty(times.shape[0])
    rules: list[tuple[str | float, str | float]] = []
    for k in range(count):
        if reader.peek() == "}":
            raise reader.error(f"{what} declares {count} keys but its 'keys' block closes after {k}",
                               code="anim-count")
        t_at = reader.pos
        times[k] = reader.number(f"the time of key {k} in {what}")
        values[k] = reader.number(f"the value of key {k} in {what}")
        rules.append((_tangent(reader, what, k, "in"), _tangent(reader, what, k, "out")))
        if k and times[k] <= times[k - 1]:
            raise reader.error(f"key {k} of {what} at time {times[k]:g} does not come after key {k - 1} "
                               f"at {times[k - 1]:g}", code="anim-key-order", index=t_at,
                               hint="key times must strictly increase")
    reader.close_counted(f"keys {count}' in '{what}", count, "key")
    return times, values, rules


def _tangent(reader: TokenReader, what: str, k: int, side: str) -> str | float:
    token = reader.peek()
    if token in _TANGENT_WORDS:
        reader.pos += 1
        return token
    if token is not None and token not in "{}" and token[0].isalpha() and token.lower() not in ("nan", "inf", "infinity"):
        raise reader.error(f"unknown tangent '{token}' (tangent {side} of key {k} in {what})",
                           code="anim-tangent", hint="expected flat, linear, smooth or a number")
    return reader.number(f"the {side} tangent of key {k} in {what} (flat, linear, smooth or a number)")


def resolve_tangents(times: np.ndarray, values: np.ndarray,
                     rules: list[tuple[str | float, str | float]]) -> tuple[np.ndarray, np.ndarray]:
    """Numeric in/out slopes for tangent rules (see the module docstring)."""
    k = len(rules)
    tan_in = np.zeros(k)
    tan_out = np.zeros(k)
    if k == 1:
        rin, rout = rules[0]
        tan_in[0] = rin if isinstance(rin, float) else 0.0
        tan_out[0] = rout if isinstance(rout, float) else 0.0
        return tan_in, tan_out
    seg = np.diff(values) / np.diff(times)         # slope of each segment
    for i, (rin, rout) in enumerate(rules):
        left = seg[i - 1] if i > 0 else seg[0]      # the segment on the in side (or the only one)
        right = seg[i] if i < k - 1 else seg[-1]    # the segment on the out side (or the only one)
        if 0 < i < k - 1:
            smooth = (values[i + 1] - values[i - 1]) / (times[i + 1] - times[i - 1])
        else:
            smooth = left if i == k - 1 else right  # end keys: smooth behaves as linear
        tan_in[i] = _slope(rin, left, smooth)
        tan_out[i] = _slope(rout, right, smooth)
    return tan_in, tan_out


def _slope(rule: str | float, linear: float, smooth: float) -> float:
    if isinstance(rule, float):
        return rule
    if rule == "flat":
        return 0.0
    if rule == "linear":
        return float(linear)
    return float(smooth)


def build_clip(anim: AnimFile, name: str, source: str | None, rig: Rig | None = None,
               scale: float = 1.0) -> Clip:
    """The `Clip` of a parsed `.anim` (unbound names, or bound to `rig` by position).

    `scale` multiplies the values (and slopes) of translation channels: with a rig, the
    rig's translation floats; without one, the first three channels (CSE169's root
    translation)."""
    count = len(anim.channels)
    if rig is not None:
        names = tuple(rig.float_names)
        translation = [f.kind.value == "translation" for f in rig.floats[:count]]
    else:
        names = tuple(channel_name(i) for i in range(count))
        translation = [i < 3 for i in range(count)]
    tracks = []
    for i, ch in enumerate(anim.channels):
        s = scale if translation[i] else 1.0
        tracks.append(FloatTrack(
            name=names[i], times=ch.times, values=ch.values * s, interpolation=Interpolation.HERMITE,
            tan_in=ch.tan_in * s, tan_out=ch.tan_out * s, extrap_in=ch.extrap_in, extrap_out=ch.extrap_out))
    clip = Clip(name=name, float_names=names[:count] if rig is None else names, quat_names=(),
                float_tracks=tuple(tracks), quat_tracks=(), start=anim.start, end=anim.end,
                wrap="extrapolate", source=source)
    return clip.bind(rig) if rig is not None else clip


def load_clip(path: str | os.PathLike, rig: Rig | None = None, animation: str | int | None = None, *,
              scale: float = 1.0, name: str | None = None) -> Clip:
    """Read an `.anim` file into a `Clip` (see the module docstring for names and rules).

    `rig`: map channel i to the rig's float i (a count mismatch is an ``anim-rig``
    error). `animation`: an `.anim` holds one animation, so only None or 0 are valid.
    """
    file = str(path)
    if animation not in (None, 0, "0"):
        raise format_error(file, f"an .anim file holds one animation; cannot select {animation!r}",
                           code="anim-animation")
    anim = parse_anim(read_text(path, "anim"), file)
    _check_rig(anim, rig, file)
    return build_clip(anim, name or Path(path).stem, file, rig, scale)


def _check_rig(anim: AnimFile, rig: Rig | None, file: str) -> None:
    """The ``anim-rig`` error when channel i cannot be the rig's float i (the counts
    differ): loading, plotting and inspecting with a rig all refuse the pair alike."""
    if rig is not None and len(anim.channels) != rig.num_floats:
        raise format_error(
            file, f"the clip has {len(anim.channels)} channels but rig '{rig.name}' has {rig.num_floats} floats",
            code="anim-rig", line=anim.channels[0].line if anim.channels else 0,
            hint="a .skel rig has 3 root translations + 3 angles per joint; is this the rig the clip was made for?")


def describe(path: str | os.PathLike, rig: Rig | None = None) -> str:
    """A readable summary of an `.anim` file for `graphrt inspect`; with `rig`, channels
    are named after its floats, and a rig with another float count is the ``anim-rig``
    error (the user passed it to check that the two belong together)."""
    file = str(path)
    anim = parse_anim(read_text(path, "anim"), file)
    _check_rig(anim, rig, file)
    names = rig.float_names if rig is not None else None
    keys = sum(ch.times.shape[0] for ch in anim.channels)
    t_lo = min(float(ch.times[0]) for ch in anim.channels) if anim.channels else 0.0
    t_hi = max(float(ch.times[-1]) for ch in anim.channels) if anim.channels else 0.0
    modes: dict[str, int] = {}
    for ch in anim.channels:
        pair = f"{ch.extrap_in.value}/{ch.extrap_out.value}"
        modes[pair] = modes.get(pair, 0) + 1
    lines = [
        f"{file}: CSE169 animation",
        f"  range: {anim.start:g} .. {anim.end:g} (duration {anim.end - anim.start:g} s)",
        f"  channels: {len(anim.channels)}, keys: {keys}, key times {t_lo:g} .. {t_hi:g}",
        "  extrapolation (in/out): " + ", ".join(f"{k} x{v}" for k, v in sorted(modes.items())),
        "  channel                 keys  extrapolate                times            values",
    ]
    for i, ch in enumerate(anim.channels):
        label = names[i] if names else channel_name(i)
        lines.append(f"    {label:<22}{ch.times.shape[0]:>4}  {ch.extrap_in.value + ' ' + ch.extrap_out.value:<26}"
                     f" {ch.times[0]:g} .. {ch.times[-1]:g}   {ch.values.min():g} .. {ch.values.max():g}")
    return "\n".join(lines)
