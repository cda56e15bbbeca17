"""The compiled player advances (graphrt.fast.players) against numpy, bit for bit: the
loop block against `graphrt.runtime.advance._advance_block` (constant and per-row
rates, negative rates, all rows or some, times on and near the loop seams), the
hold / stop / event player against `graphrt.runtime.players.advance` (ends reached
forwards and backwards, stopped rows, rate 0, offsets into the update), and a crowd
run on both backends."""
from __future__ import annotations

import types

import numpy as np
import pytest

import numba  # noqa: F401  (a test dependency: a missing numba must fail these tests)

import graphrt
from graphrt.bench import measure
from graphrt.bench.workload import CrowdHost, Workload
from graphrt.fast import players as FP
from graphrt.runtime import advance as A
from graphrt.runtime import players as P


def _state(rng, players: int, n: int, durations):
    d = np.asarray(durations)[:, None]
    st = types.SimpleNamespace(kernels=None, dt=1 / 60, all_idx=np.arange(n))
    st.p_time = rng.uniform(0, 1, (players, n)) * np.resize(d.ravel(), players)[:, None]
    st.p_time[:, :4] = np.resize(d.ravel(), players)[:, None] * np.array([0.0, 1 - 1e-16, 0.9999999, 0.5])
    st.p_loops = rng.integers(-3, 3, (players, n))
    st.p_rate = np.zeros((players, n))
    st.p_at = np.zeros((players, n))
    return st


def _copy(st):
    out = types.SimpleNamespace(**vars(st))
    for f in ("p_time", "p_loops", "p_rate", "p_at"):
        setattr(out, f, getattr(st, f).copy())
    return out


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("consecutive", [True, False])
def test_kernel_is_the_numpy_block_bit_for_bit(seed, consecutive):
    rng = np.random.default_rng(seed)
    players, n = 7, 33
    pids = [1, 2, 3, 4] if consecutive else [5, 0, 3]
    durations = [float(x) for x in rng.uniform(0.3, 2.0, len(pids))]
    rates = [[float(x)] for x in rng.uniform(-2.0, 3.0, len(pids))]
    block = A.LoopBlock(slice(pids[0], pids[-1] + 1) if consecutive else np.array(pids, dtype=np.intp),
                        np.array(rates), np.array(durations)[:, None],
                        np.array([1.0 / x for x in durations])[:, None], np.array(pids, dtype=np.intp))
    ref = _state(rng, players, n, durations + [1.0] * players)
    rows_some = np.sort(rng.choice(n, 12, replace=False))
    for rows, start, per_row in ((ref.all_idx, np.zeros(n), False), (rows_some, rng.uniform(0, 1 / 60, 12), False),
                                 (ref.all_idx, rng.uniform(0, 1 / 60, n), True),
                                 (rows_some, np.zeros(12), True)):
        fast = _copy(ref)
        r = rng.uniform(-40.0, 90.0, (len(pids), rows.shape[0])) if per_row else None
        A._advance_block(ref, block, rows, start, r)
        FP.advance_block(fast.p_time, fast.p_loops, fast.p_rate, fast.p_at, block.ids, rows, start,
                         block.rates if r is None else r, block.durations, block.inverse, fast.dt)
        for f in ("p_time", "p_loops", "p_rate", "p_at"):
            assert np.array_equal(getattr(fast, f), getattr(ref, f)), f
        assert (ref.p_time[pids] >= 0).all() and (ref.p_time[pids] < block.durations).all()


@pytest.mark.parametrize("mode", ["hold", "stop", "event"])
@pytest.mark.parametrize("seed", range(3))
def test_clamped_player_kernel_is_players_advance(mode, seed):
    rng = np.random.default_rng(seed)
    n, players, pid, d = 40, 3, 1, 0.8
    p_time = rng.uniform(0, d, (players, n))
    p_time[pid, :6] = [0.0, d, d - 1e-3, 1e-3, 0.5 * d, d]
    p_done = rng.random((players, n)) < 0.2
    p_done[pid, :6] = False
    p_loops = rng.integers(0, 3, (players, n))
    rows = np.sort(rng.choice(np.arange(6, n), 24, replace=False)) if seed else np.arange(6, n)
    rows = np.concatenate([np.arange(6), rows])
    start = np.where(rng.random(rows.shape[0]) < 0.5, 0.0, rng.uniform(0, 1 / 60, rows.shape[0]))
    rate = rng.uniform(-3, 3, rows.shape[0]) * 5
    rate[:6] = [-1.0, 1.0, 4.0, -4.0, 0.0, -0.0]
    dt = 1 / 60
    ref = P.advance(P.PlayerState(p_loops[pid, rows], p_time[pid, rows], p_done[pid, rows]), rate, dt - start, d, mode)
    t, done, prate, at = p_time.copy(), p_done.copy(), np.zeros((players, n)), np.zeros((players, n))
    offset = np.empty(rows.shape[0])
    ended = FP.advance_clamped(t, done, prate, at, pid, rows, start, rate, dt, d, mode == "stop", offset)
    assert np.array_equal(t[pid, rows], ref.state.phase)
    assert np.array_equal(done[pid, rows], ref.state.stopped)
    assert np.array_equal(offset, ref.end_offset, equal_nan=True)
    assert ended == int(ref.ended.sum()) > 0
    assert np.array_equal(prate[pid, rows], rate) and (at[pid, rows] == dt).all()
    others = np.setdiff1d(np.arange(n), rows)
    assert np.array_equal(t[pid, others], p_time[pid, others]) and np.array_equal(t[0], p_time[0])


def test_the_crowd_players_advance_alike_on_both_backends(tmp_path, monkeypatch):
    path = measure.write_graph(tmp_path)
    calls = []
    for name in ("advance_block", "advance_clamped"):
        real = getattr(FP, name)
        monkeypatch.setattr(FP, name, lambda *a, _real=real, _name=name: calls.append(_name) or _real(*a))
    runs = {}
    for backend in ("numpy", "numba"):
        crowd = graphrt.load(path, backend=backend).instantiate(25)
        host = CrowdHost(crowd, Workload.build(25, 120, seed=2, jump_rate=0.05))
        out = []
        for k in range(120):
            host.apply(k)
            crowd.update(1 / 60 if k % 3 else 1 / 45)
            st = crowd._st
            out.append((st.p_time.copy(), st.p_loops.copy(), st.p_rate.copy(), st.p_at.copy(), st.p_done.copy(),
                        st.cur.copy()))
        tr = crowd.trace()
        out.append((tr.time, tr.instance, tr.target))
        runs[backend] = out
    assert set(calls) == {"advance_block", "advance_clamped"}, "the numba run used both kernels"
    for k, (a, b) in enumerate(zip(runs["numpy"], runs["numba"])):
        for u, v in zip(a, b):
            assert np.array_equal(u, v), k
