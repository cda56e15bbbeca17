"""Batched poses: `floats (B, M)` and unit quaternions `quats (B, N, 4)` in (w, x, y, z).

Every pose carries the instance (batch) axis B, also a pose of one character (B = 1).
float64 is the default; float32 is supported throughout.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_DTYPE = np.float64


@dataclass
class Pose:
    """A batch of poses. `floats` has shape (B, M), `quats` (B, N, 4) with w first."""

    floats: np.ndarray
    quats: np.ndarray

    def __post_init__(self) -> None:
        if self.floats.ndim != 2 or self.quats.ndim != 3 or self.quats.shape[-1] != 4:
            raise ValueError(f"pose arrays must be (B, M) and (B, N, 4), got {self.floats.shape} and {self.quats.shape}")
        if self.floats.shape[0] != self.quats.shape[0]:
            raise ValueError(f"batch sizes differ: {self.floats.shape[0]} floats rows, {self.quats.shape[0]} quats rows")

    @property
    def batch(self) -> int:
        return self.floats.shape[0]

    @property
    def num_floats(self) -> int:
        return self.floats.shape[1]

    @property
    def num_quats(self) -> int:
        return self.quats.shape[1]

    @property
    def dtype(self) -> np.dtype:
        return self.floats.dtype

    def copy(self) -> "Pose":
        return Pose(self.floats.copy(), self.quats.copy())

    def astype(self, dtype) -> "Pose":
        return Pose(self.floats.astype(dtype), self.quats.astype(dtype))

    def take(self, index) -> "Pose":
        """The poses of the chosen instances (indices or a boolean mask), as a new batch."""
        return Pose(self.floats[index], self.quats[index])

    @classmethod
    def empty(cls, batch: int, num_floats: int, num_quats: int, dtype=DEFAULT_DTYPE) -> "Pose":
        return cls(np.zeros((batch, num_floats), dtype), np.zeros((batch, num_quats, 4), dtype))

    @classmethod
    def identity(cls, batch: int, num_floats: int, num_quats: int, dtype=DEFAULT_DTYPE) -> "Pose":
        """Zero floats and identity quaternions."""
        p = cls.empty(batch, num_floats, num_quats, dtype)
        p.quats[..., 0] = 1.0
        return p

    @classmethod
    def tile(cls, floats: np.ndarray, quats: np.ndarray, batch: int) -> "Pose":
        """A batch of `batch` copies of one pose given as (M,) and (N, 4)."""
        return cls(np.tile(np.asarray(floats)[None, :], (batch, 1)),
                   np.tile(np.asarray(quats)[None, :, :], (batch, 1, 1)))
