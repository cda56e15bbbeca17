"""Cubic Hermite float tracks with per-channel extrapolation, sampled batch-wise.

`HermitePack.build(tracks)` packs every HERMITE `FloatTrack` of a clip once;
`pack.sample(times)` evaluates all of them at all times, `(T,) -> (T, n)`, with no
Python loop over times or channels.

Inside a channel's keyed span [t_0, t_last] (closed: at exactly the last key's time the
value is the last key's value) the segment [t_k, t_{k+1}] with h = t_{k+1} − t_k and
u = (t − t_k) / h is

    p(u) = (2u³ − 3u² + 1)·v_k + (u³ − 2u² + u)·h·out_k + (−2u³ + 3u²)·v_{k+1} + (u³ − u²)·h·in_{k+1}

with slopes (value per second) resolved by the loader. It is evaluated as the cubic
c3·u³ + c2·u² + c1·u + c0 of each segment, always at u in [0, 1) with the last key as a
segment of its own, so the value at every key's time (the last included) is exactly that
key's value.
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
- inside a group, channels keyed at the same times (authored clips key many channels
  together) share one *key set*: the extrapolated local time, the segment and its u are
  computed once per key set, on (T, u) arrays;
- the segment of every (time, key set) pair is found at once by a branchless binary
  search over the key sets' times, laid out in power-of-two padded rows of one flat
  table: log2(K) steps of one gather and one compare; then per channel four coefficient
  gathers and a Horner evaluation in place. No Python loop over times or channels.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from .clip import Extrapolation, FloatTrack

if TYPE_CHECKING:
    from .runtime.backend import Kernels

__all__ = ["HermitePack"]

_CLAMP, _CYCLE, _BOUNCE = range(3)
_CLASS = {
    Extrapolation.CONSTANT: _CLAMP,
    Extrapolation.LINEAR: _CLAMP,
    Extrapolation.CYCLE: _CYCLE,
    Extrapolation.CYCLE_OFFSET: _CYCLE,
    Extrapolation.BOUNCE: _BOUNCE,
}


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
    def first(self) -> float:
        return float(self.times[0])

    @property
    def last(self) -> float:
        return float(self.times[-1])

    @property
    def is_flat(self) -> bool:
        """Constant everywhere: every key the same value and every slope 0."""
        return bool(np.all(self.values == self.values[0]) and not np.any(self.tan_in)
                    and not np.any(self.tan_out))


@dataclass(frozen=True, eq=False)
class _Group:
    """Channels sharing one (in class, out class) pair.

    Their distinct key-time sets ("key sets": authored clips key many channels at the
    same times) carry everything that depends on time only — the extrapolated local
    time, the segment and its parameter u — computed on (T, u) arrays. Per channel
    remain four gathers of cubic coefficients and a Horner evaluation, done in place.

    Segment k of a key set spans [t_k, t_{k+1}); its last key K−1 is a segment of its
    own with u = 0 and constant value v_{K−1}. So every key, the last included, is hit
    at u = 0 and its value is exact.

    Key-set arrays have shape (u,) and flat tables a row of `stride` entries per key set;
    channel arrays have shape (g,) and flat tables a row of `stride` entries per channel.
    """

    class_in: int
    class_out: int
    columns: np.ndarray      # (g,) output columns
    keyset: np.ndarray       # (g,) key set of each channel
    gather: bool             # key sets are not one per channel (nor one for all): gather columns
    first: np.ndarray        # (u,) first / last key time of each key set
    last: np.ndarray
    span: np.ndarray
    safe_span: np.ndarray    # span, or 1 where it is 0
    steps: tuple[int, ...]   # binary-search steps, largest first
    ks_row: np.ndarray       # (u,) flat index of each key set's key 0
    search: np.ndarray       # flat per key set: t_0 … t_{K−1}, then +inf
    seg_t0: np.ndarray       # flat per key set: segment start t_k
    seg_inv: np.ndarray      # 1 / (t_{k+1} − t_k); 0 for the last key's segment
    ch_row: np.ndarray       # (g,) flat index of each channel's segment 0
    coef: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]   # flat per channel: c3, c2, c1, c0
    # Channels with a linear side: their columns in the group, first/last key, end slopes
    # (0 on a side that is not linear).
    sloped: np.ndarray
    sloped_first: np.ndarray
    sloped_last: np.ndarray
    slope_in: np.ndarray
    slope_out: np.ndarray
    # Channels with a cycle_offset side: their columns, key sets and offsets per period.
    offset: np.ndarray
    offset_keyset: np.ndarray
    offset_in: np.ndarray
    offset_out: np.ndarray

    @classmethod
    def build(cls, class_in: int, class_out: int, columns: list[int], channels: list[_Channel]) -> "_Group":
        sets: dict[bytes, int] = {}
        keyset = np.array([sets.setdefault(ch.times.tobytes(), len(sets)) for ch in channels], dtype=np.intp)
        set_times: list[np.ndarray] = [np.empty(0)] * len(sets)
        for ch, k in zip(channels, keyset):
            set_times[k] = ch.times
        stride = 1 << max(max(t.shape[0] for t in set_times) - 1, 0).bit_length()   # >= keys
        u, g = len(set_times), len(channels)
        search = np.full((u, stride), np.inf)
        seg_t0 = np.zeros((u, stride))
        seg_inv = np.zeros((u, stride))
        for k, times in enumerate(set_times):
            n = times.shape[0]
            search[k, :n] = seg_t0[k, :n] = times
            seg_inv[k, :n - 1] = 1.0 / np.diff(times)
        coef = np.zeros((4, g, stride))
        for c, ch in enumerate(channels):
            coef[:, c, :ch.times.shape[0]] = _cubic_coefficients(ch)
        set_first = np.array([t[0] for t in set_times])
        set_last = np.array([t[-1] for t in set_times])
        span = set_last - set_first
        steps = []
        step = stride // 2
        while step >= 1:
            steps.append(step)
            step //= 2

        def per(attr: str) -> np.ndarray:
            return np.array([getattr(ch, attr) for ch in channels])

        sloped = np.flatnonzero((per("slope_in") != 0) | (per("slope_out") != 0))
        offset = np.flatnonzero((per("offset_in") != 0) | (per("offset_out") != 0))

        return cls(
            class_in=class_in, class_out=class_out, columns=np.asarray(columns, dtype=np.intp),
            keyset=keyset, gather=not (u == g or u == 1),
            first=set_first, last=set_last, span=span, safe_span=np.where(span > 0, span, 1.0),
            steps=tuple(steps), ks_row=np.arange(u, dtype=np.intp) * stride,
            search=search.reshape(-1), seg_t0=seg_t0.reshape(-1), seg_inv=seg_inv.reshape(-1),
            ch_row=np.arange(g, dtype=np.intp) * stride,
            coef=tuple(np.ascontiguousarray(c.reshape(-1)) for c in coef),
            sloped=sloped, sloped_first=per("first")[sloped], sloped_last=per("last")[sloped],
            slope_in=per("slope_in")[sloped], slope_out=per("slope_out")[sloped],
            offset=offset, offset_keyset=keyset[offset],
            offset_in=per("offset_in")[offset], offset_out=per("offset_out")[offset],
        )

    # -- sampling ------------------------------------------------------------------------
    def sample(self, t: np.ndarray) -> np.ndarray:
        """Values (T, g) at times t of shape (T, 1)."""
        local, periods, before, after = self._local_time(t)
        seg, u = self._segments(local)
        if self.gather:          # key-set columns → channel columns (np.take keeps C order)
            seg = seg.take(self.keyset, axis=1)
            u = u.take(self.keyset, axis=1)
        index = seg + self.ch_row
        c3, c2, c1, c0 = self.coef
        value = c3[index]
        term = np.empty_like(value)
        for c in (c2, c1, c0):                               # Horner: ((c3·u + c2)·u + c1)·u + c0
            value *= u
            c.take(index, out=term)
            value += term
        if self.offset.size:                                 # cycle_offset: whole periods of travel
            ks = self.offset_keyset
            per_period = np.where(before[:, ks], self.offset_in, self.offset_out)
            value[:, self.offset] += periods[:, ks] * per_period      # periods is 0 inside the span
        if self.sloped.size:                                 # linear: continue along the end slopes
            value[:, self.sloped] += (np.minimum(t - self.sloped_first, 0.0) * self.slope_in
                                      + np.maximum(t - self.sloped_last, 0.0) * self.slope_out)
        return value

    def _local_time(self, t: np.ndarray):
        """Each (time, key set) mapped into the key set's span (T, u); for cyclic groups
        also the signed whole periods outside the span and the before / after masks
        (None for clamp groups)."""
        first, last = self.first, self.last
        if self.class_in == _CLAMP and self.class_out == _CLAMP:
            return np.minimum(np.maximum(t, first), last), None, None, None
        d = t - first
        before = d < 0.0
        after = t > last
        outside = before | after
        periods = d / self.safe_span
        np.floor(periods, out=periods)
        periods *= outside                                   # 0 inside the span
        phase = periods * self.span
        np.subtract(d, phase, out=phase)
        np.maximum(phase, 0.0, out=phase)                    # rounding at period ends
        np.minimum(phase, self.span, out=phase)
        if _BOUNCE in (self.class_in, self.class_out):
            odd = np.floor(periods * 0.5) * 2.0 != periods
            if self.class_in != self.class_out:
                odd &= before if self.class_in == _BOUNCE else after
            np.subtract(self.span, phase, out=phase, where=odd)
        local = phase
        local += first
        np.copyto(local, t, where=~outside)                  # exact times inside the span
        if self.class_in == _CLAMP:
            np.copyto(local, first, where=before)
        if self.class_out == _CLAMP:
            np.copyto(local, last, where=after)
        return local, periods, before, after

    def _segments(self, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment index (relative to its key set's row) and u in [0, 1) for `local` (T, u):
        a branchless binary search, log2(K) steps of one gather and one compare."""
        seg = np.empty(local.shape, dtype=np.intp)
        seg[...] = self.ks_row
        if self.steps:
            probe = np.empty_like(seg)
            key = np.empty_like(local)
            hit = np.empty(local.shape, dtype=bool)
            for step in self.steps:                          # log2(K) steps, not a loop over data
                np.add(seg, step, out=probe)
                self.search.take(probe, out=key)
                np.less_equal(key, local, out=hit)
                np.copyto(seg, probe, where=hit)
        u = local - self.seg_t0.take(seg)
        u *= self.seg_inv.take(seg)
        np.maximum(u, 0.0, out=u)
        np.minimum(u, 1.0, out=u)
        seg -= self.ks_row
        return seg, u


def _cubic_coefficients(ch: _Channel) -> np.ndarray:
    """(4, K) coefficients c3, c2, c1, c0 of each key's segment in u: the Hermite curve
    ``c3·u³ + c2·u² + c1·u + c0``; the last key's segment is the constant v_{K−1}."""
    k = ch.times.shape[0]
    out = np.zeros((4, k))
    out[3] = ch.values
    if k > 1:
        h = np.diff(ch.times)
        p0, p1 = ch.values[:-1], ch.values[1:]
        m0, m1 = h * ch.tan_out[:-1], h * ch.tan_in[1:]
        out[0, :-1] = 2.0 * (p0 - p1) + m0 + m1
        out[1, :-1] = 3.0 * (p1 - p0) - 2.0 * m0 - m1
        out[2, :-1] = m0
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

    def sample(self, times: np.ndarray, kernels: Kernels | None = None) -> np.ndarray:
        """Every channel at every time: `times` (T,) seconds → (T, n) float64.
        `kernels` (graphrt.runtime.backend.Kernels) samples the pack in compiled code
        when it has a `sample_hermite` entry that takes the case."""
        t = np.asarray(times, dtype=np.float64).reshape(-1, 1)
        fast = getattr(kernels, "sample_hermite", None)
        if fast is not None:
            done = fast(self, t.reshape(-1))
            if done is not None:
                return done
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
