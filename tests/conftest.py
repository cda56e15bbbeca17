"""Shared test fixtures: the real files under ../shared/data.

Tests on real data skip when ../shared is absent (a user's fresh clone) and fail
instead when GRAPHRT_REQUIRE_SHARED=1 (set by .ci/run).
"""
from __future__ import annotations

import os
from pathlib import Path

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
