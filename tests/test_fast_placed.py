"""State bodies written straight into their machine's result (`evaluate.PLACE_BODIES`).

On the compiled backend a state body whose output op is a clip or an `add`/`add_scale`
writes its rows where the machine wants them — the machine's result for the rows where
the state is current, the fade sources for the rows fading out of it (`blend.Rows`) —
instead of into a buffer of its own that the machine then copies. The frames must be
those of the copying path bit for bit: the reference crowd (idle and jump are clip
states, locomotion ends in `add_scale`; fades, interrupted fades, jumps) and a variant
whose clip states carry root motion.

numba is a test dependency: these tests fail, not skip, without it.
"""
from __future__ import annotations

import numpy as np
import pytest

import numba  # noqa: F401  (a missing numba must fail these tests)

import graphrt
from crowd_frames import assert_frames_equal, crowd_frames
from graphrt.bench.reference import reference_document, write_reference_graph
from graphrt.runtime import blend as R
from graphrt.runtime import evaluate as EV

DTYPES = [np.float64, np.float32]


@pytest.fixture(scope="module")
def crowd_path(tmp_path_factory):
    return write_reference_graph(tmp_path_factory.mktemp("crowd"))


def _frames(path, dtype, place: bool, monkeypatch, n: int = 64, frames: int = 150):
    """Every frame (floats, quats, mover) of a numba run of the crowd workload, and how
    many state bodies wrote into their machine's rows."""
    monkeypatch.setattr(EV, "PLACE_BODIES", place)
    placed = [0]
    real = EV._evaluate_scope

    def counting(st, scope_id, rows, dest=None):
        result = real(st, scope_id, rows, dest)
        if type(dest) is R.Rows and result[0] is dest:
            placed[0] += 1
        return result

    monkeypatch.setattr(EV, "_evaluate_scope", counting)
    g = graphrt.load(path, dtype=np.dtype(dtype), backend="numba")
    return crowd_frames(g, n, frames, seed=5), placed[0]


@pytest.mark.parametrize("dtype", DTYPES)
def test_placed_bodies_give_the_frames_of_the_copying_path(crowd_path, monkeypatch, dtype):
    placed, n_placed = _frames(crowd_path, dtype, True, monkeypatch)
    copied, n_copied = _frames(crowd_path, dtype, False, monkeypatch)
    assert n_copied == 0
    assert n_placed > 150, n_placed          # idle, locomotion and jump bodies, most frames
    assert_frames_equal(placed, copied)


@pytest.mark.parametrize("dtype", DTYPES)
def test_placed_clip_states_with_root_motion(tmp_path, monkeypatch, dtype):
    """Clip states whose clips carry root motion: the mover columns of the placed rows
    hold the update's deltas, as in the copying path."""
    write_reference_graph(tmp_path)
    doc = reference_document()
    for name in ("idle", "jump"):
        old = f"  {name}: {{source: crowd.gltf, animation: {name}"
        assert old in doc
        doc = doc.replace(old, old + ", root_motion: extract", 1)
    path = tmp_path / "crowd_root_motion.yaml"
    path.write_text(doc)
    placed, n_placed = _frames(path, dtype, True, monkeypatch, n=32, frames=100)
    copied, _ = _frames(path, dtype, False, monkeypatch, n=32, frames=100)
    assert n_placed > 0
    assert_frames_equal(placed, copied)
