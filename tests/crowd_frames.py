"""Helpers for tests that compare whole crowd runs: every frame of the bench workload
on a loaded graph, and a bit-for-bit comparison of two such runs."""
from __future__ import annotations

import numpy as np

from graphrt.bench.workload import CrowdHost, Workload


def crowd_frames(graph, n: int, frames: int, seed: int) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(floats, quats, mover) of every update of `n` instances of `graph` driven by the
    bench workload (`Workload.build(n, frames, seed)`), copied out of each frame."""
    crowd = graph.instantiate(n)
    host = CrowdHost(crowd, Workload.build(n, frames, seed=seed))
    out = []
    for k in range(frames):
        host.apply(k)
        f = crowd.update(1 / 60)
        out.append((f.pose.floats.copy(), np.array(f.pose.quats), f.mover.copy()))
    return out


def assert_frames_equal(a, b) -> None:
    """Two runs of `crowd_frames` are equal bit for bit, frame by frame."""
    assert len(a) == len(b)
    for k, (x, y) in enumerate(zip(a, b)):
        for u, v in zip(x, y):
            np.testing.assert_array_equal(u, v, err_msg=f"frame {k}")
