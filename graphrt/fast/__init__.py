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


def available() -> bool:
    """True when numba can be imported (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def require() -> None:
    """Raise `BackendUnavailable` with the install hint when numba is missing."""
    if not available():
        raise BackendUnavailable("the 'numba' backend needs numba: pip install 'graphrt[fast]'")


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
