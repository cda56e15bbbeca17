"""The advance phase's shortcuts (`graphrt.runtime.advance.AdvancePlan`) give exactly what
advancing every player one by one gives.

Looping players of a scope are advanced as one (k, n) block, sync groups of looping
players too; these tests run the same inputs through the compiled plans, through plans
with every shortcut turned off (the one-player-at-a-time path), and through plans whose
blocks index players by arrays instead of slices (the non-consecutive case), and compare
player times, poses, movers and machine states bit for bit.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import graphrt
from graphrt.runtime import advance

from conftest import random_inputs

DATA = Path(__file__).parent / "data" / "runtime"
GRAPHS = Path(__file__).parent.parent / "graphs"


def _generic(plan: advance.AdvancePlan, graph) -> advance.AdvancePlan:
    """The plan without shortcuts: every unsynced player one by one, in scope order."""
    scope_players = [pid for pid in range(len(graph.players))
                     if (plan.block is not None and pid in np.arange(len(graph.players))[plan.block.players])
                     or pid in plan.singles]
    return advance.AdvancePlan(None, tuple(sorted(scope_players)), plan.syncs, plan.machines,
                               tuple(advance.SyncPlan(False, None) for _ in plan.syncs))


def _as_arrays(plan: advance.AdvancePlan) -> advance.AdvancePlan:
    """The same plan with blocks indexed by player-id arrays (as for non-consecutive ids)."""
    def arr(b):
        if b is None or not isinstance(b.players, slice):
            return b
        return dataclasses.replace(b, players=np.arange(b.players.start, b.players.stop))
    return advance.AdvancePlan(arr(plan.block), plan.singles, plan.syncs, plan.machines,
                               tuple(dataclasses.replace(sp, block=arr(sp.block)) for sp in plan.sync_plans))


def _run(graph, variant: str, count: int = 24, frames: int = 150, seed: int = 3):
    if variant != "compiled":
        change = _generic if variant == "generic" else (lambda p, g: _as_arrays(p))
        graph = dataclasses.replace(graph, advance_plans=tuple(change(p, graph) for p in graph.advance_plans))
    crowd = graph.instantiate(count)
    rng = np.random.default_rng(seed)
    out = []
    for k in range(frames):
        random_inputs(crowd, rng, k, every=9, p_event=0.1)
        f = crowd.update(1 / 60 if k % 5 else 1 / 45)
        out += [f.pose.floats, f.pose.quats, f.mover, crowd._st.p_time.copy(), crowd._st.p_loops.copy(),
                crowd._st.cur.copy()]
    return out


def _graphs():
    names = [DATA / f"{n}.yaml" for n in ("all_nodes", "fades", "nested", "named_sync", "blend")]
    names += [GRAPHS / "character.yaml", GRAPHS / "crowd.yaml"]
    return [p for p in names if p.exists()]


@pytest.mark.parametrize("path", _graphs(), ids=lambda p: p.stem)
def test_plans_match_one_player_at_a_time(path):
    g = graphrt.load(path)
    compiled = _run(g, "compiled")
    for variant in ("generic", "arrays"):
        other = _run(g, variant)
        assert len(other) == len(compiled)
        for a, b in zip(compiled, other):
            np.testing.assert_array_equal(a, b)


def test_reference_crowd_plans(tmp_path):
    from graphrt.bench.reference import write_reference_graph
    g = graphrt.load(write_reference_graph(tmp_path))
    # the reference graph has looping blocks (the aim players) and a synced gait
    assert any(p.block is not None for p in g.advance_plans)
    assert any(sp.block is not None and sp.unit_rate for p in g.advance_plans for sp in p.sync_plans)
    compiled = _run(g, "compiled", count=16, frames=120)
    for variant in ("generic", "arrays"):
        for a, b in zip(compiled, _run(g, variant, count=16, frames=120)):
            np.testing.assert_array_equal(a, b)
