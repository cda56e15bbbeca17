"""State machine rules: event order, END timing and carry-over, priority, fades and
interruption, global transitions, bubbling, final, history, actions, limits, batches,
frame-rate independence.

Poses are read through root.tx = clip base + local time (tests/data/runtime/
make_fixtures.py): loop1 30, loop2 40, ramp1 0, ramp2 10, ramp05 20, odd37 60,
odd61 70, odd29 80.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import graphrt
from graphrt.runtime.trace import CAUSE_DEFERRED

DATA = Path(__file__).parent / "data" / "runtime"
GRAPHS = Path(__file__).parent.parent / "graphs"
DT = 1 / 60


def load(name: str):
    return graphrt.load(DATA / f"{name}.yaml")


def tx(frame) -> np.ndarray:
    return frame.pose.floats[:, 0]


def run(crowd, seconds: float, dt: float = DT, script=()):
    """Step for `seconds`; `script` = [(time, event, where)] sent before the first update
    starting at or after time. Returns the frames."""
    frames, pending = [], sorted(script, key=lambda s: s[0])
    n = int(round(seconds / dt))
    for i in range(n):
        while pending and i * dt >= pending[0][0] - 1e-9:
            _, ev, where = pending.pop(0)
            crowd.send(ev, where=where)
        frames.append(crowd.update(dt))
    return frames


def transitions(crowd, instance=0):
    return [(r["machine"], r["from"], r["to"], round(r["time"], 9), r["cause"])
            for r in crowd.trace().for_instance(instance).records()]


# -- END, carry-over, frame rates ----------------------------------------------------------

def chain_pose(t: float) -> float:
    """root.tx of the chain machine after GO at 0: a (0.37 s) → b (0.61 at rate 2) → c (0.29) → idle."""
    if t < 0.37:
        return 60 + t
    if t < 0.675:
        return 70 + 2 * (t - 0.37)
    if t < 0.965:
        return 80 + (t - 0.675)
    return 30 + np.mod(t - 0.965, 1.0)


@pytest.mark.parametrize("fps", [30, 60, 240, 7])
def test_end_fires_at_the_exact_time_and_time_carries_over(fps):
    crowd = load("chain").instantiate(1)
    frames = run(crowd, 1.5, 1 / fps, [(0.0, "GO", None)])
    ends = [(f, t, round(tm, 9)) for _, f, t, tm, c in transitions(crowd) if c == "event END"]
    assert ends == [("a", "b", 0.37), ("b", "c", 0.675), ("c", "idle", 0.965)]
    for fr in frames:
        assert tx(fr)[0] == pytest.approx(chain_pose(fr.time), abs=1e-9), fr.time


def test_same_event_script_same_pose_at_every_rate():
    script = [(0.0, "GO", None), (1.5, "BACK", None), (2.0, "GO", None), (3.2, "BACK", None)]
    poses = {}
    for fps in (30, 60, 240):
        crowd = load("chain").instantiate(1)
        frames = run(crowd, 4.0, 1 / fps, script)
        step = fps // 30
        poses[fps] = np.array([f.pose.floats[0] for f in frames[step - 1::step]])
    np.testing.assert_allclose(poses[60], poses[30], atol=1e-9, rtol=0)
    np.testing.assert_allclose(poses[240], poses[30], atol=1e-9, rtol=0)


@pytest.mark.parametrize("release", [0.8, 1.6])
def test_complex_jump_is_frame_rate_independent(release):
    path = GRAPHS / "complex_jump.yaml"
    if not path.exists():
        pytest.skip("graphs/complex_jump.yaml not present")
    runs = {}
    for fps in (30, 60, 240):
        crowd = graphrt.load(path).instantiate(1)
        run(crowd, 4.0, 1 / fps, [(0.5, "JUMP_PRESS", None), (release, "JUMP_RELEASE", None)])
        runs[fps] = [(to, tm) for _, _, to, tm, _ in transitions(crowd)]
    seq = [s for s, _ in runs[30]]
    assert seq[-1] == "stand" and "float" in seq and "land" in seq
    assert ("hop" in seq) == (release < 1.0)
    for fps in (60, 240):
        assert [s for s, _ in runs[fps]] == seq
        for (_, a), (_, b) in zip(runs[30], runs[fps]):
            assert abs(a - b) <= 1 / 30 + 1e-9


# -- order and priority --------------------------------------------------------------------

def test_events_in_one_frame_apply_in_the_order_sent():
    g = load("priority")
    a, b = g.instantiate(1), g.instantiate(1)
    a.send("E2")
    a.send("RESET")            # s0 -E2-> x, then x -RESET-> s0
    b.send("RESET")            # s0: the global RESET does not re-enter its own target
    b.send("E2")               # s0 -E2-> x
    a.update(DT)
    b.update(DT)
    assert a.state("main")[0] == "s0" and b.state("main")[0] == "x"
    assert [t for _, _, t, _, _ in transitions(a)] == ["x", "s0"]


def test_local_before_global_and_first_match_wins():
    g = load("priority")
    c = g.instantiate(1)
    c.send("E1")               # the global E1 -> z comes first in the document, local wins
    c.update(DT)
    assert c.state("main")[0] == "x"
    c.send("RESET")
    c.update(DT)
    c.send("E2")               # two local candidates: the first (x) wins
    c.update(DT)
    assert c.state("main")[0] == "x"
    c.send("E1")               # from x only the global one matches
    c.update(DT)
    assert c.state("main")[0] == "z"


def test_on_with_when_falls_through_to_the_next_candidate():
    g = load("priority")
    c = g.instantiate(2)
    c.set("flag", np.array([True, False]))
    c.send("E3")
    c.update(DT)
    np.testing.assert_array_equal(c.state("main"), ["x", "y"])


def test_when_conditions_with_parameters_and_phase():
    g = load("priority")
    c = g.instantiate(1)
    c.set("go", 1.0)
    f = c.update(DT)           # checked at the start of the update
    assert c.state("main")[0] == "z"
    assert transitions(c)[0][4] == "when go > 0.5"
    c.set("go", 0.0)
    c.send("RESET")
    c.update(DT)
    c.send("E2")               # -> x (ramp1, 1 s); x leaves when phase >= 0.5
    c.update(DT)
    t_enter = c.time - DT
    for _ in range(40):
        c.update(DT)
    assert c.state("main")[0] == "y"
    t_phase = [r for r in c.trace().records() if r["from"] == "x"][0]["time"]
    assert 0.5 <= t_phase - t_enter <= 0.5 + DT + 1e-9


def test_sync_transition_starts_the_target_in_phase():
    g = load("priority")
    c = g.instantiate(1)
    for _ in range(21):        # loop1 at 0.35 s: phase 0.35
        c.update(DT)
    c.send("SYNC")             # -> w (loop2, 2 s) at phase 0.35: local time 0.7, then rate 1
    f = c.update(DT)
    assert tx(f)[0] == pytest.approx(40 + 0.7 + DT, abs=1e-9)


# -- fades ---------------------------------------------------------------------------------

def test_fade_blends_source_and_target_and_state_reports_target():
    c = load("fades").instantiate(1)
    c.send("GO")               # a (loop1) -> b (loop2), 0.5 s linear
    frames = run(c, 0.25)
    assert c.state("main")[0] == "b"
    t = frames[-1].time
    w = t / 0.5
    assert tx(frames[-1])[0] == pytest.approx((1 - w) * (30 + t) + w * (40 + t), abs=1e-9)
    frames = run(c, 0.3)
    assert tx(frames[-1])[0] == pytest.approx(40 + frames[-1].time, abs=1e-9)


def test_smoothstep_fade_curve():
    c = load("fades").instantiate(1)
    c.send("SMOOTH")
    f = run(c, 0.125)[-1]
    u = f.time / 0.5
    w = u * u * (3 - 2 * u)
    assert tx(f)[0] == pytest.approx((1 - w) * (30 + f.time) + w * (40 + f.time), abs=1e-9)


def test_interrupting_a_fade_starts_from_the_frozen_last_pose():
    c = load("fades").instantiate(1)
    c.send("GO")
    frames = run(c, 0.25)
    snapshot = tx(frames[-1])[0]            # the pose shown last, frozen from here
    c.send("GO")                            # b -> c (ramp2) with a 0.5 s fade, mid-fade
    frames = run(c, 0.25)
    f = frames[-1]
    w = 0.25 / 0.5
    assert tx(f)[0] == pytest.approx((1 - w) * snapshot + w * (10 + 0.25), abs=1e-9)
    assert c.state("main")[0] == "c"


def test_outgoing_side_keeps_playing_its_end_reaches_the_host_only():
    c = load("fades").instantiate(1)
    c.send("QUICK")                         # a -> e (odd37, end: event), no fade
    run(c, 0.1)
    c.send("GO")                            # e -> a with a 1 s fade: e plays on as source
    frames = run(c, 0.5)
    ends = [(f.events.of("END").time) for f in frames if len(f.events.of("END"))]
    assert len(ends) == 1 and ends[0][0] == pytest.approx(0.37, abs=1e-9)
    assert c.state("main")[0] == "a"
    assert [t for _, _, t, _, _ in transitions(c)] == ["e", "a"]   # no e -> c


def test_play_forces_a_state_with_a_fade():
    c = load("fades").instantiate(3)
    c.play("main", "c", fade=0.5, where=[1])
    np.testing.assert_array_equal(c.state("main"), ["a", "c", "a"])
    f = run(c, 0.25)[-1]
    w = 0.5
    assert tx(f)[1] == pytest.approx((1 - w) * (30 + 0.25) + w * (10 + 0.25), abs=1e-9)
    assert c.trace().records()[0]["cause"] == "play()"


def test_play_starts_the_entered_states_time_at_zero():
    """The forced state's time starts at 0, as after any transition, in the machine and
    in the nested machine it enters (review R6 A0: `play` between updates left the old
    state's time in place, so a `time_in_state > …` way out fired at once)."""
    c = load("nested").instantiate(2)
    run(c, 0.5)
    c.play("main", "air", where=[1])
    assert c.time_in_state("main")[1] == 0.0 and c.time_in_state("main/air")[1] == 0.0
    assert c.time_in_state("main")[0] == pytest.approx(0.5, abs=1e-9)
    c.update(DT)
    np.testing.assert_allclose(c.time_in_state("main"), [0.5 + DT, DT], atol=1e-12)
    assert c.time_in_state("main/air")[1] == pytest.approx(DT, abs=1e-12)
    assert c.state("main")[1] == "air/up"


@pytest.mark.parametrize("fade, curve, says", [(-1.0, "linear", ">= 0"), (float("nan"), "linear", "finite"),
                                              ("soon", "linear", "number"), (0.2, "cubic", "linear, smoothstep")])
def test_play_refuses_a_bad_fade_or_curve(fade, curve, says):
    """A negative or NaN fade and an unknown curve are errors, as bad values in `set` are
    (review R6 C1: they acted as 0 and as linear), and nothing is switched."""
    c = load("fades").instantiate(2)
    with pytest.raises(ValueError, match=says):
        c.play("main", "c", fade=fade, curve=curve)
    np.testing.assert_array_equal(c.state("main"), ["a", "a"])
    assert len(c.trace().records()) == 0


# -- nesting ----------------------------------------------------------------------------

def test_nested_end_is_consumed_inside_and_state_paths():
    c = load("nested").instantiate(1)
    c.send("JUMP")
    c.update(DT)
    assert c.state("main")[0] == "air/up" and c.state("main/air")[0] == "up"
    run(c, 0.5)
    assert c.state("main")[0] == "air/high"          # up's END went to air, not to top


def test_unhandled_event_bubbles_to_the_parent():
    c = load("nested").instantiate(1)
    c.send("JUMP")
    c.update(DT)
    c.send("PING")                                   # air/up has no PING: top takes it
    c.update(DT)
    assert c.state("main")[0] == "done"


def test_inner_machine_consumes_first_and_final_sends_end():
    c = load("nested").instantiate(1)
    c.send("JUMP")
    run(c, 0.5)
    c.send("PING")                                   # air/high -PING-> fin (final) => END
    c.update(DT)
    assert c.state("main")[0] == "ground"
    tr = transitions(c)
    assert tr[-2][:3] == ("main/air", "high", "fin") and tr[-1][:3] == ("main", "air", "ground")
    assert tr[-2][3] == tr[-1][3]


def test_global_transitions_at_each_level():
    c = load("nested").instantiate(2)
    c.send("JUMP")
    c.update(DT)
    c.send("ZAP", where=[0])                         # nested level: air/* -> fin -> END
    c.send("HIT", where=[1])                         # top level: * -> ground
    c.update(DT)
    np.testing.assert_array_equal(c.state("main"), ["ground", "ground"])
    assert [r["machine"] for r in c.trace().for_instance(0).records()][-2:] == ["main/air", "main"]
    assert [r["machine"] for r in c.trace().for_instance(1).records()][-1:] == ["main"]
    c.send("ZAP")                                    # in ground nobody handles ZAP
    c.update(DT)
    np.testing.assert_array_equal(c.state("main"), ["ground", "ground"])


def test_history_reenters_the_last_child_with_players_restarted():
    c = load("nested").instantiate(2)
    c.send("JUMP_H")
    c.update(DT)
    c.send("NEXT")
    c.update(DT)
    assert c.state("main")[0] == "air_h/q"
    run(c, 0.5)
    c.send("LEAVE")
    c.update(DT)
    c.send("JUMP_H")
    f = c.update(DT)
    assert c.state("main")[0] == "air_h/q"
    assert tx(f)[0] == pytest.approx(40 + DT, abs=1e-9)
    # without history the nested machine starts over
    c.send("HIT")
    c.update(DT)
    c.send("JUMP")
    c.update(DT)
    assert c.state("main")[0] == "air/up"


# -- actions, limits, batches ----------------------------------------------------------

def test_on_enter_and_on_exit_actions_run_when_the_transition_fires():
    c = load("actions").instantiate(2)
    c.send("GO", where=[0])
    f = c.update(DT)
    # s0 -GO-> s1: on_exit count+1, on_enter landing, PING (taken at once: -> s2), launch
    np.testing.assert_array_equal(c.state("main"), ["s2", "s0"])
    np.testing.assert_array_equal(c.get("count"), [1, 0])
    np.testing.assert_array_equal(c.get("landing"), [True, False])
    np.testing.assert_array_equal(c.get("speed"), [2.5, 0.0])
    assert "PING" in list(f.events.for_instance(0).names)
    heights = [fr.mover[0, 1, 3] for fr in run(c, 0.3)]
    assert max(heights) > 0.3 and f.mover[1, 1, 3] == 0.0
    run(c, 0.3)                                      # time_in_state > 0.5 -> s0
    assert c.state("main")[0] == "s0"


def test_at_most_eight_transitions_per_machine_per_update():
    c = load("spin").instantiate(1)
    c.set("on", True)
    c.update(DT)
    tr = c.trace()
    fired = int(np.sum(tr.cause != CAUSE_DEFERRED))
    assert fired == 8 and int(np.sum(tr.cause == CAUSE_DEFERRED)) >= 1
    c.update(DT)
    assert int(np.sum(c.trace().cause != CAUSE_DEFERRED)) == 16


def test_a_thousand_instances_follow_their_own_events():
    g = load("priority")
    n = 1000
    rng = np.random.default_rng(11)
    c = g.instantiate(n)
    flag = rng.random(n) < 0.5
    c.set("flag", flag)
    m1, m2, m3 = (rng.random(n) < 0.3 for _ in range(3))
    c.send("E1", where=m1)
    c.send("E2", where=m2)
    c.send("E3", where=m3)
    c.update(DT)
    expect = []
    for i in range(n):
        s = "s0"
        for sent, ev in ((m1[i], "E1"), (m2[i], "E2"), (m3[i], "E3")):
            if not sent:
                continue
            if s == "s0":
                s = {"E1": "x", "E2": "x", "E3": "x" if flag[i] else "y"}[ev]
            elif ev == "E1":
                s = "z"
        expect.append(s)
    np.testing.assert_array_equal(c.state("main"), expect)


def test_trace_and_explain_say_why():
    c = load("chain").instantiate(1)
    run(c, 0.2)
    rows = c.explain("idle")
    assert rows[0]["event"] == "GO" and rows[0]["event_arrivals"] == 0 and rows[0]["current"]
    assert len(rows) == 1                  # the global BACK leads to idle: not a way out of it
    rows = c.explain("main/a")
    assert [r["event"] for r in rows] == ["END", "BACK"] and rows[1]["scope"].startswith("global")
    assert not rows[0]["current"]
    c.send("GO")
    c.update(DT)
    assert c.explain("idle")[0]["event_arrivals"] == 1
    assert c.trace().records()[0]["cause"] == "event GO"
    from graphrt.runtime.trace import format_explain
    text = format_explain(c.explain("a"))
    assert "END" in text and "local" in text
