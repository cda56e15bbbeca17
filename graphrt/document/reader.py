"""Read a graph document: bytes → text → data with marks → `GraphDocument`, never raising.

`read_document` is the one entry point the validator, the runtime loader and the CLI
use. Every problem becomes a `Diagnostic` with a stable code (graphrt.document.codes),
the file, the line and column of the offending key or value, and the document path;
pydantic's errors are translated here (union branches folded, did-you-mean hints for
misspelt keys and choices), so no caller ever sees a `ValidationError`.

Order of checks, cheapest first: file size (before reading), binary data, UTF-8, syntax
and structural limits (while streaming), the `graphrt:` version, the graph size, then
the models. A wrong version stops there: the rest of the document may follow another
format. When only the models fail, the result also carries a `Salvage` (the document
without its bad entries) so the validator can still run its other checks.
"""
from __future__ import annotations

import difflib
import gc
import os
import types
import typing
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Iterator, Literal, Union

from pydantic import BaseModel, PlainValidator, Tag, ValidationError

from ..diagnostics import Diagnostic, GraphError, Severity
from . import models
from .limits import DEFAULT_LIMITS, Limits
from .models import FORMAT_VERSION, NODE_TAG_PREFIX, NODE_TYPES, GraphDocument
from .salvage import Salvage, salvage as salvage_document
from .yamlmarks import NO_MARK, Marks, Parsed, Problem, parse_json, parse_yaml

DocumentFormat = Literal["yaml", "json"]


@dataclass
class ReadResult:
    """What `read_document` found.

    `document` is None when any error was found; `data` is the parsed mapping (None when
    the text could not be parsed), `marks` its positions, `source_text` the decoded text.
    `salvage`: when only the models rejected the document, the part of it they could
    read (`graphrt.document.salvage`), for the validator's other checks; else None.
    """

    document: GraphDocument | None
    marks: Marks
    diagnostics: list[Diagnostic] = field(default_factory=list)
    source_text: str | None = None
    data: Any = None
    file: str | None = None
    format: DocumentFormat = "yaml"
    salvage: Salvage | None = None

    @property
    def ok(self) -> bool:
        """True when the document was read with no error (warnings allowed)."""
        return self.document is not None and not any(d.is_error for d in self.diagnostics)

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.is_error]

    def raise_for_errors(self) -> GraphDocument:
        """The document, or `GraphError` carrying every diagnostic."""
        if not self.ok:
            raise GraphError(self.diagnostics)
        assert self.document is not None
        return self.document


# -- entry points --------------------------------------------------------------------------

def read_document(source: str | os.PathLike | bytes, *, filename: str | None = None,
                  format: DocumentFormat | None = None,
                  limits: Limits = DEFAULT_LIMITS) -> ReadResult:
    """Read a graph document from a file path, from bytes, or from text.

    `source` is a path when it is an `os.PathLike`, or a `str` with no newline and no
    `filename`; otherwise a `str` is the document text and `bytes` its encoded content.
    `filename` names the source in diagnostics (and picks JSON for ``*.json``); `format`
    forces ``"yaml"`` or ``"json"``.
    """
    if isinstance(source, os.PathLike) or (isinstance(source, str) and filename is None
                                           and "\n" not in source):
        return read_file(source, format=format, limits=limits)
    if isinstance(source, bytes):
        return read_bytes(source, filename=filename, format=format, limits=limits)
    return read_text(source, filename=filename, format=format, limits=limits)


def read_file(path: str | os.PathLike, *, format: DocumentFormat | None = None,
              limits: Limits = DEFAULT_LIMITS) -> ReadResult:
    """Read the document file at `path` (size checked before reading)."""
    name = os.fspath(path)
    try:
        size = os.stat(name).st_size
        if not os.path.isfile(name):
            return _failed(name, "unreadable-file", "not a regular file")
        if size > limits.max_bytes:
            return _too_large(name, size, limits)
        with open(name, "rb") as handle:
            raw = handle.read(limits.max_bytes + 1)   # a file may grow while we look
    except FileNotFoundError:
        return _failed(name, "unreadable-file", "no such file")
    except OSError as exc:
        return _failed(name, "unreadable-file", f"cannot read the file: {exc.strerror or exc}")
    return read_bytes(raw, filename=name, format=format, limits=limits)


def read_bytes(raw: bytes, *, filename: str | None = None, format: DocumentFormat | None = None,
               limits: Limits = DEFAULT_LIMITS) -> ReadResult:
    """Read a document from its encoded content (UTF-8; UTF-16/32 with a BOM for YAML)."""
    if len(raw) > limits.max_bytes:
        return _too_large(filename, len(raw), limits)
    text_or_diag = _decode(raw, filename)
    if isinstance(text_or_diag, Diagnostic):
        return ReadResult(None, Marks(), [text_or_diag], None, file=filename,
                          format=_format_of(filename, format))
    return read_text(text_or_diag, filename=filename, format=format, limits=limits)


def read_text(text: str, *, filename: str | None = None, format: DocumentFormat | None = None,
              limits: Limits = DEFAULT_LIMITS) -> ReadResult:
    """Read a document from its text."""
    with _gc_paused():
        return _read_text(text, filename, format, limits)


@contextmanager
def _gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector while a document is built.

    Reading creates thousands of small containers (values, mark paths, models) and no
    reference cycles; the collector's passes over them cost about a third of the reading
    time. It is switched back on at once, and left alone if the caller had it off.
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _read_text(text: str, filename: str | None, format: DocumentFormat | None,
               limits: Limits) -> ReadResult:
    fmt = _format_of(filename, format)
    if len(text) > limits.max_bytes:
        return _too_large(filename, len(text), limits)
    if "\x00" in text:
        at = text.index("\x00")
        return ReadResult(None, Marks(), [_binary(filename, at)], text, file=filename, format=fmt)
    if text.startswith("\ufeff"):          # a byte-order mark is not content
        text = text[1:]
    parsed = parse_json(text, limits) if fmt == "json" else parse_yaml(text, limits)
    diags = [_from_problem(p, filename) for p in parsed.problems]
    result = ReadResult(None, parsed.marks, diags, text, parsed.data, filename, fmt)
    if parsed.data is None:
        if parsed.empty or (not parsed.problems and parsed.data is None):
            result.diagnostics.append(Diagnostic(
                "empty-document", "the file holds no document", file=filename,
                hint=f"a graph document starts with `graphrt: {FORMAT_VERSION}`"))
        return result
    _validate(result, parsed, limits)
    result.diagnostics.sort(key=lambda d: (d.line or 1 << 30, d.column))
    return result


# -- stages --------------------------------------------------------------------------------

def _validate(result: ReadResult, parsed: Parsed, limits: Limits) -> None:
    data, marks, file = parsed.data, parsed.marks, result.file
    if not isinstance(data, dict):
        mark = marks.locate(())
        result.diagnostics.append(Diagnostic(
            "not-a-mapping", f"the document is {_describe(data)}; expected a mapping of keys "
                             f"(graphrt, nodes, output, …)", file=file, line=mark.line,
            column=mark.column))
        return
    version = _version_problem(data, marks, file)
    if version is not None:
        result.diagnostics.append(version)
        return
    too_many = _size_problem(data, marks, file, limits)
    if too_many is not None:
        result.diagnostics.append(too_many)
        return
    try:
        document = GraphDocument.model_validate(data)
    except ValidationError as exc:
        result.diagnostics.extend(_translate(exc, data, marks, file))
        result.salvage = salvage_document(data, exc, lambda err: _locate(err).path)
        return
    if not any(d.is_error for d in result.diagnostics):
        result.document = document


def _version_problem(data: dict, marks: Marks, file: str | None) -> Diagnostic | None:
    if "graphrt" not in data:
        mark = marks.locate(())
        return Diagnostic("missing-key", "missing key 'graphrt' (the format version)", file=file,
                          line=mark.line, column=mark.column,
                          hint=f"start the document with `graphrt: {FORMAT_VERSION}`")
    version = data["graphrt"]
    if version == FORMAT_VERSION and type(version) is int:
        return None
    mark = marks.locate(("graphrt",))
    if isinstance(version, (int, float)) and not isinstance(version, bool):
        message = (f"format version {version}; this graphrt reads version {FORMAT_VERSION}"
                   if version != FORMAT_VERSION else
                   f"format version {version!r}: write it as the integer {FORMAT_VERSION}")
    else:
        message = (f"`graphrt:` is the format version, a number; got {_describe(version)} "
                   f"(this graphrt reads version {FORMAT_VERSION})")
    return Diagnostic("unsupported-version", message, file=file, line=mark.line,
                      column=mark.column, path=("graphrt",),
                      hint=f"write `graphrt: {FORMAT_VERSION}`")


def _size_problem(data: dict, marks: Marks, file: str | None,
                  limits: Limits) -> Diagnostic | None:
    def size(mapping: Any) -> int:
        return len(mapping) if isinstance(mapping, dict) else 0

    count = size(data.get("nodes"))
    for graph in (data.get("graphs") or {}).values() if isinstance(data.get("graphs"), dict) else ():
        count += size(graph.get("nodes")) if isinstance(graph, dict) else 0
    for machine in (data.get("machines") or {}).values() if isinstance(data.get("machines"), dict) else ():
        count += size(machine.get("states")) if isinstance(machine, dict) else 0
    if count <= limits.max_graph_nodes:
        return None
    mark = marks.locate(())
    return Diagnostic("too-many-nodes", f"{count:,} nodes and states; the limit is "
                                        f"{limits.max_graph_nodes:,}", file=file,
                      line=mark.line, column=mark.column)


# -- pydantic errors → diagnostics ---------------------------------------------------------

_KIND_NAMES: dict[type, str] = {
    GraphDocument: "the document", models.RigSpec: "the inline rig",
    models.RigFileSpec: "the rig", models.JointSpec: "joint", models.FloatSpec: "float channel",
    models.MirrorSpec: "mirror settings", models.ClipSpec: "clip",
    models.SyncSpec: "sync settings", models.ParameterSpec: "parameter",
    models.SubgraphSpec: "subgraph", models.MachineSpec: "machine", models.StateSpec: "state",
    models.TransitionSpec: "transition", models.ActionSpec: "actions",
    models.BlendSample: "blendspace sample", models.CombinePart: "combine part",
    models.MoverSpec: "mover", models.GroundSpec: "ground", models.PlaneSpec: "plane",
    models.BoxSpec: "box", models.PlaneWall: "wall", models.BoxWall: "wall",
}
for _name, _model in models.NODE_MODELS.items():
    _KIND_NAMES[_model] = f"{_name} node"

_TYPE_WORDS = {
    "string_type": "a string", "int_type": "an integer", "int_from_float": "an integer",
    "float_type": "a number", "bool_type": "true or false", "dict_type": "a mapping",
    "model_type": "a mapping", "model_attributes_type": "a mapping", "list_type": "a list",
    "expression_type": "a number, true/false or an expression string",
    "literal_error": None,
}


@dataclass
class _Located:
    """One pydantic error placed in the document."""

    error: dict
    path: tuple                      # document path of the value (or of the mapping, for keys)
    model: type | None               # model holding the last key of the path
    target: type | None              # model at the path itself (for model-level errors)
    union_path: tuple | None = None  # where a plain (non-tagged) union chose a branch
    branch: str | None = None


def _translate(exc: ValidationError, data: Any, marks: Marks, file: str | None) -> list[Diagnostic]:
    located = [_locate(err) for err in exc.errors(include_url=False)]
    out: list[Diagnostic] = []
    groups: dict[tuple, list[_Located]] = {}
    for item in located:
        if item.union_path is None:
            out.append(_diagnose(item, data, marks, file))
        else:
            groups.setdefault(item.union_path, []).append(item)
    for union_path, items in groups.items():
        out.extend(_diagnose_union(union_path, items, data, marks, file))
    # One problem per place: a bad mapping can fail several branches the same way.
    unique: dict[tuple, Diagnostic] = {}
    for diag in out:
        unique.setdefault((diag.code, diag.path, diag.message), diag)
    return list(unique.values())


def _locate(error: dict) -> _Located:
    """Walk `error['loc']` through the model types, dropping union branch labels."""
    tp: Any = GraphDocument
    path: list = []
    model: type | None = None
    union_path: tuple | None = None
    branch: str | None = None
    for step in error["loc"]:
        tp, consumed, label = _descend(tp, step)
        if consumed:
            if label is not None and union_path is None:
                union_path, branch = tuple(path), label
            continue
        if isinstance(tp, _ModelStep):
            model, tp = tp.model, tp.next
        path.append(step)
    return _Located(error, tuple(path), model, _model_of(tp), union_path, branch)


def _model_of(tp: Any) -> type | None:
    """The model class `tp` names (through Annotated / Optional / tagged unions), if one."""
    for _ in range(4):
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            return tp
        if typing.get_origin(tp) is typing.Annotated:
            tp = typing.get_args(tp)[0]
            continue
        if typing.get_origin(tp) in (Union, types.UnionType):
            members = [m for m in typing.get_args(tp) if m is not type(None)]
            if len(members) != 1:
                return None
            tp = members[0]
            continue
        return None
    return None


@dataclass
class _ModelStep:
    model: type
    next: Any


def _descend(tp: Any, step: Any) -> tuple[Any, bool, str | None]:
    """One loc step from type `tp`: returns (next type, consumed-as-branch, plain-union label).

    A step into a model field returns a `_ModelStep` naming the model that holds the key.
    """
    while True:
        if tp is None:
            return None, False, None
        metadata: list = []
        while typing.get_origin(tp) is typing.Annotated:
            args = typing.get_args(tp)
            tp, metadata = args[0], metadata + list(args[1:])
        if any(isinstance(m, PlainValidator) for m in metadata):
            return None, False, None          # a leaf (Expression): no branch labels
        origin = typing.get_origin(tp)
        if origin is Union or origin is types.UnionType:
            members = [m for m in typing.get_args(tp) if m is not type(None)]
            if len(members) == 1:
                tp = members[0]
                continue
            if isinstance(step, str):
                for member in members:
                    tags = [m for m in typing.get_args(member)[1:] if isinstance(m, Tag)] \
                        if typing.get_origin(member) is typing.Annotated else []
                    if tags and tags[0].tag == step:
                        return member, True, None
                return _branch(members, step), True, step
            return None, False, None
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            for name, info in tp.model_fields.items():
                if (info.alias or name) == step:
                    return _ModelStep(tp, info.annotation), False, None
            return _ModelStep(tp, None), False, None
        if origin is dict:
            return typing.get_args(tp)[1], False, None
        if origin is list:
            return typing.get_args(tp)[0], False, None
        return None, False, None


def _branch(members: list, label: str) -> Any:
    """The member of a plain union that pydantic labels `label` ('list[str]', 'ClipSpec', …)."""
    for member in members:
        inner = typing.get_args(member)[0] if typing.get_origin(member) is typing.Annotated else member
        if isinstance(inner, type) and issubclass(inner, BaseModel) and inner.__name__ == label:
            return inner
        origin = typing.get_origin(inner)
        if origin is list and label.startswith("list"):
            return inner
        if origin is dict and label.startswith("dict"):
            return inner
    return None


def _diagnose_union(union_path: tuple, items: list[_Located], data: Any, marks: Marks,
                    file: str | None) -> list[Diagnostic]:
    """Fold the branch errors of one plain union into what the author needs to hear."""
    value = _value_at(data, union_path)
    if isinstance(value, list):
        relevant = [i for i in items if (i.branch or "").startswith("list")]
    elif isinstance(value, dict):
        relevant = [i for i in items if (i.branch or "")[:1].isupper() or
                    (i.branch or "").startswith("dict")]
    else:
        relevant = [i for i in items if i.error["type"] not in _TYPE_WORDS]
    if relevant and (isinstance(value, (list, dict)) or len(relevant) == 1):
        return [_diagnose(i, data, marks, file) for i in relevant]
    words = []
    for item in items:
        word = _expected_word(item.error)
        if word and word not in words:
            words.append(word)
    parent = _value_at(data, union_path[:-1]) if union_path else None
    if union_path[-1:] == ("default",) and isinstance(parent, dict) and parent.get("type") == "bool":
        words = ["true or false"]          # a bool parameter's default: the numbers are noise
    mark = marks.locate(union_path)
    key = _last_key(union_path)
    return [Diagnostic("wrong-type", f"{key}expected {_join_or(words)}, got {_describe(value)}",
                       file=file, line=mark.line, column=mark.column, path=union_path,
                       hint=_yaml11_hint(value, words))]


# YAML 1.1 read these words as booleans; the format's YAML 1.2 core schema reads strings.
_YAML11_BOOLS = {"yes", "no", "on", "off", "y", "n"}


def _yaml11_hint(value: Any, words: list[str]) -> str | None:
    """For `yes`/`no`/`on`/`off` where a boolean goes: why it is a string here."""
    if isinstance(value, str) and value.lower() in _YAML11_BOOLS and "true or false" in words:
        return (f"the format reads YAML 1.2, where {value!r} is a string, not a boolean as in YAML 1.1: "
                "write true or false")
    return None


# YAML 1.1's merge key: the 1.2 core schema the format uses reads it as the plain key "<<",
# so a node written as `{<<: *base, clip: walk}` lacks the keys the user meant to merge in.
MERGE_KEY = "<<"
MERGE_HINT = ("`<<:` is a YAML 1.1 merge key, which the format's YAML (the 1.2 core schema) does not "
              "have: write the keys out, or alias a whole value (`b: *player`)")


def _diagnose(item: _Located, data: Any, marks: Marks, file: str | None) -> Diagnostic:
    err, path = item.error, item.path
    kind = err["type"]
    if kind == "extra_forbidden":
        key = path[-1]
        mark = marks.locate(path, key=True)
        allowed = _allowed_keys(item.model)
        hint = _did_you_mean(str(key), allowed) or _other_node_types(str(key), item.model)
        if key == MERGE_KEY:
            hint = MERGE_HINT
        if hint is None and allowed:
            hint = "allowed keys: " + ", ".join(allowed)
        return Diagnostic("unknown-key", f"unknown key {key!r} in {_subject(path[:-1], item.model)}", file=file,
                          line=mark.line, column=mark.column, path=path, hint=hint)
    if kind == "missing":
        key = path[-1]
        mark = marks.locate(path[:-1])
        merged = isinstance(err.get("input"), dict) and MERGE_KEY in err["input"]
        return Diagnostic("missing-key", f"missing key {key!r} in {_subject(path[:-1], item.model)}",
                          file=file, line=mark.line, column=mark.column, path=path[:-1],
                          hint=MERGE_HINT if merged else None)
    if kind in ("union_tag_not_found", "union_tag_invalid") and not isinstance(err.get("input"), dict):
        mark = marks.locate(path)
        return Diagnostic("wrong-type", f"{_last_key(path)}expected a mapping (a node: "
                                        f"{{type: …}}), got {_describe(err.get('input'))}",
                          file=file, line=mark.line, column=mark.column, path=path)
    if kind == "union_tag_not_found":
        mark = marks.locate(path)
        merged = isinstance(err.get("input"), dict) and MERGE_KEY in err["input"]
        return Diagnostic("missing-key", f"missing key 'type' in {_subject(path, None, 'node')}",
                          file=file, line=mark.line, column=mark.column, path=path,
                          hint=MERGE_HINT if merged else "node types: " + ", ".join(NODE_TYPES))
    if kind == "union_tag_invalid":
        tag = str(err.get("ctx", {}).get("tag", ""))
        given = tag[len(NODE_TAG_PREFIX):] if tag.startswith(NODE_TAG_PREFIX) else tag
        mark = marks.locate(path + ("type",))
        hint = _did_you_mean(given, NODE_TYPES) or "node types: " + ", ".join(NODE_TYPES)
        return Diagnostic("unknown-node-type", f"unknown node type {given!r} in "
                                               f"{_subject(path, None, 'node')}",
                          file=file, line=mark.line, column=mark.column, path=path + ("type",),
                          hint=hint)
    if kind == "exclusive_keys":
        keys = tuple(err.get("ctx", {}).get("keys", ()))
        given = [k for k in keys if isinstance(_value_at(data, path), dict)
                 and k in _value_at(data, path)]
        mark = marks.locate(path + (given[-1],), key=True) if given else marks.locate(path)
        code = "conflicting-keys" if len(given) > 1 else "missing-key"
        if keys == ("time",):
            code = "conflicting-keys"
        return Diagnostic(code, f"{err['msg']} in {_subject(path, item.target)}", file=file,
                          line=mark.line, column=mark.column, path=path)
    mark = marks.locate(path)
    value = err.get("input")
    key = _last_key(path)
    if kind == "literal_error":
        expected = str(err.get("ctx", {}).get("expected", ""))
        choices = [c.strip().strip("'") for c in expected.replace(" or ", ", ").split(",")]
        hint = _did_you_mean(str(value), choices) if isinstance(value, str) else None
        return Diagnostic("bad-value", f"{key}expected {expected}; got {_describe(value)}",
                          file=file, line=mark.line, column=mark.column, path=path, hint=hint)
    if kind in _TYPE_WORDS:
        expected = _expected_word(err)
        if path == ("rig",):
            expected = "a file path or a mapping ({source: …} or an inline rig {joints: …})"
        return Diagnostic("wrong-type", f"{key}expected {expected}, got "
                                        f"{_describe(value)}", file=file, line=mark.line,
                          column=mark.column, path=path, hint=_yaml11_hint(value, [expected]))
    return Diagnostic("bad-value", f"{key}{_constraint_message(err)}", file=file,
                      line=mark.line, column=mark.column, path=path)


def _constraint_message(err: dict) -> str:
    kind, ctx, value = err["type"], err.get("ctx", {}), err.get("input")
    if kind in ("too_short", "too_long"):
        bound = ctx.get("min_length") if kind == "too_short" else ctx.get("max_length")
        what = "at least" if kind == "too_short" else "at most"
        return f"expected {what} {bound} item{'s' if bound != 1 else ''}, got {ctx.get('actual_length')}"
    if kind == "string_too_short":
        return "must not be empty"
    if kind == "string_pattern_mismatch":
        return (f"{value!r} is not a valid name: use letters, digits and _, not starting "
                "with a digit")
    if kind in ("greater_than_equal", "greater_than", "less_than_equal", "less_than"):
        sign = {"greater_than_equal": "≥", "greater_than": ">", "less_than_equal": "≤",
                "less_than": "<"}[kind]
        bound = next(iter(ctx.values()), "?")
        return f"must be {sign} {bound}, got {_describe(value)}"
    message = str(err.get("msg", "invalid value"))
    return message[:1].lower() + message[1:]


def _expected_word(err: dict) -> str:
    kind = err["type"]
    if kind == "literal_error":
        return "one of " + str(err.get("ctx", {}).get("expected", ""))
    return _TYPE_WORDS.get(kind) or "another value"


def _other_node_types(key: str, model: type | None) -> str | None:
    """For a node key that belongs to other node types: which ones."""
    if model not in models.NODE_MODELS.values():
        return None
    owners = [name for name, other in models.NODE_MODELS.items()
              if other is not model and key in other.model_fields]
    if not owners or key == "type":
        return None
    return f"`{key}` is a key of {', '.join(owners)} nodes"


def _allowed_keys(model: type | None) -> list[str]:
    if model is None or not issubclass(model, BaseModel):
        return []
    return [info.alias or name for name, info in model.model_fields.items()]


def _did_you_mean(word: str, choices) -> str | None:
    match = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f"did you mean {match[0]!r}?" if match else None


_COLLECTIONS = frozenset(("nodes", "states", "clips", "parameters", "graphs", "machines",
                          "joints", "floats", "transitions", "samples", "parts", "walls"))


def _subject(path: tuple, model: type | None, kind: str | None = None) -> str:
    """What `path` is, for messages: "clip node 'walk_p'", "transition #2 of machine 'jump'"."""
    kind = kind or (_KIND_NAMES.get(model) if model is not None else None) or "this mapping"
    if not path:
        return kind
    text = kind
    if len(path) >= 2 and path[-2] in _COLLECTIONS:
        text += f" #{path[-1]}" if isinstance(path[-1], int) else f" {path[-1]!r}"
    for outer, label in (("machines", "machine"), ("graphs", "subgraph")):
        if outer in path[:-2]:
            at = path.index(outer)
            if at + 1 < len(path) - 1 and path[0] == outer:
                text += f" of {label} {path[at + 1]!r}"
    return text


def _last_key(path: tuple) -> str:
    for part in reversed(path):
        if isinstance(part, str):
            return f"`{part}`: "
    return ""


def _value_at(data: Any, path: tuple) -> Any:
    for part in path:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def _describe(value: Any) -> str:
    if value is None:
        return "null (an empty value)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        shown = value if len(value) <= 40 else value[:37] + "…"
        return f"the string {shown!r}"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def _join_or(words: list[str]) -> str:
    if not words:
        return "another value"
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


# -- bytes and small helpers ---------------------------------------------------------------

_BOMS = ((b"\xef\xbb\xbf", "utf-8-sig"), (b"\xff\xfe\x00\x00", "utf-32"),
         (b"\x00\x00\xfe\xff", "utf-32"), (b"\xff\xfe", "utf-16"), (b"\xfe\xff", "utf-16"))


def _decode(raw: bytes, filename: str | None) -> str | Diagnostic:
    for bom, encoding in _BOMS:
        if raw.startswith(bom):
            try:
                return raw.decode(encoding)
            except UnicodeDecodeError as exc:
                return Diagnostic("invalid-utf8", f"the file starts with a {encoding} byte-order "
                                                  f"mark but is not valid {encoding}: {exc.reason}",
                                  file=filename, offset=exc.start)
    nul = raw.find(b"\x00")
    if nul >= 0:
        return _binary(filename, nul)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        start = exc.start
        line = raw.count(b"\n", 0, start) + 1
        line_start = raw.rfind(b"\n", 0, start) + 1
        column = len(raw[line_start:start].decode("utf-8", "replace")) + 1
        return Diagnostic("invalid-utf8", f"byte 0x{raw[start]:02x} at byte {start} is not "
                                          "valid UTF-8", file=filename, line=line, column=column,
                          offset=start, hint="save the file as UTF-8")


def _binary(filename: str | None, offset: int) -> Diagnostic:
    return Diagnostic("binary-file", f"binary data (a NUL byte) at byte {offset}; a graph "
                                     "document is YAML or JSON text", file=filename, offset=offset)


def _format_of(filename: str | None, forced: DocumentFormat | None) -> DocumentFormat:
    if forced is not None:
        return forced
    return "json" if filename and filename.lower().endswith(".json") else "yaml"


def _too_large(filename: str | None, size: int, limits: Limits) -> ReadResult:
    return _failed(filename, "too-large", f"the document is {size:,} bytes; the limit is "
                                          f"{limits.max_bytes:,}",
                   hint="split it into several documents, or raise the max_bytes limit")


def _failed(filename: str | None, code: str, message: str, hint: str | None = None) -> ReadResult:
    return ReadResult(None, Marks(), [Diagnostic(code, message, file=filename, hint=hint)],
                      None, file=filename, format=_format_of(filename, None))


def _from_problem(problem: Problem, filename: str | None) -> Diagnostic:
    return Diagnostic(problem.code, problem.message, Severity.ERROR, filename, problem.line,
                      problem.column, tuple(problem.path), problem.hint, problem.offset)


__all__ = ["ReadResult", "read_document", "read_file", "read_bytes", "read_text", "NO_MARK"]
