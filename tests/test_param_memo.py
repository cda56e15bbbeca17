"""What depends on parameters only is kept while the parameters stay (`advance.memo_for`):
blend-space weights, a sync group's rates and a one-instance set's conditions. Kept or
recomputed, every frame, event and transition must be the same — across `set`, `reset`,
`restore` and a state action that sets a parameter the blend space and a condition read.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graphrt
from graphrt.bench import measure
from graphrt.bench.workload import CrowdHost, Workload
from graphrt.runtime import advance

@pytest.fixture(scope="module")
def crowd_path(tmp_path_factory) -> Path:
    """The bench crowd, its jump state also setting `speed` (read by the gait's axis and
    by both locomotion conditions) and `aim_x` (the aim grid's axis) on entry."""
    folder = tmp_path_factory.mktemp("memo")
    path = Path(measure.write_graph(str(folder)))
    text = path.read_text()
    old = "on_enter: {launch: 3.0}"
    assert old in text
    path.write_text(text.replace(old, "on_enter: {launch: 3.0, set: {speed: 0.05, aim_x: 0.7}}"))
    return path


def _run(path: Path, backend: str, count: int, memo_rows: int, monkeypatch) -> list:
    """Every frame's pose, mover, events and states, and the trace, of a scripted run."""
    monkeypatch.setattr(advance, "MEMO_ROWS", memo_rows)
    crowd = graphrt.load(path, backend=backend).instantiate(count)
    host = CrowdHost(crowd, Workload.build(count, 400, seed=7, change_every=40, jump_rate=0.03))
    out, snap = [], None
    for k in range(360):
        host.apply(k)
        if k == 120:
            snap = crowd.snapshot()
        if k == 200:
            crowd.restore(snap)           # parameters (and everything else) as at update 120
        if k == 260:
            crowd.reset(where=[0])
            crowd.set("speed", crowd.get("speed"))      # the same values: nothing changes
        f = crowd.update(1 / 60)
        out.append((f.pose.floats.copy(), np.array(f.pose.quats), f.mover.copy(), f.events.instance.copy(),
                    f.events.event.copy(), f.events.offset.copy(), crowd.state("body")))
    tr = crowd.trace()
    out.append((tr.time, tr.instance, tr.source, tr.target, tr.cause))
    return out


def _backends() -> list[str]:
    try:
        import numba  # noqa: F401
    except ImportError:
        return ["numpy"]
    return ["numpy", "numba"]


@pytest.mark.parametrize("backend", _backends())
@pytest.mark.parametrize("count", [1, 5])
def test_kept_values_give_the_frames_of_recomputed_ones(crowd_path, backend, count, monkeypatch):
    kept = _run(crowd_path, backend, count, advance.MEMO_ROWS, monkeypatch)
    fresh = _run(crowd_path, backend, count, 0, monkeypatch)
    assert len(kept) == len(fresh)
    for k, (a, b) in enumerate(zip(kept, fresh)):
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y, err_msg=f"update {k}")
    # The run did go through what the memo must notice.
    states = np.concatenate([f[6] for f in kept[:-1]])
    assert {"idle", "locomotion", "jump"} <= set(states.tolist())
    assert kept[-1][0].size >= 5          # transitions happened (the restore drops later ones)


@pytest.mark.parametrize("backend", _backends())
def test_the_memo_is_used_and_emptied_by_parameter_writes(crowd_path, backend):
    crowd = graphrt.load(crowd_path, backend=backend).instantiate(1)
    crowd.set("speed", 2.0)
    for _ in range(3):
        crowd.update(1 / 60)
    memo = crowd._st.param_memo
    assert memo, "a one-instance crowd keeps its weights, sync rates and conditions"
    kept = {type(k).__name__ for k in memo}
    assert {"BlendspaceOp", "SyncGroup", "tuple"} <= kept
    # The mover's turn rate only where the compiled step reads it (numpy's step may keep it).
    assert ("MoverSettings" in kept) == (backend == "numba")
    crowd.set("aim_y", 0.5)
    assert not memo
    crowd.update(1 / 60)
    assert memo
    crowd.restore(crowd.snapshot())
    assert not memo


def test_time_dependent_axes_are_not_kept(tmp_path):
    """A blend space whose axis reads time_in_state is evaluated every update."""
    path = Path(measure.write_graph(str(tmp_path)))
    text = path.read_text().replace("x: speed\n", "x: speed + 0 * time_in_state\n", 1)
    assert "time_in_state" in text
    path.write_text(text)
    crowd = graphrt.load(path).instantiate(1)
    crowd.set("speed", 2.0)
    for _ in range(3):
        crowd.update(1 / 60)
    assert not any(type(k).__name__ in ("BlendspaceOp", "SyncGroup") and getattr(k, "name", "").endswith("gait")
                   for k in crowd._st.param_memo)
