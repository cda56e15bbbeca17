"""The optional compiled backend: numba kernels for the hot arithmetic of a frame.

`graphrt.runtime.backend` chooses between the pure-numpy reference (always there) and
these kernels (``pip install graphrt[fast]``). Importing this package does not import
numba; its submodules do:

- `graphrt.fast.sampling` — sampled clip tracks (constant, STEP, LINEAR, CUBICSPLINE)
  in one compiled loop over instances × tracks;
- `graphrt.fast.blend` — the arithmetic cores of the blend nodes (lerp/slerp, additive
  layers, weighted means, masked combines);
- `graphrt.fast._math` — scalar helpers shared by both.

Every kernel has the numpy reference's semantics and is tested against it
(tests/test_fast_*.py); a case a kernel does not cover returns False and the caller
uses numpy, so the backend changes speed, never the rules.
"""
from __future__ import annotations

import hashlib
import importlib.util
import os
from pathlib import Path

__all__ = ["available", "require", "BackendUnavailable", "refresh_kernel_cache", "kernel_cache_folders"]


class BackendUnavailable(ImportError):
    """The numba backend was asked for but numba cannot be imported."""


_PROBLEM: list[str | None] = []      # memo of `_import_problem` (one import attempt per process)


def _import_problem() -> str | None:
    """None when numba imports, else why not (missing, or broken: e.g. built for another numpy)."""
    if not _PROBLEM:
        if importlib.util.find_spec("numba") is None:
            _PROBLEM.append("numba is not installed")
        else:
            try:
                import numba  # noqa: F401
                _PROBLEM.append(None)
            except Exception as exc:    # numba raises ImportError, but also others on a bad install
                _PROBLEM.append(f"numba is installed but does not import ({type(exc).__name__}: {exc})")
    return _PROBLEM[0]


def available() -> bool:
    """True when numba is installed and imports."""
    return _import_problem() is None


def require() -> None:
    """Raise `BackendUnavailable` with the install hint when numba is missing or broken."""
    problem = _import_problem()
    if problem is not None:
        raise BackendUnavailable(f"the 'numba' backend needs numba: pip install 'graphrt[fast]' ({problem})")


_HERE = Path(__file__).parent
_STAMP = "graphrt-fast-sources.sha256"
# Sources whose code or constants the kernels compile in: this package, and the modules
# it takes constants from (extrapolation classes, float kinds).
_SOURCES = ("fast/*.py", "hermite.py", "runtime/layout.py")


def _sources_digest() -> str:
    digest = hashlib.sha256()
    root = _HERE.parent
    for pattern in _SOURCES:
        for source in sorted(root.glob(pattern)):
            digest.update(str(source.relative_to(root)).encode())
            digest.update(source.read_bytes())
    return digest.hexdigest()


def kernel_cache_folders() -> list[Path]:
    """Where numba may keep this package's compiled kernels: the in-tree `__pycache__`,
    `$NUMBA_CACHE_DIR`'s folder for it, and numba's user-wide fallback folder (both named
    as numba's cache locators name them: parent folder + SHA-1 of the source folder)."""
    source_dir = os.path.dirname(os.path.abspath(__file__))
    sub = "_".join([os.path.basename(source_dir), hashlib.sha1(source_dir.encode()).hexdigest()])
    folders = [_HERE / "__pycache__"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        folders.append(Path(os.environ["NUMBA_CACHE_DIR"]) / sub)
    try:
        from numba.misc.appdirs import AppDirs
        folders.append(Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / sub)
    except ImportError:
        pass
    return folders


def refresh_kernel_cache(folder: Path | None = None) -> bool:
    """Drop numba's on-disk kernels when a source they compile in has changed.

    numba keys a cached kernel on its own module file only, so a kernel whose inlined
    helpers in `_math.py` (or constants from `graphrt.hermite`, `graphrt.runtime.layout`)
    changed — an upgrade, an edit — would load stale machine code. Every cache folder
    (`kernel_cache_folders`, or just `folder`) therefore carries a digest of those
    sources; where it differs, the cached kernels (``*.nbi``, ``*.nbc``) are deleted and
    numba compiles afresh. Called by the kernel modules before any kernel runs. Returns
    True when it deleted something; a folder that cannot be written is left alone.
    """
    want = _sources_digest()
    removed = False
    for place in ([folder] if folder is not None else kernel_cache_folders()):
        stamp = place / _STAMP
        try:
            if stamp.read_text(encoding="ascii").strip() == want:
                continue
        except OSError:
            pass
        if folder is None and place != _HERE / "__pycache__" and not place.exists():
            continue              # numba never wrote there: nothing to drop, no folder to make
        try:
            place.mkdir(parents=True, exist_ok=True)
            for cached in list(place.glob("*.nbi")) + list(place.glob("*.nbc")):
                cached.unlink()
                removed = True
            stamp.write_text(want + "\n", encoding="ascii")
        except OSError:
            continue
    return removed
