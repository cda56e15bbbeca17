"""Document → compiled schedule: flattens subgraphs and machines into scopes of ops.

`compile_document` walks a validated `GraphDocument` once; loops over nodes, states and
transitions happen here, at load time, never per frame. The result is a `Program`
(scopes, players, sync groups, machines, event names) that `CompiledGraph` wraps.
Validation has already rejected dangling names, cycles and self-including machines,
so this module trusts the document and only asserts.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Mapping, Sequence

import numpy as np

from ..document import models as m
from ..document.expr import compile_expr
from .blendspace import Blendspace
from .layout import PoseLayout
from .schedule import (Action, BlendOp, BlendspaceOp, CombineOp, Expr, Machine, MachineOp, Op,
                       Player, PlayerOp, PoseOp, Scope, State, SyncGroup, Transition,
                       topological_order)

BUILTIN_EVENTS = ("END", "NEAR_GROUND", "HIT_WALL")
SPECIAL_NAMES = ("time_in_state", "phase")


class EventNames:
    """Event name ↔ id, growing while compiling and frozen afterwards."""

    def __init__(self, names: Sequence[str] = ()):
        self.names: list[str] = []
        self._ids: dict[str, int] = {}
        for n in names:
            self.id(n)

    def id(self, name: str) -> int:
        i = self._ids.get(name)
        if i is None:
            i = self._ids[name] = len(self.names)
            self.names.append(name)
        return i

    def get(self, name: str) -> int | None:
        return self._ids.get(name)


@dataclass
class Program:
    scopes: list[Scope] = field(default_factory=list)
    players: list[Player] = field(default_factory=list)
    syncs: list[SyncGroup] = field(default_factory=list)
    machines: list[Machine] = field(default_factory=list)
    events: EventNames = field(default_factory=EventNames)


def compile_expression(value, params: Mapping[str, int] | None = None) -> Expr:
    """Compile an expression as written (number, bool or string) into an `Expr`
    (`graphrt.document.expr.compile_expr`; constants are folded)."""
    if isinstance(value, bool):
        return Expr(str(value).lower(), 1.0 if value else 0.0, None, ())
    if isinstance(value, (int, float)):
        return Expr(repr(value), float(value), None, ())
    ev = compile_expr(value)
    if ev.is_constant:
        return Expr(value, float(ev.constant), None, ())
    return Expr(value, None, ev, tuple(ev.names))


@dataclass
class _Context:
    """Where a scope sits: enclosing machine/state, ancestors chain, depth, tree."""

    machine: int = -1
    state: int = -1
    ancestors: tuple[tuple[int, int], ...] = ()
    depth: int = 0
    tree: int = -1


class Compiler:
    """One pass over the document; see the module docstring."""

    def __init__(self, doc: m.GraphDocument, layout: PoseLayout, *, clip_index: Mapping[str, int],
                 params: Mapping[str, int],
                 sample_clip: Callable[[int, float], tuple[np.ndarray, np.ndarray]]):
        self.doc = doc
        self.layout = layout
        self.float_index = {n: i for i, n in enumerate(layout.float_names)}
        self.rest_floats = np.array(layout.rest_floats, dtype=np.float64)
        self.rest_quats = np.array(layout.rest_quats, dtype=np.float64)
        self.clip_index = clip_index
        self.params = params
        self.sample_clip = sample_clip
        self._named: dict[str, list[int]] = {}
        self.program = Program(events=EventNames(BUILTIN_EVENTS))
        self._tree_count = 0
        ev = self.program.events
        for name in doc.events:
            ev.id(name)
        for spec in doc.clips.values():
            for name in list(spec.markers) + list(spec.events):
                ev.id(name)

    # -- entry ------------------------------------------------------------------------------
    def run(self) -> Program:
        self._scope(self.doc.nodes, self.doc.output, "", parent=-1, ctx=_Context())
        self._named_syncs()
        return self.program

    def expr(self, value) -> Expr:
        return compile_expression(value, self.params)

    # -- scopes -----------------------------------------------------------------------------
    def _reserve_scope(self) -> int:
        self.program.scopes.append(None)  # type: ignore[arg-type]
        return len(self.program.scopes) - 1

    def _scope(self, nodes: Mapping[str, m.NodeSpec], output: str, prefix: str, *, parent: int,
               ctx: _Context) -> int:
        """Compile a node map (plus inlined subgraphs) into a new scope; returns its id."""
        index = self._reserve_scope()
        flat: dict[str, tuple[m.NodeSpec, tuple[str, ...]]] = {}
        out_name = self._flatten(nodes, output, prefix, flat)
        order = topological_order({k: v[1] for k, v in flat.items()})
        local: dict[str, int] = {}
        ops: list[Op] = []
        players: list[int] = []
        machines: list[int] = []
        sync_nodes: list[int] = []
        for full in order:
            spec, inputs = flat[full]
            in_idx = tuple(local[i] for i in inputs)
            op = self._op(full, spec, in_idx, index, len(ops), ctx, players, machines)
            local[full] = len(ops)
            if getattr(spec, "sync", None) is True:
                sync_nodes.append(len(ops))
            ops.append(op)
        syncs = [self._sync_group(index, ops, i) for i in sync_nodes]
        # Blend ops were built before their sync group existed: attach it now.
        for gid in syncs:
            if gid >= 0:
                g = self.program.syncs[gid]
                ops[g.driver] = replace(ops[g.driver], sync=gid)
        self.program.scopes[index] = Scope(
            index=index, path=prefix.rstrip("/"), ops=tuple(ops), output=local[out_name],
            parent=parent, machine=ctx.machine, state=ctx.state, players=tuple(players),
            syncs=tuple(s for s in syncs if s >= 0), machines=tuple(machines), depth=ctx.depth)
        return index

    def _flatten(self, nodes: Mapping[str, m.NodeSpec], output: str, prefix: str,
                 flat: dict) -> str:
        """Add `nodes` (names prefixed) to `flat`, inlining graph nodes; returns the full
        name of the node that `output` denotes."""
        alias: dict[str, str] = {}
        for name, spec in nodes.items():
            if spec.type == "graph":
                sub = self.doc.graphs[spec.graph]
                alias[name] = self._flatten(sub.nodes, sub.output, f"{prefix}{name}/", flat)

        def resolve(n: str) -> str:
            return alias.get(n, prefix + n)

        for name, spec in nodes.items():
            if spec.type != "graph":
                flat[prefix + name] = (spec, tuple(resolve(i) for i in _pose_inputs(spec)))
        return resolve(output)

    # -- ops -------------------------------------------------------------------------------
    def _op(self, name: str, spec: m.NodeSpec, inputs: tuple[int, ...], scope: int, position: int,
            ctx: _Context, players: list[int], machines: list[int]) -> Op:
        t = spec.type
        if t == "clip":
            pid = self._player(name, spec.clip, spec.rate, spec.paused, spec.start, spec.end,
                               spec.event, scope, spec.sync)
            players.append(pid)
            return PlayerOp(name, "clip", (), player=pid)
        if t == "pose":
            return self._pose(name, spec)
        if t in ("dissolve",):
            return BlendOp(name, t, inputs, factors=(self.expr(spec.t),))
        if t in ("add", "subtract", "mirror", "clamp"):
            return BlendOp(name, t, inputs)
        if t == "scale":
            return BlendOp(name, t, inputs, factors=(self.expr(spec.f),))
        if t == "add_scale":
            return BlendOp(name, t, inputs, factors=(self.expr(spec.f),))
        if t == "bilinear":
            return BlendOp(name, t, inputs, factors=(self.expr(spec.s), self.expr(spec.t)))
        if t == "trilinear":
            return BlendOp(name, t, inputs, factors=(self.expr(spec.s), self.expr(spec.t),
                                                     self.expr(spec.u)))
        if t == "blendspace":
            axes = [spec.x] + [a for a in (spec.y, spec.z) if a is not None]
            points = np.array([s.at for s in spec.samples], dtype=np.float64)
            return BlendspaceOp(name, t, inputs, space=Blendspace.build(points),
                                axes=tuple(self.expr(a) for a in axes))
        if t == "combine":
            return CombineOp(name, t, inputs, has_base=spec.base is not None,
                             masks=tuple(self._mask(p.mask) for p in spec.parts),
                             weights=tuple(self.expr(p.weight) for p in spec.parts))
        if t == "state_machine":
            mid = self._machine(spec.machine, name, scope, position, ctx)
            machines.append(mid)
            return MachineOp(name, t, (), machine=mid)
        raise AssertionError(f"unknown node type {t}")

    def _player(self, path: str, clip: str, rate, paused, start: float, end: str, event: str,
                scope: int, sync: str | None) -> int:
        pid = len(self.program.players)
        self.program.players.append(Player(
            index=pid, path=path, clip=self.clip_index[clip], rate=self.expr(rate),
            paused=self.expr(paused), start=float(start), end=end,
            end_event=self.program.events.id(event), scope=scope, sync=-1))
        if sync:
            self._named.setdefault(sync, []).append(pid)
        return pid

    def _pose(self, name: str, spec: m.PoseNode) -> PoseOp:
        floats = self.rest_floats.copy()
        quats = self.rest_quats.copy()
        if spec.clip is not None:
            time = self.expr(spec.time if spec.time is not None else 0.0)
            ci = self.clip_index[spec.clip]
            if not time.is_const:
                return PoseOp(name, "pose", (), floats=floats, quats=quats, clip=ci, time=time)
            floats, quats = self.sample_clip(ci, time.const)
        values: list[tuple[int, Expr]] = []
        for channel, value in (spec.values or {}).items():
            e = self.expr(value)
            i = self.float_index[channel]
            if e.is_const:
                floats[i] = e.const
            else:
                values.append((i, e))
        return PoseOp(name, "pose", (), floats=floats, quats=quats, values=tuple(values))

    def _mask(self, mask):
        """The columns a combine part's mask selects: a document mask name (its globs),
        a rig mask name, or a list of globs."""
        if isinstance(mask, str) and mask in self.doc.masks:
            mask = list(self.doc.masks[mask])
        return self.layout.mask_indices(mask)

    # -- sync --------------------------------------------------------------------------------
    def _sync_group(self, scope: int, ops: list[Op], driver: int) -> int:
        """The players below a `sync: true` node, with the weight path to each."""
        members: list[int] = []
        paths: list[tuple[tuple[int, int], ...]] = []

        def walk(i: int, path: tuple[tuple[int, int], ...]) -> None:
            op = ops[i]
            if isinstance(op, PlayerOp):
                if op.player not in members:
                    members.append(op.player)
                    paths.append(path)
                return
            for k, j in enumerate(op.inputs):
                walk(j, path + ((i, k),))

        walk(driver, ())
        if not members:
            return -1
        gid = len(self.program.syncs)
        self.program.syncs.append(SyncGroup(gid, ops[driver].name, scope, driver, tuple(members),
                                            tuple(paths)))
        for pid in members:
            p = self.program.players[pid]
            self.program.players[pid] = replace(p, sync=gid)
        return gid

    def _named_syncs(self) -> None:
        """Clip `sync: NAME` groups: players of one name in one scope share a phase, each
        weighing the same (a `sync: true` node's group takes precedence)."""
        for name, pids in self._named.items():
            by_scope: dict[int, list[int]] = {}
            for p in pids:
                if self.program.players[p].sync < 0:
                    by_scope.setdefault(self.program.players[p].scope, []).append(p)
            for scope, members in by_scope.items():
                gid = len(self.program.syncs)
                self.program.syncs.append(SyncGroup(gid, name, scope, -1, tuple(members)))
                for pid in members:
                    self.program.players[pid] = replace(self.program.players[pid], sync=gid)
                sc = self.program.scopes[scope]
                self.program.scopes[scope] = replace(sc, syncs=sc.syncs + (gid,))

    # -- machines ---------------------------------------------------------------------------
    def _machine(self, name: str, path: str, scope: int, op_index: int, ctx: _Context) -> int:
        spec = self.doc.machines[name]
        mid = len(self.program.machines)
        self.program.machines.append(None)  # type: ignore[arg-type]
        tree = ctx.tree
        if tree < 0:
            tree = self._tree_count
            self._tree_count += 1
        depth = ctx.depth
        names = list(spec.states)
        states: list[State] = []
        for si, (sname, st) in enumerate(spec.states.items()):
            body_ctx = _Context(machine=mid, state=si, ancestors=ctx.ancestors + ((mid, si),),
                                depth=depth + 1, tree=tree)
            spath = f"{path}/{sname}"
            nested = -1
            phase_player = -1
            if st.clip is not None:
                body = self._reserve_scope()
                pid = self._player(spath, st.clip, st.rate, False, st.start, st.end, st.event, body,
                                   st.sync)
                self.program.scopes[body] = Scope(body, spath, (PlayerOp(spath, "clip", (), player=pid),),
                                                  0, scope, mid, si, (pid,), (), (), depth + 1)
                kind, phase_player = "clip", pid
            elif st.graph is not None:
                g = self.doc.graphs[st.graph]
                body = self._scope(g.nodes, g.output, spath + "/", parent=scope, ctx=body_ctx)
                kind = "graph"
                ps = self.program.scopes[body].players
                phase_player = ps[0] if ps else -1
            elif st.machine is not None:
                body = self._reserve_scope()
                nested = self._machine(st.machine, spath, body, 0, body_ctx)
                self.program.scopes[body] = Scope(body, spath, (MachineOp(spath, "state_machine", (),
                                                                          machine=nested),),
                                                  0, scope, mid, si, (), (), (nested,), depth + 1)
                kind = "machine"
            else:
                body = self._reserve_scope()
                self.program.scopes[body] = Scope(
                    body, spath, (PoseOp(spath, "pose", (), floats=self.rest_floats.copy(),
                                         quats=self.rest_quats.copy()),),
                    0, scope, mid, si, (), (), (), depth + 1)
                kind = "empty"
            states.append(State(sname, kind, body, final=st.final, history=st.history,
                                on_enter=self._action(st.on_enter), on_exit=self._action(st.on_exit),
                                nested=nested, phase_player=phase_player))
        ev = self.program.events
        transitions = []
        for ti, tr in enumerate(spec.transitions):
            source = -1 if tr.from_ == "*" else names.index(tr.from_)
            fade = spec.fade if tr.fade is None else tr.fade
            label = tr.on if tr.on is not None else f"when {tr.when}"
            if tr.on is not None and tr.when is not None:
                label = f"{tr.on} when {tr.when}"
            transitions.append(Transition(
                index=ti, source=source, target=names.index(tr.to),
                event=ev.id(tr.on) if tr.on is not None else -1,
                when=self.expr(tr.when) if tr.when is not None else None,
                fade=float(fade), curve=tr.curve, sync=tr.sync,
                text=f"{tr.from_} --{label}--> {tr.to}"))
        self.program.machines[mid] = Machine(
            index=mid, name=name, path=path, scope=scope, op=op_index, initial=names.index(spec.initial),
            states=tuple(states), transitions=tuple(transitions), depth=depth, tree=tree,
            ancestors=ctx.ancestors, has_fades=any(t.fade > 0 for t in transitions))
        return mid

    def _action(self, spec: m.ActionSpec | None) -> Action | None:
        if spec is None:
            return None
        a = Action(sets=tuple((self.params[k], self.expr(v)) for k, v in spec.set.items()),
                   sends=tuple(self.program.events.id(e) for e in spec.send),
                   launch=self.expr(spec.launch) if spec.launch is not None else None)
        return None if a.empty else a


def _pose_inputs(spec: m.NodeSpec) -> tuple[str, ...]:
    """Names of the pose inputs of a node, in the node type's order."""
    t = spec.type
    if t in ("dissolve", "add", "subtract"):
        return (spec.a, spec.b)
    if t in ("scale", "mirror", "clamp"):
        return (spec.input,)
    if t == "add_scale":
        return (spec.base, spec.delta)
    if t in ("bilinear", "trilinear"):
        return tuple(spec.inputs)
    if t == "blendspace":
        return tuple(s.input for s in spec.samples)
    if t == "combine":
        return ((spec.base,) if spec.base is not None else ()) + tuple(p.input for p in spec.parts)
    return ()


def build_tables(program: Program) -> None:
    """Fill each machine's candidate tables (`on_event`, `on_when`) now that every event
    id is known: local transitions first, then global ones, each in document order."""
    n_events = len(program.events.names)
    for mi, mach in enumerate(program.machines):
        S = len(mach.states)
        ev_lists = [[[] for _ in range(n_events)] for _ in range(S)]
        when_lists = [[] for _ in range(S)]
        for s in range(S):
            local = [t for t in mach.transitions if t.source == s]
            # A global transition never re-enters its own target from itself.
            glob = [t for t in mach.transitions if t.source == -1 and t.target != s]
            for t in local + glob:
                if t.event >= 0:
                    ev_lists[s][t.event].append(t.index)
                else:
                    when_lists[s].append(t.index)
        k1 = max([1] + [len(x) for row in ev_lists for x in row])
        k2 = max([1] + [len(x) for x in when_lists])
        on_event = np.full((S, n_events, k1), -1, dtype=np.int32)
        on_when = np.full((S, k2), -1, dtype=np.int32)
        for s in range(S):
            for e in range(n_events):
                lst = ev_lists[s][e]
                on_event[s, e, :len(lst)] = lst
            on_when[s, :len(when_lists[s])] = when_lists[s]
        program.machines[mi] = replace(mach, on_event=on_event, on_when=on_when)
