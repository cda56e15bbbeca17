"""What the CLI says when it is given something it cannot use (review R6, C3–C9, D1):
each message names the file and what to do, instead of a true but unhelpful line or
silence. Through `graphrt.cli.main` as a user types it."""
from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from graphrt.cli.main import main

GRAPHS = Path(__file__).resolve().parent.parent / "graphs"
SVG = "{http://www.w3.org/2000/svg}"


@pytest.mark.parametrize("command, file, words", [
    ("run", "clips/walk.anim", ["walk.anim is a clip, not a graph document", "`graphrt inspect ", "`graphrt plot "]),
    ("draw", "rigs/humanoid.skel", ["humanoid.skel is a rig, not a graph document", "`graphrt inspect "]),
])
def test_a_rig_or_clip_given_as_a_graph_names_the_command_that_reads_it(command, file, words, capsys, tmp_path):
    argv = [command, str(GRAPHS / file)] + (["-o", str(tmp_path / "x.svg")] if command == "draw" else [])
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "error[not-a-mapping]" in err            # the reader's diagnostic stays first
    for w in words:
        assert w in err, err
    assert "plot" not in err or command == "run"   # a rig has no curves to plot


def test_run_notes_events_after_the_end_of_the_run(capsys):
    assert main(["run", str(GRAPHS / "character.yaml"), "--duration", "1",
                 "--event", "0.5:JUMP_PRESS", "--event", "10:JUMP_PRESS"]) == 0
    captured = capsys.readouterr()
    assert "events sent: 1;" in captured.out
    assert ("--event 10:JUMP_PRESS comes after the last update of the run (it ends at 1 s): not sent"
            in captured.err)
    assert "0.5:JUMP_PRESS" not in captured.err


def test_run_without_frames_prints_no_per_frame_figure(capsys):
    assert main(["run", str(GRAPHS / "character.yaml"), "--duration", "0"]) == 0
    assert "(- µs per character-frame" in capsys.readouterr().out


def test_explain_on_a_graph_without_machines_says_so(capsys):
    assert main(["run", str(GRAPHS / "walk_run.yaml"), "--explain", "stand"]) == 1
    assert "this graph has no state machine" in capsys.readouterr().err


CYCLE = """graphrt: 1
rig: {joints: {root: {channels: [rx]}}}
nodes:
  still: {type: pose, rest: true}
  out: {type: dissolve, a: out, b: still, t: 0.5}
output: out
"""


def test_draw_shows_a_node_that_reads_itself_and_notes_the_errors(capsys, tmp_path):
    doc = tmp_path / "cycle.yaml"
    doc.write_text(CYCLE)
    out = tmp_path / "cycle.svg"
    assert main(["draw", str(doc), "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"the document has 1 error (the first: dataflow-cycle); `graphrt validate {doc}` lists them" in err
    root = ET.parse(out).getroot()
    red = [p for p in root.iter(f"{SVG}path") if "#c0392b" in (p.get("stroke") or "")]
    assert len(red) == 1                               # the loop of `out` reading `out`
    labels = [t.text for t in root.iter(f"{SVG}text") if "#c0392b" in (t.get("fill") or "")]
    assert labels == ["a"]
    # a valid document: no note
    assert main(["draw", str(GRAPHS / "walk_run.yaml"), "-o", str(tmp_path / "w.svg")]) == 0
    assert "note" not in capsys.readouterr().err


def test_missing_matplotlib_names_the_picture_not_input(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)            # import matplotlib fails
    monkeypatch.delitem(sys.modules, "matplotlib.pyplot", raising=False)
    png = tmp_path / "x.png"
    assert main(["draw", str(GRAPHS / "walk_run.yaml"), "-o", str(png)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{png}: error[missing-dependency]") and "<input>" not in err
    assert main(["plot", str(GRAPHS / "clips" / "walk.anim"), "-o", str(png)]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{png}: error[missing-dependency]") and "<input>" not in err


def test_run_says_when_the_duration_is_rounded_and_refuses_one_that_rounds_to_nothing(capsys):
    """Review R6 D6: the run is whole updates."""
    graph = str(GRAPHS / "walk_run.yaml")
    assert main(["run", graph, "--fps", "24", "--duration", "1.01"]) == 0
    assert "24 frames at 24 fps (1 s, --duration 1.01 rounded)" in capsys.readouterr().out
    assert main(["run", graph, "--fps", "24", "--duration", "1"]) == 0
    assert "(1 s)," in capsys.readouterr().out
    assert main(["run", graph, "--fps", "30", "--duration", "0.01"]) == 2
    assert "--duration 0.01 is under half an update at 30 fps" in capsys.readouterr().err


def test_float32_csv_cells_are_float32_text(tmp_path):
    """Review R6 D7: a float32 run's CSV has the float32 shortest text (0.02), which
    reads back to the very float32 of the run, not float64's repr of it."""
    import csv

    import numpy as np
    out32, npz = tmp_path / "r.csv", tmp_path / "r.npz"
    args = ["run", str(GRAPHS / "walk_run.yaml"), "--dtype", "float32", "--duration", "0.05"]
    assert main(args + ["--out", str(out32)]) == 0 and main(args + ["--out", str(npz)]) == 0
    rows = list(csv.DictReader(open(out32)))
    floats = np.load(npz)["floats"]
    names = list(np.load(npz)["float_names"])
    for i, row in enumerate(rows):
        cells = [row[n] for n in names]
        assert all(len(c) <= 15 for c in cells), cells          # no 17-digit float64 noise
        np.testing.assert_array_equal(np.array(cells, dtype=np.float32), floats[i, 0])
    assert any(c == "0.02" for c in rows[0].values())
