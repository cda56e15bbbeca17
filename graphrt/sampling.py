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

import threading

import numpy as np

from .clip import FloatTrack, Interpolation, QuatTrack

__all__ = ["FloatPack", "QuatPack", "Segments", "find_segments"]

# A key spacing whose deviation from uniform stays below this fraction of a step is
# "uniform": an arithmetic guess is then off by at most one segment, which one
# comparison on each side corrects.
_UNIFORM_TOLERANCE = 0.25
# Smallest angle used in slerp weights: sin(u·θ)/sin(θ) is accurate down to tiny θ and
# tends to u; only θ = 0 exactly (equal keys) would divide 0 by 0.
_MIN_ANGLE = 1e-12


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
# Scratch memory
# ---------------------------------------------------------------------------------------
class _Workspace(threading.local):
    """Per-thread scratch arrays reused across calls, keyed by role, shape and dtype.

    Sampling thousands of instances makes (T, g) and (T, c, g, 4) temporaries of
    hundreds of kilobytes; allocating them fresh every frame costs more than the
    arithmetic (page faults), so each pack keeps its own per thread.
    """

    def get(self, role: str, shape: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
        store = self.__dict__.setdefault("arrays", {})
        array = store.get(role)
        if array is None or array.shape != shape or array.dtype != dtype:
            array = np.empty(shape, dtype=dtype)
            store[role] = array
        return array


def _place(out: np.ndarray, columns: np.ndarray | slice, block: np.ndarray) -> None:
    if block is not out:
        out[:, columns] = block


def _sample_groups(groups, t: np.ndarray, out: np.ndarray, sample_group, ws: "_Workspace",
                   tail: tuple[int, ...]) -> None:
    """Every group of a pack at times `t` into its columns of `out`. `sample_group` (a
    compiled kernel entry, or None) takes the groups it supports: a group that is all of
    `out` straight into it (kernels write any strides), others into the workspace block;
    numpy samples the rest."""
    for group in groups:
        if sample_group is not None and group.whole and sample_group(group, t, out):
            continue
        block = out if group.whole and out.flags.c_contiguous else \
            ws.get("block", (t.shape[0], group.width) + tail, out.dtype)
        # (a kernel that declined `out` itself is not asked again)
        if not (sample_group is not None and block is not out and sample_group(group, t, block)):
            group.sample_into(t, block, ws)
        _place(out, group.columns, block)


def _columns(columns: list[int], n: int) -> tuple[np.ndarray | slice, bool]:
    """Output columns as a slice when contiguous; and whether they are all columns in order."""
    if columns == list(range(columns[0], columns[0] + len(columns))):
        return slice(columns[0], columns[0] + len(columns)), len(columns) == n
    return np.asarray(columns, dtype=np.intp), False


# ---------------------------------------------------------------------------------------
# Floats
# ---------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _FloatGroup:
    """Tracks sharing key times and interpolation, as per-segment coefficient tables.

    - constant (one key): `keys` (1, g);
    - STEP: `keys` (K, g);
    - LINEAR: `table` (K-1, 2, g) = [v_k, v_{k+1} − v_k], value = c0 + u·c1;
    - CUBICSPLINE: `table` (K-1, 4, g) = [v_k, Δt·b_k, v_{k+1}, Δt·a_{k+1}], value = Σ h_c·c_c.
    """

    interpolation: Interpolation
    segments: Segments
    columns: np.ndarray | slice
    whole: bool                  # the group is every column of the pack, in order
    keys: np.ndarray             # (K, g)
    table: np.ndarray | None

    @property
    def width(self) -> int:
        return self.keys.shape[1]

    def sample_into(self, t: np.ndarray, block: np.ndarray, ws: _Workspace) -> None:
        if self.keys.shape[0] == 1:
            block[...] = self.keys[0]
        elif self.interpolation is Interpolation.STEP:
            np.take(self.keys, self.segments.key_index(t), axis=0, out=block, mode="clip")
        else:
            i, u = self.segments.locate(t)
            u = u.astype(block.dtype, copy=False)[:, None]
            coeffs = np.take(self.table, i, axis=0, mode="clip",
                             out=ws.get("coeffs", (t.shape[0],) + self.table.shape[1:], block.dtype))
            if self.interpolation is Interpolation.LINEAR:
                np.multiply(coeffs[:, 1], u, out=block)
                block += coeffs[:, 0]
            else:
                for c, h in enumerate(_hermite_basis(u)):
                    if c == 0:
                        np.multiply(coeffs[:, 0], h, out=block)
                    else:
                        coeffs[:, c] *= h
                        block += coeffs[:, c]


@dataclass(frozen=True, eq=False)
class FloatPack:
    """Sampler for many sampled FloatTracks at once. Build once per clip; `sample` is hot."""

    names: tuple[str, ...]
    groups: tuple[_FloatGroup, ...]
    dtype: np.dtype
    workspace: _Workspace

    @property
    def num_tracks(self) -> int:
        return len(self.names)

    @classmethod
    def build(cls, tracks: Sequence[FloatTrack], dtype=np.float64) -> "FloatPack":
        dtype = np.dtype(dtype)
        groups = []
        for interp, times, columns in _group(tracks):
            k = times.shape[0]
            keys = np.stack([np.asarray(tracks[c].values, dtype=np.float64).reshape(k) for c in columns], axis=1)
            table = None
            if k > 1 and interp is Interpolation.LINEAR:
                table = np.stack([keys[:-1], np.diff(keys, axis=0)], axis=1)
            elif k > 1 and interp is Interpolation.CUBICSPLINE:
                pairs = [_tangents(tracks[c], k, ()) for c in columns]
                a = np.stack([p[0] for p in pairs], axis=1)
                b = np.stack([p[1] for p in pairs], axis=1)
                dt = np.diff(times)[:, None]
                table = np.stack([keys[:-1], dt * b[:-1], keys[1:], dt * a[1:]], axis=1)
            cols, whole = _columns(columns, len(tracks))
            groups.append(_FloatGroup(interp, Segments.build(times), cols, whole, keys.astype(dtype),
                                      None if table is None else np.ascontiguousarray(table, dtype=dtype)))
        return cls(tuple(t.name for t in tracks), tuple(groups), dtype, _Workspace())

    def sample(self, times: np.ndarray, out: np.ndarray | None = None, *, kernels=None) -> np.ndarray:
        """Values at `times` (T,): an array (T, n) in track order (written into `out` if given).
        `kernels` (graphrt.runtime.backend.Kernels) samples the groups it supports."""
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        if out is None:
            out = np.empty((t.shape[0], len(self.names)), dtype=self.dtype)
        _sample_groups(self.groups, t, out, None if kernels is None else kernels.sample_float_group,
                       self.workspace, ())
        return out


# ---------------------------------------------------------------------------------------
# Quaternions
# ---------------------------------------------------------------------------------------
def _normalize(q: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    return q / np.where(norm > 0.0, norm, 1.0)


@dataclass(frozen=True, eq=False)
class _QuatGroup:
    """Quaternion tracks sharing key times and interpolation.

    - constant / STEP: `keys` (K, g, 4), unit;
    - LINEAR: `tables` = (q_k, ±q_{k+1}), each (K-1, g, 4) (the end key in the start
      key's hemisphere: the short way), `angles` (K-1, g) the 4D angle θ between them,
      `inv_sin` (K-1, g) = 1/sin θ and `cot` (K-1, g) = cos θ / sin θ;
    - CUBICSPLINE: `tables` = (v_k, Δt·b_k, v_{k+1}, Δt·a_{k+1}); results are normalised.

    Coefficients are separate contiguous arrays: numpy is several times slower on the
    strided halves of one interleaved table.
    """

    interpolation: Interpolation
    segments: Segments
    columns: np.ndarray | slice
    whole: bool
    keys: np.ndarray
    tables: tuple[np.ndarray, ...]
    angles: np.ndarray | None
    inv_sin: np.ndarray | None
    cot: np.ndarray | None = None

    @property
    def width(self) -> int:
        return self.keys.shape[1]

    def sample_into(self, t: np.ndarray, block: np.ndarray, ws: _Workspace) -> None:
        if self.keys.shape[0] == 1:
            block[...] = self.keys[0]
            return
        if self.interpolation is Interpolation.STEP:
            np.take(self.keys, self.segments.key_index(t), axis=0, out=block, mode="clip")
            return
        n, g = t.shape[0], self.width
        i, u = self.segments.locate(t)
        u = u.astype(block.dtype, copy=False)[:, None]
        if self.interpolation is Interpolation.CUBICSPLINE:
            term = ws.get("term", block.shape, block.dtype)
            for c, (table, h) in enumerate(zip(self.tables, _hermite_basis(u))):
                target = block if c == 0 else term
                np.take(table, i, axis=0, mode="clip", out=target)
                target *= h[..., None]
                if c:
                    block += term
            norm = np.sqrt(np.einsum("tgc,tgc->tg", block, block, out=ws.get("norm", (n, g), block.dtype)))
            block /= norm[..., None]
            return
        # slerp: w0·q0 + w1·q1 with w1 = sin(uθ)/sin θ and
        # w0 = sin((1−u)θ)/sin θ = cos(uθ) − cot θ · sin(uθ). sin and cos of uθ come from
        # one tan(uθ/2) (v): sin = 2v/(1+v²), cos = 2/(1+v²) − 1 — float64 np.sin costs
        # about eight times np.tan here, and θ ≤ π/2 (short way) keeps uθ/2 ≤ π/4.
        dtype = block.dtype
        v = np.take(self.angles, i, axis=0, mode="clip", out=ws.get("w0", (n, g), dtype))
        v *= 0.5 * u
        np.tan(v, out=v)
        k2 = np.multiply(v, v, out=ws.get("k2", (n, g), dtype))
        k2 += 1.0
        np.divide(2.0, k2, out=k2)                # 2/(1+v²)
        sin_u = np.multiply(v, k2, out=ws.get("sin", (n, g), dtype))
        cos_u = np.subtract(k2, 1.0, out=k2)
        w1 = np.take(self.inv_sin, i, axis=0, mode="clip", out=ws.get("w1", (n, g), dtype))
        w1 *= sin_u
        w0 = np.take(self.cot, i, axis=0, mode="clip", out=v)
        w0 *= sin_u
        np.subtract(cos_u, w0, out=w0)
        np.take(self.tables[0], i, axis=0, mode="clip", out=block)
        end = np.take(self.tables[1], i, axis=0, mode="clip", out=ws.get("end", block.shape, dtype))
        # Per component: a (n, g, 1) factor broadcast over (n, g, 4) is slower in numpy.
        for c in range(4):
            block[..., c] *= w0
            end[..., c] *= w1
        block += end


@dataclass(frozen=True, eq=False)
class QuatPack:
    """Sampler for many QuatTracks at once (w, x, y, z). Build once per clip."""

    names: tuple[str, ...]
    groups: tuple[_QuatGroup, ...]
    dtype: np.dtype
    workspace: _Workspace

    @property
    def num_tracks(self) -> int:
        return len(self.names)

    @classmethod
    def build(cls, tracks: Sequence[QuatTrack], dtype=np.float64) -> "QuatPack":
        dtype = np.dtype(dtype)
        groups = []
        for interp, times, columns in _group(tracks):
            k = times.shape[0]
            raw = np.stack([np.asarray(tracks[c].values, dtype=np.float64).reshape(k, 4) for c in columns], axis=1)
            tables: tuple[np.ndarray, ...] = ()
            angles = inv_sin = cot = None
            if interp is Interpolation.CUBICSPLINE:
                # Tangents belong to the stored (unnormalised) values: keep both as given.
                keys = raw if k > 1 else _normalize(raw)
                if k > 1:
                    pairs = [_tangents(tracks[c], k, (4,)) for c in columns]
                    a = np.stack([p[0] for p in pairs], axis=1)
                    b = np.stack([p[1] for p in pairs], axis=1)
                    dt = np.diff(times)[:, None, None]
                    tables = (raw[:-1], dt * b[:-1], raw[1:], dt * a[1:])
            else:
                keys = _normalize(raw)
                if interp is Interpolation.LINEAR and k > 1:
                    q0, q1 = keys[:-1], keys[1:]
                    q1 = np.where((np.sum(q0 * q1, axis=-1) < 0.0)[..., None], -q1, q1)
                    # 2·atan2(|q0 − q1|, |q0 + q1|) is accurate also for nearly equal keys.
                    theta = 2.0 * np.arctan2(np.linalg.norm(q0 - q1, axis=-1), np.linalg.norm(q0 + q1, axis=-1))
                    theta = np.maximum(theta, _MIN_ANGLE)
                    tables, angles, inv_sin = (q0, q1), theta, 1.0 / np.sin(theta)
                    cot = np.cos(theta) * inv_sin
            cols, whole = _columns(columns, len(tracks))
            cast = (lambda x: None if x is None else np.ascontiguousarray(x, dtype=dtype))
            groups.append(_QuatGroup(interp, Segments.build(times), cols, whole, cast(keys),
                                     tuple(cast(x) for x in tables), cast(angles), cast(inv_sin), cast(cot)))
        return cls(tuple(t.name for t in tracks), tuple(groups), dtype, _Workspace())

    def sample(self, times: np.ndarray, out: np.ndarray | None = None, *, kernels=None,
               rows: np.ndarray | None = None) -> np.ndarray:
        """Unit quaternions at `times` (T,): an array (T, n, 4) in track order.
        `kernels` (graphrt.runtime.backend.Kernels) samples the groups it supports.
        With `rows` (T,) the value at times[i] goes to out[rows[i]] (other rows untouched):
        a pruned player writes straight into its op's full-batch buffer."""
        t = np.asarray(times, dtype=np.float64).reshape(-1)
        if rows is not None:
            return self._sample_rows(t, out, kernels, rows)
        if out is None:
            out = np.empty((t.shape[0], len(self.names), 4), dtype=self.dtype)
        _sample_groups(self.groups, t, out, None if kernels is None else kernels.sample_quat_group,
                       self.workspace, (4,))
        return out

    def _sample_rows(self, t: np.ndarray, out: np.ndarray, kernels, rows: np.ndarray) -> np.ndarray:
        if kernels is not None and len(self.groups) == 1 and self.groups[0].whole and \
                kernels.sample_quat_group(self.groups[0], t, out, rows=rows):
            return out
        out[rows] = self.sample(t, kernels=kernels)
        return out
