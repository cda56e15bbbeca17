"""Graph documents: the raw, editable form of a graph file.

- `models`: pydantic models of format version 1 (`GraphDocument` and its parts);
- `reader`: `read_document(path_or_text)` → `ReadResult(document, marks, diagnostics)`,
  never raising for bad input; YAML (1.2 core booleans) and strict JSON, with line marks;
- `expr`: the expression language (`parse`, `check`, `compile_expr`);
- `codes`, `limits`: the reader's diagnostic codes and input limits.
"""
from __future__ import annotations

from .models import FORMAT_VERSION, NODE_TYPES, GraphDocument

__all__ = ["FORMAT_VERSION", "NODE_TYPES", "GraphDocument", "read_document", "ReadResult", "Marks"]


def __getattr__(name: str):
    # The reader pulls in yaml; import it only when asked for.
    if name in ("read_document", "ReadResult"):
        from . import reader
        return getattr(reader, name)
    if name == "Marks":
        from .yamlmarks import Marks
        return Marks
    raise AttributeError(f"module 'graphrt.document' has no attribute {name!r}")
