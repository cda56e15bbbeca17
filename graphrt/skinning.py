"""Skins (meshes bound to a rig) and linear blend skinning, batch-wise.

`Skin` is constant data from a CSE169 `.skin` file (or a glTF skin): rest positions
and normals, up to K joint influences per vertex (padded with weight 0), triangles,
and one bind matrix per skinned joint (the joint's world matrix when the mesh was bound).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class Skin:
    positions: np.ndarray        # (V, 3)
    normals: np.ndarray          # (V, 3)
    joints: np.ndarray           # (V, K) int, joint index into the rig (padded with 0)
    weights: np.ndarray          # (V, K) float, padded with 0
    triangles: np.ndarray        # (T, 3) int
    bind_matrices: np.ndarray    # (J, 4, 4): world matrix of each joint at bind time
    source: str | None = None
