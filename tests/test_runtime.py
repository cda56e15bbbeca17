"""The blend runtime: loading, instance sets, parameters, frames, snapshots, pruning.

Documents live in tests/data/runtime/ (tiny rig; every clip's root.tx = base + local
time, see make_fixtures.py), so poses reveal exactly which clip plays at which time.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graphrt
from graphrt.runtime.schedule import BlendOp, BlendspaceOp, CombineOp, MachineOp, PlayerOp, PoseOp

DATA = Path(__file__).parent / "data" / "runtime"
DT = 1 / 60


def load(name: str, **kw):
    return graphrt.load(DATA / f"{name}.yaml", **kw)


def tx(frame) -> np.ndarray:
    return frame.pose.floats[:, 0]


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_frame_shapes_and_dtypes(dtype):
    g = load("all_nodes", dtype=dtype)
    crowd = g.instantiate(7)
    frame = crowd.update(DT)
    assert frame.pose.floats.shape == (7, 15)
    assert frame.pose.quats.shape == (7, 0, 4)
    assert frame.mover.shape == (7, 4, 4)
    assert frame.pose.floats.dtype == dtype and frame.mover.dtype == dtype
    assert list(g.float_names) == list(g.rig.float_names)
    assert frame.time == DT and frame.index == 1
    assert np.isfinite(frame.pose.floats).all()
    np.testing.assert_array_equal(frame.mover, np.tile(np.eye(4), (7, 1, 1)))


def test_float32_matches_float64():
    a = load("all_nodes").instantiate(5)
    b = load("all_nodes", dtype=np.float32).instantiate(5)
    for _ in range(30):
        fa, fb = a.update(DT), b.update(DT)
    np.testing.assert_allclose(fb.pose.floats, fa.pose.floats, atol=1e-4)


def test_dissolve_values_follow_player_time():
    crowd = load("blend").instantiate(4)
    t = np.array([0.0, 0.25, 0.5, 1.0])
    crowd.set("t", t)
    for k in range(1, 31):
        frame = crowd.update(DT)
        np.testing.assert_allclose(tx(frame), k * DT + 10 * t, atol=1e-12)
    # hold players stop at their ends: ramp1 at 1 (after 1 s), ramp2 at 12 (after 2 s)
    for _ in range(150):
        frame = crowd.update(DT)
    np.testing.assert_allclose(tx(frame), (1 - t) * 1.0 + t * 12.0, atol=1e-12)


def test_every_node_type_is_compiled_and_runs():
    g = load("all_nodes")
    kinds = {op.kind for sc in g.scopes for op in sc.ops}
    assert kinds >= {"clip", "pose", "dissolve", "add", "subtract", "scale", "add_scale", "bilinear",
                     "trilinear", "blendspace", "combine", "mirror", "clamp", "state_machine"}
    names = {op.name for op in g.scopes[0].ops}
    assert {"sub/a", "sub/b", "sub/ab"} <= names            # the graph node, inlined
    assert all(isinstance(op, (PlayerOp, PoseOp, BlendOp, BlendspaceOp, CombineOp, MachineOp))
               for sc in g.scopes for op in sc.ops)
    crowd = g.instantiate(3)
    crowd.set("x", np.array([0.0, 0.5, 1.5]))
    for _ in range(90):
        frame = crowd.update(DT)
    assert np.isfinite(frame.pose.floats).all()
    # clamp after everything: spine.rx (limit ±1) never leaves its range
    spine = g.float_names.index("spine.rx")
    assert (np.abs(frame.pose.floats[:, spine]) <= 1.0).all()


def test_schedule_is_topological():
    g = load("all_nodes")
    for sc in g.scopes:
        for i, op in enumerate(sc.ops):
            assert all(j < i for j in op.inputs), (sc.path, op.name)
        assert sc.output == len(sc.ops) - 1 or sc.ops[sc.output].name


def test_set_and_get_check_types_and_ranges():
    crowd = load("blend").instantiate(3)
    crowd.set("t", 0.5)
    np.testing.assert_array_equal(crowd.get("t"), [0.5, 0.5, 0.5])
    crowd.set("t", np.array([0.0, 0.1, 1.0]))
    assert crowd.get("t").dtype == np.float64
    crowd.set("flag", True)
    assert crowd.get("flag").dtype == bool and crowd.get("flag").all()
    crowd.set("n", 3)
    assert crowd.get("n").dtype == np.int64
    with pytest.raises(ValueError, match="outside its range"):
        crowd.set("t", 1.5)
    with pytest.raises(ValueError, match=r"shape \(3,\)"):
        crowd.set("t", np.zeros(4))
    with pytest.raises(TypeError, match="bool"):
        crowd.set("flag", 0.5)
    with pytest.raises(TypeError, match="int"):
        crowd.set("n", 2.5)
    with pytest.raises(KeyError, match="unknown parameter 'speed'"):
        crowd.set("speed", 1.0)
    with pytest.raises(KeyError, match="unknown event"):
        crowd.send("NOPE")
    with pytest.raises(ValueError):
        crowd.update(0.0)


def test_set_rejects_booleans_for_number_parameters_and_names_what_was_given():
    crowd = load("blend").instantiate(3)
    crowd.set("t", 0.25)
    crowd.set("n", 4)
    crowd.set("n", np.array([1.0, 2.0, 3.0]))            # whole floats are whole numbers
    crowd.set("flag", np.array([0, 1, 1]))               # 0/1 still mean false/true
    with pytest.raises(TypeError, match=r"parameter 't' is float: expected numbers, got a bool \(True\)"):
        crowd.set("t", True)
    with pytest.raises(TypeError, match=r"parameter 'n' is int: expected numbers, got a bool array \(False\)"):
        crowd.set("n", np.array([False, True, True]))
    with pytest.raises(TypeError, match=r"parameter 'flag' is bool: expected true/false \(or 0/1\), got 2"):
        crowd.set("flag", np.array([0, 2, 1]))
    with pytest.raises(TypeError, match=r"parameter 'n' is int: expected whole numbers, got 2.5"):
        crowd.set("n", np.array([1.0, 2.5, 3.0]))
    with pytest.raises(TypeError, match=r"parameter 't' is float: expected numbers, got <U1"):
        crowd.set("t", "a")
    # a refused value leaves the parameter as it was
    np.testing.assert_array_equal(crowd.get("t"), [0.25] * 3)
    np.testing.assert_array_equal(crowd.get("n"), [1, 2, 3])


def test_one_graph_serves_independent_instance_sets():
    g = load("blend")
    a, b = g.instantiate(2), g.instantiate(3)
    a.set("t", 1.0)
    for _ in range(10):
        fa = a.update(DT)
    for _ in range(20):
        fb = b.update(DT)
    np.testing.assert_allclose(tx(fa), 10 + 10 * DT, atol=1e-12)
    np.testing.assert_allclose(tx(fb), 20 * DT, atol=1e-12)
    assert (g.instantiate(1).get("t") == 0).all()


def _drive(crowd, frames: int, rng, events=("SWITCH",)):
    """Random parameters and events; returns the stacked poses and event counts."""
    out, evs = [], []
    P = crowd.graph.parameters
    for i in range(frames):
        if i % 7 == 0:
            for k, n in enumerate(P.names):
                lo, hi = max(P.minimum[k], -2), min(P.maximum[k], 2)
                v = rng.integers(0, 2, crowd.count).astype(bool) if P.types[k] == "bool" else \
                    rng.choice([lo, hi, 0.0, 1.0, rng.uniform(lo, hi)], crowd.count).clip(lo, hi)
                crowd.set(n, v)
        for e in events:
            if rng.random() < 0.1:
                crowd.send(e, where=rng.random(crowd.count) < 0.5)
        f = crowd.update(DT)
        out.append(f.pose.floats.copy())
        evs.append(len(f.events))
    return np.stack(out), evs


def test_snapshot_restore_is_exact():
    crowd = load("all_nodes").instantiate(20)
    _drive(crowd, 40, np.random.default_rng(3))
    snap = crowd.snapshot()
    first, ev1 = _drive(crowd, 60, np.random.default_rng(4))
    trace1 = crowd.trace()
    crowd.restore(snap)
    second, ev2 = _drive(crowd, 60, np.random.default_rng(4))
    trace2 = crowd.trace()
    np.testing.assert_array_equal(first, second)
    assert ev1 == ev2
    assert len(trace1) == len(trace2)
    np.testing.assert_array_equal(trace1.time, trace2.time)


def test_restore_brings_back_queued_events():
    crowd = load("chain").instantiate(2)
    crowd.send("GO")
    snap = crowd.snapshot()
    crowd.update(DT)
    assert (crowd.state("main") == "a").all()
    crowd.restore(snap)
    assert (crowd.state("main") == "idle").all()
    crowd.update(DT)
    assert (crowd.state("main") == "a").all()


def test_reset_where_restarts_only_chosen_instances():
    g = load("chain")
    crowd = g.instantiate(4)
    crowd.send("GO")
    for _ in range(10):
        crowd.update(DT)
    assert (crowd.state("main") == "a").all()
    crowd.reset(where=np.array([True, False, True, False]))
    np.testing.assert_array_equal(crowd.state("main"), ["idle", "a", "idle", "a"])
    fresh = g.instantiate(1)
    for _ in range(5):
        f = crowd.update(DT)
        ff = fresh.update(DT)
    np.testing.assert_array_equal(f.pose.floats[[0, 2]], np.repeat(ff.pose.floats, 2, axis=0))
    np.testing.assert_allclose(tx(f)[[1, 3]], 60 + 15 * DT, atol=1e-12)


@pytest.mark.parametrize("name", ["all_nodes", "fades", "nested", "priority"])
def test_pruned_and_unpruned_runs_are_identical(name):
    g = load(name)
    events = tuple(e for e in g.events if e not in ("END", "NEAR_GROUND", "HIT_WALL") and
                   not e.endswith("_down"))
    a = g.instantiate(40)
    b = g.instantiate(40, prune=False)
    pa, _ = _drive(a, 150, np.random.default_rng(7), events)
    pb, _ = _drive(b, 150, np.random.default_rng(7), events)
    np.testing.assert_array_equal(pa, pb)
    assert len(a.trace()) == len(b.trace()) > 0 or name == "all_nodes"


def test_time_is_k_times_dt_and_dt_changes_count_from_there():
    crowd = load("blend").instantiate(1)
    for _ in range(1000):
        f = crowd.update(0.1)
    assert f.time == 1000 * 0.1
    for _ in range(10):
        f = crowd.update(0.05)
    assert f.time == 1000 * 0.1 + 10 * 0.05


def test_sync_keeps_players_in_phase_and_mover_uses_clip_velocity():
    g = load("sync")
    crowd = g.instantiate(3)
    crowd.set("t", np.array([0.0, 0.5, 1.0]))
    st = crowd._st
    walk, run = 0, 1
    for k in range(600):
        if k % 50 == 0:
            crowd.set("t", np.random.default_rng(k).random(3))
        crowd.update(DT)
        # phase = (t − offset) / d, the same for both players
        pw = np.mod((st.p_time[walk] - 0.25) / 1.0, 1.0)
        pr = np.mod((st.p_time[run] - 0.5) / 2.0, 1.0)
        d = np.abs(pw - pr)
        assert (np.minimum(d, 1 - d) < 1e-9).all()
    # speed omitted in mover: the blended clip velocity lerp(t, 1, 3)
    t = crowd.get("t")
    before = crowd.update(DT).mover[:, 2, 3]
    after = crowd.update(DT).mover[:, 2, 3]
    np.testing.assert_allclose((after - before) / DT, 1 + 2 * t, atol=1e-9)


def test_frame_events_and_callbacks():
    g = load("chain")
    crowd = g.instantiate(3)
    seen, entered, left = [], [], []
    crowd.on("END", lambda ev: seen.append((ev.instance.copy(), ev.time.copy())))
    crowd.on_enter("main", "b", lambda ev: entered.append(ev.instance.copy()))
    crowd.on_exit("main", "a", lambda ev: left.append(ev.instance.copy()))
    crowd.send("GO", where=[0, 2])
    for _ in range(30):
        f = crowd.update(DT)
        if len(f.events):
            assert (np.diff(f.events.instance) >= 0).all()
            assert ((f.events.time > f.time - DT - 1e-12) & (f.events.time <= f.time + 1e-12)).all()
    inst, times = seen[0]
    np.testing.assert_array_equal(inst, [0, 2])
    np.testing.assert_allclose(times, 0.37, atol=1e-12)
    np.testing.assert_array_equal(entered[0], [0, 2])
    np.testing.assert_array_equal(left[0], [0, 2])


def test_frame_event_arrays_name_what_happened():
    crowd = load("chain").instantiate(1)
    crowd.send("GO")
    f = crowd.update(DT)
    names = list(f.events.names)
    kinds = [f.events.kind[i] for i in range(len(f.events))]
    assert "GO" in names and "idle" in names and "a" in names     # sent, left, entered
    from graphrt.runtime.events import ENTER, EXIT, EXTERNAL
    assert {EXTERNAL, ENTER, EXIT} <= set(int(k) for k in kinds)
    assert f.events.of("GO").instance.tolist() == [0]


def test_named_sync_group_shares_one_phase():
    crowd = load("named_sync").instantiate(2)
    for k in range(1, 51):
        crowd.update(DT)
        phases = crowd._st.p_time[:, 0] / np.array([1.0, 2.0])
        # equal weights: Σ ŵᵢ/dᵢ = (1/1 + 1/2) / 2 = 0.75 cycles per second
        np.testing.assert_allclose(phases, np.mod(0.75 * k * DT, 1.0), atol=1e-12)
