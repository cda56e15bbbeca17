"""Loading and compiling a graph: `load(path) -> CompiledGraph`.

`load` validates the document (`graphrt.compile.validate`), raises `GraphError` when it
has errors, and compiles it once: the pose layout, the clips bound to it (with their
marker tables and the constant `mover.velocity` channel), the parameter table, the event
ids, and a fixed schedule of ops per scope (`graphrt.runtime.schedule`).

A `CompiledGraph` is immutable and holds no per-instance state, so one loaded graph
serves any number of instance sets: ``graph.instantiate(count)``.
"""
from __future__ import annotations

import dataclasses

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from ..clip import Clip
from ..diagnostics import Diagnostic, GraphError
from ..document import models as m
from ..rig import Rig
from .advance import build_advance_plans
from .layout import MOVER_EXTRAS, PoseLayout
from .compiler import Compiler, build_tables, compile_expression
from .machines import Delivery, build_delivery
from .sync import SyncGroup as SyncTable
from .rootmotion import RootMotion, extract_root_motion
from .schedule import Expr, Machine, Player, Scope, SyncGroup

# Modules `load` needs that are otherwise imported lazily during the first load (numpy
# imports numpy.ma on the first np.unique): imported with the runtime, so the first
# load in a process costs what later ones do (module imports are not load work).
import numpy.ma  # noqa: E402,F401
from .. import kinematics, masks, mirror  # noqa: E402,F401
from ..compile import inline_rig  # noqa: E402,F401

PARAM_TYPES = ("float", "int", "bool")


@dataclass(frozen=True, eq=False)
class ParameterTable:
    """Parameters as arrays: index i is `names[i]`; `minimum`/`maximum` are ±inf when open."""

    names: tuple[str, ...]
    types: tuple[str, ...]
    defaults: np.ndarray
    minimum: np.ndarray
    maximum: np.ndarray
    index: Mapping[str, int]

    @classmethod
    def build(cls, specs: Mapping[str, m.ParameterSpec]) -> "ParameterTable":
        names = tuple(specs)
        types = tuple(s.type for s in specs.values())
        defaults = np.array([float(s.default) if s.default is not None else 0.0 for s in specs.values()])
        lo = np.array([-np.inf if s.min is None else float(s.min) for s in specs.values()])
        hi = np.array([np.inf if s.max is None else float(s.max) for s in specs.values()])
        return cls(names, types, defaults, lo, hi, {n: i for i, n in enumerate(names)})


@dataclass(frozen=True, eq=False)
class BoundClip:
    """A clip in the runtime layout plus what players need at run time.

    Player times are *local*: seconds from the clip's start, 0 … duration.
    `marker_times` (sorted) and `marker_events` (event ids) list every marker and clip
    event; `velocity` is the clip's `velocity:` (also the constant `mover.velocity`)."""

    name: str
    clip: Clip
    duration: float
    marker_times: np.ndarray
    marker_events: np.ndarray
    velocity: float
    sync_offset: float
    dtype: np.dtype
    root_motion: RootMotion | None = None   # mover-channel deltas per update (has_motion)

    def sample(self, local_times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(floats (n, M), quats (n, Q, 4)) at local times (n,)."""
        t = np.asarray(local_times, dtype=np.float64)
        if self.clip.start != 0.0:      # (adding 0.0 would only copy)
            t = self.clip.start + t
        pose = self.clip.evaluate(t, dtype=self.dtype)
        return pose.floats, pose.quats


@dataclass(frozen=True, eq=False)
class MoverSettings:
    """The document's `mover:` compiled: expressions plus constants (docs/mover.md)."""

    spec: m.MoverSpec
    speed: Expr | None
    turn_rate: Expr | None


@dataclass(frozen=True, eq=False)
class CompiledGraph:
    """An immutable, loaded graph. See the module docstring."""

    name: str
    source: str | None
    rig: Rig
    dtype: np.dtype
    layout: PoseLayout                    # rig floats + MOVER_EXTRAS, quaternion slots
    clips: tuple[BoundClip, ...]
    parameters: ParameterTable
    events: tuple[str, ...]
    event_index: Mapping[str, int]
    scopes: tuple[Scope, ...]
    players: tuple[Player, ...]
    syncs: tuple[SyncGroup, ...]
    machines: tuple[Machine, ...]
    mover: MoverSettings | None
    delivery: Delivery
    sync_tables: tuple = ()               # graphrt.runtime.sync.SyncGroup per sync group
    diagnostics: tuple[Diagnostic, ...] = ()
    machine_index: Mapping[str, int] = field(default_factory=dict)
    advance_plans: tuple = ()             # graphrt.runtime.advance.AdvancePlan per scope
    backend: str | None = None            # default kernel backend of its instance sets (None: $GRAPHRT_BACKEND or numpy)

    @property
    def root(self) -> Scope:
        return self.scopes[0]

    @property
    def float_names(self) -> tuple[str, ...]:
        """The rig's float channels: the columns of `Frame.pose.floats`."""
        return self.layout.float_names[: self.layout.num_rig_floats]

    @property
    def quat_names(self) -> tuple[str, ...]:
        return self.layout.quat_names

    def event_id(self, name: str) -> int:
        try:
            return self.event_index[name]
        except KeyError:
            raise KeyError(f"unknown event {name!r}; known: {', '.join(self.events)}") from None

    def machine(self, path: str) -> Machine:
        """The machine at a state_machine node path (``main``, ``main/air``)."""
        try:
            return self.machines[self.machine_index[path]]
        except KeyError:
            known = ", ".join(self.machine_index) or "none"
            raise KeyError(f"no state machine at {path!r}; machines: {known}") from None

    def instantiate(self, count: int = 1, seed: int | None = None, *, prune: bool = True,
                    backend: str | None = None):
        """A new `InstanceSet` of `count` characters at their initial states; `backend`
        ("numpy", "numba", "auto"; None: this graph's) does the arithmetic."""
        from .instances import InstanceSet
        return InstanceSet(self, count, seed=seed, prune=prune, backend=backend)

    def warm_up(self, backend: str | None = None, updates: int = 30) -> float:
        """Compile (or load from numba's cache) the kernels this graph needs now, instead
        of in the first updates of a real instance set; returns the seconds it took.

        Runs a throwaway set of a few characters whose parameters span their ranges and
        which receive every event once, so fades, blends and samplers of most paths run.
        A path it never reaches still compiles on first use. With the numpy backend
        there is nothing to compile and this is just a short run.
        """
        import time
        start = time.perf_counter()
        crowd = self.instantiate(4, seed=0, backend=backend)
        table = self.parameters
        for i, name in enumerate(table.names):
            lo, hi = float(table.minimum[i]), float(table.maximum[i])
            lo, hi = (lo if np.isfinite(lo) else -1.0), (hi if np.isfinite(hi) else 1.0)
            if table.types[i] == "bool":
                crowd.set(name, np.array([False, True, False, True]))
            elif table.types[i] == "int":
                crowd.set(name, np.round(np.linspace(lo, hi, 4)))
            else:
                crowd.set(name, np.linspace(lo, hi, 4))
        for k in range(updates):
            if k < len(self.events):
                crowd.send(self.events[k], where=[k % 4])
            crowd.update(1 / 60)
        return time.perf_counter() - start


# -- loading -------------------------------------------------------------------------------

def load(path: str | os.PathLike, roots: Sequence[str | os.PathLike] = (), dtype=np.float64,
         strict: bool = False, backend: str | None = None) -> CompiledGraph:
    """Validate and compile the graph at `path`.

    Raises `GraphError` listing every problem when the document has errors (or, with
    `strict=True`, warnings). `roots` are extra folders the document may read assets from.
    `backend` ("numpy", "numba" or "auto") is the default kernel backend of the graph's
    instance sets (graphrt.runtime.backend); it is checked here, so a missing numba fails
    at load, not at the first update.
    """
    from .backend import resolve
    if backend is not None:
        backend = resolve(backend)
    from ..compile.validate import validate_file
    result = validate_file(path, roots)
    diags = list(result.diagnostics)
    bad = [d for d in diags if d.is_error or strict]
    if bad:
        raise GraphError(bad)
    graph = compile_graph(result.document, result.rig, result.clips, dtype=dtype,
                          source=str(path), diagnostics=diags)
    return graph if backend is None else dataclasses.replace(graph, backend=backend)


def compile_graph(document: m.GraphDocument, rig: Rig, clips: Mapping[str, Clip], *,
                  dtype=np.float64, source: str | None = None,
                  diagnostics: Sequence[Diagnostic] = ()) -> CompiledGraph:
    """Compile a validated document with its loaded rig and clips (by document clip name)."""
    dtype = np.dtype(dtype)
    if dtype not in (np.dtype(np.float64), np.dtype(np.float32)):
        raise ValueError(f"dtype must be float64 or float32, got {dtype}")
    layout = PoseLayout.from_rig(rig, MOVER_EXTRAS)
    float_names = layout.float_names
    rest_floats = np.array(layout.rest_floats, dtype=np.float64)
    rest_quats = np.array(layout.rest_quats, dtype=np.float64).reshape(-1, 4)
    params = ParameterTable.build(document.parameters)

    names = list(document.clips)
    bound: list[Clip] = []
    for name in names:
        spec = document.clips[name]
        clip = clips[name]
        if spec.range is not None and not (clip.start == spec.range[0] and clip.end == spec.range[1]):
            clip = clip.cut(*spec.range)
        if spec.root_motion == "extract":
            try:
                clip = extract_root_motion(clip, rig)
            except ValueError as err:
                raise GraphError(Diagnostic("root-motion", f"clip '{name}': {err}", file=source,
                                            path=("clips", name, "root_motion"))) from None
        rest = rest_floats.copy()
        rest[float_names.index("mover.velocity")] = spec.velocity or 0.0
        clip = clip.bind_layout(float_names, rig.quat_names, rest, rest_quats, strict=False)
        bound.append(clip)

    def sample_const(ci: int, t: float) -> tuple[np.ndarray, np.ndarray]:
        c = bound[ci]
        p = c.evaluate(np.array([c.start + t]))
        return p.floats[0].astype(np.float64), p.quats[0].astype(np.float64)

    compiler = Compiler(document, layout, clip_index={n: i for i, n in enumerate(names)},
                        params=params.index, sample_clip=sample_const)
    program = compiler.run()
    ev = program.events

    clips_out = []
    for i, name in enumerate(names):
        spec = document.clips[name]
        c = bound[i]
        marks: list[tuple[float, int]] = []
        for mname, times in list(c.markers.items()) + list(spec.markers.items()) + list(spec.events.items()):
            marks.extend((float(t), ev.id(mname)) for t in times)
        marks = sorted(set(marks))
        clips_out.append(BoundClip(
            name=name, clip=c, duration=float(c.duration),
            marker_times=np.array([t for t, _ in marks], dtype=np.float64),
            marker_events=np.array([e for _, e in marks], dtype=np.int32),
            velocity=float(spec.velocity or 0.0),
            sync_offset=float(spec.sync.offset) if spec.sync else 0.0, dtype=dtype,
            root_motion=RootMotion.build(c)))
    build_tables(program)   # after the clips' own marker names joined the event ids

    mover = None
    if document.mover is not None:
        ms = document.mover
        mover = MoverSettings(ms, compile_expression(ms.speed, params.index) if ms.speed is not None else None,
                              compile_expression(ms.turn_rate, params.index) if ms.turn_rate is not None else None)
    return CompiledGraph(
        name=document.name or (Path(source).stem if source else "graph"), source=source, rig=rig,
        dtype=dtype, layout=layout, clips=tuple(clips_out), parameters=params, events=tuple(ev.names),
        event_index={n: i for i, n in enumerate(ev.names)}, scopes=tuple(program.scopes),
        players=tuple(program.players), syncs=tuple(program.syncs), machines=tuple(program.machines),
        mover=mover, sync_tables=tuple(
            SyncTable.build([clips_out[program.players[p].clip].sync_offset for p in grp.players],
                            [clips_out[program.players[p].clip].duration for p in grp.players],
                            [clips_out[program.players[p].clip].velocity for p in grp.players])
            for grp in program.syncs),
        delivery=build_delivery(tuple(program.scopes), tuple(program.machines)),
        diagnostics=tuple(diagnostics),
        machine_index={mc.path: mc.index for mc in program.machines},
        advance_plans=build_advance_plans(program.scopes, program.players, clips_out, program.syncs))
