"""YAML and strict JSON to plain Python data, with the line and column of every key and value.

Both readers stream the input (libyaml's C event parser when PyYAML has it, PyYAML's
pure-Python parser otherwise; a small scanner for JSON) into one `_Builder`, which builds
dicts, lists and scalars without recursion and records a side table of positions,
`Marks`: document path (a tuple of keys and indices) → (line, column), for values and for
mapping keys. Limits (`graphrt.document.limits`) are enforced while streaming, so a deep
or explosive input stops at the first event past a limit.

YAML is read with the YAML 1.2 *core schema*: only ``true``/``false`` (and their
``True``/``TRUE`` spellings) are booleans; ``on``, ``off``, ``yes``, ``no``, ``y``, ``n``
are strings, so ``on:`` is a key. Mapping keys are always strings, taken as written
(``1: x`` has the key ``"1"``). Explicit tags other than the core schema's are refused,
so nothing in a document can construct a Python object.

JSON is strict (RFC 8259): no comments, trailing commas, single quotes, NaN or
Infinity; duplicate keys are reported like YAML's.
"""
from __future__ import annotations

import json
import re
from bisect import bisect_right
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import yaml

from .limits import DEFAULT_LIMITS, Limits

try:  # libyaml's parser: ~20x faster than the pure-Python one.
    from yaml._yaml import CParser as _EventParser  # type: ignore[attr-defined]
    HAVE_LIBYAML = True
except ImportError:  # pragma: no cover - depends on how PyYAML was built
    HAVE_LIBYAML = False

    def _EventParser(text: str):  # type: ignore[no-redef]
        return yaml.SafeLoader(text)

Path = tuple  # tuple[str | int, ...]


class Mark(NamedTuple):
    """A position in the source text; both 1-based (0 means unknown)."""

    line: int
    column: int


NO_MARK = Mark(0, 0)


class Marks:
    """Where each key and value of a document is in its source text.

    Paths are tuples of mapping keys (str) and sequence indices (int), as in
    `Diagnostic.path`: ``("machines", "jump", "transitions", 3, "to")``. The root is
    ``()``. Values reached through a YAML alias are marked where the alias is written;
    the anchored value's inner paths are not repeated below each alias.
    """

    __slots__ = ("_values", "_keys", "_styles")

    def __init__(self, values: dict[Path, tuple[int, int]] | None = None,
                 keys: dict[Path, tuple[int, int]] | None = None,
                 styles: dict[Path, str] | None = None):
        self._values = values if values is not None else {}
        self._keys = keys if keys is not None else {}
        self._styles = styles if styles is not None else {}

    def value(self, path: Path) -> Mark | None:
        """Position of the value at `path` (its first character), or None."""
        found = self._values.get(tuple(path))
        return Mark(*found) if found else None

    def key(self, path: Path) -> Mark | None:
        """Position of the mapping key that ends `path`, or None (sequence items, root)."""
        found = self._keys.get(tuple(path))
        return Mark(*found) if found else None

    def locate(self, path: Path, *, key: bool = False) -> Mark:
        """Best position for a problem at `path`: its key (when `key`) or value, else the
        nearest marked ancestor, else `NO_MARK`."""
        path = tuple(path)
        if key:
            found = self._keys.get(path)
            if found:
                return Mark(*found)
        while True:
            found = self._values.get(path) or self._keys.get(path)
            if found:
                return Mark(*found)
            if not path:
                return NO_MARK
            path = path[:-1]

    def within(self, path: Path, offset: int) -> Mark:
        """Position of character `offset` (0-based) inside the string value at `path`.

        Exact for plain and single-line quoted scalars and JSON strings without escapes
        (where expressions live); for block scalars, the start of the value.
        """
        start = self.locate(path)
        if start == NO_MARK:
            return start
        style = self._styles.get(tuple(path))
        if style in ("|", ">"):
            return start
        shift = 1 if style in ('"', "'") else 0
        return Mark(start.line, start.column + shift + max(offset, 0))

    def paths(self) -> list[Path]:
        """Every path that has a value mark, in document order."""
        return list(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __contains__(self, path: object) -> bool:
        return path in self._values


@dataclass
class Problem:
    """A reader problem, before it becomes a `Diagnostic` (the reader adds the file)."""

    code: str
    message: str
    line: int = 0
    column: int = 0
    path: Path = ()
    hint: str | None = None
    offset: int | None = None


@dataclass
class Parsed:
    """Outcome of parsing: `data` is None when a fatal problem stopped the parse."""

    data: Any
    marks: Marks
    problems: list[Problem] = field(default_factory=list)
    empty: bool = False


class _Abort(Exception):
    def __init__(self, problem: Problem):
        super().__init__(problem.message)
        self.problem = problem


_NOTHING = object()


class _Builder:
    """Assembles streamed values into Python data, recording marks and enforcing limits.

    A frame is ``[container, path, is_mapping, pending_key, silent, anchor, start_count]``;
    `pending_key` is None while a mapping waits for its next key; `silent` frames belong
    to the value of a duplicate key: built (to keep the parse going) but neither stored
    nor marked.
    """

    def __init__(self, limits: Limits):
        self.limits = limits
        self.values: dict[Path, tuple[int, int]] = {}
        self.keys: dict[Path, tuple[int, int]] = {}
        self.styles: dict[Path, str] = {}
        self.problems: list[Problem] = []
        self.stack: list[list] = []
        self.root: Any = _NOTHING
        self.count = 0
        self.aliases = 0
        self.anchors: dict[str, list] = {}   # name -> [value, size, open]
        self.used_alias = False

    # -- positions -----------------------------------------------------------------------
    def expects_key(self) -> bool:
        top = self.stack[-1] if self.stack else None
        return top is not None and top[2] and top[3] is None

    def key(self, text: str, line: int, col: int) -> None:
        """The next key of the innermost mapping."""
        top = self.stack[-1]
        if len(text) > self.limits.max_string:
            self._too_long(len(text), line, col)
        path = top[1] + (text,)
        container = top[0]
        if text in container and not top[4]:
            first = self.keys.get(path)
            where = f" (first at line {first[0]})" if first else ""
            self.problems.append(Problem(
                "duplicate-key", f"duplicate key {text!r}{where}", line, col, path,
                hint="each key may appear once in a mapping; the first one is kept"))
            top[3] = _Silent(text)
            return
        if not top[4]:
            self.keys[path] = (line, col)
        top[3] = text

    def _place(self, value: Any, line: int, col: int) -> tuple[Path, bool]:
        """Store `value` where the stream is; returns its path and whether it is silent."""
        self.count += 1
        if self.count > self.limits.max_values:
            code = "alias-bomb" if self.used_alias else "too-many-values"
            raise _Abort(Problem(code, f"the document has more than {self.limits.max_values:,} "
                                       "values" + (" once its aliases are expanded"
                                                   if self.used_alias else ""), line, col))
        if not self.stack:
            self.root = value
            self.values[()] = (line, col)
            return (), False
        top = self.stack[-1]
        silent = top[4]
        if top[2]:
            key = top[3]
            top[3] = None
            if isinstance(key, _Silent):
                return top[1] + (key.text,), True
            path = top[1] + (key,)
            if not silent:
                top[0][key] = value
        else:
            path = top[1] + (len(top[0]),)
            top[0].append(value)
        if not silent:
            self.values[path] = (line, col)
        return path, silent

    # -- values --------------------------------------------------------------------------
    def scalar(self, value: Any, line: int, col: int, style: str | None = None,
               anchor: str | None = None) -> None:
        if isinstance(value, str) and len(value) > self.limits.max_string:
            self._too_long(len(value), line, col)
        path, silent = self._place(value, line, col)
        if style and not silent:
            self.styles[path] = style
        if anchor is not None:
            self.anchors[anchor] = [value, 1, False]

    def start(self, container: dict | list, line: int, col: int,
              anchor: str | None = None) -> None:
        if len(self.stack) >= self.limits.max_depth:
            raise _Abort(Problem("too-deep", f"nesting deeper than {self.limits.max_depth} "
                                             "levels", line, col,
                                 hint="graph documents need fewer than 10 levels"))
        start_count = self.count
        path, silent = self._place(container, line, col)
        self.stack.append([container, path, isinstance(container, dict), None, silent,
                           anchor, start_count])
        if anchor is not None:
            self.anchors[anchor] = [container, 0, True]

    def end(self) -> None:
        frame = self.stack.pop()
        if frame[5] is not None:
            entry = self.anchors[frame[5]]
            entry[1] = self.count - frame[6]
            entry[2] = False

    def alias(self, name: str, line: int, col: int) -> None:
        entry = self.anchors.get(name)
        if entry is None:
            raise _Abort(Problem("undefined-alias", f"no anchor '&{name}' before this alias",
                                 line, col))
        if entry[2]:
            raise _Abort(Problem("recursive-alias", f"alias '*{name}' is inside the value "
                                                    "it refers to", line, col))
        self.aliases += 1
        if self.aliases > self.limits.max_aliases:
            raise _Abort(Problem("too-many-aliases", f"more than {self.limits.max_aliases:,} "
                                                     "aliases", line, col))
        self.used_alias = True
        # Counted as if copied, stored shared: an alias bomb is caught without expanding it.
        self.count += entry[1] - 1
        self._place(entry[0], line, col)

    def _too_long(self, length: int, line: int, col: int) -> None:
        raise _Abort(Problem("too-long-string", f"a string of {length:,} characters; the "
                                                f"limit is {self.limits.max_string:,}", line, col))

    def marks(self) -> Marks:
        return Marks(self.values, self.keys, self.styles)


class _Silent:
    """The key of a duplicate entry: its value is parsed, then dropped."""

    __slots__ = ("text",)

    def __init__(self, text: str):
        self.text = text


# -- YAML ------------------------------------------------------------------------------

_CORE = "tag:yaml.org,2002:"
_INT = re.compile(r"[-+]?[0-9]+\Z")
_OCT = re.compile(r"0o[0-7]+\Z")
_HEX = re.compile(r"0x[0-9a-fA-F]+\Z")
_FLOAT = re.compile(r"[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?\Z")
_INF = re.compile(r"[-+]?\.(?:inf|Inf|INF)\Z")
_NAN = re.compile(r"\.(?:nan|NaN|NAN)\Z")
_NULLS = frozenset(("", "~", "null", "Null", "NULL"))
_TRUE = frozenset(("true", "True", "TRUE"))
_FALSE = frozenset(("false", "False", "FALSE"))
_NUMERIC_START = frozenset("0123456789+-.")


def resolve_plain(text: str) -> Any:
    """The value of an untagged plain YAML scalar under the YAML 1.2 core schema."""
    if not text:
        return None
    first = text[0]
    if first in _NUMERIC_START:
        if _INT.match(text):
            return int(text)
        if _FLOAT.match(text):
            return float(text)
        if _INF.match(text):
            return float("-inf") if first == "-" else float("inf")
        if _NAN.match(text):
            return float("nan")
        if first == "0":
            if _OCT.match(text):
                return int(text[2:], 8)
            if _HEX.match(text):
                return int(text[2:], 16)
        return text
    if first in "tTfFnN~":
        if text in _TRUE:
            return True
        if text in _FALSE:
            return False
        if text in _NULLS:
            return None
    return text


def _tagged(tag: str, text: str, line: int, col: int) -> Any:
    """The value of a scalar with an explicit core-schema tag (``!!int 3``)."""
    kind = tag[len(_CORE):] if tag.startswith(_CORE) else None
    if tag == "!" or kind == "str":
        return text
    value = resolve_plain(text)
    wanted = {"int": int, "float": (int, float), "bool": bool, "null": type(None)}.get(kind or "")
    if wanted is None:
        raise _Abort(Problem("unknown-tag", f"tag {tag!r} is not allowed; only the YAML core "
                                            "schema tags (!!str, !!int, !!float, !!bool, "
                                            "!!null, !!map, !!seq)", line, col))
    if isinstance(value, bool) and kind in ("int", "float") or not isinstance(value, wanted):
        raise _Abort(Problem("bad-value", f"{text!r} is not a valid !!{kind}", line, col))
    return float(value) if kind == "float" else value


def parse_yaml(text: str, limits: Limits = DEFAULT_LIMITS) -> Parsed:
    """Parse one YAML document into data and marks; problems are returned, never raised."""
    builder = _Builder(limits)
    try:
        _stream_yaml(text, builder)
    except _Abort as stop:
        return Parsed(None, builder.marks(), builder.problems + [stop.problem])
    except yaml.MarkedYAMLError as exc:
        return Parsed(None, builder.marks(), builder.problems + [_syntax_problem(exc, text)])
    except yaml.reader.ReaderError as exc:
        line, col = _line_col(text, exc.position)
        return Parsed(None, builder.marks(), builder.problems + [Problem(
            "yaml-syntax", f"character {_char_name(exc.character)} is not allowed in YAML "
                           f"({exc.reason})", line, col)])
    except (ValueError, RecursionError) as exc:  # e.g. an int with too many digits
        return Parsed(None, builder.marks(), builder.problems + [Problem(
            "bad-number", f"a value could not be read: {exc}")])
    if builder.root is _NOTHING:
        return Parsed(None, builder.marks(), builder.problems, empty=True)
    return Parsed(builder.root, builder.marks(), builder.problems)


def _stream_yaml(text: str, b: _Builder) -> None:
    """Feed libyaml's events into `b`'s tables.

    This loop runs once per event (≈3,000 for a 200-node graph), so it is written
    inline, on local variables, instead of calling `_Builder` methods: the frame of the
    innermost collection lives in locals and is pushed on `stack` as a tuple.
    """
    parser = _EventParser(text)
    get_event = parser.get_event
    limits = b.limits
    max_depth, max_values, max_string = limits.max_depth, limits.max_values, limits.max_string
    values, keys, styles, anchors = b.values, b.keys, b.styles, b.anchors
    stack: list[tuple] = []
    Scalar, MapStart, SeqStart = yaml.ScalarEvent, yaml.MappingStartEvent, yaml.SequenceStartEvent
    MapEnd, SeqEnd, Alias = yaml.MappingEndEvent, yaml.SequenceEndEvent, yaml.AliasEvent
    DocStart, StreamEnd = yaml.DocumentStartEvent, yaml.StreamEndEvent
    resolve = resolve_plain
    long_plain = min(4000, max_string)     # past this, a plain scalar needs a closer look
    # The innermost collection: its object, path, kind, next key (None: a key is due),
    # silent (inside a duplicate key's value), anchor and the value count at its start.
    container: Any = None
    cpath: Path = ()
    is_map = False
    key: Any = None
    kpath: Path = ()
    silent = False
    anchor_here: str | None = None
    start_count = 0
    count = 0
    documents = 0
    have_root = False

    try:
        while True:
            event = get_event()
            kind = event.__class__
            if kind is Scalar:
                mark = event.start_mark
                line, col = mark.line + 1, mark.column + 1
                raw = event.value
                if is_map and key is None:             # a key
                    if len(raw) > max_string:
                        b._too_long(len(raw), line, col)
                    kpath = cpath + (raw,)
                    if raw in container and not silent:
                        _duplicate(b, raw, kpath, line, col)
                        key = _Silent(raw)
                    else:
                        if not silent:
                            keys[kpath] = (line, col)
                        key = raw
                    if event.anchor is not None:
                        anchors[event.anchor] = [raw, 1, False]
                    continue
                tag = event.tag
                style = None
                if tag is None and event.implicit[0]:
                    if len(raw) > long_plain:
                        if len(raw) > max_string:
                            b._too_long(len(raw), line, col)
                        if _INT.match(raw):  # Python refuses int() of > 4300 digits
                            raise _Abort(Problem("bad-number", f"an integer with {len(raw):,} "
                                                               "digits", line, col))
                    value = resolve(raw)
                else:
                    if len(raw) > max_string:
                        b._too_long(len(raw), line, col)
                    value = raw if tag is None else _tagged(tag, raw, line, col)
                    style = event.style or None
                count += 1
                if count > max_values:
                    b.count = count
                    _too_many(b, line, col)
                if not have_root:
                    have_root, b.root = True, value
                    values[()] = (line, col)
                    continue
                if is_map:
                    if key.__class__ is _Silent:
                        path, quiet = cpath + (key.text,), True
                    else:
                        path, quiet = kpath, silent
                        if not quiet:
                            container[key] = value
                    key = None
                else:
                    path, quiet = cpath + (len(container),), silent
                    container.append(value)
                if not quiet:
                    values[path] = (line, col)
                    if style is not None:
                        styles[path] = style
                if event.anchor is not None:
                    anchors[event.anchor] = [value, 1, False]
            elif kind is MapStart or kind is SeqStart:
                mark = event.start_mark
                line, col = mark.line + 1, mark.column + 1
                if is_map and key is None:
                    raise _Abort(Problem("complex-key", "a mapping key must be a plain string, "
                                                        "not a mapping or a list", line, col))
                tag = event.tag
                new_is_map = kind is MapStart
                if tag is not None and tag != "!" and tag != _CORE + ("map" if new_is_map else "seq"):
                    raise _Abort(Problem("unknown-tag", f"tag {tag!r} is not allowed here",
                                         line, col))
                if len(stack) >= max_depth:
                    raise _Abort(Problem("too-deep", f"nesting deeper than {max_depth} levels",
                                         line, col, hint="graph documents need fewer than 10 "
                                                         "levels"))
                value = {} if new_is_map else []
                count += 1
                if count > max_values:
                    b.count = count
                    _too_many(b, line, col)
                if not have_root:
                    have_root, b.root = True, value
                    values[()] = (line, col)
                    path, quiet = (), False
                elif is_map:
                    if key.__class__ is _Silent:
                        path, quiet = cpath + (key.text,), True
                    else:
                        path, quiet = kpath, silent
                        if not quiet:
                            container[key] = value
                    key = None
                else:
                    path, quiet = cpath + (len(container),), silent
                    container.append(value)
                if not quiet:
                    values[path] = (line, col)
                stack.append((container, cpath, is_map, silent, anchor_here, start_count))
                anchor_here = event.anchor
                if anchor_here is not None:
                    anchors[anchor_here] = [value, 0, True]
                container, cpath, is_map, silent, start_count = value, path, new_is_map, quiet, count
                key = None
            elif kind is MapEnd or kind is SeqEnd:
                if anchor_here is not None:
                    entry = anchors[anchor_here]
                    entry[1], entry[2] = count - start_count + 1, False
                container, cpath, is_map, silent, anchor_here, start_count = stack.pop()
                key = None
            elif kind is Alias:
                mark = event.start_mark
                line, col = mark.line + 1, mark.column + 1
                entry = anchors.get(event.anchor)
                if is_map and key is None:
                    if entry is not None and isinstance(entry[0], str):
                        raw = entry[0]
                        kpath = cpath + (raw,)
                        if raw in container and not silent:
                            _duplicate(b, raw, kpath, line, col)
                            key = _Silent(raw)
                        else:
                            keys[kpath] = (line, col)
                            key = raw
                        continue
                    raise _Abort(Problem("complex-key", "a mapping key must be a plain string",
                                         line, col))
                if entry is None:
                    raise _Abort(Problem("undefined-alias", f"no anchor '&{event.anchor}' "
                                                            "before this alias", line, col))
                if entry[2]:
                    raise _Abort(Problem("recursive-alias", f"alias '*{event.anchor}' is "
                                                            "inside the value it refers to",
                                         line, col))
                b.aliases += 1
                if b.aliases > limits.max_aliases:
                    raise _Abort(Problem("too-many-aliases", f"more than {limits.max_aliases:,} "
                                                             "aliases", line, col))
                b.used_alias = True
                # Counted as if copied, stored shared: a bomb is caught without expanding it.
                count += entry[1]
                if count > max_values:
                    b.count = count
                    _too_many(b, line, col)
                value = entry[0]
                if is_map:
                    if key.__class__ is _Silent:
                        key = None
                        continue
                    path = kpath
                    if not silent:
                        container[key] = value
                    key = None
                else:
                    path = cpath + (len(container),)
                    container.append(value)
                if not silent:
                    values[path] = (line, col)
            elif kind is DocStart:
                documents += 1
                if documents > 1:
                    mark = event.start_mark
                    raise _Abort(Problem("multiple-documents", "a second document starts here; "
                                                               "a graph file holds one document",
                                         mark.line + 1, mark.column + 1))
            elif kind is StreamEnd:
                return
    finally:
        b.count = count
        dispose = getattr(parser, "dispose", None)
        if dispose is not None:
            dispose()


def _duplicate(b: _Builder, key: str, path: Path, line: int, col: int) -> None:
    first = b.keys.get(path)
    where = f" (first at line {first[0]})" if first else ""
    b.problems.append(Problem(
        "duplicate-key", f"duplicate key {key!r}{where}", line, col, path,
        hint="each key may appear once in a mapping; the first one is kept"))


def _too_many(b: _Builder, line: int, col: int) -> None:
    limit = b.limits.max_values
    if b.used_alias:
        raise _Abort(Problem("alias-bomb", f"aliases expand the document past {limit:,} values",
                             line, col, hint="an alias counts as a copy of its anchored value"))
    raise _Abort(Problem("too-many-values", f"the document has more than {limit:,} values",
                         line, col))


def _syntax_problem(exc: yaml.MarkedYAMLError, text: str) -> Problem:
    mark = exc.problem_mark or exc.context_mark
    line, col = (mark.line + 1, mark.column + 1) if mark is not None else (0, 0)
    message = exc.problem or exc.context or "malformed YAML"
    if "nesting depth" in message:        # libyaml's own limit (1000 levels)
        return Problem("too-deep", "nesting deeper than the YAML parser allows", line, col,
                       hint="graph documents need fewer than 10 levels")
    hint = None
    if exc.context and exc.problem:
        ctx = exc.context_mark
        hint = exc.context + (f" started at line {ctx.line + 1}" if ctx is not None else "")
    index = getattr(mark, "index", None) if mark is not None else None
    if "tab" in message.lower() or (index is not None and text[index:index + 1] == "\t"):
        hint = "YAML indents with spaces, never tabs"
    return Problem("yaml-syntax", message, line, col, hint=hint)


def _char_name(character: int | str) -> str:
    code = character if isinstance(character, int) else ord(character)
    return f"U+{code:04X}"


def _line_col(text: str, index: int) -> tuple[int, int]:
    line = text.count("\n", 0, index) + 1
    return line, index - (text.rfind("\n", 0, index) + 1) + 1


# -- JSON ------------------------------------------------------------------------------

_WS = re.compile(r"[ \t\n\r]*")
_NUMBER = re.compile(r"-?(?:0|[1-9][0-9]*)(\.[0-9]+)?([eE][-+]?[0-9]+)?")
_scanstring = json.decoder.scanstring


class _JSONError(Exception):
    def __init__(self, message: str, index: int, hint: str | None = None):
        super().__init__(message)
        self.index = index
        self.hint = hint


def parse_json(text: str, limits: Limits = DEFAULT_LIMITS) -> Parsed:
    """Parse strict JSON into data and marks; problems are returned, never raised."""
    builder = _Builder(limits)
    starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def where(index: int) -> tuple[int, int]:
        row = bisect_right(starts, index)
        return row, index - starts[row - 1] + 1

    try:
        _scan_json(text, builder, where)
    except _Abort as stop:
        return Parsed(None, builder.marks(), builder.problems + [stop.problem])
    except _JSONError as exc:
        line, col = where(exc.index)
        return Parsed(None, builder.marks(), builder.problems + [Problem(
            "json-syntax", str(exc), line, col, hint=exc.hint)])
    if builder.root is _NOTHING:
        return Parsed(None, builder.marks(), builder.problems, empty=True)
    return Parsed(builder.root, builder.marks(), builder.problems)


def _scan_json(text: str, b: _Builder, where) -> None:
    n = len(text)
    ws = _WS.match
    i = ws(text, 0).end()
    if i >= n:
        return
    closers: list[str] = []          # '}' or ']' of each open container

    def read_key(i: int) -> int:
        if text.startswith('"', i):
            line, col = where(i)
            key, i = _decode_string(text, i)
            b.key(key, line, col)
            i = ws(text, i).end()
            if not text.startswith(":", i):
                raise _JSONError("expected ':' after the key", i)
            return ws(text, i + 1).end()
        if text.startswith("}", i):
            raise _JSONError("trailing comma before '}'", i, "JSON allows no trailing commas")
        raise _JSONError("expected a key in double quotes", i,
                         "JSON keys are strings in double quotes")

    while True:
        # A value starts at i.
        if i >= n:
            raise _JSONError("unexpected end of the document", i)
        ch = text[i]
        line, col = where(i)
        if ch == "{":
            b.start({}, line, col)
            i = ws(text, i + 1).end()
            if text.startswith("}", i):
                b.end()
                i += 1
            else:
                closers.append("}")
                i = read_key(i)
                continue
        elif ch == "[":
            b.start([], line, col)
            i = ws(text, i + 1).end()
            if text.startswith("]", i):
                b.end()
                i += 1
            else:
                closers.append("]")
                continue
        elif ch == '"':
            value, i = _decode_string(text, i)
            b.scalar(value, line, col, '"')
        elif ch == "-" or "0" <= ch <= "9":
            m = _NUMBER.match(text, i)
            if m is None:
                raise _JSONError("malformed number", i)
            token = m.group()
            if m.group(1) or m.group(2):
                b.scalar(float(token), line, col)
            elif len(token) > 4000:
                raise _Abort(Problem("bad-number", f"an integer with {len(token):,} digits",
                                     line, col))
            else:
                b.scalar(int(token), line, col)
            i = m.end()
        elif text.startswith("true", i):
            b.scalar(True, line, col)
            i += 4
        elif text.startswith("false", i):
            b.scalar(False, line, col)
            i += 5
        elif text.startswith("null", i):
            b.scalar(None, line, col)
            i += 4
        elif ch == "]" and closers and closers[-1] == "]":
            raise _JSONError("trailing comma before ']'", i, "JSON allows no trailing commas")
        else:
            hint = None
            if text.startswith(("NaN", "Infinity", "-Infinity"), i):
                hint = "JSON has no NaN or Infinity"
            elif ch == "'":
                hint = "JSON strings use double quotes"
            elif ch in "/#":
                hint = "JSON has no comments"
            raise _JSONError("expected a value", i, hint)
        # After a value: close containers, or go on to the next item.
        while True:
            i = ws(text, i).end()
            if not closers:
                if i < n:
                    raise _JSONError("unexpected content after the document", i)
                return
            ch = text[i] if i < n else ""
            if ch == ",":
                i = ws(text, i + 1).end()
                if closers[-1] == "}":
                    i = read_key(i)
                break
            if ch == closers[-1]:
                closers.pop()
                b.end()
                i += 1
                continue
            if not ch:
                raise _JSONError("unexpected end of the document", i)
            raise _JSONError(f"expected ',' or '{closers[-1]}'", i)


def _decode_string(text: str, i: int) -> tuple[str, int]:
    """Decode the JSON string whose opening quote is at `i`; returns (value, end)."""
    try:
        return _scanstring(text, i + 1, True)
    except json.JSONDecodeError as exc:
        message = exc.msg.removesuffix(" at").removesuffix(" starting at")
        raise _JSONError(message[0].lower() + message[1:], exc.pos) from None

