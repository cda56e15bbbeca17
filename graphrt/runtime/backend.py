"""Kernel backends: who does the arithmetic of a frame.

A backend changes how fast a frame is computed, never what it computes:

- ``"numpy"`` — the pure-numpy reference (graphrt.sampling, graphrt.runtime.blend,
  graphrt.runtime.kernels); always available, the default;
- ``"numba"`` — compiled kernels from `graphrt.fast` (``pip install graphrt[fast]``)
  for clip sampling and the blend cores. Each kernel may decline a case (it returns
  False) and the numpy reference runs instead;
- ``"auto"`` — numba when it can be imported, else numpy.

`Kernels` is the set of compiled entry points that the sampling and blend code call
when they are given one (``kernels=None`` is the reference). The instance set holds one
in its runtime state (`InstanceSet(..., backend=)`, `CompiledGraph.instantiate`,
`graphrt.load(..., backend=)`); the environment variable ``GRAPHRT_BACKEND`` sets the
default, so a whole test run or host program can switch without code changes.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Callable

__all__ = ["Kernels", "BACKENDS", "resolve", "kernels_for", "default_backend"]

BACKENDS: tuple[str, ...] = ("numpy", "numba", "auto")

_ENV = "GRAPHRT_BACKEND"


@dataclass(frozen=True)
class Kernels:
    """The compiled entry points of one backend; each returns False for a case it leaves
    to numpy (signatures in graphrt.fast.sampling and graphrt.fast.blend)."""

    name: str
    sample_quat_group: Callable[..., bool]
    sample_float_group: Callable[..., bool]
    lerp_pose: Callable[..., bool]
    additive: Callable[..., bool]
    weighted_pose: Callable[..., bool]
    combine_part: Callable[..., bool]
    #: `graphrt.fast.hermite.sample_hermite(pack, t, out=None) -> array | None` (None:
    #: left to numpy) for `HermitePack.sample`.
    sample_hermite: Callable | None = None
    #: `graphrt.fast.fused.clip_tables(groups, dtype, floats)` and `weighted_clips(...)`: a blend
    #: space of clips sampled and averaged in one pass (None: the per-op path).
    clip_tables: Callable | None = None
    weighted_clips: Callable[..., bool] | None = None
    #: `graphrt.fast.sampling.bind_clip(plan, cycle)`: a whole clip of the common shape in
    #: one compiled call (None: a clip samples group by group).
    bind_clip: Callable | None = None
    #: `graphrt.fast.blend.normalize_coefficients(c, w)` and `weight_plan(c, w, dtype)`:
    #: the blend weight rules in one compiled pass (None: numpy; a call may return None).
    normalize_coefficients: Callable | None = None
    weight_plan: Callable | None = None
    #: `graphrt.fast.fused.blend_plan(...)`: a fused blend space's clip times, player
    #: weights and weight rules in one compiled pass (None: numpy's steps; a call may
    #: return None).
    blend_plan: Callable | None = None


def default_backend() -> str:
    """The backend used when none is named: ``$GRAPHRT_BACKEND`` or ``"numpy"``."""
    return os.environ.get(_ENV, "").strip().lower() or "numpy"


def resolve(name: str | None) -> str:
    """The concrete backend (``"numpy"`` or ``"numba"``) for a name, None, or ``"auto"``.

    Raises ValueError for an unknown name and `graphrt.fast.BackendUnavailable` when
    ``"numba"`` is asked for but numba is missing.
    """
    from .. import fast
    name = default_backend() if name is None else str(name).strip().lower()
    if name not in BACKENDS:
        raise ValueError(f"unknown backend {name!r}; expected one of {', '.join(BACKENDS)}")
    if name == "auto":
        return "numba" if fast.available() else "numpy"
    if name == "numba":
        fast.require()
    return name


_LOADED: dict[str, Kernels] = {}


def kernels_for(name: str | None) -> Kernels | None:
    """The `Kernels` of a backend, or None for the numpy reference."""
    concrete = resolve(name)
    if concrete == "numpy":
        return None
    held = _LOADED.get(concrete)
    if held is None:
        from ..fast import blend as fb
        from ..fast import fused as ff
        from ..fast import hermite as fh
        from ..fast import sampling as fs
        held = Kernels(concrete, fs.sample_quat_group, fs.sample_float_group, fb.lerp_pose, fb.additive,
                       fb.weighted_pose, fb.combine_part, sample_hermite=fh.sample_hermite,
                       clip_tables=ff.clip_tables, weighted_clips=ff.weighted_clips,
                       bind_clip=fs.bind_clip, normalize_coefficients=fb.normalize_coefficients,
                       weight_plan=fb.weight_plan, blend_plan=ff.blend_plan)
        _LOADED[concrete] = held
    return held
