"""Phase-locked players (`sync: true` on a dissolve or blendspace): batched formulas.

The lecture's pair (walk ↔ run, durations d, sync offsets o, dissolve factor f):

    t_run  = ((t_walk − o_walk) / d_walk · d_run + o_run) mod d_run
    r_walk = lerp(f, 1, d_walk / d_run)
    r_run  = lerp(f, d_run / d_walk, 1)
    speed  = lerp(f, v_walk, v_run)

The general rule for K players with blend weights wᵢ (normalised to Σ wᵢ = 1 over the
row): the synced node owns one **normalised phase** φ (cycles, float64 [0, 1) plus an
int64 cycle count) that advances at

    dφ/dt = rate · Σ wᵢ / dᵢ

and player i plays at time ``tᵢ = oᵢ + φ·dᵢ`` (mod dᵢ), i.e. at rate
``rᵢ = rate · dᵢ · Σ wⱼ/dⱼ``. With K = 2 and w = (1 − f, f) these are exactly the
lecture's rates (``r_walk = d_walk·((1−f)/d_walk + f/d_run) = lerp(f, 1, d_walk/d_run)``).
The blended cycle lasts ``1 / Σ wᵢ/dᵢ`` seconds: the harmonic blend of the durations.
The character's speed is ``Σ wᵢ vᵢ``.

Two ways to drive the players, both exact to rounding: give each player its rate
`SyncGroup.rates` and advance it with `graphrt.runtime.players.advance` (markers and
END come out as usual), or advance the group phase with `SyncGroup.advance` and set
each player's (loops, phase) from `SyncGroup.player_states` (no drift at all, then use
`players.crossings` for markers). A weight of 0 (a stopped player) leaves that player
out of the sums; a row whose weights are all 0 does not advance.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .players import PlayerState

__all__ = ["pair_time", "pair_rates", "pair_speed", "normalized_weights", "phase_rate",
           "SyncGroup", "SyncStep"]


def _lerp(f, a, b):
    return a + f * (b - a)


def pair_time(t_walk, o_walk: float, d_walk: float, o_run: float, d_run: float) -> np.ndarray:
    """The lecture's ``t_run = ((t_walk − o_walk)/d_walk · d_run + o_run) mod d_run``."""
    t_walk = np.asarray(t_walk, dtype=np.float64)
    return np.mod((t_walk - o_walk) / d_walk * d_run + o_run, d_run)


def pair_rates(f, d_walk: float, d_run: float) -> tuple[np.ndarray, np.ndarray]:
    """The lecture's ``(r_walk, r_run) = (lerp(f, 1, d_walk/d_run), lerp(f, d_run/d_walk, 1))``."""
    f = np.asarray(f, dtype=np.float64)
    return _lerp(f, 1.0, d_walk / d_run), _lerp(f, d_run / d_walk, 1.0)


def pair_speed(f, v_walk: float, v_run: float) -> np.ndarray:
    """``lerp(f, v_walk, v_run)``."""
    return _lerp(np.asarray(f, dtype=np.float64), v_walk, v_run)


def normalized_weights(weights) -> np.ndarray:
    """(B, K) weights scaled so each row sums to 1 (negative values count as 0; a row of
    zeros stays zeros)."""
    w = np.clip(np.asarray(weights, dtype=np.float64), 0.0, None)
    if w.ndim == 1:
        w = w[None, :]
    total = w.sum(axis=1, keepdims=True)
    return w / np.where(total > 0, total, 1.0)


def phase_rate(weights, durations: Sequence[float]) -> np.ndarray:
    """(B,) ``Σ ŵᵢ/dᵢ``: normalised cycles per second of the synced node (ŵ normalised)."""
    d = np.asarray(durations, dtype=np.float64)
    return normalized_weights(weights) @ (1.0 / d)


@dataclass(frozen=True, eq=False)
class SyncStep:
    """Result of `SyncGroup.advance`."""

    cycles: np.ndarray       # (B,) int64
    phase: np.ndarray        # (B,) float64 in [0, 1)
    delta: np.ndarray        # (B,) normalised phase advanced this update (cycles)
    rates: np.ndarray        # (B, K) each player's rate during the update


@dataclass(frozen=True, eq=False)
class SyncGroup:
    """The players of one synced node: sync offsets oᵢ (clip seconds), durations dᵢ and
    clip velocities vᵢ (m/s; 0 where a clip gives none), each (K,)."""

    offsets: np.ndarray
    durations: np.ndarray
    velocities: np.ndarray

    @classmethod
    def build(cls, offsets: Sequence[float], durations: Sequence[float],
              velocities: Sequence[float] | None = None) -> "SyncGroup":
        d = np.asarray(durations, dtype=np.float64).reshape(-1)
        if np.any(d <= 0):
            raise ValueError("synced clips need positive durations")
        o = np.mod(np.asarray(offsets, dtype=np.float64).reshape(-1), d)
        v = np.zeros_like(d) if velocities is None else np.asarray(velocities, dtype=np.float64).reshape(-1)
        for a in (o, d, v):
            a.flags.writeable = False
        return cls(o, d, v)

    @property
    def size(self) -> int:
        return int(self.durations.shape[0])

    def rates(self, weights, rate=1.0) -> np.ndarray:
        """(B, K) player rates ``rᵢ = rate · dᵢ · Σ ŵⱼ/dⱼ`` for weights (B, K)."""
        pr = phase_rate(weights, self.durations) * np.asarray(rate, dtype=np.float64)
        return pr[:, None] * self.durations[None, :]

    def speed(self, weights) -> np.ndarray:
        """(B,) blended speed ``Σ ŵᵢ vᵢ``."""
        return normalized_weights(weights) @ self.velocities

    def advance(self, cycles: np.ndarray, phase: np.ndarray, weights, dt, rate=1.0) -> SyncStep:
        """Advance the group phase by ``rate · Σ ŵᵢ/dᵢ · dt`` (dt scalar or (B,), the
        update's length). Pure: returns the new (cycles, phase)."""
        pr = phase_rate(weights, self.durations) * np.asarray(rate, dtype=np.float64)
        delta = pr * np.asarray(dt, dtype=np.float64)
        raw = np.asarray(phase, dtype=np.float64) + delta
        n = np.floor(raw)
        new_phase = raw - n
        over = new_phase >= 1.0
        if over.any():
            new_phase = np.where(over, new_phase - 1.0, new_phase)
            n = np.where(over, n + 1.0, n)
        new_cycles = np.asarray(cycles, dtype=np.int64) + n.astype(np.int64)
        return SyncStep(new_cycles, new_phase, delta, pr[:, None] * self.durations[None, :])

    def player_states(self, cycles: np.ndarray, phase: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """((B, K) loops, (B, K) phase) of every player for a group phase:
        ``tᵢ = oᵢ + (cycles + φ)·dᵢ`` split into whole loops and a phase in [0, dᵢ)."""
        u = self.offsets[None, :] / self.durations[None, :] + np.asarray(phase, dtype=np.float64)[:, None]
        n = np.floor(u)
        frac = u - n
        p = frac * self.durations[None, :]
        over = p >= self.durations[None, :]
        if over.any():
            p = np.where(over, 0.0, p)
            n = np.where(over, n + 1.0, n)
        loops = np.asarray(cycles, dtype=np.int64)[:, None] + n.astype(np.int64)
        return loops, p

    def player_state(self, cycles: np.ndarray, phase: np.ndarray, i: int,
                     stopped: np.ndarray | None = None) -> PlayerState:
        """Player i's `PlayerState` for a group phase (for `players.crossings`)."""
        loops, p = self.player_states(cycles, phase)
        stop = np.zeros(loops.shape[0], dtype=bool) if stopped is None else stopped
        return PlayerState(loops[:, i].copy(), p[:, i].copy(), stop)

    def phase_of(self, loops, phase, i: int) -> tuple[np.ndarray, np.ndarray]:
        """The group (cycles, φ) that puts player i at (loops, phase): how a synced node
        starts from its leading player (e.g. when entering a state)."""
        u = (np.asarray(phase, dtype=np.float64) - self.offsets[i]) / self.durations[i]
        n = np.floor(u)
        frac = u - n
        frac = np.where(frac >= 1.0, 0.0, frac)
        return np.asarray(loops, dtype=np.int64) + n.astype(np.int64), frac
