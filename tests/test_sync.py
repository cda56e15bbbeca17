"""Sync: the lecture's walk/run formulas and the K-player phase rule."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.runtime.players import PlayerState, advance, frame_interval
from graphrt.runtime.sync import SyncGroup, pair_rates, pair_speed, pair_time, phase_rate

PROPS = settings(max_examples=40, deadline=None)


def circular(a, b, d):
    x = np.mod(np.asarray(a) - np.asarray(b), d)
    return np.minimum(x, d - x)


@PROPS
@given(st.floats(0.3, 2.0), st.floats(0.3, 2.0), st.floats(0.0, 1.0, allow_nan=False))
def test_group_rates_are_the_lecture_formulas(d_walk, d_run, f):
    group = SyncGroup.build([0.0, 0.0], [d_walk, d_run], [1.4, 3.6])
    rates = group.rates([[1.0 - f, f]])
    r_walk, r_run = pair_rates(f, d_walk, d_run)
    assert rates[0, 0] == pytest.approx(float(r_walk), rel=1e-12)
    assert rates[0, 1] == pytest.approx(float(r_run), rel=1e-12)
    assert rates[0, 0] == pytest.approx(1.0 + f * (d_walk / d_run - 1.0), rel=1e-12)
    assert rates[0, 1] == pytest.approx(d_run / d_walk + f * (1.0 - d_run / d_walk), rel=1e-12)
    assert group.speed([[1.0 - f, f]])[0] == pytest.approx(float(pair_speed(f, 1.4, 3.6)))


def test_walk_and_run_stay_locked_over_10000_frames():
    d_walk, d_run, o_walk, o_run = 1.1, 0.72, 0.12, 0.05
    group = SyncGroup.build([o_walk, o_run], [d_walk, d_run], [1.4, 3.6])
    batch = 4
    walk = PlayerState.start(batch, d_walk, "loop", start=o_walk + np.array([0.0, 0.3, 0.7, 1.0]))
    run = PlayerState.start(batch, d_run, "loop",
                            start=pair_time(walk.phase, o_walk, d_walk, o_run, d_run))
    dt = 1 / 60
    worst = 0.0
    for k in range(1, 10_001):
        t0, t1 = frame_interval(k, dt)
        f = 0.5 + 0.5 * np.sin(0.01 * k + np.arange(batch))     # blend factor varies per instance
        rates = group.rates(np.stack([1 - f, f], axis=1))
        r_walk, r_run = pair_rates(f, d_walk, d_run)
        np.testing.assert_allclose(rates[:, 0], r_walk, rtol=1e-12)
        np.testing.assert_allclose(rates[:, 1], r_run, rtol=1e-12)
        walk = advance(walk, rates[:, 0], t1 - t0, d_walk, "loop").state
        run = advance(run, rates[:, 1], t1 - t0, d_run, "loop").state
        locked = pair_time(walk.phase, o_walk, d_walk, o_run, d_run)
        worst = max(worst, float(np.max(circular(run.phase, locked, d_run))))
    assert worst < 1e-9
    # And the players really moved through many cycles.
    assert np.all(walk.loops > 50)


def test_group_phase_and_player_states():
    group = SyncGroup.build([0.1, 0.3, 0.0], [1.0, 0.8, 1.6])
    weights = np.array([[0.2, 0.5, 0.3], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    cycles, phase = np.zeros(3, dtype=np.int64), np.zeros(3)
    players = [group.player_state(cycles, phase, i) for i in range(3)]
    dt = 1 / 30
    for k in range(1, 301):
        t0, t1 = frame_interval(k, dt)
        step = group.advance(cycles, phase, weights, t1 - t0)
        for i in range(3):
            players[i] = advance(players[i], step.rates[:, i], t1 - t0, group.durations[i], "loop").state
        cycles, phase = step.cycles, step.phase
    # Each player advanced at its own rate sits where the group phase puts it.
    loops, p = group.player_states(cycles, phase)
    for i in range(3):
        np.testing.assert_allclose(players[i].loops * group.durations[i] + players[i].phase,
                                   loops[:, i] * group.durations[i] + p[:, i], atol=1e-9)
    # Σ w/d cycles per second: 10 s of it.
    expected = phase_rate(weights, group.durations) * 10.0
    np.testing.assert_allclose(cycles + phase, expected, atol=1e-9)
    assert cycles[2] == 0 and phase[2] == 0.0                    # no weight: no motion
    # A player's normalised phase (t − o)/d is the group phase.
    for i in range(3):
        u = np.mod((p[:, i] - group.offsets[i]) / group.durations[i], 1.0)
        np.testing.assert_allclose(circular(u, phase, 1.0), 0.0, atol=1e-12)


def test_phase_of_inverts_player_state():
    group = SyncGroup.build([0.25, 0.1], [1.0, 0.5])
    cycles, phase = group.phase_of(np.array([2, 0]), np.array([0.5, 0.1]), 0)
    loops, p = group.player_states(cycles, phase)
    np.testing.assert_allclose(p[:, 0], [0.5, 0.1], atol=1e-12)
    np.testing.assert_array_equal(loops[:, 0], [2, 0])
    np.testing.assert_allclose(p[:, 1], np.mod(0.1 + phase * 0.5, 0.5), atol=1e-12)


def test_pair_time_formula():
    t = pair_time(np.array([0.12, 0.67]), 0.12, 1.1, 0.05, 0.72)
    np.testing.assert_allclose(t, [0.05, np.mod(0.55 / 1.1 * 0.72 + 0.05, 0.72)])
