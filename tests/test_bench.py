"""Smoke test of the benchmark: the reference graph validates, `graphrt bench --json`
prints the documented structure with positive figures (no timing assertions), and the
workload puts instances into different states."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from graphrt.bench import measure
from graphrt.bench.phases import PHASE_NAMES, PhaseTimer
from graphrt.bench.reference import write_reference_graph
from graphrt.bench.workload import CrowdHost, Workload

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def graph_path(tmp_path_factory) -> Path:
    return write_reference_graph(tmp_path_factory.mktemp("crowd"))


@pytest.fixture(scope="module")
def graph(graph_path):
    return measure.load(graph_path)


def test_reference_graph_validates(graph_path):
    out = subprocess.run([sys.executable, "-m", "graphrt.cli.main", "validate", str(graph_path)],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "0 errors" in out.stdout


def test_reference_rig_is_quaternions_plus_root_translation(graph):
    assert len(graph.quat_names) == 64
    assert graph.float_names == ("hips.tx", "hips.ty", "hips.tz")
    assert {c.name for c in graph.clips} >= {"idle", "walk", "run", "lean", "jump", "aim_00", "aim_22"}


def test_workload_spreads_states(graph):
    n = 100
    crowd = graph.instantiate(n)
    host = CrowdHost(crowd, Workload.build(n, 40, seed=5, jump_rate=0.02))
    for k in range(40):
        host.apply(k)
        frame = crowd.update(measure.DT)
    states = set(crowd.state(measure.MACHINE))
    assert {"idle", "locomotion", "jump"} <= states
    q = frame.pose.quats
    assert np.allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-6)
    # Different instances really are in different poses and places.
    assert np.ptp(frame.pose.quats[:, 10, 0]) > 1e-3
    assert np.ptp(frame.mover[:, 0, 3]) > 1e-3


def test_phase_timer_restores_the_runtime(graph):
    import graphrt.runtime.blend as blend
    original = blend.dissolve
    timer = PhaseTimer()
    crowd = graph.instantiate(4)
    with timer.active():
        assert blend.dissolve is not original
        crowd.update(measure.DT)
    assert blend.dissolve is original
    shares = timer.shares()
    assert set(shares) == set(PHASE_NAMES)
    assert abs(sum(shares.values()) - 1.0) < 1e-9
    assert shares["sampling"] > 0 and shares["machines"] > 0


def test_state_bytes_per_instance_is_positive(graph):
    b = measure.state_bytes_per_instance(graph, (8, 16))
    assert 100 < b < 1e6


def test_bench_json_smoke():
    cmd = [sys.executable, "-m", "graphrt.cli.main", "bench", "--json", "--count", "1", "--count", "3",
           "--frames", "2", "--repeats", "2", "--warmup", "2", "--load-repeats", "1", "--quiet"]
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    rows = result["rows"]
    assert [(r["mode"], r["count"]) for r in rows] == [("graphrt", 1), ("naive", 1), ("graphrt", 3), ("naive", 3)]
    for r in rows:
        assert r["dtype"] == "float64"
        for key in ("us_per_char_frame", "ms_per_frame", "bytes_per_instance"):
            assert isinstance(r[key], float) and r[key] > 0, (key, r)
        assert r["naive_ratio"] > 0
    shares = rows[0]["shares"]
    assert set(shares) == set(PHASE_NAMES) and abs(sum(shares.values()) - 1) < 1e-9
    assert result["load"]["first_ms"] > 0
    assert result["machine"]["cores"] >= 1


def test_bench_usage_error():
    out = subprocess.run([sys.executable, "-m", "graphrt.cli.main", "bench", "--count", "0"], capture_output=True,
                         text=True, cwd=ROOT)
    assert out.returncode == 2


def test_root_chunks_give_identical_frames(graph, monkeypatch):
    """The root scope evaluated in chunks (graphrt.runtime.evaluate.ROOT_CHUNK) gives the
    same poses, bit for bit, as one pass over the batch."""
    import graphrt.runtime.evaluate as evaluate
    n, frames = 150, 30
    results = []
    for chunk in (10_000, 64):
        monkeypatch.setattr(evaluate, "ROOT_CHUNK", chunk)
        crowd = graph.instantiate(n)
        host = CrowdHost(crowd, Workload.build(n, frames, seed=9, jump_rate=0.02))
        for k in range(frames):
            host.apply(k)
            frame = crowd.update(measure.DT)
        results.append((frame.pose.floats.copy(), frame.pose.quats.copy(), frame.mover.copy(),
                        crowd.state(measure.MACHINE)))
    (f0, q0, m0, s0), (f1, q1, m1, s1) = results
    assert len(set(s0)) > 1
    assert np.array_equal(f0, f1) and np.array_equal(q0, q1) and np.array_equal(m0, m1)
    assert list(s0) == list(s1)


def test_scaling_summary_recovers_fixed_and_per_character_cost():
    """Rows made from cost = 700 µs per update + 3.5 µs per character: the fit gives both
    back, the spread is the largest over the smallest µs per character, and counts below
    100, naive rows and groups with one count are left out."""
    from graphrt.bench.suite import scaling_summary

    def row(n, backend="numba", mode="graphrt", dtype="float64"):
        return {"mode": mode, "backend": backend, "dtype": dtype, "count": n,
                "us_per_char_frame": 3.5 + 700.0 / n}

    rows = [row(1), row(100), row(1000), row(10000), row(100, mode="naive"), row(1000, backend="numpy")]
    (sc,) = scaling_summary(rows)
    assert (sc["backend"], sc["dtype"], sc["counts"]) == ("numba", "float64", [100, 1000, 10000])
    assert abs(sc["fixed_us_per_update"] - 700.0) < 1e-6 and abs(sc["us_per_char"] - 3.5) < 1e-9
    assert abs(sc["spread"] - (3.5 + 7.0) / (3.5 + 0.07)) < 1e-12
