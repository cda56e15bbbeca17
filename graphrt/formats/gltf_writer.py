"""A small glTF 2.0 writer: skeleton nodes, one skin and animations, in one `.gltf` file
with an embedded base64 buffer.

graphrt reads glTF (`formats/gltf.py`); this writer exists so the project can author
glTF test and benchmark assets itself (the reference crowd of `graphrt bench`), with no
third-party exporter. It writes only what animation needs: nodes (TRS), a skin naming
the joints, and LINEAR/STEP samplers for translation, rotation and scale.
"""
from __future__ import annotations

import base64
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

_FLOAT = 5126  # glTF componentType for float32
_TYPES = {1: "SCALAR", 3: "VEC3", 4: "VEC4", 16: "MAT4"}


@dataclass
class GltfNode:
    name: str
    parent: int                       # -1 for a root
    translation: Sequence[float] = (0.0, 0.0, 0.0)
    rotation: Sequence[float] = (1.0, 0.0, 0.0, 0.0)   # graphrt order (w, x, y, z)
    scale: Sequence[float] = (1.0, 1.0, 1.0)


@dataclass
class GltfTrack:
    node: int
    path: str                         # "translation" | "rotation" | "scale"
    times: np.ndarray                 # (K,)
    values: np.ndarray                # (K, 3) or (K, 4) with rotations in (w, x, y, z)
    interpolation: str = "LINEAR"


@dataclass
class GltfAnimation:
    name: str
    tracks: list[GltfTrack] = field(default_factory=list)


class _Buffer:
    """Accumulates accessors into one binary buffer (4-byte aligned views)."""

    def __init__(self) -> None:
        self.data = bytearray()
        self.views: list[dict] = []
        self.accessors: list[dict] = []

    def add(self, array: np.ndarray, *, minmax: bool = False) -> int:
        a = np.ascontiguousarray(array, dtype=np.float32)
        width = 1 if a.ndim == 1 else int(np.prod(a.shape[1:]))
        while len(self.data) % 4:
            self.data.append(0)
        self.views.append({"buffer": 0, "byteOffset": len(self.data), "byteLength": a.nbytes})
        self.data.extend(a.tobytes())
        acc = {"bufferView": len(self.views) - 1, "componentType": _FLOAT,
               "count": int(a.shape[0]), "type": _TYPES[width]}
        if minmax:
            flat = a.reshape(a.shape[0], -1)
            acc["min"] = [float(v) for v in flat.min(axis=0)]
            acc["max"] = [float(v) for v in flat.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1


def _xyzw(q: Sequence[float]) -> list[float]:
    w, x, y, z = (float(c) for c in q)
    return [x, y, z, w]


def write_gltf(path: str | Path, nodes: Sequence[GltfNode], animations: Sequence[GltfAnimation],
               *, skin_name: str = "skeleton") -> Path:
    """Write `nodes` (all of them joints of one skin) and `animations` to a `.gltf` file."""
    buf = _Buffer()
    children: dict[int, list[int]] = {i: [] for i in range(len(nodes))}
    for i, n in enumerate(nodes):
        if n.parent >= 0:
            children[n.parent].append(i)
    gl_nodes = []
    for i, n in enumerate(nodes):
        entry = {"name": n.name, "translation": [float(v) for v in n.translation],
                 "rotation": _xyzw(n.rotation), "scale": [float(v) for v in n.scale]}
        if children[i]:
            entry["children"] = children[i]
        gl_nodes.append(entry)
    gl_anims = []
    time_cache: dict[bytes, int] = {}
    for anim in animations:
        samplers, channels = [], []
        for track in anim.tracks:
            times = np.asarray(track.times, dtype=np.float32)
            key = times.tobytes()
            if key not in time_cache:  # tracks with equal key times share one input accessor
                time_cache[key] = buf.add(times, minmax=True)
            values = np.asarray(track.values, dtype=np.float64)
            if track.path == "rotation":
                values = values[:, [1, 2, 3, 0]]
            samplers.append({"input": time_cache[key], "output": buf.add(values),
                             "interpolation": track.interpolation})
            channels.append({"sampler": len(samplers) - 1,
                             "target": {"node": track.node, "path": track.path}})
        gl_anims.append({"name": anim.name, "samplers": samplers, "channels": channels})
    roots = [i for i, n in enumerate(nodes) if n.parent < 0]
    doc = {
        "asset": {"version": "2.0", "generator": "graphrt gltf_writer"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": gl_nodes,
        "skins": [{"name": skin_name, "joints": list(range(len(nodes)))}],
        "animations": gl_anims,
        "buffers": [{"byteLength": len(buf.data),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(buf.data)).decode()}],
        "bufferViews": buf.views,
        "accessors": buf.accessors,
    }
    path = Path(path)
    path.write_text(json.dumps(doc, separators=(",", ":")), encoding="utf-8")
    return path
