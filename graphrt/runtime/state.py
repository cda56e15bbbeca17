"""All per-instance state of an instance set, as arrays with the instance axis last.

One `RuntimeState` belongs to one `InstanceSet`; the compiled graph it points to is
shared and never written. Arrays are structure-of-arrays: row = player / sync group /
machine, column = instance, so gathering the instances of one state is one fancy index
per array. `snapshot()` copies every array (exact restore).

Player times are local clip times (seconds from the clip's start). `p_at` says up to
which offset inside the current update a player has been advanced (0 at the start,
dt after advancing, T after a restart at T): phases at other offsets are read back
from it (`player_phase`).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Mapping

import numpy as np

from .events import EventLog
from .trace import TraceLog

if TYPE_CHECKING:  # pragma: no cover
    from .graph import CompiledGraph

NO_SOURCE = -1        # src: not fading
SNAPSHOT = -2         # src: fading from the frozen snapshot pose
MAX_TRANSITIONS = 8   # per machine per update


class RuntimeState:
    """Arrays of an instance set; see the module docstring."""

    def __init__(self, graph: "CompiledGraph", count: int):
        if count < 1:
            raise ValueError(f"count must be at least 1, got {count}")
        g = graph
        n = self.count = int(count)
        self.graph = g
        self.dtype = g.dtype
        P, Pn, G, Mn = len(g.parameters.names), len(g.players), len(g.syncs), len(g.machines)
        self.params = np.tile(g.parameters.defaults[:, None], (1, n)).astype(np.float64)
        self.p_time = np.zeros((Pn, n))
        self.p_loops = np.zeros((Pn, n), dtype=np.int64)
        self.p_done = np.zeros((Pn, n), dtype=bool)
        self.p_at = np.zeros((Pn, n))
        self.p_rate = np.zeros((Pn, n))
        self.g_phase = np.zeros((G, n))
        self.cur = np.zeros((Mn, n), dtype=np.int32)
        self.src = np.full((Mn, n), NO_SOURCE, dtype=np.int32)
        self.fade_el = np.zeros((Mn, n))
        self.fade_dur = np.zeros((Mn, n))
        self.fade_curve = np.zeros((Mn, n), dtype=np.int8)
        self.tis = np.zeros((Mn, n))
        self.enter_off = np.zeros((Mn, n))
        self.count_tr = np.zeros((Mn, n), dtype=np.int16)
        self.out_valid = np.zeros((Mn, n), dtype=bool)
        M, Q = g.layout.num_floats, g.layout.num_quats
        # Machines with fades keep the pose they showed last (the snapshot an interrupted
        # fade starts from) and a pool of frozen snapshots for the instances fading from one.
        self.last_f: dict[int, np.ndarray] = {}
        self.last_q: dict[int, np.ndarray] = {}
        self.snapshots: dict[int, SnapshotPool] = {}
        for mc in g.machines:
            if mc.has_fades:
                self.last_f[mc.index] = np.zeros((n, M), dtype=self.dtype)
                self.last_q[mc.index] = np.zeros((4, n, Q), dtype=self.dtype).transpose(1, 2, 0)
                self.snapshots[mc.index] = SnapshotPool(n, M, Q, self.dtype)
        # Root-motion players: their mover-channel change over the current update (n, 6).
        self.p_delta: dict[int, np.ndarray] = {
            p.index: np.zeros((n, 6)) for p in g.players if g.clips[p.clip].root_motion is not None
            and g.clips[p.clip].root_motion.has_motion}
        self.event_counts = np.zeros((len(g.events), n), dtype=np.int32)
        self.mover: dict[str, np.ndarray] = {}
        # time: t_k = base_time + (k - base_k) * dt while dt stays the same
        self.k = 0
        self.time = 0.0
        self.base_time = 0.0
        self.base_k = 0
        self.base_dt: float | None = None
        self.log = EventLog()
        self.trace = TraceLog()
        self.t0 = 0.0                      # start of the update being computed
        self.dt = 0.0
        self.prune = True
        self.kernels = None                # graphrt.runtime.backend.Kernels; None: numpy reference
        self.all_idx = np.arange(n)
        # Offsets 0 and "not passive" for every instance (read-only: shared by every update).
        self.zeros = np.zeros(n)
        self.falses = np.zeros(n, dtype=bool)
        self.zeros.flags.writeable = False
        self.falses.flags.writeable = False
        self.deferred_noted = np.zeros((Mn, n), dtype=bool)
        self.deferred_rows: list[tuple[int, int, int, int, int]] = []
        self.launch_fn = None              # set by the instance set: mover launch(rows, speed)

    def launch(self, rows: np.ndarray, speed: np.ndarray) -> None:
        if self.launch_fn is not None:
            self.launch_fn(rows, speed)

    # -- copying --------------------------------------------------------------------------
    _ARRAYS = ("params", "p_time", "p_loops", "p_done", "p_at", "p_rate", "g_phase", "cur", "src",
               "fade_el", "fade_dur", "fade_curve", "tis", "enter_off", "count_tr", "out_valid",
               "event_counts")
    _DICTS = ("last_f", "last_q", "mover", "p_delta")
    _SCALARS = ("k", "time", "base_time", "base_k", "base_dt")

    def snapshot(self) -> dict:
        snap = {n: getattr(self, n).copy() for n in self._ARRAYS}
        snap.update({n: {k: v.copy() for k, v in getattr(self, n).items()} for n in self._DICTS})
        snap.update({n: getattr(self, n) for n in self._SCALARS})
        # Rows queued for the next update (host sends, mover events, play()).
        snap["log"] = {n: self.log.col(n).copy() for n in self.log.cols}
        snap["trace_size"] = self.trace.size
        snap["snapshots"] = {k: pool.copy() for k, pool in self.snapshots.items()}
        return snap

    def restore(self, snap: Mapping) -> None:
        for n in self._ARRAYS:
            np.copyto(getattr(self, n), snap[n])
        for n in self._DICTS:
            target = getattr(self, n)
            for k, v in snap[n].items():
                if k in target and target[k].shape == v.shape:
                    np.copyto(target[k], v)
                else:
                    target[k] = v.copy()
        for n in self._SCALARS:
            setattr(self, n, snap[n])
        self.log.clear()
        rows = snap["log"]
        k = rows["inst"].shape[0]
        if k:
            self.log._grow(k)
            for n, v in rows.items():
                self.log.cols[n][:k] = v
            self.log.size = k
        self.trace.truncate(snap["trace_size"])
        self.snapshots = {k: pool.copy() for k, pool in snap["snapshots"].items()}

    # -- reading -----------------------------------------------------------------------------
    def player_phase(self, pid: int, rows: np.ndarray, offset) -> np.ndarray:
        """Normalised phase (0…1 per loop) of player `pid` for `rows` at `offset` in the update."""
        p = self.graph.players[pid]
        d = self.graph.clips[p.clip].duration
        if d <= 0:
            return np.zeros(rows.shape[0])
        t = self.p_time[pid, rows] - self.p_rate[pid, rows] * (self.p_at[pid, rows] - offset)
        if p.end == "loop":
            return np.mod(t / d, 1.0)
        return np.clip(t / d, 0.0, 1.0)

    def machine_live(self, mid: int, rows: np.ndarray) -> np.ndarray:
        """True where machine `mid` is live (every enclosing state current) for `rows`."""
        ok = np.ones(rows.shape[0], dtype=bool)
        for a, s in self.graph.machines[mid].ancestors:
            ok &= self.cur[a, rows] == s
        return ok

    def machine_live_rows(self, mid: int) -> np.ndarray:
        """Instance ids for which machine `mid` is live (`all_idx` itself when every
        instance: callers must not write into it)."""
        anc = self.graph.machines[mid].ancestors
        if not anc:
            return self.all_idx
        ok = np.ones(self.count, dtype=bool)
        for a, s in anc:
            ok &= self.cur[a] == s
        return np.flatnonzero(ok)


class SnapshotPool:
    """Frozen fade-source poses of one machine, stored only for the instances that fade
    from one (a fade interrupted by another): rows are handed out on `store` and taken
    back by `release` once an instance no longer fades from its snapshot."""

    def __init__(self, n: int, num_floats: int, num_quats: int, dtype):
        self.slot = np.full(n, -1, dtype=np.int64)          # instance -> pool row
        self.owner = np.zeros(0, dtype=np.int64)            # pool row -> instance, -1 free
        self.floats = np.zeros((0, num_floats), dtype=dtype)
        self.quats = np.zeros((0, num_quats, 4), dtype=dtype)
        self.in_use = 0                                      # pool rows owned (release is free at 0)

    def store(self, inst: np.ndarray, floats: np.ndarray, quats: np.ndarray) -> None:
        """Freeze `floats`/`quats` as the snapshots of the (distinct) instances `inst`."""
        slots = self.slot[inst]
        need = slots < 0
        if need.any():
            free = np.flatnonzero(self.owner < 0)
            k = int(need.sum())
            if free.size < k:
                cap = self.owner.shape[0]
                grow = max(cap, k - free.size, 16)
                self.owner = np.concatenate([self.owner, np.full(grow, -1, dtype=np.int64)])
                self.floats = np.concatenate([self.floats, np.zeros((grow,) + self.floats.shape[1:], self.floats.dtype)])
                self.quats = np.concatenate([self.quats, np.zeros((grow,) + self.quats.shape[1:], self.quats.dtype)])
                free = np.flatnonzero(self.owner < 0)
            take = free[:k]
            self.in_use += k
            slots[need] = take
            self.owner[take] = inst[need]
            self.slot[inst[need]] = take
        self.floats[slots] = floats
        self.quats[slots] = quats

    def get(self, inst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = self.slot[inst]
        return self.floats[s], self.quats[s]

    def release(self, keep: np.ndarray) -> None:
        """Free the rows of instances where `keep` (n,) bool is False."""
        if self.in_use == 0:
            return
        used = np.flatnonzero(self.owner >= 0)
        gone = used[~keep[self.owner[used]]]
        self.slot[self.owner[gone]] = -1
        self.owner[gone] = -1
        self.in_use -= int(gone.size)

    def copy(self) -> "SnapshotPool":
        out = SnapshotPool.__new__(SnapshotPool)
        out.slot, out.owner = self.slot.copy(), self.owner.copy()
        out.in_use = self.in_use
        out.floats, out.quats = self.floats.copy(), self.quats.copy()
        return out


class Env(Mapping):
    """Expression environment for some rows: parameter values gathered on first use,
    plus `time_in_state` and `phase` of the enclosing machine's current state at
    `offset` (seconds into the update)."""

    __slots__ = ("st", "rows", "machine", "offset", "cache", "all_rows")

    def __init__(self, st: RuntimeState, rows: np.ndarray, machine: int = -1, offset=None):
        self.st = st
        self.rows = rows
        self.all_rows = rows is st.all_idx
        self.machine = machine
        self.offset = offset
        self.cache: dict[str, np.ndarray] = {}

    def __getitem__(self, name: str) -> np.ndarray:
        v = self.cache.get(name)
        if v is None:
            st = self.st
            pi = st.graph.parameters.index.get(name)
            if pi is not None:
                v = st.params[pi] if self.all_rows else st.params[pi, self.rows]
            elif name == "time_in_state":
                v = self._time_in_state()
            elif name == "phase":
                v = self._phase()
            else:
                raise KeyError(name)
            self.cache[name] = v
        return v

    def _at(self):
        return self.st.dt if self.offset is None else self.offset

    def _time_in_state(self) -> np.ndarray:
        if self.machine < 0:
            return np.zeros(self.rows.shape[0])
        return self._at() - self.st.enter_off[self.machine, self.rows]

    def _phase(self) -> np.ndarray:
        if self.machine < 0:
            return np.zeros(self.rows.shape[0])
        return state_phase(self.st, self.machine, self.rows, self._at())

    def __iter__(self):
        return iter(self.st.graph.parameters.names)

    def __len__(self) -> int:
        return len(self.st.graph.parameters.names)


def state_phase(st: RuntimeState, mid: int, rows: np.ndarray, offset) -> np.ndarray:
    """`phase` of machine `mid`'s current state for `rows`: its first player's phase, a
    nested machine's current state's phase, or 0 for states without players."""
    mach = st.graph.machines[mid]
    cur = st.cur[mid, rows]
    out = np.zeros(rows.shape[0])
    off = np.broadcast_to(np.asarray(offset, dtype=np.float64), rows.shape)
    for s in np.unique(cur):
        sel = cur == s
        state = mach.states[int(s)]
        if state.phase_player >= 0:
            out[sel] = st.player_phase(state.phase_player, rows[sel], off[sel])
        elif state.nested >= 0:
            out[sel] = state_phase(st, state.nested, rows[sel], off[sel])
    return out


def values(expr, env: Env, n: int, dtype=np.float64) -> np.ndarray:
    """An expression's value as an (n,) float array."""
    v = expr.value(env)
    if np.ndim(v) == 0:
        return np.full(n, float(v), dtype=dtype)
    return np.asarray(v, dtype=dtype)
