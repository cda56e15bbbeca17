"""Raw document → checked, typed structure.

- `validate`: `validate_file(path, roots)` / `validate_text(text)` → `ValidationResult`
  (document, typed DAG, diagnostics, rig, clips, marks); every problem at once;
- `dag`: the typed DAG shared by validation, drawing and compilation;
- `codes`: the catalogue of diagnostic codes (`all_codes()`);
- `assets`: asset roots (which files a document may read) and the asset cache;
- `inline_rig`: a `Rig` from an inline rig mapping;
- `expressions`: cached expression checks for the validator.
"""
from __future__ import annotations

__all__ = ["validate_file", "validate_text", "ValidationResult", "build_dag", "all_codes"]


def __getattr__(name: str):
    # Lazy: `import graphrt.compile` stays cheap; the validator pulls in networkx and pydantic.
    if name in ("validate_file", "validate_text", "ValidationResult"):
        from . import validate
        return getattr(validate, name)
    if name == "build_dag":
        from .dag import build_dag
        return build_dag
    if name == "all_codes":
        from .codes import all_codes
        return all_codes
    raise AttributeError(f"module 'graphrt.compile' has no attribute {name!r}")
