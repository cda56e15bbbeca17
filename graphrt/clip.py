"""Animation clips: constant key data shared by any number of players.

A `Clip` is built by a loader (`formats/`) and never changes; players hold times, the
clip holds keys. `clip.evaluate(times)` samples every channel at a batch of times and
returns a `Pose` whose batch axis is the time axis.

Two kinds of tracks:
- `FloatTrack`: keys of one float channel (CSE169 `.anim` Hermite curves, BVH frames,
  glTF translation/scale components), with numeric tangents (slopes, value per second)
  already resolved by the loader;
- `QuatTrack`: keys of one quaternion slot (glTF rotation samplers, BVH joints turned
  into quaternions).

Time outside the clip's range: `wrap = "extrapolate"` (`.anim`) evaluates each channel by
its own extrapolation modes; `wrap = "cycle"` (BVH, glTF, and any clip cut with
`range:`) cycles the whole clip over [start, end]; inside it a track holds its first
value before its first key and its last value after its last key.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from .pose import Pose


class Extrapolation(str, Enum):
    CONSTANT = "constant"
    LINEAR = "linear"
    CYCLE = "cycle"
    CYCLE_OFFSET = "cycle_offset"
    BOUNCE = "bounce"


class Interpolation(str, Enum):
    HERMITE = "hermite"          # cubic Hermite with per-key in/out slopes (.anim)
    LINEAR = "linear"            # lerp (floats) / slerp (quaternions)
    STEP = "step"
    CUBICSPLINE = "cubicspline"  # glTF CUBICSPLINE: in/out tangents per key, scaled by the key interval


@dataclass(frozen=True, eq=False)
class FloatTrack:
    """Keys of one float channel. `times` strictly increasing, shape (K,), K >= 1.

    `tan_in` / `tan_out` are slopes (value per second) for HERMITE; for CUBICSPLINE they
    are glTF's in/out tangents (also per second). None for LINEAR / STEP.
    """

    name: str
    times: np.ndarray
    values: np.ndarray
    interpolation: Interpolation = Interpolation.HERMITE
    tan_in: np.ndarray | None = None
    tan_out: np.ndarray | None = None
    extrap_in: Extrapolation = Extrapolation.CONSTANT
    extrap_out: Extrapolation = Extrapolation.CONSTANT


@dataclass(frozen=True, eq=False)
class QuatTrack:
    """Keys of one quaternion slot: `values` (K, 4) in (w, x, y, z)."""

    name: str
    times: np.ndarray
    values: np.ndarray
    interpolation: Interpolation = Interpolation.LINEAR
    tan_in: np.ndarray | None = None
    tan_out: np.ndarray | None = None


@dataclass(frozen=True, eq=False)
class Clip:
    """Constant animation data. Its output layout is `float_names` / `quat_names`
    (a rig's layout once bound with `bind`); channels without a track take `rest`.

    `start`/`end` are the clip's range in source time; `duration = end - start`.
    `markers` maps a marker/event name to the clip times (seconds from `start`) at which
    players crossing them send it.
    """

    name: str
    float_names: tuple[str, ...]
    quat_names: tuple[str, ...]
    float_tracks: tuple[FloatTrack, ...]
    quat_tracks: tuple[QuatTrack, ...]
    start: float
    end: float
    wrap: str = "extrapolate"            # "extrapolate" | "cycle"
    rest_floats: np.ndarray | None = None
    rest_quats: np.ndarray | None = None
    markers: dict[str, tuple[float, ...]] = field(default_factory=dict)
    source: str | None = None

    @property
    def duration(self) -> float:
        return self.end - self.start
