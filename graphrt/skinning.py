"""Skins (meshes bound to a rig) and linear blend skinning, batch-wise.

`Skin` is constant data from a CSE169 `.skin` file (or a glTF skin): rest positions
and normals, up to K joint influences per vertex (padded with weight 0), triangles,
and one bind matrix per skinned joint (the joint's world matrix when the mesh was bound).

Linear blend skinning, for world matrices ``W (B, J, 4, 4)`` from
`Rig.forward_kinematics`: `skin_vertices` gives ``v' = Σ_k w_k · W_j · B_j⁻¹ · v`` and
`skin_normals` the matching unit normals; `skinning_matrices` is ``W · B⁻¹``. The work is
one dense (V×J weights) matrix product that blends every joint's matrix per vertex for
all instances at once, then a few multiply-adds; no loop over vertices or instances.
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

    @property
    def dense_weights(self) -> np.ndarray:
        """(V, J) weight of every joint for every vertex (zeros where it has no influence;
        repeated joint entries add up). Cached."""
        cache = self.__dict__.get("_dense_weights")
        if cache is None:
            joints = np.asarray(self.joints, dtype=np.intp)
            weights = np.asarray(self.weights, dtype=np.float64)
            cache = np.zeros((joints.shape[0], len(self.bind_matrices)))
            rows = np.broadcast_to(np.arange(joints.shape[0])[:, None], joints.shape)
            np.add.at(cache, (rows, joints), weights)
            cache.flags.writeable = False
            object.__setattr__(self, "_dense_weights", cache)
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


def _blend_per_vertex(per_joint: np.ndarray, skin: Skin) -> np.ndarray:
    """(V, B, ...) ``Σ_j weight[v, j] · per_joint[:, j]`` for per-joint arrays (B, J, ...).

    One dense matrix product (V×J weights times the joints' flattened entries): BLAS
    does the gather-and-sum for every instance at once.
    """
    b, j = per_joint.shape[:2]
    tail = per_joint.shape[2:]
    flat = np.moveaxis(per_joint, 1, 0).reshape(j, -1)           # (J, B·entries)
    dense = skin.dense_weights.astype(per_joint.dtype, copy=False)
    return (dense @ flat).reshape((dense.shape[0], b) + tail)


def _apply(blended: np.ndarray, points: np.ndarray, translate: bool) -> np.ndarray:
    """(B, V, 3) from per-vertex blended matrices (V, B, 3, 3|4) and points (V, 3)."""
    p = points[:, None, None, :]                                  # (V, 1, 1, 3)
    out = blended[..., 0] * p[..., 0] + blended[..., 1] * p[..., 1] + blended[..., 2] * p[..., 2]
    if translate:
        out += blended[..., 3]
    return np.ascontiguousarray(np.swapaxes(out, 0, 1))


def skin_vertices(world: np.ndarray, skin: Skin) -> np.ndarray:
    """(B, V, 3) skinned positions: ``v' = Σ_k w_k · W_{j_k} · B_{j_k}⁻¹ · v``.

    `world` is (B, J, 4, 4) from `Rig.forward_kinematics`; weights are used as stored
    (they are expected to sum to 1). With every world matrix equal to its bind matrix
    the result is the skin's rest positions.
    """
    world = np.asarray(world)
    m = skinning_matrices(world, skin)[:, :, :3, :]               # (B, J, 3, 4)
    blended = _blend_per_vertex(m, skin)                          # (V, B, 3, 4)
    return _apply(blended, np.asarray(skin.positions, dtype=world.dtype), translate=True)


def skin_normals(world: np.ndarray, skin: Skin) -> np.ndarray:
    """(B, V, 3) unit skinned normals: ``normalize(Σ_k w_k · (M_{j_k})⁻ᵀ · n)``.

    ``M = W · B⁻¹`` (its 3x3 part); the inverse transpose keeps normals perpendicular
    to the surface also under non-uniform scale. Equal to the rotated normal for rigid
    joints.
    """
    world = np.asarray(world)
    m = skinning_matrices(world, skin)[:, :, :3, :3]
    normal_m = np.swapaxes(np.linalg.inv(m), -1, -2)              # (B, J, 3, 3)
    blended = _blend_per_vertex(normal_m, skin)
    n = _apply(blended, np.asarray(skin.normals, dtype=world.dtype), translate=False)
    length = np.sqrt(np.sum(n * n, axis=-1, keepdims=True))
    return n / np.where(length > 0.0, length, 1.0)
