"""Validation of graphs on glTF rigs: the loader gives every joint translation, rotation
and scale channels, so only gaps that matter are warned about (channels a clip lacks
while another clip of the document animates them)."""
from __future__ import annotations

from conftest import shared_file

from graphrt.compile.validate import validate_file


def _document(tmp_path, source, clips: dict[str, str]) -> str:
    lines = ["graphrt: 1", "name: gltf", f"rig: {source}", "clips:"]
    lines += [f"  {name}: {{source: {source}, animation: '{anim}'}}" for name, anim in clips.items()]
    lines += ["nodes:"]
    names = list(clips)
    lines += [f"  p_{n}: {{type: clip, clip: {n}}}" for n in names]
    lines += [f"  mix: {{type: dissolve, a: p_{names[0]}, b: p_{names[1]}, t: 0.5}}", "output: mix", ""]
    path = tmp_path / "g.yaml"
    path.write_text("\n".join(lines))
    return path


def test_fox_clips_that_animate_the_same_channels_give_no_warning(tmp_path):
    fox = shared_file("gltf/Fox.glb")
    doc = _document(tmp_path, fox, {"walk": "Walk", "run": "Run"})
    result = validate_file(doc, roots=[fox.parent])
    assert result.valid and [d.code for d in result.diagnostics] == []


def test_a_clip_lacking_what_another_clip_animates_is_warned(tmp_path):
    glb = shared_file("gltf/InterpolationTest.glb")
    doc = _document(tmp_path, glb, {"scale": "Step Scale", "turn": "Linear Rotation"})
    result = validate_file(doc, roots=[glb.parent])
    warned = {d.message.split("'")[1]: d for d in result.diagnostics if d.code == "clip-missing-channel"}
    assert set(warned) == {"scale", "turn"}
    # each names the other clip's channels, not the rig's every unanimated channel
    assert "no track for Cube.sx, Cube.sy, Cube.sz (they keep the rest pose)" in warned["turn"].message
    assert "no track for Cube.005 (they keep the rest pose)" in warned["scale"].message
    assert (warned["scale"].line, warned["turn"].line) == (5, 6)
