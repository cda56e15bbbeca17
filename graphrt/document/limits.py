"""Input limits of the document reader (documented in docs/format.md, "Limits").

Graph files come from people and from CI on every commit, so the reader refuses inputs
that could exhaust memory or time *before* doing the expensive work: the size is checked
before the file is read, nesting depth, value counts and alias expansions while the
parser streams events (nothing is expanded: an alias reuses the anchored value, and its
size is counted as if it were copied), the graph size before model validation.

A real document is far below every limit: the 200-node benchmark graph is about 19 KB,
depth 7, 1,600 values.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Limits:
    """Limits on one document; pass your own to `read_document(..., limits=...)`."""

    max_bytes: int = 4 * 1024 * 1024
    """Largest document file, bytes (checked before reading)."""
    max_depth: int = 64
    """Deepest nesting of mappings and sequences (the format itself needs about 8)."""
    max_values: int = 500_000
    """Most values (scalars, mappings, sequences) in a document, aliases counted expanded."""
    max_aliases: int = 1_000
    """Most alias uses (``*name``) in a document."""
    max_string: int = 65_536
    """Longest single string or key, characters."""
    max_graph_nodes: int = 20_000
    """Most graph nodes plus machine states in a document, over all graphs and machines."""
    max_expression: int = 2_000
    """Longest expression string, characters."""
    max_expression_depth: int = 64
    """Deepest nesting of an expression (parentheses, operators, calls)."""


DEFAULT_LIMITS = Limits()
"""The limits `read_document` uses unless told otherwise."""
