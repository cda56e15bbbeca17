"""File formats: one reader module per format, one set of entry points for all.

    load_rig(path, **options) -> Rig            .skel .bvh .gltf .glb
    load_clip(path, rig=None, animation=None, **options) -> Clip     .anim .bvh .gltf .glb
    load_skin(path) -> Skin                     .skin .gltf .glb
    describe(path) -> str                       every format (`graphrt inspect`)

The suffix picks the module (`graphrt.formats.skel`, `anim`, `skin`, `bvh`, `gltf`),
each exposing the same function names; modules are imported only when used. A missing
file is a ``file-not-found`` FormatError, an unknown suffix ``format-unknown``, and a
format that cannot give what was asked (a skin from a `.skel`) ``format-unsupported``.
Options are passed through to the reader (e.g. ``scale=`` for every format,
``quaternions=`` for BVH); an option a reader does not know is a TypeError.
"""
from __future__ import annotations

import importlib
import os
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING

from ..diagnostics import FormatError, format_error

if TYPE_CHECKING:  # pragma: no cover
    from ..clip import Clip
    from ..rig import Rig
    from ..skinning import Skin

__all__ = ["load_rig", "load_clip", "load_skin", "describe", "FORMATS", "FormatError"]

# suffix -> (module, what it provides)
FORMATS: dict[str, tuple[str, frozenset[str]]] = {
    ".skel": ("skel", frozenset({"rig"})),
    ".anim": ("anim", frozenset({"clip"})),
    ".skin": ("skin", frozenset({"skin"})),
    ".bvh": ("bvh", frozenset({"rig", "clip"})),
    ".gltf": ("gltf", frozenset({"rig", "clip", "skin"})),
    ".glb": ("gltf", frozenset({"rig", "clip", "skin"})),
}
_WHAT = {"rig": "a rig", "clip": "a clip", "skin": "a skin"}
_DOCUMENT_SUFFIXES = frozenset({".yaml", ".yml", ".json"})  # graph documents, not asset files


def _reader(path: str | os.PathLike, want: str | None) -> ModuleType:
    """The reader module for `path`, after checking the file exists and can give `want`."""
    p = Path(path)
    suffix = p.suffix.lower()
    if p.is_dir():  # before the suffix: a folder has none, and "unknown file type" would mislead
        raise format_error(str(path), "this is a directory, not a file", code="file-unreadable",
                           hint="name one rig, clip or skin file")
    entry = FORMATS.get(suffix)
    if entry is None:
        known = " ".join(FORMATS)
        hint = f"graphrt reads {known}"
        if suffix in _DOCUMENT_SUFFIXES:
            hint += "; a graph document is checked by `graphrt validate` and pictured by `graphrt draw`"
        raise format_error(str(path), f"unknown file type '{suffix or p.name}'", code="format-unknown",
                           hint=hint)
    module_name, provides = entry
    if not p.exists():
        raise format_error(str(path), "no such file", code="file-not-found")
    if want is not None and want not in provides:
        can = ", ".join(f"load_{w}" for w in sorted(provides))
        raise format_error(str(path), f"a {suffix} file does not hold {_WHAT[want]}", code="format-unsupported",
                           hint=f"use {can} for {suffix} files")
    try:
        return importlib.import_module(f"{__name__}.{module_name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"{__name__}.{module_name}":
            raise
        raise format_error(str(path), f"the {suffix} reader is not available in this build",
                           code="format-unavailable") from None


def load_rig(path: str | os.PathLike, **options) -> "Rig":
    """The rig of a `.skel`, BVH or glTF file (see each reader for its options)."""
    return _reader(path, "rig").load_rig(path, **options)


def load_clip(path: str | os.PathLike, rig: "Rig | None" = None, animation: str | int | None = None,
              **options) -> "Clip":
    """A clip from an `.anim`, BVH or glTF file; `rig` binds it to that layout;
    `animation` picks one of several (glTF: name or index; default the first)."""
    return _reader(path, "clip").load_clip(path, rig=rig, animation=animation, **options)


def load_skin(path: str | os.PathLike) -> "Skin":
    """The skin (mesh, weights, bind matrices) of a `.skin` or glTF file."""
    return _reader(path, "skin").load_skin(path)


def describe(path: str | os.PathLike, **options) -> str:
    """A readable multi-line summary of any supported file (for `graphrt inspect`)."""
    return _reader(path, None).describe(path, **options)


