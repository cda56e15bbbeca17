"""The examples the docs show work as shown (a user copies them first).

Each test takes a block out of a docs page, puts it next to the project's own humanoid
rig and clips (graphs/), and runs it the way the page says."""
from __future__ import annotations

import re
import shutil
from pathlib import Path

from graphrt.compile import validate_file

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
GRAPHS = ROOT / "graphs"


def block_after(page: str, heading: str, lang: str) -> str:
    """The first ```lang fenced block after `heading` in docs/`page`."""
    text = (DOCS / page).read_text(encoding="utf-8")
    start = text.index(heading)
    match = re.compile(rf"^```{lang}\n(.*?)^```", re.S | re.M).search(text, start)
    assert match, f"no {lang} block after {heading!r} in {page}"
    return match.group(1)


def test_format_whole_document_example_validates_strictly(tmp_path):
    """docs/format.md's "A whole document" validates with no error and no warning."""
    (tmp_path / "rigs").mkdir()
    (tmp_path / "clips").mkdir()
    shutil.copy(GRAPHS / "rigs" / "humanoid.skel", tmp_path / "rigs" / "hero.skel")
    for clip in ("stand", "walk", "run", "crouch", "dead"):
        shutil.copy(GRAPHS / "clips" / f"{clip}.anim", tmp_path / "clips")
    path = tmp_path / "jump.yaml"
    path.write_text(block_after("format.md", "## A whole document", "yaml"), encoding="utf-8")
    result = validate_file(path)
    assert [d.format() for d in result.diagnostics] == []


def test_poses_rigs_clips_bvh_gltf_example_runs():
    """docs/poses-rigs-clips.md's BVH/glTF snippet runs on the real files, and its
    glTF clip is in the rig's layout, so skinning it works as the comment says."""
    from conftest import shared_file

    walk, fox = shared_file("bvh/cmu_12_01_walk.bvh"), shared_file("gltf/Fox.glb")
    code = block_after("poses-rigs-clips.md", "## BVH and glTF", "python")
    code = code.replace('"walk.bvh"', repr(str(walk))).replace('"Fox.glb"', repr(str(fox)))
    scope: dict = {}
    exec(compile(code, "poses-rigs-clips.md", "exec"), scope)
    assert scope["verts"].shape == (2, 1728, 3)
    assert scope["run"].name == "Run"
    assert len(scope["qrig"].quat_names) == len(scope["rig"].joints) - 7   # End Sites have no slot
