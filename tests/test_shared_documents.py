"""The documents of tests/data that name shared files (`shared_documents`): they run
wherever the shared data is (GRAPHRT_SHARED_DATA), not only beside the checkout."""
from __future__ import annotations

from pathlib import Path

import numpy as np

import graphrt
from conftest import SHARED_DATA, shared_file
from graphrt.compile.validate import validate_file
from shared_documents import DATA, SHARED_PREFIX, shared_document, shared_references

CMU_SCALE = 0.056444


def test_the_bvh_walk_document_names_its_capture_for_the_usual_layout():
    text = (DATA / "bvh_walk.yaml").read_text("utf-8")
    assert shared_references(text) == ["bvh/cmu_12_01_walk.bvh"] * 2          # the rig and the clip
    assert f"--root ../shared/data" in text and SHARED_PREFIX in text


def test_the_written_document_points_at_the_shared_file(tmp_path: Path):
    path = shared_document("bvh_walk.yaml", tmp_path)
    text = path.read_text("utf-8")
    bvh = shared_file("bvh/cmu_12_01_walk.bvh").resolve().as_posix()
    assert SHARED_PREFIX not in text and text.count(f"source: {bvh}") == 2
    assert text.splitlines()[:9] == (DATA / "bvh_walk.yaml").read_text("utf-8").splitlines()[:9]   # comments kept


def test_the_bvh_walk_validates_against_the_shared_root_only(tmp_path: Path):
    path = shared_document("bvh_walk.yaml", tmp_path)
    result = validate_file(path, roots=[SHARED_DATA])
    assert result.errors == [], [d.format() for d in result.errors]
    assert result.rig.name and "Hips.tz" in result.rig.float_names
    outside = validate_file(path)                      # without the root: refused, not read
    assert {d.code for d in outside.errors} == {"path-outside-roots"}


def test_the_bvh_walk_mover_carries_the_character_along_the_capture(tmp_path: Path):
    bvh = shared_file("bvh/cmu_12_01_walk.bvh")
    raw = graphrt.load_clip(bvh, scale=CMU_SCALE)
    crowd = graphrt.load(shared_document("bvh_walk.yaml", tmp_path), roots=[SHARED_DATA]).instantiate(1)
    dt = 1.0 / 60.0
    for _ in range(int(round(raw.duration / dt))):
        frame = crowd.update(dt)
    start, end = raw.evaluate(np.array([raw.start, raw.end])).floats[:, :3]
    travelled = (end - start)[[0, 2]]
    assert np.linalg.norm(travelled) > 2.0                             # a real walk, metres
    assert np.linalg.norm(frame.mover[0, [0, 2], 3] - travelled) < 0.05
