"""Graph documents: the raw, editable form of a graph file.

- `models`: pydantic models of format version 1 (`GraphDocument` and its parts);
- `reader`: `read_document(path_or_text)` → `ReadResult(document, marks, diagnostics)`,
  never raising for bad input; YAML (1.2 core booleans) and strict JSON, with line marks;
- `expr`: the expression language (`parse`, `check`, `compile_expr`);
- `codes`, `limits`: the reader's diagnostic codes and input limits.
"""
from __future__ import annotations

from .models import FORMAT_VERSION, NODE_TYPES, GraphDocument

from .limits import DEFAULT_LIMITS, Limits

__all__ = ["FORMAT_VERSION", "NODE_TYPES", "GraphDocument", "Limits", "DEFAULT_LIMITS",
           "read_document", "read_file", "read_text", "read_bytes", "ReadResult", "Marks", "Mark"]


def __getattr__(name: str):
    # The reader pulls in yaml; import it only when asked for.
    if name in ("read_document", "read_file", "read_text", "read_bytes", "ReadResult"):
        from . import reader
        return getattr(reader, name)
    if name in ("Marks", "Mark"):
        from . import yamlmarks
        return getattr(yamlmarks, name)
    raise AttributeError(f"module 'graphrt.document' has no attribute {name!r}")
