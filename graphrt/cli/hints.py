"""Hints the CLI adds when a command is given the wrong kind of file.

`graphrt run`, `draw` (and `validate`) take a graph document; a rig or clip file given
instead fails to read as one (`not-a-mapping`, `binary-file`, …), which is true but
does not say what to do. `wrong_kind_hint` names the command that reads such a file.
"""
from __future__ import annotations

from pathlib import Path

ASSET_KINDS = {".anim": "a clip", ".bvh": "a clip and its rig", ".gltf": "a rig with clips",
               ".glb": "a rig with clips", ".skel": "a rig", ".skin": "a skin"}


def wrong_kind_hint(command: str, path: str | Path) -> str | None:
    """One line for a graph command given a file that is not a graph document, or None."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".txt":
        return (f"graphrt {command}: a .txt file is the lecture's text form of a machine: "
                f"`graphrt convert {path} --rig FILE --clips DIR -o GRAPH.yaml` makes a graph of it")
    kind = ASSET_KINDS.get(suffix)
    if kind is None:
        return None
    plot = "" if suffix in (".skel", ".skin") else f" or `graphrt plot {path}`"
    return (f"graphrt {command}: {path.name} is {kind}, not a graph document: `graphrt inspect {path}`{plot} "
            f"shows it; {command} takes a graph document (YAML or JSON) that names it under `rig:` or `clips:`")
