"""The mover: parameter motion, limits, root motion, gravity, ground, walls, events."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.runtime.mover import MoverConfig, MoverState, forward, matrices, step
from graphrt.runtime.players import frame_interval

PROPS = settings(max_examples=30, deadline=None)


def simulate(config, state, seconds, fps=60, **inputs):
    """Run `seconds` of updates; inputs may be callables of the frame index k."""
    dt = 1.0 / fps
    events = []
    for k in range(1, int(round(seconds * fps)) + 1):
        t0, t1 = frame_interval(k, dt)
        kw = {name: (value(k) if callable(value) else value) for name, value in inputs.items()}
        state, ev = step(config, state, t1 - t0, **kw)
        events.append(ev)
    near = np.array([e.near_ground for e in events])
    hit = np.array([e.hit_wall for e in events])
    return state, near, hit


@PROPS
@given(st.floats(0.0, 6.0), st.floats(-np.pi, np.pi), st.sampled_from([30, 60, 144]))
def test_constant_velocity_moves_v_times_t(v, yaw, fps):
    cfg = MoverConfig(gravity=9.81)
    state = MoverState.initial(2, cfg, position=[1.0, 0.0, -2.0], yaw=[yaw, yaw + 1.0])
    seconds = 2.5
    end, _, _ = simulate(cfg, state, seconds, fps, speed=v)
    expect = np.array([1.0, 0.0, -2.0]) + v * seconds * forward(np.array([yaw, yaw + 1.0]))
    np.testing.assert_allclose(end.position, expect, atol=1e-9)
    np.testing.assert_allclose(end.yaw, [yaw, yaw + 1.0])


def test_positive_turn_rate_turns_left_on_an_exact_arc():
    cfg = MoverConfig()
    state = MoverState.initial(1, cfg)
    v, omega, seconds = 2.0, 0.5, 3.0
    end, _, _ = simulate(cfg, state, seconds, 30, speed=v, turn_rate=omega)
    radius = v / omega
    # Starting along +z and turning towards +x: the centre of the circle is at (+R, 0, 0).
    np.testing.assert_allclose(end.position[0, [0, 2]],
                               [radius * (1 - np.cos(omega * seconds)), radius * np.sin(omega * seconds)], atol=1e-9)
    assert end.yaw[0] == pytest.approx(omega * seconds)
    m = matrices(end)[0]
    np.testing.assert_allclose(m @ [0, 0, 1, 0], [*forward(end.yaw)[0], 0.0], atol=1e-12)
    np.testing.assert_allclose(m[:3, 3], end.position[0])


def test_acceleration_deceleration_and_turn_limits():
    cfg = MoverConfig(acceleration=2.0, deceleration=4.0, max_turn_rate=1.0)
    state = MoverState.initial(1, cfg)
    end, _, _ = simulate(cfg, state, 1.0, 60, speed=5.0, turn_rate=3.0)
    assert end.speed[0] == pytest.approx(2.0)            # limited by 2 m/s²
    assert end.turn_rate[0] == pytest.approx(1.0)
    assert end.yaw[0] == pytest.approx(1.0)
    # Distance under constant acceleration: a t² / 2 (along the arc).
    state = MoverState.initial(1, MoverConfig(acceleration=2.0))
    end, _, _ = simulate(MoverConfig(acceleration=2.0), state, 1.5, 60, speed=6.0)
    assert end.position[0, 2] == pytest.approx(0.5 * 2.0 * 1.5 ** 2, abs=1e-9)
    # Speed changes never exceed the limits frame to frame.
    s = MoverState.initial(1, cfg)
    speeds = []
    for k in range(1, 121):
        s, _ = step(cfg, s, 1 / 60, speed=5.0 if k < 60 else 0.0)
        speeds.append(s.speed[0])
    dv = np.diff(np.concatenate([[0.0], speeds])) * 60
    assert dv.max() <= 2.0 + 1e-9 and dv.min() >= -4.0 - 1e-9


def test_root_motion_delta_is_turned_into_the_heading():
    cfg = MoverConfig()
    state = MoverState.initial(2, cfg, yaw=[0.0, np.pi / 2])
    delta = np.array([[0.1, 0.0, 1.0, 0.0, 0.2, 0.0]] * 2)
    new, _ = step(cfg, state, 1 / 60, root_delta=delta)
    np.testing.assert_allclose(new.position[0], [0.1, 0.0, 1.0], atol=1e-12)
    # Facing +x, local forward (z) goes to +x and local +x (left) goes to −z.
    np.testing.assert_allclose(new.position[1], [1.0, 0.0, -0.1], atol=1e-12)
    np.testing.assert_allclose(new.yaw, [0.2, np.pi / 2 + 0.2])


def test_launch_gravity_and_near_ground_once():
    cfg = MoverConfig(gravity=9.81, near_ground=0.3)
    state = MoverState.initial(3, cfg)
    launches = {10: np.array([4.0, np.nan, 1.0]), 130: np.array([4.0, np.nan, np.nan])}
    end, near, _ = simulate(cfg, state, 4.0, 60, launch=lambda k: launches.get(k, np.full(3, np.nan)))
    # One NEAR_GROUND per jump, none without a jump; a hop that never rises above the
    # threshold still reports it (armed by the launch) as it starts to come down.
    np.testing.assert_array_equal(near.sum(axis=0), [2, 0, 1])
    first = int(np.argmax(near[:, 0]))
    # v = 4: y(t) = 4t − g t²/2 falls below 0.3 on the way down at t* after the launch.
    g = 9.81
    t_star = (4.0 + np.sqrt(16.0 - 2 * g * 0.3)) / g
    launched_at = 9 / 60                 # the launch applies at the start of update 10
    assert launched_at + t_star <= (first + 1) / 60 + 1e-9 < launched_at + t_star + 1 / 60 + 1e-9
    assert np.all(end.grounded) and np.all(end.position[:, 1] == 0.0)


def test_jump_apex_is_exact():
    cfg = MoverConfig(gravity=10.0)
    state = MoverState.initial(1, cfg)
    s, _ = step(cfg, state, 0.0, launch=5.0)
    heights = []
    for k in range(1, 100):
        s, _ = step(cfg, s, 0.01)
        heights.append(s.position[0, 1])
    assert max(heights) == pytest.approx(5.0 ** 2 / (2 * 10.0), abs=1e-12)


def test_height_function_ground():
    def hills(x, z):
        return 0.5 * np.sin(x) + 0.1 * z

    cfg = MoverConfig(height_fn=hills)
    state = MoverState.initial(2, cfg, position=[[0, 5, 0], [1, 0, 1]], yaw=[np.pi / 2, 0.0])
    assert not state.grounded[0] and state.grounded[1]
    end, near, _ = simulate(cfg, state, 3.0, 60, speed=1.0)
    np.testing.assert_allclose(end.position[:, 1], hills(end.position[:, 0], end.position[:, 2]))
    assert near[:, 0].sum() == 1 and near[:, 1].sum() == 0


def test_walls_stop_the_mover_and_hit_wall_once():
    cfg = MoverConfig(radius=0.3, plane_normals=[[-1, 0, 0]], plane_offsets=[-5.0],
                      box_min=[[-1, 0, 8]], box_max=[[1, 2, 9]])
    state = MoverState.initial(3, cfg, yaw=[np.pi / 2, 0.0, np.pi / 4])
    end, _, hit = simulate(cfg, state, 10.0, 60, speed=2.0)
    assert end.position[0, 0] == pytest.approx(4.7)             # stops 0.3 before x = 5
    assert end.position[1, 2] == pytest.approx(7.7)             # stops before the box face z = 8
    # The diagonal mover reaches the plane and slides along it (z keeps growing).
    assert end.position[2, 0] == pytest.approx(4.7) and end.position[2, 2] > 10.0
    np.testing.assert_array_equal(hit.sum(axis=0), [1, 1, 1])
    # Walking away re-arms HIT_WALL; walking back in sends it again.
    s = end
    hits = []
    for k in range(240):
        yaw_back = np.where(k < 120, -np.pi / 2, np.pi / 2)
        s = MoverState(s.position, np.array([yaw_back, 0.0, 0.0]), s.vertical_velocity, s.speed,
                       s.turn_rate, s.grounded, s.near_armed, s.touching)
        s, ev = step(cfg, s, 1 / 60, speed=np.array([2.0, 0.0, 0.0]))
        hits.append(ev.hit_wall[0])
    assert sum(hits) == 1 and s.position[0, 0] == pytest.approx(4.7)


def test_box_walls_only_block_at_their_height():
    cfg = MoverConfig(radius=0.2, box_min=[[-1, 0, 2]], box_max=[[1, 0.5, 3]])
    state = MoverState.initial(1, cfg, position=[0, 2.0, 0])   # in the air, above the box top
    state = MoverState(state.position, state.yaw, np.array([0.0]), state.speed, state.turn_rate,
                       np.array([False]), state.near_armed, state.touching)
    s, _ = step(MoverConfig(radius=0.2, gravity=0.0, box_min=cfg.box_min, box_max=cfg.box_max), state, 2.0,
                speed=2.0)
    assert s.position[0, 2] == pytest.approx(4.0)


def test_config_from_spec_dict():
    spec = {"acceleration": 4.0, "deceleration": 6.0, "max_turn_rate": 3.0, "gravity": 9.0,
            "ground": {"height": 0.5}, "near_ground": 0.2, "radius": 0.4, "root_motion": True,
            "walls": [{"plane": {"normal": [2, 0, 0], "offset": 5.0}}, {"box": {"min": [0, 0, 0], "max": [1, 1, 1]}}]}
    cfg = MoverConfig.from_spec(spec)
    assert cfg.ground_height == 0.5 and cfg.root_motion and cfg.radius == 0.4
    np.testing.assert_allclose(cfg.plane_normals, [[1, 0, 0]])
    assert cfg.box_min.shape == (1, 3)
    state = MoverState.initial(1, cfg)
    assert state.position[0, 1] == 0.5 and state.grounded[0]


def test_step_is_pure_and_keeps_none_of_the_callers_arrays():
    """The new state may share unchanged arrays with the old one, but never the caller's
    inputs (the instance set keeps the new arrays as its state without copying)."""
    cfg = MoverConfig()                       # no max_turn_rate: the turn rate is stored as given
    state = MoverState.initial(3, cfg)
    before = state.copy()
    turn = np.array([0.5, -0.2, 0.0])
    speed = np.array([1.0, 2.0, 0.0])
    new, _ = step(cfg, state, 1 / 60, speed=speed, turn_rate=turn)
    turn[:] = 9.0
    speed[:] = 9.0
    np.testing.assert_array_equal(new.turn_rate, [0.5, -0.2, 0.0])
    for f in ("position", "yaw", "vertical_velocity", "speed", "turn_rate", "grounded", "near_armed", "touching"):
        np.testing.assert_array_equal(getattr(state, f), getattr(before, f))
    # The mover's turn rate in an instance set is not the parameter's storage either.
    import graphrt
    from pathlib import Path
    from graphrt.bench import measure
    import tempfile
    g = graphrt.load(measure.write_graph(Path(tempfile.mkdtemp())))
    crowd = g.instantiate(2)
    crowd.set("turn", np.array([0.5, -0.5]))
    crowd.update(1 / 60)
    crowd.reset(where=np.array([0]))          # writes the mover arrays of row 0 in place
    np.testing.assert_array_equal(crowd.get("turn"), [0.0, -0.5])
    crowd.set("turn", 0.25)
    np.testing.assert_array_equal(crowd._st.mover["turn_rate"], [0.0, -0.5])
