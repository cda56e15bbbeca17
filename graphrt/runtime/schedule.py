"""The compiled form of a graph: scopes of small ops in a fixed order, players, sync
groups and machine tables. Built once by `compile_document`, immutable afterwards.

Flattening. Every use of a subgraph or machine gets its own copy of the nodes below
it, because each use has its own players and states:

- a `graph` node is inlined into the scope that uses it; its nodes are named
  ``NODE/inner`` and references to the graph node resolve to the inlined output;
- a `state_machine` node becomes a `MachineOp` and one `Machine` (its path is the
  node's path, e.g. ``main``); every state of it gets a body `Scope`:
  a clip state is a scope with one player, a graph state the inlined subgraph, a
  machine state a scope with one `MachineOp` of the nested machine (path
  ``main/air``), an empty or final state the rest pose.

Scopes form a tree (root → machine states → their bodies → …). Within a scope the
ops are in topological order of the dataflow, computed once here; an op's `inputs`
are indices of earlier ops of the same scope. Nothing here holds per-instance state:
that lives in `graphrt.runtime.instances.InstanceSet`.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

# -- expressions ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Expr:
    """A compiled expression: `const` when it does not depend on anything, else `fn`
    evaluates it over an environment mapping names to (n,) arrays."""

    text: str
    const: float | None
    fn: Callable[[Mapping[str, np.ndarray]], np.ndarray] | None
    names: tuple[str, ...]

    @property
    def is_const(self) -> bool:
        return self.fn is None

    def value(self, env: Mapping[str, np.ndarray]):
        """A Python float (constant) or an array over the environment's rows."""
        return self.const if self.fn is None else self.fn(env)


# -- ops -----------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Op:
    """One node of a scope. `inputs` are indices of pose-producing ops of the same scope,
    in the order the node type defines (e.g. dissolve: a, b)."""

    name: str
    kind: str
    inputs: tuple[int, ...] = ()


@dataclass(frozen=True, eq=False)
class PlayerOp(Op):
    player: int = -1                       # index into CompiledGraph.players


@dataclass(frozen=True, eq=False)
class PoseOp(Op):
    floats: np.ndarray | None = None       # (M,) layout floats
    quats: np.ndarray | None = None        # (Q, 4)
    values: tuple[tuple[int, Expr], ...] = ()   # float channels set by expressions
    clip: int = -1                         # sample this clip at `time` (an expression)
    time: Expr | None = None


@dataclass(frozen=True, eq=False)
class BlendOp(Op):
    """dissolve, add, subtract, scale, add_scale, bilinear, trilinear, mirror, clamp:
    `factors` are the node's expressions in the node type's order (t; f; s, t; s, t, u)."""

    factors: tuple[Expr, ...] = ()
    sync: int = -1                         # sync group this node drives (dissolve)


@dataclass(frozen=True, eq=False)
class BlendspaceOp(Op):
    space: object = None                   # graphrt.runtime.blendspace.Blendspace
    axes: tuple[Expr, ...] = ()            # x[, y[, z]]
    sync: int = -1


@dataclass(frozen=True, eq=False)
class CombineOp(Op):
    has_base: bool = False                 # inputs[0] is the base when True
    masks: tuple = ()                      # per part: layout.MaskIndices
    weights: tuple[Expr, ...] = ()


@dataclass(frozen=True, eq=False)
class MachineOp(Op):
    machine: int = -1                      # index into CompiledGraph.machines


# -- players and sync ---------------------------------------------------------------------

END_MODES = ("loop", "hold", "stop", "event")


@dataclass(frozen=True, eq=False)
class Player:
    """A clip player: constant settings; its time lives in the instance set."""

    index: int
    path: str
    clip: int                              # index into CompiledGraph.clips
    rate: Expr
    paused: Expr
    start: float
    end: str                               # loop | hold | stop | event
    end_event: int                         # event id sent at the end (end: event)
    scope: int
    sync: int = -1                         # sync group, -1 none


@dataclass(frozen=True, eq=False)
class SyncGroup:
    """Players kept in phase. `driver` is the (scope-local) op whose blend weights
    weigh the members, -1 for a named group (members weigh equally)."""

    index: int
    name: str
    scope: int
    driver: int
    players: tuple[int, ...]
    # Per member: which input of each weight-carrying op it sits under, as a chain of
    # (op index, input position) from the driver down to the player.
    paths: tuple[tuple[tuple[tuple[int, int], ...], ...], ...] = ()


# -- machines ------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Action:
    """on_enter / on_exit: parameter assignments, events sent, mover launch."""

    sets: tuple[tuple[int, Expr], ...] = ()
    sends: tuple[int, ...] = ()
    launch: Expr | None = None

    @property
    def empty(self) -> bool:
        return not self.sets and not self.sends and self.launch is None


@dataclass(frozen=True, eq=False)
class State:
    name: str
    kind: str                              # clip | graph | machine | empty
    body: int                              # body scope id
    final: bool = False
    history: bool = False
    on_enter: Action | None = None
    on_exit: Action | None = None
    nested: int = -1                       # machine id of a machine state
    phase_player: int = -1                 # player whose phase is the state's `phase`


@dataclass(frozen=True, eq=False)
class Transition:
    index: int                             # document order within the machine
    source: int                            # state index, -1 for "*"
    target: int
    event: int                             # event id, -1 none
    when: Expr | None
    fade: float
    curve: str                             # linear | smoothstep
    sync: bool
    text: str                              # "stand --JUMP_PRESS--> stand2crouch"


@dataclass(frozen=True, eq=False)
class Machine:
    """One machine instance (a state_machine node or a machine state), flattened."""

    index: int
    name: str                              # name under `machines:`
    path: str                              # node path: "main", "main/air"
    scope: int                             # scope holding its MachineOp
    op: int                                # index of the MachineOp in that scope
    initial: int
    states: tuple[State, ...]
    transitions: tuple[Transition, ...]
    depth: int                             # 0 for a machine outside any machine
    tree: int                              # top-level machine tree id
    # (machine, state) pairs from the outermost enclosing machine inward: the machine
    # is live for an instance when every pair is that instance's current state.
    ancestors: tuple[tuple[int, int], ...]
    # on_event[s, e, k]: k-th candidate transition for event e in state s (local first,
    # then global, document order), -1 padded.
    on_event: np.ndarray = field(default=None)  # type: ignore[assignment]
    # on_when[s, k]: k-th condition-only candidate transition of state s, -1 padded.
    on_when: np.ndarray = field(default=None)   # type: ignore[assignment]
    has_fades: bool = False

    @functools.cached_property
    def has_when(self) -> bool:
        """Some state has a condition-only transition (else conditions are never checked)."""
        return self.on_when is not None and self.on_when.size > 0 and bool((self.on_when >= 0).any())

    @functools.cached_property
    def when_columns(self) -> tuple[tuple[int, ...], ...]:
        """Per rank k of `on_when`, the transitions that are some state's k-th
        condition-only candidate (ascending)."""
        if self.on_when is None:
            return ()
        return tuple(tuple(sorted({int(t) for t in column if t >= 0})) for column in self.on_when.T)

    def state_index(self, name: str) -> int:
        for i, s in enumerate(self.states):
            if s.name == name:
                return i
        raise KeyError(name)


# -- scopes --------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Scope:
    """A list of ops evaluated together for the same instances, in topological order."""

    index: int
    path: str                              # "" root; "main/stand" body of a state
    ops: tuple[Op, ...]
    output: int
    parent: int                            # parent scope, -1 for the root
    machine: int                           # enclosing machine (-1 for the root)
    state: int                             # state of that machine this scope is the body of
    players: tuple[int, ...]               # players directly in this scope
    syncs: tuple[int, ...]                 # sync groups of this scope
    machines: tuple[int, ...]              # machines whose op is in this scope
    depth: int                             # number of enclosing machines


def topological_order(deps: Mapping[str, Sequence[str]]) -> list[str]:
    """Stable topological order of `deps` (name -> names it reads), dependencies first,
    ties in insertion order. Cycles were rejected by validation."""
    order: list[str] = []
    state: dict[str, int] = {}

    def visit(name: str) -> None:
        mark = state.get(name, 0)
        if mark == 2:
            return
        if mark == 1:
            raise ValueError(f"dataflow cycle through {name!r}")
        state[name] = 1
        for d in deps.get(name, ()):
            if d in deps:
                visit(d)
        state[name] = 2
        order.append(name)

    for name in deps:
        visit(name)
    return order
