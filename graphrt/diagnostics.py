"""Problems as values: every error or warning graphrt reports is a `Diagnostic`.

Loaders, the document reader and the validator never glue strings together: they
build `Diagnostic` records (file, line, column, document path, stable code) and raise
them in a `GraphrtError` subclass, so that the CLI, the JSON output and the tests all
read the same fields.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Iterable, Sequence


class Severity(str, Enum):
    ERROR = "error"
    WARNING = "warning"


@dataclass(frozen=True)
class Diagnostic:
    """One problem found in an input.

    `code` is stable (documented in docs/validation-codes.md); `path` is the location
    inside the document as a tuple of keys/indices, e.g. ``("machines", "jump",
    "transitions", 3, "to")``; `line`/`column` are 1-based, 0 when unknown; for binary
    files `offset` is a byte offset instead.
    """

    code: str
    message: str
    severity: Severity = Severity.ERROR
    file: str | None = None
    line: int = 0
    column: int = 0
    path: tuple[str | int, ...] = ()
    hint: str | None = None
    offset: int | None = None

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def path_str(self) -> str:
        """The document path in dotted form: ``machines.jump.transitions[3].to``."""
        out = ""
        for part in self.path:
            if isinstance(part, int):
                out += f"[{part}]"
            else:
                out += ("." if out else "") + str(part)
        return out

    def format(self) -> str:
        """``file:line:col: error[code]: message (hint)`` — the text form of the CLI."""
        where = self.file or "<input>"
        if self.line:
            where += f":{self.line}:{self.column or 1}"
        elif self.offset is not None:
            where += f":@{self.offset}"
        text = f"{where}: {self.severity.value}[{self.code}]: {self.message}"
        if self.hint:
            text += f" ({self.hint})"
        return text

    def to_dict(self) -> dict:
        return {
            "code": self.code,
            "severity": self.severity.value,
            "message": self.message,
            "file": self.file,
            "line": self.line,
            "column": self.column,
            "path": self.path_str(),
            "hint": self.hint,
        }

    def __str__(self) -> str:  # pragma: no cover - convenience
        return self.format()


class GraphrtError(Exception):
    """Base of graphrt's exceptions: carries the list of problems in `.errors`."""

    def __init__(self, errors: Sequence[Diagnostic] | Diagnostic):
        if isinstance(errors, Diagnostic):
            errors = [errors]
        self.errors: list[Diagnostic] = list(errors)
        super().__init__("\n".join(d.format() for d in self.errors) or self.__class__.__name__)


class FormatError(GraphrtError):
    """A rig, clip or skin file could not be read (`.skel`, `.anim`, `.skin`, BVH, glTF)."""


class GraphError(GraphrtError):
    """A graph document is invalid; `.errors` lists every problem found (errors and warnings)."""


def format_error(file: str | None, message: str, *, code: str, line: int = 0, column: int = 0,
                 offset: int | None = None, path: tuple = (), hint: str | None = None) -> FormatError:
    """Shorthand for loaders: one `FormatError` with one diagnostic."""
    return FormatError(Diagnostic(code=code, message=message, file=file, line=line, column=column,
                                  offset=offset, path=path, hint=hint))


def errors_only(diags: Iterable[Diagnostic]) -> list[Diagnostic]:
    return [d for d in diags if d.is_error]
