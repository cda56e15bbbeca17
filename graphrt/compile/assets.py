"""File references of a graph document: where they point and whether they may be read.

A graph names its rig and clips by paths relative to the graph file. Validation must
never read outside the allowed *asset roots*: the graph file's folder and everything
below it, plus any folder the caller names (`graphrt validate --root DIR`,
`graphrt.load(path, roots=[...])`). A `..` or an absolute path that leaves the roots is
the error `path-outside-roots` and the file is not opened. Symlinks are resolved before
the check, so a link inside the roots pointing outside them is refused too.

Loaded rigs and clips are cached by (resolved path, mtime, size, inode, ctime, options[, rig])
so that validating a thousand documents naming the same files reads each file once; a
changed file (new mtime, size, inode or ctime) is read again. A clip bound to a rig is keyed on the rig's
*structure* (`rig_fingerprint`), not on the rig object: an inline rig is rebuilt on every
load, and an unchanged one must find the clips bound for it last time, while an edited
one (a rest value, a joint) must not.
"""
from __future__ import annotations

import dataclasses
import hashlib
import io
import operator
import os
import pickle
import threading
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence

from ..diagnostics import FormatError

if TYPE_CHECKING:  # pragma: no cover
    from ..rig import Rig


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
                                          _near_miss(reference, resolved)))
    if not resolved.is_file():
        return Resolved(reference, None, ("asset-unreadable", f"'{reference}' is not a regular file", None))
    return Resolved(reference, resolved)


def _near_miss(reference: str, missing: Path) -> str | None:
    """'did you mean ...' among the files (not folders: a reference names a file) of the
    folder the reference points into, written as the reference is, folders included, so
    the suggestion is the string to put in the document."""
    import difflib
    folder = missing.parent
    try:
        names = [p.name for p in folder.iterdir() if p.is_file()] if folder.is_dir() else []
    except OSError:
        return None
    close = difflib.get_close_matches(missing.name, names, n=1, cutoff=0.6)
    if not close:
        return None
    head, sep, _name = reference.replace("\\", "/").rpartition("/")
    return f"did you mean '{head}{sep}{close[0]}'?"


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
        """What tells one version of a file from another without reading it: mtime and size,
        plus the inode and ctime, which catch a same-size file swapped in with its old mtime
        kept (`cp -p`, `rsync -t`, an editor's save-by-rename of a restored file)."""
        st = path.stat()
        return (str(path), st.st_mtime_ns, st.st_size, st.st_ino, st.st_dev, st.st_ctime_ns)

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


def rig_fingerprint(rig: "Rig") -> bytes:
    """A digest of everything a rig is made of — every field of the rig and of its joints,
    float channels and quaternion slots (names, kinds, rest values, hierarchy, Euler
    orders, mirror tables, masks, name, source) — so that two rigs built alike get the
    same digest and any difference, however small, gives another.

    Clip loaders bind to the rig's layout, rest values and joints (a BVH clip reads the
    joints' Euler orders), and their error messages name the rig, so a bound clip depends
    on all of it; taking every field, rather than the ones binding reads today, keeps the
    key right when a loader starts reading another. The fields are pickled without the
    memo (equal values give equal bytes however they share objects; floats exactly, so
    -0.0 and 0.0 differ) and hashed. Computed once per rig object (≈ 1 ms for a 64-joint
    glTF rig) and kept beside its fields, the rig being frozen.
    """
    digest = rig.__dict__.get("_asset_fingerprint")
    if digest is None:
        buffer = io.BytesIO()
        pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
        pickler.fast = True          # no memo: the bytes depend on values only, not on object sharing
        try:
            pickler.dump(_rig_fields(rig))
            digest = hashlib.blake2b(buffer.getvalue(), digest_size=16).digest()
        except (pickle.PicklingError, TypeError, AttributeError, ValueError):
            # a field holding something unpicklable: this rig object's own token (its clips
            # are bound again for the next rig, as before, but never served to another)
            digest = b"unique:" + os.urandom(16)
        object.__setattr__(rig, "_asset_fingerprint", digest)
    return digest


def _rig_fields(rig: "Rig") -> tuple:
    """The rig's fields by name; its joints, channels and slots as tuples of their fields
    (not pickled whole: pickling a dataclass takes its __dict__, caches included)."""
    out = []
    for f in dataclasses.fields(rig):
        value = getattr(rig, f.name)
        if isinstance(value, tuple) and value and dataclasses.is_dataclass(value[0]):
            value = tuple(_field_values(item) for item in value)
        elif isinstance(value, Mapping):
            value = tuple(sorted((str(k), v) for k, v in value.items()))
        out.append((f.name, value))
    return tuple(out)


_FIELD_GETTERS: dict[type, Callable[[Any], tuple]] = {}


def _field_values(item: Any) -> tuple:
    """(type name, the fields of dataclass instance `item` in declaration order)."""
    getter = _FIELD_GETTERS.get(type(item))
    if getter is None:
        names = [f.name for f in dataclasses.fields(item)]
        get = operator.attrgetter(*names)
        getter = _FIELD_GETTERS[type(item)] = (lambda x, get=get: (get(x),)) if len(names) == 1 else get
    return (type(item).__qualname__, getter(item))
