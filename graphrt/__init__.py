"""graphrt: character-animation blend graphs and state machines, evaluated batch-wise.

Entry points (see docs/api.md):

    graph = graphrt.load("graphs/jump.yaml")
    crowd = graph.instantiate(count=1000)
    frame = crowd.update(1 / 60)
    rig = graphrt.load_rig("wasp.skel"); clip = graphrt.load_clip("wasp_walk.anim", rig=rig)
"""
from __future__ import annotations

from .diagnostics import Diagnostic, FormatError, GraphError, GraphrtError, Severity
from .pose import Pose

__version__ = "0.1.0"

__all__ = [
    "Diagnostic", "FormatError", "GraphError", "GraphrtError", "Severity", "Pose",
    "load", "load_rig", "load_clip", "load_skin", "__version__",
]


def __getattr__(name: str):
    # Entry points are imported lazily so `import graphrt` stays cheap and so each
    # subsystem can be developed on its own.
    if name in ("load_rig", "load_clip", "load_skin"):
        from . import formats
        return getattr(formats, name)
    if name == "load":
        from .runtime.graph import load
        return load
    raise AttributeError(f"module 'graphrt' has no attribute {name!r}")
