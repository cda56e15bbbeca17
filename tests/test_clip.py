"""Clip evaluation: the Hermite pack against a naive reference for every extrapolation
mode on both sides, clip-level cycling, bind, cut, dtypes."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

import graphrt
from conftest import shared_file
from graphrt.clip import Clip, Extrapolation, FloatTrack, Interpolation, QuatTrack
from graphrt.diagnostics import FormatError, Severity
from graphrt.hermite import HermitePack
from hermite_reference import evaluate

MODES = [m.value for m in Extrapolation]


def _track(rng: np.random.Generator, name: str, keys: int, ein: str, eout: str) -> FloatTrack:
    times = np.cumsum(rng.uniform(0.1, 0.9, keys)) - rng.uniform(0.0, 2.0)
    return FloatTrack(name, times, rng.normal(size=keys), Interpolation.HERMITE,
                      tan_in=rng.normal(size=keys), tan_out=rng.normal(size=keys),
                      extrap_in=Extrapolation(ein), extrap_out=Extrapolation(eout))


def _reference(track: FloatTrack, t: float) -> float:
    return evaluate(list(track.times), list(track.values), list(track.tan_in), list(track.tan_out),
                    track.extrap_in.value, track.extrap_out.value, float(t))


@pytest.mark.parametrize("ein, eout", list(itertools.product(MODES, MODES)))
def test_every_mode_pair_beyond_both_ends(ein, eout):
    rng = np.random.default_rng(abs(hash((ein, eout))) % 2**32)
    tracks = [_track(rng, f"c{k}", k, ein, eout) for k in (1, 2, 3, 5, 9)]
    pack = HermitePack.build(tracks)
    lo = min(t.times[0] for t in tracks) - 8.0
    hi = max(t.times[-1] for t in tracks) + 8.0
    times = np.concatenate([rng.uniform(lo, hi, 400), np.concatenate([t.times for t in tracks])])
    got = pack.sample(times)
    assert got.shape == (times.size, len(tracks))
    for c, track in enumerate(tracks):
        expect = [_reference(track, t) for t in times]
        np.testing.assert_allclose(got[:, c], expect, atol=1e-9, err_msg=f"{track.name} {ein}/{eout}")


def test_mixed_pack_flat_single_and_long_channels():
    rng = np.random.default_rng(3)
    tracks = []
    for i in range(40):
        ein, eout = MODES[i % 5], MODES[(i * 3) % 5]
        tracks.append(_track(rng, f"c{i}", int(rng.integers(1, 40)), ein, eout))
    flat = FloatTrack("flat", np.array([0.0, 1.0, 2.0]), np.array([0.7, 0.7, 0.7]),
                      tan_in=np.zeros(3), tan_out=np.zeros(3), extrap_in=Extrapolation.LINEAR,
                      extrap_out=Extrapolation.CYCLE_OFFSET)
    tracks.insert(7, flat)
    pack = HermitePack.build(tracks)
    times = rng.uniform(-30, 50, 500)
    got = pack.sample(times)
    np.testing.assert_array_equal(got[:, 7], 0.7)
    for c, track in enumerate(tracks):
        np.testing.assert_allclose(got[:, c], [_reference(track, t) for t in times], atol=1e-8)


def test_exact_values_at_every_key():
    rng = np.random.default_rng(11)
    tracks = [_track(rng, f"c{i}", 6, "cycle_offset", "bounce") for i in range(5)]
    pack = HermitePack.build(tracks)
    for c, track in enumerate(tracks):
        got = pack.sample(track.times)[:, c]
        np.testing.assert_array_equal(got, track.values)


def test_long_loops_do_not_drift():
    clip = graphrt.load_clip(shared_file("anim/wasp_walk.anim"))
    t = np.linspace(0.005, 1.995, 40)       # away from key times: at a period end either key is right
    base = clip.evaluate(t).floats
    far = clip.evaluate(t + 2.0 * 1800).floats            # an hour later: 1800 periods of 2 s
    np.testing.assert_allclose(far[:, 3:], base[:, 3:], atol=1e-9)
    np.testing.assert_allclose(far[:, 2], base[:, 2] - 0.9 * 1800, atol=1e-9)


# -- Clip API ----------------------------------------------------------------------------
def test_evaluate_shapes_dtypes_and_scalar_time():
    clip = graphrt.load_clip(shared_file("anim/sample.anim"))
    pose = clip.evaluate(0.25)
    assert pose.floats.shape == (1, 3) and pose.quats.shape == (1, 0, 4)
    assert pose.floats.dtype == np.float64
    p32 = clip.evaluate(np.array([0.25, 0.6]), dtype=np.float32)
    assert p32.floats.dtype == np.float32 and p32.quats.dtype == np.float32
    np.testing.assert_allclose(p32.floats, clip.evaluate([0.25, 0.6]).floats, rtol=1e-6)
    assert clip._plan() is clip._plan()                     # packs are built once


def test_bind_fills_untracked_channels_with_rest_values():
    rig = graphrt.load_rig(shared_file("anim/test.skel"))
    tracks = (FloatTrack("knee_l.rx", np.array([0.0, 1.0]), np.array([0.0, -1.0]), tan_in=np.full(2, -1.0),
                         tan_out=np.full(2, -1.0)),)
    clip = Clip("bend", ("knee_l.rx",), (), tracks, (), 0.0, 1.0).bind(rig)
    pose = clip.evaluate([0.5])
    rest = rig.rest_pose().floats[0]
    i = rig.float_index("knee_l.rx")
    expect = rest.copy()
    expect[i] = -0.5
    np.testing.assert_allclose(pose.floats[0], expect, atol=1e-12)
    assert pose.floats[0, rig.float_index("knee_r.rx")] == -3.0          # test.skel's pose
    extended = clip.bind(rig, extra_floats=("mover.tx",))
    assert extended.float_names[-1] == "mover.tx" and extended.evaluate([0.5]).floats[0, -1] == 0.0


def test_bind_unknown_channels_is_an_error_value():
    rig = graphrt.load_rig(shared_file("anim/test.skel"))
    clip = graphrt.load_clip(shared_file("anim/sample.anim"))      # channel0..2
    with pytest.raises(FormatError) as err:
        clip.bind(rig)
    assert [d.code for d in err.value.errors] == ["clip-channel"] * 3
    assert "channel0" in err.value.errors[0].message
    loose = clip.bind(rig, strict=False)
    assert loose.float_tracks == () and loose.evaluate([0.0]).floats.shape == (1, rig.num_floats)
    problems = clip.channel_problems(rig)
    assert [d.code for d in problems] == ["clip-channel"] * 3 + ["clip-missing-channels"]
    assert problems[-1].severity is Severity.WARNING


def test_cut_cycles_over_its_range():
    clip = graphrt.load_clip(shared_file("anim/wasp_walk.anim"))
    cut = clip.cut(0.5, 1.5)
    assert (cut.start, cut.end, cut.wrap, cut.duration) == (0.5, 1.5, "cycle", 1.0)
    t = np.array([0.5, 0.9, 1.5, 1.9, 2.5, -0.1, 10.25])
    src = np.array([0.5, 0.9, 1.5, 0.9, 0.5, 0.9, 1.25])          # t = end is the last frame
    np.testing.assert_allclose(cut.evaluate(t).floats, clip.evaluate(src).floats, atol=1e-12)
    with pytest.raises(FormatError) as err:
        clip.cut(2.0, 1.0)
    assert err.value.errors[0].code == "clip-range"


def test_cut_keeps_markers_inside_it():
    clip = graphrt.load_clip(shared_file("anim/sample.anim"))
    import dataclasses
    marked = dataclasses.replace(clip, markers={"step": (0.2, 1.2, 1.8), "late": (1.9,)})
    cut = marked.cut(1.0, 1.8)
    assert cut.markers["step"] == pytest.approx((0.2, 0.8)) and "late" not in cut.markers


def test_cycle_wrap_of_sampled_and_quaternion_tracks():
    times = np.array([0.0, 1.0, 2.0])
    f = FloatTrack("x", times, np.array([0.0, 10.0, 20.0]), Interpolation.LINEAR)
    half = np.sqrt(0.5)
    q = QuatTrack("j", times, np.array([[1.0, 0, 0, 0], [half, 0, half, 0], [0.0, 0, 1, 0]]), Interpolation.LINEAR)
    clip = Clip("c", ("x", "y"), ("j",), (f,), (q,), 0.0, 2.0, wrap="cycle",
                rest_floats=np.array([0.0, 5.0]))
    pose = clip.evaluate([0.5, 2.0, 2.5, -0.5])
    np.testing.assert_allclose(pose.floats[:, 0], [5.0, 20.0, 5.0, 15.0], atol=1e-12)
    np.testing.assert_array_equal(pose.floats[:, 1], 5.0)
    angle = 2 * np.arccos(np.clip(pose.quats[:, 0, 0], -1, 1))    # rotation about y: π per 2 s
    np.testing.assert_allclose(angle, [np.pi / 4, np.pi, np.pi / 4, 3 * np.pi / 4], atol=1e-9)
