"""Root-motion extraction and per-update deltas: the world path is kept."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import graphrt
from graphrt.clip import Clip, Extrapolation, FloatTrack, Interpolation
from graphrt.pose import Pose
from graphrt.runtime import mover, players
from graphrt.runtime.rootmotion import (RootMotion, compose, extract_root_motion, heading, initial_frame,
                                        invert, mover_delta, power)

CMU_SCALE = 0.056444        # CMU BVH units (inches / 0.45) to metres
PROPS = settings(max_examples=40, deadline=None)


def frames6(seed: int, n: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    f = rng.uniform(-2, 2, size=(n, 6))
    f[:, 4] = rng.uniform(-4, 4, size=n)
    return f


@PROPS
@given(st.integers(0, 2**32 - 1))
def test_frame_algebra(seed):
    a, b, c = frames6(seed, 3)
    np.testing.assert_allclose(compose(compose(a, b), c), compose(a, compose(b, c)), atol=1e-12)
    np.testing.assert_allclose(compose(invert(a), a), np.zeros(6), atol=1e-12)
    n = np.array([-3, -1, 0, 1, 2, 5])
    p = power(a, n)
    for k, nk in enumerate(n):
        ref = np.zeros(6)
        step = a if nk >= 0 else invert(a)
        for _ in range(abs(nk)):
            ref = compose(ref, step)
        np.testing.assert_allclose(p[k], ref, atol=1e-10)


def replay(clip: Clip, extracted: Clip, rig, seconds: float, fps: int = 60, unrolled: bool = False):
    """Mover ∘ in-place root against the source, joint by joint, over `seconds`."""
    rm = RootMotion.build(extracted)
    x0, z0, psi0 = initial_frame(extracted)
    cfg = mover.MoverConfig(gravity=0.0)
    ms = mover.MoverState.initial(1, cfg, position=[x0, 0.0, z0], yaw=psi0)
    state = players.PlayerState.start(1, clip.duration)
    worst = 0.0
    dt = 1.0 / fps
    for k in range(1, int(round(seconds * fps)) + 1):
        t0, t1 = players.frame_interval(k, dt)
        new = players.advance(state, 1.0, t1 - t0, clip.duration, "loop").state
        ms, _ = mover.step(cfg, ms, t1 - t0, root_delta=rm.delta(state, new))
        state = new
        phase_t = clip.start + state.phase
        source_t = clip.start + players.unrolled_time(state, clip.duration) if unrolled else phase_t
        orig = rig.forward_kinematics(clip.evaluate(source_t))[..., :3, 3]
        inplace = extracted.evaluate(source_t)
        pose = Pose(inplace.floats[:, : rig.num_floats], inplace.quats)
        local = rig.forward_kinematics(pose)
        world = np.einsum("bij,bkjl->bkil", mover.matrices(ms), local)[..., :3, 3]
        worst = max(worst, float(np.max(np.linalg.norm(world - orig, axis=-1))))
    return worst, state


def test_bvh_walk_world_path_is_kept(shared):
    path = shared("bvh/cmu_12_01_walk.bvh")
    rig = graphrt.load_rig(path, scale=CMU_SCALE)
    clip = graphrt.load_clip(path, rig=rig, scale=CMU_SCALE)
    ex = extract_root_motion(clip, rig)
    assert {"mover.tx", "mover.tz", "mover.ry"} <= set(ex.float_names)
    # The source walks about 3.9 m; the extracted root stays on the treadmill.
    keys = np.linspace(clip.start, clip.end, 50)
    src = clip.evaluate(keys)
    assert np.ptp(src.floats[:, rig.float_index("Hips.tz")]) > 3.0
    inp = ex.evaluate(keys)
    np.testing.assert_allclose(inp.floats[:, [rig.float_index("Hips.tx"), rig.float_index("Hips.tz")]], 0.0)
    np.testing.assert_allclose(inp.floats[:, rig.float_index("Hips.ty")], src.floats[:, rig.float_index("Hips.ty")])
    from graphrt import quat as Q
    j = rig.joints[0]
    frames = clip.float_tracks[0].times
    q = Q.from_euler(ex.evaluate(frames).floats[:, list(j.euler)], j.euler_order)
    np.testing.assert_allclose(heading(q), 0.0, atol=1e-9)                 # yaw removed at every frame
    # Mover ∘ in-place root over the whole clip: every joint within a few millimetres.
    worst, state = replay(clip, ex, rig, clip.duration - 1e-6, fps=60)
    assert worst < 0.003
    assert state.loops[0] == 0


def test_anim_cycle_offset_walk_keeps_hermite_tracks_and_travels_across_loops(shared):
    rig = graphrt.load_rig(shared("anim/wasp2.skel"))
    clip = graphrt.load_clip(shared("anim/wasp2_walk.anim"), rig=rig)
    ex = extract_root_motion(clip, rig)
    tz = next(t for t in ex.float_tracks if t.name == "mover.tz")
    assert tz.interpolation is Interpolation.HERMITE and tz.extrap_out is Extrapolation.CYCLE_OFFSET
    assert "mover.ry" not in ex.float_names          # the wasp never turns
    # Three loops of the 4 s clip: the source evaluated at its unrolled time keeps
    # travelling by cycle_offset; the mover carries the in-place wasp the same way.
    worst, state = replay(clip, ex, rig, 12.5, fps=30, unrolled=True)
    assert state.loops[0] == 3
    assert worst < 1e-9


def turning_clip() -> tuple[Clip, object]:
    """A root that walks a quarter circle per cycle while turning with its path."""
    from graphrt.rig import FloatChannel, FloatKind, Joint, QuatSlot, Rig
    T = FloatKind.TRANSLATION
    rig = Rig("turner", (Joint("root", -1, translation=(0, 1, 2), quat=0), Joint("tip", 0, offset=(0.2, 0.5, 0.3))),
              (FloatChannel("root.tx", T, "x", 0), FloatChannel("root.ty", T, "y", 0, rest=1.0),
               FloatChannel("root.tz", T, "z", 0)), (QuatSlot("root", 0),))
    times = np.linspace(0.0, 2.0, 41)
    radius, psi = 3.0, 0.25 * np.pi * times / 2.0
    x = radius * (1 - np.cos(psi))
    z = radius * np.sin(psi)
    from graphrt.clip import QuatTrack
    q = np.stack([np.cos(psi / 2), 0 * psi, np.sin(psi / 2), 0 * psi], axis=1)
    tilt = np.stack([np.cos(0.1), np.sin(0.1), 0, 0])
    from graphrt import quat as Q
    q = Q.multiply(q, tilt)
    lin = Interpolation.LINEAR
    clip = Clip("turn", tuple(rig.float_names), ("root",),
                (FloatTrack("root.tx", times, x, lin), FloatTrack("root.ty", times, 1.0 + 0 * x, lin),
                 FloatTrack("root.tz", times, z, lin)), (QuatTrack("root", times, q, lin),),
                0.0, 2.0, wrap="cycle")
    return clip, rig


def test_turning_loop_composes_full_cycles():
    clip, rig = turning_clip()
    ex = extract_root_motion(clip, rig)
    rm = RootMotion.build(ex)
    np.testing.assert_allclose(rm.cycle[4], 0.25 * np.pi, atol=1e-12)     # 45° per cycle
    worst, _ = replay(clip, ex, rig, 1.9, fps=50)
    assert worst < 1e-9
    # An eighth of a circle of radius 3 per cycle: eight cycles close the circle, four
    # make a half circle (a 6 m chord to the left of the heading, facing back).
    old = players.PlayerState(np.array([0]), np.array([0.5]), np.array([False]))
    eight = players.PlayerState(np.array([8]), np.array([0.5]), np.array([False]))
    np.testing.assert_allclose(rm.delta(old, eight)[0], [0, 0, 0, 0, 2 * np.pi, 0], atol=1e-9)
    four = players.PlayerState(np.array([4]), np.array([0.5]), np.array([False]))
    np.testing.assert_allclose(rm.delta(old, four)[0], [6.0, 0, 0, 0, np.pi, 0], atol=1e-9)
    # Across one wrap: to the end, then from the start.
    old = players.PlayerState(np.array([2]), np.array([1.7]), np.array([False]))
    new = players.PlayerState(np.array([3]), np.array([0.3]), np.array([False]))
    m = rm.sample(np.array([1.7, 2.0, 0.0, 0.3]))
    expect = compose(compose(invert(m[0]), m[1]), compose(invert(m[2]), m[3]))
    np.testing.assert_allclose(rm.delta(old, new)[0], expect, atol=1e-12)
    # Backwards across the wrap is the inverse.
    np.testing.assert_allclose(rm.delta(new, old)[0], invert(expect), atol=1e-12)
    np.testing.assert_allclose(mover_delta(ex, old, new), rm.delta(old, new), atol=0)


def test_clip_without_mover_channels_has_no_motion():
    clip, rig = turning_clip()
    rm = RootMotion.build(clip)
    assert not rm.has_motion
    st_ = players.PlayerState.start(2, 2.0)
    np.testing.assert_array_equal(rm.delta(st_, st_), 0.0)


def test_extraction_needs_root_translation():
    clip, rig = turning_clip()
    bare = Clip("still", clip.float_names, clip.quat_names, (), clip.quat_tracks, 0.0, 2.0, wrap="cycle")
    with pytest.raises(ValueError):
        extract_root_motion(bare, rig)
