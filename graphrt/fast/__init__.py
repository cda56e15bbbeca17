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
from pathlib import Path

__all__ = ["available", "require", "BackendUnavailable", "refresh_kernel_cache"]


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


def refresh_kernel_cache(folder: Path = _HERE / "__pycache__") -> bool:
    """Drop numba's on-disk kernels when any source of this package changed.

    numba keys a cached kernel on its own module file only, so a kernel whose inlined
    helpers in `_math.py` changed (an upgrade, an edit) would load stale machine code.
    The cache folder therefore carries a digest of every `graphrt/fast/*.py`; when it
    differs, the cached kernels (``*.nbi``, ``*.nbc``) are deleted and numba compiles
    afresh. Called once by `graphrt.fast._math`, before any kernel runs. Returns True
    when it deleted something; a folder that cannot be written is left alone (numba
    then uses its own fallback cache location).
    """
    digest = hashlib.sha256()
    for source in sorted(_HERE.glob("*.py")):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    want = digest.hexdigest()
    stamp = folder / _STAMP
    try:
        if stamp.read_text(encoding="ascii").strip() == want:
            return False
    except OSError:
        pass
    removed = False
    try:
        folder.mkdir(exist_ok=True)
        for cached in list(folder.glob("*.nbi")) + list(folder.glob("*.nbc")):
            cached.unlink()
            removed = True
        stamp.write_text(want + "\n", encoding="ascii")
    except OSError:
        return removed
    return removed
