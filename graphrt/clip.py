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

import dataclasses
from dataclasses import dataclass, field
from enum import Enum
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .diagnostics import Diagnostic, FormatError, Severity
from .pose import DEFAULT_DTYPE, Pose

if TYPE_CHECKING:  # pragma: no cover
    from .rig import Rig

_F64 = np.dtype(np.float64)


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

    # -- evaluation --------------------------------------------------------------------
    def evaluate(self, times, dtype=DEFAULT_DTYPE, out: Pose | None = None, *, kernels=None,
                 rows: np.ndarray | None = None) -> Pose:
        """The clip's pose at each of `times` (seconds, source time; a scalar or (T,)):
        a `Pose` with batch axis T in this clip's layout.

        ``wrap = "cycle"`` first maps times outside [start, end] into it (t = end is the
        last frame); ``"extrapolate"`` leaves them to each channel's extrapolation.
        Channels without a track take the rest values. Times, key search and Hermite
        curves are float64; sampled (LINEAR/STEP/CUBICSPLINE) tracks compute in `dtype`
        from key tables stored in `dtype`, so float32 poses cost float32 arithmetic.
        The packs behind this are built on the first call per dtype and cached.
        `out` (a Pose of len(times) rows in `dtype`) receives the result instead of new
        arrays: a caller that samples every frame reuses its buffers. `kernels`
        (graphrt.runtime.backend.Kernels) samples the tracks it supports in compiled code;
        into an `out` of the runtime's layout a clip of the common shape (sampled tracks,
        one quaternion group) is one compiled call (`graphrt.fast.sampling.bind_clip`).
        With `rows` (len(times),) the pose at times[i] goes to row rows[i] of `out` (which
        is then required) and the other rows are left as they are.
        """
        plan = self._plan(dtype)
        if type(times) is np.ndarray and times.dtype == _F64 and times.ndim == 1:
            t = times           # as the runtime passes them: no conversion call
        else:
            t = np.asarray(times, dtype=np.float64).reshape(-1)
        if kernels is not None and out is not None:
            sampler = self._compiled_sampler(plan, kernels)
            if sampler is not None and sampler(t, out.floats, out.quats, rows):
                return out
        dtype = np.dtype(dtype)
        if self.wrap == "cycle":
            t = self.wrap_times(t)
        if rows is not None:
            plan.sample_floats_rows(t, out.floats, kernels, rows)
            if plan.quats_whole and out.quats.dtype == plan.dtype:
                plan.quat_pack.sample(t, out.quats, kernels=kernels, rows=rows)
            elif self.quat_names:       # (a float-only clip: nothing to fill)
                out.quats[rows] = plan.sample_quats(t, None, kernels)
            return out
        if out is not None and out.floats.dtype == dtype == plan.dtype and out.quats.dtype == dtype:
            plan.sample_floats(t, out.floats, kernels)
            if self.quat_names:         # (a float-only clip: nothing to fill)
                plan.sample_quats(t, out.quats, kernels)
            return out
        floats = plan.sample_floats(t, None, kernels)
        quats = plan.sample_quats(t, None, kernels)
        if floats.dtype != dtype:
            floats = floats.astype(dtype)
        if quats.dtype != dtype:
            quats = quats.astype(dtype)
        return Pose(floats, quats)

    def wrap_times(self, times: np.ndarray) -> np.ndarray:
        """Times mapped by the clip-level wrap: for ``"cycle"``, t outside [start, end]
        becomes start + ((t − start) mod duration); t inside (end included) is kept."""
        t = np.asarray(times, dtype=np.float64)
        if self.wrap != "cycle":
            return t
        if t.size == 1 and self.start <= float(t.reshape(-1)[0]) <= self.end:
            return t            # one time inside (a NaN takes the array path below)
        duration = self.end - self.start
        outside = (t < self.start) | (t > self.end)
        if not outside.any():
            return t
        if duration <= 0.0:
            return np.full_like(t, self.start)
        return np.where(outside, self.start + np.mod(t - self.start, duration), t)

    def _compiled_sampler(self, plan: "_SamplingPlan", kernels):
        """The compiled whole-clip sampler of `kernels` for `plan` with this clip's wrap
        (graphrt.fast.sampling.bind_clip), or None when the kernels have none or the plan
        is not of a shape it covers; bound once per (plan, kernels) and kept."""
        cache = self.__dict__.get("_compiled")
        if cache is None:
            cache = {}
            object.__setattr__(self, "_compiled", cache)
        held = cache.get(plan)
        if held is not None and held[0] is kernels:
            return held[1]
        bind = kernels.bind_clip
        sampler = None if bind is None else bind(plan, (self.start, self.end) if self.wrap == "cycle" else None)
        cache[plan] = (kernels, sampler)
        return sampler

    def _plan(self, dtype=np.float64) -> "_SamplingPlan":
        plans = self.__dict__.get("_plans")          # by the dtype as given: no np.dtype() per call
        plan = None if plans is None else plans.get(dtype)
        if plan is not None:
            return plan
        plan = self._plan_of(dtype)
        if plans is None:
            plans = {}
            object.__setattr__(self, "_plans", plans)
        plans[dtype] = plan
        return plan

    def _plan_of(self, dtype) -> "_SamplingPlan":
        dtype = np.dtype(dtype)
        key = "_sampling_plan" if dtype == np.float64 else f"_sampling_plan_{dtype.name}"
        plan = self.__dict__.get(key)
        if plan is None:
            base = None if key == "_sampling_plan" else self.__dict__.get("_sampling_plan")
            plan = _SamplingPlan.build(self, dtype, hermite=None if base is None else base.hermite)
            object.__setattr__(self, key, plan)
        return plan

    # -- layout ------------------------------------------------------------------------
    def bind(self, rig: "Rig", extra_floats: Sequence[str] = (), *, strict: bool = True) -> "Clip":
        """This clip in `rig`'s layout (rig floats, then `extra_floats` such as the
        runtime's ``mover.*`` channels, rest 0), tracks matched by name. Channels without a
        track evaluate to the rig's rest values. A track naming a channel the layout lacks
        is a ``clip-channel`` FormatError (all of them listed), or dropped when
        ``strict=False``."""
        rest_floats = np.array([f.rest for f in rig.floats] + [0.0] * len(extra_floats), dtype=np.float64)
        rest_quats = np.array([q.rest for q in rig.quats], dtype=np.float64).reshape(-1, 4)
        return self.bind_layout(tuple(rig.float_names) + tuple(extra_floats), tuple(rig.quat_names),
                                rest_floats, rest_quats, strict=strict)

    def bind_layout(self, float_names: Sequence[str], quat_names: Sequence[str],
                    rest_floats: np.ndarray | None = None, rest_quats: np.ndarray | None = None,
                    *, strict: bool = True) -> "Clip":
        """`bind` for an explicit layout: names in pose order and their rest values
        (None: zeros and identity quaternions)."""
        float_names, quat_names = tuple(float_names), tuple(quat_names)
        problems = self._unknown_channels(set(float_names), set(quat_names))
        float_tracks, quat_tracks = self.float_tracks, self.quat_tracks
        if problems and strict:
            raise FormatError(problems)
        if problems:
            known_f, known_q = set(float_names), set(quat_names)
            float_tracks = tuple(t for t in float_tracks if t.name in known_f)
            quat_tracks = tuple(t for t in quat_tracks if t.name in known_q)
        return dataclasses.replace(
            self, float_names=float_names, quat_names=quat_names, float_tracks=float_tracks,
            quat_tracks=quat_tracks,
            rest_floats=None if rest_floats is None else np.asarray(rest_floats, dtype=np.float64),
            rest_quats=None if rest_quats is None else np.asarray(rest_quats, dtype=np.float64).reshape(-1, 4))

    def channel_problems(self, rig: "Rig") -> list[Diagnostic]:
        """What binding to `rig` would report, without raising: a ``clip-channel`` error
        per track naming a channel the rig lacks, and one ``clip-missing-channels``
        warning listing the rig channels this clip has no track for (they stay at rest)."""
        out = self._unknown_channels(set(rig.float_names), set(rig.quat_names))
        tracked = {t.name for t in self.float_tracks} | {t.name for t in self.quat_tracks}
        missing = [n for n in list(rig.float_names) + list(rig.quat_names) if n not in tracked]
        if missing:
            shown = ", ".join(missing[:8]) + (f", … ({len(missing)} in all)" if len(missing) > 8 else "")
            out.append(Diagnostic("clip-missing-channels", f"clip '{self.name}' has no track for {shown}",
                                  Severity.WARNING, file=self.source, hint="they keep the rig's rest values"))
        return out

    def _unknown_channels(self, float_names: set[str], quat_names: set[str]) -> list[Diagnostic]:
        out = []
        for kind, tracks, names in (("float", self.float_tracks, float_names),
                                    ("quaternion", self.quat_tracks, quat_names)):
            for track in tracks:
                if track.name not in names:
                    out.append(Diagnostic("clip-channel",
                                          f"clip '{self.name}' animates {kind} channel '{track.name}', "
                                          "which the rig does not have", file=self.source))
        return out

    # -- cuts --------------------------------------------------------------------------
    def cut(self, a: float, b: float) -> "Clip":
        """The part of this clip between source times `a` and `b`, as a clip of its own that
        cycles over [a, b] (``wrap = "cycle"``). Markers inside the cut are kept (shifted
        to count from `a`). Shares this clip's tracks and cached packs."""
        a, b = float(a), float(b)
        if not (np.isfinite(a) and np.isfinite(b)) or b < a:
            raise FormatError(Diagnostic("clip-range", f"cannot cut clip '{self.name}' to [{a:g}, {b:g}]",
                                         file=self.source, hint="a range needs finite a <= b"))
        shift = a - self.start
        markers = {}
        for name, times in self.markers.items():
            kept = tuple(m - shift for m in times if a <= m + self.start <= b)
            if kept:
                markers[name] = kept
        clip = dataclasses.replace(self, start=a, end=b, wrap="cycle", markers=markers)
        for key, plan in self.__dict__.items():
            if key.startswith("_sampling_plan"):
                object.__setattr__(clip, key, plan)
        return clip


@dataclass(frozen=True, eq=False)
class _SamplingPlan:
    """Packs of one clip and where their columns go in the output layout (built once)."""

    num_floats: int
    rest_floats: np.ndarray                 # (M,)
    rest_quats: np.ndarray                  # (N, 4)
    hermite: object | None                  # graphrt.hermite.HermitePack
    hermite_cols: np.ndarray
    sampled: object | None                  # graphrt.sampling.FloatPack
    sampled_cols: np.ndarray
    quat_pack: object | None                # graphrt.sampling.QuatPack
    quat_cols: np.ndarray
    hermite_is_all: bool                    # the Hermite pack yields every column, in order
    dtype: np.dtype = np.dtype(np.float64)  # of the sampled packs' tables and the outputs
    quats_whole: bool = False               # the quaternion pack yields every slot, in order
    sampled_span: slice | None = None       # `sampled_cols` as a slice when consecutive

    @classmethod
    def build(cls, clip: Clip, dtype=np.float64, hermite: object | None = None) -> "_SamplingPlan":
        """The packs of `clip`; sampled ones store their tables in `dtype` (Hermite
        packs are float64 and may be shared between plans: `hermite`)."""
        dtype = np.dtype(dtype)
        f_index = {n: i for i, n in enumerate(clip.float_names)}
        q_index = {n: i for i, n in enumerate(clip.quat_names)}
        unknown = clip._unknown_channels(set(f_index), set(q_index))
        if unknown:
            raise FormatError(unknown)
        m, n = len(clip.float_names), len(clip.quat_names)
        rest_f = np.zeros(m) if clip.rest_floats is None else np.asarray(clip.rest_floats, np.float64).reshape(m)
        if clip.rest_quats is None:
            rest_q = np.zeros((n, 4))
            rest_q[:, 0] = 1.0
        else:
            rest_q = np.asarray(clip.rest_quats, np.float64).reshape(n, 4)
        herm = [t for t in clip.float_tracks if Interpolation(t.interpolation) is Interpolation.HERMITE]
        other = [t for t in clip.float_tracks if Interpolation(t.interpolation) is not Interpolation.HERMITE]
        sampled = quat_pack = None
        if herm and hermite is None:
            from .hermite import HermitePack
            hermite = HermitePack.build(herm)
        elif not herm:
            hermite = None
        if other:
            from .sampling import FloatPack
            sampled = FloatPack.build(other, dtype=dtype)
        if clip.quat_tracks:
            from .sampling import QuatPack
            quat_pack = QuatPack.build(clip.quat_tracks, dtype=dtype)
        h_cols = np.array([f_index[t.name] for t in herm], dtype=np.intp)
        s_cols = [f_index[t.name] for t in other]
        span = slice(s_cols[0], s_cols[0] + len(s_cols)) if s_cols and s_cols == list(
            range(s_cols[0], s_cols[0] + len(s_cols))) else None
        q_cols = np.array([q_index[t.name] for t in clip.quat_tracks], dtype=np.intp)
        return cls(
            num_floats=m, rest_floats=rest_f, rest_quats=rest_q,
            hermite=hermite, hermite_cols=h_cols,
            sampled=sampled, sampled_cols=np.array(s_cols, dtype=np.intp), sampled_span=span,
            quat_pack=quat_pack, quat_cols=q_cols,
            hermite_is_all=(hermite is not None and h_cols.shape[0] == m and bool(np.all(h_cols == np.arange(m)))),
            dtype=dtype, quats_whole=(quat_pack is not None and q_cols.shape[0] == n
                                      and bool(np.all(q_cols == np.arange(n)))),
        )

    def sample_floats(self, t: np.ndarray, out: np.ndarray | None = None, kernels=None) -> np.ndarray:
        if self.hermite_is_all:
            if out is None:
                return self.hermite.sample(t, kernels=kernels)
            if not self._hermite_into(t, out, kernels):
                out[...] = self.hermite.sample(t, kernels=kernels)
            return out
        if out is None:
            out = np.empty((t.shape[0], self.num_floats), dtype=self.dtype)
        out[:] = self.rest_floats
        if self.hermite is not None and not self._hermite_into(t, out, kernels):
            out[:, self.hermite_cols] = self.hermite.sample(t, kernels=kernels)
        if self.sampled is not None:
            if self.sampled_span is not None:      # straight into those columns of `out`
                self.sampled.sample(t, out[:, self.sampled_span], kernels=kernels)
            else:
                out[:, self.sampled_cols] = self.sampled.sample(t, kernels=kernels)
        return out

    def sample_floats_rows(self, t: np.ndarray, out: np.ndarray, kernels, rows: np.ndarray) -> None:
        """`sample_floats` at times t into rows `rows` of `out` (the other rows untouched)."""
        if self.sampled is None and self.hermite is not None and getattr(kernels, "sample_hermite", None):
            if not self.hermite_is_all:
                out[rows] = self.rest_floats
            if self._hermite_into(t, out, kernels, rows):
                return
        out[rows] = self.sample_floats(t, None, kernels)

    def _hermite_into(self, t: np.ndarray, out: np.ndarray, kernels, rows: np.ndarray | None = None) -> bool:
        """The Hermite channels straight into their columns of `out` (rows `rows`) by the
        kernels' `sample_hermite` — no (T, n) result to scatter; False, `out` untouched,
        when there is no such kernel or it leaves the case to numpy."""
        fast = getattr(kernels, "sample_hermite", None)
        if fast is None:
            return False
        columns = None if self.hermite_is_all else self.hermite_cols
        return fast(self.hermite, t, out, rows=rows, columns=columns) is not None

    def sample_quats(self, t: np.ndarray, out: np.ndarray | None = None, kernels=None) -> np.ndarray:
        if self.quats_whole:       # every slot tracked, in order: the pack writes the result
            return self.quat_pack.sample(t, out=out, kernels=kernels)
        if out is None:
            out = np.empty((t.shape[0],) + self.rest_quats.shape, dtype=self.dtype)
        out[:] = self.rest_quats
        if self.quat_pack is not None:
            out[:, self.quat_cols] = self.quat_pack.sample(t, kernels=kernels)
        return out
