"""Players advanced in one compiled call each (numba backend).

- `advance_block`: a scope's block of plain looping players.
  `graphrt.runtime.advance._advance_block` advances k looping players for n rows with
  about a dozen numpy calls (gather, ``raw = t + r·(dt − start)``, `players.loop_phase`'s
  floor and corrections, four scatters); this kernel does the same per element.
- `advance_clamped`: one player that holds, stops or sends an event at its clip's end
  (`players.advance` of those modes and `_advance_player`'s writes: ~25 numpy calls).

At small n those calls are the cost. The same IEEE operations in the same order
(``n = ⌊raw·(1/d)⌋``, ``phase = raw − n·d``, then the two corrections; the end offset
``min(distance / |rate|, dt − start)``), so player times, loop counts, rates, flags and
end offsets are bit for bit the numpy ones.
"""
from __future__ import annotations

import numba
import numpy as np

from . import refresh_kernel_cache
from ._math import JIT

refresh_kernel_cache()      # before any kernel loads from numba's cache (see graphrt.fast)

__all__ = ["advance_block", "advance_clamped"]


def advance_block(p_time: np.ndarray, p_loops: np.ndarray, p_rate: np.ndarray, p_at: np.ndarray,
                  players: np.ndarray, rows: np.ndarray, start: np.ndarray, rates: np.ndarray,
                  durations: np.ndarray, inverse: np.ndarray, dt: float) -> None:
    """Advance looping players `players` (k,) intp for `rows` (n,) intp from offsets
    `start` (n,) over the update of length `dt`, at `rates` (k, 1) or (k, n), with clip
    `durations` and `inverse` = 1/duration (k, 1): writes the (players, instances) state
    arrays p_time, p_loops, p_rate and p_at in place."""
    _advance_kernel(p_time, p_loops, p_rate, p_at, players, rows, start, rates, durations, inverse, float(dt))


@numba.njit(**JIT)
def _advance_kernel(p_time, p_loops, p_rate, p_at, players, rows, start, rates, durations, inverse, dt):
    per_row = rates.shape[1] != 1
    for j in range(players.shape[0]):
        p = players[j]
        d = durations[j, 0]
        inv = inverse[j, 0]
        for r in range(rows.shape[0]):
            i = rows[r]
            rate = rates[j, r] if per_row else rates[j, 0]
            raw = p_time[p, i] + rate * (dt - start[r])
            n = np.floor(raw * inv)
            phase = raw - n * d
            if phase < 0.0:          # rounding: a hair below 0 …
                n -= 1.0
                phase += d
            if phase >= d:           # … or on d (1/d may misplace n by one)
                n += 1.0
                phase -= d
            p_time[p, i] = phase
            p_loops[p, i] += np.int64(n)
            p_rate[p, i] = rate
            p_at[p, i] = dt


def advance_clamped(p_time: np.ndarray, p_done: np.ndarray, p_rate: np.ndarray, p_at: np.ndarray, player: int,
                    rows: np.ndarray, start: np.ndarray, rate: np.ndarray, dt: float, duration: float,
                    stop: bool, end_offset: np.ndarray) -> int:
    """Advance one non-looping player (`players.advance` with end mode hold, stop or
    event; clip duration > 0, no markers, no root motion) for `rows` from offsets
    `start` over the update of length `dt` at `rate` (n,): writes its row of p_time,
    p_done (`stop`: reaching the end stops it), p_rate and p_at, and `end_offset` (n,):
    seconds after `start` at which the end was reached, NaN where it was not. Loop
    counts do not change. Returns how many rows reached the end."""
    return _clamped_kernel(p_time, p_done, p_rate, p_at, player, rows, start, rate, float(dt), float(duration),
                           stop, end_offset)


@numba.njit(**JIT)
def _clamped_kernel(p_time, p_done, p_rate, p_at, p, rows, start, rate, dt, d, stop, end_offset):
    ended = 0
    for r in range(rows.shape[0]):
        i = rows[r]
        phase = p_time[p, i]
        stopped = p_done[p, i]
        span = dt - start[r]
        step = 0.0 if stopped else rate[r] * span
        raw = phase + step
        fwd = step > 0 and phase < d and raw >= d
        back = step < 0 and phase > 0 and raw <= 0
        if fwd or back:
            dist = d - phase if fwd else phase
            t = dist / abs(rate[r])
            end_offset[r] = t if t <= span or np.isnan(t) else span      # np.minimum(t, span)
            ended += 1
            if stop:
                stopped = True
        else:
            end_offset[r] = np.nan
        p_time[p, i] = 0.0 if raw < 0.0 else d if raw > d else raw      # np.clip(raw, 0, d)
        p_done[p, i] = stopped
        p_rate[p, i] = rate[r]
        p_at[p, i] = dt
    return ended
