"""Test documents that name files of the shared data (../shared/data, see tests/conftest.py).

Such a document is a real example written for the usual layout, the checkout beside
shared/ (``source: ../../../shared/data/bvh/cmu_12_01_walk.bvh``), so that
``graphrt validate tests/data/bvh_walk.yaml --root ../shared/data`` works as the docs
say. A test must not depend on that layout: `shared_document` writes the document into a
temporary folder with each shared reference pointing at `conftest.shared_file`'s path
(GRAPHRT_SHARED_DATA or the folder beside the checkout), and skips like `shared_file`
when a file is absent (fails under GRAPHRT_REQUIRE_SHARED=1).

    path = shared_document("bvh_walk.yaml", tmp_path)
    graph = graphrt.load(path, roots=[SHARED_DATA])
"""
from __future__ import annotations

import re
from pathlib import Path

from conftest import shared_file

DATA = Path(__file__).resolve().parent / "data"
SHARED_PREFIX = "../../../shared/data/"
"""How documents in tests/data name the shared data (from tests/data/ to ../shared/data)."""

_REFERENCE = re.compile(r"(?P<quote>['\"]?)" + re.escape(SHARED_PREFIX) + r"(?P<rest>[^\s'\",}\]]+)")


def shared_references(text: str) -> list[str]:
    """The shared files (relative to shared/data) a document's text names."""
    return [m.group("rest") for m in _REFERENCE.finditer(text)]


def shared_document(name: str, folder: Path) -> Path:
    """tests/data/`name` written into `folder`, its shared references made absolute."""
    text = (DATA / name).read_text("utf-8")
    names = shared_references(text)
    assert names, f"tests/data/{name} names no file under {SHARED_PREFIX}"
    for relative in names:
        shared_file(relative)                  # skip (or fail) when it is absent

    def absolute(m: re.Match) -> str:
        return m.group("quote") + shared_file(m.group("rest")).resolve().as_posix()

    path = folder / name
    path.write_text(_REFERENCE.sub(absolute, text), "utf-8")
    return path
