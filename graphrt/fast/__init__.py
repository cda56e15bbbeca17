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

import importlib.util

__all__ = ["available", "require", "BackendUnavailable"]


class BackendUnavailable(ImportError):
    """The numba backend was asked for but numba cannot be imported."""


def available() -> bool:
    """True when numba can be imported (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def require() -> None:
    """Raise `BackendUnavailable` with the install hint when numba is missing."""
    if not available():
        raise BackendUnavailable("the 'numba' backend needs numba: pip install 'graphrt[fast]'")
