"""Sampled-track evaluation: LINEAR, STEP and glTF CUBICSPLINE keys, batch-wise.

BVH frames and glTF samplers are *sampled* tracks: keys with an interpolation mode and
no per-channel extrapolation. `Clip.evaluate` applies the clip-level cycle first and
then asks a pack for the values at a batch of times (one time per instance or per
sample). This module does that second step:

- `FloatPack.build(float_tracks).sample(times (T,)) -> (T, n)`
- `QuatPack.build(quat_tracks).sample(times (T,)) -> (T, n, 4)`

Columns follow the order of the tracks given to `build`.

Rules (glTF 2.0 §3.11 and Appendix C; BVH is LINEAR):
- before the first key a track holds its first value, after the last key its last
  value; at exactly a key's time it has that key's value;
- STEP holds key k's value on [t_k, t_{k+1});
- LINEAR lerps floats and slerps quaternions the short way (BVH angle tracks are
  unwrapped by the loader, so a float lerp is already the short way);
- CUBICSPLINE is the Hermite curve
  ``p(u) = (2u³−3u²+1)·v_k + (u³−2u²+u)·Δt·b_k + (−2u³+3u²)·v_{k+1} + (u³−u²)·Δt·a_{k+1}``
  with ``b_k`` key k's out-tangent, ``a_{k+1}`` key k+1's in-tangent (both per second)
  and ``Δt = t_{k+1} − t_k``; quaternion results are normalised.

Why packs: every frame samples thousands of instances, so the per-call overhead must
not grow with the number of tracks. `build` groups tracks that share identical key
times and interpolation, so one key search serves the whole group, and stores each
group's values as one (K, g) array. Uniformly spaced keys (BVH frames, 30 keys/s glTF
samplers) find their segment by index arithmetic (plus a one-step correction that makes
the result exact at key times) instead of a binary search. There is no Python loop over
times or tracks in `sample`; only a loop over the handful of groups.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .clip import FloatTrack, Interpolation, QuatTrack

__all__ = ["FloatPack", "QuatPack", "Segments", "find_segments"]

# A key spacing whose deviation from uniform stays below this fraction of a step is
# "uniform": an arithmetic guess is then off by at most one segment, which one
# comparison on each side corrects.
_UNIFORM_TOLERANCE = 0.25
# Below this angle (radians) between two keys slerp falls back to a normalised lerp.
_SLERP_EPS = 1e-6


# ---------------------------------------------------------------------------------------
# Key search
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Segments:
    """Key times of one group, prepared for fast segment lookup.

    `times` (K,) strictly increasing; `inv_dt` (K-1,) the inverse key intervals;
    `uniform_step` > 0 when keys are (nearly) evenly spaced, else 0.
    """

    times: np.ndarray
    inv_dt: np.ndarray
    uniform_step: float

    @classmethod
    def build(cls, times: np.ndarray) -> "Segments":
        times = np.ascontiguousarray(times, dtype=np.float64)
        k = times.shape[0]
        if k < 2:
            return cls(times, np.zeros(0), 0.0)
        dt = np.diff(times)
        step = (times[-1] - times[0]) / (k - 1)
        ideal = times[0] + step * np.arange(k)
        uniform = step > 0 and float(np.max(np.abs(times - ideal))) < _UNIFORM_TOLERANCE * step
        return cls(times, 1.0 / dt, float(step) if uniform else 0.0)

    def locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment index i (T,) in [0, K-2] and fraction u (T,) in [0, 1] for times t.

        Times are clamped to [first key, last key] first (hold before/after).
        """
        times = self.times
        k = times.shape[0]
        t = np.clip(t, times[0], times[-1])
        if self.uniform_step:
            i = ((t - times[0]) * (1.0 / self.uniform_step)).astype(np.intp)
            np.clip(i, 0, k - 2, out=i)
            # Exact at key times: step back when the guess overshoots, forward when short.
            i -= t < times[i]
            i += (t >= times[i + 1]) & (i < k - 2)
        else:
            i = np.searchsorted(times, t, side="right") - 1
            np.clip(i, 0, k - 2, out=i)
        u = (t - times[i]) * self.inv_dt[i]
        np.clip(u, 0.0, 1.0, out=u)
        return i, u

    def key_index(self, t: np.ndarray) -> np.ndarray:
        """Index of the key whose STEP value holds at each time: the last key at or before t."""
        times = self.times
        i, _ = self.locate(t)
        return i + (t >= times[-1])


def find_segments(times: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One-off convenience: `Segments.build(times).locate(t)`."""
    return Segments.build(times).locate(np.asarray(t, dtype=np.float64))


def _hermite_basis(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    u2 = u * u
    u3 = u2 * u
    return (2 * u3 - 3 * u2 + 1, u3 - 2 * u2 + u, -2 * u3 + 3 * u2, u3 - u2)


def _group_key(track: FloatTrack | QuatTrack) -> tuple:
    times = np.ascontiguousarray(track.times, dtype=np.float64)
    return (Interpolation(track.interpolation), times.shape[0], times.tobytes())


def _group(tracks: Sequence[FloatTrack | QuatTrack]) -> list[tuple[Interpolation, np.ndarray, list[int]]]:
    """Tracks grouped by (interpolation, identical key times), in first-seen order."""
    groups: dict[tuple, tuple[Interpolation, np.ndarray, list[int]]] = {}
    for column, track in enumerate(tracks):
        interp = Interpolation(track.interpolation)
        if interp not in (Interpolation.LINEAR, Interpolation.STEP, Interpolation.CUBICSPLINE):
            raise ValueError(f"track {track.name!r}: interpolation {interp.value!r} is not a sampled mode "
                             "(Hermite tracks go to graphrt.hermite)")
        times = np.asarray(track.times, dtype=np.float64)
        if times.ndim != 1 or times.shape[0] < 1:
            raise ValueError(f"track {track.name!r}: needs at least one key time")
        key = _group_key(track)
        if key not in groups:
            groups[key] = (interp, times, [])
        groups[key][2].append(column)
    return list(groups.values())


def _tangents(track: FloatTrack | QuatTrack, k: int, shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    if track.tan_in is None or track.tan_out is None:
        raise ValueError(f"track {track.name!r}: CUBICSPLINE needs in and out tangents")
    a = np.asarray(track.tan_in, dtype=np.float64).reshape((k,) + shape)
    b = np.asarray(track.tan_out, dtype=np.float64).reshape((k,) + shape)
    return a, b


# ---------------------------------------------------------------------------------------
# Floats
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _FloatGroup:
    interpolation: Interpolation
    segments: Segments
    columns: np.ndarray          # (g,) output columns
    values: np.ndarray           # (K, g)
    deltas: np.ndarray | None    # (K-1, g) v[k+1] - v[k]  (LINEAR)
    out_tangents: np.ndarray | None   # (K-1, g) Δt·b_k      (CUBICSPLINE)
    in_tangents: np.ndarray | None    # (K-1, g) Δt·a_{k+1}  (CUBICSPLINE)

    def sample(self, t: np.ndarray) -> np.ndarray:
        v = self.values
        if v.shape[0] == 1:
            return np.broadcast_to(v[0], (t.shape[0], v.shape[1]))
        if self.interpolation is Interpolation.STEP:
            return v[self.segments.key_index(t)]
        i, u = self.segments.locate(t)
        if self.interpolation is Interpolation.LINEAR:
            return v[i] + u[:, None] * self.deltas[i]
        h00, h10, h01, h11 = (h[:, None] for h in _hermite_basis(u))
        return h00 * v[i] + h10 * self.out_tangents[i] + h01 * v[i + 1] + h11 * self.in_tangents[i]


@dataclass(frozen=True, eq=False)
class FloatPack:
    """Sampler for many sampled FloatTracks at once. Build once per clip; `sample` is hot."""

    names: tuple[str, ...]
    groups: tuple[_FloatGroup, ...]
    dtype: np.dtype

    @property
    def num_tracks(self) -> int:
        return len(self.names)

    @classmethod
    def build(cls, tracks: Sequence[FloatTrack], dtype=np.float64) -> "FloatPack":
        groups = []
        for interp, times, columns in _group(tracks):
            k = times.shape[0]
            values = np.stack([np.asarray(tracks[c].values, dtype=np.float64).reshape(k) for c in columns], axis=1)
            deltas = out_t = in_t = None
            if interp is Interpolation.LINEAR:
                deltas = np.diff(values, axis=0)
            elif interp is Interpolation.CUBICSPLINE:
                pairs = [_tangents(tracks[c], k, ()) for c in columns]
                a = np.stack([p[0] for p in pairs], axis=1)
                b = np.stack([p[1] for p in pairs], axis=1)
                dt = np.diff(times)[:, None]
                out_t, in_t = dt * b[:-1], dt * a[1:]
            groups.append(_FloatGroup(interp, Segments.build(times), np.asarray(columns, dtype=np.intp),
                                      values, deltas, out_t, in_t))
        return cls(tuple(t.name for t in tracks), tuple(groups), np.dtype(dtype))

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Values at `times` (T,): an array (T, n) in track order."""
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        out = np.empty((t.shape[0], len(self.names)), dtype=self.dtype)
        for group in self.groups:
            out[:, group.columns] = group.sample(t)
        return out


# ---------------------------------------------------------------------------------------
# Quaternions
# ---------------------------------------------------------------------------------------
def _normalize(q: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    return q / np.where(norm > 0.0, norm, 1.0)


@dataclass(frozen=True, eq=False)
class _QuatGroup:
    interpolation: Interpolation
    segments: Segments
    columns: np.ndarray          # (g,)
    values: np.ndarray           # (K, g, 4), unit
    # LINEAR: per segment, the end key flipped to the start key's hemisphere, the angle
    # between them and 1/sin(angle) (0 where the keys are nearly equal: lerp instead).
    ends: np.ndarray | None      # (K-1, g, 4)
    angles: np.ndarray | None    # (K-1, g)
    inv_sin: np.ndarray | None   # (K-1, g)
    out_tangents: np.ndarray | None   # (K-1, g, 4) Δt·b_k
    in_tangents: np.ndarray | None    # (K-1, g, 4) Δt·a_{k+1}

    def sample(self, t: np.ndarray) -> np.ndarray:
        v = self.values
        if v.shape[0] == 1:
            return np.broadcast_to(v[0], (t.shape[0],) + v.shape[1:])
        if self.interpolation is Interpolation.STEP:
            return v[self.segments.key_index(t)]
        i, u = self.segments.locate(t)
        if self.interpolation is Interpolation.CUBICSPLINE:
            h00, h10, h01, h11 = (h[:, None, None] for h in _hermite_basis(u))
            q = h00 * v[i] + h10 * self.out_tangents[i] + h01 * v[i + 1] + h11 * self.in_tangents[i]
            return _normalize(q)
        # slerp(q0, q1, u) = (sin((1-u)θ)·q0 + sin(uθ)·q1) / sin θ, short way prepared at build.
        theta = self.angles[i]                     # (T, g)
        inv_sin = self.inv_sin[i]
        uu = u[:, None]
        near = inv_sin == 0.0
        w0 = np.where(near, 1.0 - uu, np.sin((1.0 - uu) * theta) * inv_sin)
        w1 = np.where(near, uu, np.sin(uu * theta) * inv_sin)
        q = w0[..., None] * v[i] + w1[..., None] * self.ends[i]
        if near.any():
            q = _normalize(q)
        return q


@dataclass(frozen=True, eq=False)
class QuatPack:
    """Sampler for many QuatTracks at once (w, x, y, z). Build once per clip."""

    names: tuple[str, ...]
    groups: tuple[_QuatGroup, ...]
    dtype: np.dtype

    @property
    def num_tracks(self) -> int:
        return len(self.names)

    @classmethod
    def build(cls, tracks: Sequence[QuatTrack], dtype=np.float64) -> "QuatPack":
        groups = []
        for interp, times, columns in _group(tracks):
            k = times.shape[0]
            raw = np.stack([np.asarray(tracks[c].values, dtype=np.float64).reshape(k, 4) for c in columns], axis=1)
            ends = angles = inv_sin = out_t = in_t = None
            if interp is Interpolation.CUBICSPLINE:
                # Tangents belong to the stored (unnormalised) values: keep both as given.
                values = raw
                pairs = [_tangents(tracks[c], k, (4,)) for c in columns]
                a = np.stack([p[0] for p in pairs], axis=1)
                b = np.stack([p[1] for p in pairs], axis=1)
                dt = np.diff(times)[:, None, None]
                out_t, in_t = dt * b[:-1], dt * a[1:]
            else:
                values = _normalize(raw)
                if interp is Interpolation.LINEAR and k > 1:
                    q0, q1 = values[:-1], values[1:]
                    dot = np.sum(q0 * q1, axis=-1)
                    ends = np.where((dot < 0.0)[..., None], -q1, q1)
                    cos = np.clip(np.abs(dot), -1.0, 1.0)
                    angles = np.arccos(cos)
                    sin = np.sin(angles)
                    inv_sin = np.where(angles > _SLERP_EPS, 1.0 / np.where(sin > 0, sin, 1.0), 0.0)
            groups.append(_QuatGroup(interp, Segments.build(times), np.asarray(columns, dtype=np.intp),
                                     values, ends, angles, inv_sin, out_t, in_t))
        return cls(tuple(t.name for t in tracks), tuple(groups), np.dtype(dtype))

    def sample(self, times: np.ndarray) -> np.ndarray:
        """Unit quaternions at `times` (T,): an array (T, n, 4) in track order."""
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        out = np.empty((t.shape[0], len(self.names), 4), dtype=self.dtype)
        for group in self.groups:
            out[:, group.columns] = group.sample(t)
        return out
