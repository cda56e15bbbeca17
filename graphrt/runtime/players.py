"""Clip players: time advance, end behaviour and marker crossings as batch functions.

A player's state is three (B,) arrays kept by the instance set (`PlayerState`):

- ``loops`` (int64): whole cycles played (looping players; 0 otherwise),
- ``phase`` (float64): clip seconds from the clip's start, in [0, d) for `loop` and in
  [0, d] for the other end modes (d = clip duration),
- ``stopped`` (bool): a `stop` player past its end (its weight is 0).

The player's unrolled time is ``loops·d + phase``, kept as the pair so that an hour of
looping loses no precision: phase never grows past d. The clip is evaluated at
``clip.start + phase`` (BVH, glTF, cuts: they cycle as a whole) or at
``clip.start + loops·d + phase`` (`.anim` clips that extrapolate, e.g. cycle_offset
root travel); `unrolled_time` gives the latter.

**Time and frames.** Update k covers the wall-clock interval (t_{k−1}, t_k] with
``t_k = k·dt`` computed from k, never by summing dt. The caller passes the interval's
length ``dt = t_k − t_{k−1}`` (`frame_interval(k, dt)` computes both ends; their
difference is exact, so the lengths telescope to t_k exactly). A player that entered
its state in the middle of the update gets the rest of the interval, a (B,) array.

**Advance.** The clip time moves by ``rate·dt`` (negative rate plays backwards; paused
and stopped players do not move). End modes:

| end | reaching the end (forward: d; backwards: 0) |
|---|---|
| `loop` | wraps (``loops`` ± 1 per wrap, any number per update), no end reported |
| `hold` | stays at the end frame; the end is reported |
| `stop` | stays there and `stopped` becomes True (weight 0); the end is reported |
| `event` | stays at the end frame; the end is reported for the caller to send the event (default ``END``) |

The end is reached when the clip time crosses it during the update — a player that
already sits at its end does not reach it again. For the end the result gives the exact
wall-clock offset τ within the interval (seconds from its start; NaN when not reached)
and ``remaining = dt − τ``, the time the caller carries into the next state.

**Markers.** Every marker time m (clip seconds) crossed during the update is reported
once per crossing, as arrays (instance, marker index, offset) sorted by instance then
offset. Forward play crosses the markers in (t_old, t_new]; backward play those in
[t_new, t_old) — the marker at the time the player starts from is not crossed (the
previous update did), the one it arrives at is. Looping players cross markers again
after each wrap (a marker at d is the one at 0), several times in one long update if it
spans several cycles. The test is done on the exact (loops, phase) pairs, so a marker is
never lost or doubled between two updates.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

import numpy as np

__all__ = ["EndMode", "PlayerState", "MarkerHits", "Advance", "advance", "crossings",
           "frame_interval", "unrolled_time", "normalized_phase", "loop_phase"]


class EndMode(str, Enum):
    LOOP = "loop"
    HOLD = "hold"
    STOP = "stop"
    EVENT = "event"


@dataclass(frozen=True, eq=False)
class PlayerState:
    """(B,) arrays of one player node over the instances (see the module docstring)."""

    loops: np.ndarray      # int64
    phase: np.ndarray      # float64
    stopped: np.ndarray    # bool

    @classmethod
    def start(cls, batch: int, duration: float, end_mode: EndMode | str = EndMode.LOOP,
              start=0.0) -> "PlayerState":
        """Players at clip time `start` (scalar or (B,)): wrapped into [0, d) for `loop`,
        clamped to [0, d] otherwise."""
        end_mode = EndMode(end_mode)
        t = np.broadcast_to(np.asarray(start, dtype=np.float64), (batch,)).copy()
        loops = np.zeros(batch, dtype=np.int64)
        if duration > 0 and end_mode is EndMode.LOOP:
            n = np.floor(t / duration)
            t -= n * duration
            loops += n.astype(np.int64)
            over = t >= duration
            t[over] -= duration
            loops[over] += 1
        else:
            t = np.clip(t, 0.0, max(duration, 0.0))
        return cls(loops, t, np.zeros(batch, dtype=bool))

    def take(self, index) -> "PlayerState":
        return PlayerState(self.loops[index], self.phase[index], self.stopped[index])

    def copy(self) -> "PlayerState":
        return PlayerState(self.loops.copy(), self.phase.copy(), self.stopped.copy())


@dataclass(frozen=True, eq=False)
class MarkerHits:
    """Crossed markers: (E,) arrays, sorted by instance then offset."""

    instance: np.ndarray   # intp
    marker: np.ndarray     # intp, index into the marker times given
    offset: np.ndarray     # float64, wall seconds from the interval start, in [0, dt]

    @classmethod
    def none(cls) -> "MarkerHits":
        return cls(np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros(0))

    def __len__(self) -> int:
        return int(self.instance.shape[0])


@dataclass(frozen=True, eq=False)
class Advance:
    """Result of `advance`: the new state and what happened during the update."""

    state: PlayerState
    end_offset: np.ndarray   # (B,) wall seconds from the interval start at which the end was reached; NaN if not
    remaining: np.ndarray    # (B,) dt − end_offset where the end was reached, else 0
    wraps: np.ndarray        # (B,) int64 loop wraps during the update (negative backwards)
    markers: MarkerHits
    end_event: str | None = None   # the event name for end mode `event`

    @property
    def ended(self) -> np.ndarray:
        """(B,) bool: the end was reached during this update."""
        return ~np.isnan(self.end_offset)


_NO_HITS = MarkerHits.none()
# The clip ufunc np.clip ends in, without its two Python layers; the same results.
_clip = getattr(getattr(np, "_core", None), "umath", None)
_clip = getattr(_clip, "clip", None) or np.clip
_MODES = {m.value: m for m in EndMode}
_CONSTANTS: dict[tuple[int, float], np.ndarray] = {}


def _constant(batch: int, value: float) -> np.ndarray:
    """A shared read-only (B,) array of `value` (results that are the same every update)."""
    key = (batch, value if value == value else "nan")
    arr = _CONSTANTS.get(key)
    if arr is None:
        if len(_CONSTANTS) > 64:
            _CONSTANTS.clear()
        arr = np.full(batch, value)
        arr.flags.writeable = False
        _CONSTANTS[key] = arr
    return arr


def frame_interval(k: int, dt: float) -> tuple[float, float]:
    """Wall-clock ends ``((k−1)·dt, k·dt)`` of update k (1-based), each computed from k."""
    return (k - 1) * dt, k * dt


def unrolled_time(state: PlayerState, duration: float) -> np.ndarray:
    """``loops·d + phase``: the player's time since its clip start, unwrapped (float64)."""
    return state.loops * float(duration) + state.phase


def normalized_phase(state: PlayerState, duration: float) -> np.ndarray:
    """``phase / d`` in [0, 1] (the expression language's `phase`); 0 for d = 0."""
    if duration <= 0:
        return np.zeros_like(state.phase)
    return state.phase / float(duration)


def _vec(x, batch: int, dtype=np.float64) -> np.ndarray:
    a = np.asarray(x, dtype=dtype)
    return np.full(batch, a, dtype=dtype) if a.ndim == 0 else a.reshape(batch)


def loop_phase(raw: np.ndarray, d, inv_d) -> tuple[np.ndarray, np.ndarray]:
    """(whole periods n, phase in [0, d)) of an unrolled looping time `raw`: n = ⌊raw/d⌋
    through `inv_d` = 1/d, then two branch-free corrections, because rounding can leave
    the phase a hair below 0 or on d (1/d may misplace n by one). A correction no element
    needs is skipped: adding 0·d leaves every phase as it is (raw − n·d is never −0), and
    a count costs a fifth of the three calls it saves."""
    n = np.floor(raw * inv_d)
    phase = raw - n * d
    under = phase < 0.0
    if np.count_nonzero(under):
        n -= under
        phase += under * d
    over = phase >= d
    if np.count_nonzero(over):
        n += over
        phase -= over * d
    return n, phase


def advance(state: PlayerState, rate, dt, duration: float, end_mode: EndMode | str = EndMode.LOOP, *,
            paused=None, markers=None, event: str = "END") -> Advance:
    """Advance players by the update's wall-clock length `dt` (scalar or (B,)) at `rate`
    (scalar or (B,); clip seconds per second). `markers` are marker times (clip seconds,
    any order). Pure: `state` is not modified. See the module docstring for the rules."""
    end_mode = _MODES.get(end_mode) or EndMode(end_mode)
    batch = state.phase.shape[0]
    d = float(duration)
    rate_v = np.asarray(rate, dtype=np.float64)
    step = rate_v * dt
    if step.shape != (batch,):
        step = np.broadcast_to(step, (batch,))
    stopped = state.stopped
    if paused is not None:
        frozen = stopped | np.asarray(paused, dtype=bool)
    else:
        frozen = stopped
    if np.count_nonzero(frozen):
        step = np.where(frozen, 0.0, step)
        moving = ~frozen
    else:
        moving = None
    phase = state.phase
    loops = state.loops

    if d <= 0.0:
        # A zero-length clip sits at its end: non-looping players reach it at offset 0
        # of their first update (loops marks it as done).
        end_offset = np.full(batch, np.nan)
        new_stopped = stopped
        if end_mode is not EndMode.LOOP:
            first = loops == 0
            if moving is not None:
                first &= moving
            end_offset[first] = 0.0
            loops = np.where(first, 1, loops)
            if end_mode is EndMode.STOP:
                new_stopped = stopped | first
        new_state = PlayerState(loops, np.zeros(batch), new_stopped)
        wraps = np.zeros(batch, dtype=np.int64)
    elif end_mode is EndMode.LOOP:
        n, new_phase = loop_phase(phase + step, d, 1.0 / d)
        wraps = n.astype(np.int64)
        new_state = PlayerState(loops + wraps, new_phase, stopped)
        end_offset = None
    else:
        raw = phase + step
        fwd_end = (step > 0) & (phase < d) & (raw >= d)
        back_end = (step < 0) & (phase > 0) & (raw <= 0)
        ended = fwd_end | back_end
        end_offset = None     # nobody reached the end: the shared NaN / 0 results below
        if np.count_nonzero(ended):
            end_offset = np.full(batch, np.nan)
            speed = np.abs(np.broadcast_to(rate_v, (batch,)))[ended]
            dist = np.where(fwd_end, d - phase, phase)[ended]
            limit = np.broadcast_to(np.asarray(dt, dtype=np.float64), (batch,))[ended]
            end_offset[ended] = np.minimum(dist / speed, limit)
        new_phase = _clip(raw, 0.0, d)
        new_stopped = stopped | ended if end_mode is EndMode.STOP else stopped
        new_state = PlayerState(loops, new_phase, new_stopped)
        wraps = np.zeros(batch, dtype=np.int64)

    if end_offset is None:
        end_offset = _constant(batch, np.nan)
        remaining = _constant(batch, 0.0)
    else:
        ended = ~np.isnan(end_offset)
        remaining = np.zeros(batch)
        if ended.any():
            remaining[ended] = (np.broadcast_to(np.asarray(dt, dtype=np.float64), (batch,))[ended]
                                - end_offset[ended])
    hits = _NO_HITS
    if markers is not None and d > 0.0 and len(markers):
        hits = crossings(state, new_state, markers, d, np.abs(np.broadcast_to(rate_v, (batch,))),
                         loop=end_mode is EndMode.LOOP, dt=dt)
    return Advance(new_state, end_offset, remaining, wraps, hits,
                   event if end_mode is EndMode.EVENT else None)


def crossings(old: PlayerState, new: PlayerState, markers, duration: float, speed, *, loop: bool,
              dt=None) -> MarkerHits:
    """Markers crossed going from `old` to `new` (same instances), direction taken from
    the two states. `speed` (B,) = |rate| turns clip distance into wall time (offset =
    distance / speed, clipped to [0, dt] when `dt` is given); rows with speed 0 report
    offset 0. Also usable for synced players whose new phase was set by `graphrt.runtime.sync`."""
    d = float(duration)
    m = np.asarray(markers, dtype=np.float64).reshape(-1)
    batch = old.phase.shape[0]
    if m.size == 0 or batch == 0 or d <= 0.0:
        return MarkerHits.none()
    order = np.argsort(m, kind="stable")
    m_sorted = m[order]
    if loop:
        m_sorted = np.mod(m_sorted, d)
        m_sorted[m_sorted >= d] = 0.0
    l0, p0 = old.loops.astype(np.int64), old.phase
    l1, p1 = new.loops.astype(np.int64), new.phase
    fwd = (l1 > l0) | ((l1 == l0) & (p1 > p0))
    back = (l1 < l0) | ((l1 == l0) & (p1 < p0))
    rows = np.flatnonzero(fwd | back)
    if rows.size == 0:
        return MarkerHits.none()
    f = fwd[rows][:, None]
    L0, P0, L1, P1 = l0[rows][:, None], p0[rows][:, None], l1[rows][:, None], p1[rows][:, None]
    mm = m_sorted[None, :]
    # Marker occurrences are the pairs (j, m) (cycle j, time m), ordered lexicographically.
    # Forward: (L0, P0) < (j, m) <= (L1, P1); backward: (L1, P1) <= (j, m) < (L0, P0).
    j_first = np.where(f, L0 + (mm <= P0), L1 + (mm < P1))
    j_last = np.where(f, L1 - (mm > P1), L0 - (mm >= P0))
    count = np.maximum(j_last - j_first + 1, 0)
    if not loop:
        count = np.minimum(count, 1)
    if not count.any():
        return MarkerHits.none()
    r_idx, k_idx = np.nonzero(count)
    c = count[r_idx, k_idx]
    inst_rows = np.repeat(r_idx, c)
    kk = np.repeat(k_idx, c)
    starts = np.repeat(np.cumsum(c) - c, c)
    j_off = np.arange(inst_rows.size) - starts
    forward = f[inst_rows, 0]
    j = np.where(forward, j_first[inst_rows, kk] + j_off, j_last[inst_rows, kk] - j_off)
    dist = np.abs((j - L0[inst_rows, 0]) * d + (m_sorted[kk] - P0[inst_rows, 0]))
    spd = np.abs(np.asarray(speed, dtype=np.float64).reshape(-1)) if np.ndim(speed) else np.full(batch, abs(float(speed)))
    spd = spd[rows][inst_rows]
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(spd > 0, dist / spd, 0.0)
    instance = rows[inst_rows]
    if dt is not None:
        offset = np.minimum(offset, _vec(dt, batch)[instance])
    order_hits = np.lexsort((offset, instance))
    return MarkerHits(instance[order_hits].astype(np.intp), order[kk][order_hits].astype(np.intp),
                      offset[order_hits])
