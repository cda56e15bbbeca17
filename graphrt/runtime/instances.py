"""`InstanceSet`: many characters stepping one compiled graph together.

```python
crowd = graph.instantiate(count=1000)
crowd.set("speed", speeds)               # scalar or (count,), type and range checked
crowd.send("JUMP_PRESS", where=mask)     # all, a boolean mask or indices
frame = crowd.update(1 / 60)             # Frame: .pose .mover .events .time
crowd.state("main")                      # active state path per instance, e.g. "air/float"
```

All per-instance state lives in a `RuntimeState` (arrays, instance axis last) owned by
the set; the `CompiledGraph` is shared and read-only, so any number of sets can run one
graph independently. One update is, with no Python loop over instances:

1. machines: `when` conditions at the start, then every live player advances over
   the update, then events (host sends first, in order, then raised ones in time
   order) fire transitions at their exact offsets with time carry-over
   (`graphrt.runtime.machines`);
2. the pose of every scope for the instances that need it (`graphrt.runtime.evaluate`);
3. the mover, after the pose; its NEAR_GROUND / HIT_WALL events are delivered in the
   next update.

Time: update k covers (t_{k-1}, t_k] with t_k = k·dt computed from k. When dt changes,
the new rate counts from the update before: t_k = t_j + (k − j)·dt' (j the last update
with the old dt), so a constant rate never accumulates rounding.

Frames: the arrays of a `Frame` belong to the caller (new arrays every update).

Backend: `backend="numba"` (or ``"auto"``, or ``$GRAPHRT_BACKEND``) computes clip
sampling and the blend arithmetic with the compiled kernels of `graphrt.fast`; the
results agree with the numpy reference to rounding (graphrt.runtime.backend).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..pose import Pose
from . import machines as mach
from .advance import advance_scope, fast_module, memo_for, parameters_changed, reset_players
from .backend import kernels_for
from .evaluate import evaluate_scope
from .events import ENTER, EXIT, EXTERNAL, MOVER, DEFERRED, FrameEvents, frame_events
from .mover import MoverConfig, MoverState, matrices, step as mover_step
from .state import NO_SOURCE, Env, RuntimeState, values
from .trace import Trace, explain as _explain


@dataclass
class Frame:
    """The result of one update.

    - `pose`: `Pose` with `floats` (count, M) — the rig's floats only, in
      `graph.float_names` order — and `quats` (count, N, 4), w first: a view of four
      (count, N) component planes, the runtime's own layout (not C-contiguous: use
      `np.ascontiguousarray` where a consumer needs C order or a buffer);
    - `mover`: (count, 4, 4) world matrices of the movers (identity when the graph
      has no `mover:`);
    - `events`: `FrameEvents` of this update (instance, time, event, kind, …);
    - `time`: t_k, the end of the update's interval; `index`: k.
    """

    pose: Pose
    mover: np.ndarray
    events: FrameEvents
    time: float
    index: int


class InstanceSet:
    """`count` instances of a compiled graph (see the module docstring)."""

    def __init__(self, graph, count: int, seed: int | None = None, *, prune: bool = True,
                 backend: str | None = None):
        self.graph = graph
        self.count = int(count)
        self.prune = bool(prune)
        self.rng = np.random.default_rng(seed)
        self._st = RuntimeState(graph, self.count)
        self._st.prune = self.prune
        # What depends on parameters only (blend-space weights, sync rates, conditions of
        # small sets), kept until a parameter changes: `advance.memo_for`.
        self._st.param_memo = {}
        # The kernel backend (graphrt.runtime.backend): None asks the graph's, then $GRAPHRT_BACKEND.
        self._st.kernels = kernels_for(backend if backend is not None else getattr(graph, "backend", None))
        self.backend = "numpy" if self._st.kernels is None else self._st.kernels.name
        self._st.launch_fn = self._launch
        self._mover_cfg = MoverConfig.from_spec(graph.mover.spec) if graph.mover is not None else None
        self._launches = np.full(self.count, np.nan)
        self._launch_pending = False
        self._fast_mover_for: MoverConfig | None = None     # the config `_fast_mover` decided for
        self._fast_mover_kernel = None
        self._no_events: FrameEvents | None = None     # shared by frames without events (all arrays empty)
        self._callbacks: list[tuple[str, object, Callable]] = []
        self._vel_col = graph.layout.float_names.index("mover.velocity")
        self._init_rows(np.arange(self.count))

    # -- set up / reset ---------------------------------------------------------------------
    def _init_rows(self, rows: np.ndarray) -> None:
        st = self._st
        g = self.graph
        st.params[:, rows] = g.parameters.defaults[:, None]
        parameters_changed(st)
        st.cur[:, rows] = np.array([m.initial for m in g.machines], dtype=np.int32)[:, None] if g.machines else 0
        st.src[:, rows] = NO_SOURCE
        st.tis[:, rows] = 0.0
        st.fade_el[:, rows] = 0.0
        st.out_valid[:, rows] = False
        st.event_counts[:, rows] = 0
        zero = np.zeros(rows.shape[0])
        reset_players(st, 0, rows, zero, None)
        for mid in g.scopes[0].machines:
            mach.enter_state(st, mid, rows, zero, np.full(rows.shape[0], g.machines[mid].initial), None)
        st.enter_off[:, rows] = 0.0
        self._launches[rows] = np.nan
        fresh = MoverState.initial(rows.shape[0], self._mover_cfg)
        if not st.mover:     # first call: every row
            st.mover = {f: np.array(getattr(fresh, f)) for f in _MOVER_FIELDS}
        else:
            for f in _MOVER_FIELDS:
                st.mover[f][rows] = getattr(fresh, f)

    def reset(self, where=None) -> None:
        """Restart the chosen instances: parameters to defaults, machines to their
        initial states, players to their start, movers to the origin. Their pending
        events are dropped. Others are untouched."""
        rows = self._rows(where)
        st = self._st
        if st.log.size:
            gone = np.isin(st.log.col("inst"), rows)
            keep = np.flatnonzero(~gone)
            for n, col in st.log.cols.items():
                col[: keep.size] = col[keep]
            st.log.size = keep.size
        self._init_rows(rows)

    # -- parameters -----------------------------------------------------------------------
    def set(self, name: str, value) -> None:
        """Set a parameter for every instance: a scalar or an array of shape (count,).

        bool parameters take booleans (or 0/1), int parameters whole numbers, float
        parameters finite numbers. A wrong type is a TypeError — booleans are only for
        bool parameters, as for a document's `default:` (a mask passed where a number is
        meant would otherwise read as 0/1); values outside [min, max] are a ValueError."""
        p = self.graph.parameters
        i = self._param_index(name)
        kind = p.types[i]
        arr = np.asarray(value)
        if arr.ndim not in (0, 1) or (arr.ndim == 1 and arr.shape[0] != self.count):
            raise ValueError(f"parameter {name!r}: expected a scalar or shape ({self.count},), got shape {arr.shape}")
        if arr.dtype.kind not in "biuf":
            raise TypeError(f"parameter {name!r} is {kind}: expected numbers, got {arr.dtype}")
        if arr.dtype.kind == "b" and kind != "bool":
            raise TypeError(f"parameter {name!r} is {kind}: expected numbers, got "
                            f"{'a bool' if arr.ndim == 0 else 'a bool array'} ({_first(arr)!r})")
        v = arr.astype(np.float64)
        if not np.isfinite(v).all():
            raise ValueError(f"parameter {name!r}: values must be finite")
        if kind == "bool" and not ((v == 0.0) | (v == 1.0)).all():
            raise TypeError(f"parameter {name!r} is bool: expected true/false (or 0/1), "
                            f"got {_first(arr[~((v == 0.0) | (v == 1.0))])!r}")
        if kind == "int" and not (np.floor(v) == v).all():
            raise TypeError(f"parameter {name!r} is int: expected whole numbers, got {_first(arr[np.floor(v) != v])!r}")
        lo, hi = p.minimum[i], p.maximum[i]
        if v.size and (v.min() < lo or v.max() > hi):      # finite: min/max are exact
            bad = v[(v < lo) | (v > hi)]
            raise ValueError(f"parameter {name!r}: {bad.flat[0]:g} is outside its range [{lo:g}, {hi:g}]")
        self._st.params[i] = v
        parameters_changed(self._st)

    def set_ground(self, height_fn) -> None:
        """Replace the document's ground plane by a height field for this instance set:
        `height_fn(x, z) -> heights`, called with (count,) arrays of mover positions (it
        must be vectorised). The mover stands on it and sends NEAR_GROUND against it.
        Configuration, not state: `snapshot()` does not hold it."""
        if self._mover_cfg is None:
            raise ValueError(f"graph '{self.graph.name}' has no `mover:` to stand on a ground")
        if not callable(height_fn):
            raise TypeError("set_ground takes a function height_fn(x, z) -> heights")
        self._mover_cfg = MoverConfig.from_spec(self.graph.mover.spec, height_fn=height_fn)

    def get(self, name: str) -> np.ndarray:
        """A copy of a parameter's values, (count,), as bool / int64 / float64."""
        i = self._param_index(name)
        v = self._st.params[i].copy()
        kind = self.graph.parameters.types[i]
        return v.astype(bool) if kind == "bool" else v.astype(np.int64) if kind == "int" else v

    def _param_index(self, name: str) -> int:
        p = self.graph.parameters
        try:
            return p.index[name]
        except KeyError:
            raise KeyError(f"unknown parameter {name!r}; parameters: {', '.join(p.names) or 'none'}") from None

    # -- events and states --------------------------------------------------------------------
    def send(self, event: str, where=None) -> None:
        """Send an event to the chosen instances; it applies at the start of the next
        update, after events sent before it."""
        eid = self.graph.event_id(event)
        rows = self._rows(where)
        if rows.size:
            mach.add_broadcast(self._st, rows, 0.0, eid, EXTERNAL)

    def play(self, node: str, state: str, fade: float = 0.0, where=None, curve: str = "linear") -> None:
        """Force `state` of the machine at `node` (e.g. "main" or "main/air") on the chosen
        instances now (Unity's CrossFade): on_exit/on_enter run, players restart, and a
        fade > 0 cross-dissolves from the current pose. Instances where that machine is not
        live (its parent state is not current) are left alone."""
        m = self.graph.machine(node)
        target = _state_of(m, node, state)
        try:
            fade = float(fade)
        except (TypeError, ValueError):
            raise ValueError(f"play: fade must be a number of seconds, got {fade!r}") from None
        if not math.isfinite(fade) or fade < 0:
            raise ValueError(f"play: fade must be a finite number of seconds >= 0, got {fade}")
        if curve not in mach.FADE_CURVES:
            raise ValueError(f"play: curve must be one of {', '.join(mach.FADE_CURVES)}, got {curve!r}")
        rows = self._rows(where)
        rows = rows[self._st.machine_live(m.index, rows)]
        self._st.t0 = self._st.time
        mach.play(self._st, m.index, target, fade, rows, curve)

    def state(self, node: str) -> np.ndarray:
        """Active state path of the machine at `node` per instance, e.g. "air/float"
        (nested machine states joined by "/"), dtype <U."""
        m = self.graph.machine(node)
        return self._state_paths(m.index, np.arange(self.count))

    def _state_paths(self, mid: int, rows: np.ndarray) -> np.ndarray:
        m = self.graph.machines[mid]
        cur = self._st.cur[mid, rows]
        names = np.array([s.name for s in m.states])
        out = names[cur]
        for si, s in enumerate(m.states):
            if s.nested >= 0:
                sel = cur == si
                if sel.any():
                    inner = self._state_paths(s.nested, rows[sel])
                    out = out.astype(object)
                    out[sel] = np.char.add(s.name + "/", inner)
        return out.astype(str)

    def is_live(self, node: str) -> np.ndarray:
        """(count,) bool: where the machine at `node` runs (its enclosing states are current)."""
        return self._st.machine_live(self.graph.machine(node).index, np.arange(self.count))

    def state_index(self, node: str) -> np.ndarray:
        """Current state index (into `graph.machine(node).states`) per instance."""
        return self._st.cur[self.graph.machine(node).index].copy()

    def time_in_state(self, node: str) -> np.ndarray:
        return self._st.tis[self.graph.machine(node).index].copy()

    # -- stepping -------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """t_k of the last update (0 before the first)."""
        return self._st.time

    @property
    def frame_index(self) -> int:
        return self._st.k

    def _interval(self, dt: float) -> tuple[float, float]:
        st = self._st
        if st.base_dt is None or dt != st.base_dt:
            st.base_dt, st.base_time, st.base_k = dt, st.time, st.k
        t1 = st.base_time + (st.k + 1 - st.base_k) * dt
        return st.time, t1

    def update(self, dt: float) -> Frame:
        """Advance every instance by one update of length dt (seconds) and return it."""
        dt = float(dt)
        if not math.isfinite(dt) or dt <= 0:
            raise ValueError(f"dt must be a positive number of seconds, got {dt}")
        st = self._st
        g = self.graph
        t0, t1 = self._interval(dt)
        st.t0, st.dt = t0, t1 - t0
        all_rows = st.all_idx
        mach.begin_update(st)
        mach.start_conditions(st)
        advance_scope(st, 0, all_rows, st.zeros, st.falses)
        mach.process_events(st)
        mach.end_of_update(st)
        pose, weight = evaluate_scope(st, 0, all_rows)
        self._rest_where_weightless(pose, weight)
        if st.log.size:
            events = frame_events(st.log, t0, g.events, self._state_name)
        else:
            if self._no_events is None:
                self._no_events = FrameEvents.empty(g.events, self._state_name)
            events = self._no_events
        st.log.clear()
        for ev, inst, scope, kind, tree in st.deferred_rows:
            st.log.add([inst], 0.0, ev, scope=scope, kind=DEFERRED if kind != mach.FINAL else kind, tree=tree)
        st.deferred_rows = []
        mover = self._move(pose, st.dt)
        st.time, st.k = t1, st.k + 1
        frame = Frame(Pose(pose.floats[:, : g.layout.num_rig_floats].copy(), pose.quats),
                      mover, events, t1, st.k)
        self._notify(frame)
        return frame

    def _rest_where_weightless(self, pose: Pose, weight) -> None:
        """A graph output of weight 0 (every player under it stopped) is the rest pose, as a
        blend node whose inputs all weigh 0 gives it: `output: s` and `dissolve(s, s)` of
        a stopped `s` agree."""
        if type(weight) is np.ndarray and weight.ndim == 1:      # the usual case, without np.ndim/asarray
            still = weight == 0
            if not np.count_nonzero(still):
                return
        elif weight is None or np.ndim(weight) == 0:
            if weight is None or float(weight) != 0.0:
                return
            still = slice(None)
        else:
            still = np.asarray(weight) == 0
            if not np.count_nonzero(still):
                return
        rest = self.graph.layout.rest_pose(1, pose.floats.dtype)
        pose.floats[still] = rest.floats[0]
        pose.quats[still] = rest.quats[0]

    # -- mover ---------------------------------------------------------------------------
    def _launch(self, rows: np.ndarray, speed: np.ndarray) -> None:
        self._launches[rows] = speed
        self._launch_pending = True

    def _fast_mover(self):
        """A `graphrt.fast.mover.MoverKernel` when the compiled backend runs and it covers
        this set's mover (flat ground, no walls), else None: built once per mover config."""
        cfg = self._mover_cfg
        if self._fast_mover_for is not cfg:
            self._fast_mover_for, self._fast_mover_kernel = cfg, None
            if self._st.kernels is not None:
                fast_mover = fast_module("mover")      # imports numba: only for that backend
                if fast_mover.covers(cfg):
                    self._fast_mover_kernel = fast_mover.MoverKernel(cfg)
        return self._fast_mover_kernel

    def _mover_inputs(self, keep: bool) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The mover's `speed` and `turn_rate` expressions' values (None where the document
        has none). `keep`: the caller only reads them (the compiled step), so values of
        parameters only are kept while the parameters stay (`advance.memo_for`)."""
        mv = self.graph.mover
        if mv.speed is None and mv.turn_rate is None:
            return None, None
        env = Env(self._st, self._st.all_idx)
        memo = memo_for(env, self.count, mv, (mv.speed, mv.turn_rate)) if keep else None
        if memo is not None:
            kept = memo.get(mv)
            if kept is not None:
                return kept
        n = self.count
        inputs = (values(mv.speed, env, n) if mv.speed is not None else None,
                  values(mv.turn_rate, env, n) if mv.turn_rate is not None else None)
        if memo is not None:
            memo[mv] = inputs
        return inputs

    def _move(self, pose: Pose, dt: float) -> np.ndarray:
        st = self._st
        g = self.graph
        if self._mover_cfg is None:
            return np.tile(np.eye(4, dtype=st.dtype), (self.count, 1, 1))
        kernel = self._fast_mover()
        wanted, turn = self._mover_inputs(kernel is not None)
        speed = wanted if wanted is not None else \
            pose.floats[:, self._vel_col].astype(np.float64, copy=False)     # read only
        launch = None
        if self._launch_pending:      # set by _launch (on_enter: launch) and restore()
            self._launch_pending = False
            if np.isfinite(self._launches).any():
                launch = self._launches
        root = pose.floats[:, g.layout.mover_columns].astype(np.float64) if self._mover_cfg.root_motion else None
        if kernel is not None:
            # One compiled call instead of step's ~35 numpy calls and `matrices`; it
            # updates the state arrays in place (nothing else holds them: snapshots copy).
            out = np.empty((self.count, 4, 4), dtype=st.dtype)
            near = np.empty(self.count, dtype=bool)
            if kernel.step(st.mover, dt, speed, turn, root, launch, near, out):
                mach.add_broadcast(st, np.flatnonzero(near), 0.0, g.event_index["NEAR_GROUND"], MOVER)
            if launch is not None:
                self._launches[:] = np.nan
            return out
        state = MoverState(*[st.mover[f] for f in _MOVER_FIELDS])
        new, ev = mover_step(self._mover_cfg, state, dt, speed=speed, turn_rate=turn, root_delta=root,
                             launch=launch)
        if launch is not None:
            self._launches[:] = np.nan
        # The new state's arrays are step's own (or the old state's where unchanged) and
        # are only ever replaced or written by row (reset, restore): keep them, no copies.
        for f in _MOVER_FIELDS:
            st.mover[f] = getattr(new, f)
        for eid, hits in ((g.event_index["NEAR_GROUND"], ev.near_ground), (g.event_index["HIT_WALL"], ev.hit_wall)):
            if np.count_nonzero(hits):
                mach.add_broadcast(st, np.flatnonzero(hits), 0.0, eid, MOVER)
        return matrices(new, dtype=st.dtype)

    # -- host callbacks ---------------------------------------------------------------------
    def on(self, event: str, fn: Callable[[FrameEvents], object]) -> None:
        """Call `fn(events)` after each update in which `event` happened, with that
        event's rows (all instances at once)."""
        self.graph.event_id(event)
        self._callbacks.append(("event", self.graph.event_index[event], fn))

    def on_enter(self, node: str, state: str, fn: Callable[[FrameEvents], object]) -> None:
        """Call `fn(events)` after each update in which instances entered `state` of the
        machine at `node` (one row per instance and entry)."""
        m = self.graph.machine(node)
        self._callbacks.append(("enter", (m.index, _state_of(m, node, state)), fn))

    def on_exit(self, node: str, state: str, fn: Callable[[FrameEvents], object]) -> None:
        m = self.graph.machine(node)
        self._callbacks.append(("exit", (m.index, _state_of(m, node, state)), fn))

    def _notify(self, frame: Frame) -> None:
        ev = frame.events
        if not self._callbacks or len(ev) == 0:
            return
        for kind, key, fn in self._callbacks:
            if kind == "event":
                sel = ev.event == key
            else:
                sel = (ev.kind == (ENTER if kind == "enter" else EXIT)) & (ev.source == key[0]) & (ev.state == key[1])
            if sel.any():
                fn(ev.select(sel))

    # -- state save / inspection -------------------------------------------------------------
    def snapshot(self) -> dict:
        """Everything about the instances (parameters, players, machines, fades, movers,
        queued events, time), copied: `restore(snap)` brings it back exactly."""
        snap = self._st.snapshot()
        snap["launches"] = self._launches.copy()
        return snap

    def restore(self, snap: dict) -> None:
        self._st.restore(snap)
        parameters_changed(self._st)
        self._launches[...] = snap["launches"]
        self._launch_pending = True

    def trace(self) -> Trace:
        """Every transition so far: time, instance, machine, from, to, cause."""
        return Trace.from_log(self.graph, self._st.trace)

    def explain(self, state: str, machine: str | None = None, instance: int = 0) -> list[dict]:
        """The transitions leaving `state` and, for `instance`, whether each one's event
        has arrived and its condition's current value (`graphrt.runtime.trace.explain`)."""
        return _explain(self.graph, state, machine, self, instance)

    # -- helpers -----------------------------------------------------------------------------
    def _rows(self, where) -> np.ndarray:
        if where is None:
            return np.arange(self.count)
        w = np.asarray(where)
        if w.dtype == bool:
            if w.shape != (self.count,):
                raise ValueError(f"a boolean `where` needs shape ({self.count},), got {w.shape}")
            return np.flatnonzero(w)
        if w.dtype.kind not in "iu":
            raise TypeError(f"`where` must be a boolean mask or instance indices, got {w.dtype}")
        idx = np.unique(w.reshape(-1).astype(np.int64))
        if idx.size and (idx[0] < 0 or idx[-1] >= self.count):
            raise IndexError(f"instance index out of range 0..{self.count - 1}")
        return idx

    def _state_name(self, mid: int, s: int) -> str:
        return self.graph.machines[mid].states[s].name

    def _machine_current(self, mid: int, instance: int) -> int:
        return int(self._st.cur[mid, instance])

    @property
    def _event_counts(self) -> np.ndarray:
        return self._st.event_counts

    def _condition_value(self, mid: int, expr, instance: int) -> bool:
        env = Env(self._st, np.array([instance]), mid, offset=0.0)
        self._st.enter_off[mid, instance] = -self._st.tis[mid, instance]
        return bool(values(expr, env, 1)[0] != 0)


_MOVER_FIELDS = ("position", "yaw", "vertical_velocity", "speed", "turn_rate", "grounded", "near_armed", "touching")


def _state_of(machine, node: str, state: str) -> int:
    """The index of `state` in `machine`, or a KeyError that lists the machine's states."""
    try:
        return machine.state_index(state)
    except KeyError:
        raise KeyError(f"machine {node!r} has no state {state!r}; states: "
                       f"{', '.join(s.name for s in machine.states)}") from None


def _first(values: np.ndarray):
    """The first of some given values as a Python scalar, to name it in an error."""
    return np.asarray(values).flat[0].item()
