"""The expression language of graph documents (grammar and semantics: docs/expressions.md).

Expressions drive blend factors, rates and conditions: ``t: "clamp((speed - 1.4) / 2, 0, 1)"``,
``when: "speed < 0.1 and not armed"``. They are never handed to Python's `eval`: text is
tokenised, parsed by recursive descent into a small frozen tree (`Expr`), checked against
the names in scope (`check`), and compiled into a tree of numpy closures
(`compile_expr`) that evaluates a whole batch of instances per call.

Three stages, three kinds of result:

- `parse(text)` → `Expr`, or raises `ExprError` (code, message, 0-based `offset`);
- `check(expr, names)` → ``(type, diagnostics)``: unknown names and functions, arity,
  numbers mixed with booleans; each diagnostic's `column` is 1-based *within the
  expression text* (`locate` turns it into a file position through `Marks`);
- `compile_expr(expr)` → `Evaluator`: ``evaluator(env)`` maps name → array (B,) or scalar
  to an array; constant subtrees are folded at compile time.

Types are ``"float"`` and ``"bool"``; ``"int"`` parameters are numbers (``"float"``).
"""
from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Any, Callable, Mapping, Sequence, Union

import numpy as np

from ..diagnostics import Diagnostic, Severity
from .limits import DEFAULT_LIMITS, Limits

# -- the tree ------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Const:
    """A number (always float) or a boolean."""

    value: float | bool
    offset: int = 0


@dataclass(frozen=True, slots=True)
class Name:
    """A parameter (or, inside a machine, `time_in_state` / `phase`)."""

    name: str
    offset: int = 0


@dataclass(frozen=True, slots=True)
class Unary:
    """``-x``, ``+x`` or ``not x``."""

    op: str
    operand: "Expr"
    offset: int = 0


@dataclass(frozen=True, slots=True)
class Binary:
    """``a OP b`` for arithmetic, comparison and ``and``/``or``; `offset` is the operator's."""

    op: str
    left: "Expr"
    right: "Expr"
    offset: int = 0


@dataclass(frozen=True, slots=True)
class Call:
    """``func(arg, …)``; `offset` is the function name's."""

    func: str
    args: tuple["Expr", ...]
    offset: int = 0


Expr = Union[Const, Name, Unary, Binary, Call]

ARITHMETIC = ("+", "-", "*", "/", "%", "**")
COMPARISONS = ("<", "<=", ">", ">=", "==", "!=")
LOGIC = ("and", "or")
KEYWORDS = frozenset(("and", "or", "not", "true", "false"))

FUNCTIONS: dict[str, tuple[int, int | None, str]] = {
    "clamp": (3, 3, "x, lo, hi"),
    "min": (2, None, "a, b, …"),
    "max": (2, None, "a, b, …"),
    "abs": (1, 1, "x"),
    "lerp": (3, 3, "t, a, b"),
    "smoothstep": (3, 3, "e0, e1, x"),
}
"""Function name -> (fewest arguments, most (None: any), argument names). All numeric."""

MACHINE_NAMES: dict[str, str] = {"time_in_state": "float", "phase": "float"}
"""Names every expression inside a state machine may use, with their types."""


class ExprError(Exception):
    """An expression that does not parse (or compile); `offset` is 0-based in the text."""

    def __init__(self, code: str, message: str, offset: int = 0, hint: str | None = None):
        super().__init__(message)
        self.code = code
        self.message = message
        self.offset = offset
        self.hint = hint

    @property
    def column(self) -> int:
        """1-based column within the expression text."""
        return self.offset + 1

    def to_diagnostic(self) -> Diagnostic:
        return Diagnostic(self.code, self.message, column=self.column, hint=self.hint)


# -- tokens --------------------------------------------------------------------------------

_TOKEN = re.compile(r"""
    (?P<ws>\s+)
  | (?P<number>(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>\*\*|<=|>=|==|!=|&&|\|\||[-+*/%<>(),!=])
""", re.VERBOSE)

_WRONG_OPS = {"&&": ("and", "use `and`"), "||": ("or", "use `or`"), "!": ("not", "use `not`"),
              "=": ("==", "use `==` to compare")}


def _tokenise(text: str) -> list[tuple[str, str, int]]:
    tokens: list[tuple[str, str, int]] = []
    pos, n = 0, len(text)
    while pos < n:
        m = _TOKEN.match(text, pos)
        if m is None:
            raise ExprError("expr-syntax", f"unexpected character {text[pos]!r}", pos)
        kind = m.lastgroup
        value = m.group()
        if kind == "op" and value in _WRONG_OPS:
            raise ExprError("expr-syntax", f"{value!r} is not an operator here",
                            pos, _WRONG_OPS[value][1])
        if kind == "number" and m.end() < n and (text[m.end()].isalpha() or text[m.end()] == "_"):
            raise ExprError("expr-syntax", f"a number cannot run into a name: "
                                           f"{text[pos:m.end() + 1]!r}", pos,
                            "put an operator between them, e.g. `2 * speed`")
        if kind != "ws":
            tokens.append(("keyword" if kind == "name" and value in KEYWORDS else kind,
                           value, pos))
        pos = m.end()
    tokens.append(("end", "", n))
    return tokens


# -- parser --------------------------------------------------------------------------------

class _Parser:
    """Recursive descent, one method per precedence level (docs/expressions.md)."""

    def __init__(self, text: str, limits: Limits):
        self.text = text
        self.tokens = _tokenise(text)
        self.i = 0
        self.depth = 0
        self.max_depth = limits.max_expression_depth

    # helpers
    def peek(self) -> tuple[str, str, int]:
        return self.tokens[self.i]

    def take(self) -> tuple[str, str, int]:
        token = self.tokens[self.i]
        self.i += 1
        return token

    def at(self, *values: str) -> bool:
        kind, value, _ = self.tokens[self.i]
        return kind in ("op", "keyword") and value in values

    def enter(self, offset: int) -> None:
        self.depth += 1
        if self.depth > self.max_depth:
            raise ExprError("expr-too-long", f"expression nested deeper than {self.max_depth}",
                            offset)

    # grammar
    def parse(self) -> Expr:
        expr = self.or_()
        kind, value, offset = self.peek()
        if kind != "end":
            if value == ")":
                raise ExprError("expr-syntax", "unmatched ')'", offset)
            if kind in ("name", "number") or value == "(":
                raise ExprError("expr-syntax", f"expected an operator before {value!r}", offset)
            raise ExprError("expr-syntax", f"unexpected {value!r}", offset)
        return expr

    def or_(self) -> Expr:
        self.enter(self.peek()[2])
        left = self.and_()
        while self.at("or"):
            offset = self.take()[2]
            left = Binary("or", left, self.and_(), offset)
        self.depth -= 1
        return left

    def and_(self) -> Expr:
        left = self.not_()
        while self.at("and"):
            offset = self.take()[2]
            left = Binary("and", left, self.not_(), offset)
        return left

    def not_(self) -> Expr:
        if self.at("not"):
            offset = self.take()[2]
            self.enter(offset)
            operand = self.not_()
            self.depth -= 1
            return Unary("not", operand, offset)
        return self.comparison()

    def comparison(self) -> Expr:
        left = self.sum()
        if self.at(*COMPARISONS):
            _, op, offset = self.take()
            left = Binary(op, left, self.sum(), offset)
            if self.at(*COMPARISONS):
                raise ExprError("expr-syntax", "comparisons do not chain", self.peek()[2],
                                "write `a < b and b < c`")
        return left

    def sum(self) -> Expr:
        left = self.term()
        while self.at("+", "-"):
            _, op, offset = self.take()
            left = Binary(op, left, self.term(), offset)
        return left

    def term(self) -> Expr:
        left = self.unary()
        while self.at("*", "/", "%"):
            _, op, offset = self.take()
            left = Binary(op, left, self.unary(), offset)
        return left

    def unary(self) -> Expr:
        if self.at("-", "+"):
            _, op, offset = self.take()
            self.enter(offset)
            operand = self.unary()
            self.depth -= 1
            return Unary(op, operand, offset)
        return self.power()

    def power(self) -> Expr:
        base = self.atom()
        if self.at("**"):
            offset = self.take()[2]
            self.enter(offset)
            exponent = self.unary()          # right-associative: 2 ** 3 ** 2 = 2 ** 9
            self.depth -= 1
            return Binary("**", base, exponent, offset)
        return base

    def atom(self) -> Expr:
        kind, value, offset = self.take()
        if kind == "number":
            return Const(float(value), offset)
        if kind == "keyword" and value in ("true", "false"):
            return Const(value == "true", offset)
        if kind == "name":
            if self.at("("):
                return self.call(value, offset)
            if value in ("True", "False"):
                raise ExprError("expr-syntax", f"{value!r} is not a value here", offset,
                                f"booleans are written `{value.lower()}`")
            return Name(value, offset)
        if value == "(":
            inner = self.or_()
            if not self.at(")"):
                raise ExprError("expr-syntax", f"expected ')' to close '(' at column {offset + 1}",
                                self.peek()[2])
            self.take()
            return inner
        if kind == "end":
            raise ExprError("expr-syntax", "the expression ends too soon" if self.text.strip()
                            else "empty expression", offset)
        raise ExprError("expr-syntax", f"expected a value, got {value!r}", offset)

    def call(self, func: str, offset: int) -> Expr:
        self.take()                                    # "("
        self.enter(offset)
        args: list[Expr] = []
        if not self.at(")"):
            args.append(self.or_())
            while self.at(","):
                self.take()
                args.append(self.or_())
        if not self.at(")"):
            raise ExprError("expr-syntax", f"expected ',' or ')' in the call of {func}",
                            self.peek()[2])
        self.take()
        self.depth -= 1
        return Call(func, tuple(args), offset)


def parse(source: str | float | int | bool, limits: Limits = DEFAULT_LIMITS) -> Expr:
    """Parse an expression as written in a document: a number, a bool, or a string.

    Raises `ExprError` with the 0-based `offset` of the problem in the string.
    """
    if isinstance(source, bool):
        return Const(source)
    if isinstance(source, (int, float)):
        return Const(float(source))
    if not isinstance(source, str):
        raise ExprError("expr-type", f"an expression is a number, a boolean or a string, "
                                     f"not {type(source).__name__}")
    if len(source) > limits.max_expression:
        raise ExprError("expr-too-long", f"expression of {len(source):,} characters; the "
                                         f"limit is {limits.max_expression:,}")
    return _Parser(source, limits).parse()


# -- checking ------------------------------------------------------------------------------

def check(expr: Expr, names: Mapping[str, str], expected: str | None = None
          ) -> tuple[str | None, list[Diagnostic]]:
    """Type-check `expr` against `names` (name → "float" | "int" | "bool").

    Returns the expression's type ("float" or "bool"; None when it cannot be known) and
    the problems found, each with `column` 1-based within the expression text. With
    `expected`, a result of the other type is an `expr-type` error.
    """
    problems: list[Diagnostic] = []
    kind = _check(expr, names, problems)
    if expected is not None and kind is not None and _norm(expected) != kind:
        want = "a boolean (true/false)" if _norm(expected) == "bool" else "a number"
        got = "a boolean" if kind == "bool" else "a number"
        problems.append(Diagnostic("expr-type", f"expected {want}; this expression is {got}",
                                   column=_offset(expr) + 1))
    return kind, problems


def _norm(kind: str) -> str:
    return "bool" if kind == "bool" else "float"


def _offset(expr: Expr) -> int:
    """Offset of the leftmost character of `expr` (operators point at themselves)."""
    while isinstance(expr, Binary):
        expr = expr.left
    return expr.offset


def _check(expr: Expr, names: Mapping[str, str], out: list[Diagnostic]) -> str | None:
    if isinstance(expr, Const):
        return "bool" if isinstance(expr.value, bool) else "float"
    if isinstance(expr, Name):
        kind = names.get(expr.name)
        if kind is not None:
            return _norm(kind)
        if expr.name in MACHINE_NAMES:
            out.append(Diagnostic("unknown-name", f"{expr.name!r} exists only inside a state "
                                                  "machine", column=expr.offset + 1))
            return MACHINE_NAMES[expr.name]
        if expr.name in FUNCTIONS:
            out.append(Diagnostic("unknown-name", f"{expr.name!r} is a function: call it",
                                  column=expr.offset + 1,
                                  hint=f"{expr.name}({FUNCTIONS[expr.name][2]})"))
            return None
        match = difflib.get_close_matches(expr.name, list(names), n=1, cutoff=0.6)
        out.append(Diagnostic("unknown-name", f"unknown name {expr.name!r}",
                              column=expr.offset + 1,
                              hint=f"did you mean {match[0]!r}?" if match else
                              ("no parameters are declared" if not names else None)))
        return None
    if isinstance(expr, Unary):
        inner = _check(expr.operand, names, out)
        want = "bool" if expr.op == "not" else "float"
        _want(inner, want, f"`{expr.op}`", expr.offset, out)
        return want
    if isinstance(expr, Binary):
        left = _check(expr.left, names, out)
        right = _check(expr.right, names, out)
        if expr.op in LOGIC:
            _want(left, "bool", f"`{expr.op}`", _offset(expr.left), out)
            _want(right, "bool", f"`{expr.op}`", _offset(expr.right), out)
            return "bool"
        if expr.op in ("==", "!="):
            if left is not None and right is not None and left != right:
                out.append(Diagnostic("expr-type", f"`{expr.op}` compares a number with a "
                                                   "boolean", column=expr.offset + 1))
            return "bool"
        _want(left, "float", f"`{expr.op}`", _offset(expr.left), out)
        _want(right, "float", f"`{expr.op}`", _offset(expr.right), out)
        return "bool" if expr.op in COMPARISONS else "float"
    if isinstance(expr, Call):
        spec = FUNCTIONS.get(expr.func)
        if spec is None:
            match = difflib.get_close_matches(expr.func, list(FUNCTIONS), n=1, cutoff=0.5)
            out.append(Diagnostic("unknown-function", f"unknown function {expr.func!r}",
                                  column=expr.offset + 1,
                                  hint=f"did you mean {match[0]!r}?" if match else
                                  "functions: " + ", ".join(FUNCTIONS)))
            for arg in expr.args:
                _check(arg, names, out)
            return None
        fewest, most, arg_names = spec
        if len(expr.args) < fewest or (most is not None and len(expr.args) > most):
            count = str(fewest) if fewest == most else f"at least {fewest}"
            out.append(Diagnostic("expr-arity", f"{expr.func} takes {count} argument"
                                                f"{'s' if fewest != 1 else ''} ({arg_names}), "
                                                f"got {len(expr.args)}", column=expr.offset + 1))
        for arg in expr.args:
            _want(_check(arg, names, out), "float", expr.func, _offset(arg), out)
        return "float"
    raise TypeError(f"not an expression: {expr!r}")  # pragma: no cover


def _want(kind: str | None, want: str, where: str, offset: int, out: list[Diagnostic]) -> None:
    if kind is None or kind == want:
        return
    if want == "bool":
        out.append(Diagnostic("expr-type", f"{where} needs a boolean, got a number",
                              column=offset + 1, hint="compare it, e.g. `speed > 0`"))
    else:
        out.append(Diagnostic("expr-type", f"{where} needs a number, got a boolean",
                              column=offset + 1))


def check_value(value: Any, names: Mapping[str, str], expected: str | None = None, *,
                file: str | None = None, marks: Any = None, path: tuple = (),
                limits: Limits = DEFAULT_LIMITS) -> tuple[Expr | None, str | None, list[Diagnostic]]:
    """Parse and check one document value in place: the diagnostics point into the file.

    `marks` is the document's `Marks` and `path` the value's document path; returns
    ``(expr or None, type or None, diagnostics)``.
    """
    try:
        expr = parse(value, limits)
    except ExprError as exc:
        return None, None, locate([exc.to_diagnostic()], file=file, marks=marks, path=path)
    kind, problems = check(expr, names, expected)
    return expr, kind, locate(problems, file=file, marks=marks, path=path)


def locate(diagnostics: Sequence[Diagnostic], *, file: str | None, marks: Any,
           path: tuple) -> list[Diagnostic]:
    """Turn expression-relative columns into file line:column (via `Marks.within`)."""
    out = []
    for diag in diagnostics:
        line = column = 0
        if marks is not None:
            mark = marks.within(path, max(diag.column - 1, 0))
            line, column = mark.line, mark.column
        out.append(Diagnostic(diag.code, diag.message, diag.severity, file, line, column,
                              tuple(path), diag.hint))
    return out


# -- evaluation ----------------------------------------------------------------------------

Env = Mapping[str, Any]
_Fn = Callable[[Env], Any]


def _smoothstep(e0: Any, e1: Any, x: Any) -> Any:
    width = e1 - e0
    t = np.clip(np.true_divide(x - e0, width), 0.0, 1.0)
    t = np.where(width == 0, np.greater_equal(x, e0).astype(np.float64), t)
    return t * t * (3.0 - 2.0 * t)


_BINARY: dict[str, Callable[[Any, Any], Any]] = {
    "+": np.add, "-": np.subtract, "*": np.multiply, "/": np.true_divide, "%": np.mod,
    "**": np.float_power, "<": np.less, "<=": np.less_equal, ">": np.greater,
    ">=": np.greater_equal, "==": np.equal, "!=": np.not_equal, "and": np.logical_and,
    "or": np.logical_or,
}
_UNARY: dict[str, Callable[[Any], Any]] = {"-": np.negative, "+": np.positive,
                                           "not": np.logical_not}


def _reduce(ufunc: Any) -> Callable[..., Any]:
    def apply(*args: Any) -> Any:
        out = args[0]
        for arg in args[1:]:
            out = ufunc(out, arg)
        return out
    return apply


_CALLS: dict[str, Callable[..., Any]] = {
    "clamp": lambda x, lo, hi: np.minimum(np.maximum(x, lo), hi),
    "min": _reduce(np.minimum),
    "max": _reduce(np.maximum),
    "abs": np.abs,
    "lerp": lambda t, a, b: a + (b - a) * t,
    "smoothstep": _smoothstep,
}
_RISKY = frozenset(("/", "%", "**", "smoothstep"))   # may divide by zero: silence numpy


class Evaluator:
    """A compiled expression: ``evaluator(env)`` → array (or scalar, when every input is).

    `names` lists the inputs it reads; `constant` is its value when it reads none
    (`is_constant`). With ``batch=B`` the result is always an array of shape (B,).
    Numeric results are float64, conditions bool.
    """

    __slots__ = ("names", "constant", "is_constant", "kind", "_fn", "_risky", "source")

    def __init__(self, fn: _Fn, names: tuple[str, ...], constant: Any, is_constant: bool,
                 kind: str | None, risky: bool, source: Any = None):
        self._fn = fn
        self.names = names
        self.constant = constant
        self.is_constant = is_constant
        self.kind = kind
        self._risky = risky
        self.source = source

    def __call__(self, env: Env, batch: int | None = None) -> Any:
        if self.is_constant:
            value = self.constant
        elif self._risky:
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                value = self._fn(env)
        else:
            value = self._fn(env)
        if self.kind == "float" and getattr(value, "dtype", np.float64) != np.float64:
            value = np.asarray(value, dtype=np.float64)
        if batch is not None:
            value = np.asarray(value)
            if value.shape != (batch,):
                value = np.full(batch, value, dtype=np.bool_ if self.kind == "bool"
                                else value.dtype)
        return value

    def __repr__(self) -> str:
        inner = f"constant={self.constant!r}" if self.is_constant else f"names={self.names}"
        return f"Evaluator({self.source!r}, {inner})"


def compile_expr(expr: Expr | str | float | bool, limits: Limits = DEFAULT_LIMITS) -> Evaluator:
    """Compile an expression (a tree, or a value as written) into an `Evaluator`.

    The tree should have passed `check`; an unknown function raises `ExprError`.
    """
    source = expr if not isinstance(expr, (Const, Name, Unary, Binary, Call)) else None
    tree = parse(expr, limits) if source is not None else expr
    names: set[str] = set()
    risky = [False]
    fn, const = _compile(tree, names, risky)
    kind = _kind(tree)
    if const is not _DYNAMIC:
        value = const
        if isinstance(value, np.generic):
            value = value.item()
        if kind == "float":
            value = float(value)
        elif kind == "bool":
            value = bool(value)
        return Evaluator(fn, (), value, True, kind, False, source)
    return Evaluator(fn, tuple(sorted(names)), None, False, kind, risky[0], source)


def _kind(expr: Expr) -> str | None:
    """Structural result type: 'bool', 'float', or None for a bare name (as given)."""
    if isinstance(expr, Const):
        return "bool" if isinstance(expr.value, bool) else "float"
    if isinstance(expr, Name):
        return None
    if isinstance(expr, Unary):
        return "bool" if expr.op == "not" else "float"
    if isinstance(expr, Binary):
        return "bool" if expr.op in COMPARISONS or expr.op in LOGIC else "float"
    return "float"


_DYNAMIC = object()


def _constant_fn(value: Any) -> _Fn:
    return lambda env: value


def _compile(expr: Expr, names: set[str], risky: list[bool]) -> tuple[_Fn, Any]:
    """Closure for `expr` and its folded value (`_DYNAMIC` when it reads names)."""
    if isinstance(expr, Const):
        value = expr.value if isinstance(expr.value, bool) else np.float64(expr.value)
        return _constant_fn(value), value
    if isinstance(expr, Name):
        names.add(expr.name)
        key = expr.name

        def load(env: Env) -> Any:
            # Arithmetic is float64 throughout: int parameters are read as floats.
            value = env[key]
            dtype = getattr(value, "dtype", None)
            if dtype is not None:
                return value.astype(np.float64) if dtype.kind in "iu" else value
            return float(value) if type(value) is int else value
        return load, _DYNAMIC
    if isinstance(expr, Unary):
        op = _UNARY[expr.op]
        inner, const = _compile(expr.operand, names, risky)
        if const is not _DYNAMIC:
            return _fold(lambda: op(const))
        return (lambda env: op(inner(env))), _DYNAMIC
    if isinstance(expr, Binary):
        op = _BINARY[expr.op]
        left, lconst = _compile(expr.left, names, risky)
        right, rconst = _compile(expr.right, names, risky)
        if expr.op in _RISKY:
            risky[0] = True
        if lconst is not _DYNAMIC and rconst is not _DYNAMIC:
            return _fold(lambda: op(lconst, rconst))
        if rconst is not _DYNAMIC:
            return (lambda env: op(left(env), rconst)), _DYNAMIC
        if lconst is not _DYNAMIC:
            return (lambda env: op(lconst, right(env))), _DYNAMIC
        return (lambda env: op(left(env), right(env))), _DYNAMIC
    if isinstance(expr, Call):
        func = _CALLS.get(expr.func)
        spec = FUNCTIONS.get(expr.func)
        if func is None or spec is None:
            raise ExprError("unknown-function", f"unknown function {expr.func!r}", expr.offset)
        fewest, most, _ = spec
        if len(expr.args) < fewest or (most is not None and len(expr.args) > most):
            raise ExprError("expr-arity", f"{expr.func} takes {fewest} arguments", expr.offset)
        if expr.func in _RISKY:
            risky[0] = True
        parts = [_compile(arg, names, risky) for arg in expr.args]
        if all(c is not _DYNAMIC for _, c in parts):
            consts = [c for _, c in parts]
            return _fold(lambda: func(*consts))
        fns = tuple(f for f, _ in parts)
        if len(fns) == 1:
            only = fns[0]
            return (lambda env: func(only(env))), _DYNAMIC
        if len(fns) == 3:
            a, b, c = fns
            return (lambda env: func(a(env), b(env), c(env))), _DYNAMIC
        return (lambda env: func(*[f(env) for f in fns])), _DYNAMIC
    raise TypeError(f"not an expression: {expr!r}")  # pragma: no cover


def _fold(compute: Callable[[], Any]) -> tuple[_Fn, Any]:
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        value = compute()
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    return _constant_fn(value), value


def names(expr: Expr) -> frozenset[str]:
    """Every name `expr` reads (parameters, `time_in_state`, `phase`)."""
    found: set[str] = set()
    stack = [expr]
    while stack:
        node = stack.pop()
        if isinstance(node, Name):
            found.add(node.name)
        elif isinstance(node, Unary):
            stack.append(node.operand)
        elif isinstance(node, Binary):
            stack += (node.left, node.right)
        elif isinstance(node, Call):
            stack += node.args
    return frozenset(found)


def unparse(expr: Expr) -> str:
    """Text for `expr`, fully parenthesised (for messages, traces and tests)."""
    if isinstance(expr, Const):
        if isinstance(expr.value, bool):
            return "true" if expr.value else "false"
        return repr(float(expr.value))
    if isinstance(expr, Name):
        return expr.name
    if isinstance(expr, Unary):
        space = " " if expr.op == "not" else ""
        return f"({expr.op}{space}{unparse(expr.operand)})"
    if isinstance(expr, Binary):
        return f"({unparse(expr.left)} {expr.op} {unparse(expr.right)})"
    return f"{expr.func}({', '.join(unparse(a) for a in expr.args)})"


__all__ = [
    "Const", "Name", "Unary", "Binary", "Call", "Expr", "ExprError", "Evaluator", "FUNCTIONS",
    "MACHINE_NAMES", "KEYWORDS", "parse", "check", "names", "check_value", "locate", "compile_expr",
    "unparse",
]
