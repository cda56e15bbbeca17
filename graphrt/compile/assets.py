"""File references of a graph document: where they point and whether they may be read.

A graph names its rig and clips by paths relative to the graph file. Validation must
never read outside the allowed *asset roots*: the graph file's folder and everything
below it, plus any folder the caller names (`graphrt validate --root DIR`,
`graphrt.load(path, roots=[...])`). A `..` or an absolute path that leaves the roots is
the error `path-outside-roots` and the file is not opened. Symlinks are resolved before
the check, so a link inside the roots pointing outside them is refused too.

Loaded rigs and clips are cached by (resolved path, mtime, size, options[, rig]) so that
validating a thousand documents naming the same files reads each file once; a changed
file (new mtime or size) is read again.
"""
from __future__ import annotations

import os
import threading
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

from ..diagnostics import FormatError


@dataclass(frozen=True)
class AssetRoots:
    """The folder references resolve against (`base`) and the folders they may reach."""

    base: Path
    roots: tuple[Path, ...]

    @classmethod
    def for_file(cls, graph_file: str | os.PathLike | None,
                 extra: Sequence[str | os.PathLike] = ()) -> "AssetRoots":
        """Roots for a graph at `graph_file` (None: a text without a file, based at the cwd)."""
        base = Path(graph_file).resolve().parent if graph_file is not None else Path.cwd().resolve()
        roots = [base] + [Path(r).resolve() for r in extra]
        return cls(base=base, roots=tuple(dict.fromkeys(roots)))

    def contains(self, resolved: Path) -> bool:
        return any(resolved == root or resolved.is_relative_to(root) for root in self.roots)

    def describe(self) -> str:
        return ", ".join(str(r) for r in self.roots)


@dataclass(frozen=True)
class Resolved:
    """Outcome of resolving one reference: `path` when it may be read, else `problem`
    = (code, message, hint)."""

    reference: str
    path: Path | None
    problem: tuple[str, str, str | None] | None = None


def resolve_reference(reference: str, roots: AssetRoots) -> Resolved:
    """Resolve `reference` (relative to the graph file's folder, or absolute) and check
    it stays inside the roots and names an existing regular file. Never opens the file."""
    if not reference or "\0" in reference:
        return Resolved(reference, None, ("file-missing", "empty or invalid file name", None))
    raw = Path(reference).expanduser() if reference.startswith("~") else Path(reference)
    joined = raw if raw.is_absolute() else roots.base / raw
    try:
        resolved = joined.resolve()   # follows symlinks, normalises `..`
    except (OSError, RuntimeError) as exc:   # symlink loop
        return Resolved(reference, None, ("asset-unreadable", f"cannot resolve '{reference}': {exc}", None))
    if not roots.contains(resolved):
        return Resolved(reference, None, (
            "path-outside-roots",
            f"'{reference}' resolves to {resolved}, outside the allowed asset roots",
            f"allowed: {roots.describe()}; add one with --root DIR"))
    if not resolved.exists():
        return Resolved(reference, None, ("file-missing", f"no such file: '{reference}'",
                                          _near_miss(resolved)))
    if not resolved.is_file():
        return Resolved(reference, None, ("asset-unreadable", f"'{reference}' is not a regular file", None))
    return Resolved(reference, resolved)


def _near_miss(missing: Path) -> str | None:
    """'did you mean ...' among the files of the folder the reference points into."""
    import difflib
    folder = missing.parent
    try:
        names = [p.name for p in folder.iterdir()] if folder.is_dir() else []
    except OSError:
        return None
    close = difflib.get_close_matches(missing.name, names, n=1, cutoff=0.6)
    return f"did you mean '{close[0]}'?" if close else None


# -- the cache --------------------------------------------------------------------------------

class AssetCache:
    """Loaded rigs and clips keyed by file identity and load options (an LRU).

    The value is the loaded object or the `FormatError` the loader raised, so a broken
    file is reported again without being re-read.
    """

    def __init__(self, capacity: int = 512):
        self.capacity = capacity
        self._entries: OrderedDict[tuple, Any] = OrderedDict()
        self._lock = threading.Lock()
        self.loads = 0            # how many times a loader actually ran (for tests/benchmarks)

    @staticmethod
    def file_key(path: Path) -> tuple:
        st = path.stat()
        return (str(path), st.st_mtime_ns, st.st_size)

    def get(self, key: tuple, load: Callable[[], Any]) -> Any:
        """The cached value for `key`, loading (once) on a miss. Raises the cached
        FormatError on a file that failed to load."""
        with self._lock:
            if key in self._entries:
                self._entries.move_to_end(key)
                value = self._entries[key]
                if isinstance(value, FormatError):
                    raise value
                return value
        self.loads += 1
        try:
            value = load()
        except FormatError as exc:
            value = exc
        with self._lock:
            self._entries[key] = value
            while len(self._entries) > self.capacity:
                self._entries.popitem(last=False)
        if isinstance(value, FormatError):
            raise value
        return value

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()


#: The process-wide cache used by `graphrt.compile.validate` unless given another.
DEFAULT_CACHE = AssetCache()


def freeze(options: dict) -> tuple:
    """A hashable form of a loader's keyword options."""
    def f(v):
        if isinstance(v, dict):
            return tuple(sorted((k, f(x)) for k, x in v.items()))
        if isinstance(v, (list, tuple)):
            return tuple(f(x) for x in v)
        return v
    return f(options)
