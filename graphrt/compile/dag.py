"""The typed DAG of a graph document: the one structure validation, drawing and
compilation share.

`build_dag(document)` turns a `GraphDocument` into a `networkx.MultiDiGraph` (edges
keyed by port name, so one node may feed two ports of another). Names are resolved
here; what cannot be resolved is recorded in ``dag.graph["unresolved"]`` (a list of
`Unresolved`) for the validator to report — building never fails on a bad document.

Scopes
------
Every node lives in exactly one *scope* (its ``scope`` attribute). Scope ids:

==================================  =========  ==============================================
scope id                            kind       holds
==================================  =========  ==============================================
``""``                              graph      the top-level ``nodes:``
``"graphs/NAME"``                   subgraph   the nodes of a named subgraph
``"machines/NAME"``                 machine    the machine's states plus its virtual ``*`` node
``"machines/NAME/states/STATE"``    state      a state's body: one node (player, subgraph use,
                                               nested machine use, or rest pose)
``"parameters"``                    values     parameters and the built-ins time_in_state, phase
==================================  =========  ==============================================

``dag.graph["scopes"]`` maps scope id -> `Scope` (kind, name, parent, output, path,
nodes in document order). ``dag.graph["includes"]`` is a small ``networkx.DiGraph``
over scope ids: an edge A -> B means scope A uses scope B (a ``graph`` node, a
``state_machine`` node, a machine's state bodies, a body using a subgraph or a nested
machine); attributes ``via`` (the using node's id) and ``path``. A subgraph or machine
that includes itself is a cycle of this graph (`include_cycles`).

Node ids and attributes
-----------------------
Ids follow document paths: ``nodes/gait``, ``graphs/loco/nodes/turned``,
``machines/jump/states/stand`` (a state), ``machines/jump/states/stand/body`` (its body
node), ``machines/jump/*`` (the virtual any-state node), ``parameters/speed``,
``parameters/time_in_state``, ``parameters/phase``.

Every node has:

- ``kind``: ``"node"`` (a blend-graph node, body nodes included), ``"state"``,
  ``"any"`` (the ``*`` node), ``"parameter"``, ``"builtin"`` (time_in_state, phase);
- ``scope``: its scope id; ``name``: its local name (node, state or parameter name, ``*``);
- ``type``: for ``node``: the node type (``clip``, ``dissolve``, …, ``graph``,
  ``state_machine``); for ``state``: what it plays (``clip``/``graph``/``machine``/``rest``);
  for ``parameter``/``builtin``: ``float``/``int``/``bool``; for ``any``: ``"any"``;
- ``output``: the type of value it produces: ``"pose"`` (nodes, states) or
  ``"float"``/``"int"``/``"bool"`` (values); ``None`` for ``any``;
- ``spec``: the pydantic model it was built from (`NodeSpec` subclass for nodes — body
  nodes get a synthesised `ClipNode` / `GraphNode` / `StateMachineNode` / `PoseNode(rest)`
  from the state's keys, so compilers see one player model; `StateSpec` for states;
  `ParameterSpec` for parameters; ``None`` for ``any`` and built-ins);
- ``path``: the document path (tuple) where it is defined;
- ``exprs``: dict port -> expression value as written (numbers, bools, strings) for its
  value ports (``t``, ``rate``, ``parts[1].weight``, ``values.head.rx``, …);
- ``sends``: frozenset of events it can send (players: its end event when
  ``end: event``, its clip's marker and event names; ``graph`` uses: what the subgraph's
  nodes send; ``state_machine`` uses: ``END`` when the machine has a final state).

Additionally ``graph``/``state_machine`` nodes have ``target`` (the scope id they use, or
None when the name is unknown); states have ``machine`` (machine name), ``body`` (body
scope id), ``initial``, ``final`` (bools) and ``history``.

Edges
-----
Every edge has ``kind``, ``port``, ``type`` and ``path`` (where the reference is written):

- ``kind="data"``: dataflow, source -> consumer, within one scope, or from a value node
  (``parameters`` scope) into any scope. ``port`` is the consumer's input (``a``, ``b``,
  ``input``, ``inputs[2]``, ``samples[1].input``, ``parts[0].input``, ``base`` …; for value
  edges the expression's key: ``t``, ``rate``, ``parts[0].weight``, ``transitions[3].when``,
  ``on_enter.set.landing``). ``type`` is ``"pose"``, ``"float"``, ``"bool"`` or ``"int"``
  (the parameter's type; a pose edge always has ``type="pose"``).
- ``kind="transition"``: state -> state (or ``*`` -> state) inside a machine scope, outside
  the dataflow order. Attributes: ``index`` (position in the machine's ``transitions``),
  ``spec`` (`TransitionSpec`), ``on``, ``when``, ``fade``, ``is_global``; ``port`` is
  ``"transitions[i]"``, ``type`` ``"event"`` when it has ``on`` else ``"bool"``.
- ``kind="body"``: a state's body node -> the state (``type="pose"``).
- ``kind="event"``: a state's body node -> the state, ``type="event"``, attribute
  ``events`` (the frozenset the body can send); only present when it sends something.
- ``kind="include"``: the used scope's output node -> a ``graph`` node (``type="pose"``),
  or a machine's ``*`` node -> a ``state_machine`` node (the machine's pose is its active
  state's). Skipped when the use is recursive.

Only ``kind="data"`` edges take part in `topological_order`, `dataflow_cycles` and
`dependencies`; the other kinds cross scopes or are not dataflow.

Graph attributes: ``document`` (the `GraphDocument`), ``scopes``, ``includes``,
``unresolved``, ``value_inputs`` (every expression input, see `iter_value_inputs`) and
``reads`` (node id -> set of node ids it reads through data edges; a fast index of the
data edges, kept by `build_dag` — rebuild the DAG rather than editing it).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Iterator

import networkx as nx

from ..document import models as m
from .expressions import names_or_none

GRAPH = "graph"
SUBGRAPH = "subgraph"
MACHINE = "machine"
STATE = "state"
VALUES = "values"

PARAMETERS_SCOPE = "parameters"
BUILTINS: dict[str, str] = {"time_in_state": "float", "phase": "float"}
"""Values an expression may read inside a machine state, besides the parameters."""

POSE = "pose"
DATA, TRANSITION, BODY, EVENT, INCLUDE = "data", "transition", "body", "event", "include"


@dataclass
class Scope:
    """One scope of the DAG (see the module docstring)."""

    id: str
    kind: str
    name: str
    path: tuple
    parent: str | None = None          # the machine scope of a state body
    output: str | None = None          # node id of the scope's output (``*`` for machines)
    output_path: tuple = ()
    nodes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Unresolved:
    """A reference the builder could not resolve.

    `what`: ``node``, ``clip``, ``graph``, ``machine``, ``state``, ``expr`` (a value port
    whose expression does not parse: `name` holds the text), ``pose-port-value`` (a pose
    port given a parameter or expression), ``value-port-node`` (an expression naming a
    node). `candidates` are the names it could have meant (for did-you-mean)."""

    what: str
    name: str
    path: tuple
    scope: str
    candidates: tuple[str, ...] = ()
    node: str | None = None
    port: str | None = None


# -- expressions ---------------------------------------------------------------------------------

def expression_names(source: Any) -> frozenset[str] | None:
    """The variable names an expression reads, or None when it does not parse (cached:
    a thousand documents share their expressions)."""
    return names_or_none(source)


# -- per node type: pose ports and value ports -----------------------------------------------

def pose_inputs(spec: m.NodeSpec) -> list[tuple[str, str, tuple]]:
    """(port, node name, path suffix) of every pose input of a node, in document order."""
    t = spec.type
    if t in ("dissolve", "add", "subtract"):
        return [("a", spec.a, ("a",)), ("b", spec.b, ("b",))]
    if t in ("scale", "mirror", "clamp"):
        return [("input", spec.input, ("input",))]
    if t == "add_scale":
        return [("base", spec.base, ("base",)), ("delta", spec.delta, ("delta",))]
    if t in ("bilinear", "trilinear"):
        return [(f"inputs[{i}]", n, ("inputs", i)) for i, n in enumerate(spec.inputs)]
    if t == "blendspace":
        return [(f"samples[{i}].input", s.input, ("samples", i, "input")) for i, s in enumerate(spec.samples)]
    if t == "combine":
        out = [("base", spec.base, ("base",))] if spec.base is not None else []
        return out + [(f"parts[{i}].input", p.input, ("parts", i, "input")) for i, p in enumerate(spec.parts)]
    return []


VALUE_PORTS: dict[str, tuple[tuple[str, str], ...]] = {
    "clip": (("rate", "float"), ("paused", "bool")),
    "pose": (("time", "float"),),
    "dissolve": (("t", "float"),),
    "scale": (("f", "float"),),
    "add_scale": (("f", "float"),),
    "bilinear": (("s", "float"), ("t", "float")),
    "trilinear": (("s", "float"), ("t", "float"), ("u", "float")),
    "blendspace": (("x", "float"), ("y", "float"), ("z", "float")),
}
"""Node type -> (key, expected type) of its expression keys (lists handled separately)."""


def value_inputs(spec: m.NodeSpec) -> list[tuple[str, Any, str, tuple]]:
    """(port, expression as written, expected type, path suffix) of a node's value inputs."""
    out = [(key, getattr(spec, key), want, (key,))
           for key, want in VALUE_PORTS.get(spec.type, ()) if getattr(spec, key) is not None]
    if spec.type == "combine":
        out += [(f"parts[{i}].weight", p.weight, "float", ("parts", i, "weight"))
                for i, p in enumerate(spec.parts)]
    elif spec.type == "pose" and spec.values:
        out += [(f"values.{ch}", v, "float", ("values", ch)) for ch, v in spec.values.items()]
    return out


def action_inputs(action: m.ActionSpec | None, prefix: str, params: dict[str, m.ParameterSpec]
                  ) -> list[tuple[str, Any, str, tuple]]:
    """Value inputs of an on_enter/on_exit action: each `set:` value (typed by its
    parameter) and `launch`."""
    if action is None:
        return []
    out = []
    for name, value in action.set.items():
        p = params.get(name)
        want = "any" if p is None else ("bool" if p.type == "bool" else "float")   # unknown: reported apart
        out.append((f"{prefix}.set.{name}", value, want, (prefix, "set", name)))
    if action.launch is not None:
        out.append((f"{prefix}.launch", action.launch, "float", (prefix, "launch")))
    return out


# -- building ----------------------------------------------------------------------------------

_BODY_SPECS: dict[tuple, tuple[str, m.NodeSpec]] = {}


def _body_spec(state: m.StateSpec) -> tuple[str, m.NodeSpec]:
    """What a state plays and the node model of its body, shared between equal states
    (models are never modified; `model_construct` is costly at a thousand documents)."""
    if state.clip is not None:
        key: tuple = ("clip", state.clip, state.rate, type(state.rate), state.start, state.end, state.event,
                      state.sync)
    elif state.graph is not None:
        key = ("graph", state.graph)
    elif state.machine is not None:
        key = ("machine", state.machine)
    else:
        key = ("rest",)
    found = _BODY_SPECS.get(key)
    if found is not None:
        return found
    if key[0] == "clip":
        spec: m.NodeSpec = m.ClipNode.model_construct(
            type="clip", clip=state.clip, rate=state.rate, paused=False, start=state.start,
            end=state.end, event=state.event, sync=state.sync)
    elif key[0] == "graph":
        spec = m.GraphNode.model_construct(type="graph", graph=state.graph)
    elif key[0] == "machine":
        spec = m.StateMachineNode.model_construct(type="state_machine", machine=state.machine)
    else:
        spec = m.PoseNode.model_construct(type="pose", rest=True, clip=None, time=None, values=None)
    if len(_BODY_SPECS) > 65536:
        _BODY_SPECS.clear()
    found = _BODY_SPECS[key] = (key[0], spec)
    return found


def graph_scope_id(name: str | None) -> str:
    return "" if name is None else f"graphs/{name}"


def machine_scope_id(name: str) -> str:
    return f"machines/{name}"


def _node_id(scope: str, name: str) -> str:
    return f"{scope}/nodes/{name}" if scope else f"nodes/{name}"


class _Builder:
    def __init__(self, doc: m.GraphDocument):
        self.doc = doc
        self.g = nx.MultiDiGraph()
        self.scopes: dict[str, Scope] = {}
        self.includes = nx.DiGraph()
        self.unresolved: list[Unresolved] = []
        self.params = doc.parameters
        self.clip_events = {name: frozenset(c.markers) | frozenset(c.events) for name, c in doc.clips.items()}
        # Nodes and edges go straight into the graph's adjacency dicts (networkx's own
        # storage layout for a MultiDiGraph: _node, _succ[u][v][key], _pred[v][u][key]);
        # add_node/add_edge cost ~10 µs a call in bookkeeping, which is most of the build
        # time of a 200-node document.
        self.values: dict[str, list] = {}
        self.reads: dict[str, set[str]] = {}       # node -> nodes it reads (data edges)
        self.value_list: list[tuple[str, str, Any, str, tuple]] = []   # see iter_value_inputs
        self.attrs: dict[str, dict] = self.g._node
        self._succ: dict = self.g._succ
        self._pred: dict = self.g._pred

    def node(self, nid: str, **attrs: Any) -> None:
        self.attrs[nid] = attrs
        self._succ[nid] = {}
        self._pred[nid] = {}

    def edge(self, u: str, v: str, key: str, **attrs: Any) -> None:
        self._succ[u].setdefault(v, {})[key] = attrs
        self._pred[v].setdefault(u, {})[key] = attrs

    def data_edge(self, u: str, v: str, port: str, typ: str, path: tuple) -> None:
        attrs = {"kind": DATA, "port": port, "type": typ, "path": path}
        self._succ[u].setdefault(v, {})[port] = attrs
        self._pred[v].setdefault(u, {})[port] = attrs
        reads = self.reads.get(v)
        if reads is None:
            self.reads[v] = {u}
        else:
            reads.add(u)

    # values ---------------------------------------------------------------------------
    def add_values(self) -> None:
        scope = Scope(PARAMETERS_SCOPE, VALUES, "parameters", ("parameters",))
        self.scopes[PARAMETERS_SCOPE] = scope
        for name, p in self.params.items():
            nid = f"parameters/{name}"
            self.node(nid, kind="parameter", scope=PARAMETERS_SCOPE, name=name, type=p.type,
                            output=p.type, spec=p, path=("parameters", name), exprs={}, sends=frozenset())
            scope.nodes.append(nid)
        for name, typ in BUILTINS.items():
            nid = f"parameters/{name}"
            if name in self.params:
                continue          # a parameter of that name shadows the built-in
            self.node(nid, kind="builtin", scope=PARAMETERS_SCOPE, name=name, type=typ,
                            output=typ, spec=None, path=(), exprs={}, sends=frozenset())
            scope.nodes.append(nid)

    def link_values(self, consumer: str, scope: str, port: str, value: Any, path: tuple,
                    local_nodes: dict[str, Any] | None) -> None:
        """Value edges from the parameters an expression reads to `consumer`."""
        if not isinstance(value, str):
            return
        names = expression_names(value)
        if names is None:
            self.unresolved.append(Unresolved("expr", value, path, scope, node=consumer, port=port))
            return
        for name in sorted(names):
            nid = f"parameters/{name}"
            found = self.attrs.get(nid)
            if found is not None:
                self.data_edge(nid, consumer, port, found["output"], path)
            elif local_nodes is not None and name in local_nodes:
                self.unresolved.append(Unresolved("value-port-node", name, path, scope,
                                                  node=consumer, port=port))
            # other unknown names are the expression checker's (unknown-name)

    # graphs ---------------------------------------------------------------------------
    def add_graph_scope(self, sid: str, kind: str, name: str, path: tuple,
                        nodes: dict[str, m.NodeSpec], output: str, output_path: tuple) -> None:
        scope = Scope(sid, kind, name, path, output_path=output_path)
        self.scopes[sid] = scope
        self.includes.add_node(sid)
        base = path + ("nodes",) if sid else ("nodes",)
        for nname, spec in nodes.items():
            self.add_node(scope, _node_id(sid, nname), nname, spec, base + (nname,))
        for nname, spec in nodes.items():
            nid = _node_id(sid, nname)
            for port, ref, suffix in pose_inputs(spec):
                self.link_pose(scope, nid, port, ref, base + (nname,) + suffix, nodes)
            for port, value, _want, suffix in self.values[nid]:
                self.link_values(nid, sid, port, value, base + (nname,) + suffix, nodes)
        if output in nodes:
            scope.output = _node_id(sid, output)
        else:
            self.unresolved.append(Unresolved(
                "pose-port-value" if output in self.params else "node", output, output_path, sid,
                candidates=tuple(nodes), port="output"))

    def link_pose(self, scope: Scope, consumer: str, port: str, ref: str, path: tuple,
                  nodes: dict[str, m.NodeSpec]) -> None:
        if ref in nodes:
            self.data_edge(_node_id(scope.id, ref), consumer, port, POSE, path)
        elif ref in self.params or ref in BUILTINS or self.is_value_expression(ref):
            # a parameter, or an expression (`0.5`, `speed * 2`) where a node belongs
            self.unresolved.append(Unresolved("pose-port-value", ref, path, scope.id,
                                              candidates=tuple(nodes), node=consumer, port=port))
        else:
            self.unresolved.append(Unresolved("node", ref, path, scope.id, candidates=tuple(nodes),
                                              node=consumer, port=port))

    def is_value_expression(self, ref: str) -> bool:
        """True when `ref` reads as a value: a constant or an expression over parameters
        only (`walk-pp` is a misspelt node name, not `walk - pp`)."""
        names = expression_names(ref)
        if names is None or names == frozenset({ref}):
            return False
        return all(n in self.params or n in BUILTINS for n in names)

    def add_node(self, scope: Scope, nid: str, name: str, spec: m.NodeSpec, path: tuple) -> None:
        values = self.values[nid] = value_inputs(spec)
        attrs: dict[str, Any] = dict(kind="node", scope=scope.id, name=name, type=spec.type, output=POSE,
                                     spec=spec, path=path, sends=frozenset(),
                                     exprs={port: v for port, v, _w, _s in values})
        if not nid.endswith("/body"):
            self.value_list.extend((nid, port, v, want, path + suffix) for port, v, want, suffix in values)
        if spec.type == "clip":
            attrs["sends"] = self.player_sends(spec.clip, spec.end, spec.event)
            self.check_clip(spec.clip, path + ("clip",), scope.id, nid)
        elif spec.type == "pose" and spec.clip is not None:
            self.check_clip(spec.clip, path + ("clip",), scope.id, nid)
        elif spec.type == "graph":
            attrs["target"] = self.use_graph(scope.id, nid, spec.graph, path + ("graph",))
        elif spec.type == "state_machine":
            attrs["target"] = self.use_machine(scope.id, nid, spec.machine, path + ("machine",))
        self.node(nid, **attrs)
        scope.nodes.append(nid)

    def player_sends(self, clip: str, end: str, event: str) -> frozenset[str]:
        sends = set(self.clip_events.get(clip, ()))
        if end == "event":
            sends.add(event)
        return frozenset(sends)

    def check_clip(self, clip: str, path: tuple, scope: str, nid: str) -> None:
        if clip not in self.doc.clips:
            self.unresolved.append(Unresolved("clip", clip, path, scope, tuple(self.doc.clips), node=nid))

    def use_graph(self, scope: str, nid: str, name: str, path: tuple) -> str | None:
        if name not in self.doc.graphs:
            self.unresolved.append(Unresolved("graph", name, path, scope, tuple(self.doc.graphs), node=nid))
            return None
        target = graph_scope_id(name)
        self.includes.add_edge(scope, target, via=nid, path=path)
        return target

    def use_machine(self, scope: str, nid: str, name: str, path: tuple) -> str | None:
        if name not in self.doc.machines:
            self.unresolved.append(Unresolved("machine", name, path, scope, tuple(self.doc.machines), node=nid))
            return None
        target = machine_scope_id(name)
        self.includes.add_edge(scope, target, via=nid, path=path)
        return target

    # machines -------------------------------------------------------------------------
    def add_machine(self, mname: str, spec: m.MachineSpec) -> None:
        sid = machine_scope_id(mname)
        mpath = ("machines", mname)
        any_id = f"{sid}/*"
        scope = Scope(sid, MACHINE, mname, mpath, output=any_id)
        self.scopes[sid] = scope
        self.includes.add_node(sid)
        self.node(any_id, kind="any", scope=sid, name="*", type="any", output=None, spec=None,
                        path=mpath + ("transitions",), exprs={}, sends=frozenset())
        scope.nodes.append(any_id)
        for sname, state in spec.states.items():
            self.add_state(scope, mname, sname, state, spec.initial == sname)
        if spec.initial not in spec.states:
            self.unresolved.append(Unresolved("state", spec.initial, mpath + ("initial",), sid,
                                              tuple(spec.states)))
        for i, tr in enumerate(spec.transitions):
            tpath = mpath + ("transitions", i)
            ok = True
            src = any_id if tr.from_ == "*" else f"{sid}/states/{tr.from_}"
            if tr.from_ != "*" and tr.from_ not in spec.states:
                self.unresolved.append(Unresolved("state", tr.from_, tpath + ("from",), sid, tuple(spec.states)))
                ok = False
            if tr.to not in spec.states:
                self.unresolved.append(Unresolved("state", tr.to, tpath + ("to",), sid, tuple(spec.states)))
                ok = False
            if ok:
                self.edge(src, f"{sid}/states/{tr.to}", f"transitions[{i}]", kind=TRANSITION,
                                port=f"transitions[{i}]", type="event" if tr.on else "bool", path=tpath,
                                index=i, spec=tr, on=tr.on, when=tr.when,
                                fade=tr.fade if tr.fade is not None else spec.fade, is_global=tr.from_ == "*")
            if tr.when is not None:
                # the condition is read in the source state (time_in_state, phase: the source's)
                consumer = src if ok or tr.from_ == "*" else any_id
                self.link_values(consumer, sid, f"transitions[{i}].when", tr.when, tpath + ("when",), None)
                self.value_list.append((consumer, f"transitions[{i}].when", tr.when, "bool", tpath + ("when",)))

    def add_state(self, scope: Scope, mname: str, sname: str, state: m.StateSpec, initial: bool) -> None:
        sid = scope.id
        spath = scope.path + ("states", sname)
        state_id = f"{sid}/states/{sname}"
        body_sid = f"{state_id}"
        body_id = f"{state_id}/body"
        what, body_spec = _body_spec(state)
        actions = (action_inputs(state.on_enter, "on_enter", self.params)
                   + action_inputs(state.on_exit, "on_exit", self.params))
        exprs = {p: v for p, v, _w, _s in actions}
        self.node(state_id, kind="state", scope=sid, name=sname, type=what, output=POSE, spec=state,
                        path=spath, machine=mname, body=body_sid, initial=initial, final=state.final,
                        history=state.history, exprs=exprs, sends=frozenset())
        scope.nodes.append(state_id)
        body = Scope(body_sid, STATE, sname, spath, parent=sid, output=body_id, output_path=spath)
        self.scopes[body_sid] = body
        self.includes.add_edge(sid, body_sid, via=state_id, path=spath)
        key = {"clip": "clip", "graph": "graph", "machine": "machine"}.get(what)
        self.add_node(body, body_id, sname, body_spec, spath if key is None else spath)
        # the body node's path is the state's; its reference keys sit at spath + (key,)
        self.attrs[body_id]["exprs"] = {"rate": state.rate} if what == "clip" else {}
        if what == "clip":
            self.link_values(body_id, body_sid, "rate", state.rate, spath + ("rate",), None)
            self.value_list.append((body_id, "rate", state.rate, "float", spath + ("rate",)))
        self.value_list.extend((state_id, port, v, want, spath + suffix) for port, v, want, suffix in actions)
        self.edge(body_id, state_id, "pose", kind=BODY, port="pose", type=POSE, path=spath)
        for port, value, _want, suffix in actions:
            self.link_values(state_id, sid, port, value, spath + suffix, None)

    # finishing ------------------------------------------------------------------------
    def finish(self) -> None:
        """Cross-scope edges that need every scope built: include and event edges, and the
        events each subgraph / machine use can send."""
        recursive = {s for cycle in include_cycles_of(self.includes) for s in cycle}
        self.sends_cache: dict[str, frozenset[str]] = {}
        for nid, a in list(self.attrs.items()):
            if a["kind"] != "node" or a["type"] not in ("graph", "state_machine") or not a.get("target"):
                continue
            a["sends"] = self.node_sends(nid, ())
            target = self.scopes[a["target"]]
            recursive_use = a["scope"] in recursive and a["target"] in recursive
            if target.output and not recursive_use:
                self.edge(target.output, nid, "include", kind=INCLUDE, port="include", type=POSE, path=a["path"])
        for sid, sc in self.scopes.items():
            if sc.kind != STATE:
                continue
            body_id, state_id = sc.output, sid
            sends = self.attrs[body_id]["sends"]
            if sends:
                self.edge(body_id, state_id, "events", kind=EVENT, port="events", type="event",
                          path=sc.path, events=sends)

    def scope_sends(self, sid: str, stack: tuple) -> frozenset[str]:
        """Events a scope's nodes can send (a machine: END when it has a final state)."""
        if sid in self.sends_cache:
            return self.sends_cache[sid]
        if sid in stack:
            return frozenset()
        sc = self.scopes[sid]
        if sc.kind == MACHINE:
            out = frozenset({"END"}) if any(self.attrs[n].get("final") for n in sc.nodes) else frozenset()
        else:
            acc: set[str] = set()
            for n in sc.nodes:
                acc |= self.node_sends(n, stack + (sid,))
            out = frozenset(acc)
        self.sends_cache[sid] = out
        return out

    def node_sends(self, nid: str, stack: tuple) -> frozenset[str]:
        a = self.attrs[nid]
        target = a.get("target")
        if a["kind"] == "node" and a["type"] in ("graph", "state_machine") and target:
            return self.scope_sends(target, stack)
        return a["sends"]


def build_dag(doc: m.GraphDocument) -> nx.MultiDiGraph:
    """The typed DAG of `doc` (see the module docstring). Never raises on a bad
    document: unresolved references are listed in ``dag.graph["unresolved"]``."""
    b = _Builder(doc)
    b.add_values()
    b.add_graph_scope("", GRAPH, doc.name or "", (), doc.nodes, doc.output, ("output",))
    for gname, sub in doc.graphs.items():
        sid = graph_scope_id(gname)
        b.add_graph_scope(sid, SUBGRAPH, gname, ("graphs", gname), sub.nodes, sub.output,
                          ("graphs", gname, "output"))
    for mname, machine in doc.machines.items():
        b.add_machine(mname, machine)
    b.finish()
    g = b.g
    g.graph.update(document=doc, scopes=b.scopes, includes=b.includes, unresolved=b.unresolved,
                   value_inputs=b.value_list, reads=b.reads)
    return g


# -- queries ---------------------------------------------------------------------------------------

def scopes(dag: nx.MultiDiGraph) -> dict[str, Scope]:
    """Scope id -> `Scope`, every scope of the document (the ``parameters`` scope included)."""
    return dag.graph["scopes"]


def scope_nodes(dag: nx.MultiDiGraph, scope: str) -> list[str]:
    """Node ids of `scope` in document order."""
    return list(dag.graph["scopes"][scope].nodes)


def data_edges(dag: nx.MultiDiGraph) -> Iterator[tuple[str, str, dict]]:
    return ((u, v, d) for u, v, d in dag.edges(data=True) if d["kind"] == DATA)


def inputs_of(dag: nx.MultiDiGraph, node: str, *, kind: str = DATA) -> list[tuple[str, str, dict]]:
    """(port, source node, edge attributes) of `node`'s incoming edges of `kind`."""
    return [(d["port"], u, d) for u, keyed in dag._pred[node].items() for d in keyed.values()
            if d["kind"] == kind]


def _data_preds(dag: nx.MultiDiGraph, scope: str) -> tuple[list[str], dict[str, list[str]]]:
    """Members of `scope` in document order and, for each, the members it reads (data
    edges, ports merged), from the ``reads`` table the builder keeps: these queries run
    for every document validated."""
    members = dag.graph["scopes"][scope].nodes
    member_set = set(members)
    reads = dag.graph["reads"]
    empty: set[str] = set()
    preds = {n: [u for u in reads.get(n, empty) if u in member_set] for n in members}
    return members, preds


def dataflow_subgraph(dag: nx.MultiDiGraph, scope: str) -> nx.DiGraph:
    """The nodes of `scope` and the data edges among them (a DiGraph: ports merged)."""
    members, preds = _data_preds(dag, scope)
    sub = nx.DiGraph()
    sub.add_nodes_from(members)
    sub.add_edges_from((u, n) for n in members for u in preds[n])
    return sub


def topological_order(dag: nx.MultiDiGraph, scope: str) -> list[str]:
    """The nodes of `scope`, each after every node of the scope it reads (data edges only;
    ties in document order). Raises `networkx.NetworkXUnfeasible` on a dataflow cycle
    (validation reports those first)."""
    order = _kahn(*_data_preds(dag, scope))
    if order is None:
        raise nx.NetworkXUnfeasible(f"scope {scope!r} has a dataflow cycle")
    return order


def _kahn(members: list[str], preds: dict[str, list[str]]) -> list[str] | None:
    """Topological order with ties in document order; None when there is a cycle."""
    import heapq
    rank = {n: i for i, n in enumerate(members)}
    waiting = {n: len(set(p)) for n, p in preds.items()}
    users: dict[str, list[str]] = {n: [] for n in members}
    for n, ps in preds.items():
        for u in set(ps):
            users[u].append(n)
    ready = [rank[n] for n, k in waiting.items() if k == 0]
    heapq.heapify(ready)
    out = []
    while ready:
        n = members[heapq.heappop(ready)]
        out.append(n)
        for v in users[n]:
            waiting[v] -= 1
            if waiting[v] == 0:
                heapq.heappush(ready, rank[v])
    return out if len(out) == len(members) else None


def dataflow_cycles(dag: nx.MultiDiGraph, scope: str) -> list[list[str]]:
    """Each dataflow loop of `scope` once, as the list of node ids around it (one cycle
    per strongly connected component, plus self loops), in dataflow direction."""
    members, preds = _data_preds(dag, scope)
    if _kahn(members, preds) is not None:
        return []                      # the common case, without building a subgraph
    sub = nx.DiGraph()
    sub.add_nodes_from(members)
    sub.add_edges_from((u, n) for n in members for u in preds[n])
    out = []
    order = {n: i for i, n in enumerate(members)}
    for comp in nx.strongly_connected_components(sub):
        if len(comp) == 1:
            (n,) = comp
            if sub.has_edge(n, n):
                out.append([n])
            continue
        start = min(comp, key=order.__getitem__)
        cycle = nx.find_cycle(sub.subgraph(comp), source=start)
        out.append([u for u, _v in cycle])
    out.sort(key=lambda c: order[c[0]])
    return out


def include_cycles_of(includes: nx.DiGraph) -> list[list[str]]:
    out = []
    for comp in nx.strongly_connected_components(includes):
        if len(comp) == 1:
            (n,) = comp
            if includes.has_edge(n, n):
                out.append([n])
            continue
        start = min(comp)
        out.append([u for u, _v in nx.find_cycle(includes.subgraph(comp), source=start)])
    return sorted(out)


def include_cycles(dag: nx.MultiDiGraph) -> list[list[str]]:
    """Scopes that include themselves, each loop as the list of scope ids around it."""
    return include_cycles_of(dag.graph["includes"])


def dependencies(dag: nx.MultiDiGraph, node: str, *, transitive: bool = True) -> set[str]:
    """The nodes `node` reads through data edges (parameters included); with
    `transitive`, everything upstream of it in its scope and the value nodes."""
    reads = dag.graph["reads"]
    empty: set[str] = set()
    if not transitive:
        return set(reads.get(node, empty))
    seen: set[str] = set()
    stack = [node]
    while stack:
        for u in reads.get(stack.pop(), empty):
            if u not in seen:
                seen.add(u)
                stack.append(u)
    return seen


def states_of(dag: nx.MultiDiGraph, machine_scope: str) -> list[str]:
    """State node ids of a machine scope (``machines/NAME``), in document order."""
    return [n for n in dag.graph["scopes"][machine_scope].nodes if dag._node[n]["kind"] == "state"]


def transitions_of(dag: nx.MultiDiGraph, machine_scope: str) -> list[tuple[str, str, dict]]:
    """(source, target, attributes) of a machine's resolved transitions, in priority
    order of the document (``index``); the source of a global one is ``machines/NAME/*``."""
    members = set(dag.graph["scopes"][machine_scope].nodes)
    out = [(u, v, d) for u in members for v, keyed in dag._succ[u].items() for d in keyed.values()
           if d["kind"] == TRANSITION]
    out.sort(key=lambda e: e[2]["index"])
    return out


def machines_of(dag: nx.MultiDiGraph, scope: str | None = None) -> list[str]:
    """Machine scope ids, outer before inner. With `scope`, only the machines it uses,
    directly or through subgraphs, states and nested machines; None: every machine
    reachable from the top-level graph (then any unused ones, in document order)."""
    includes: nx.DiGraph = dag.graph["includes"]
    start = "" if scope is None else scope
    seen: list[str] = []
    order = nx.dfs_preorder_nodes(includes, start) if includes.has_node(start) else iter(())
    for s in order:
        if dag.graph["scopes"][s].kind == MACHINE and s != scope:
            seen.append(s)
    if scope is None:
        seen += [s for s, sc in dag.graph["scopes"].items() if sc.kind == MACHINE and s not in seen]
    return seen


def scopes_used_from(dag: nx.MultiDiGraph, scope: str) -> set[str]:
    """Every scope reachable from `scope` through includes (itself included)."""
    includes: nx.DiGraph = dag.graph["includes"]
    return nx.descendants(includes, scope) | {scope} if includes.has_node(scope) else {scope}


def enclosing_machines(dag: nx.MultiDiGraph, scope: str) -> set[str]:
    """Machine scopes whose state bodies reach `scope` (empty: `scope` is also reached
    outside any machine state, or never used)."""
    includes: nx.DiGraph = dag.graph["includes"]
    return {s for s in nx.ancestors(includes, scope) if dag.graph["scopes"][s].kind == MACHINE} \
        if includes.has_node(scope) else set()


def used_outside_machines(dag: nx.MultiDiGraph, scope: str) -> list[str]:
    """Scopes that reach `scope` without passing a machine state body: the chain of
    include sources from the top level (empty when `scope` is only used inside states)."""
    includes: nx.DiGraph = dag.graph["includes"]
    scs = dag.graph["scopes"]
    if scs[scope].kind in (STATE, MACHINE):
        return []
    # walk back from `scope` over graph/subgraph scopes only; reaching "" means "outside".
    seen = {scope}
    stack = [scope]
    while stack:
        s = stack.pop()
        if s == "":
            return [""]
        for pred in includes.predecessors(s):
            if scs[pred].kind in (GRAPH, SUBGRAPH) and pred not in seen:
                seen.add(pred)
                stack.append(pred)
    return []


def iter_value_inputs(dag: nx.MultiDiGraph) -> Iterable[tuple[str, str, Any, str, tuple]]:
    """(node id, port, expression as written, expected type, document path) of every value
    input in the document: node keys, state players' rates, state actions, transition
    conditions (consumer: the source state, or ``*``). Expected types: ``float``,
    ``bool``, or ``any`` (a `set:` of an unknown parameter)."""
    return iter(dag.graph["value_inputs"])
