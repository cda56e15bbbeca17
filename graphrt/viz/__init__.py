"""Pictures of graphs, clips, runs and poses.

- `graphrt.viz.draw`: a graph document and its machines as Graphviz `.dot`, our own
  `.svg` (no dependency) or `.png` (matplotlib);
- `graphrt.viz.plot`: a clip's channel curves, or a run's parameters, node weights and
  active states over time (matplotlib);
- `graphrt.viz.pose`: stick figures of poses, front and side views (matplotlib).

matplotlib is an optional dependency (`pip install 'graphrt[plot]'`), imported only when
a picture that needs it is asked for; without it those functions raise
`graphrt.viz.MissingDependency` with the install command.
"""
from __future__ import annotations

from ._mpl import MissingDependency

__all__ = ["MissingDependency"]
