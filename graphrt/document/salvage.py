"""Salvage: the part of a rejected document that the semantic checks can still judge.

When the models reject a document, the reader reports the schema errors — and, so that
one run lists every problem, `salvage` builds a *partial* `GraphDocument` from what the
schema could read (docs/validation.md, "Schema errors and the other checks"):

- an **unknown key** is ignored: the key is removed and nothing else is lost;
- any other error drops the **innermost entry** holding it: a node, a clip, a parameter,
  a mask, a subgraph, a state, a transition or a machine, or one of the optional
  top-level keys (`rig`, `mover`, `events`, `name`, …). A node with a wrong field is
  dropped whole, not guessed at;
- an error in `nodes:` or `output:` themselves (missing, wrong type) leaves no graph to
  check: there is no salvage.

Dropping can expose more schema errors (a subgraph whose every node was dropped has an
empty `nodes:`); those are consequences, not reported, and the loop drops their entries
in turn. The validator is told what was dropped (`Salvage.covers`) so a reference to a
dropped entry is not also reported as unknown, and checks that judge the document as a
whole (unused nodes, reachability, events) are skipped where an entry is missing.

Dropped transitions shift the indices of later ones; `Salvage.original_path` maps a path
of the partial document back to the file's, so diagnostics keep their true lines.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Iterable

from pydantic import ValidationError

from .models import GraphDocument

ANY = object()      # a pattern step matching any mapping key
INDEX = object()    # a pattern step matching any sequence index

ENTRY_PATTERNS: tuple[tuple, ...] = (
    ("nodes", ANY), ("graphs", ANY, "nodes", ANY), ("graphs", ANY), ("graphs",),
    ("clips", ANY), ("clips",), ("parameters", ANY), ("parameters",), ("masks", ANY), ("masks",),
    ("machines", ANY, "states", ANY), ("machines", ANY, "transitions", INDEX), ("machines", ANY),
    ("machines",), ("rig",), ("mover",), ("events",), ("name",), ("description",), ("$schema",),
)
"""Entries the salvage may drop (the longest one holding an error is dropped)."""

MAX_ROUNDS = 8      # each round drops at least one entry; nesting is at most 4 deep


@dataclass(frozen=True)
class Salvage:
    """A partial document and what was removed to make it.

    `dropped`: document paths (the file's indices) of the entries dropped;
    `ignored`: paths of the unknown keys removed;
    `kept`: list path -> the file's index of each item the partial document kept (only
    lists that lost items)."""

    document: GraphDocument
    dropped: tuple[tuple, ...] = ()
    ignored: tuple[tuple, ...] = ()
    kept: dict[tuple, tuple[int, ...]] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        """True when only unknown keys were removed: every entry was checked."""
        return not self.dropped

    def covers(self, path: tuple) -> bool:
        """True when the entry at `path` (file indices), or one holding it, was dropped."""
        path = tuple(path)
        return any(path[:len(d)] == d for d in self.dropped)

    def touched(self, prefix: tuple) -> bool:
        """True when something at or below `prefix` was dropped."""
        prefix = tuple(prefix)
        return any(d[:len(prefix)] == prefix or prefix[:len(d)] == d for d in self.dropped)

    def original_path(self, path: tuple) -> tuple:
        """`path` in the partial document → the same place in the file."""
        return _to_original(tuple(path), self.kept)


def salvage(data: Any, exc: ValidationError, locate: Callable[[dict], tuple]) -> Salvage | None:
    """The partial document of `data`, which the models rejected with `exc` (see the
    module docstring), or None when no graph is left to check. `locate` turns one of
    pydantic's errors into its document path (the reader's translation of ``loc``)."""
    work = data
    kept: dict[tuple, list[int]] = {}
    dropped: list[tuple] = []
    ignored: list[tuple] = []
    for _round in range(MAX_ROUNDS):
        targets: list[tuple[tuple, bool]] = []      # (path in `work`, is an unknown key)
        for err in exc.errors(include_url=False):
            path = locate(err)
            if err["type"] == "extra_forbidden":
                targets.append((path, True))
                continue
            entry = _entry_of(path)
            if entry is None:
                return None                        # `nodes:` or `output:` itself is wrong
            targets.append((entry, False))
        for path, unknown in _outermost(targets):
            original = _to_original(path, {k: tuple(v) for k, v in kept.items()})
            (ignored if unknown else dropped).append(original)
            work = _mark_gone(work, path)
        work = _compact(work, (), kept)
        try:
            document = GraphDocument.model_validate(work)
        except ValidationError as again:
            exc = again
            continue
        return Salvage(document, tuple(dict.fromkeys(dropped)), tuple(dict.fromkeys(ignored)),
                       {k: tuple(v) for k, v in kept.items()})
    return None


def _matches(path: tuple, pattern: tuple) -> bool:
    if len(path) != len(pattern):
        return False
    for step, want in zip(path, pattern):
        if want is ANY:
            if not isinstance(step, str):
                return False
        elif want is INDEX:
            if not isinstance(step, int):
                return False
        elif step != want:
            return False
    return True


def _entry_of(path: tuple) -> tuple | None:
    """The longest droppable entry holding `path`, or None."""
    for n in range(len(path), 0, -1):
        prefix = path[:n]
        if any(_matches(prefix, p) for p in ENTRY_PATTERNS):
            return prefix
    return None


def _outermost(targets: Iterable[tuple[tuple, bool]]) -> list[tuple[tuple, bool]]:
    """Unique targets, without those inside another target (dropping the outer suffices)."""
    unique = list(dict.fromkeys(targets))
    paths = [p for p, _u in unique]
    return [(p, u) for p, u in unique
            if not any(q != p and p[:len(q)] == q for q in paths)]


class _Gone:
    """Stands for a dropped list item until the list is compacted."""


GONE = _Gone()


def _mark_gone(root: Any, path: tuple) -> Any:
    """`root` with the item at `path` removed (a mapping key) or marked `GONE` (a list
    item), copying the containers along the path: YAML aliases share values, and the
    parsed data stays as it was read."""
    if not path:
        return root
    head, rest = path[0], path[1:]
    if isinstance(root, dict) and head in root:
        copy = dict(root)
        if rest:
            copy[head] = _mark_gone(root[head], rest)
        else:
            del copy[head]
        return copy
    if isinstance(root, list) and isinstance(head, int) and 0 <= head < len(root):
        copy = list(root)
        copy[head] = _mark_gone(root[head], rest) if rest else GONE
        return copy
    return root            # the path runs past the data (a missing key): nothing to remove


def _compact(value: Any, path: tuple, kept: dict[tuple, list[int]]) -> Any:
    """Remove `GONE` items from lists, recording for each list which of the file's items
    remain (composed with earlier rounds' removals)."""
    if isinstance(value, dict):
        changed = {k: _compact(v, path + (k,), kept) for k, v in value.items()}
        return changed if any(changed[k] is not value[k] for k in value) else value
    if isinstance(value, list):
        if any(v is GONE for v in value):
            original = _to_original(path, {k: tuple(v) for k, v in kept.items()})
            before = kept.get(original, list(range(len(value))))
            kept[original] = [before[i] for i, v in enumerate(value) if v is not GONE]
            value = [v for v in value if v is not GONE]
        changed = [_compact(v, path + (i,), kept) for i, v in enumerate(value)]
        return changed if any(a is not b for a, b in zip(changed, value)) else value
    return value


def _to_original(path: tuple, kept: dict[tuple, tuple[int, ...]]) -> tuple:
    if not kept:
        return path
    out: list = []
    for step in path:
        if isinstance(step, int):
            indices = kept.get(tuple(out))
            if indices is not None and 0 <= step < len(indices):
                step = indices[step]
        out.append(step)
    return tuple(out)


__all__ = ["Salvage", "salvage", "ENTRY_PATTERNS"]
