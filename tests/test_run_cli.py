"""`graphrt run`: output layouts, summary, trace/explain, exit codes."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from graphrt.cli.main import main

DATA = Path(__file__).parent / "data" / "runtime"
GRAPHS = Path(__file__).parent.parent / "graphs"
CHAIN = str(DATA / "chain.yaml")


def test_npz_layout(tmp_path, capsys):
    out = tmp_path / "run.npz"
    code = main(["run", CHAIN, "--count", "3", "--fps", "30", "--duration", "1",
                 "--event", "0.2:GO", "--out", str(out)])
    assert code == 0
    d = np.load(out)            # no pickle needed
    assert d["time"].shape == (30,)
    np.testing.assert_allclose(d["time"], (np.arange(30) + 1) / 30)
    assert d["floats"].shape == (30, 3, 15) and d["quats"].shape == (30, 3, 0, 4)
    assert d["mover"].shape == (30, 3, 4, 4)
    assert list(d["float_names"])[:2] == ["root.tx", "root.ty"]
    states = d["state/main"]
    assert states.dtype.kind == "U" and states.shape == (30, 3)
    # GO is sent before the update starting at 0.2 (row 6 covers (0.2, 0.2333])
    assert states[5, 0] == "idle" and states[6, 0] == "a"
    assert d["floats"][6, 0, 0] == pytest.approx(60 + 1 / 30)
    text = capsys.readouterr().out
    assert "30 frames" in text and "events sent: 1" in text and "idle → a" in text.replace("(from 0.233) ", "")


def test_csv_and_json_layouts(tmp_path):
    csv_path, json_path = tmp_path / "run.csv", tmp_path / "run.json"
    args = ["run", CHAIN, "--count", "2", "--fps", "10", "--duration", "0.5", "--event", "0:GO"]
    assert main(args + ["--out", str(csv_path)]) == 0
    assert main(args + ["--out", str(json_path)]) == 0
    rows = list(csv.DictReader(open(csv_path)))
    assert len(rows) == 5 * 2
    assert rows[0]["frame"] == "0" and rows[1]["instance"] == "1"
    assert float(rows[0]["time"]) == pytest.approx(0.1)
    assert rows[0]["state/main"] == "a" and float(rows[0]["root.tx"]) == pytest.approx(60.1)
    assert {"mover.x", "mover.y", "mover.z", "mover.yaw"} <= set(rows[0])
    doc = json.load(open(json_path))
    assert doc["count"] == 2 and len(doc["time"]) == 5
    assert np.array(doc["floats"]).shape == (5, 2, 15)
    assert doc["states"]["main"][0] == ["a", "a"]
    assert any(e["event"] == "END" for e in doc["events"])


def test_trace_and_explain_output(capsys):
    assert main(["run", CHAIN, "--duration", "1", "--event", "0:GO", "--trace", "--explain", "b"]) == 0
    out = capsys.readouterr().out
    assert "main: idle -> a (event GO)" in out and "main: a -> b (event END)" in out
    assert "ways out of main/b" in out and "waits for event END" in out


def test_set_parameters(tmp_path):
    out = tmp_path / "r.npz"
    assert main(["run", str(DATA / "blend.yaml"), "--set", "t=1", "--set", "flag=true",
                 "--duration", "0.1", "--out", str(out)]) == 0
    d = np.load(out)
    assert d["floats"][-1, 0, 0] == pytest.approx(10 + 0.1)


@pytest.mark.parametrize("argv, code", [
    (["run", "no/such/graph.yaml"], 2),
    (["run", CHAIN, "--event", "soon:GO"], 2),
    (["run", CHAIN, "--set", "nothing"], 2),
    (["run", CHAIN, "--out", "x.txt"], 2),
    (["run", CHAIN, "--count", "0"], 2),
    (["run", CHAIN, "--event", "0:NOPE"], 1),
    (["run", str(DATA / "blend.yaml"), "--set", "t=3"], 1),
    (["run", str(DATA / "blend.yaml"), "--set", "speed=1"], 1),
    (["run", CHAIN, "--explain", "nowhere"], 1),
])
def test_exit_codes(argv, code, capsys):
    assert main(argv) == code
    assert capsys.readouterr().err


def test_invalid_graph_prints_diagnostics(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("graphrt: 1\nnodes: {a: {type: clip, clip: missing}}\noutput: a\n")
    assert main(["run", str(bad)]) == 1
    assert "error[" in capsys.readouterr().err


@pytest.mark.parametrize("path", sorted(GRAPHS.glob("*.yaml")), ids=lambda p: p.name)
def test_every_example_graph_runs(path, tmp_path):
    out = tmp_path / "r.npz"
    assert main(["run", str(path), "--count", "2", "--duration", "0.5", "--out", str(out)]) == 0
    d = np.load(out)
    assert np.isfinite(d["floats"]).all() and d["floats"].shape[:2] == (30, 2)


def test_float32_run(tmp_path):
    out = tmp_path / "r.npz"
    assert main(["run", CHAIN, "--dtype", "float32", "--duration", "0.2", "--out", str(out)]) == 0
    assert np.load(out)["floats"].dtype == np.float32


def test_character_run_with_nested_final_events_writes_every_event(tmp_path, capsys):
    """The README's quick-start run: a jump through the nested air machine (whose END
    rows come from a final state) and a global HIT, written to .npz and .json."""
    graph = str(GRAPHS / "character.yaml")
    out = tmp_path / "sub" / "character.json"   # a missing folder is created
    assert main(["run", graph, "--duration", "5", "--event", "1:JUMP_PRESS", "--event", "2.6:HIT",
                 "--out", str(out)]) == 0
    data = json.loads(out.read_text())
    text = json.dumps(data)
    for state in ("air/takeoff", "air/float", "air/land", "hit"):
        assert state in text
    assert "air/takeoff" in capsys.readouterr().out
