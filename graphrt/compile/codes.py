"""The catalogue of validation codes, as data.

Every diagnostic the validator emits carries one of the codes below; the code, its
severity and its meaning are stable (tools match on them, CI logs quote them). The
document reader's own codes (syntax, schema, limits: `graphrt.document.codes`) are
merged in by `all_codes()`, which is what `graphrt validate --list-codes` prints and
what docs/validation.md lists.

`make(code, message, ...)` builds a `Diagnostic` whose severity comes from here, so a
code's severity is decided in exactly one place.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from ..diagnostics import Diagnostic, Severity

ERROR = Severity.ERROR
WARNING = Severity.WARNING


@dataclass(frozen=True)
class CodeInfo:
    """One stable code: what it means, a snippet that triggers it and how to fix it."""

    code: str
    severity: Severity
    summary: str
    example: str = ""
    fix: str = ""
    origin: str = "validate"     # "validate" (this package) or "document" (the reader)

    def to_dict(self) -> dict:
        return {"code": self.code, "severity": self.severity.value, "summary": self.summary,
                "example": self.example, "fix": self.fix, "origin": self.origin}


def _c(code: str, severity: Severity, summary: str, example: str, fix: str) -> CodeInfo:
    return CodeInfo(code, severity, summary, example, fix)


SEMANTIC_CODES: dict[str, CodeInfo] = {c.code: c for c in (
    # -- references ---------------------------------------------------------------------
    _c("unknown-node", ERROR, "a pose input or `output` names no node of its graph",
       "gait: {type: dissolve, a: wlak_p, b: run_p, t: 0.5}",
       "name a node of the same graph (subgraphs see only their own nodes)"),
    _c("unknown-clip", ERROR, "a player, pose node or state names no clip under `clips:`",
       "walk_p: {type: clip, clip: wlak}", "declare the clip under `clips:` or fix the name"),
    _c("unknown-graph", ERROR, "a `graph` node or state names no subgraph under `graphs:`",
       "loco: {type: graph, graph: locomotoin}", "fix the name or add the subgraph"),
    _c("unknown-machine", ERROR, "a `state_machine` node or state names no machine under `machines:`",
       "main: {type: state_machine, machine: jmup}", "fix the name or add the machine"),
    _c("unknown-state", ERROR, "`initial` or a transition's `from`/`to` names no state of its machine",
       "- {from: stand, on: JUMP_PRESS, to: crouhc}", "name a state of the same machine"),
    _c("unknown-parameter", ERROR, "a `set:` action names no parameter (expressions report `unknown-name`)",
       "on_enter: {set: {landng: true}}", "declare the parameter under `parameters:` or fix the name"),
    _c("unknown-event", ERROR,
       "`on:` or `send:` names an event that is not declared, built in (END, NEAR_GROUND, "
       "HIT_WALL) or a clip marker/event name",
       "- {from: stand, on: JUMP_PRES, to: crouch}", "add it to `events:` or fix the name"),
    _c("unknown-mask", ERROR, "a combine part names a mask the rig does not define",
       "parts: [{input: aim, mask: upper_bdy}]", "use a mask of the rig, or a list of globs"),
    _c("unknown-channel", ERROR, "a `pose` node's `values:` names a channel the rig lacks",
       "values: {hips.rq: 0.3}", "use a channel name of the rig (JOINT.tx|ty|tz|rx|ry|rz|sx|sy|sz)"),
    _c("unknown-joint", ERROR, "an inline rig names a joint it does not have (a parent, a float's joint)",
       "rig: {joints: {hips: {}, spine: {parent: hisp}}}", "declare the joint, parents before children"),
    # -- dataflow -------------------------------------------------------------------------
    _c("dataflow-cycle", ERROR, "nodes feed each other in a loop (the message names the loop)",
       "a: {type: mirror, input: b}\nb: {type: mirror, input: a}",
       "break the loop: a node may not depend on its own output"),
    _c("port-type", ERROR, "a pose port is fed by a value (parameter, expression) or a value port by a pose node",
       "gait: {type: dissolve, a: walk_p, b: run_p, t: walk_p}",
       "pose ports (a, b, input, inputs, …) take node names; t, f, s, x, … take expressions"),
    _c("recursive-include", ERROR, "a subgraph or machine includes itself, directly or through nesting",
       "graphs: {loco: {nodes: {inner: {type: graph, graph: loco}}, output: inner}}",
       "a subgraph or machine may not use itself"),
    _c("blendspace-arity", ERROR,
       "a blendspace sample's `at` has a different number of coordinates than the space "
       "has axes (x; x, y; x, y, z)",
       "samples: [{at: [0.0], input: idle}, {at: [1.0, 0.0], input: walk}]",
       "give every sample one coordinate per axis"),
    _c("blendspace-duplicate", ERROR, "two blendspace samples sit at the same point",
       "samples: [{at: [1.0], input: walk}, {at: [1.0], input: jog}]", "move one of the samples"),
    _c("blendspace-degenerate", ERROR,
       "blendspace samples span fewer dimensions than its axes: 2D samples on one line, a flat 3D grid",
       "samples: [{at: [0, 0], input: a}, {at: [1, 1], input: b}, {at: [2, 2], input: c}]",
       "spread the samples over every axis, or drop an axis"),
    _c("blendspace-grid-holes", ERROR,
       "3D blendspace samples do not fill a full grid (3D spaces are blended on grids only)",
       "samples at [0,0,0] [1,0,0] [0,1,0] [0,0,1] (corners of a cube missing)",
       "give a sample at every grid point"),
    _c("machine-context", ERROR, "`time_in_state` or `phase` is used where no machine state is current",
       "gait: {type: dissolve, a: x, b: y, t: phase}   # top-level node",
       "use them in transitions, state bodies or subgraphs used only by states"),
    _c("unused-node", WARNING, "a node feeds nothing that reaches its graph's output",
       "spare: {type: clip, clip: walk}   # never used", "remove it or connect it"),
    # -- machines -------------------------------------------------------------------------
    _c("unreachable-state", WARNING, "no chain of transitions leads from `initial` to this state",
       "states: {stand: ..., orphan: ...}   # nothing goes to orphan",
       "add a transition to it or remove it"),
    _c("dead-end-state", ERROR, "a state that is not `final` has no transition that can take it out",
       "land: {clip: land, end: event}   # no transition from land",
       "add a transition from it (or a global one), or mark it `final: true`"),
    _c("event-never-sent", WARNING,
       "a transition waits for an event its state can never send (END from a looping clip, "
       "a marker the clip lacks)",
       "stand: {clip: stand}   # loops\n- {from: stand, on: END, to: walk}",
       "give the state's player `end: event`, or wait for another event"),
    _c("needs-mover", WARNING,
       "a transition waits for NEAR_GROUND or HIT_WALL, or a state has a `launch:`, but the "
       "document has no `mover:` (HIT_WALL: a mover without `walls:`), so the event never comes",
       "- {from: float, on: NEAR_GROUND, to: land}   # and no mover: block",
       "add a `mover:` block, or list the event under `events:` if the host sends it"),
    _c("event-unhandled", WARNING, "a declared or sent event triggers no transition anywhere",
       "events: [JUMP_PRESS, WAVE]   # nothing has on: WAVE",
       "add a transition on it or drop it from `events:`"),
    # -- parameters -----------------------------------------------------------------------
    _c("default-out-of-range", ERROR, "a parameter's default lies outside its [min, max]",
       "speed: {type: float, default: 9.0, min: 0.0, max: 6.0}", "move the default into the range"),
    _c("empty-range", ERROR, "a parameter's min is greater than its max",
       "speed: {type: float, min: 6.0, max: 0.0}", "swap min and max"),
    _c("set-out-of-range", ERROR, "an `on_enter`/`on_exit` `set:` gives a parameter a constant outside its range",
       "on_enter: {set: {speed: 10}}   # max 6", "set a value inside the parameter's range"),
    # -- assets ---------------------------------------------------------------------------
    _c("file-missing", ERROR, "a rig or clip file does not exist",
       "stand: {source: clips/stnad.anim}", "fix the path (relative to the graph file)"),
    _c("asset-unreadable", ERROR, "a rig or clip file exists but cannot be read (the file's own error follows)",
       "rig: rigs/broken.skel", "fix the file; the message quotes the loader's diagnostic"),
    _c("path-outside-roots", ERROR,
       "a file reference leaves the allowed asset roots (the graph file's folder and below, "
       "plus --root folders); it is not read",
       "rig: ../../etc/hero.skel", "move the file under the graph's folder or pass --root DIR"),
    _c("no-rig", ERROR, "the document names no rig and no clip file (BVH, glTF) can give one",
       "clips: {stand: {source: clips/stand.anim}}   # and no rig: key",
       "add `rig: rigs/hero.skel` (or .bvh, .gltf, or an inline rig mapping)"),
    _c("clip-range", ERROR, "a clip's `range: [a, b]` is empty or reaches outside the clip",
       "walk: {source: clips/walk.anim, range: [0.5, 9.0]}   # the clip ends at 1.0",
       "cut inside the clip's own range (graphrt inspect FILE shows it)"),
    _c("time-outside-clip", ERROR,
       "a clip's marker, clip event or sync offset time lies outside 0 … its duration (times "
       "count from the clip's start; for a cut, from the start of its `range`)",
       "walk: {source: clips/walk.anim, markers: {step: [5.0]}}   # walk lasts 1.05 s",
       "give a time between 0 and the clip's duration (a cut's: b - a)"),
    _c("clip-unknown-channel", ERROR, "a clip animates channels the rig lacks",
       "walk: {source: clips/other_rig_walk.bvh}", "use a clip made for this rig"),
    _c("clip-missing-channel", WARNING, "a clip has no track for some channels of the rig (they keep the rest pose)",
       "wave: {source: clips/wave_arm_only.bvh}", "ignore when intended (partial clips for combine)"),
    _c("mask-empty", ERROR, "a mask (or a combine part's glob list) matches no channel of the rig",
       "parts: [{input: aim, mask: [\"spnie*\"]}]", "fix the globs so they name channels or joints"),
)}


DOCUMENT_CODE_FIXES: dict[str, str] = {
    "unreadable-file": "check the path and the file's permissions",
    "too-large": "split the document, or raise the limit (graphrt.document.limits.Limits)",
    "binary-file": "save the document as YAML or JSON text",
    "invalid-utf8": "save the file as UTF-8",
    "empty-document": "start the file with `graphrt: 1`",
    "multiple-documents": "keep one document per file: remove the `---` and what follows, or split the file",
    "not-a-mapping": "write the document as keys: `graphrt: 1`, `nodes: ...`, `output: ...`",
    "yaml-syntax": "fix the YAML at the position given (indentation, an unclosed bracket or quote)",
    "json-syntax": "fix the JSON at the position given (JSON allows no comments, trailing commas or NaN)",
    "duplicate-key": "remove or rename one of the two keys",
    "complex-key": "use a plain name as the key",
    "unknown-tag": "remove the tag: values are plain strings, numbers, booleans, lists and mappings",
    "undefined-alias": "define the anchor (&name) before the alias (*name), or write the value out",
    "recursive-alias": "an anchored value may not contain its own alias: write the value out",
    "too-deep": "flatten the nesting (graph documents need fewer than 10 levels)",
    "too-many-values": "split the document; check for aliases that multiply values",
    "too-many-aliases": "write the values out instead of using so many aliases",
    "alias-bomb": "remove the nested aliases: they expand to an enormous document",
    "too-long-string": "shorten the string (expressions and names are short)",
    "too-many-nodes": "split the graph into several documents",
    "bad-number": "write a number of ordinary size",
    "unsupported-version": "write `graphrt: 1`",
    "unknown-key": "fix the key's spelling (the hint suggests one) or remove it",
    "missing-key": "add the key the message names",
    "wrong-type": "give a value of the type the message names",
    "bad-value": "use one of the allowed values (the hint suggests one)",
    "unknown-node-type": "use a node type of the format (docs/format.md)",
    "conflicting-keys": "keep only one of the keys",
    "expr-syntax": "fix the expression at the column given (docs/expressions.md)",
    "expr-too-long": "simplify the expression, or compute it from several parameters",
    "unknown-name": "declare the parameter under `parameters:` or fix the name",
    "unknown-function": "use one of clamp min max abs lerp smoothstep",
    "expr-arity": "give the function its number of arguments",
    "expr-type": "compare numbers to get a condition (`speed < 0.1`); use numbers where a value is needed",
}
"""How to fix each of the reader's codes (the reader's catalogue gives examples only)."""


def document_codes() -> dict[str, CodeInfo]:
    """The reader's codes (syntax, schema, limits), from `graphrt.document.codes`."""
    try:
        from ..document import codes as doc_codes  # H4's module; absent in a partial build
    except ImportError:
        return {}
    return {info.code: info for info in _as_code_infos(doc_codes)}


def _as_code_infos(module) -> Iterable[CodeInfo]:
    """The reader's `CODES` mapping (code -> record with severity, summary, example)."""
    source = getattr(module, "CODES", None) or {}
    for code, item in source.items():
        get = item.get if isinstance(item, dict) else (lambda k, d=None, _i=item: getattr(_i, k, d))
        severity = get("severity", "error")
        severity = Severity(getattr(severity, "value", severity))
        yield CodeInfo(code=code, severity=severity, summary=get("summary", "") or "",
                       example=get("example", "") or "",
                       fix=get("fix", "") or DOCUMENT_CODE_FIXES.get(code, ""), origin="document")


def all_codes() -> dict[str, CodeInfo]:
    """Every code graphrt validate can report: the reader's, then the validator's."""
    merged = dict(document_codes())
    merged.update(SEMANTIC_CODES)
    return dict(sorted(merged.items()))


def severity_of(code: str) -> Severity:
    info = SEMANTIC_CODES.get(code)
    return info.severity if info else ERROR


def make(code: str, message: str, *, file: str | None = None, line: int = 0, column: int = 0,
         path: tuple = (), hint: str | None = None) -> Diagnostic:
    """A diagnostic with the catalogue's severity for `code`."""
    assert code in SEMANTIC_CODES, code
    return Diagnostic(code=code, message=message, severity=SEMANTIC_CODES[code].severity,
                      file=file, line=line, column=column, path=tuple(path), hint=hint)
