"""Skins (meshes bound to a rig) and linear blend skinning, batch-wise.

`Skin` is constant data from a CSE169 `.skin` file (or a glTF skin): rest positions
and normals, up to K joint influences per vertex (padded with weight 0), triangles,
and one bind matrix per skinned joint (the joint's world matrix when the mesh was bound).

Linear blend skinning, for world matrices ``W (B, J, 4, 4)`` from
`Rig.forward_kinematics`: `skin_vertices` gives ``v' = Σ_k w_k · W_j · B_j⁻¹ · v`` and
`skin_normals` the matching unit normals; `skinning_matrices` is ``W · B⁻¹``. The work is
one gather per influence slot k (a handful), never a loop over vertices or instances.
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

    # -- derived, cached on first use ------------------------------------------------------
    @property
    def inverse_bind_matrices(self) -> np.ndarray:
        """(J, 4, 4) inverses of the bind matrices (cached: the skin is constant data)."""
        cache = self.__dict__.get("_inverse_bind")
        if cache is None:
            cache = np.linalg.inv(np.asarray(self.bind_matrices, dtype=np.float64))
            cache.flags.writeable = False
            object.__setattr__(self, "_inverse_bind", cache)
        return cache


def skinning_matrices(world: np.ndarray, skin: Skin) -> np.ndarray:
    """(B, J, 4, 4) ``W_j · B_j⁻¹``: what each joint does to the mesh since bind time."""
    world = np.asarray(world)
    bind_count = len(skin.bind_matrices)
    if world.ndim != 4 or world.shape[-2:] != (4, 4) or world.shape[1] != bind_count:
        raise ValueError(f"world matrices must be (B, {bind_count}, 4, 4) for this skin "
                         f"(one per bind matrix), got {world.shape}")
    inv = skin.inverse_bind_matrices.astype(world.dtype, copy=False)
    return np.matmul(world, inv)


def _blended(world: np.ndarray, skin: Skin) -> np.ndarray:
    """(B, V, 3, 4) per-vertex blend Σ_k w_k · (W·B⁻¹)_{j_k} of the upper 3x4 rows."""
    m = skinning_matrices(world, skin)[:, :, :3, :]             # (B, J, 3, 4)
    weights = np.asarray(skin.weights, dtype=world.dtype)      # (V, K)
    joints = np.asarray(skin.joints, dtype=np.intp)            # (V, K)
    blended = np.zeros((m.shape[0], joints.shape[0], 3, 4), dtype=world.dtype)
    # K is small (a few influences): one gather-multiply-add per influence slot.
    for k in range(joints.shape[1]):
        blended += weights[None, :, k, None, None] * m[:, joints[:, k]]
    return blended


def skin_vertices(world: np.ndarray, skin: Skin) -> np.ndarray:
    """(B, V, 3) skinned positions: ``v' = Σ_k w_k · W_{j_k} · B_{j_k}⁻¹ · v``.

    `world` is (B, J, 4, 4) from `Rig.forward_kinematics`; weights are used as stored
    (they are expected to sum to 1). With every world matrix equal to its bind matrix
    the result is the skin's rest positions.
    """
    world = np.asarray(world)
    a = _blended(world, skin)
    v = np.asarray(skin.positions, dtype=world.dtype)
    return np.einsum("bvij,vj->bvi", a[..., :3], v) + a[..., 3]


def skin_normals(world: np.ndarray, skin: Skin) -> np.ndarray:
    """(B, V, 3) unit skinned normals: ``normalize(Σ_k w_k · (M_{j_k})⁻ᵀ · n)``.

    ``M = W · B⁻¹`` (its 3x3 part); the inverse transpose keeps normals perpendicular
    to the surface also under non-uniform scale. Equal to the rotated normal for rigid
    joints.
    """
    world = np.asarray(world)
    m = skinning_matrices(world, skin)[:, :, :3, :3]
    normal_m = np.swapaxes(np.linalg.inv(m), -1, -2)            # (B, J, 3, 3)
    weights = np.asarray(skin.weights, dtype=world.dtype)
    joints = np.asarray(skin.joints, dtype=np.intp)
    blended = np.zeros((m.shape[0], joints.shape[0], 3, 3), dtype=world.dtype)
    for k in range(joints.shape[1]):
        blended += weights[None, :, k, None, None] * normal_m[:, joints[:, k]]
    n = np.einsum("bvij,vj->bvi", blended, np.asarray(skin.normals, dtype=world.dtype))
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    return n / np.where(length > 0.0, length, 1.0)
