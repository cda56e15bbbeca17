"""`graphrt inspect` on every shared file, and its exit codes."""
from __future__ import annotations

import pytest

from conftest import SHARED_DATA, shared_file
from graphrt.cli.main import main

FILES = {
    "anim/wasp.skel": ["joints: 23", "root 'root'"],
    "anim/wasp2.skel": ["joints: 23"],
    "anim/dragon.skel": ["joints: 81", "depth 13", "with rotation limits: 81"],
    "anim/test.skel": ["joints: 6", "knee_r", "x[-2,0]"],
    "anim/tube.skel": ["joints: 2", "elbow"],
    "anim/sample.anim": ["channels: 3", "keys: 12", "duration 2 s", "cycle cycle_offset", "bounce constant"],
    "anim/wasp_walk.anim": ["channels: 72", "keys: 239", "cycle_offset/cycle_offset x1"],
    "anim/wasp2_walk.anim": ["channels: 72", "keys: 239"],
    "anim/wasp.skin": ["vertices: 694", "triangles: 1236", "bindings: 23"],
    "anim/wasp2.skin": ["vertices: 694", "bindings: 23"],
    "anim/tube.skin": ["vertices: 240", "triangles: 456", "bindings: 2"],
}
OTHER_FORMATS = ["bvh/02_01.bvh", "bvh/cmu_12_01_walk.bvh", "gltf/RiggedSimple.gltf", "gltf/Fox.glb",
                 "gltf/InterpolationTest.glb", "gltf/Fox/Fox.gltf"]


@pytest.mark.parametrize("name", FILES)
def test_inspect_every_cse169_file(name, capsys):
    path = shared_file(name)
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    for text in FILES[name]:
        assert text in out, (text, out[:400])


@pytest.mark.parametrize("name", OTHER_FORMATS)
def test_inspect_dispatches_to_bvh_and_gltf(name, capsys):
    path = shared_file(name)
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert str(path) in out and "joints" in out


def test_inspect_every_file_under_shared_data(capsys):
    shared_file("anim/wasp.skel")
    suffixes = {".skel", ".anim", ".skin", ".bvh", ".gltf", ".glb"}
    files = sorted(p for p in SHARED_DATA.rglob("*") if p.suffix.lower() in suffixes)
    assert len(files) >= 11
    for path in files:
        assert main(["inspect", str(path)]) == 0, path
        assert capsys.readouterr().out.strip()


def test_inspect_anim_with_rig_names_channels(capsys):
    anim, skel = shared_file("anim/wasp_walk.anim"), shared_file("anim/wasp.skel")
    assert main(["inspect", str(anim), "--rig", str(skel)]) == 0
    out = capsys.readouterr().out
    assert "root.tz" in out and "knee_01_r.rz" in out


def test_inspect_bad_file_exits_1_with_diagnostic(tmp_path, capsys):
    bad = tmp_path / "bad.anim"
    bad.write_text("animation {\n  range 0 1\n  numchannels 1\n  channel {\n    keys 1 {\n      0 nan flat flat\n")
    assert main(["inspect", str(bad)]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:6:9: error[anim-number]" in err


def test_inspect_unknown_type_exits_1(tmp_path, capsys):
    other = tmp_path / "notes.txt"
    other.write_text("hello")
    assert main(["inspect", str(other)]) == 1
    assert "format-unknown" in capsys.readouterr().err


def test_inspect_missing_file_exits_2(capsys):
    assert main(["inspect", "/nonexistent/wasp.skel"]) == 2
    assert "file-not-found" in capsys.readouterr().err


def test_inspect_a_folder_or_a_graph_document_says_what_it_is(tmp_path, capsys):
    """A folder is 'a directory', not 'unknown file type'; a graph document points to validate."""
    assert main(["inspect", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "error[file-unreadable]: this is a directory, not a file" in err
    doc = tmp_path / "walk.yaml"
    doc.write_text("graphrt: 1\n")
    assert main(["inspect", str(doc)]) == 1
    err = capsys.readouterr().err
    assert "error[format-unknown]" in err and "graphrt validate" in err


def test_inspect_anim_with_the_wrong_rig_is_the_anim_rig_error(capsys):
    """Review R6 A4: `inspect X.anim --rig WRONG.skel` refuses the pair with the same
    diagnostic as `plot` and `load_clip`, instead of silently naming channels channelN."""
    anim, tube = shared_file("anim/wasp_walk.anim"), shared_file("anim/tube.skel")
    assert main(["inspect", str(anim), "--rig", str(tube)]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert f"{anim}:" in captured.err and "error[anim-rig]" in captured.err
    assert "the clip has 72 channels but rig 'tube' has 9 floats" in captured.err
    assert main(["plot", str(anim), "--rig", str(tube), "-o", "/nonexistent/x.png"]) == 1
    plot_err = capsys.readouterr().err
    assert plot_err.strip() == captured.err.strip()        # the very same line


def test_inspect_a_gltf_skin_without_a_mesh_says_none_not_unreadable(tmp_path, capsys):
    """Review R6 D3: a rig shipped without a mesh is not a broken file."""
    path = tmp_path / "rig_only.gltf"
    path.write_text('{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "scene": 0, '
                    '"nodes": [{"name": "hips", "children": [1]}, {"name": "knee", "translation": [0, -0.5, 0]}], '
                    '"skins": [{"joints": [0, 1]}]}')
    assert main(["inspect", str(path)]) == 0
    out = capsys.readouterr().out
    assert "rig: 2 joints from skin 0" in out
    assert "  skinned mesh: none (no node has both a mesh and a skin)" in out and "unreadable" not in out
