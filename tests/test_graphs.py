"""The project's own assets and example graphs (graphs/): they regenerate identically,
look like a person, validate, and behave as the lecture's examples say."""
from __future__ import annotations

import importlib.util
import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import graphrt
from graphrt.pose import Pose

PROJECT = Path(__file__).resolve().parent.parent
GRAPHS = PROJECT / "graphs"
RIG_FILE = GRAPHS / "rigs" / "humanoid.skel"
GRAPH_FILES = sorted(GRAPHS.glob("*.yaml"))
MODELINE = "# yaml-language-server: $schema=../schemas/graph.schema.json"


def _load_tool():
    spec = importlib.util.spec_from_file_location("make_assets", PROJECT / "tools" / "make_assets.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["make_assets"] = module          # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def tool():
    return _load_tool()


@pytest.fixture(scope="module")
def rig():
    return graphrt.load_rig(RIG_FILE)


def clip(name: str, rig):
    return graphrt.load_clip(GRAPHS / "clips" / f"{name}.anim", rig=rig)


# -- assets -------------------------------------------------------------------------------------------

def test_assets_regenerate_identically(tool, tmp_path):
    written = tool.write_assets(tmp_path)
    committed = sorted(p.relative_to(GRAPHS) for p in [RIG_FILE, *(GRAPHS / "clips").glob("*.anim")])
    fresh = sorted(p.relative_to(tmp_path) for p in written)
    assert fresh == committed, "graphs/ holds other assets than tools/make_assets.py writes"
    for rel in fresh:
        new, old = (tmp_path / rel).read_text(), (GRAPHS / rel).read_text()
        if new == old:
            continue
        # identical but for the last printed digit (another CPU's libm rounding)?
        a, b = new.split(), old.split()
        assert len(a) == len(b), f"{rel} differs from what tools/make_assets.py writes: run it and commit the result"
        for x, y in zip(a, b):
            if x != y:
                assert float(x) == pytest.approx(float(y), abs=1.5e-6), \
                    f"{rel}: {x} != {y}; run tools/make_assets.py and commit the result"


def test_rig_is_a_mirrorable_humanoid_with_limits(rig):
    names = rig.joint_names
    assert len(names) >= 20
    for base in ("clavicle", "shoulder", "elbow", "wrist", "hip", "knee", "ankle", "toe"):
        assert f"{base}_l" in names and f"{base}_r" in names
    for centre in ("root", "spine", "chest", "neck", "head"):
        assert centre in names
    assert rig.num_floats == 3 + 3 * len(names)
    f = {c.name: c for c in rig.floats}
    assert (f["knee_l.rx"].min, f["knee_l.rx"].max) == (0.0, 2.5)           # knees bend one way
    assert (f["elbow_r.rx"].min, f["elbow_r.rx"].max) == (-2.6, 0.0)
    assert f["knee_l.ry"].min == f["knee_l.ry"].max == 0.0                  # a hinge
    # mirror partners: left and right swap, y/z rotations flip sign (symmetric frames)
    assert f["hip_l.rx"].mirror == rig.float_index("hip_r.rx") and f["hip_l.rx"].mirror_sign == 1.0
    assert f["hip_l.rz"].mirror == rig.float_index("hip_r.rz") and f["hip_l.rz"].mirror_sign == -1.0
    # rest pose: pelvis at 0.95 m, head near 1.7 m, soles on the ground, left side at +x
    pos = rig.joint_positions(rig.rest_pose())[0]
    at = {n: pos[i] for i, n in enumerate(names)}
    assert at["root"][1] == pytest.approx(0.95)
    assert 1.45 < at["head"][1] < 1.6
    assert at["toe_l"][1] == pytest.approx(0.02, abs=1e-6) and at["ankle_l"][1] == pytest.approx(0.08)
    assert at["hip_l"][0] > 0 > at["hip_r"][0]


def test_clips_have_the_cse169_layout(rig):
    text = (GRAPHS / "clips" / "walk.anim").read_text()
    assert re.search(r"numchannels (\d+)", text).group(1) == str(3 + 3 * len(rig.joints))
    keywords = set(re.findall(r"\b(smooth|flat|linear)\b", " ".join((GRAPHS / "clips").joinpath(n).read_text()
                                                                   for n in ("walk_travel.anim", "jump.anim"))))
    assert keywords == {"smooth", "flat", "linear"}
    assert "cycle_offset" in (GRAPHS / "clips" / "walk_travel.anim").read_text()


def _world(rig, pose: Pose) -> dict[str, np.ndarray]:
    pos = rig.joint_positions(pose)
    return {n: pos[:, i] for i, n in enumerate(rig.joint_names)}


@pytest.mark.parametrize("name,duration,speed", [("walk", 1.05, 1.4), ("run", 0.7, 3.5)])
def test_gaits_loop_and_plant_their_feet(rig, name, duration, speed):
    c = clip(name, rig)
    assert c.duration == pytest.approx(duration)
    times = np.linspace(0.0, duration, 211)
    p0, p1 = c.evaluate(np.array([0.0, duration])).floats
    assert np.allclose(p0, p1, atol=1e-9)                                   # a seamless loop
    # the travelling version moves the root by speed × duration per cycle, forever
    travel = clip(f"{name}_travel", rig)
    tz = travel.evaluate(np.array([0.0, duration, 3 * duration + 0.2])).floats[:, 2]
    assert tz[1] - tz[0] == pytest.approx(speed * duration, abs=1e-6)
    assert tz[2] - tz[0] == pytest.approx(3 * speed * duration + speed * 0.2, abs=0.05)
    # in the world (travelling root), the lowest toe of a planted foot stays put
    world = _world(rig, travel.evaluate(times))
    for side in "lr":
        toe = world[f"toe_{side}"]
        down = toe[:, 1] < 0.03                                              # on the ground
        assert down.mean() > (0.45 if name == "walk" else 0.2)
        z = toe[down, 2]
        steps = np.abs(np.diff(z))[np.diff(np.flatnonzero(down)) == 1]
        assert np.percentile(steps, 90) < 0.01, "a planted toe slides"
    # nothing goes below the ground, and the legs never over-stretch (IK reach)
    lowest = min(world[f"toe_{s}"][:, 1].min() for s in "lr")
    assert lowest > -1e-3
    assert (c.evaluate(times).floats[:, rig.float_index("knee_l.rx")] > 0.02).all()


def test_walk_and_run_are_phase_matched_by_their_sync_offsets(rig):
    """Left heel strike (the left ankle furthest forward) at the clips' sync offsets."""
    for name, duration, offset in (("walk", 1.05, 0.0), ("run", 0.7, 0.1)):
        times = np.linspace(0.0, duration, 421)[:-1]
        world = _world(rig, clip(name, rig).evaluate(times))
        forward = world["ankle_l"][:, 2] - world["root"][:, 2]
        strike = times[np.argmax(forward)]
        assert abs((strike - offset + duration / 2) % duration - duration / 2) < 0.06


def test_aim_poses_look_where_they_are_named(rig, tool):
    for yaw in (-135, -45, 0, 90, 135):
        for pitch in (-45, 0, 45):
            c = clip(tool.aim_label(yaw, pitch), rig)
            m = rig.forward_kinematics(c.evaluate(np.array([0.0])))[0]
            head = m[rig.joint_index("head"), :3, :3] @ np.array([0.0, 0.0, 1.0])
            assert math.degrees(math.atan2(head[0], head[2])) == pytest.approx(yaw, abs=4)
            assert math.degrees(math.atan2(head[1], math.hypot(head[0], head[2]))) == pytest.approx(pitch, abs=5)
            # the hands point along the aim too
            hand = m[rig.joint_index("wrist_r"), :3, 3] - m[rig.joint_index("shoulder_r"), :3, 3]
            hand_l = m[rig.joint_index("wrist_l"), :3, 3] - m[rig.joint_index("shoulder_l"), :3, 3]
            aim = hand + hand_l
            assert math.degrees(math.atan2(aim[0], aim[2])) == pytest.approx(yaw, abs=0.5)
            assert math.degrees(math.atan2(aim[1], math.hypot(aim[0], aim[2]))) == pytest.approx(pitch, abs=0.5)


def test_every_clip_respects_the_rig_limits_except_the_fall(rig):
    lo, hi = rig.float_limits
    for path in sorted((GRAPHS / "clips").glob("*.anim")):
        if path.stem == "dead":
            continue
        c = graphrt.load_clip(path, rig=rig)
        f = c.evaluate(np.linspace(c.start, c.end, 60)).floats
        assert (f >= lo - 2e-3).all() and (f <= hi + 2e-3).all(), path.stem


def test_jump_clips_chain_without_a_pop(rig):
    """Each clip of the complex jump starts in the pose the previous one ends in."""
    chain = [("stand2crouch", "crouch"), ("crouch", "takeoff"), ("takeoff", "float"), ("land", "stand")]
    for a, b in chain:
        ca, cb = clip(a, rig), clip(b, rig)
        end = ca.evaluate(np.array([ca.start if a == "crouch" else ca.end])).floats[0]
        start = cb.evaluate(np.array([cb.start])).floats[0]
        assert np.abs(end - start).max() < 0.03, f"{a} → {b}"


# -- the documents -----------------------------------------------------------------------------------

def test_every_graph_has_the_modeline_and_validates():
    from graphrt.compile.validate import validate_file
    assert len(GRAPH_FILES) >= 13
    for path in GRAPH_FILES:
        assert path.read_text().splitlines()[0] == MODELINE, path.name
        result = validate_file(path)
        assert [d.format() for d in result.diagnostics] == [], path.name


def test_every_graph_validates_against_the_json_schema():
    import jsonschema
    from graphrt.document.reader import read_document
    schema = json.loads((PROJECT / "schemas" / "graph.schema.json").read_text())
    validator = jsonschema.validators.validator_for(schema)(schema)
    for path in GRAPH_FILES:
        data = read_document(path).data        # YAML 1.2 core: `on:` is a key, not true
        errors = [e.message for e in validator.iter_errors(data)]
        assert errors == [], path.name


@pytest.mark.parametrize("name", ["simple_jump", "complex_jump"])
def test_text_forms_are_the_yaml_machines(name):
    from graphrt.document.reader import read_document
    from graphrt.document.textform import parse_text_machine
    text = parse_text_machine((GRAPHS / f"{name}.txt").read_text(), file=f"{name}.txt")
    doc = read_document(GRAPHS / f"{name}.yaml").raise_for_errors()
    (machine,) = doc.machines.values()
    assert machine.initial == text.initial
    assert list(machine.states) == [s.name for s in text.states]
    yaml_pairs = [(t.from_, t.on, t.to) for t in machine.transitions]
    text_pairs = [(s.name, t.event, t.target) for s in text.states for t in s.transitions]
    assert yaml_pairs == text_pairs
    for s in text.states:   # states left by END send it: their players end with an event
        assert (machine.states[s.name].end == "event") == s.left_by_end


def test_the_bvh_graph_validates_with_the_shared_root(tmp_path):
    from conftest import SHARED_DATA
    from shared_documents import shared_document
    from graphrt.compile.validate import validate_file
    path = shared_document("bvh_walk.yaml", tmp_path)
    result = validate_file(path, roots=[SHARED_DATA])
    assert result.errors == []
    outside = validate_file(path)                      # without the root: refused, not read
    assert {d.code for d in outside.errors} == {"path-outside-roots"}


# -- behaviour (the runtime) ----------------------------------------------------------------------------

def _runtime_available() -> bool:
    try:
        import graphrt.runtime.instances  # noqa: F401
    except ImportError:
        return False
    return True


needs_runtime = pytest.mark.skipif(not _runtime_available(), reason="graphrt.runtime.instances is not built yet")
DT = 1.0 / 60.0


def run(graph_file, frames: int, *, sets=None, events=(), count: int = 1, dt: float = DT, roots=()):
    """Frames of a run (list), with `events` [(time, name)] sent before the first update
    that starts at or after the time."""
    graph = graphrt.load(graph_file, roots=roots) if not hasattr(graph_file, "instantiate") else graph_file
    crowd = graph.instantiate(count)
    for k, v in (sets or {}).items():
        crowd.set(k, v)
    pending = sorted(events)
    out = []
    for i in range(frames):
        while pending and pending[0][0] - 1e-9 <= i * dt:
            crowd.send(pending.pop(0)[1])
        out.append(crowd.update(dt))
    return graph, crowd, out


def states_visited(graph_file, frames: int, events, machine: str = "main", dt: float = DT, sets=None):
    graph = graphrt.load(graph_file)
    crowd = graph.instantiate(1)
    for k, v in (sets or {}).items():
        crowd.set(k, v)
    pending = sorted(events)
    seq: list[tuple[float, str]] = [(0.0, str(crowd.state(machine)[0]))]
    for i in range(frames):
        while pending and pending[0][0] - 1e-9 <= i * dt:
            crowd.send(pending.pop(0)[1])
        crowd.update(dt)
        s = str(crowd.state(machine)[0])
        if s != seq[-1][1]:
            seq.append(((i + 1) * dt, s))
    return seq


@needs_runtime
def test_stand_walk_dissolve_ends_are_the_clips(rig):
    times = (np.arange(30) + 1) * DT
    for blend, name in ((0.0, "stand"), (1.0, "walk")):
        _g, _c, frames = run(GRAPHS / "stand_walk.yaml", 30, sets={"blend": blend})
        got = np.stack([f.pose.floats[0] for f in frames])
        want = clip(name, rig).evaluate(times).floats
        np.testing.assert_allclose(got, want, atol=1e-9)
    _g, _c, frames = run(GRAPHS / "stand_walk.yaml", 30, sets={"blend": 0.25})
    want = 0.75 * clip("stand", rig).evaluate(times).floats + 0.25 * clip("walk", rig).evaluate(times).floats
    np.testing.assert_allclose(np.stack([f.pose.floats[0] for f in frames]), want, atol=1e-9)


@needs_runtime
def test_walk_run_sync_locks_the_feet_together(rig):
    # at full run the output is the run clip started at its sync offset
    _g, _c, frames = run(GRAPHS / "walk_run.yaml", 40, sets={"speed": 3.5})
    times = (np.arange(40) + 1) * DT
    np.testing.assert_allclose(np.stack([f.pose.floats[0] for f in frames]),
                               clip("run", rig).evaluate(0.1 + times).floats, atol=1e-7)
    # in between, both players send left_foot_down in the same update, every cycle
    _g, _c, frames = run(GRAPHS / "walk_run.yaml", 400, sets={"speed": 2.3})
    counts = [int(np.sum(f.events.of("left_foot_down").instance == 0)) for f in frames]
    hits = [i for i, c in enumerate(counts) if c]
    assert len(hits) >= 4
    assert all(counts[i] == 2 for i in hits), counts
    # the cycle lasts lerp between the durations: f = 0.428…, walk rate lerp(f, 1, 1.5)
    f = (2.3 - 1.4) / 2.1
    period = 1.05 / (1 + f * 0.5)
    assert np.diff(hits).mean() * DT == pytest.approx(period, abs=DT)


@needs_runtime
@pytest.mark.parametrize("turn", [-1.0, -0.35, 0.0, 0.5, 1.0])
def test_body_turn_variants_give_the_same_pose(turn):
    _g, _c, a = run(GRAPHS / "body_turn.yaml", 50, sets={"turn": turn})
    _g, _c, b = run(GRAPHS / "body_turn_add_scale.yaml", 50, sets={"turn": turn})
    for fa, fb in zip(a, b):
        np.testing.assert_allclose(fa.pose.floats, fb.pose.floats, atol=1e-9, rtol=0)


@needs_runtime
def test_body_turn_leans_into_the_turn(rig):
    _g, _c, left = run(GRAPHS / "body_turn.yaml", 10, sets={"turn": 1.0})
    times = (np.arange(10) + 1) * DT
    np.testing.assert_allclose(np.stack([f.pose.floats[0] for f in left]),
                               clip("turn_left", rig).evaluate(times).floats, atol=1e-9)
    rz = rig.float_index("root.rz")
    _g, _c, right = run(GRAPHS / "body_turn.yaml", 10, sets={"turn": -0.5})
    assert left[-1].pose.floats[0, rz] < 0 < right[-1].pose.floats[0, rz]


@needs_runtime
@pytest.mark.parametrize("yaw,pitch", [(-135, -45), (-45, 0), (0, 0), (90, 45), (135, 0)])
def test_aim_blendspace_at_a_grid_point_is_that_pose(rig, tool, yaw, pitch):
    _g, _c, frames = run(GRAPHS / "aim_blendspace.yaml", 2, sets={"aim_yaw": yaw, "aim_pitch": pitch})
    want = clip(tool.aim_label(yaw, pitch), rig).evaluate(np.array([0.0])).floats[0]
    np.testing.assert_allclose(frames[-1].pose.floats[0], want, atol=1e-9)


@needs_runtime
def test_aim_blendspace_between_points_is_bilinear(rig, tool):
    _g, _c, frames = run(GRAPHS / "aim_blendspace.yaml", 1, sets={"aim_yaw": 60.0, "aim_pitch": -15.0})
    p = {k: clip(tool.aim_label(*k), rig).evaluate(np.array([0.0])).floats[0]
         for k in ((45, -45), (90, -45), (45, 0), (90, 0))}
    s, t = 15 / 45, 30 / 45
    want = (1 - s) * (1 - t) * p[45, -45] + s * (1 - t) * p[90, -45] + (1 - s) * t * p[45, 0] + s * t * p[90, 0]
    np.testing.assert_allclose(frames[-1].pose.floats[0], want, atol=1e-9)


@needs_runtime
def test_aim_bilinear_corners_are_the_corner_poses(rig):
    for yaw, pitch, name in ((-45, -45, "aim_r45_d45"), (45, 45, "aim_l45_u45"), (45, -45, "aim_l45_d45")):
        _g, _c, frames = run(GRAPHS / "aim_bilinear.yaml", 1, sets={"aim_yaw": yaw, "aim_pitch": pitch})
        np.testing.assert_allclose(frames[0].pose.floats[0], clip(name, rig).evaluate(np.array([0.0])).floats[0],
                                   atol=1e-9)


@needs_runtime
def test_combine_takes_the_upper_body_from_the_aim(rig):
    _g, _c, frames = run(GRAPHS / "upper_lower.yaml", 20, sets={"aim_yaw": 45.0, "aim_pitch": 45.0})
    got = frames[-1].pose.floats[0]
    walk = clip("walk", rig).evaluate(np.array([20 * DT])).floats[0]
    aim = clip("aim_l45_u45", rig).evaluate(np.array([0.0])).floats[0]
    upper = rig.resolve_mask(["spine/**"]).float_selected
    assert upper[rig.float_index("shoulder_l.rx")] and not upper[rig.float_index("hip_l.rx")]
    np.testing.assert_allclose(got[upper], aim[upper], atol=1e-9)
    np.testing.assert_allclose(got[~upper], walk[~upper], atol=1e-9)
    _g, _c, frames = run(GRAPHS / "upper_lower.yaml", 20, sets={"aim_weight": 0.0})
    np.testing.assert_allclose(frames[-1].pose.floats[0], walk, atol=1e-9)


@needs_runtime
def test_mirror_swaps_left_and_right(rig):
    _g, _c, frames = run(GRAPHS / "mirror.yaml", 12, sets={"side": 1.0})
    hit = clip("hit", rig).evaluate(np.array([12 * DT]))
    got = frames[-1].pose.floats[0]
    h = hit.floats[0]
    i = rig.float_index
    assert got[i("shoulder_l.rx")] == pytest.approx(h[i("shoulder_r.rx")], abs=1e-9)
    assert got[i("elbow_r.rx")] == pytest.approx(h[i("elbow_l.rx")], abs=1e-9)
    assert got[i("chest.ry")] == pytest.approx(-h[i("chest.ry")], abs=1e-9)
    assert got[i("chest.rx")] == pytest.approx(h[i("chest.rx")], abs=1e-9)
    assert got[i("root.tx")] == pytest.approx(-h[i("root.tx")], abs=1e-9)
    np.testing.assert_allclose(got, rig.mirror(hit).floats[0], atol=1e-9)


@needs_runtime
def test_clamp_keeps_additive_layers_inside_the_limits(rig, tmp_path):
    lo, hi = rig.float_limits
    _g, _c, frames = run(GRAPHS / "clamp.yaml", 60, sets={"depth": 2.0, "lean": 1.5})
    got = np.stack([f.pose.floats[0] for f in frames])
    assert (got >= lo - 1e-12).all() and (got <= hi + 1e-12).all()
    # the same layers without the clamp go past the knee limit
    text = (GRAPHS / "clamp.yaml").read_text().replace("output: limited", "output: layered")
    text = text.replace("rigs/", f"{GRAPHS.as_posix()}/rigs/").replace("clips/", f"{GRAPHS.as_posix()}/clips/")
    unclamped = tmp_path / "unclamped.yaml"
    unclamped.write_text(text)
    _g, _c, raw = run(unclamped, 60, sets={"depth": 2.0, "lean": 1.5}, roots=[GRAPHS])
    raw_f = np.stack([f.pose.floats[0] for f in raw])
    knee = rig.float_index("knee_l.rx")
    assert raw_f[:, knee].max() > hi[knee] + 0.05
    np.testing.assert_allclose(got, np.clip(raw_f, lo, hi), atol=1e-12)


@needs_runtime
def test_locomotion_mover_moves_v_times_t():
    frames_n = 180
    _g, _c, frames = run(GRAPHS / "locomotion.yaml", frames_n, sets={"speed": 1.4})
    z = frames[-1].mover[0, 2, 3]
    t = frames_n * DT
    a = 4.0                                    # the document's acceleration limit
    expected = 1.4 * t - 1.4 ** 2 / (2 * a)    # ramp up at a, then cruise at the walk's velocity
    assert z == pytest.approx(expected, abs=1.4 * DT * 1.5)
    speed = (frames[-1].mover[0, 2, 3] - frames[-2].mover[0, 2, 3]) / DT
    assert speed == pytest.approx(1.4, abs=1e-6)
    # turning: the heading turns at turn_rate (+ turns left, +z towards +x)
    _g, _c, frames = run(GRAPHS / "locomotion.yaml", 120, sets={"speed": 1.4, "turn_rate": 0.5})
    m = frames[-1].mover[0]
    heading = math.atan2(m[0, 2], m[2, 2])
    assert heading == pytest.approx(0.5 * 120 * DT, abs=0.02)


@needs_runtime
def test_simple_jump_visits_stand_jump_stand():
    seq = states_visited(GRAPHS / "simple_jump.yaml", 150, [(0.5, "JUMP_PRESS")])
    assert [s for _t, s in seq] == ["stand", "jump", "stand"]
    assert seq[1][0] == pytest.approx(0.5 + DT, abs=1e-9)
    assert seq[2][0] == pytest.approx(0.5 + 1.4, abs=DT + 1e-9)      # the jump clip's length


@needs_runtime
def test_complex_jump_held_press_takes_off_from_the_crouch():
    seq = states_visited(GRAPHS / "complex_jump.yaml", 240, [(0.2, "JUMP_PRESS"), (0.9, "JUMP_RELEASE")])
    assert [s for _t, s in seq] == ["stand", "stand2crouch", "crouch", "takeoff", "float", "land", "stand"]
    t = dict((s, t) for t, s in seq)
    assert t["crouch"] == pytest.approx(0.2 + 0.4, abs=DT + 1e-9)      # stand2crouch's length
    assert t["takeoff"] == pytest.approx(0.9 + DT, abs=1e-9)
    # the launch (3.6 m/s) falls back below 0.3 m after (v + sqrt(v² − 2·g·0.3)) / g
    g, v = 9.81, 3.6
    fall = (v + math.sqrt(v * v - 2 * g * 0.3)) / g
    assert t["land"] - t["takeoff"] == pytest.approx(fall, abs=2 * DT + 1e-6)


@needs_runtime
def test_complex_jump_quick_tap_hops():
    seq = states_visited(GRAPHS / "complex_jump.yaml", 200, [(0.2, "JUMP_PRESS"), (0.3, "JUMP_RELEASE")])
    assert [s for _t, s in seq] == ["stand", "stand2crouch", "hop", "float", "land", "stand"]


@needs_runtime
def test_complex_jump_is_frame_rate_independent():
    """Same event script at 30, 60 and 240 fps: the same transitions, at the same times
    (the trace's exact times) to within one frame of the coarser rate."""
    script = [(0.2, "JUMP_PRESS"), (0.9, "JUMP_RELEASE")]
    graph = graphrt.load(GRAPHS / "complex_jump.yaml")
    runs = {}
    for fps in (30, 60, 240):
        _g, crowd, _f = run(graph, int(2.6 * fps), events=script, dt=1.0 / fps)
        runs[fps] = [(r["time"], r["from"], r["to"]) for r in crowd.trace().records()]
    steps = {fps: [(a, b) for _t, a, b in rows] for fps, rows in runs.items()}
    assert steps[30] == steps[60] == steps[240]
    assert steps[30][-1] == ("land", "stand")
    for fps in (30, 60):
        for (t, _a, _b), (t240, _c, _d) in zip(runs[fps], runs[240]):
            assert abs(t - t240) <= 1 / fps + 1e-9


@needs_runtime
def test_character_nested_air_machine_and_global_hit():
    events = [(0.5, "JUMP_PRESS"), (0.75, "HIT"), (2.0, "JUMP_PRESS"), (4.5, "DIE")]
    seq = states_visited(GRAPHS / "character.yaml", 360, events, sets={"speed": 1.4})
    names = [s for _t, s in seq]
    assert names[:4] == ["ground", "air/takeoff", "air/float", "hit"]          # HIT bubbles out of air
    assert "air/land" in names and names[-1] == "dead"
    i = names.index("air/land", 4)
    assert names[i + 1] == "ground"
    # the air machine's final state made the air state send END, in the same update
    graph, crowd, frames = run(GRAPHS / "character.yaml", 360, events=events, sets={"speed": 1.4})
    steps = [(r["machine"], r["from"], r["to"]) for r in crowd.trace().records()]
    landed = steps.index(("main/air", "land", "landed"))
    assert steps[landed + 1] == ("main", "air", "ground")
    # dead is final, and stops the mover
    assert float(crowd.get("speed")[0]) == 0.0
    assert frames[-1].mover[0, 2, 3] == pytest.approx(frames[-30].mover[0, 2, 3], abs=1e-9)


@needs_runtime
def test_character_instances_are_independent():
    graph = graphrt.load(GRAPHS / "character.yaml")
    crowd = graph.instantiate(4)
    crowd.set("speed", np.array([0.0, 1.4, 2.5, 3.5]))
    for i in range(10):
        if i == 2:
            crowd.send("JUMP_PRESS", where=np.array([False, True, False, True]))
        crowd.update(DT)
    states = [str(s) for s in crowd.state("main")]
    assert states[0] == states[2] == "ground"
    assert states[1].startswith("air/") and states[3].startswith("air/")


@needs_runtime
def test_bvh_walk_root_motion_follows_the_capture(tmp_path):
    from conftest import SHARED_DATA, shared_file
    from shared_documents import shared_document
    bvh = shared_file("bvh/cmu_12_01_walk.bvh")
    raw = graphrt.load_clip(bvh, scale=0.056444)
    start, end = raw.evaluate(np.array([raw.start, raw.end])).floats[:, :3]
    graph = graphrt.load(shared_document("bvh_walk.yaml", tmp_path), roots=[SHARED_DATA])
    crowd = graph.instantiate(1)
    dt = 1.0 / 120.0
    frames = int(round(raw.duration / dt))
    for _ in range(frames):
        frame = crowd.update(dt)
    moved = frame.mover[0, [0, 2], 3]
    travelled = (end - start)[[0, 2]]
    assert np.linalg.norm(travelled) > 2.0                  # a real walk, metres
    assert np.linalg.norm(moved - travelled) < 0.05
    # and the clip itself plays on a treadmill: the root stays near the origin
    root = frame.pose.floats[0, :3]
    assert np.hypot(root[0], root[2]) < 0.3
