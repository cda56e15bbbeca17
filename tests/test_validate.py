"""Validation: the invalid corpus (exact code, line and column per file), the valid
documents, the typed DAG's structure and helpers, asset roots and the asset cache."""
from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import pytest

from graphrt.compile import dag as D
from graphrt.compile.assets import AssetCache, AssetRoots, resolve_reference
from graphrt.compile.codes import SEMANTIC_CODES, all_codes
from graphrt.compile.validate import validate_file, validate_text
from graphrt.diagnostics import GraphError
from graphrt.document.limits import Limits

TESTS = Path(__file__).resolve().parent
CORPUS = TESTS / "invalid"
VALID = TESTS / "data" / "valid"
ASSETS = VALID / "assets"

# Files that cannot carry their expectation in a comment.
SPECIAL = {"unreadable_file.yaml": [("unreadable-file", 0, 0)]}   # a dangling symlink
EXPECT = re.compile(r"expect: ([a-z0-9-]+) (\d+):(\d+)")
LIMITS = re.compile(r"# limits: (\w+)=(\d+)")


def corpus_files() -> list[Path]:
    return sorted(p for p in CORPUS.iterdir() if p.suffix in (".yaml", ".yml", ".json"))


def expectations(path: Path) -> tuple[list[tuple[str, int, int]], Limits]:
    """The `# expect: CODE LINE:COL` entries of a corpus file and its `# limits:` line."""
    if path.name in SPECIAL:
        return SPECIAL[path.name], Limits()
    text = path.read_bytes().decode("utf-8", "replace")
    expected = [(c, int(line), int(col)) for c, line, col in EXPECT.findall(text)]
    limit = LIMITS.search(text)
    return expected, Limits(**{limit.group(1): int(limit.group(2))}) if limit else Limits()


@pytest.mark.parametrize("path", corpus_files(), ids=lambda p: p.name)
def test_corpus_file_reports_exactly_its_expected_problems(path: Path):
    expected, limits = expectations(path)
    assert expected, f"{path.name} declares no `# expect:`"
    result = validate_file(path, [ASSETS], limits=limits)
    got = sorted((d.code, d.line, d.column) for d in result.diagnostics)
    assert got == sorted(expected), "\n".join(d.format() for d in result.diagnostics)
    for d in result.diagnostics:
        assert d.file == str(path)
        assert d.code in all_codes(), d.code


def test_every_catalogued_code_has_a_corpus_file():
    covered = {code for path in corpus_files() for code, _l, _c in expectations(path)[0]}
    missing = sorted(set(all_codes()) - covered)
    assert not missing, f"codes without a corpus file: {missing}"


def test_catalogue_merges_the_reader_codes_and_describes_every_code():
    from graphrt.document.codes import CODES
    codes = all_codes()
    assert set(CODES) <= set(codes) and set(SEMANTIC_CODES) <= set(codes)
    for info in SEMANTIC_CODES.values():
        assert info.summary and info.example and info.fix, info.code


@pytest.mark.parametrize("path", sorted(VALID.glob("*.*")), ids=lambda p: p.name)
def test_valid_documents_have_no_diagnostics(path: Path):
    result = validate_file(path)
    assert result.valid and result.diagnostics == [], [d.format() for d in result.diagnostics]
    assert result.rig is not None and set(result.clips) == set(result.document.clips)


def test_result_carries_rig_clips_and_raises_graph_error():
    ok = validate_file(VALID / "blend.yaml")
    assert ok.rig.name == "tiny" and ok.rig.num_floats == 12
    assert ok.clips["walk"].duration == pytest.approx(1.0)
    assert ok.raise_for_errors() is ok
    bad = validate_file(CORPUS / "unknown_state.yaml", [ASSETS])
    with pytest.raises(GraphError) as info:
        bad.raise_for_errors()
    assert [e.code for e in info.value.errors] == ["unknown-state"]
    assert "did you mean 'crouch'?" in info.value.errors[0].format()


# -- the DAG -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def machine_dag():
    return validate_file(VALID / "machine.yaml").dag


def test_dag_scopes_and_node_kinds(machine_dag):
    scopes = D.scopes(machine_dag)
    assert set(scopes) == {
        "", "parameters", "graphs/locomotion", "machines/top", "machines/greet",
        "machines/top/states/idle", "machines/top/states/moving", "machines/top/states/greeting",
        "machines/top/states/dead", "machines/greet/states/raise", "machines/greet/states/lower",
        "machines/greet/states/done"}
    top = scopes["machines/top"]
    assert top.kind == D.MACHINE and top.output == "machines/top/*"
    assert D.states_of(machine_dag, "machines/top") == [f"machines/top/states/{s}" for s in
                                                        ("idle", "moving", "greeting", "dead")]
    any_node = machine_dag.nodes["machines/top/*"]
    assert any_node["kind"] == "any" and any_node["scope"] == "machines/top"
    idle = machine_dag.nodes["machines/top/states/idle"]
    assert (idle["kind"], idle["type"], idle["initial"], idle["final"]) == ("state", "clip", True, False)
    body = machine_dag.nodes["machines/top/states/idle/body"]
    assert body["type"] == "clip" and body["spec"].clip == "stand" and body["scope"] == "machines/top/states/idle"
    moving = machine_dag.nodes["machines/top/states/moving/body"]
    assert moving["type"] == "graph" and moving["target"] == "graphs/locomotion"
    greeting = machine_dag.nodes["machines/top/states/greeting/body"]
    assert greeting["target"] == "machines/greet" and greeting["sends"] == frozenset({"END"})


def test_dag_dataflow_edges_are_typed_by_port(machine_dag):
    gait = "graphs/locomotion/nodes/gait"
    inputs = {port: (src, d["type"]) for port, src, d in D.inputs_of(machine_dag, gait)}
    assert inputs == {"a": ("graphs/locomotion/nodes/walk_p", "pose"),
                      "b": ("graphs/locomotion/nodes/run_p", "pose"),
                      "t": ("parameters/speed", "float")}
    assert D.topological_order(machine_dag, "graphs/locomotion") == [
        "graphs/locomotion/nodes/walk_p", "graphs/locomotion/nodes/run_p", gait]
    assert D.dependencies(machine_dag, gait) == {"graphs/locomotion/nodes/walk_p",
                                                 "graphs/locomotion/nodes/run_p", "parameters/speed"}
    # the subgraph's output feeds the state body that uses it (an include edge, not dataflow)
    kinds = {d["kind"] for _u, _v, d in machine_dag.in_edges("machines/top/states/moving/body", data=True)}
    assert kinds == {"include"}


def test_dag_transitions_are_a_separate_edge_kind(machine_dag):
    edges = D.transitions_of(machine_dag, "machines/top")
    assert [(u.rsplit("/", 1)[1], v.rsplit("/", 1)[1], d["index"]) for u, v, d in edges] == [
        ("idle", "moving", 0), ("moving", "idle", 1), ("idle", "greeting", 2),
        ("greeting", "idle", 3), ("*", "dead", 4)]
    glob = edges[4][2]
    assert glob["is_global"] and glob["on"] == "DIE" and glob["fade"] == pytest.approx(0.1)
    # conditions read parameters and time_in_state through value edges into the source state
    reads = {(u, d["port"]) for u, _v, d in machine_dag.in_edges("machines/top/states/moving", data=True)
             if d["kind"] == "data"}
    assert reads == {("parameters/speed", "transitions[1].when"), ("parameters/time_in_state", "transitions[1].when")}
    # transitions form cycles (idle <-> moving) but the machine's dataflow order exists
    assert set(D.topological_order(machine_dag, "machines/top")) == set(D.scopes(machine_dag)["machines/top"].nodes)


def test_dag_machines_of_lists_outer_before_inner(machine_dag):
    assert D.machines_of(machine_dag) == ["machines/top", "machines/greet"]
    assert D.machines_of(machine_dag, "machines/top") == ["machines/greet"]
    assert D.machines_of(machine_dag, "graphs/locomotion") == []


def test_dag_reports_cycles_and_includes_as_data():
    doc = """graphrt: 1
nodes:
  a: {type: mirror, input: c}
  b: {type: mirror, input: a}
  c: {type: mirror, input: b}
  d: {type: graph, graph: g}
output: d
graphs:
  g: {nodes: {x: {type: graph, graph: h}}, output: x}
  h: {nodes: {y: {type: graph, graph: g}}, output: y}
"""
    result = validate_text(doc, load_assets=False)
    dag = result.dag
    assert D.dataflow_cycles(dag, "") == [["nodes/a", "nodes/b", "nodes/c"]]
    assert D.include_cycles(dag) == [["graphs/g", "graphs/h"]]
    codes = [d.code for d in result.diagnostics]
    assert codes.count("dataflow-cycle") == 1 and codes.count("recursive-include") == 1
    cycle = next(d for d in result.diagnostics if d.code == "dataflow-cycle")
    assert "c → a → b → c" in cycle.message and (cycle.line, cycle.column) == (3, 28)


# -- machine rules -------------------------------------------------------------------------------

MACHINE = """graphrt: 1
rig: {{joints: {{root: {{channels: [rx]}}}}}}
clips: {{c: {{source: c.anim}}}}
events: [GO, DIE]
nodes:
  main: {{type: state_machine, machine: m}}
output: main
machines:
  m:
    initial: a
    states:
{states}
    transitions:
{transitions}
"""


def machine_codes(states: str, transitions: str) -> list[tuple[str, str]]:
    result = validate_text(MACHINE.format(states=states, transitions=transitions), load_assets=False)
    return sorted((d.code, d.message.split("'")[1] if "'" in d.message else "") for d in result.diagnostics
                  if d.code != "file-missing")


def test_a_global_transition_is_a_way_out_of_every_state_but_its_target():
    states = "      a: {}\n      b: {}\n      dead: {}"
    codes = machine_codes(states, "      - {from: a, on: GO, to: b}\n      - {from: '*', on: DIE, to: dead}")
    assert codes == [("dead-end-state", "dead")]


def test_end_counts_as_a_way_out_only_when_the_player_sends_it():
    looping = machine_codes("      a: {clip: c}\n      b: {final: true}", "      - {from: a, on: END, to: b}")
    assert looping == [("dead-end-state", "a"), ("event-never-sent", "a"),
                       ("event-unhandled", "DIE"), ("event-unhandled", "GO")]
    sends = machine_codes("      a: {clip: c, end: event}\n      b: {final: true}", "      - {from: a, on: END, to: b}")
    assert sends == [("event-unhandled", "DIE"), ("event-unhandled", "GO")]


def test_markers_and_player_events_are_known_events():
    doc = """graphrt: 1
rig: {joints: {root: {channels: [rx]}}}
clips:
  step: {source: step.anim, markers: {foot_down: [0.2]}}
nodes:
  main: {type: state_machine, machine: m}
output: main
machines:
  m:
    initial: a
    states:
      a: {clip: step}
      b: {clip: step, end: event, event: LANDED}
      c: {final: true}
    transitions:
      - {from: a, on: foot_down, to: b}
      - {from: b, on: LANDED, to: c}
      - {from: c, on: foot_down, to: a}
"""
    result = validate_text(doc, load_assets=False)
    assert [(d.code, d.line) for d in result.diagnostics] == [("file-missing", 4), ("event-never-sent", 18)]


def test_time_in_state_in_a_subgraph_used_outside_machines():
    doc = """graphrt: 1
rig: {joints: {root: {channels: [rx]}}}
nodes:
  top: {type: graph, graph: g}
  main: {type: state_machine, machine: m}
  out: {type: dissolve, a: top, b: main, t: 0.5}
output: out
graphs:
  g: {nodes: {p: {type: pose, values: {root.rx: "time_in_state * 2"}}}, output: p}
machines:
  m: {initial: s, states: {s: {graph: g, final: true}}}
"""
    result = validate_text(doc, load_assets=False)
    assert [(d.code, d.line, d.column) for d in result.diagnostics] == [("machine-context", 9, 50)]
    only_states = doc.replace("  top: {type: graph, graph: g}\n", "").replace("a: top", "a: main")
    assert validate_text(only_states, load_assets=False).diagnostics == []


# -- assets ---------------------------------------------------------------------------------------

def test_references_resolve_inside_the_roots_only(tmp_path: Path):
    graph_dir = tmp_path / "graphs"
    graph_dir.mkdir()
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    (outside / "rig.skel").write_text("balljoint root { }\n")
    (graph_dir / "inside.skel").write_text("balljoint root { }\n")
    os.symlink(outside / "rig.skel", graph_dir / "link.skel")
    roots = AssetRoots.for_file(graph_dir / "g.yaml")
    assert resolve_reference("inside.skel", roots).path == (graph_dir / "inside.skel").resolve()
    for ref in ("../elsewhere/rig.skel", str(outside / "rig.skel"), "link.skel"):
        assert resolve_reference(ref, roots).problem[0] == "path-outside-roots", ref
    widened = AssetRoots.for_file(graph_dir / "g.yaml", [outside])
    assert resolve_reference("link.skel", widened).path == (outside / "rig.skel").resolve()
    assert resolve_reference("nope.skel", roots).problem[0] == "file-missing"


def test_outside_paths_are_never_opened(tmp_path: Path, monkeypatch):
    opened = []
    import graphrt.formats as formats
    real = formats.load_rig
    monkeypatch.setattr(formats, "load_rig", lambda p, **kw: opened.append(p) or real(p, **kw))
    shutil.copy(ASSETS / "tiny.skel", tmp_path / "tiny.skel")
    sub = tmp_path / "g"
    sub.mkdir()
    doc = sub / "g.yaml"
    doc.write_text("graphrt: 1\nrig: ../tiny.skel\nnodes: {p: {type: pose, rest: true}}\noutput: p\n")
    result = validate_file(doc, cache=AssetCache())
    assert [d.code for d in result.diagnostics] == ["path-outside-roots"] and opened == []
    result = validate_file(doc, [tmp_path], cache=AssetCache())
    assert result.valid and len(opened) == 1


def test_assets_load_once_for_many_documents(tmp_path: Path):
    shutil.copytree(ASSETS, tmp_path / "assets")
    text = (VALID / "blend.yaml").read_text()
    cache = AssetCache()
    for i in range(20):
        (tmp_path / f"g{i}.yaml").write_text(text)
        assert validate_file(tmp_path / f"g{i}.yaml", cache=cache).valid
    assert cache.loads == 1 + 4          # the rig and four clips, once each
    (tmp_path / "assets" / "walk.anim").write_text((ASSETS / "run.anim").read_text() + "\n")
    assert validate_file(tmp_path / "g0.yaml", cache=cache).valid
    assert cache.loads == 6              # a changed file is read again


def test_load_assets_false_checks_paths_without_reading(tmp_path: Path):
    doc = tmp_path / "g.yaml"
    doc.write_text("graphrt: 1\nrig: missing.skel\nclips: {a: {source: there.anim}}\n"
                   "nodes: {p: {type: clip, clip: a}}\noutput: p\n")
    (tmp_path / "there.anim").write_text("not an anim file")
    result = validate_file(doc, load_assets=False)
    assert [(d.code, d.line) for d in result.diagnostics] == [("file-missing", 2)]
    assert result.rig is None and result.clips == {}


def test_unknown_channels_of_a_bvh_clip_are_listed():
    result = validate_file(CORPUS / "clip_unknown_channel.yaml", [ASSETS])
    err = next(d for d in result.diagnostics if d.code == "clip-unknown-channel")
    assert "tail.rz, tail.rx, tail.ry" in err.message and "tiny" in err.message


def test_docs_list_every_code_with_its_fix():
    text = (TESTS.parent / "docs" / "validation.md").read_text()
    for code, info in all_codes().items():
        row = next((line for line in text.splitlines() if line.startswith(f"| `{code}` |")), None)
        assert row is not None, f"docs/validation.md lacks a row for {code}"
        assert info.fix.replace("|", "\\|") in row, code


@pytest.mark.parametrize("kind, count", [("bilinear", 3), ("trilinear", 7)])
def test_bilinear_needs_4_inputs_and_trilinear_8(kind: str, count: int):
    inputs = ", ".join(["a"] * count)
    keys = "s: 0.5, t: 0.5" + (", u: 0.5" if kind == "trilinear" else "")
    doc = (f"graphrt: 1\nrig: {{joints: {{root: {{channels: [rx]}}}}}}\nnodes:\n  a: {{type: pose, rest: true}}\n"
           f"  b: {{type: {kind}, inputs: [{inputs}], {keys}}}\noutput: b\n")
    result = validate_text(doc, load_assets=False)
    (d,) = result.diagnostics
    column = doc.splitlines()[4].index("[") + 1
    assert (d.code, d.line, d.column, d.path) == ("bad-value", 5, column, ("nodes", "b", "inputs"))
    assert f"got {count}" in d.message


def test_inline_rig_layout_rest_limits_mirror_and_masks():
    from graphrt.compile.inline_rig import build_inline_rig
    from graphrt.document import models as m
    spec = m.RigSpec.model_validate({
        "joints": {
            "hips": {"offset": [0, 1, 0], "channels": ["tx", "ty", "tz", "quat"], "rest_rotation": [1, 0, 0, 0]},
            "leg_l": {"parent": "hips", "offset": [0.1, 0, 0], "channels": ["rx", "rz"], "rest": {"rx": 0.2},
                      "limits": {"rx": [-1.0, 2.0]}},
            "leg_r": {"parent": "hips", "offset": [-0.1, 0, 0], "channels": ["rx", "rz"], "euler_order": "xyz"},
        },
        "floats": {"blink": {"kind": "scalar", "rest": 0.5, "min": 0.0, "max": 1.0},
                   "leg_r.rz": {"max": 0.7}},
        "masks": {"left": ["*_l"]},
    })
    rig, problems = build_inline_rig(spec, "doc")
    assert problems == []
    assert rig.name == "doc" and rig.joint_names == ["hips", "leg_l", "leg_r"]
    assert rig.float_names == ["hips.tx", "hips.ty", "hips.tz", "leg_l.rx", "leg_l.rz", "leg_r.rx", "leg_r.rz", "blink"]
    assert rig.quat_names == ["hips"]
    floats = {f.name: f for f in rig.floats}
    assert floats["hips.ty"].rest == 1.0 and floats["leg_l.rx"].rest == pytest.approx(0.2)
    assert (floats["leg_l.rx"].min, floats["leg_l.rx"].max) == (-1.0, 2.0)
    assert floats["leg_r.rz"].max == 0.7 and floats["blink"].rest == 0.5 and floats["blink"].joint == -1
    leg_r = rig.joints[2]
    assert leg_r.parent == 0 and leg_r.euler == (5, 6) and leg_r.euler_order == "xyz"
    assert rig.joints[1].euler == (4, 3)            # zyx order: rz then rx
    assert rig.joints[0].translation == (0, 1, 2) and rig.joints[0].quat == 0
    # partners by name: leg_l.rx <-> leg_r.rx
    assert floats["leg_l.rx"].mirror == rig.float_index("leg_r.rx")
    assert dict(rig.masks) == {"left": ("*_l",)}


def test_inline_rig_problems_point_into_the_rig():
    doc = """graphrt: 1
rig:
  joints:
    hips: {channels: [rx]}
    spine: {parent: hips, channels: [rx], rest: {ry: 0.1}}
  floats:
    extra: {joint: chest}
nodes:
  p: {type: pose, values: {spine.rx: 0.1, extra: 1.0}}
output: p
"""
    result = validate_text(doc, load_assets=False)
    assert [(d.code, d.line, d.path) for d in result.diagnostics] == [
        ("unknown-channel", 5, ("rig", "joints", "spine", "rest", "ry")),
        ("unknown-joint", 7, ("rig", "floats", "extra", "joint"))]


def test_a_missing_file_suggests_the_reference_to_write_never_a_folder(tmp_path):
    """Review R6 C7: the did-you-mean of `file-missing` keeps the reference's folders
    ('clips/walk.anim', not 'walk.anim') and names files only ('rigs' is a folder)."""
    (tmp_path / "clips").mkdir()
    (tmp_path / "rigs").mkdir()
    shutil.copy(ASSETS / "walk.anim", tmp_path / "clips" / "walk.anim")
    doc = tmp_path / "g.yaml"
    doc.write_text("graphrt: 1\nrig: rig.skel\nclips:\n  walk: {source: clips/wlk.anim}\n"
                   "nodes:\n  a: {type: clip, clip: walk}\noutput: a\n")
    hints = {d.line: d.hint for d in validate_file(doc).diagnostics if d.code == "file-missing"}
    assert hints == {2: None, 4: "did you mean 'clips/walk.anim'?"}


def test_a_rig_key_naming_a_clip_and_a_clip_naming_a_rig_say_so_in_document_words(tmp_path):
    """Review R6 C10: not the loader's Python advice ('use load_clip for .anim files')."""
    shutil.copy(ASSETS / "walk.anim", tmp_path / "walk.anim")
    shutil.copy(ASSETS / "tiny.skel", tmp_path / "tiny.skel")
    doc = tmp_path / "g.yaml"
    doc.write_text("graphrt: 1\nrig: walk.anim\nclips:\n  walk: {source: tiny.skel}\n"
                   "nodes:\n  a: {type: clip, clip: walk}\noutput: a\n")
    got = [(d.code, d.line, d.message, d.hint) for d in validate_file(doc).diagnostics]
    assert got == [
        ("asset-unreadable", 2, "`rig:` names 'walk.anim', a clip file; a rig comes from a .skel, .bvh, .gltf or "
         ".glb file", "list walk.anim under `clips:` and name the rig it was made for under `rig:`"),
        ("asset-unreadable", 4, "clip 'walk' names 'tiny.skel', a rig file; clips come from .anim, .bvh, .gltf or "
         ".glb files", "name tiny.skel under `rig:`")]
    assert not any("load_" in (m or "") + (h or "") for _c, _l, m, h in got)
