"""Clip players: END at the exact time, markers once each (wraps, backwards, long
frames), end modes, and no drift over an hour of looping."""
from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.runtime.players import EndMode, PlayerState, advance, crossings, frame_interval, unrolled_time

PROPS = settings(max_examples=40, deadline=None)


def run(duration, rate, dt, frames, end, start=0.0, markers=None, batch=None):
    """Advance players frame by frame (t_k = k·dt); collect per-frame results."""
    rate = np.atleast_1d(np.asarray(rate, dtype=np.float64))
    b = rate.shape[0] if batch is None else batch
    state = PlayerState.start(b, duration, end, start)
    results = []
    for k in range(1, frames + 1):
        t0, t1 = frame_interval(k, dt)
        r = advance(state, rate, t1 - t0, duration, end, markers=markers)
        results.append((t0, r))
        state = r.state
    return state, results


# -- END ------------------------------------------------------------------------------------

@PROPS
@given(st.floats(0.2, 3.0), st.floats(0.25, 4.0), st.sampled_from([1 / 24, 1 / 30, 1 / 60, 1 / 144, 0.1]),
       st.sampled_from(["event", "hold", "stop"]))
def test_end_is_reached_at_the_exact_time(duration, rate, dt, end):
    expected = duration / rate                      # wall time of the end
    frames = int(np.ceil(expected / dt)) + 3
    state, results = run(duration, [rate, -rate], dt, frames, end, start=[0.0, duration])
    for col in range(2):
        hits = [(t0, r) for t0, r in results if r.ended[col]]
        assert len(hits) == 1, "the end is reached once"
        t0, r = hits[0]
        assert abs(t0 + r.end_offset[col] - expected) < 1e-9
        assert abs(r.remaining[col] - (t0 + (r.remaining[col] + r.end_offset[col]) - expected)) < 1e-9
        assert abs(r.end_offset[col] + r.remaining[col] - dt) < 1e-12
        assert t0 < expected + 1e-12 <= t0 + dt + 1e-9      # the update whose interval contains it
    # Forward players finish at d, backward ones at 0; stop players are stopped.
    assert state.phase[0] == pytest.approx(duration) and state.phase[1] == 0.0
    assert bool(state.stopped.all()) == (end == "stop")
    assert results[-1][1].end_event == ("END" if end == "event" else None)


def test_player_at_its_end_does_not_end_again():
    state = PlayerState.start(1, 1.0, "event", start=1.0)
    r = advance(state, 1.0, 0.1, 1.0, "event")
    assert not r.ended.any() and r.state.phase[0] == 1.0
    back = advance(r.state, -1.0, 0.3, 1.0, "event")
    assert not back.ended.any() and back.state.phase[0] == pytest.approx(0.7)


def test_paused_and_stopped_players_do_not_move():
    state = PlayerState.start(3, 2.0, "stop", start=[0.5, 0.5, 1.9])
    r = advance(state, 1.0, 0.5, 2.0, "stop", paused=[True, False, False])
    np.testing.assert_allclose(r.state.phase, [0.5, 1.0, 2.0])
    np.testing.assert_array_equal(r.state.stopped, [False, False, True])
    r2 = advance(r.state, 1.0, 0.5, 2.0, "stop")
    assert r2.state.phase[2] == 2.0 and not r2.ended[2]


def test_zero_length_clip_ends_on_its_first_update():
    state = PlayerState.start(2, 0.0, "event")
    r = advance(state, 1.0, 1 / 60, 0.0, "event")
    np.testing.assert_array_equal(r.end_offset, [0.0, 0.0])
    assert not advance(r.state, 1.0, 1 / 60, 0.0, "event").ended.any()


def test_loop_wraps_backwards_and_forwards():
    state = PlayerState.start(2, 1.0, "loop", start=[0.9, 0.1])
    r = advance(state, [1.0, -1.0], 2.35, 1.0, "loop")
    np.testing.assert_allclose(r.state.phase, [0.25, 0.75], atol=1e-12)
    np.testing.assert_array_equal(r.wraps, [3, -3])
    np.testing.assert_allclose(unrolled_time(r.state, 1.0), [3.25, -2.25], atol=1e-12)


# -- markers --------------------------------------------------------------------------------

def brute_force_markers(start, rate, times_ends, duration, markers, loop):
    """(frame, marker) crossings from the exact unrolled times (Fractions)."""
    out = []
    d = Fraction(duration)
    for frame, (t0, t1) in enumerate(times_ends):
        a = Fraction(start) + Fraction(rate) * Fraction(t0)
        b = Fraction(start) + Fraction(rate) * Fraction(t1)
        lo, hi = min(a, b), max(a, b)
        for k, m in enumerate(markers):
            m = Fraction(m)
            if loop:
                first = int(np.floor(float((lo - m) / d))) - 1
                for j in range(first, first + int(float((hi - lo) / d)) + 4):
                    x = m + j * d
                    if (a < x <= b) or (b <= x < a):
                        out.append((frame, k))
            else:
                lo_c, hi_c = max(lo, 0), min(hi, d)
                if (a < m <= min(b, d)) or (max(b, 0) <= m < a):
                    if lo_c <= m <= hi_c:
                        out.append((frame, k))
    return sorted(out)


@PROPS
@given(st.floats(0.3, 2.0), st.sampled_from([0.5, 1.0, 1.7, -1.0, -2.3, 7.0]),
       st.sampled_from([1 / 30, 1 / 60, 0.4, 2.5]), st.lists(st.floats(0.0, 1.0), min_size=1, max_size=4),
       st.floats(0.0, 0.99))
def test_markers_crossed_once_each_across_wraps_backwards_and_long_frames(duration, rate, dt, rel, start_rel):
    markers = [round(r * duration, 3) for r in rel]
    start = round(start_rel * duration, 3)
    frames = 40
    # Exact-ish marker times collide with frame ends only by design of the draw; skip those.
    ends = [frame_interval(k, dt) for k in range(1, frames + 1)]
    for t0, t1 in ends:
        for m in markers:
            for t in (t0, t1):
                u = (start + rate * t - m) / duration
                if abs(u - round(u)) < 1e-9:
                    return
    _, results = run(duration, rate, dt, frames, "loop", start=start, markers=markers)
    got = sorted((f, int(k)) for f, (_, r) in enumerate(results) for k in r.markers.marker)
    assert got == brute_force_markers(start, rate, ends, duration, markers, loop=True)
    # Offsets: within the interval and increasing within an instance.
    for t0, r in results:
        off = r.markers.offset
        assert np.all((off >= 0) & (off <= dt + 1e-12))
        assert np.all(np.diff(off) >= -1e-15)
        # Each offset is the wall time at which the clip time equals the marker (mod d).
        for k, o in zip(r.markers.marker, off):
            u = (start + rate * (t0 + o) - markers[k]) / duration
            assert abs(u - round(u)) < 1e-7


def test_several_markers_in_one_long_frame_each_once_in_time_order():
    state = PlayerState.start(1, 1.0, "loop", start=0.0)
    r = advance(state, 1.0, 2.5, 1.0, "loop", markers=[0.5, 0.25])
    # (0, 2.5] holds 0.25, 0.5, 1.25, 1.5, 2.25 and 2.5 (the end of the interval counts).
    np.testing.assert_array_equal(r.markers.marker, [1, 0, 1, 0, 1, 0])
    np.testing.assert_allclose(r.markers.offset, [0.25, 0.5, 1.25, 1.5, 2.25, 2.5])
    np.testing.assert_array_equal(r.markers.instance, 0)


def test_marker_at_the_start_and_at_the_end():
    state = PlayerState.start(1, 1.0, "loop")
    # A marker at d is the marker at 0; not crossed at the very start, crossed at each wrap.
    r = advance(state, 1.0, 0.5, 1.0, "loop", markers=[0.0, 1.0])
    assert len(r.markers) == 0
    r = advance(r.state, 1.0, 0.5, 1.0, "loop", markers=[0.0])
    assert r.markers.offset.tolist() == [0.5]
    # Non-looping: the marker at the end is crossed as the end is reached.
    s = PlayerState.start(1, 1.0, "event", start=0.8)
    r = advance(s, 1.0, 0.5, 1.0, "event", markers=[1.0])
    assert r.markers.offset == pytest.approx([0.2]) and r.end_offset == pytest.approx([0.2])
    assert len(advance(r.state, 1.0, 0.5, 1.0, "event", markers=[1.0]).markers) == 0


def test_backwards_non_looping_markers_and_start():
    s = PlayerState.start(1, 2.0, "hold", start=2.0)
    r = advance(s, -2.0, 0.6, 2.0, "hold", markers=[2.0, 1.5, 0.0])
    assert r.markers.marker.tolist() == [1]            # 2.0 is where it started from
    r = advance(r.state, -2.0, 0.6, 2.0, "hold", markers=[2.0, 1.5, 0.0])
    assert r.markers.marker.tolist() == [2] and r.markers.offset == pytest.approx([0.4])
    assert r.end_offset == pytest.approx([0.4])


def test_markers_batch_per_instance():
    state = PlayerState.start(3, 1.0, "loop", start=[0.0, 0.5, 0.9])
    r = advance(state, [1.0, 1.0, -1.0], 0.2, 1.0, "loop", markers=[0.6, 0.05])
    pairs = list(zip(r.markers.instance.tolist(), r.markers.marker.tolist()))
    assert pairs == [(0, 1), (1, 0)]


def test_crossings_for_a_set_phase():
    old = PlayerState(np.array([3]), np.array([0.9]), np.array([False]))
    new = PlayerState(np.array([4]), np.array([0.2]), np.array([False]))
    hits = crossings(old, new, [0.1, 0.95], 1.0, 1.0, loop=True)
    assert hits.marker.tolist() == [1, 0]
    np.testing.assert_allclose(hits.offset, [0.05, 0.2])


# -- precision --------------------------------------------------------------------------------

def test_hour_long_loop_does_not_drift():
    dt = 1 / 30
    frames = 30 * 3600
    rates = np.array([1.0, 1.25, -0.8])
    state = PlayerState.start(3, 1.0, "loop")
    for k in range(1, frames + 1):
        t0, t1 = frame_interval(k, dt)
        state = advance(state, rates, t1 - t0, 1.0, "loop").state
    t_end = Fraction(frames * dt)
    for i in range(3):
        exact = Fraction(rates[i]) * t_end
        assert abs(float(exact - int(state.loops[i])) - state.phase[i]) < 1e-9
        assert 0.0 <= state.phase[i] < 1.0
    # A non-integer duration: one player over the hour.
    d = 1.1
    s = PlayerState.start(1, d, "loop")
    for k in range(1, frames + 1):
        t0, t1 = frame_interval(k, dt)
        s = advance(s, 1.0, t1 - t0, d, "loop").state
    assert abs(float(t_end - int(s.loops[0]) * Fraction(d)) - s.phase[0]) < 1e-9
    assert s.loops[0] == int(t_end // Fraction(d))
