"""Validation of graph documents: every problem at once, each with file, line, column,
document path and a stable code (catalogue: `graphrt.compile.codes`, docs/validation.md).

    result = validate_file("graphs/jump.yaml", roots=["assets/"])
    if not result.valid:
        for d in result.diagnostics: print(d.format())

Stages: read (`graphrt.document.reader`: syntax, limits, models) → typed DAG
(`graphrt.compile.dag`) → checks on the DAG (references, dataflow cycles, port types,
self-inclusion, expressions, machines, events, parameters, blend spaces) → assets (rig and
clips, loaded through `graphrt.formats` and cached, channel and mask checks). A stage
that fails stops the stages that need it (no DAG without a document, no channel checks
without a rig) but never the independent checks, so one run lists everything.

Schema errors do not stop the other checks: the reader's `Salvage` (the document with
unknown keys ignored and each entry holding a schema error dropped,
`graphrt.document.salvage`) goes through the same checks, which do not report a
reference to a dropped entry and skip the whole-document verdicts (unused nodes,
unreachable states, dead ends, events) where an entry is missing. The result of such a
run has no document, DAG, rig or clips: it is invalid, and only its diagnostics count.

The result carries what a compiler needs (`graphrt.runtime` builds on it): the document,
the DAG, the rig and the loaded clips (as `graphrt.formats.load_clip` returned them,
with the document's rig), plus the marks for later diagnostics.
"""
from __future__ import annotations

import dataclasses
import difflib
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import networkx as nx

from ..clip import Clip
from ..diagnostics import Diagnostic, FormatError, GraphError, Severity
from ..document import models as m
from ..document.limits import DEFAULT_LIMITS, Limits
from ..document.reader import ReadResult, read_document
from ..document.salvage import Salvage
from ..rig import Rig
from . import dag as D
from .assets import DEFAULT_CACHE, AssetCache, AssetRoots, Resolved, freeze, resolve_reference, rig_fingerprint
from .codes import make

BUILTIN_EVENTS = ("END", "NEAR_GROUND", "HIT_WALL")
HOST_EVENTS = ("NEAR_GROUND", "HIT_WALL")    # the mover or the host's own physics send these
MOVER_CHANNELS = ("mover.tx", "mover.ty", "mover.tz", "mover.rx", "mover.ry", "mover.rz", "mover.velocity")
RIG_SUFFIXES = (".skel", ".bvh", ".gltf", ".glb")


@dataclass
class ValidationResult:
    """Everything validation found and built.

    - `document`: the `GraphDocument` (None when the file could not be read as one, or
      had schema errors: the other checks then ran on a salvaged part of it);
    - `dag`: the typed DAG (`graphrt.compile.dag`; None without a document);
    - `diagnostics`: errors and warnings, sorted by position;
    - `rig`: the `Rig` (None when absent or unreadable);
    - `clips`: clip name -> `Clip` as loaded with the rig (only clips that loaded);
    - `marks`: positions of the document's keys and values (`Marks`);
    - `file`, `source_text`: where the document came from and its text.
    """

    document: m.GraphDocument | None
    dag: nx.MultiDiGraph | None
    diagnostics: list[Diagnostic]
    rig: Rig | None = None
    clips: dict[str, Clip] = field(default_factory=dict)
    marks: Any = None
    file: str | None = None
    source_text: str | None = None

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]

    @property
    def warnings(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if not d.is_error]

    @property
    def valid(self) -> bool:
        """No errors (warnings allowed)."""
        return self.document is not None and not self.errors

    def raise_for_errors(self) -> "ValidationResult":
        """`self` when valid, else `GraphError` carrying every diagnostic."""
        if not self.valid:
            raise GraphError(self.diagnostics)
        return self


def validate_file(path: str | os.PathLike, roots: Sequence[str | os.PathLike] = (), *,
                  load_assets: bool = True, cache: AssetCache | None = None,
                  limits: Limits = DEFAULT_LIMITS) -> ValidationResult:
    """Validate the graph document at `path`. File references resolve against its folder
    and may reach that folder and below, plus `roots`. With `load_assets=False` rig and
    clip files are checked for existence and roots only, not read."""
    read = read_document(Path(path), limits=limits)
    return _validate(read, AssetRoots.for_file(path, roots), load_assets, cache, limits)


def validate_text(text: str, *, file: str | None = None, base_dir: str | os.PathLike | None = None,
                  roots: Sequence[str | os.PathLike] = (), format: str | None = None,
                  load_assets: bool = True, cache: AssetCache | None = None,
                  limits: Limits = DEFAULT_LIMITS) -> ValidationResult:
    """Validate a document given as text. `file` names it in diagnostics (and picks JSON
    for ``*.json``); references resolve against `base_dir` (default: the folder of `file`,
    else the working directory)."""
    read = read_document(text, filename=file or "<text>", format=format, limits=limits)
    if base_dir is None:
        base = Path(file).resolve().parent if file else Path.cwd()
    else:
        base = Path(base_dir).resolve()
    asset_roots = AssetRoots(base, tuple(dict.fromkeys([base] + [Path(r).resolve() for r in roots])))
    return _validate(read, asset_roots, load_assets, cache, limits)


def validate_document(doc: m.GraphDocument, *, file: str | None = None, marks: Any = None,
                      base_dir: str | os.PathLike | None = None, roots: Sequence[str | os.PathLike] = (),
                      load_assets: bool = True, cache: AssetCache | None = None) -> ValidationResult:
    """Validate an already built `GraphDocument` (e.g. made in code)."""
    from ..document.yamlmarks import Marks
    base = Path(base_dir).resolve() if base_dir is not None else Path.cwd()
    asset_roots = AssetRoots(base, tuple(dict.fromkeys([base] + [Path(r).resolve() for r in roots])))
    read = ReadResult(doc, marks if marks is not None else Marks(), [], None, file=file)
    return _validate(read, asset_roots, load_assets, cache, DEFAULT_LIMITS)


def _validate(read: ReadResult, roots: AssetRoots, load_assets: bool, cache: AssetCache | None,
              limits: Limits) -> ValidationResult:
    result = ValidationResult(read.document, None, list(read.diagnostics), marks=read.marks,
                              file=read.file, source_text=read.source_text)
    partial = read.salvage if read.document is None else None
    if read.document is None and partial is None:
        return result
    if partial is not None:
        # the checks see the partial document; their paths and marks are the file's
        read = dataclasses.replace(read, document=partial.document,
                                   marks=_FileMarks(read.marks, partial.original_path))
    checker = _Checker(read, roots, load_assets, cache or DEFAULT_CACHE, limits, partial)
    checker.run()
    found = checker.diags
    if partial is None:
        result.dag = checker.dag
        result.rig = checker.rig
        result.clips = checker.clips
    else:
        found = [dataclasses.replace(d, path=partial.original_path(d.path)) for d in found]
    seen: set = set()
    diags = []
    for d in result.diagnostics + found:
        key = (d.code, d.line, d.column, d.message)
        if key not in seen:
            seen.add(key)
            diags.append(d)
    diags.sort(key=lambda d: (d.line or 1 << 30, d.column, d.code))
    result.diagnostics = diags
    return result


class _FileMarks:
    """The file's marks, looked up by paths of a salvaged (partial) document."""

    def __init__(self, marks: Any, to_file: Callable[[tuple], tuple]):
        self._marks = marks
        self._to_file = to_file

    def locate(self, path: tuple, *, key: bool = False) -> Any:
        return self._marks.locate(self._to_file(path), key=key)

    def within(self, path: tuple, offset: int) -> Any:
        return self._marks.within(self._to_file(path), offset)


def _rig_invents_channels(rig: Rig) -> bool:
    """True for glTF rigs, whose loader gives every joint translation, rotation and scale
    channels (a node may animate any of them), so most clips leave many of them alone."""
    return (rig.source or "").lower().endswith((".gltf", ".glb"))


def _did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


def _scope_words(scope: D.Scope | None) -> str:
    if scope is None or scope.kind == D.GRAPH:
        return "the top-level graph"
    if scope.kind == D.SUBGRAPH:
        return f"subgraph '{scope.name}'"
    if scope.kind == D.MACHINE:
        return f"machine '{scope.name}'"
    return f"state '{scope.name}'"


class _Checker:
    """One validation run over one document."""

    def __init__(self, read: ReadResult, roots: AssetRoots, load_assets: bool, cache: AssetCache,
                 limits: Limits, partial: Salvage | None = None):
        self.doc: m.GraphDocument = read.document  # type: ignore[assignment]
        self.marks = read.marks
        self.file = read.file
        self.roots = roots
        self.load_assets = load_assets
        self.cache = cache
        self.limits = limits
        self.partial = partial        # what a salvaged document lost (None: the whole document)
        self.diags: list[Diagnostic] = []
        self.dag: nx.MultiDiGraph = D.build_dag(self.doc)
        self.scopes = D.scopes(self.dag)
        # The node attribute dicts, read directly: `dag.nodes` is a view that networkx
        # caches on the graph, a reference cycle that keeps every validated DAG alive
        # until the cyclic collector runs (a large cost over a batch of documents).
        self.nodes: dict[str, dict] = self.dag._node
        self.rig: Rig | None = None
        self.clips: dict[str, Clip] = {}
        self._tracked_by_clip: dict[str, set[str]] = {}   # glTF rigs: channels each clip animates
        self.masks: dict[str, tuple[str, ...]] = {}
        # reference -> Resolved: clips cut from one file name it many times (the benchmark's
        # 14 clips, one glTF), and resolving walks the path with a stat per component
        self._resolved: dict[str, Resolved] = {}

    # -- reporting -------------------------------------------------------------------------
    def report(self, code: str, message: str, path: tuple, *, key: bool = False, hint: str | None = None,
               offset: int | None = None) -> None:
        if offset is not None:
            mark = self.marks.within(path, offset)
        else:
            mark = self.marks.locate(path, key=key)
        self.diags.append(make(code, message, file=self.file, line=mark.line, column=mark.column,
                               path=path, hint=hint))

    # -- a salvaged document ------------------------------------------------------------------
    def dropped(self, path: tuple) -> bool:
        """True when the entry at `path` was dropped for a schema error (a salvaged
        document): a reference to it is not also unknown."""
        return self.partial is not None and self.partial.covers(path)

    def touched(self, prefix: tuple) -> bool:
        """True when an entry at or below `prefix` was dropped, so a verdict on the
        whole of it (unused nodes, reachable states) would judge an incomplete part."""
        return self.partial is not None and self.partial.touched(prefix)

    @property
    def events_complete(self) -> bool:
        """False when a dropped entry could declare or send events (the `events:` list,
        a clip's markers, a node, a subgraph, a machine)."""
        return not any(self.touched((key,)) for key in ("events", "clips", "nodes", "graphs", "machines"))

    def reference_dropped(self, u: D.Unresolved) -> bool:
        if u.what in ("node", "pose-port-value"):
            where = ("nodes", u.name) if not u.scope else ("graphs", u.scope.removeprefix("graphs/"), "nodes", u.name)
            return self.dropped(where) or self.dropped(("parameters", u.name))
        if u.what == "clip":
            return self.dropped(("clips", u.name))
        if u.what == "graph":
            return self.dropped(("graphs", u.name))
        if u.what == "machine":
            return self.dropped(("machines", u.name))
        if u.what == "state":
            return self.dropped(("machines", u.scope.removeprefix("machines/"), "states", u.name))
        return False

    def reads_dropped(self, nid: str, value: Any) -> bool:
        """True when an expression reads a dropped parameter or a dropped node of its graph."""
        if self.partial is None or self.partial.complete:
            return False
        from .expressions import names_read
        scope = self.nodes[nid]["scope"] if nid in self.nodes else ""
        local = ("nodes",) if not scope else ("graphs", scope.removeprefix("graphs/"), "nodes")
        return any(self.dropped(("parameters", n)) or self.dropped(local + (n,)) for n in names_read(value))

    def run(self) -> None:
        self.check_references()
        self.check_parameters()
        self.check_expressions()
        self.check_cycles()
        self.check_includes()
        self.check_unused()
        self.check_blendspaces()
        self.check_machines()
        self.check_assets()

    # -- references --------------------------------------------------------------------------
    def check_references(self) -> None:
        for u in self.dag.graph["unresolved"]:
            if self.reference_dropped(u):
                continue
            scope = self.scopes.get(u.scope)
            where = _scope_words(scope)
            hint = _did_you_mean(u.name, u.candidates)
            if u.what == "node":
                what = "output" if u.port == "output" else f"`{u.port}`"
                self.report("unknown-node", f"{what} names '{u.name}' — no such node in {where}", u.path,
                            hint=hint)
            elif u.what == "clip":
                self.report("unknown-clip", f"clip '{u.name}' is not declared under `clips:`", u.path, hint=hint)
            elif u.what == "graph":
                self.report("unknown-graph", f"subgraph '{u.name}' is not declared under `graphs:`", u.path,
                            hint=hint)
            elif u.what == "machine":
                self.report("unknown-machine", f"machine '{u.name}' is not declared under `machines:`", u.path,
                            hint=hint)
            elif u.what == "state":
                end = u.path[-1]
                text = {"to": "transition to", "from": "transition from", "initial": "initial state"}[end]
                self.report("unknown-state", f"{text} '{u.name}' — no such state in {where}", u.path, hint=hint)
            elif u.what == "pose-port-value":
                port = "output" if u.port == "output" else f"`{u.port}`"
                kind = self.value_kind(u.name)
                self.report("port-type", f"{port} takes a pose (a node of {where}), but '{u.name}' is {kind}",
                            u.path, hint=_did_you_mean(u.name, u.candidates))
            elif u.what == "value-port-node":
                from .expressions import name_offset
                value = self.nodes[u.node]["exprs"].get(u.port) if u.node in self.nodes else None
                self.report("port-type", f"`{u.port}` takes a value (a number, parameter or expression), but "
                            f"'{u.name}' is a node of {where} (a pose)", u.path,
                            hint="read a parameter instead, e.g. a float parameter set by the host",
                            offset=name_offset(value, {u.name}))
            # "expr" (does not parse) is reported by check_expressions

    def value_kind(self, name: str) -> str:
        p = self.doc.parameters.get(name)
        if p is not None:
            return f"a {p.type} parameter"
        if name in D.BUILTINS:
            return "a machine value"
        return "an expression"

    # -- parameters ----------------------------------------------------------------------------
    def check_parameters(self) -> None:
        for name, p in self.doc.parameters.items():
            path = ("parameters", name)
            if p.type == "bool":
                if p.default is not None and not isinstance(p.default, bool):
                    self.diags.append(self._doc_diag("wrong-type", f"`default`: parameter '{name}' is a bool; "
                                                     f"its default must be true or false", path + ("default",)))
                continue
            if isinstance(p.default, bool):
                self.diags.append(self._doc_diag("wrong-type", f"`default`: parameter '{name}' is a {p.type}; "
                                                 "its default must be a number", path + ("default",)))
                continue
            if p.min is not None and p.max is not None and p.min > p.max:
                self.report("empty-range", f"parameter '{name}' has min {p.min:g} > max {p.max:g}", path + ("min",),
                            hint="swap min and max")
                continue
            if p.default is not None:
                if (p.min is not None and p.default < p.min) or (p.max is not None and p.default > p.max):
                    self.report("default-out-of-range",
                                f"parameter '{name}' defaults to {p.default:g}, outside its range "
                                f"[{_fmt(p.min)}, {_fmt(p.max, True)}]", path + ("default",))
            elif (p.min is not None and p.min > 0) or (p.max is not None and p.max < 0):
                self.report("default-out-of-range",
                            f"parameter '{name}' has no default, so it starts at 0, outside its range "
                            f"[{_fmt(p.min)}, {_fmt(p.max, True)}]", path, key=True, hint="give a `default:`")
            if p.type == "int" and p.default is not None and float(p.default) != int(p.default):
                self.diags.append(self._doc_diag("wrong-type", f"`default`: parameter '{name}' is an int; "
                                                 f"got {p.default!r}", path + ("default",)))

    def _doc_diag(self, code: str, message: str, path: tuple, hint: str | None = None) -> Diagnostic:
        mark = self.marks.locate(path)
        return Diagnostic(code, message, Severity.ERROR, self.file, mark.line, mark.column, path, hint)

    # -- expressions ---------------------------------------------------------------------------
    def check_expressions(self) -> None:
        from . import expressions as X
        check = X.checker(X.environment(self.doc.parameters), self.limits).check_value
        for nid, port, value, want, path in D.iter_value_inputs(self.dag):
            if self.reads_dropped(nid, value):
                continue
            node_names = self.local_node_names(nid)
            for code, message, offset, hint in check(value, want, node_names):
                if code == "unknown-name" and message is None:
                    continue       # a node named where a value goes: reported as port-type
                self.diags.append(self._expr_diag(code, message, path, offset, hint))
            names = X.names_read(value)
            machine_only = sorted(n for n in names if n in D.BUILTINS and n not in self.doc.parameters)
            if machine_only:
                self.check_machine_context(nid, machine_only, path, value)
        # `set:` targets must be parameters; constant values must lie in their range
        for mname, machine in self.doc.machines.items():
            for sname, st in machine.states.items():
                for prefix, action in (("on_enter", st.on_enter), ("on_exit", st.on_exit)):
                    if action is None:
                        continue
                    self.check_actions(action, ("machines", mname, "states", sname, prefix))

    def _expr_diag(self, code: str, message: str, path: tuple, offset: int | None, hint: str | None) -> Diagnostic:
        mark = self.marks.within(path, offset) if offset is not None else self.marks.locate(path)
        return Diagnostic(code, message, Severity.ERROR, self.file, mark.line, mark.column, path, hint)

    def local_node_names(self, nid: str) -> frozenset[str]:
        """Names of the nodes of `nid`'s graph scope (empty for machines and states)."""
        attrs = self.nodes.get(nid)
        sid = attrs["scope"] if attrs is not None else None
        cache = self.__dict__.setdefault("_local_names", {})
        if sid not in cache:
            scope = self.scopes.get(sid)
            cache[sid] = frozenset() if scope is None or scope.kind not in (D.GRAPH, D.SUBGRAPH) else \
                frozenset(self.nodes[n]["name"] for n in scope.nodes)
        return cache[sid]

    def check_machine_context(self, nid: str, names: list[str], path: tuple, value: Any) -> None:
        scope_id = self.nodes[nid]["scope"] if nid in self.nodes else ""
        scope = self.scopes[scope_id]
        if scope.kind in (D.MACHINE, D.STATE):
            return
        outside = D.used_outside_machines(self.dag, scope_id)
        if not outside:
            return
        from .expressions import name_offset
        what = " and ".join(f"`{n}`" for n in names)
        offset = name_offset(value, set(names))
        if scope.kind == D.GRAPH:
            self.report("machine-context", f"{what} exists only inside a machine state, but this node is in "
                        "the top-level graph", path, offset=offset,
                        hint="move the node into a state's subgraph, or use a parameter")
        else:
            self.report("machine-context", f"{what} exists only inside a machine state, but subgraph "
                        f"'{scope.name}' is also used outside any machine", path, offset=offset,
                        hint="use the subgraph only from states, or use a parameter")

    def check_actions(self, action: m.ActionSpec, path: tuple) -> None:
        params = self.doc.parameters
        for name, value in action.set.items():
            vpath = path + ("set", name)
            p = params.get(name)
            if p is None and self.dropped(("parameters", name)):
                continue
            if p is None:
                self.report("unknown-parameter", f"`set:` names '{name}' — no such parameter", vpath, key=True,
                            hint=_did_you_mean(name, params))
                continue
            if isinstance(value, (int, float)) and not isinstance(value, bool) and p.type != "bool":
                if (p.min is not None and value < p.min) or (p.max is not None and value > p.max):
                    self.report("set-out-of-range", f"sets '{name}' to {value:g}, outside its range "
                                f"[{_fmt(p.min)}, {_fmt(p.max, True)}]", vpath)
        for i, event in enumerate(action.send):
            if event not in self.known_events() and self.events_complete:
                self.report("unknown-event", f"`send:` names event '{event}', which is not declared, built in or a "
                            "clip marker/event", path + ("send", i), hint=_did_you_mean(event, self.known_events()))

    # -- dataflow --------------------------------------------------------------------------------
    def check_cycles(self) -> None:
        for sid, scope in self.scopes.items():
            if scope.kind not in (D.GRAPH, D.SUBGRAPH):
                continue
            for cycle in D.dataflow_cycles(self.dag, sid):
                # point at the loop's first reference in the file: a node's input naming the
                # node before it; the message lists the loop in dataflow order from there
                n = len(cycle)
                edges = [(cycle[i], cycle[(i + 1) % n]) for i in range(n)]
                located = [(self.marks.locate(p), i, p) for i, (u, v) in enumerate(edges)
                           if (p := self.edge_path(u, v)) is not None]
                _mark, start, path = min(located)
                names = [self.nodes[cycle[(start + k) % n]]["name"] for k in range(n)]
                loop = " → ".join(names + [names[0]])
                self.report("dataflow-cycle", f"dataflow cycle in {_scope_words(scope)}: {loop}", path, hint="a node may not depend on its own output")

    def edge_path(self, u: str, v: str) -> tuple | None:
        data = self.dag.get_edge_data(u, v) or {}
        paths = [d["path"] for d in data.values() if d["kind"] == D.DATA]
        return min(paths, key=lambda p: self.marks.locate(p)) if paths else None

    def check_includes(self) -> None:
        includes: nx.DiGraph = self.dag.graph["includes"]
        reached = {s: i for i, s in enumerate(nx.dfs_preorder_nodes(includes, ""))}
        order = {s: i for i, s in enumerate(self.scopes)}
        for comp in nx.strongly_connected_components(includes):
            if len(comp) == 1 and not includes.has_edge(next(iter(comp)), next(iter(comp))):
                continue
            # enter the loop where the document first reaches it; it closes at the use
            # that leads back there
            entry = min(comp, key=lambda s: (reached.get(s, 1 << 30), order.get(s, 0)))
            cycle = [u for u, _v in nx.find_cycle(includes.subgraph(comp), source=entry)]
            named = [s for s in cycle if self.scopes[s].kind in (D.SUBGRAPH, D.MACHINE)]
            words = [_scope_words(self.scopes[s]) for s in named]
            edge = includes.get_edge_data(cycle[-1], entry) or {}
            loop = " → ".join(words + [words[0]])
            via = "" if len(named) == 1 else " through " + ", ".join(words[1:])
            self.report("recursive-include", f"{words[0]} includes itself{via}: {loop}",
                        edge.get("path", self.scopes[entry].path),
                        hint="a subgraph or machine may not use itself, directly or through nesting")

    def check_unused(self) -> None:
        broken = {u.scope for u in self.dag.graph["unresolved"] if u.what in ("node", "pose-port-value")}
        for sid, scope in self.scopes.items():
            if scope.kind not in (D.GRAPH, D.SUBGRAPH) or scope.output is None or sid in broken:
                continue   # with a dangling input, "unused" would only repeat that error
            if self.touched(("nodes",) if not sid else ("graphs", scope.name)):
                continue   # a dropped node's inputs would look unused
            needed = D.dependencies(self.dag, scope.output) | {scope.output}
            for n in scope.nodes:
                if n not in needed:
                    name = self.nodes[n]["name"]
                    self.report("unused-node", f"node '{name}' of {_scope_words(scope)} does not reach its output",
                                self.nodes[n]["path"], key=True)

    def check_blendspaces(self) -> None:
        for nid, a in self.nodes.items():
            if a["kind"] != "node" or a["type"] != "blendspace":
                continue
            spec: m.BlendspaceNode = a["spec"]
            axes = 1 + (spec.y is not None) + (spec.z is not None)
            if spec.z is not None and spec.y is None:
                self.report("blendspace-arity", "a blendspace with `z` needs `y` too", a["path"] + ("z",), key=True)
                continue
            seen: dict[tuple, int] = {}
            for i, sample in enumerate(spec.samples):
                at = tuple(sample.at)
                if len(at) != axes:
                    axis_words = ["x", "x, y", "x, y, z"][axes - 1]
                    self.report("blendspace-arity",
                                f"sample {i} is at {list(at)} ({len(at)} coordinate{'s' if len(at) > 1 else ''}) "
                                f"but the blendspace has {axes} ax{'es' if axes > 1 else 'is'} ({axis_words})",
                                a["path"] + ("samples", i, "at"))
                    continue
                if at in seen:
                    self.report("blendspace-duplicate", f"samples {seen[at]} and {i} are both at {list(at)}",
                                a["path"] + ("samples", i, "at"))
                else:
                    seen[at] = i
            if len(seen) == len(spec.samples) and len(seen) > 1:
                # Arity and duplicates are fine: ask the runtime's builder whether the
                # samples make a blendspace (collinear 2D samples, 3D grids with holes).
                from graphrt.runtime.blendspace import Blendspace
                for d in Blendspace.check([list(at) for at in seen]):
                    self.report(d.code, d.message, a["path"] + ("samples",), key=True)

    # -- machines ----------------------------------------------------------------------------------
    def known_events(self) -> set[str]:
        cached = getattr(self, "_known_events", None)
        if cached is not None:
            return cached
        known = set(BUILTIN_EVENTS) | set(self.doc.events)
        for c in self.doc.clips.values():
            known |= set(c.markers) | set(c.events)
        for _nid, a in self.nodes.items():
            known |= a["sends"]
        self._known_events = known
        return known

    def sent_by_actions(self) -> set[str]:
        out: set[str] = set()
        for machine in self.doc.machines.values():
            for st in machine.states.values():
                for action in (st.on_enter, st.on_exit):
                    if action is not None:
                        out |= set(action.send)
        return out

    def check_machines(self) -> None:
        known = self.known_events()
        anywhere = set(self.doc.events) | set(HOST_EVENTS) | self.sent_by_actions()
        handled: set[str] = set()
        events_complete = self.events_complete
        for mname, machine in self.doc.machines.items():
            sid = D.machine_scope_id(mname)
            mpath = ("machines", mname)
            states = machine.states
            sends = {s: self.nodes[f"{sid}/states/{s}/body"]["sends"] for s in states}
            all_sends = set().union(*sends.values()) if sends else set()
            # events and what each transition waits for
            live: list[bool] = []
            for i, tr in enumerate(machine.transitions):
                tpath = mpath + ("transitions", i)
                if tr.on is None:
                    live.append(True)
                    continue
                handled.add(tr.on)
                if not events_complete:
                    live.append(True)       # what is sent is not fully known: no verdict
                    continue
                if tr.on not in known:
                    self.report("unknown-event", f"`on: {tr.on}` — no such event: it is not declared under "
                                "`events:`, built in (END, NEAR_GROUND, HIT_WALL) or a clip marker/event",
                                tpath + ("on",), hint=_did_you_mean(tr.on, known) or "declare it under `events:`")
                    live.append(True)       # reported; do not also call the state a dead end
                    continue
                if tr.from_ == "*":
                    ok = tr.on in anywhere or tr.on in all_sends
                    where = f"any state of machine '{mname}'"
                elif tr.from_ in states:
                    ok = tr.on in anywhere or tr.on in sends[tr.from_]
                    where = f"state '{tr.from_}'"
                else:
                    live.append(True)
                    continue
                if not ok:
                    self.report("event-never-sent", f"the transition waits for {tr.on}, which {where} never sends",
                                tpath + ("on",), hint=self.never_sent_hint(tr, states))
                live.append(ok)
            if self.touched(mpath):
                continue        # a state or transition was dropped: no verdict on the rest
            self.check_reachability(mname, machine, mpath)
            if events_complete:
                self.check_ways_out(mname, machine, mpath, live, sends)
        if events_complete:
            self.check_unhandled(handled)
        self.check_mover_events()

    def check_mover_events(self) -> None:
        """NEAR_GROUND and HIT_WALL come from the mover (or the host's own physics), and
        `launch:` sets the mover's vertical speed: without a `mover:` (HIT_WALL: without
        walls) a transition waiting for them never fires and a launch does nothing, so
        the machine stays where it is (the lecture's converted jump hangs in `float`).
        A warning, not an error: a host that sends the event itself declares it under
        `events:`, which silences the warning for that event."""
        if self.touched(("mover",)):
            return
        mover = self.doc.mover
        from_host = set(self.doc.events) | self.sent_by_actions()
        missing = {"NEAR_GROUND": mover is None, "HIT_WALL": mover is None or not mover.walls}
        for mname, machine in self.doc.machines.items():
            mpath = ("machines", mname)
            for i, tr in enumerate(machine.transitions):
                if tr.on in missing and missing[tr.on] and tr.on not in from_host:
                    why = "has no `mover:`" if mover is None else "has a `mover:` without `walls:`"
                    fix = "add a `mover:` block as docs/mover.md shows" if mover is None else \
                        "add `walls:` to the mover"
                    self.report("needs-mover", f"the transition waits for {tr.on}, which only the mover or "
                                f"the host sends, but the document {why}", mpath + ("transitions", i, "on"),
                                hint=f"{fix}, or list {tr.on} under `events:` if the host sends it")
            if mover is not None:
                continue
            for sname, st in machine.states.items():
                for prefix, action in (("on_enter", st.on_enter), ("on_exit", st.on_exit)):
                    if action is not None and action.launch is not None:
                        self.report("needs-mover", f"state '{sname}' launches, but the document has no "
                                    "`mover:`, and `launch:` sets the mover's upward speed: it does nothing",
                                    mpath + ("states", sname, prefix, "launch"), key=True,
                                    hint="add a `mover:` block as docs/mover.md shows, or remove the launch")

    def never_sent_hint(self, tr: m.TransitionSpec, states: dict[str, m.StateSpec]) -> str | None:
        st = states.get(tr.from_)
        if tr.on == "END" and st is not None:
            if st.clip is not None and st.end != "event":
                return f"its clip plays with end: {st.end}; give the state `end: event`"
            if st.clip is not None and st.event != "END":
                return f"its player sends '{st.event}' at the end, not END"
            if st.machine is not None:
                return f"nested machine '{st.machine}' has no `final: true` state"
        return "declare it under `events:` if the host sends it"

    def check_reachability(self, mname: str, machine: m.MachineSpec, mpath: tuple) -> None:
        if machine.initial not in machine.states:
            return
        succ: dict[str, set[str]] = {s: set() for s in machine.states}
        global_targets = set()
        for tr in machine.transitions:
            if tr.to not in machine.states:
                continue
            if tr.from_ == "*":
                global_targets.add(tr.to)
            elif tr.from_ in succ:
                succ[tr.from_].add(tr.to)
        seen = {machine.initial} | global_targets
        stack = list(seen)
        while stack:
            s = stack.pop()
            for t in succ[s]:
                if t not in seen:
                    seen.add(t)
                    stack.append(t)
        for s in machine.states:
            if s not in seen:
                self.report("unreachable-state", f"state '{s}' of machine '{mname}' cannot be reached from "
                            f"its initial state '{machine.initial}'", mpath + ("states", s), key=True,
                            hint="add a transition to it, or remove it")

    def check_ways_out(self, mname: str, machine: m.MachineSpec, mpath: tuple, live: list[bool],
                       sends: dict[str, frozenset[str]]) -> None:
        by_source: dict[str, list[tuple[int, m.TransitionSpec]]] = {}
        for i, tr in enumerate(machine.transitions):
            by_source.setdefault(tr.from_, []).append((i, tr))
        global_targets = [tr.to for i, tr in by_source.get("*", ()) if live[i]]
        for s, st in machine.states.items():
            if st.final:
                continue
            local = by_source.get(s, [])
            out = any(live[i] for i, _ in local) or any(t != s for t in global_targets)
            if out:
                continue
            if local:
                waits = ", ".join(sorted({tr.on for _, tr in local if tr.on}))
                message = (f"state '{s}' of machine '{mname}' has no way out: its transitions wait for "
                           f"{waits}, which it never sends")
            else:
                message = f"state '{s}' of machine '{mname}' has no way out and is not `final`"
            self.report("dead-end-state", message, mpath + ("states", s), key=True,
                        hint="add a transition from it or a global one, or mark it `final: true`")

    def check_unhandled(self, handled: set[str]) -> None:
        if not self.doc.machines:
            return
        for i, event in enumerate(self.doc.events):
            if event not in handled:
                self.report("event-unhandled", f"event '{event}' is declared but no transition has `on: {event}`",
                            ("events", i), hint="add a transition on it, or drop it from `events:`")
        for mname, machine in self.doc.machines.items():
            for sname, st in machine.states.items():
                for prefix, action in (("on_enter", st.on_enter), ("on_exit", st.on_exit)):
                    if action is None:
                        continue
                    for i, event in enumerate(action.send):
                        if event not in handled and event in self.known_events():
                            self.report("event-unhandled", f"state '{sname}' sends '{event}' but no transition "
                                        f"has `on: {event}`", ("machines", mname, "states", sname, prefix, "send", i))

    # -- assets ---------------------------------------------------------------------------------
    def check_assets(self) -> None:
        self.masks = {k: tuple(v) for k, v in self.doc.masks.items()}
        self.rig = self.load_rig()
        if self.rig is not None:
            self.masks = {**{k: tuple(v) for k, v in self.rig.masks.items()}, **self.masks}
        self.load_clips()
        self.check_gltf_gaps()
        if self.rig is not None:
            self.check_masks()
            self.check_pose_values()

    def resolve(self, reference: str, path: tuple) -> Path | None:
        r = self._resolved.get(reference)
        if r is None:
            r = self._resolved[reference] = resolve_reference(reference, self.roots)
        if r.problem is not None:
            code, message, hint = r.problem
            self.report(code, message, path, hint=hint)
            return None
        return r.path

    def load_rig(self) -> Rig | None:
        spec = self.doc.rig
        if spec is None and self.dropped(("rig",)):
            return None           # reported by the schema check; no rig to load
        if spec is None:
            return self.rig_from_clips()
        if isinstance(spec, m.RigSpec):
            return self.inline_rig(spec)
        if isinstance(spec, str):
            source, options, path, masks, mirror = spec, {}, ("rig",), {}, None
        else:
            source, path, masks, mirror = spec.source, ("rig", "source"), spec.masks, spec.mirror
            options = {k: v for k, v in (("scale", spec.scale), ("quaternions", spec.quaternions)) if v is not None}
        resolved = self.resolve(source, path)
        if resolved is None or not self.load_assets:
            return None
        rig = self.load_cached(("rig", resolved, freeze(options)), resolved, path,
                               lambda: _formats().load_rig(resolved, **options))
        if rig is None:
            return None
        if masks or mirror is not None:
            rig = self.adjust_file_rig(rig, masks, mirror)
        return rig

    def rig_from_clips(self) -> Rig | None:
        """No `rig:` — the layout comes from the first clip file that holds a skeleton
        (BVH, glTF); an `.anim`-only document needs a rig."""
        for name, c in self.doc.clips.items():
            if Path(c.source).suffix.lower() in (".bvh", ".gltf", ".glb"):
                path = ("clips", name, "source")
                resolved = self.resolve(c.source, path)
                if resolved is None or not self.load_assets:
                    return None
                options = {k: v for k, v in (("scale", c.scale), ("quaternions", c.quaternions)) if v is not None}
                return self.load_cached(("rig", resolved, freeze(options)), resolved, path,
                                        lambda: _formats().load_rig(resolved, **options))
        needs = bool(self.doc.clips) or any(
            a["kind"] == "node" and a["type"] == "pose" for _n, a in self.nodes.items())
        if needs:
            self.report("no-rig", "the document names no rig, and no clip file (BVH, glTF) can give one", (),
                        hint="add `rig: path/to/rig.skel` (or .bvh, .gltf, or an inline rig mapping)")
        return None

    def adjust_file_rig(self, rig: Rig, masks: dict, mirror: m.MirrorSpec | None) -> Rig:
        changes: dict[str, Any] = {}
        if masks:
            changes["masks"] = {**rig.masks, **{k: tuple(v) for k, v in masks.items()}}
        if mirror is not None:
            if mirror.mode is not None:
                changes["mirror_mode"] = type(rig.mirror_mode)(mirror.mode)
            changes["mirror_plane"] = mirror.plane
        rig = dataclasses.replace(rig, **changes)
        if mirror is not None and (mirror.pairs or mirror.signs or "plane" in mirror.model_fields_set):
            try:
                from ..mirror import with_mirror_tables
                rig = with_mirror_tables(rig, dict(mirror.pairs), signs={k: float(v) for k, v in mirror.signs.items()})
            except ImportError:  # pragma: no cover
                pass
        return rig

    def inline_rig(self, spec: m.RigSpec) -> Rig | None:
        from .inline_rig import build_inline_rig
        rig, problems = build_inline_rig(spec, self.doc.name or (Path(self.file).stem if self.file else "rig"))
        for code, message, suffix in problems:
            self.report(code, message, ("rig",) + suffix)
        return rig

    def load_cached(self, key: tuple, resolved: Path, path: tuple, load, *, channel_fallback=None) -> Any:
        """The loaded asset, or None after reporting why it could not be loaded.
        `channel_fallback` handles a loader's ``clip-channel`` refusal (a clip naming
        channels the rig lacks), which is a channel problem, not an unreadable file."""
        try:
            full_key = key + self.cache.file_key(resolved)
            return self.cache.get(full_key, load)
        except FormatError as exc:
            if channel_fallback is not None and exc.errors and all(d.code == "clip-channel" for d in exc.errors):
                channel_fallback()
                return None
            inner = exc.errors[0] if exc.errors else None
            if inner is not None and inner.code == "format-unsupported":
                self.report_wrong_kind(resolved, path)
                return None
            where = ""
            if inner is not None and inner.line:
                where = f" (line {inner.line}:{inner.column or 1})"
            detail = f"{inner.code}: {inner.message}" if inner is not None else str(exc)
            self.report("asset-unreadable", f"cannot read '{resolved.name}'{where}: {detail}", path,
                        hint=inner.hint if inner is not None else None)
        except OSError as exc:
            self.report("asset-unreadable", f"cannot read '{resolved.name}': {exc.strerror or exc}", path)
        except Exception as exc:  # a loader bug must not become a traceback for the user
            self.report("asset-unreadable", f"cannot read '{resolved.name}': {type(exc).__name__}: {exc}", path)
        return None

    def report_wrong_kind(self, resolved: Path, path: tuple) -> None:
        """A rig or clip key names a file of the other kind (`rig: walk.anim`, a `.skel`
        under `clips:`): say it in the document's words, not the loader's Python ones."""
        suffix = resolved.suffix.lower()
        kind = {".anim": "a clip file", ".skel": "a rig file", ".skin": "a skin file (a mesh's joint weights, "
                "which graph documents do not use)"}.get(suffix, f"a {suffix} file")
        if path[0] == "rig":
            message = f"`rig:` names '{resolved.name}', {kind}; a rig comes from a .skel, .bvh, .gltf or .glb file"
            hint = (f"list {resolved.name} under `clips:` and name the rig it was made for under `rig:`"
                    if suffix == ".anim" else "name a .skel, .bvh, .gltf or .glb file")
        else:
            message = (f"clip '{path[1]}' names '{resolved.name}', {kind}; clips come from .anim, .bvh, .gltf "
                       "or .glb files")
            hint = f"name {resolved.name} under `rig:`" if suffix == ".skel" else "name a clip file"
        self.report("asset-unreadable", message, path, hint=hint)

    def load_clips(self) -> None:
        rig = self.rig
        rig_names = set(rig.float_names) | set(rig.quat_names) if rig is not None else set()
        for name, c in self.doc.clips.items():
            path = ("clips", name, "source")
            resolved = self.resolve(c.source, path)
            if resolved is None or not self.load_assets:
                continue
            if rig is None and resolved.suffix.lower() == ".anim" and (
                    self.doc.rig is not None or self.dropped(("rig",))):
                continue      # the rig failed: an .anim clip cannot be read meaningfully without it
            options = {k: v for k, v in (("scale", c.scale), ("quaternions", c.quaternions)) if v is not None}
            animation = c.animation
            # the rig's structure, not its identity: an inline rig (or a file rig the document
            # adjusts) is a new object on every load, and an unchanged one should find its clips
            key = ("clip", resolved, freeze(options), animation, rig_fingerprint(rig) if rig is not None else None)
            def unbound(resolved=resolved, animation=animation, options=options, name=name):
                # the loader refused to bind: read the clip in its own layout to say what differs
                opts = dict(options)
                if rig is not None and "quaternions" not in opts and resolved.suffix.lower() == ".bvh":
                    opts["quaternions"] = bool(rig.quats)
                raw = self.load_cached(("clip", resolved, freeze(opts), animation, None), resolved, path,
                                       lambda: _formats().load_clip(resolved, rig=None, animation=animation, **opts))
                if raw is not None and rig is not None:
                    self.check_clip_channels(name, raw, rig, rig_names)

            clip = self.load_cached(key, resolved, path,
                                    lambda: _formats().load_clip(resolved, rig=rig, animation=animation, **options),
                                    channel_fallback=unbound)
            if clip is None:
                continue
            self.clips[name] = clip
            if c.range is not None:
                a, b = c.range
                lo, hi = clip.start, clip.end
                if not a < b or a < lo - 1e-9 or b > hi + 1e-9:
                    self.report("clip-range", f"range [{a:g}, {b:g}] is not inside clip '{name}' "
                                f"[{lo:g}, {hi:g}] (or is empty)", ("clips", name, "range"))
                else:
                    self.check_clip_times(name, c, b - a, cut_start=a)
            else:
                self.check_clip_times(name, c, clip.end - clip.start)
            if rig is not None:
                self.check_clip_channels(name, clip, rig, rig_names)

    def check_clip_times(self, name: str, c: m.ClipSpec, duration: float, cut_start: float | None = None) -> None:
        """Marker, clip-event and sync-offset times lie in 0 … duration: they are seconds
        from the start of the clip as played (for a cut, from `range[0]`). A time outside
        would be wrapped by a looping player and never reached by one that stops, so one
        document would behave differently by end mode."""
        times = [(f"marker '{k}'", ("clips", name, "markers", k, i), t)
                 for k, ts in c.markers.items() for i, t in enumerate(ts)]
        times += [(f"clip event '{k}'", ("clips", name, "events", k, i), t)
                  for k, ts in c.events.items() for i, t in enumerate(ts)]
        if c.sync is not None:
            times.append(("the sync offset", ("clips", name, "sync", "offset"), c.sync.offset))
        what = "cut" if cut_start is not None else "clip"
        for label, path, t in times:
            if -1e-9 <= t <= duration + 1e-9:
                continue
            if cut_start is None:
                hint = "times count from the clip's start; `graphrt inspect FILE` shows its range"
            elif cut_start <= t <= cut_start + duration + 1e-9:       # written in source time?
                hint = f"times of a cut count from its start: source time {t:g} s is {t - cut_start:g} s here"
            else:
                hint = f"times of a cut count from its start: source time {cut_start:g} s is 0 s here"
            self.report("time-outside-clip", f"{label} at {t:g} s is outside {what} '{name}', which runs "
                        f"0 … {duration:g} s", path, hint=hint)

    def check_clip_channels(self, name: str, clip: Clip, rig: Rig, rig_names: set[str]) -> None:
        tracked = [t.name for t in clip.float_tracks] + [t.name for t in clip.quat_tracks]
        unknown = [n for n in tracked if n not in rig_names and n not in MOVER_CHANNELS]
        path = ("clips", name, "source")
        if unknown:
            shown = ", ".join(unknown[:6]) + (f", … ({len(unknown)} in all)" if len(unknown) > 6 else "")
            self.report("clip-unknown-channel", f"clip '{name}' animates channels rig '{rig.name}' lacks: {shown}",
                        path, hint=_did_you_mean(unknown[0], rig_names) or "is this clip made for this rig?")
        have = set(tracked)
        if len(unknown) == len(tracked):
            return
        if _rig_invents_channels(rig):
            # A glTF rig gives every joint translation and scale floats whether or not anything
            # animates them: warn only about channels another clip of the document animates
            # (there a blend would mix animation with the rest pose) — see check_gltf_gaps.
            self._tracked_by_clip[name] = have
            return
        missing = [n for n in list(rig.float_names) + list(rig.quat_names) if n not in have]
        if missing:
            self.report_missing_channels(name, missing)

    def report_missing_channels(self, name: str, missing: list[str]) -> None:
        shown = ", ".join(missing[:6]) + (f", … ({len(missing)} in all)" if len(missing) > 6 else "")
        self.report("clip-missing-channel", f"clip '{name}' has no track for {shown} (they keep the rest pose)",
                    ("clips", name, "source"))

    def check_gltf_gaps(self) -> None:
        """For glTF rigs: channels a clip lacks that another clip of the document animates."""
        rig = self.rig
        animated = set().union(*self._tracked_by_clip.values()) if self._tracked_by_clip else set()
        order = list(rig.float_names) + list(rig.quat_names) if rig is not None else []
        for name, have in self._tracked_by_clip.items():
            missing = [n for n in order if n in animated and n not in have]
            if missing:
                self.report_missing_channels(name, missing)

    def check_masks(self) -> None:
        """Named masks and combine parts' masks against the rig (glob rules:
        `graphrt.masks`): unknown names, and globs that select nothing."""
        rig = self.rig
        assert rig is not None
        for mname, globs in self.doc.masks.items():
            self.check_globs(rig, list(globs), ("masks", mname), f"mask '{mname}': ")
        for mname, globs in rig.masks.items():
            if mname not in self.doc.masks and isinstance(self.doc.rig, (m.RigSpec, m.RigFileSpec)):
                self.check_globs(rig, list(globs), ("rig", "masks", mname), f"mask '{mname}': ")
        for nid, a in self.nodes.items():
            if a["kind"] != "node" or a["type"] != "combine":
                continue
            for i, part in enumerate(a["spec"].parts):
                ppath = a["path"] + ("parts", i, "mask")
                if isinstance(part.mask, str):
                    if part.mask not in self.masks and not self.dropped(("masks", part.mask)):
                        self.report("unknown-mask", f"mask '{part.mask}' is not a mask of rig '{rig.name}' or of the "
                                    "document's `masks:`", ppath,
                                    hint=_did_you_mean(part.mask, self.masks) or "or give a list of globs, e.g. ['spine*']")
                    continue
                self.check_globs(rig, list(part.mask), ppath, "")

    def check_globs(self, rig: Rig, globs: list[str], path: tuple, prefix: str) -> None:
        unmatched, empty = _glob_problems(rig, tuple(globs))
        if not unmatched and not empty:
            return
        names = list(rig.joint_names) + list(rig.float_names)
        for k, glob in enumerate(globs):
            if glob in unmatched:
                self.report("mask-empty", f"{prefix}'{glob}' matches no joint or channel of rig '{rig.name}'",
                            path + (k,), hint=_glob_hint(glob, names))
        if not unmatched and empty:
            self.report("mask-empty", f"{prefix}{globs} selects no channel of rig '{rig.name}'", path)

    def check_pose_values(self) -> None:
        rig = self.rig
        assert rig is not None
        floats = set(rig.float_names)
        for nid, a in self.nodes.items():
            if a["kind"] == "node" and a["type"] == "pose" and a["spec"].values:
                for ch in a["spec"].values:
                    if ch not in floats and ch not in MOVER_CHANNELS:
                        self.report("unknown-channel", f"`values:` names '{ch}', which is not a float channel of rig "
                                    f"'{rig.name}'", a["path"] + ("values", ch), key=True,
                                    hint=_did_you_mean(ch, floats))


def _glob_problems(rig: Rig, globs: tuple[str, ...]) -> tuple[frozenset[str], bool]:
    """(globs that match nothing, whether the whole list selects nothing) on `rig`,
    cached on the rig (rules: `graphrt.masks`)."""
    cache = rig.__dict__.get("_validate_globs")
    if cache is None:
        cache = {}
        object.__setattr__(rig, "_validate_globs", cache)   # a frozen dataclass: cache beside its fields
    found = cache.get(globs)
    if found is None:
        from ..masks import check_mask, unmatched_patterns
        unmatched = frozenset(unmatched_patterns(rig, list(globs)))
        found = cache[globs] = (unmatched, bool(check_mask(rig, list(globs))))
    return found


def _glob_hint(glob: str, names: list[str]) -> str | None:
    stem = glob.lstrip("!").removesuffix("/**").replace("*", "").replace("?", "")
    return _did_you_mean(stem, names) if stem else None


def _fmt(v: float | None, upper: bool = False) -> str:
    if v is None:
        return "∞" if upper else "-∞"
    return f"{v:g}"


def _formats():
    from .. import formats
    return formats
