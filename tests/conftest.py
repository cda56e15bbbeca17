"""Shared test fixtures: the real files under ../shared/data.

Tests on real data skip when ../shared is absent (a user's fresh clone) and fail
instead when GRAPHRT_REQUIRE_SHARED=1 (set by .ci/run).
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

PROJECT = Path(__file__).resolve().parent.parent
SHARED_DATA = Path(os.environ.get("GRAPHRT_SHARED_DATA", PROJECT.parent / "shared" / "data"))


def shared_file(relative: str) -> Path:
    """Path of a file under ../shared/data; skips (or fails under GRAPHRT_REQUIRE_SHARED=1) when absent."""
    path = SHARED_DATA / relative
    if not path.exists():
        if os.environ.get("GRAPHRT_REQUIRE_SHARED") == "1":
            pytest.fail(f"GRAPHRT_REQUIRE_SHARED=1 but {path} does not exist")
        pytest.skip(f"{path} is absent (../shared/data is not beside this checkout)")
    return path


@pytest.fixture
def shared():
    return shared_file


def random_inputs(crowd, rng, k: int, every: int, p_event: float) -> None:
    """The host's side of frame k of a random run: every `every` frames new per-instance
    values for each parameter (within its range, clipped to [-2, 3]), and each host event
    sent to a random half of the instances with probability `p_event`. The same rng
    draws give the same run, so two sets (backends, plans) can be compared frame by frame."""
    graph, count = crowd.graph, crowd.count
    P = graph.parameters
    if k % every == 0:
        for i, name in enumerate(P.names):
            lo, hi = max(P.minimum[i], -2.0), min(P.maximum[i], 3.0)
            v = rng.integers(0, 2, count).astype(bool) if P.types[i] == "bool" else \
                np.round(rng.uniform(lo, hi, count)) if P.types[i] == "int" else rng.uniform(lo, hi, count)
            crowd.set(name, v)
    for e in graph.events:
        if e not in ("END", "NEAR_GROUND", "HIT_WALL") and rng.random() < p_event:
            crowd.send(e, where=rng.random(count) < 0.5)
