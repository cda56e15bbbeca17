"""Review R2 of issues 4 and 5: behaviours a user hit that no other test covered.

Graphs are written into tmp_path and read the runtime fixtures (tests/data/runtime: the
tiny rig, clips whose root.tx = base + local time) through `roots=`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graphrt
from graphrt.cli.main import main

DATA = Path(__file__).parent / "data" / "runtime"
GRAPHS = Path(__file__).parent.parent / "graphs"

# odd37.anim: root.tx = 60 + u for local time u in [0, 0.37] (make_fixtures.py).
BACKWARDS_STATE = f"""\
graphrt: 1
name: backwards_state
rig: {DATA / 'tiny.skel'}
clips:
  loop1: {{source: {DATA / 'clips/loop1.anim'}}}
  odd37: {{source: {DATA / 'clips/odd37.anim'}}}
events: [GO]
nodes:
  main: {{type: state_machine, machine: m}}
output: main
machines:
  m:
    initial: idle
    states:
      idle: {{clip: loop1}}
      rev: {{clip: odd37, end: event, rate: -1}}
    transitions:
      - {{from: idle, on: GO, to: rev}}
      - {{from: rev, on: END, to: idle}}
"""

BACKWARDS_NODE = f"""\
graphrt: 1
name: backwards_node
rig: {DATA / 'tiny.skel'}
clips:
  odd37: {{source: {DATA / 'clips/odd37.anim'}}}
parameters:
  r: {{type: float, default: -1, min: -2, max: 2}}
nodes:
  p: {{type: clip, clip: odd37, rate: r, end: hold}}
output: p
"""


def _load(tmp_path: Path, text: str):
    path = tmp_path / "g.yaml"
    path.write_text(text)
    return graphrt.load(path, roots=[DATA])


def test_backwards_event_state_sends_end_after_its_duration(tmp_path):
    """DESIGN: "playing backwards hits the start the same way" — a rate −1 state with
    `end: event` plays its clip from the end down to 0 and sends END 0.37 s later."""
    crowd = _load(tmp_path, BACKWARDS_STATE).instantiate(1)
    crowd.send("GO")
    frame = crowd.update(0.1)
    assert frame.pose.floats[0, 0] == pytest.approx(60.27)      # 0.1 s before the end
    for _ in range(5):
        crowd.update(0.1)
    rows = crowd.trace().records()
    assert [(r["from"], r["to"]) for r in rows] == [("idle", "rev"), ("rev", "idle")]
    assert rows[1]["time"] == pytest.approx(0.37)


def test_backwards_hold_node_plays_from_the_end_to_the_start(tmp_path):
    crowd = _load(tmp_path, BACKWARDS_NODE).instantiate(1)
    tx = [crowd.update(0.1).pose.floats[0, 0] for _ in range(5)]
    np.testing.assert_allclose(tx, [60.27, 60.17, 60.07, 60.0, 60.0])


def test_explain_takes_the_state_path_the_summary_shows(capsys):
    """The summary prints `air/float`; `--explain air/float` explains that state."""
    code = main(["run", str(GRAPHS / "character.yaml"), "--duration", "0.1", "--explain", "air/float"])
    out = capsys.readouterr().out
    assert code == 0
    assert "ways out of main/air/float" in out and "waits for event NEAR_GROUND" in out


def test_explain_of_an_unknown_state_lists_the_states(capsys):
    code = main(["run", str(GRAPHS / "character.yaml"), "--duration", "0.1", "--explain", "air/flaot"])
    err = capsys.readouterr().err
    assert code == 1
    assert "'main/air/flaot'" in err and "main/air/float" in err


ROOT = Path(__file__).parent.parent
_WALL = " ms wall ("          # the summary's first line: wall time differs run to run


def _run_transcripts(doc: str) -> list[tuple[list[str], list[str]]]:
    """`$ graphrt run …` blocks of a docs page: (argv, the output lines shown)."""
    out, lines = [], (ROOT / "docs" / doc).read_text().splitlines()
    for i, line in enumerate(lines):
        if line.startswith("$ graphrt run "):
            shown = []
            for nxt in lines[i + 1:]:
                if nxt.startswith("```") or nxt.startswith("$ "):
                    break
                shown.append(nxt)
            out.append((line[len("$ graphrt "):].split(), shown))
    return out


@pytest.mark.parametrize("doc", ["api.md", "state-machines.md"])
def test_run_transcripts_in_the_docs_are_what_run_prints(doc, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    blocks = _run_transcripts(doc)
    assert blocks
    for argv, shown in blocks:
        assert main(argv) == 0
        printed = capsys.readouterr().out.splitlines()
        for line in shown:
            if _WALL not in line:
                assert line in printed, f"docs/{doc}: {' '.join(argv)}"


def test_nested_state_is_reported_where_live_only_through_is_live():
    """docs/api.md: a nested machine that is not live keeps reporting its last state;
    `is_live` says where it runs."""
    crowd = graphrt.load(GRAPHS / "character.yaml").instantiate(3)
    crowd.send("JUMP_PRESS", where=[1])
    crowd.update(1 / 60)
    np.testing.assert_array_equal(crowd.state("main"), ["ground", "air/takeoff", "ground"])
    np.testing.assert_array_equal(crowd.is_live("main/air"), [False, True, False])
    assert crowd.state("main/air")[1] == "takeoff"


def test_instance_set_takes_a_ground_height_function():
    crowd = graphrt.load(GRAPHS / "locomotion.yaml").instantiate(2)
    crowd.set("speed", 1.4)
    crowd.set_ground(lambda x, z: 0.5 + 0.1 * z)
    for _ in range(60):
        frame = crowd.update(1 / 60)
    pos = frame.mover[:, :3, 3]
    assert pos[0, 2] > 0.5
    np.testing.assert_allclose(pos[:, 1], 0.5 + 0.1 * pos[:, 2])


def test_set_ground_errors_name_the_problem():
    crowd = graphrt.load(GRAPHS / "locomotion.yaml").instantiate(1)
    with pytest.raises(TypeError, match="height_fn"):
        crowd.set_ground(0.5)
    no_mover = graphrt.load(GRAPHS / "stand_walk.yaml").instantiate(1)
    with pytest.raises(ValueError, match="no `mover:`"):
        no_mover.set_ground(lambda x, z: 0 * x)


def test_bvh_walk_world_root_path_is_the_capture_at_every_frame(tmp_path):
    """Issue 4, Must show: mover ∘ in-place root = the captured root, through the runtime."""
    from conftest import SHARED_DATA, shared_file
    from shared_documents import shared_document
    raw = graphrt.load_clip(shared_file("bvh/cmu_12_01_walk.bvh"), scale=0.056444)
    crowd = graphrt.load(shared_document("bvh_walk.yaml", tmp_path), roots=[SHARED_DATA]).instantiate(1)
    dt = 1 / 60
    k = np.arange(1, int(raw.duration / dt) + 1)
    worlds = []
    for _ in k:
        frame = crowd.update(dt)
        worlds.append(frame.mover[0] @ np.r_[frame.pose.floats[0, :3], 1.0])
    src = raw.evaluate(raw.start + k * dt).floats[:, :3]
    src[:, [0, 2]] -= raw.evaluate(np.array([raw.start])).floats[0, [0, 2]]
    assert np.ptp(src[:, 2]) > 2.0
    np.testing.assert_allclose(np.array(worlds)[:, :3], src, atol=1e-3)


def _stopped_output(tmp_path: Path, output: str) -> np.ndarray:
    text = f"""\
graphrt: 1
name: stopped_{output}
rig: {DATA / 'tiny.skel'}
clips:
  odd29: {{source: {DATA / 'clips/odd29.anim'}}}
nodes:
  s: {{type: clip, clip: odd29, end: stop}}
  both: {{type: dissolve, a: s, b: s, t: 0.5}}
output: {output}
"""
    crowd = _load(tmp_path, text).instantiate(1)
    return np.array([crowd.update(0.1).pose.floats[0, 0] for _ in range(5)])


def test_a_stopped_output_is_the_same_alone_and_dissolved_with_itself(tmp_path):
    alone, dissolved = _stopped_output(tmp_path, "s"), _stopped_output(tmp_path, "both")
    np.testing.assert_allclose(dissolved[:2], [80.1, 80.2])       # playing: the clip
    np.testing.assert_allclose(alone, dissolved)                    # stopped (0.29 s): the same pose


def test_a_zero_length_run_keeps_the_npz_shapes(tmp_path):
    out = tmp_path / "z.npz"
    assert main(["run", str(GRAPHS / "complex_jump.yaml"), "--duration", "0", "--count", "2",
                 "--out", str(out)]) == 0
    d = np.load(out, allow_pickle=False)
    assert d["floats"].shape[:2] == (0, 2)
    assert d["state/main"].shape == (0, 2) and d["state/main"].dtype.kind == "U"


@pytest.mark.parametrize("option, code", [
    (["--set", "nope=1"], 1),             # unknown parameter: was a traceback
    (["--event", "1:NOPE"], 1),           # unknown event: was a traceback
    (["--set", "aim_yaw=200"], 1),        # out of range: an input problem, as for `graphrt run`
    (["--event", "x:NOPE"], 2),           # malformed: usage
])
def test_plot_of_a_run_reports_bad_parameters_and_events(option, code, tmp_path, capsys):
    argv = ["plot", str(GRAPHS / "aim_blendspace.yaml"), "--duration", "0.1", "-o", str(tmp_path / "x.png")]
    assert main(argv + option) == code
    err = capsys.readouterr().err
    assert "Traceback" not in err and ("nope" in err.lower() or "aim_yaw" in err)
    assert not (tmp_path / "x.png").exists()


def test_a_cut_clip_plays_its_source_range_and_cycles_as_a_whole(tmp_path):
    """DESIGN: `range: [a, b]` plays source times a…b; cuts cycle over their duration.
    ramp2.anim: root.tx = 10 + source time."""
    text = f"""\
graphrt: 1
name: cut
rig: {DATA / 'tiny.skel'}
clips:
  mid: {{source: {DATA / 'clips/ramp2.anim'}, range: [0.5, 1.5]}}
nodes:
  loop: {{type: clip, clip: mid}}
  main: {{type: state_machine, machine: m}}
  both: {{type: dissolve, a: loop, b: main, t: "lerp(0.0, 0, 1)"}}
output: both
machines:
  m:
    initial: a
    states:
      a: {{clip: mid, end: event}}
      b: {{clip: mid, final: true}}
    transitions:
      - {{from: a, on: END, to: b}}
"""
    crowd = _load(tmp_path, text).instantiate(1)
    tx = [crowd.update(0.25).pose.floats[0, 0] for _ in range(6)]
    np.testing.assert_allclose(tx, [10.75, 11.0, 11.25, 10.5, 10.75, 11.0])
    assert [(r["from"], r["to"], r["time"]) for r in crowd.trace().records()] == [("a", "b", 1.0)]


def test_running_a_text_form_machine_points_to_convert(capsys):
    assert main(["run", str(GRAPHS / "complex_jump.txt")]) == 1
    err = capsys.readouterr().err
    assert "not-a-mapping" in err and "graphrt convert" in err


def test_clip_events_and_markers_in_one_long_looping_update(tmp_path):
    """Issue 4: clip markers and clip `events:` are sent when crossed, across loop wraps,
    several in one long frame, each once, in time order (odd37 loops every 0.37 s)."""
    text = f"""\
graphrt: 1
name: clip_events
rig: {DATA / 'tiny.skel'}
clips:
  odd37: {{source: {DATA / 'clips/odd37.anim'}, markers: {{m: [0.1]}}, events: {{ping: [0.05, 0.3]}}}}
nodes:
  p: {{type: clip, clip: odd37}}
output: p
"""
    frame = _load(tmp_path, text).instantiate(2).update(1.0)
    rows = frame.events.for_instance(1)
    assert list(rows.names) == ["ping", "m", "ping", "ping", "m", "ping", "ping", "m"]
    np.testing.assert_allclose(rows.time, [0.05, 0.1, 0.3, 0.42, 0.47, 0.67, 0.79, 0.84])


@pytest.mark.parametrize("name", ["walk_run.yaml", "upper_lower.yaml", "character.yaml"])
def test_a_frame_keeps_its_arrays_after_the_next_update(name):
    """docs/api.md: "A Frame's arrays are new every update: keep them as long as you like"
    — a guard for the buffer reuse of the performance work."""
    crowd = graphrt.load(GRAPHS / name).instantiate(3)
    first = crowd.update(1 / 60)
    kept = (first.pose.floats.copy(), first.pose.quats.copy(), first.mover.copy())
    second = crowd.update(1 / 60)
    for a, b in ((first.pose.floats, second.pose.floats), (first.mover, second.mover)):
        assert not np.shares_memory(a, b)
    np.testing.assert_array_equal(first.pose.floats, kept[0])
    np.testing.assert_array_equal(first.pose.quats, kept[1])
    np.testing.assert_array_equal(first.mover, kept[2])
    assert not np.array_equal(first.pose.floats, second.pose.floats)     # the pose did move


def test_callbacks_on_an_unknown_state_list_the_machine_states():
    crowd = graphrt.load(GRAPHS / "complex_jump.yaml").instantiate(1)
    for subscribe in (crowd.on_enter, crowd.on_exit):
        with pytest.raises(KeyError, match="machine 'main' has no state 'lnad'; states: .*land"):
            subscribe("main", "lnad", lambda events: None)


def test_explain_of_a_nested_state_lists_the_enclosing_machines_ways_out(capsys):
    """An event the inner machine does not take bubbles out: main's global HIT and DIE also
    leave air/float, after the inner machine's own ways out."""
    assert main(["run", str(GRAPHS / "character.yaml"), "--duration", "0.1", "--explain", "air/float"]) == 0
    lines = [l for l in capsys.readouterr().out.splitlines() if l.startswith("  ")]
    assert "local" in lines[0] and "-> land" in lines[0]
    outer = [l for l in lines if "outer global (*)" in l]
    assert any("main/hit" in l and "HIT" in l for l in outer)
    assert any("main/dead" in l and "DIE" in l for l in outer)
