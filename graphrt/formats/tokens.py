"""Token reader shared by the CSE169 text formats (`.skel`, `.anim`, `.skin`).

The three formats are whitespace-separated words and braces. This reader splits a file
into tokens once, remembers each token's byte offset, and turns any problem into a
`FormatError` whose diagnostic names the file, the line and the column of the token
that was wrong and what was expected there.

Tolerated on purpose (the course files have them): CR/LF, lone CR and tab separators
(a CR is whitespace; lines are counted by LF), braces glued to words (`channel 14{`),
and a missing final newline. Line and column are computed only when an error is
reported, so reading stays a single regex pass.
"""
from __future__ import annotations

import bisect
import math
import os
import re
from pathlib import Path

import numpy as np

from ..diagnostics import FormatError, format_error

# A brace is always its own token; anything else up to whitespace or a brace is a word.
_TOKEN = re.compile(r"[{}]|[^\s{}]+")
# Plain decimal numbers only: Python's float() would also take "nan", "inf", "1_0".
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?\Z")
_INTEGER = re.compile(r"[+-]?\d+\Z")
_NON_FINITE = {"nan", "+nan", "-nan", "inf", "+inf", "-inf", "infinity", "+infinity", "-infinity"}


def read_text(path: str | os.PathLike, prefix: str) -> str:
    """The file's text; unreadable files become `<prefix>-unreadable` errors."""
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise format_error(str(path), "no such file", code="file-not-found") from None
    except OSError as exc:
        raise format_error(str(path), f"cannot read the file: {exc.strerror or exc}",
                           code=f"{prefix}-unreadable") from None
    if b"\0" in data:
        raise format_error(str(path), "this is a binary file, not a text file",
                           code=f"{prefix}-syntax", offset=data.index(b"\0"))
    return data.decode("utf-8", errors="replace")


class TokenReader:
    """Sequential reader over the tokens of one text file.

    `prefix` is the format's code prefix (``anim``, ``skel``, ``skin``): errors get the
    codes ``<prefix>-syntax``, ``<prefix>-truncated``, ``<prefix>-number``, or any code
    a caller passes to `error`.
    """

    def __init__(self, text: str, file: str | None, prefix: str):
        self.text = text
        self.file = file
        self.prefix = prefix
        matches = list(_TOKEN.finditer(text))
        self.tokens: list[str] = [m.group() for m in matches]
        self.offsets: list[int] = [m.start() for m in matches]
        self.pos = 0
        self._line_starts: list[int] | None = None

    # -- position ------------------------------------------------------------------------
    def at_end(self) -> bool:
        return self.pos >= len(self.tokens)

    def peek(self) -> str | None:
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def location(self, index: int | None = None) -> tuple[int, int]:
        """1-based (line, column) of token `index` (default: the next one; past the end:
        the end of the file)."""
        index = self.pos if index is None else index
        offset = self.offsets[index] if index < len(self.offsets) else len(self.text)
        if self._line_starts is None:
            self._line_starts = [0] + [m.end() for m in re.finditer("\n", self.text)]
        line = bisect.bisect_right(self._line_starts, offset)
        return line, offset - self._line_starts[line - 1] + 1

    # -- errors --------------------------------------------------------------------------
    def error(self, message: str, code: str | None = None, index: int | None = None,
              hint: str | None = None) -> FormatError:
        """A FormatError at token `index` (default: the next token)."""
        line, column = self.location(index)
        return format_error(self.file, message, code=code or f"{self.prefix}-syntax",
                            line=line, column=column, hint=hint)

    def _eof(self, expected: str) -> FormatError:
        return self.error(f"the file ends early: expected {expected}", code=f"{self.prefix}-truncated",
                          hint="the file looks truncated")

    # -- reading -------------------------------------------------------------------------
    def next(self, expected: str) -> str:
        """The next token; at the end of the file a `-truncated` error naming `expected`."""
        if self.pos >= len(self.tokens):
            raise self._eof(expected)
        token = self.tokens[self.pos]
        self.pos += 1
        return token

    def word(self, expected: str) -> str:
        """The next token, which must not be a brace (a name or a keyword)."""
        token = self.next(expected)
        if token in "{}":
            raise self.error(f"expected {expected}, found '{token}'", index=self.pos - 1)
        return token

    def expect(self, literal: str, context: str = "") -> None:
        """The next token must be `literal` (e.g. ``{``)."""
        where = f" {context}" if context else ""
        token = self.next(f"'{literal}'{where}")
        if token != literal:
            raise self.error(f"expected '{literal}'{where}, found '{token}'", index=self.pos - 1)

    def accept(self, literal: str) -> bool:
        """Consume the next token when it equals `literal`."""
        if self.peek() == literal:
            self.pos += 1
            return True
        return False

    def number(self, what: str) -> float:
        """The next token as a finite float (NaN and inf are errors)."""
        token = self.next(what)
        index = self.pos - 1
        return self._to_float(token, what, index)

    def _to_float(self, token: str, what: str, index: int) -> float:
        if _NUMBER.match(token):
            value = float(token)
            if math.isfinite(value):
                return value
            raise self.error(f"{what} is out of range: '{token}'", code=f"{self.prefix}-number", index=index)
        if token.lower() in _NON_FINITE:
            raise self.error(f"{what} must be a finite number, found '{token}'",
                             code=f"{self.prefix}-number", index=index)
        if token in "{}":
            raise self.error(f"expected {what}, found '{token}'", code=f"{self.prefix}-syntax", index=index)
        kind = "" if "number" in what else " (a number)"
        raise self.error(f"expected {what}{kind}, found '{token}'", code=f"{self.prefix}-number", index=index)

    def numbers(self, count: int, what: str) -> list[float]:
        return [self.number(what) for _ in range(count)]

    def integer(self, what: str, minimum: int = 0) -> int:
        """The next token as an integer >= `minimum`."""
        token = self.next(what)
        index = self.pos - 1
        if not _INTEGER.match(token):
            if token in "{}":
                raise self.error(f"expected {what}, found '{token}'", index=index)
            raise self.error(f"expected {what} (a whole number), found '{token}'",
                             code=f"{self.prefix}-number", index=index)
        value = int(token)
        if value < minimum:
            raise self.error(f"{what} must be at least {minimum}, found {value}",
                             code=f"{self.prefix}-count", index=index)
        return value

    def room(self, count: int, tokens_per_row: int) -> int:
        """How many of `count` rows can be preallocated: no more than the words left
        allow, so that a corrupt count (``keys 99999999999``) fails as a count error when
        the rows run out instead of asking for terabytes."""
        return min(count, (len(self.tokens) - self.pos) // max(tokens_per_row, 1) + 1)

    def number_rows(self, rows: int, width: int, what: str, section: str) -> np.ndarray:
        """`rows` rows of `width` numbers inside a counted block, as a (rows, width) array.

        A '}' before the last row is a count error naming how many rows were found."""
        out = np.empty((self.room(rows, width), width), dtype=np.float64)
        for r in range(rows):
            for c in range(width):
                if self.peek() == "}":
                    raise self.error(f"'{section}' declares {rows} {what}s but the block closes after {r}",
                                     code=f"{self.prefix}-count")
                out[r, c] = self.number(f"{what} {r} value {c + 1} of {width} in '{section}'")
        return out

    def close_counted(self, section: str, declared: int, what: str) -> None:
        """The '}' that ends a counted block; anything else means more rows than declared."""
        token = self.peek()
        if token is None:
            raise self._eof(f"'}}' closing '{section}'")
        if token != "}":
            raise self.error(f"'{section}' declares {declared} {what}s but has more (found '{token}' "
                             f"where '}}' was expected)", code=f"{self.prefix}-count")
        self.pos += 1

    def skip_block(self) -> None:
        """Skip a balanced `{ ... }` block whose opening brace is the next token."""
        self.expect("{")
        depth = 1
        while depth:
            token = self.next("'}'")
            if token == "{":
                depth += 1
            elif token == "}":
                depth -= 1

    def finish(self, what: str) -> None:
        """Nothing may follow the last block."""
        if not self.at_end():
            token = self.peek()
            if token == "}":
                raise self.error("unbalanced braces: a '}' closes nothing", hint=f"after {what}")
            raise self.error(f"unexpected '{token}' after {what}")
