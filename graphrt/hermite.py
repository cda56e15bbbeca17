"""Cubic Hermite float tracks with per-channel extrapolation, sampled batch-wise.

`HermitePack.build(tracks)` packs every HERMITE `FloatTrack` of a clip once;
`pack.sample(times)` evaluates all of them at all times, `(T,) -> (T, n)`, with no
Python loop over times or channels.

Inside a channel's keyed span [t_0, t_last] (closed: at exactly the last key's time the
value is the last key's value) the segment [t_k, t_{k+1}] with h = t_{k+1} − t_k and
u = (t − t_k) / h is

    p(u) = (2u³ − 3u² + 1)·v_k + (u³ − 2u² + u)·h·out_k + (−2u³ + 3u²)·v_{k+1} + (u³ − u²)·h·in_{k+1}

with slopes (value per second) resolved by the loader; it is exact at both keys.
Strictly outside the span the channel's extrapolation applies (`extrap_in` before,
`extrap_out` after), with d = t − t_0 and span = t_last − t_0:

- constant: the first / last key's value;
- linear: v_0 + in_0·(t − t_0) before, v_last + out_last·(t − t_last) after;
- cycle: the value at t_0 + (d mod span);
- cycle_offset: as cycle, plus ⌊d / span⌋·(v_last − v_0) (root travel keeps going);
- bounce: ping-pong, every other period runs backwards.

A single-key channel is constant (cyclic modes degenerate to constant; linear continues
along its tangents).

How it is fast (this runs every frame with one time per character):
- channels whose curve is flat everywhere (one key, or equal values and zero slopes)
  are folded into constants at build time;
- the others are grouped by their pair of extrapolation *classes* (clamp = constant or
  linear, cycle = cycle or cycle_offset, bounce), so inside a group the mode is a
  scalar and costs no per-element selection; constant vs linear and cycle vs
  cycle_offset differ only by per-channel factors (slopes, offsets) that are 0 where
  unused;
- the segment of every (time, channel) pair is found at once by a branchless binary
  search over the group's keys, laid out per channel in power-of-two padded rows of one
  flat table: log2(K) steps of one gather and one compare, no Python loop over times or
  channels, and no per-call allocation beyond a few (T, g) arrays.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .clip import Extrapolation, FloatTrack

__all__ = ["HermitePack", "hermite"]

_CLAMP, _CYCLE, _BOUNCE = range(3)
_CLASS = {
    Extrapolation.CONSTANT: _CLAMP,
    Extrapolation.LINEAR: _CLAMP,
    Extrapolation.CYCLE: _CYCLE,
    Extrapolation.CYCLE_OFFSET: _CYCLE,
    Extrapolation.BOUNCE: _BOUNCE,
}


def hermite(p0, p1, m0, m1, u):
    """The cubic Hermite curve at u in [0, 1] between values p0, p1 with end slopes m0, m1
    already multiplied by the segment length. Exact at u = 0 and u = 1."""
    u2 = u * u
    u3 = u2 * u
    return ((2.0 * u3 - 3.0 * u2 + 1.0) * p0 + (u3 - 2.0 * u2 + u) * m0
            + (3.0 * u2 - 2.0 * u3) * p1 + (u3 - u2) * m1)


@dataclass(frozen=True)
class _Channel:
    """One track's keys, as float64 arrays, and its extrapolation factors."""

    times: np.ndarray
    values: np.ndarray
    tan_in: np.ndarray
    tan_out: np.ndarray
    class_in: int
    class_out: int
    slope_in: float        # in-tangent of the first key when extrap_in is linear, else 0
    slope_out: float       # out-tangent of the last key when extrap_out is linear, else 0
    offset_in: float       # v_last − v_first when extrap_in is cycle_offset, else 0
    offset_out: float

    @classmethod
    def of(cls, track: FloatTrack) -> "_Channel":
        times = np.asarray(track.times, dtype=np.float64).reshape(-1)
        values = np.asarray(track.values, dtype=np.float64).reshape(-1)
        k = times.shape[0]
        if k == 0 or values.shape[0] != k:
            raise ValueError(f"track '{track.name}': needs K >= 1 keys with one value each")
        if k > 1 and not np.all(np.diff(times) > 0):
            raise ValueError(f"track '{track.name}': key times must strictly increase")
        tin, tout = _slopes(track.tan_in, k), _slopes(track.tan_out, k)
        ein, eout = Extrapolation(track.extrap_in), Extrapolation(track.extrap_out)
        cin, cout = _CLASS[ein], _CLASS[eout]
        if k == 1:                      # no span to cycle over
            cin = cout = _CLAMP
        delta = float(values[-1] - values[0])
        return cls(times, values, tin, tout, cin, cout,
                   slope_in=float(tin[0]) if ein is Extrapolation.LINEAR else 0.0,
                   slope_out=float(tout[-1]) if eout is Extrapolation.LINEAR else 0.0,
                   offset_in=delta if ein is Extrapolation.CYCLE_OFFSET and k > 1 else 0.0,
                   offset_out=delta if eout is Extrapolation.CYCLE_OFFSET and k > 1 else 0.0)

    @property
    def is_flat(self) -> bool:
        """Constant everywhere: every key the same value and every slope 0."""
        return bool(np.all(self.values == self.values[0]) and not np.any(self.tan_in)
                    and not np.any(self.tan_out))


@dataclass(frozen=True, eq=False)
class _Group:
    """Channels sharing one (in class, out class) pair. Arrays of shape (g,) per channel,
    and flat per-key tables with a row of `stride` entries per channel."""

    class_in: int
    class_out: int
    columns: np.ndarray      # (g,) output columns
    first: np.ndarray
    last: np.ndarray
    span: np.ndarray
    safe_span: np.ndarray    # span, or 1 where it is 0
    slope_in: np.ndarray
    slope_out: np.ndarray
    offset_in: np.ndarray
    offset_out: np.ndarray
    has_slopes: bool
    has_offsets: bool
    row: np.ndarray          # (g,) flat index of each channel's key 0
    steps: tuple[int, ...]   # binary-search steps, largest first
    search: np.ndarray       # flat: key k of a channel for k <= K−2 (segment starts), +inf after
    t0: np.ndarray           # flat, per segment start k: t_k
    h: np.ndarray            # t_{k+1} − t_k
    p0: np.ndarray           # v_k
    p1: np.ndarray           # v_{k+1}
    m0: np.ndarray           # h · out_k
    m1: np.ndarray           # h · in_{k+1}

    @classmethod
    def build(cls, class_in: int, class_out: int, columns: list[int], channels: list[_Channel]) -> "_Group":
        segments = max(max(ch.times.shape[0] - 1, 1) for ch in channels)
        stride = 1 << max(segments - 1, 0).bit_length()          # power of two >= segments
        g = len(channels)
        search = np.full((g, stride), np.inf)
        tables = {name: np.zeros((g, stride)) for name in ("t0", "h", "p0", "p1", "m0", "m1")}
        tables["h"][:] = 1.0
        for c, ch in enumerate(channels):
            times, values, tin, tout = ch.times, ch.values, ch.tan_in, ch.tan_out
            if times.shape[0] == 1:
                # One flat segment [t0, t0 + 1]; time is clamped to t0, so u = 0.
                times = np.array([times[0], times[0] + 1.0])
                values = np.array([values[0], values[0]])
                tin = tout = np.zeros(2)
            s = times.shape[0] - 1
            h = np.diff(times)
            search[c, :s] = times[:-1]
            tables["t0"][c, :s] = times[:-1]
            tables["h"][c, :s] = h
            tables["p0"][c, :s] = values[:-1]
            tables["p1"][c, :s] = values[1:]
            tables["m0"][c, :s] = h * tout[:-1]
            tables["m1"][c, :s] = h * tin[1:]
        first = np.array([ch.times[0] for ch in channels])
        last = np.array([ch.times[-1] for ch in channels])
        span = last - first

        def per(attr: str) -> np.ndarray:
            return np.array([getattr(ch, attr) for ch in channels])

        steps = []
        step = stride // 2
        while step >= 1:
            steps.append(step)
            step //= 2
        return cls(
            class_in=class_in, class_out=class_out, columns=np.asarray(columns, dtype=np.intp),
            first=first, last=last, span=span, safe_span=np.where(span > 0, span, 1.0),
            slope_in=per("slope_in"), slope_out=per("slope_out"),
            offset_in=per("offset_in"), offset_out=per("offset_out"),
            has_slopes=any(ch.slope_in or ch.slope_out for ch in channels),
            has_offsets=any(ch.offset_in or ch.offset_out for ch in channels),
            row=np.arange(g, dtype=np.intp) * stride, steps=tuple(steps), search=search.reshape(-1),
            **{name: table.reshape(-1) for name, table in tables.items()},
        )

    # -- sampling ------------------------------------------------------------------------
    def sample(self, t: np.ndarray) -> np.ndarray:
        """Values (T, g) at times t of shape (T, 1)."""
        local, extra = self._local_time(t)
        value = self._interpolate(local)
        if extra is not None:
            value += extra
        return value

    def _local_time(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Each (time, channel) mapped into the channel's span, and the additive term of
        linear continuation and cycle offsets (None when there is none)."""
        first, last = self.first, self.last
        if self.class_in == _CLAMP and self.class_out == _CLAMP:
            local = np.clip(t, first, last)
            if not self.has_slopes:
                return local, None
            extra = np.minimum(t - first, 0.0)
            extra *= self.slope_in
            after = np.maximum(t - last, 0.0)
            after *= self.slope_out
            extra += after
            return local, extra
        d = t - first
        before = d < 0.0
        after = t > last
        outside = before | after
        periods = d / self.safe_span
        np.floor(periods, out=periods)
        periods *= outside                                   # 0 inside the span
        phase = periods * self.span
        np.subtract(d, phase, out=phase)
        np.clip(phase, 0.0, self.span, out=phase)            # rounding at period ends
        if _BOUNCE in (self.class_in, self.class_out):
            odd = np.floor(periods * 0.5) * 2.0 != periods
            if self.class_in != self.class_out:
                odd &= before if self.class_in == _BOUNCE else after
            np.subtract(self.span, phase, out=phase, where=odd)
        local = phase
        local += first
        np.copyto(local, t, where=~outside)                  # exact times inside the span
        if self.class_in == _CLAMP:
            np.copyto(local, np.broadcast_to(first, local.shape), where=before)
        if self.class_out == _CLAMP:
            np.copyto(local, np.broadcast_to(last, local.shape), where=after)
        extra = None
        if self.has_offsets:
            extra = np.where(before, self.offset_in, self.offset_out) * periods
        if self.has_slopes:
            slopes = np.where(before, self.slope_in * d, 0.0) if self.class_in == _CLAMP else 0.0
            if self.class_out == _CLAMP:
                slopes = slopes + np.where(after, self.slope_out * (t - last), 0.0)
            extra = slopes if extra is None else extra + slopes
        return local, extra

    def _interpolate(self, local: np.ndarray) -> np.ndarray:
        """Hermite values at `local` (T, g), every entry inside its channel's span."""
        seg = np.broadcast_to(self.row, local.shape).copy()
        if self.steps:
            probe = np.empty_like(seg)
            key = np.empty_like(local)
            hit = np.empty(local.shape, dtype=bool)
            for step in self.steps:                          # log2(K) steps, not a loop over data
                np.add(seg, step, out=probe)
                np.take(self.search, probe, out=key)
                np.less_equal(key, local, out=hit)
                np.add(seg, step, out=seg, where=hit)
        u = local - self.t0[seg]
        u /= self.h[seg]
        np.clip(u, 0.0, 1.0, out=u)
        v = 1.0 - u
        # Hermite basis in factored form: (1−w)·p0 + w·p1 + u·v²·m0 − u²·v·m1, w = u²(3 − 2u).
        uv = u * v
        w = 3.0 - 2.0 * u
        w *= u
        w *= u
        out = self.p1[seg]
        out *= w
        np.subtract(1.0, w, out=w)
        w *= self.p0[seg]
        out += w
        tan = self.m0[seg]
        tan *= v
        tan -= u * self.m1[seg]
        tan *= uv
        out += tan
        return out


@dataclass(frozen=True, eq=False)
class HermitePack:
    """All Hermite tracks of one clip, ready for batch sampling. Build with `build`;
    `sample` is the hot path. Columns follow the order of the tracks given to `build`."""

    names: tuple[str, ...]
    flat_columns: np.ndarray     # channels constant everywhere
    flat_values: np.ndarray
    groups: tuple[_Group, ...]
    direct: bool                 # one group holds every column in order: return it as is

    @property
    def num_tracks(self) -> int:
        return len(self.names)

    @classmethod
    def build(cls, tracks: Sequence[FloatTrack]) -> "HermitePack":
        """Pack `tracks`: each with K >= 1 strictly increasing key times and numeric
        `tan_in`/`tan_out` slopes (None means flat)."""
        channels = [_Channel.of(t) for t in tracks]
        flat = [c for c, ch in enumerate(channels) if ch.is_flat]
        by_class: dict[tuple[int, int], list[int]] = {}
        for c, ch in enumerate(channels):
            if not ch.is_flat:
                by_class.setdefault((ch.class_in, ch.class_out), []).append(c)
        groups = tuple(_Group.build(ci, co, cols, [channels[c] for c in cols])
                       for (ci, co), cols in sorted(by_class.items()))
        direct = (not flat and len(groups) == 1 and list(groups[0].columns) == list(range(len(tracks))))
        return cls(
            names=tuple(t.name for t in tracks),
            flat_columns=np.asarray(flat, dtype=np.intp),
            flat_values=np.array([channels[c].values[0] for c in flat], dtype=np.float64),
            groups=groups, direct=direct,
        )

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Every channel at every time: `times` (T,) seconds → (T, n) float64."""
        t = np.asarray(times, dtype=np.float64).reshape(-1, 1)
        if self.direct:
            return self.groups[0].sample(t)
        out = np.empty((t.shape[0], len(self.names)))
        if self.flat_columns.size:
            out[:, self.flat_columns] = self.flat_values
        for group in self.groups:                            # a handful of extrapolation classes
            out[:, group.columns] = group.sample(t)
        return out


def _slopes(tangents: np.ndarray | None, k: int) -> np.ndarray:
    if tangents is None:
        return np.zeros(k)
    out = np.asarray(tangents, dtype=np.float64).reshape(-1)
    if out.shape[0] != k:
        raise ValueError(f"expected {k} tangents, got {out.shape[0]}")
    return out
