"""Expressions as the validator sees them: parsed once, checked against a document's
parameters, with results cached across documents.

The language itself (grammar, types, evaluation) is `graphrt.document.expr`. This module
adds what validation needs on top: the set of names an expression reads (for the DAG's
value edges), and a cached check whose problems carry the 0-based offset inside the
expression text, so the validator can map them into the file through `Marks.within`.
Validating a thousand copies of one graph parses each distinct expression once.
"""
from __future__ import annotations

from functools import lru_cache
from typing import Any, Mapping

from ..document import expr as E
from ..document.limits import DEFAULT_LIMITS, Limits

Problem = tuple[str, "str | None", "int | None", "str | None"]   # code, message, offset, hint


@lru_cache(maxsize=65536, typed=True)
def _parse(source: Any, limits: Limits) -> "E.Expr | E.ExprError":
    try:
        return E.parse(source, limits)
    except E.ExprError as exc:
        return exc


def parsed(source: Any, limits: Limits = DEFAULT_LIMITS) -> "E.Expr | E.ExprError":
    """The tree of an expression as written (number, bool or string), or its `ExprError`."""
    return _parse(source, limits)


def _names(tree: "E.Expr", out: set[str]) -> None:
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, E.Name):
            out.add(node.name)
        elif isinstance(node, E.Unary):
            stack.append(node.operand)
        elif isinstance(node, E.Binary):
            stack += (node.left, node.right)
        elif isinstance(node, E.Call):
            stack += node.args


@lru_cache(maxsize=65536, typed=True)
def _names_read(source: Any) -> frozenset[str] | None:
    tree = _parse(source, DEFAULT_LIMITS)
    if isinstance(tree, E.ExprError):
        return None
    out: set[str] = set()
    _names(tree, out)
    return frozenset(out)


def names_read(source: Any) -> frozenset[str]:
    """Variable names (parameters, time_in_state, phase) an expression reads; empty when
    it does not parse."""
    return _names_read(source) or frozenset()


def names_or_none(source: Any) -> frozenset[str] | None:
    """Like `names_read`, but None when the expression does not parse."""
    return _names_read(source)


def environment(parameters: Mapping[str, Any]) -> tuple[tuple[str, str], ...]:
    """The names an expression may read in a document, as a hashable (name, type) tuple:
    its parameters plus the machine values (their context is checked separately)."""
    env = dict(E.MACHINE_NAMES)
    env.update({name: p.type for name, p in parameters.items()})
    return tuple(sorted(env.items()))


def _check(source: Any, expected: str, env: tuple[tuple[str, str], ...], limits: Limits) -> tuple[Problem, ...]:
    tree = _parse(source, limits)
    if isinstance(tree, E.ExprError):
        return ((tree.code, tree.message, tree.offset if isinstance(source, str) else None, tree.hint),)
    _kind, diags = E.check(tree, dict(env), None if expected == "any" else expected)
    offset_ok = isinstance(source, str)
    return tuple((d.code, d.message, (d.column - 1) if offset_ok and d.column else None, d.hint) for d in diags)


class Checker:
    """Cached checks for one set of names (a document's parameters) and limits: a
    thousand documents with the same parameters share one checker and its results."""

    def __init__(self, env: tuple[tuple[str, str], ...], limits: Limits):
        self.env = env
        self.limits = limits
        self._results: dict[tuple[Any, type, str], tuple[Problem, ...]] = {}

    def problems(self, source: Any, expected: str) -> tuple[Problem, ...]:
        key = (source, type(source), expected)      # type: 1, 1.0 and True are equal keys otherwise
        found = self._results.get(key)
        if found is None:
            if len(self._results) > 65536:
                self._results.clear()
            found = self._results[key] = _check(source, expected, self.env, self.limits)
        return found

    def check_value(self, source: Any, expected: str, node_names: "set[str] | frozenset[str]") -> list[Problem]:
        """Problems of one value: (code, message, offset in the text or None, hint).

        An unknown name that is a node of the consumer's graph comes back with message
        None: the DAG reports it as a `port-type` problem (a pose where a value belongs)."""
        out = []
        for code, message, offset, hint in self.problems(source, expected):
            if code == "unknown-name" and node_names and message and _quoted_name(message) in node_names:
                out.append((code, None, offset, hint))
            else:
                out.append((code, message, offset, hint))
        return out


@lru_cache(maxsize=256)
def checker(env: tuple[tuple[str, str], ...], limits: Limits = DEFAULT_LIMITS) -> Checker:
    """The shared `Checker` for `env` (see `environment`) and `limits`."""
    return Checker(env, limits)


def check_value(source: Any, expected: str, env: tuple[tuple[str, str], ...], node_names: "set[str] | frozenset[str]",
                limits: Limits = DEFAULT_LIMITS) -> list[Problem]:
    """`Checker.check_value` through the shared checker for `env` and `limits`."""
    return checker(env, limits).check_value(source, expected, node_names)


def _quoted_name(message: str) -> str | None:
    # E.check words it "unknown name 'x'"
    start = message.find("'")
    end = message.find("'", start + 1)
    return message[start + 1:end] if 0 <= start < end else None


def name_offset(source: Any, names: "set[str] | frozenset[str]") -> int | None:
    """0-based offset in the text of the first (leftmost) use of any of `names`."""
    if not isinstance(source, str):
        return None
    tree = _parse(source, DEFAULT_LIMITS)
    if isinstance(tree, E.ExprError):
        return None
    best = None
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, E.Name):
            if node.name in names and (best is None or node.offset < best):
                best = node.offset
        elif isinstance(node, E.Unary):
            stack.append(node.operand)
        elif isinstance(node, E.Binary):
            stack += (node.left, node.right)
        elif isinstance(node, E.Call):
            stack += node.args
    return best
