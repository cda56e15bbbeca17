"""The validator's asset cache across loads: bound clips are keyed on the rig's structure.

An inline rig is a new `Rig` object on every load, so a cache keyed on the rig object
re-read and re-bound every clip on every repeat load (issue 6's load figure). These tests
pin down what the structural key must do: reuse when nothing changed, re-read an edited
clip file, never serve clips bound to another rig.
"""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np
import pytest

import graphrt
import graphrt.formats
from graphrt.compile.assets import DEFAULT_CACHE, AssetCache, rig_fingerprint
from graphrt.compile.validate import validate_file

# A BVH clip: hips (6 channels) and leg (3), three frames; the leg's z rotation is
# `{leg}` degrees at frame 0 (rewritten by the tests to edit the file).
BVH = """HIERARCHY
ROOT hips
{{
  OFFSET 0 1 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT leg
  {{
    OFFSET 0 -0.5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {{
      OFFSET 0 -0.5 0
    }}
  }}
}}
MOTION
Frames: 3
Frame Time: 0.1
0 1 0 0 0 0 {leg} 0 0
0 1 0.1 0 5 0 20 0 0
0 1 0.2 0 10 0 30 0 0
"""

# An inline rig matching the BVH, plus a scalar `blink` the clip does not animate: its
# bound clip's rest value comes from the rig, so it shows which rig a clip was bound to.
# (Named: an unnamed inline rig takes the file's stem, and the name is part of the key.)
DOC = """graphrt: 1
rig:
  name: biped
  joints:
    hips: {{offset: [0, 1, 0], channels: [tx, ty, tz, rz, rx, ry], euler_order: zxy}}
    leg: {{parent: hips, offset: [0, -0.5, 0], channels: [rz, rx, ry], euler_order: zxy}}
  floats:
    blink: {{kind: scalar, rest: {blink}}}
{extra}clips:
  walk: {{source: walk.bvh}}
nodes:
  play: {{type: clip, clip: walk}}
output: play
"""


def write_clip(folder: Path, leg: float = 10.0) -> Path:
    path = folder / "walk.bvh"
    path.write_text(BVH.format(leg=f"{leg:g}"))
    return path


def write_doc(folder: Path, name: str = "g.yaml", blink: float = 0.25, extra: str = "") -> Path:
    path = folder / name
    path.write_text(DOC.format(blink=blink, extra=extra))
    return path


def touch_later(path: Path) -> None:
    """Give `path` a new mtime (a second after its current one), as an editor saving would."""
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))


@pytest.fixture
def clip_reads(monkeypatch) -> list[str]:
    """The clip files `graphrt.formats.load_clip` reads (a spy on the loader)."""
    reads: list[str] = []
    real = graphrt.formats.load_clip

    def spy(path, *args, **kwargs):
        reads.append(Path(path).name)
        return real(path, *args, **kwargs)

    monkeypatch.setattr(graphrt.formats, "load_clip", spy)
    return reads


def blink_rest(clip) -> float:
    return float(clip.rest_floats[clip.float_names.index("blink")])


def valid(path: Path, cache: AssetCache):
    result = validate_file(path, cache=cache)
    assert not result.errors, result.errors
    return result


# -- reuse ----------------------------------------------------------------------------------------

def test_a_repeat_validation_of_an_inline_rig_document_reuses_its_bound_clips(tmp_path: Path, clip_reads):
    write_clip(tmp_path)
    doc = write_doc(tmp_path)
    cache = AssetCache()
    first = valid(doc, cache)
    second = valid(doc, cache)
    assert first.rig is not second.rig                    # the inline rig is built anew each time
    assert second.clips["walk"] is first.clips["walk"]    # yet its clip is the one bound last time
    assert clip_reads == ["walk.bvh"] and cache.loads == 1


def test_a_repeat_load_of_the_reference_crowd_graph_reads_no_clip_again(tmp_path: Path, clip_reads):
    from graphrt.bench.reference import write_reference_graph
    path = write_reference_graph(tmp_path)
    graphrt.load(path)
    first_reads = len(clip_reads)
    assert first_reads == 14                              # the benchmark's 14 clips, from crowd.gltf
    before = DEFAULT_CACHE.loads
    graph = graphrt.load(path)
    assert len(clip_reads) == first_reads and DEFAULT_CACHE.loads == before
    assert len(graph.clips) >= 1


def test_a_file_rig_the_document_adjusts_reuses_its_clips_too(tmp_path: Path, clip_reads):
    # `masks:` beside `source:` makes a new Rig (dataclasses.replace) on every load, like an inline rig
    write_clip(tmp_path)
    doc = tmp_path / "g.yaml"
    doc.write_text("graphrt: 1\nrig: {source: walk.bvh, masks: {legs: ['leg.*']}}\n"
                   "clips: {walk: {source: walk.bvh}}\nnodes: {play: {type: clip, clip: walk}}\noutput: play\n")
    cache = AssetCache()
    first = valid(doc, cache)
    second = valid(doc, cache)
    assert first.rig is not second.rig and second.rig.masks["legs"] == ("leg.*",)
    assert second.clips["walk"] is first.clips["walk"]
    assert clip_reads == ["walk.bvh"]
    loads = cache.loads                                   # the rig and the clip, one read each
    assert loads == 2
    write_clip(tmp_path, leg=40)                          # the rig file (which is also the clip) changes
    touch_later(tmp_path / "walk.bvh")
    third = valid(doc, cache)
    assert cache.loads == loads + 2 and third.clips["walk"] is not first.clips["walk"]


# -- invalidation ---------------------------------------------------------------------------------

def test_an_edited_clip_file_is_read_again(tmp_path: Path, clip_reads):
    clip_file = write_clip(tmp_path, leg=10)
    doc = write_doc(tmp_path)
    cache = AssetCache()
    before = valid(doc, cache).clips["walk"]
    write_clip(tmp_path, leg=40)                          # same size, other content
    touch_later(clip_file)
    after = valid(doc, cache).clips["walk"]
    assert clip_reads == ["walk.bvh", "walk.bvh"]
    leg = before.float_names.index("leg.rz")
    assert before.evaluate(np.array([0.0])).floats[0, leg] == pytest.approx(np.radians(10))
    assert after.evaluate(np.array([0.0])).floats[0, leg] == pytest.approx(np.radians(40))


def test_an_edited_inline_rig_is_not_served_clips_bound_to_the_old_one(tmp_path: Path, clip_reads):
    write_clip(tmp_path)
    doc = write_doc(tmp_path, blink=0.25)
    cache = AssetCache()
    old = valid(doc, cache).clips["walk"]
    assert blink_rest(old) == 0.25

    write_doc(tmp_path, blink=0.75)                       # a rest value
    rest_edit = valid(doc, cache).clips["walk"]
    assert rest_edit is not old and blink_rest(rest_edit) == 0.75

    write_doc(tmp_path, blink=0.75, extra="")             # unchanged again: reused
    assert valid(doc, cache).clips["walk"] is rest_edit

    joint_edit_doc = DOC.format(blink=0.75, extra="").replace(
        "  floats:", "    foot: {parent: leg, offset: [0, -0.5, 0], channels: [rx]}\n  floats:")
    doc.write_text(joint_edit_doc)                        # a joint more
    joint_edit = validate_file(doc, cache=cache)
    clip = joint_edit.clips["walk"]
    assert clip is not rest_edit
    assert clip.float_names == tuple(joint_edit.rig.float_names) and "foot.rx" in clip.float_names
    assert clip_reads == ["walk.bvh"] * 3


def test_two_documents_with_different_inline_rigs_get_clips_bound_to_their_own(tmp_path: Path, clip_reads):
    write_clip(tmp_path)
    a = write_doc(tmp_path, "a.yaml", blink=0.25)
    b = write_doc(tmp_path, "b.yaml", blink=0.75)
    same_as_a = write_doc(tmp_path, "a_again.yaml", blink=0.25)
    cache = AssetCache()
    seen = {}
    for path in (a, b, a, b, same_as_a):
        clip = valid(path, cache).clips["walk"]
        assert blink_rest(clip) == (0.75 if path == b else 0.25)
        seen.setdefault(blink_rest(clip), set()).add(id(clip))
    assert all(len(ids) == 1 for ids in seen.values())    # one bound clip per distinct rig ...
    assert clip_reads == ["walk.bvh", "walk.bvh"]         # ... each read once


# -- the fingerprint ------------------------------------------------------------------------------

def test_rigs_built_alike_share_a_fingerprint_and_any_field_changes_it(tmp_path: Path):
    write_clip(tmp_path)
    doc = write_doc(tmp_path)
    rig = validate_file(doc, cache=AssetCache()).rig
    again = validate_file(doc, cache=AssetCache()).rig
    assert rig is not again and rig_fingerprint(rig) == rig_fingerprint(again)

    blink = rig.float_index("blink")
    floats = list(rig.floats)
    floats[blink] = dataclasses.replace(floats[blink], rest=-0.0)
    zero = dataclasses.replace(rig, floats=tuple(floats))
    floats[blink] = dataclasses.replace(floats[blink], rest=0.0)
    changed = {
        "name": dataclasses.replace(rig, name="other"),
        "rest -0.0": zero,
        "rest 0.0": dataclasses.replace(rig, floats=tuple(floats)),
        "euler order": dataclasses.replace(rig, joints=(dataclasses.replace(rig.joints[0], euler_order="zyx"),)
                                           + rig.joints[1:]),
        "parent": dataclasses.replace(rig, joints=rig.joints[:1] + (dataclasses.replace(rig.joints[1], parent=-1),)),
        "mirror plane": dataclasses.replace(rig, mirror_plane="z"),
        "mirror sign": dataclasses.replace(rig, floats=(dataclasses.replace(rig.floats[0], mirror_sign=1.0
                                                                            if rig.floats[0].mirror_sign < 0 else -1.0),)
                                           + rig.floats[1:]),
        "masks": dataclasses.replace(rig, masks={"legs": ("leg.*",)}),
    }
    digests = {what: rig_fingerprint(r) for what, r in changed.items()}
    digests["original"] = rig_fingerprint(rig)
    assert len(set(digests.values())) == len(digests), digests


def test_a_rig_that_cannot_be_fingerprinted_keeps_its_own_key(tmp_path: Path):
    write_clip(tmp_path)
    rig = validate_file(write_doc(tmp_path), cache=AssetCache()).rig
    odd = dataclasses.replace(rig, masks={"legs": lambda: None})   # not picklable
    alike = dataclasses.replace(rig, masks={"legs": lambda: None})
    assert rig_fingerprint(odd) == rig_fingerprint(odd) != rig_fingerprint(alike)
    assert rig_fingerprint(odd) != rig_fingerprint(rig)


def test_clips_naming_one_file_resolve_it_once_and_a_missing_one_is_reported_for_each(tmp_path: Path, monkeypatch):
    import graphrt.compile.validate as validate
    write_clip(tmp_path)
    calls: list[str] = []
    real = validate.resolve_reference
    monkeypatch.setattr(validate, "resolve_reference", lambda ref, roots: calls.append(ref) or real(ref, roots))
    doc = write_doc(tmp_path)
    doc.write_text(doc.read_text().replace(
        "  walk: {source: walk.bvh}\n",
        "  walk: {source: walk.bvh}\n  again: {source: walk.bvh}\n  gone: {source: nope.bvh}\n"
        "  gone_too: {source: nope.bvh}\n"))
    result = validate_file(doc, cache=AssetCache())
    assert sorted(calls) == ["nope.bvh", "walk.bvh"]
    assert result.clips["again"] is result.clips["walk"]
    missing = [d for d in result.diagnostics if d.code == "file-missing"]
    assert [d.path for d in missing] == [("clips", "gone", "source"), ("clips", "gone_too", "source")]


def test_a_clip_file_swapped_for_another_of_the_same_size_and_mtime_is_read_again(tmp_path: Path, clip_reads):
    clip_file = write_clip(tmp_path, leg=10)
    doc = write_doc(tmp_path)
    cache = AssetCache()
    before = valid(doc, cache).clips["walk"]
    old = clip_file.stat()
    staged = tmp_path / "staged.bvh"
    staged.write_text(BVH.format(leg="40"))                # same size, other content ...
    os.utime(staged, ns=(old.st_atime_ns, old.st_mtime_ns))  # ... and the old mtime kept (cp -p)
    os.replace(staged, clip_file)
    assert (clip_file.stat().st_size, clip_file.stat().st_mtime_ns) == (old.st_size, old.st_mtime_ns)
    after = valid(doc, cache).clips["walk"]
    leg = after.float_names.index("leg.rz")
    assert after is not before and clip_reads == ["walk.bvh", "walk.bvh"]
    assert after.evaluate(np.array([0.0])).floats[0, leg] == pytest.approx(np.radians(40))
