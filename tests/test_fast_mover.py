"""The compiled mover step (graphrt.fast.mover) against the numpy reference
(graphrt.runtime.mover.step): random states and inputs, every limit setting, launches,
gravity, landing, root motion; and the instance set choosing it only where it applies."""
from __future__ import annotations

import numpy as np
import pytest

import numba  # noqa: F401  (a test dependency: a missing numba must fail these tests)

import graphrt
from graphrt.bench import measure
from graphrt.bench.workload import CrowdHost, Workload
from graphrt.fast import mover as FM
from graphrt.runtime import mover as M

FIELDS = ("position", "yaw", "vertical_velocity", "speed", "turn_rate", "grounded", "near_armed", "touching")


def _random_state(rng, b: int, cfg: M.MoverConfig) -> M.MoverState:
    state = M.MoverState.initial(b, cfg, position=np.c_[rng.normal(size=b), np.zeros(b), rng.normal(size=b)],
                                 yaw=rng.uniform(-3, 3, b))
    pos = state.position.copy()
    air = rng.random(b) < 0.4
    pos[air, 1] = cfg.ground_height + rng.uniform(0.0, 2.0, air.sum())
    vy = np.where(air, rng.normal(0.0, 3.0, b), 0.0)
    speed = np.where(rng.random(b) < 0.5, rng.uniform(-1, 4, b), 2.0)
    return M.MoverState(pos, state.yaw, vy, speed, rng.normal(size=b), ~air, rng.random(b) < 0.5,
                        np.zeros(b, dtype=bool))


def _compare(cfg, state, dt, speed, turn, root, launch, dtype=np.float64):
    ref, ev = M.step(cfg, state, dt, speed=speed, turn_rate=turn, root_delta=root, launch=launch)
    mats_ref = M.matrices(ref, dtype=dtype)
    mine = state.copy()
    near = np.empty(state.batch, dtype=bool)
    mats = np.empty((state.batch, 4, 4), dtype=dtype)
    hits = FM.step_in_place(cfg, mine, dt, speed, turn, root, launch, near, mats)
    for f in FIELDS:
        if f in ("position", "yaw"):
            # through sin/cos: the C library's against numpy's, at most an ulp or so apart
            np.testing.assert_allclose(getattr(mine, f), getattr(ref, f), rtol=1e-15, atol=1e-15, err_msg=f)
        else:
            assert np.array_equal(getattr(mine, f), getattr(ref, f)), f
    assert np.array_equal(mine.position[:, 1], ref.position[:, 1]), "heights are exact"
    assert np.array_equal(near, ev.near_ground) and hits == int(ev.near_ground.sum())
    assert not ev.hit_wall.any()
    np.testing.assert_allclose(mats, mats_ref, rtol=0, atol=1e-15 if dtype == np.float64 else 1e-6)
    assert mats.dtype == dtype
    return ref, ev


@pytest.mark.parametrize("limits", [(4.0, 6.0, 1.0), (None, None, None), (4.0, None, 2.0), (0.0, 3.0, None)])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compiled_step_is_the_reference_step(limits, seed):
    acc, dec, turn_max = limits
    cfg = M.MoverConfig(acceleration=acc, deceleration=dec, max_turn_rate=turn_max, ground_height=0.25,
                        near_ground=0.3)
    rng = np.random.default_rng(seed)
    b = 64
    state = _random_state(rng, b, cfg)
    speed = np.where(rng.random(b) < 0.3, state.speed, rng.uniform(-2, 5, b))
    turn = rng.normal(0.0, 2.0, b)
    turn[:3] = [0.0, 1e-6, -1e-5]               # the series branch of sin(x)/x
    root = rng.normal(0.0, 0.05, (b, 6))
    launch = np.where(rng.random(b) < 0.2, rng.uniform(1, 5, b), np.nan)
    ref, ev = _compare(cfg, state, 1 / 60, speed, turn, root, launch)
    assert (~ref.grounded).any() and ref.grounded.any()
    for dtype in (np.float32, np.float64):
        _compare(cfg, state, 1 / 30, speed, None, None, None, dtype)


def test_cruising_grounded_and_a_landing_with_near_ground():
    cfg = M.MoverConfig(acceleration=4.0, deceleration=6.0, near_ground=0.3)
    b = 5
    state = M.MoverState.initial(b, cfg)
    speed = np.zeros(b)
    _compare(cfg, state, 1 / 60, state.speed.copy(), np.zeros(b), None, None)     # everyone cruises
    # falling towards the ground: one sends NEAR_GROUND, one lands, one rises
    pos = np.zeros((b, 3))
    pos[:, 1] = [0.35, 0.31, 0.01, 0.2, 0.0]
    vy = np.array([-3.0, -1.0, -2.0, 2.0, 0.0])
    fall = M.MoverState(pos, np.zeros(b), vy, speed, speed, np.array([False] * 4 + [True]),
                        np.ones(b, dtype=bool), np.zeros(b, dtype=bool))
    ref, ev = _compare(cfg, fall, 1 / 60, speed, None, None, None)
    assert ev.near_ground[:2].all() and ref.grounded[2] and not ref.grounded[3]
    # near_ground 0: the grounded are armed at once
    cfg0 = M.MoverConfig(near_ground=0.0)
    _compare(cfg0, M.MoverState.initial(b, cfg0), 1 / 60, np.ones(b), None, None, np.full(b, np.nan))


def test_covers_flat_ground_without_walls_only():
    assert FM.covers(M.MoverConfig())
    assert not FM.covers(M.MoverConfig(plane_normals=[[1, 0, 0]], plane_offsets=[2.0]))
    assert not FM.covers(M.MoverConfig(box_min=[[0, 0, 0]], box_max=[[1, 1, 1]]))
    assert not FM.covers(M.MoverConfig(height_fn=lambda x, z: 0.1 * x))


def test_a_kernel_is_built_only_for_what_it_covers_and_steps_a_dict_of_fields():
    with pytest.raises(ValueError, match="flat ground without walls"):
        FM.MoverKernel(M.MoverConfig(height_fn=lambda x, z: x))
    cfg = M.MoverConfig(acceleration=2.0, max_turn_rate=0.5)
    state = M.MoverState.initial(3, cfg)
    fields = {f: getattr(state, f).copy() for f in FIELDS}
    near, mats = np.empty(3, dtype=bool), np.empty((3, 4, 4))
    speed, turn = np.array([1.0, 2.0, 0.0]), np.array([0.3, -2.0, 0.0])
    FM.MoverKernel(cfg).step(fields, 1 / 30, speed, turn, None, None, near, mats)
    ref, _ = M.step(cfg, state, 1 / 30, speed=speed, turn_rate=turn)
    for f in FIELDS:
        np.testing.assert_allclose(fields[f], getattr(ref, f), rtol=1e-15, atol=1e-15, err_msg=f)
    assert fields["turn_rate"][1] == -0.5 and fields["speed"][1] == 2.0 / 30


def _run(path, backend, count=30, frames=150, ground=None):
    crowd = graphrt.load(path, backend=backend).instantiate(count)
    if ground is not None:
        crowd.set_ground(ground)
    host = CrowdHost(crowd, Workload.build(count, frames, seed=5, jump_rate=0.05))
    out = []
    for k in range(frames):
        host.apply(k)
        f = crowd.update(1 / 60 if k % 4 else 1 / 30)
        out.append((f.mover, crowd._st.cur.copy()))
    return crowd, out


def test_the_crowd_moves_alike_on_both_backends(tmp_path):
    """The benchmark crowd (jumps: launches, flight, NEAR_GROUND into the machines)."""
    path = measure.write_graph(tmp_path)
    fast, a = _run(path, "numba")
    ref, b = _run(path, "numpy")
    assert isinstance(fast._fast_mover(), FM.MoverKernel) and ref._fast_mover() is None
    for k, ((ma, sa), (mb, sb)) in enumerate(zip(a, b)):
        assert np.array_equal(sa, sb), k
        np.testing.assert_allclose(ma, mb, rtol=1e-12, atol=1e-12, err_msg=str(k))
    assert np.ptp([m[:, 1, 3] for m, _ in a]) > 0.1, "someone jumped"
    # a height field is the reference's business
    hilly, _ = _run(path, "numba", frames=3, ground=lambda x, z: 0.01 * x)
    assert hilly._fast_mover() is None
