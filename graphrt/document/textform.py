"""The lecture's text form of a state machine, and its conversion to a YAML document.

The CSE169 lecture writes a machine as one state per line, each followed by pairs of
``EVENT target`` in braces, without commas::

    stand        { JUMP_PRESS stand2crouch }
    stand2crouch { JUMP_RELEASE hop END crouch }
    crouch       { JUMP_RELEASE takeoff }

Reading rules (`parse_text_machine`):
- tokens are words and braces; whitespace (newlines included) only separates them, so
  one state per line is the convention, not a requirement; ``#`` and ``//`` start a
  comment that runs to the end of the line;
- names (states, events) are identifiers: a letter or ``_`` then letters, digits, ``_``;
- the first state is the initial state; a state may appear once; every target must be a
  state of the file (a typo is an error with a did-you-mean, never a silent new state);
- problems are reported all at once as `GraphError` diagnostics with line:column:
  ``textform-syntax``, ``textform-duplicate-state``, ``textform-unknown-state``.

Writing rules (`to_document`, `write_yaml`):
- every state plays the clip of its own name; a state left by ``END`` gets
  ``end: event`` (its player sends END at the clip's end); a state with no transitions
  (``dead {}``) is marked ``final: true``;
- events other than the built-in ones (END, NEAR_GROUND, HIT_WALL) go to ``events:``;
- the machine becomes the document's output through a ``state_machine`` node ``main``;
- with a rig and a clip folder the document is complete (rig path, one clip per state,
  found as ``DIR/<state>.anim``, else ``.bvh``, ``.gltf``, ``.glb``); a state whose clip
  is not in the folder is an error (`MissingClips`) naming every missing file, so a
  written document always validates. Without them, placeholder paths ``rig.skel`` and
  ``clips/<state>.anim`` are written for the user to fill in.
- YAML output starts with the editor modeline
  ``# yaml-language-server: $schema=<path of schemas/graph.schema.json>``;
- a machine that waits for NEAR_GROUND or HIT_WALL gets a comment at the top saying
  that it needs a ``mover:`` (`mover_note`), which the text form cannot say.
"""
from __future__ import annotations

import difflib
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from ..diagnostics import Diagnostic, GraphError

BUILTIN_EVENTS = ("END", "NEAR_GROUND", "HIT_WALL")
MOVER_EVENTS = ("NEAR_GROUND", "HIT_WALL")      # sent by the document's `mover:`
CLIP_SUFFIXES = (".anim", ".bvh", ".gltf", ".glb")

_TOKEN = re.compile(r"(?:#|//)[^\n]*|[{}]|[^\s{}]+")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class Transition:
    event: str
    target: str
    line: int
    column: int


@dataclass
class TextState:
    name: str
    line: int
    column: int
    transitions: list[Transition] = field(default_factory=list)

    @property
    def left_by_end(self) -> bool:
        return any(t.event == "END" for t in self.transitions)


@dataclass
class TextMachine:
    name: str
    states: list[TextState]
    file: str | None = None          # the text file, for diagnostics pointing at its states

    @property
    def initial(self) -> str:
        return self.states[0].name

    def events(self) -> list[str]:
        """Non-built-in events in order of first use."""
        seen: dict[str, None] = {}
        for s in self.states:
            for t in s.transitions:
                if t.event not in BUILTIN_EVENTS:
                    seen.setdefault(t.event)
        return list(seen)


def mover_note(machine: TextMachine) -> str | None:
    """What the text form cannot say but the machine needs, or None: NEAR_GROUND and
    HIT_WALL are sent by a `mover:` (and a jump needs a `launch:`), which the text form
    has no words for, so without an edit the converted machine waits there forever."""
    waiting = [(s.name, t.event) for s in machine.states for t in s.transitions if t.event in MOVER_EVENTS]
    if not waiting:
        return None
    where = ", ".join(f"'{state}' waits for {event}" for state, event in waiting)
    return (f"{where}, which the mover sends: add a `mover:` block (and `on_enter: {{launch: SPEED}}`\n"
            "on the state that leaves the ground) as docs/mover.md and graphs/complex_jump.yaml show;\n"
            "until then the machine stays in that state.")


class MissingClips(GraphError):
    """Some states have no clip file of their name in the clip folder."""


def _line_col(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    start = text.rfind("\n", 0, offset) + 1
    return line, offset - start + 1


def parse_text_machine(text: str, *, file: str | None = None, name: str = "machine") -> TextMachine:
    """Parse the text form; raises `GraphError` listing every problem."""
    diags: list[Diagnostic] = []

    def problem(code: str, message: str, offset: int, hint: str | None = None) -> None:
        line, col = _line_col(text, offset)
        diags.append(Diagnostic(code=code, message=message, file=file, line=line, column=col, hint=hint))

    tokens = [(m.group(), m.start()) for m in _TOKEN.finditer(text)
              if not m.group().startswith(("#", "//"))]
    states: list[TextState] = []
    i = 0
    while i < len(tokens):
        word, off = tokens[i]
        if word in "{}":
            problem("textform-syntax", f"expected a state name, found '{word}'", off)
            i += 1
            continue
        if not _NAME.match(word):
            problem("textform-syntax", f"'{word}' is not a valid state name "
                    "(a letter or _ then letters, digits, _)", off)
        line, col = _line_col(text, off)
        state = TextState(word, line, col)
        i += 1
        if i >= len(tokens) or tokens[i][0] != "{":
            where = tokens[i][1] if i < len(tokens) else len(text)
            found = f"'{tokens[i][0]}'" if i < len(tokens) else "the end of the file"
            problem("textform-syntax", f"expected '{{' after state '{word}', found {found}", where)
            if i < len(tokens) and tokens[i][0] == "}":
                i += 1
                states.append(state)
                continue
            while i < len(tokens) and _line_col(text, tokens[i][1])[0] == line:
                i += 1              # resynchronise on the next line
            continue
        i += 1
        pair: list[tuple[str, int]] = []
        closed = False
        while i < len(tokens):
            tok, toff = tokens[i]
            if tok == "}":
                closed = True
                i += 1
                break
            if tok == "{":
                if len(pair) == 1:
                    # `a { X b  c { ...`: the word before '{' is the next state's name.
                    problem("textform-syntax", f"state '{word}' is not closed: missing '}}' "
                            f"before '{pair[0][0]}'", pair[0][1])
                    i -= 1
                    pair = []
                    break
                problem("textform-syntax", "unexpected '{' inside a state's braces", toff)
                i += 1
                continue
            if not _NAME.match(tok):
                problem("textform-syntax", f"'{tok}' is not a valid name", toff)
            pair.append((tok, toff))
            if len(pair) == 2:
                (ev, _), (target, targ_off) = pair
                tl, tc = _line_col(text, targ_off)
                state.transitions.append(Transition(ev, target, tl, tc))
                pair = []
            i += 1
        else:
            if not closed:
                problem("textform-syntax", f"state '{word}' is not closed: missing '}}'", len(text))
        if pair:
            problem("textform-syntax", f"event '{pair[0][0]}' has no target state "
                    "(pairs of EVENT target)", pair[0][1])
        states.append(state)

    seen: dict[str, TextState] = {}
    for s in states:
        if s.name in seen:
            first = seen[s.name]
            diags.append(Diagnostic(code="textform-duplicate-state", file=file, line=s.line, column=s.column,
                                    message=f"state '{s.name}' is defined twice (first at line {first.line})"))
        else:
            seen[s.name] = s
    for s in states:
        for t in s.transitions:
            if t.target not in seen:
                close = difflib.get_close_matches(t.target, list(seen), n=1)
                diags.append(Diagnostic(
                    code="textform-unknown-state", file=file, line=t.line, column=t.column,
                    message=f"'{s.name}' goes to '{t.target}' on {t.event}, but no state '{t.target}' is defined",
                    hint=f"did you mean '{close[0]}'?" if close else None))
    if not states and not diags:
        diags.append(Diagnostic(code="textform-syntax", file=file, line=1, column=1,
                                message="no states: expected lines like `stand { JUMP_PRESS crouch }`"))
    if diags:
        raise GraphError(sorted(diags, key=lambda d: (d.line, d.column)))
    return TextMachine(name=name, states=states, file=file)


def read_text_machine(path: str | os.PathLike) -> TextMachine:
    """Parse a text-form file; the machine is named after the file (``jump.txt`` → jump)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise GraphError(Diagnostic(code="textform-unreadable", file=str(path),
                                    message=f"cannot read the file: {exc.strerror or exc}")) from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise GraphError(Diagnostic(code="textform-syntax", file=str(path), offset=exc.start,
                                    message="the file is not UTF-8 text")) from None
    return parse_text_machine(text, file=str(path), name=machine_name(p.stem))


def machine_name(stem: str) -> str:
    """A valid name from a file stem (``jump-complex`` → ``jump_complex``)."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", stem) or "machine"
    return name if re.match(r"[A-Za-z_]", name) else "m_" + name


# -- to a document -------------------------------------------------------------------------------

def find_clips(machine: TextMachine, clip_dir: Path) -> dict[str, Path]:
    """The clip file of each state in `clip_dir` (by name); raises `MissingClips` naming
    every state without one."""
    found: dict[str, Path] = {}
    missing: list[Diagnostic] = []
    try:
        available = sorted(p.name for p in clip_dir.iterdir())
    except OSError:
        available = []
    for s in machine.states:
        for suffix in CLIP_SUFFIXES:
            candidate = clip_dir / f"{s.name}{suffix}"
            if candidate.is_file():
                found[s.name] = candidate
                break
        else:
            close = difflib.get_close_matches(f"{s.name}.anim", available, n=1)
            missing.append(Diagnostic(
                code="convert-missing-clip", file=machine.file or str(clip_dir), line=s.line, column=s.column,
                message=f"state '{s.name}' needs a clip file '{s.name}.anim' (or .bvh/.gltf/.glb) in {clip_dir}",
                hint=f"did you mean '{close[0]}'?" if close else None))
    if missing:
        raise MissingClips(missing)
    return found


def to_document(machine: TextMachine, *, rig: str | None = None,
                clips: Mapping[str, str] | None = None) -> dict:
    """The document (plain data, key order as written) for `machine`. `rig` and `clips`
    are the references to write (paths relative to the output file); placeholders when
    None."""
    clip_refs = dict(clips) if clips is not None else {s.name: f"clips/{s.name}.anim" for s in machine.states}
    states: dict[str, dict] = {}
    for s in machine.states:
        body: dict = {"clip": s.name}
        if s.left_by_end:
            body["end"] = "event"
        if not s.transitions:
            body["final"] = True
        states[s.name] = body
    transitions = [{"from": s.name, "on": t.event, "to": t.target}
                   for s in machine.states for t in s.transitions]
    doc: dict = {"graphrt": 1, "name": machine.name, "rig": rig if rig is not None else "rig.skel",
                 "clips": {s.name: {"source": clip_refs[s.name]} for s in machine.states}}
    events = machine.events()
    if events:
        doc["events"] = events
    doc["nodes"] = {"main": {"type": "state_machine", "machine": machine.name}}
    doc["output"] = "main"
    doc["machines"] = {machine.name: {"initial": machine.initial, "states": states,
                                      "transitions": transitions}}
    return doc


# -- YAML writing ------------------------------------------------------------------------------------

_PLAIN = re.compile(r"[A-Za-z_./][A-Za-z0-9_./-]*\Z")
# Words a YAML 1.1 or 1.2 reader could take for something other than a string.
_RESERVED = {"y", "n", "yes", "no", "on", "off", "true", "false", "null", "nan", "inf", "~"}


def _scalar(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    text = str(value)
    if _PLAIN.match(text) and text.lower() not in _RESERVED and not text.startswith((".inf", ".nan")):
        return text
    return json.dumps(text)        # a JSON string is a valid double-quoted YAML scalar


def _key(key: str) -> str:
    # Keys of the format (`on`, `from`, ...) stay bare: graphrt reads YAML keys with the
    # 1.2 core schema, where `on` is a string; names used as keys are quoted when needed.
    return key if key in ("on", "from", "to") else _scalar(key)


def _flow(mapping: Mapping) -> str:
    return "{" + ", ".join(f"{_key(k)}: {_scalar(v)}" for k, v in mapping.items()) + "}"


def dump_yaml(doc: Mapping, *, schema_ref: str | None = None, header: str | None = None) -> str:
    """YAML text of a converted document: block style for sections, flow style for the
    small mappings (clip specs, states, transitions), so it reads like a hand-written file."""
    lines: list[str] = []
    if schema_ref:
        lines.append(f"# yaml-language-server: $schema={schema_ref}")
    if header:
        lines += [f"# {h}" if h else "#" for h in header.splitlines()]
    for key, value in doc.items():
        if key in ("clips", "nodes"):
            lines.append(f"{key}:")
            lines += [f"  {_scalar(k)}: {_flow(v)}" for k, v in value.items()]
        elif key == "events":
            lines.append(f"events: [{', '.join(_scalar(e) for e in value)}]")
        elif key == "machines":
            lines.append("machines:")
            for name, m in value.items():
                lines.append(f"  {_scalar(name)}:")
                lines.append(f"    initial: {_scalar(m['initial'])}")
                lines.append("    states:")
                lines += [f"      {_scalar(k)}: {_flow(v)}" for k, v in m["states"].items()]
                if m["transitions"]:
                    lines.append("    transitions:")
                    lines += [f"      - {_flow(t)}" for t in m["transitions"]]
                else:
                    lines.append("    transitions: []")
        else:
            lines.append(f"{key}: {_scalar(value)}")
    return "\n".join(lines) + "\n"


def schema_reference(output: Path | None) -> str:
    """Where the modeline points: the relative path to the ``schemas/graph.schema.json``
    of the repository containing the output (found by walking up from it), else the
    absolute path of the schema beside this graphrt checkout, else the conventional
    relative path."""
    start = (output.resolve().parent if output is not None else Path.cwd().resolve())
    for folder in (start, *start.parents):
        schema = folder / "schemas" / "graph.schema.json"
        if schema.is_file():
            return Path(os.path.relpath(schema, start)).as_posix()
    here = Path(__file__).resolve().parents[2] / "schemas" / "graph.schema.json"
    if here.is_file():
        return here.as_posix()
    return "schemas/graph.schema.json"


def relative_ref(target: Path, output_dir: Path) -> str:
    """`target` as written in a document stored in `output_dir` (POSIX separators):
    relative, unless the two share no folder but the filesystem root (then absolute)."""
    target, output_dir = target.resolve(), output_dir.resolve()
    if os.path.commonpath([target, output_dir]) == target.anchor:
        return target.as_posix()
    return Path(os.path.relpath(target, output_dir)).as_posix()
