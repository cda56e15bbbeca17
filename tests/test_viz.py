"""Pictures: graphs drawn as .dot/.svg/.png, clip plots, stick figures, and their CLIs."""
from __future__ import annotations

import struct
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import graphrt
from graphrt.cli.main import main as cli
from graphrt.viz import draw as D

PROJECT = Path(__file__).resolve().parent.parent
GRAPHS = PROJECT / "graphs"
RIG = GRAPHS / "rigs" / "humanoid.skel"
SVG = "{http://www.w3.org/2000/svg}"


def png_size(path: Path) -> tuple[int, int]:
    """(width, height) from a PNG's IHDR chunk; fails unless the file is a PNG."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def svg_texts(path: Path) -> list[str]:
    root = ET.parse(path).getroot()
    assert root.tag == f"{SVG}svg"
    return [t.text or "" for t in root.iter(f"{SVG}text")]


# -- draw -------------------------------------------------------------------------------------------

def test_svg_of_the_complex_jump_names_every_state_and_event(tmp_path):
    out = D.draw(GRAPHS / "complex_jump.yaml", tmp_path / "jump.svg")
    texts = svg_texts(out)
    for state in ("stand", "stand2crouch", "crouch", "takeoff", "hop", "float", "land"):
        assert state in texts
    for label in ("JUMP_PRESS", "JUMP_RELEASE", "NEAR_GROUND", "END"):
        assert label in texts
    assert "machine jump  (in node main)" in texts
    root = ET.parse(out).getroot()
    width, height = float(root.get("width")), float(root.get("height"))
    # every drawn element lies inside the picture
    for rect in root.iter(f"{SVG}rect"):
        assert float(rect.get("x")) + float(rect.get("width")) <= width + 0.5
        assert float(rect.get("y")) + float(rect.get("height")) <= height + 0.5


def test_machine_columns_follow_the_lecture_chain():
    dag = D.load_dag(GRAPHS / "complex_jump.yaml")
    frame = D._frames(dag).children[0]
    x = {n.rsplit("/", 1)[-1]: b.x for n, b in frame.boxes.items()}
    assert x["stand"] < x["stand2crouch"] < x["crouch"] < x["takeoff"] < x["float"] < x["land"]
    assert x["hop"] == pytest.approx(x["crouch"], abs=40)        # both one step after stand2crouch


def test_nested_machine_and_subgraph_are_clusters_inside_their_user():
    dag = D.load_dag(GRAPHS / "character.yaml")
    root = D._frames(dag)
    (character,) = root.children
    assert character.title.startswith("machine character")
    titles = [c.title for c in character.children]
    assert titles == ["graph locomotion  (in state ground)", "machine air  (in state air)"]
    # the global transitions start at the machine's '*' node
    globals_ = [(u, v, label) for u, v, label, d in character.edges if d["is_global"]]
    assert {(v.rsplit("/", 1)[-1], label.split()[0]) for _u, v, label in globals_} == {("hit", "HIT"), ("dead", "DIE")}
    assert all(u == character.any_node for u, _v, _l in globals_)


def test_dot_has_clusters_edges_and_the_global_star(tmp_path):
    out = D.draw(GRAPHS / "character.yaml", tmp_path / "character.dot")
    text = out.read_text()
    assert text.startswith('digraph "character" {')
    assert text.count("subgraph cluster_") == 4          # top level, machine, locomotion, air
    assert text.count("{") == text.count("}")
    assert '"machines/character/*" -> "machines/character/states/hit" [label="HIT 0.05s"' in text
    assert '"graphs/locomotion/nodes/walk_p" -> "graphs/locomotion/nodes/gait" [label="(1.4)"]' in text
    assert "peripheries=2" in text                        # the final states


def test_dataflow_layers_put_sources_left_of_their_consumers(tmp_path):
    dag = D.load_dag(GRAPHS / "body_turn.yaml")
    frame = D._frames(dag)
    x = {n.rsplit("/", 1)[-1]: b for n, b in frame.boxes.items()}
    for u, v, _label, _d in frame.edges:
        a, b = frame.boxes[u], frame.boxes[v]
        assert a.x + a.w < b.x
    assert frame.output.endswith("turned")
    assert max(b.x for b in x.values()) == x["turned"].x


def test_png_of_a_graph(tmp_path):
    out = D.draw(GRAPHS / "walk_run.yaml", tmp_path / "walk_run.png")
    w, h = png_size(out)
    scene = D.scene_of(D.load_dag(GRAPHS / "walk_run.yaml"))
    assert abs(w - scene.width) <= 1 and abs(h - scene.height) <= 1      # 1 scene unit = 1 pixel


def test_draw_refuses_an_unknown_format(tmp_path):
    with pytest.raises(ValueError, match="choose a .svg, .png or .dot"):
        D.draw(GRAPHS / "walk_run.yaml", tmp_path / "walk_run.jpg")


def test_draw_cli_exit_codes(tmp_path, capsys):
    assert cli(["draw", str(GRAPHS / "simple_jump.yaml"), "-o", str(tmp_path / "s.svg")]) == 0
    assert "jump" in svg_texts(tmp_path / "s.svg")
    assert cli(["draw", str(tmp_path / "missing.yaml")]) == 2
    assert cli(["draw", str(GRAPHS / "simple_jump.yaml"), "-o", str(tmp_path / "s.gif")]) == 2
    bad = tmp_path / "bad.yaml"
    bad.write_text("graphrt: 1\nnodes: 3\n")
    assert cli(["draw", str(bad), "-o", str(tmp_path / "b.svg")]) == 1
    err = capsys.readouterr().err
    assert "bad.yaml:2:8: error[wrong-type]" in err
    assert not (tmp_path / "b.svg").exists()


# -- plots and poses ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def rig():
    return graphrt.load_rig(RIG)


def test_plot_clip_writes_a_png(tmp_path, rig):
    from graphrt.viz.plot import plot_clip
    clip = graphrt.load_clip(GRAPHS / "clips" / "walk.anim", rig=rig)
    out = plot_clip(clip, tmp_path / "walk.png", channels=["hip_*.rx", "knee_*.rx"], dpi=50)
    w, h = png_size(out)
    assert w > 200 and h > 100


def test_clip_panels_group_channels_by_side():
    from graphrt.viz.plot import _channel_groups
    names = ["root.tx", "root.rx", "hip_l.rx", "hip_r.rx", "knee_l.rx", "still.rx"]
    moving = np.array([True, True, True, True, True, False])
    groups = dict(_channel_groups(names, moving))
    assert groups == {"translations (m)": [0], "centre": [1], "left": [2, 4], "right": [3]}


def test_unnamed_channels_are_grouped_by_index_not_by_side():
    """Review R6 D5: an .anim without --rig has channel0 … and no sides: no 'centre 1 …'."""
    from graphrt.viz.plot import _channel_groups
    names = [f"channel{i}" for i in range(20)]
    moving = np.array([i != 3 for i in range(20)])
    assert _channel_groups(names, moving) == [
        ("channels 0–8", [0, 1, 2, 4, 5, 6, 7, 8]), ("channels 9–16", list(range(9, 17))),
        ("channels 17–19", [17, 18, 19])]


def test_stick_figures_of_a_clip(tmp_path, rig):
    from graphrt.viz.pose import draw_clip_frames, skeleton
    clip = graphrt.load_clip(GRAPHS / "clips" / "walk.anim", rig=rig)
    out = draw_clip_frames(rig, clip, tmp_path / "walk.png", frames=4, dpi=40)
    w, h = png_size(out)
    assert w > h > 0
    sk = skeleton(rig, clip.evaluate(np.array([0.0])))
    # one bone per non-root joint, plus a tip for the hands and toes; one head circle
    assert sk.segments.shape[1] == len(rig.joints) - 1 + 4
    assert sk.heads.shape[1] == 1
    assert sk.colours.count("#1f5fbf") == sk.colours.count("#c8322d") > 0


def test_side_of_reads_common_naming_conventions():
    from graphrt.viz.pose import side_of
    assert [side_of(n) for n in ("hip_l", "knee_r", "LeftUpLeg", "RightArm", "mixamorig:LeftHand",
                                 "l_hip", "spine", "Hips", "clavicle_l")] == \
        ["l", "r", "l", "r", "l", "l", "", "", "l"]


def test_plot_cli_for_a_clip_and_usage_errors(tmp_path):
    anim = str(GRAPHS / "clips" / "jump.anim")
    assert cli(["plot", anim, "--rig", str(RIG), "-o", str(tmp_path / "j.png"), "--channel", "root.t*"]) == 0
    png_size(tmp_path / "j.png")
    assert cli(["plot", anim, "--rig", str(RIG), "--pose", "--frames", "3", "-o", str(tmp_path / "p.png")]) == 0
    png_size(tmp_path / "p.png")
    assert cli(["plot", anim, "--pose", "-o", str(tmp_path / "x.png")]) == 2      # .anim --pose needs --rig
    assert cli(["plot", anim, "-o", str(tmp_path / "x.svg")]) == 2
    assert cli(["plot", str(tmp_path / "none.anim")]) == 2


def test_plot_cli_draws_a_real_bvh(tmp_path):
    from conftest import shared_file
    bvh = shared_file("bvh/cmu_12_01_walk.bvh")
    out = tmp_path / "bvh.png"
    assert cli(["plot", str(bvh), "--scale", "0.056444", "--pose", "--frames", "3", "--duration", "1",
                "-o", str(out)]) == 0
    png_size(out)


def _runtime_available() -> bool:
    try:
        import graphrt.runtime.instances  # noqa: F401
    except ImportError:
        return False
    return True


needs_runtime = pytest.mark.skipif(not _runtime_available(), reason="the runtime (graphrt.runtime.instances) is not built yet")


@needs_runtime
def test_plot_run_of_the_complex_jump(tmp_path):
    from graphrt.viz.plot import plot_record, record_run
    graph = graphrt.load(GRAPHS / "complex_jump.yaml")
    rec = record_run(graph, duration=2.0, fps=30, events=[(0.2, "JUMP_PRESS"), (0.8, "JUMP_RELEASE")])
    seq = rec.states["main"]
    visited = [s for i, s in enumerate(seq) if i == 0 or s != seq[i - 1]]
    assert visited[:6] == ["stand", "stand2crouch", "crouch", "takeoff", "float", "land"]
    assert rec.mover[:, 1].max() > 0.3
    out = plot_record(rec, tmp_path / "run.png", dpi=40)
    png_size(out)


@needs_runtime
def test_plot_cli_for_a_graph(tmp_path):
    out = tmp_path / "loco.png"
    assert cli(["plot", str(GRAPHS / "locomotion.yaml"), "--set", "speed=2", "--duration", "1", "-o", str(out)]) == 0
    png_size(out)
    out2 = tmp_path / "loco_pose.png"
    assert cli(["plot", str(GRAPHS / "locomotion.yaml"), "--set", "speed=2", "--duration", "1", "--pose",
                "--frames", "3", "-o", str(out2)]) == 0
    png_size(out2)


@needs_runtime
def test_run_record_rebuilds_state_weights_from_the_trace():
    from graphrt.viz.plot import record_run
    graph = graphrt.load(GRAPHS / "character.yaml")
    rec = record_run(graph, duration=1.5, fps=120, sets={"speed": 1.4}, events=[(0.5, "JUMP_PRESS")])
    ground, air = rec.weights["main/ground"], rec.weights["main/air"]
    total = sum(rec.weights.values())
    np.testing.assert_allclose(total, 1.0, atol=1e-12)
    start = rec.time[np.argmax(np.array(rec.states["main"]) != "ground")] - 1 / 120   # the transition's update
    fade = 0.1                                                # ground -> air in character.yaml
    for dt, want in ((0.0, 0.0), (0.05, 0.5), (0.1, 1.0), (0.5, 1.0)):
        i = np.argmin(np.abs(rec.time - (start + dt)))
        exact = np.clip((rec.time[i] - start) / fade, 0, 1)
        assert air[i] == pytest.approx(exact, abs=1 / 120 / fade + 1e-9)
        assert exact == pytest.approx(want, abs=0.1)
    assert ground[0] == 1.0 and ground[-1] == 0.0


def test_plot_cli_refuses_bad_numbers_before_any_work(tmp_path, capsys):
    """Review R6 A2/C2: `--frames 0`, `--fps 0`, `--duration 0/-2` are usage errors
    (one line, exit 2), not a numpy error or a backwards plot."""
    anim = str(GRAPHS / "clips" / "walk.anim")
    graph = str(GRAPHS / "locomotion.yaml")
    cases = [
        ([anim, "--rig", str(RIG), "--pose", "--frames", "0"], "--frames must be at least 1"),
        ([graph, "--pose", "--frames", "0"], "--frames must be at least 1"),
        ([graph, "--fps", "0"], "--fps must be a positive number"),
        ([anim, "--rig", str(RIG), "--duration", "-2"], "--duration must be a positive number"),
        ([graph, "--duration", "0"], "--duration must be a positive number"),
    ]
    for argv, message in cases:
        out = tmp_path / "x.png"
        assert cli(["plot", *argv, "-o", str(out)]) == 2, argv
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err, (argv, err)
        assert not out.exists()


def test_plot_cli_channel_that_matches_nothing_is_an_input_problem(tmp_path, capsys):
    """Review R6 C2: a `--channel` glob that matches no channel exits 1 naming close
    channels, instead of writing an empty panel."""
    anim = str(GRAPHS / "clips" / "walk.anim")
    out = tmp_path / "c.png"
    assert cli(["plot", anim, "--rig", str(RIG), "--channel", "knee_l.rxx", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "--channel 'knee_l.rxx' matches no channel of clip" in err
    assert "'knee_l.rx'" in err                      # the close name to write
    assert not out.exists()
    assert cli(["plot", anim, "--channel", "nope*", "-o", str(out)]) == 1
    assert "channels: channel0, channel1" in capsys.readouterr().err   # no rig: the names it has
    # one good pattern among several still needs every pattern to match
    assert cli(["plot", anim, "--rig", str(RIG), "--channel", "knee_*", "--channel", "nope*",
                "-o", str(out)]) == 1
    assert cli(["plot", anim, "--rig", str(RIG), "--channel", "knee_*", "-o", str(out)]) == 0
    png_size(out)


def test_event_names_close_in_time_share_one_label():
    """Review R6 D4: names of events a label's width apart printed over each other."""
    from graphrt.viz.plot import _event_labels
    t = np.arange(1, 301) / 60.0                              # 5 s at 60 fps
    events = [[] for _ in t]
    events[59] = ["JUMP_PRESS"]                               # 1.0 s
    events[61] = ["left_foot_down", "JUMP_PRESS"]             # 1.033 s: within 1.2 % of 5 s
    events[179] = ["END"]                                     # 3.0 s
    assert _event_labels(t, events) == [(1.0, ["JUMP_PRESS", "left_foot_down"]), (3.0, ["END"])]


def test_drawn_states_and_transitions_show_rate_and_curve(tmp_path):
    """Review R6 D4: a state's non-default rate/start and a transition's smoothstep show."""
    doc = tmp_path / "m.yaml"
    doc.write_text("""graphrt: 1
rig: {joints: {root: {channels: [rx]}}}
clips: {c: {source: c.anim}}
parameters: {go: {type: bool}}
nodes: {main: {type: state_machine, machine: m}}
output: main
machines:
  m:
    initial: a
    states:
      a: {clip: c}
      b: {clip: c, end: stop, rate: -1, start: 0.5}
    transitions:
      - {from: a, when: go, to: b, fade: 0.3, curve: smoothstep}
      - {from: b, when: "not go", to: a, fade: 0.2}
""")
    texts = svg_texts(D.draw(doc, tmp_path / "m.svg"))
    assert "clip c (stop, rate -1, from 0.5s)" in texts and "clip c" in texts
    assert "[go] 0.3s smoothstep" in texts and "[not go] 0.2s" in texts
