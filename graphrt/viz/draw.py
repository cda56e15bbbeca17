"""A graph document and its state machines as a picture: `.dot`, `.svg` or `.png`.

    from graphrt.viz.draw import draw
    draw("graphs/complex_jump.yaml", "jump.svg")      # or .png (matplotlib), .dot (Graphviz text)

Everything is drawn from the typed DAG that validation and compilation share
(`graphrt.compile.dag.build_dag`), so the picture shows what graphrt understood:

- the top-level graph and each subgraph as a frame whose nodes are laid out left to
  right by topological generation of the dataflow edges (sources on the left, the
  output — drawn with a heavy border — on the right); each node box names its type,
  its clip, and the expressions of its value ports (`t = blend`); edges carry the input
  port they feed (`a`, `b`, a blend-space sample's coordinates, …);
- each state machine as a frame of state boxes laid out by distance from the initial
  state (marked by a dot and an arrow); transitions are arrows labelled by their event
  and/or condition and fade; global transitions start from a `*` node; `final` states
  have a double border;
- nested machines and subgraphs used by a state or node are frames inside the frame
  of the scope that uses them (clusters), drawn once at their first use.

The `.svg` is written by this module (no dependency); the `.png` draws the same scene
with matplotlib (optional: `graphrt.viz.MissingDependency` without it); the `.dot` is
Graphviz text with the same clusters, for `dot -Tsvg`.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence
from xml.sax.saxutils import escape

import networkx as nx

from ..diagnostics import Diagnostic, GraphError

# -- the scene: what the SVG and PNG writers draw (pixel units, y down) -----------------------

FONT = "Helvetica, Arial, sans-serif"
CHAR_WIDTH = 0.58          # average glyph width per font size (sans-serif), for text extents


@dataclass
class Box:
    x: float
    y: float
    w: float
    h: float
    fill: str = "#ffffff"
    stroke: str = "#333333"
    radius: float = 0.0
    width: float = 1.0
    dash: bool = False
    double: bool = False


@dataclass
class Label:
    x: float
    y: float                  # baseline
    text: str
    size: float = 11.0
    anchor: str = "middle"    # start | middle | end
    bold: bool = False
    italic: bool = False
    colour: str = "#111111"
    background: str | None = None


@dataclass
class Curve:
    points: list[tuple[float, float]]     # cubic Bézier: p0, c1, c2, p3
    colour: str = "#444444"
    width: float = 1.1
    dash: bool = False
    arrow: bool = True


@dataclass
class Dot:
    x: float
    y: float
    r: float
    fill: str = "#333333"
    stroke: str = "#333333"


@dataclass
class Scene:
    width: float
    height: float
    items: list[Any] = field(default_factory=list)


def text_width(text: str, size: float) -> float:
    return len(text) * size * CHAR_WIDTH


# -- colours per node kind ---------------------------------------------------------------------

FILL = {
    "clip": "#e8f1fb", "pose": "#eef6ea", "dissolve": "#fff4de", "add": "#fdeaea",
    "subtract": "#fdeaea", "scale": "#fdeaea", "add_scale": "#fdeaea", "bilinear": "#fff4de",
    "trilinear": "#fff4de", "blendspace": "#fff4de", "combine": "#f1eafb", "mirror": "#eaf7f7",
    "clamp": "#eaf7f7", "graph": "#f4f4f4", "state_machine": "#f4f4f4",
}
STATE_FILL = "#f6f8fb"
FRAME = {"graph": "#fbfbfb", "subgraph": "#f7fafc", "machine": "#fcfaf5"}


# -- reading ------------------------------------------------------------------------------------

def load_dag(source: str | os.PathLike) -> nx.MultiDiGraph:
    """The typed DAG of a graph file; `GraphError` when the document cannot be read.
    References that do not resolve are left out of the picture (validation reports them)."""
    from ..compile.dag import build_dag
    from ..document.reader import read_document

    result = read_document(Path(source))
    if result.document is None:
        raise GraphError(result.diagnostics or [Diagnostic("unreadable-file", "cannot read the document",
                                                           file=os.fspath(source))])
    return build_dag(result.document)


# -- labels of nodes, states and transitions ----------------------------------------------------

MAX_EXPR = 34
SELF_LOOP = 30                        # height below a box for the loop of a self-input
PORT_PITCH = 15.0                     # box height per input: its label stays clear of the next one


def _short(value: Any) -> str:
    text = value if isinstance(value, str) else repr(value).lower() if isinstance(value, bool) else f"{value:g}" \
        if isinstance(value, float) else str(value)
    return text if len(text) <= MAX_EXPR else text[:MAX_EXPR - 1] + "…"


def node_lines(attrs: dict) -> list[str]:
    """Text lines of a node box: name, type (and clip, graph, machine), value ports."""
    spec = attrs["spec"]
    kind = attrs["type"]
    head = kind
    if kind == "clip":
        extra = [] if spec.end == "loop" else [spec.end]
        head = f"clip {spec.clip}" + (f" ({', '.join(extra)})" if extra else "")
    elif kind == "pose":
        head = "pose rest" if spec.rest else f"pose {spec.clip} @ {_short(spec.time)}" if spec.clip else "pose values"
    elif kind == "graph":
        head = f"graph {spec.graph}"
    elif kind == "state_machine":
        head = f"machine {spec.machine}"
    elif kind in ("dissolve", "blendspace") and getattr(spec, "sync", False):
        head = f"{kind} (sync)"
    lines = [attrs["name"], head]
    for port, value in attrs.get("exprs", {}).items():
        if kind == "clip" and ((port == "rate" and value == 1.0) or (port == "paused" and value is False)):
            continue
        if kind == "pose" and port == "time":
            continue
        lines.append(f"{port} = {_short(value)}")
    if kind == "combine":
        for i, part in enumerate(spec.parts):
            mask = part.mask if isinstance(part.mask, str) else ",".join(part.mask)
            lines.append(f"parts[{i}]: {_short(mask)}")
    return lines


def port_label(dag: nx.MultiDiGraph, target: str, port: str) -> str:
    """A short label for the input port `port` of `target`."""
    spec = dag.nodes[target].get("spec")
    if spec is not None and getattr(spec, "type", None) == "blendspace" and port.startswith("samples["):
        i = int(port[len("samples["):port.index("]")])
        return "(" + ", ".join(f"{v:g}" for v in spec.samples[i].at) + ")"
    if spec is not None and getattr(spec, "type", None) == "bilinear" and port.startswith("inputs["):
        i = int(port[len("inputs["):port.index("]")])
        return ["00", "10", "01", "11"][i]
    return port.replace(".input", "")


def state_lines(attrs: dict) -> list[str]:
    st = attrs["spec"]
    if st.clip is not None:
        # how the clip plays, when not the default: end mode, rate (an expression or a
        # negative rate plays it backwards), start time, sync group
        how = ([] if st.end == "loop" else [st.end]) + \
            ([] if st.rate == 1.0 or st.rate == 1 else [f"rate {_short(st.rate)}"]) + \
            ([f"from {st.start:g}s"] if st.start else []) + ([f"sync {st.sync}"] if st.sync else [])
        what = f"clip {st.clip}" + (f" ({', '.join(how)})" if how else "")
    elif st.graph is not None:
        what = f"graph {st.graph}"
    elif st.machine is not None:
        what = f"machine {st.machine}" + (" (history)" if st.history else "")
    else:
        what = "rest pose"
    lines = [attrs["name"], what]
    for prefix, action in (("enter", st.on_enter), ("exit", st.on_exit)):
        if action is None:
            continue
        bits = [f"{k}={_short(v)}" for k, v in action.set.items()] + [f"send {e}" for e in action.send]
        if action.launch is not None:
            bits.append(f"launch {_short(action.launch)}")
        if bits:
            lines.append(f"{prefix}: " + ", ".join(bits))
    return lines


def transition_label(d: dict) -> str:
    tr = d["spec"]
    parts = []
    if tr.on:
        parts.append(tr.on)
    if tr.when is not None:
        parts.append(f"[{_short(tr.when)}]")
    if d.get("fade"):
        parts.append(f"{d['fade']:g}s" + (f" {tr.curve}" if tr.curve != "linear" else ""))
    if tr.sync:
        parts.append("sync")
    return " ".join(parts)


# -- layout ---------------------------------------------------------------------------------------

PAD = 14.0           # inside a frame
GAP_X = 70.0         # between layers
GAP_Y = 16.0         # between boxes of a layer
WAYPOINT = 6.0       # the slot a long edge takes in a layer it passes
LINE = 14.0          # text line height
TITLE = 22.0


@dataclass
class Placed:
    """A laid-out box: node id, rectangle (relative to its frame's content origin)."""

    id: str
    lines: list[str]
    x: float
    y: float
    w: float
    h: float
    final: bool = False
    kind: str = ""            # node type (graph frames), for the fill colour


def box_size(lines: Sequence[str]) -> tuple[float, float]:
    w = max(text_width(lines[0], 11.5) + 8, *(text_width(s, 10) for s in lines[1:])) + 16
    return max(w, 70.0), 10 + LINE * len(lines)


def layers_of(sub: nx.DiGraph, order: dict[str, int]) -> list[list[str]]:
    """Topological generations; edges closing a cycle (an invalid graph) are ignored."""
    g = sub.copy()
    while True:
        try:
            gens = [sorted(gen, key=order.__getitem__) for gen in nx.topological_generations(g)]
            break
        except nx.NetworkXUnfeasible:
            cycle = nx.find_cycle(g)
            g.remove_edge(*cycle[-1][:2])
    return gens


def order_layers(layers: list[list[str]], preds: dict[str, list[str]], sweeps: int = 3) -> list[list[str]]:
    """Barycentre ordering within layers to reduce crossings (a few downward sweeps)."""
    for _ in range(sweeps):
        pos: dict[str, float] = {}
        for layer in layers:
            keys = {}
            for i, n in enumerate(layer):
                ps = [pos[p] for p in preds.get(n, []) if p in pos]
                keys[n] = sum(ps) / len(ps) if ps else float(i)
            layer.sort(key=keys.__getitem__)
            for i, n in enumerate(layer):
                pos[n] = float(i)
    return layers


def arrange(layers: list[list[str]], sizes: dict[str, tuple[float, float]]) -> dict[str, tuple[float, float]]:
    """Top-left corners: layers left to right, each column centred on the tallest."""
    heights = [sum(sizes[n][1] for n in layer) + GAP_Y * (len(layer) - 1) for layer in layers]
    tallest = max(heights, default=0.0)
    out: dict[str, tuple[float, float]] = {}
    x = 0.0
    for layer, h in zip(layers, heights):
        w = max(sizes[n][0] for n in layer)
        y = (tallest - h) / 2
        for n in layer:
            out[n] = (x + (w - sizes[n][0]) / 2, y)
            y += sizes[n][1] + GAP_Y
        x += w + GAP_X
    return out


@dataclass
class Frame:
    """A laid-out scope: its own boxes and edges, plus nested frames below them."""

    scope: str
    kind: str
    title: str
    boxes: dict[str, Placed]
    edges: list[tuple[str, str, str, dict]]      # (source, target, label, attrs)
    content_w: float
    content_h: float
    children: list["Frame"] = field(default_factory=list)
    output: str | None = None
    initial: str | None = None
    any_node: str | None = None
    routes: dict[tuple[str, str], list[tuple[float, float]]] = field(default_factory=dict)   # waypoints

    @property
    def width(self) -> float:
        inner = max([self.content_w] + [c.width for c in self.children])
        return inner + 2 * PAD

    @property
    def height(self) -> float:
        return TITLE + self.content_h + sum(c.height + PAD for c in self.children) + PAD


def _graph_frame(dag: nx.MultiDiGraph, scope) -> Frame:
    from ..compile.dag import DATA, dataflow_subgraph

    members = [n for n in scope.nodes if dag.nodes[n]["kind"] == "node"]
    order = {n: i for i, n in enumerate(members)}
    sub = dataflow_subgraph(dag, scope.id).subgraph(members).copy()
    lines = {n: node_lines(dag.nodes[n]) for n in members}
    sizes = {}
    for n in members:
        w, h = box_size(lines[n])
        sizes[n] = (w, max(h, PORT_PITCH * (sub.in_degree(n) + 1)))      # room for each input's label
    # edges that skip layers run through small waypoints in the layers between, which
    # take part in the ordering: long edges then pass between boxes, not through them
    gens = layers_of(sub, order)
    layer_of = {n: i for i, gen in enumerate(gens) for n in gen}
    preds = {n: list(sub.predecessors(n)) for n in members}
    chains: dict[tuple[str, str], list[str]] = {}
    for u, v in sorted(sub.edges, key=lambda e: (order[e[1]], order[e[0]])):
        span = layer_of[v] - layer_of[u]
        if span <= 1:
            continue
        chain, prev = [], u
        for k in range(1, span):
            way = f"{u}->{v}#{k}"
            gens[layer_of[u] + k].append(way)
            preds[way] = [prev]
            sizes[way] = (WAYPOINT, WAYPOINT)
            chain.append(way)
            prev = way
        preds[v] = [chain[-1] if p == u else p for p in preds[v]]
        chains[(u, v)] = chain
    layers = order_layers(gens, preds)
    corners = arrange(layers, sizes)
    routes = {e: [(corners[w][0] + WAYPOINT / 2, corners[w][1] + WAYPOINT / 2) for w in chain]
              for e, chain in chains.items()}
    boxes = {n: Placed(n, lines[n], *corners[n], *sizes[n], kind=dag.nodes[n]["type"]) for n in members}
    edges = []
    member_set = set(members)
    for n in members:
        for u, _v, d in dag.in_edges(n, data=True):
            if d["kind"] == DATA and u in member_set:
                edges.append((u, n, port_label(dag, n, d["port"]), d))
    w = max((b.x + b.w for b in boxes.values()), default=0.0) + 40
    h = max((b.y + b.h for b in boxes.values()), default=0.0)
    if any(u == v for u, v, _l, _d in edges):
        h += SELF_LOOP                  # room for the loop of a node that reads itself
    title = f"graph {scope.name}" if scope.kind == "subgraph" else f"graph {scope.name or '(top level)'}"
    return Frame(scope.id, scope.kind, title, boxes, edges, w, h, output=scope.output, routes=routes)


def machine_layers(local: nx.DiGraph, initial: str | None, order: dict[str, int]) -> list[list[str]]:
    """Columns of states: longest path from the initial state once the edges that
    close loops (found by a depth-first walk from it) are set aside, so a chain of
    states reads left to right and returns arrows go back; states the initial state
    does not reach (targets of global transitions) get a column each, at the end."""
    reached: list[str] = []
    back: set[tuple[str, str]] = set()
    if initial is not None:
        on_stack: set[str] = set()
        seen: set[str] = set()

        def visit(n: str) -> None:
            seen.add(n)
            on_stack.add(n)
            reached.append(n)
            for v in sorted(local.successors(n), key=order.__getitem__):
                if v in on_stack:
                    back.add((n, v))
                elif v not in seen:
                    visit(v)
            on_stack.discard(n)

        visit(initial)
    forward = nx.DiGraph()
    forward.add_nodes_from(reached)
    forward.add_edges_from((u, v) for u, v in local.subgraph(reached).edges if (u, v) not in back)
    depth: dict[str, int] = {}
    for n in nx.lexicographical_topological_sort(forward, key=order.__getitem__):
        depth[n] = max((depth[u] + 1 for u in forward.predecessors(n)), default=0)
    columns: dict[int, list[str]] = {}
    for n in reached:
        columns.setdefault(depth[n], []).append(n)
    out = [sorted(columns[k], key=order.__getitem__) for k in sorted(columns)]
    out += [[n] for n in sorted(set(local.nodes) - set(reached), key=order.__getitem__)]
    return out


def _machine_frame(dag: nx.MultiDiGraph, scope) -> Frame:
    from ..compile.dag import states_of, transitions_of

    states = states_of(dag, scope.id)
    order = {n: i for i, n in enumerate(states)}
    initial = next((s for s in states if dag.nodes[s].get("initial")), states[0] if states else None)
    trans = transitions_of(dag, scope.id)
    local = nx.DiGraph()
    local.add_nodes_from(states)
    local.add_edges_from((u, v) for u, v, d in trans if not d["is_global"] and u != v)
    layer_list = machine_layers(local, initial, order)
    lines = {s: state_lines(dag.nodes[s]) for s in states}
    sizes = {s: box_size(lines[s]) for s in states}
    corners = arrange(layer_list, sizes)
    has_global = any(d["is_global"] for _u, _v, d in trans)
    top = 46.0 if has_global else 8.0
    left = 34.0
    boxes = {s: Placed(s, lines[s], corners[s][0] + left, corners[s][1] + top, *sizes[s],
                       final=bool(dag.nodes[s].get("final"))) for s in states}
    any_id = scope.output if has_global else None
    if any_id is not None:
        boxes[any_id] = Placed(any_id, ["*"], left, 4.0, 26.0, 26.0)
    edges = [(u, v, transition_label(d), d) for u, v, d in trans]
    n_back = sum(1 for u, v, d in trans if not d["is_global"] and u in boxes and v in boxes
                 and boxes[v].x <= boxes[u].x)
    w = max((b.x + b.w for b in boxes.values()), default=0.0) + 30
    h = max((b.y + b.h for b in boxes.values()), default=0.0) + (24 + 16 * n_back if n_back else 6)
    return Frame(scope.id, "machine", f"machine {scope.name}", boxes, edges, w, h,
                 initial=initial, any_node=any_id)


def _frames(dag: nx.MultiDiGraph) -> Frame:
    """The frame tree: the top-level graph, with every subgraph and machine nested in
    the frame of the scope that first uses it (unused ones at the end, top level)."""
    from ..compile.dag import scopes as all_scopes

    scs = all_scopes(dag)
    includes: nx.DiGraph = dag.graph["includes"]
    drawn: set[str] = set()

    def used_by(sid: str) -> list[tuple[str, str]]:
        """(scope, who uses it) of the subgraphs and machines `sid` uses, through its
        nodes or its states' bodies."""
        out: list[tuple[str, str]] = []
        for child in includes.successors(sid) if includes.has_node(sid) else ():
            kind = scs[child].kind
            if kind == "state":
                out += [(c, f"state {scs[child].name}") for c in includes.successors(child)
                        if scs[c].kind in ("subgraph", "machine")]
            elif kind in ("subgraph", "machine"):
                out.append((child, f"node {dag.nodes[includes.edges[sid, child]['via']]['name']}"))
        return out

    def build(sid: str, via: str | None = None) -> Frame:
        drawn.add(sid)
        sc = scs[sid]
        frame = _machine_frame(dag, sc) if sc.kind == "machine" else _graph_frame(dag, sc)
        if via is not None:
            frame.title += f"  (in {via})"
        for child, user in used_by(sid):
            if child not in drawn:
                frame.children.append(build(child, user))
        return frame

    root = build("")
    for sid, sc in scs.items():
        if sc.kind in ("subgraph", "machine") and sid not in drawn:
            root.children.append(build(sid))
    return root


# -- scene from frames -------------------------------------------------------------------------

def _edge_curve(a: Placed, b: Placed, ox: float, oy: float, bx: float, by: float,
                back_index: int, floor: float) -> tuple[list[tuple[float, float]], tuple[float, float]]:
    """Bézier control points from box a to box b and a label position.

    Forward edges leave a's right side for b's left side; edges going back (or within a
    column) run below the boxes, each one a little lower (`back_index`)."""
    if b.x > a.x + a.w - 1:
        p0 = (ox + a.x + a.w, oy + a.y + a.h / 2)
        p3 = (bx + b.x, by + b.y + b.h / 2)
        dx = max(30.0, (p3[0] - p0[0]) / 2)
        pts = [p0, (p0[0] + dx, p0[1]), (p3[0] - dx, p3[1]), p3]
        # the label sits in the first gap after the source, clear of boxes an edge skips over
        t = min(0.5, max(0.15, 0.5 * GAP_X / max(p3[0] - p0[0], 1.0)))
        mid = _bezier(pts, t)
        return pts, (mid[0], mid[1] - 4)
    p0 = (ox + a.x + a.w / 2 + 8, oy + a.y + a.h)
    p3 = (bx + b.x + b.w / 2 - 8, by + b.y + b.h)
    low = floor + 16 + 16 * back_index
    pts = [p0, (p0[0], low), (p3[0], low), p3]
    mid = _bezier(pts, 0.5)
    return pts, (mid[0], mid[1] + 12)


def _bezier(pts: Sequence[tuple[float, float]], t: float) -> tuple[float, float]:
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = pts
    u = 1 - t
    return (u ** 3 * x0 + 3 * u * u * t * x1 + 3 * u * t * t * x2 + t ** 3 * x3,
            u ** 3 * y0 + 3 * u * u * t * y1 + 3 * u * t * t * y2 + t ** 3 * y3)


def _emit_frame(frame: Frame, x: float, y: float, scene: Scene, depth: int = 0) -> None:
    fill = FRAME.get(frame.kind, "#fbfbfb")
    scene.items.append(Box(x, y, frame.width, frame.height, fill=fill, stroke="#9aa5b1", radius=6,
                           dash=frame.kind == "machine" and depth > 0))
    scene.items.append(Label(x + PAD, y + 16, frame.title, size=12, anchor="start", bold=True, colour="#34495e"))
    ox, oy = x + PAD, y + TITLE
    boxes = frame.boxes
    floor = max((b.y + b.h for b in boxes.values()), default=0.0) + oy
    edges = [(u, v, label) for u, v, label, _d in frame.edges if u in boxes and v in boxes]
    if frame.kind == "machine":
        _emit_transitions(frame, edges, ox, oy, floor, scene)
    else:
        _emit_dataflow(frame, edges, ox, oy, scene)
    for n, bx in boxes.items():
        if frame.kind == "machine" and n == frame.any_node:
            scene.items.append(Dot(ox + bx.x + bx.w / 2, oy + bx.y + bx.h / 2, bx.w / 2,
                                   fill="#f5eef8", stroke="#8e44ad"))
            scene.items.append(Label(ox + bx.x + bx.w / 2, oy + bx.y + bx.h / 2 + 5, "*", size=15, bold=True,
                                     colour="#6c3483"))
            continue
        _emit_box(frame, n, bx, ox, oy, scene)
    cy = oy + frame.content_h + PAD
    for child in frame.children:
        _emit_frame(child, ox, cy, scene, depth + 1)
        cy += child.height + PAD


def _spread(box: Placed, k: int, i: int) -> float:
    """y of the i-th of k edge ends along a box's side."""
    return box.y + box.h * (i + 1) / (k + 1)


def _emit_dataflow(frame: Frame, edges: list[tuple[str, str, str]], ox: float, oy: float, scene: Scene) -> None:
    """Data edges from right sides to left sides, their ends spread along each side in
    the order of the boxes at the other end (fewer crossings, labels apart)."""
    boxes = frame.boxes
    centre = {n: b.y + b.h / 2 for n, b in boxes.items()}
    routes = frame.routes

    def before(i: int) -> float:          # y where edge i comes from, seen from its target
        u, v, _l = edges[i]
        way = routes.get((u, v))
        return way[-1][1] if way else centre[u]

    def after(i: int) -> float:           # y where edge i goes, seen from its source
        u, v, _l = edges[i]
        way = routes.get((u, v))
        return way[0][1] if way else centre[v]

    ins: dict[str, list[int]] = {}
    outs: dict[str, list[int]] = {}
    for i, (u, v, _l) in enumerate(edges):
        ins.setdefault(v, []).append(i)
        outs.setdefault(u, []).append(i)
    end_y: dict[int, float] = {}
    start_y: dict[int, float] = {}
    for v, idx in ins.items():
        idx.sort(key=before)
        for rank, i in enumerate(idx):
            end_y[i] = _spread(boxes[v], len(idx), rank)
    for u, idx in outs.items():
        idx.sort(key=after)
        for rank, i in enumerate(idx):
            start_y[i] = _spread(boxes[u], len(idx), rank)
    for i, (u, v, label) in enumerate(edges):
        a, b = boxes[u], boxes[v]
        if u == v:
            _emit_self_input(a, label, ox, oy, scene)
            continue
        points = [(ox + a.x + a.w, oy + start_y[i])]
        points += [(ox + x, oy + y) for x, y in routes.get((u, v), [])]
        points.append((ox + b.x, oy + end_y[i]))
        for k, (p0, p3) in enumerate(zip(points, points[1:])):
            dx = max(12.0, (p3[0] - p0[0]) / 2)
            scene.items.append(Curve([p0, (p0[0] + dx, p0[1]), (p3[0] - dx, p3[1]), p3], colour="#5d6d7e",
                                     arrow=k == len(points) - 2))
        if label:
            # on a white ground: many inputs (a blend space's samples) converge here, and
            # their curves would run through each other's labels
            p3 = points[-1]
            scene.items.append(Label(p3[0] - 6, p3[1] - 3, label, size=8.5, anchor="end", colour="#7b7d7d",
                                     background="#ffffff"))


def _emit_self_input(a: Placed, label: str, ox: float, oy: float, scene: Scene) -> None:
    """A node that reads its own output (a dataflow cycle, an invalid document): a red
    loop below its box, from its right end round to its left, so the picture shows the
    cycle that `graphrt validate` reports (a right-to-left edge would hide behind the box)."""
    x0, x3, bottom = ox + a.x + a.w - 10, ox + a.x + 10, oy + a.y + a.h
    low = bottom + SELF_LOOP - 6
    pts = [(x0, bottom), (x0 + 14, low), (x3 - 14, low), (x3, bottom)]
    scene.items.append(Curve(pts, colour="#c0392b", arrow=True))
    if label:
        scene.items.append(Label((x0 + x3) / 2, low - 2, label, size=8.5, colour="#c0392b", background="#ffffff"))


def _emit_transitions(frame: Frame, edges: list[tuple[str, str, str]], ox: float, oy: float, floor: float,
                      scene: Scene) -> None:
    """Transitions: forward arrows right to left side, returns below the boxes, global
    ones (dashed, purple) from the `*` node to the target's left side."""
    boxes = frame.boxes
    back = 0
    for k, (u, v, label) in enumerate(edges):
        a, b = boxes[u], boxes[v]
        if u == frame.any_node:
            p0 = (ox + a.x + a.w, oy + a.y + a.h / 2)
            p3 = (ox + b.x, oy + b.y + b.h / 2)
            pts = [p0, (p3[0] - 60, p0[1]), (p3[0] - 60, p3[1]), p3]
            scene.items.append(Curve(pts, colour="#8e44ad", dash=True))
            if label:
                scene.items.append(Label(p3[0] - 8, p3[1] - 5, label, size=9.5, anchor="end",
                                         colour="#6c3483", background="#ffffff"))
            continue
        if u == v:          # a self loop, above the box
            x0, y0 = ox + a.x + a.w * 0.35, oy + a.y
            pts = [(x0, y0), (x0 - 10, y0 - 26), (x0 + 40, y0 - 26), (x0 + 30, y0)]
            scene.items.append(Curve(pts, colour="#2c3e50"))
            scene.items.append(Label(x0 + 15, y0 - 24, label, size=9.5, colour="#1a5276", background="#ffffff"))
            continue
        pts, (lx, ly) = _edge_curve(a, b, ox, oy, ox, oy, back, floor)
        if not (b.x > a.x + a.w - 1):
            back += 1
        scene.items.append(Curve(pts, colour="#2c3e50"))
        if label:
            scene.items.append(Label(lx, ly, label, size=9.5, colour="#1a5276", background="#ffffff"))


def _emit_box(frame: Frame, n: str, bx: Placed, ox: float, oy: float, scene: Scene) -> None:
    x, y = ox + bx.x, oy + bx.y
    if frame.kind == "machine":
        scene.items.append(Box(x, y, bx.w, bx.h, fill=STATE_FILL, stroke="#2c3e50", radius=9,
                               width=1.2, double=bx.final))
        if n == frame.initial:
            scene.items.append(Dot(x - 22, y + bx.h / 2, 4.5))
            scene.items.append(Curve([(x - 18, y + bx.h / 2), (x - 12, y + bx.h / 2), (x - 8, y + bx.h / 2),
                                      (x, y + bx.h / 2)], colour="#333333"))
    else:
        out = n == frame.output
        scene.items.append(Box(x, y, bx.w, bx.h, fill=FILL.get(bx.kind, "#ffffff"), stroke="#34495e",
                               radius=3, width=2.4 if out else 1.0))
        if out:
            scene.items.append(Curve([(x + bx.w, y + bx.h / 2), (x + bx.w + 10, y + bx.h / 2),
                                      (x + bx.w + 18, y + bx.h / 2), (x + bx.w + 28, y + bx.h / 2)],
                                     colour="#34495e", width=2.0))
    scene.items.append(Label(x + bx.w / 2, y + 16, bx.lines[0], size=11.5, bold=True))
    for i, line in enumerate(bx.lines[1:]):
        scene.items.append(Label(x + bx.w / 2, y + 16 + LINE * (i + 1), line, size=10,
                                 colour="#555555", italic=i > 0))


def scene_of(dag: nx.MultiDiGraph) -> Scene:
    """The picture of a DAG as a scene of boxes, labels and curves."""
    root = _frames(dag)
    scene = Scene(root.width + 16, root.height + 16)
    _emit_frame(root, 8, 8, scene)
    return scene


# -- SVG ------------------------------------------------------------------------------------------

def _arrow_head(pts: Sequence[tuple[float, float]], size: float = 7.0) -> list[tuple[float, float]]:
    (x2, y2), (x3, y3) = pts[-2], pts[-1]
    if math.hypot(x3 - x2, y3 - y2) < 1e-6:
        x2, y2 = pts[0]
    ang = math.atan2(y3 - y2, x3 - x2)
    left = (x3 - size * math.cos(ang - 0.4), y3 - size * math.sin(ang - 0.4))
    right = (x3 - size * math.cos(ang + 0.4), y3 - size * math.sin(ang + 0.4))
    return [(x3, y3), left, right]


def to_svg(scene: Scene) -> str:
    """The scene as a standalone SVG document."""
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{scene.width:.0f}" height="{scene.height:.0f}" '
           f'viewBox="0 0 {scene.width:.1f} {scene.height:.1f}" font-family="{FONT}">',
           f'<rect x="0" y="0" width="{scene.width:.1f}" height="{scene.height:.1f}" fill="#ffffff"/>']
    for it in scene.items:
        if isinstance(it, Box):
            dash = ' stroke-dasharray="5,3"' if it.dash else ""
            out.append(f'<rect x="{it.x:.1f}" y="{it.y:.1f}" width="{it.w:.1f}" height="{it.h:.1f}" '
                       f'rx="{it.radius:.1f}" fill="{it.fill}" stroke="{it.stroke}" '
                       f'stroke-width="{it.width:.1f}"{dash}/>')
            if it.double:
                out.append(f'<rect x="{it.x + 3:.1f}" y="{it.y + 3:.1f}" width="{it.w - 6:.1f}" '
                           f'height="{it.h - 6:.1f}" rx="{max(it.radius - 3, 0):.1f}" fill="none" '
                           f'stroke="{it.stroke}" stroke-width="{it.width:.1f}"/>')
        elif isinstance(it, Dot):
            out.append(f'<circle cx="{it.x:.1f}" cy="{it.y:.1f}" r="{it.r:.1f}" fill="{it.fill}" stroke="{it.stroke}"/>')
        elif isinstance(it, Curve):
            (x0, y0), (x1, y1), (x2, y2), (x3, y3) = it.points
            dash = ' stroke-dasharray="5,3"' if it.dash else ""
            out.append(f'<path d="M{x0:.1f},{y0:.1f} C{x1:.1f},{y1:.1f} {x2:.1f},{y2:.1f} {x3:.1f},{y3:.1f}" '
                       f'fill="none" stroke="{it.colour}" stroke-width="{it.width:.1f}"{dash}/>')
            if it.arrow:
                head = " ".join(f"{px:.1f},{py:.1f}" for px, py in _arrow_head(it.points))
                out.append(f'<polygon points="{head}" fill="{it.colour}"/>')
        elif isinstance(it, Label):
            if it.background:
                w = text_width(it.text, it.size)
                x0 = it.x - (w / 2 if it.anchor == "middle" else w if it.anchor == "end" else 0)
                out.append(f'<rect x="{x0 - 2:.1f}" y="{it.y - it.size:.1f}" width="{w + 4:.1f}" '
                           f'height="{it.size + 3:.1f}" fill="{it.background}" opacity="0.85"/>')
            style = (' font-weight="bold"' if it.bold else "") + (' font-style="italic"' if it.italic else "")
            out.append(f'<text x="{it.x:.1f}" y="{it.y:.1f}" font-size="{it.size:.1f}" text-anchor="{it.anchor}" '
                       f'fill="{it.colour}"{style}>{escape(it.text)}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


# -- PNG (matplotlib) -------------------------------------------------------------------------

def write_png(scene: Scene, path: str | os.PathLike, dpi: int = 100, scale: float = 1.0) -> Path:
    """Draw the scene with matplotlib into a PNG (1 scene unit = `scale` pixels)."""
    from ._mpl import pyplot
    plt = pyplot()
    from matplotlib.patches import Circle, FancyBboxPatch, PathPatch, Polygon
    from matplotlib.path import Path as MPath

    px = scale
    fig = plt.figure(figsize=(scene.width * px / dpi, scene.height * px / dpi), dpi=dpi)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_xlim(0, scene.width)
    ax.set_ylim(scene.height, 0)
    ax.axis("off")
    pt = 72.0 / dpi * px           # points per scene unit
    for it in scene.items:
        if isinstance(it, Box):
            ax.add_patch(FancyBboxPatch((it.x, it.y), it.w, it.h,
                                        boxstyle=f"round,pad=0,rounding_size={it.radius}" if it.radius else "square,pad=0",
                                        facecolor=it.fill, edgecolor=it.stroke, linewidth=it.width * pt,
                                        linestyle=(0, (5, 3)) if it.dash else "-"))
            if it.double:
                ax.add_patch(FancyBboxPatch((it.x + 3, it.y + 3), it.w - 6, it.h - 6,
                                            boxstyle=f"round,pad=0,rounding_size={max(it.radius - 3, 0.1)}",
                                            facecolor="none", edgecolor=it.stroke, linewidth=it.width * pt))
        elif isinstance(it, Dot):
            ax.add_patch(Circle((it.x, it.y), it.r, facecolor=it.fill, edgecolor=it.stroke, linewidth=pt))
        elif isinstance(it, Curve):
            bezier = MPath(it.points, [MPath.MOVETO, MPath.CURVE4, MPath.CURVE4, MPath.CURVE4])
            ax.add_patch(PathPatch(bezier, facecolor="none", edgecolor=it.colour, linewidth=it.width * pt,
                                   linestyle=(0, (5, 3)) if it.dash else "-"))
            if it.arrow:
                ax.add_patch(Polygon(_arrow_head(it.points), closed=True, facecolor=it.colour, edgecolor="none"))
        elif isinstance(it, Label):
            bbox = dict(facecolor=it.background, edgecolor="none", pad=0.5, alpha=0.85) if it.background else None
            ax.text(it.x, it.y, it.text, fontsize=it.size * pt, ha={"start": "left", "middle": "center",
                                                                    "end": "right"}[it.anchor],
                    va="baseline", color=it.colour, fontweight="bold" if it.bold else "normal",
                    fontstyle="italic" if it.italic else "normal", bbox=bbox, family="sans-serif")
    path = Path(path)
    fig.savefig(path, dpi=dpi, facecolor="white")
    plt.close(fig)
    return path


# -- DOT ------------------------------------------------------------------------------------------

def _dot_id(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(dag: nx.MultiDiGraph) -> str:
    """Graphviz text of the DAG, with the same nesting of clusters as the pictures."""
    root = _frames(dag)
    name = dag.graph["document"].name or "graph"
    out = [f"digraph {_dot_id(name)} {{", "  rankdir=LR;", "  compound=true;",
           '  node [fontname="Helvetica", fontsize=10];', '  edge [fontname="Helvetica", fontsize=9];']
    counter = [0]

    def esc(text: str) -> str:
        return text.replace("\\", "\\\\").replace('"', '\\"')

    def emit(frame: Frame, indent: str) -> None:
        counter[0] += 1
        out.append(f"{indent}subgraph cluster_{counter[0]} {{")
        out.append(f'{indent}  label="{esc(frame.title)}"; style="rounded"; color="#9aa5b1";')
        for n, bx in frame.boxes.items():
            label = "\\n".join(esc(s) for s in bx.lines)
            if frame.kind == "machine" and n == frame.any_node:
                out.append(f'{indent}  {_dot_id(n)} [label="*", shape=circle, color="#8e44ad"];')
            elif frame.kind == "machine":
                periph = 2 if bx.final else 1
                bold = ', penwidth=2' if n == frame.initial else ""
                out.append(f'{indent}  {_dot_id(n)} [label="{label}", shape=box, style="rounded", '
                           f'peripheries={periph}{bold}];')
            else:
                bold = ", penwidth=2.5" if n == frame.output else ""
                out.append(f'{indent}  {_dot_id(n)} [label="{label}", shape=box, style=filled, '
                           f'fillcolor="{FILL.get(bx.kind, "#ffffff")}"{bold}];')
        if frame.initial is not None:
            start = f"{frame.scope}/initial"
            out.append(f'{indent}  {_dot_id(start)} [label="", shape=point, width=0.1];')
            out.append(f"{indent}  {_dot_id(start)} -> {_dot_id(frame.initial)};")
        for u, v, label, d in frame.edges:
            if u not in frame.boxes or v not in frame.boxes:
                continue
            style = ', style=dashed, color="#8e44ad"' if frame.kind == "machine" and u == frame.any_node else ""
            out.append(f'{indent}  {_dot_id(u)} -> {_dot_id(v)} [label="{esc(label)}"{style}];')
        for child in frame.children:
            emit(child, indent + "  ")
        out.append(f"{indent}}}")

    emit(root, "  ")
    out.append("}")
    return "\n".join(out) + "\n"


# -- entry point ----------------------------------------------------------------------------------

FORMATS = (".svg", ".png", ".dot")


def draw(source: str | os.PathLike | nx.MultiDiGraph, out: str | os.PathLike) -> Path:
    """Draw a graph file (or an already built DAG) into `out`; the suffix picks the
    format: `.svg`, `.png` (needs matplotlib) or `.dot`."""
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise ValueError(f"cannot draw to {out.name!r}: choose a .svg, .png or .dot file")
    dag = source if isinstance(source, nx.MultiDiGraph) else load_dag(source)
    if suffix == ".dot":
        out.write_text(to_dot(dag))
    elif suffix == ".svg":
        out.write_text(to_svg(scene_of(dag)))
    else:
        write_png(scene_of(dag), out)
    return out
