"""Sampled tracks (LINEAR / STEP / CUBICSPLINE) against a naive per-time reference."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from graphrt.clip import FloatTrack, Interpolation, QuatTrack
from graphrt.sampling import FloatPack, QuatPack, Segments

I = Interpolation


# -- independent reference: one time at a time, straight from glTF Appendix C -----------
def ref_segment(times: np.ndarray, t: float) -> tuple[int, float]:
    t = min(max(t, times[0]), times[-1])
    if len(times) == 1:
        return 0, 0.0
    k = 0
    while k + 2 < len(times) and times[k + 1] <= t:
        k += 1
    return k, (t - times[k]) / (times[k + 1] - times[k])


def ref_float(track: FloatTrack, t: float) -> float:
    times, v = np.asarray(track.times), np.asarray(track.values)
    if len(times) == 1:
        return float(v[0])
    if track.interpolation is I.STEP:
        # Compare times, not segment parameters: one ulp before a key STEP still holds the
        # key before it (the segment search of ref_segment may round onto the next key).
        held = np.searchsorted(times, min(max(t, times[0]), times[-1]), side="right") - 1
        return float(v[held])
    k, u = ref_segment(times, t)
    if track.interpolation is I.LINEAR:
        return float((1 - u) * v[k] + u * v[k + 1])
    dt = times[k + 1] - times[k]
    return float((2 * u**3 - 3 * u**2 + 1) * v[k] + (u**3 - 2 * u**2 + u) * dt * track.tan_out[k]
                 + (-2 * u**3 + 3 * u**2) * v[k + 1] + (u**3 - u**2) * dt * track.tan_in[k + 1])


def ref_slerp(a: np.ndarray, b: np.ndarray, u: float) -> np.ndarray:
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    if np.dot(a, b) < 0:
        b = -b
    theta = np.arccos(np.clip(np.dot(a, b), -1, 1))
    if theta < 1e-9:
        return a
    return (np.sin((1 - u) * theta) * a + np.sin(u * theta) * b) / np.sin(theta)


def ref_quat(track: QuatTrack, t: float) -> np.ndarray:
    times, v = np.asarray(track.times), np.asarray(track.values)
    if len(times) == 1:
        return v[0] / np.linalg.norm(v[0])
    k, u = ref_segment(times, t)
    if track.interpolation is I.STEP:
        q = v[k + 1] if u >= 1 else v[k]
        return q / np.linalg.norm(q)
    if track.interpolation is I.LINEAR:
        return ref_slerp(v[k], v[k + 1], u)
    dt = times[k + 1] - times[k]
    q = ((2 * u**3 - 3 * u**2 + 1) * v[k] + (u**3 - 2 * u**2 + u) * dt * track.tan_out[k]
         + (-2 * u**3 + 3 * u**2) * v[k + 1] + (u**3 - u**2) * dt * track.tan_in[k + 1])
    return q / np.linalg.norm(q)


def same_rotation(a: np.ndarray, b: np.ndarray, atol: float = 1e-9) -> bool:
    return bool(np.all(np.abs(np.abs(np.sum(a * b, axis=-1)) - 1.0) < atol))


# -- hand-computed values ----------------------------------------------------------------
def test_linear_step_cubic_hand_values():
    t = np.array([0.0, 1.0, 3.0])
    lin = FloatTrack("lin", t, np.array([0.0, 2.0, -2.0]), I.LINEAR)
    step = FloatTrack("step", t, np.array([0.0, 2.0, -2.0]), I.STEP)
    # One segment 0..2 with out-tangent 1/s at key 0 and in-tangent -1/s at key 1.
    cub = FloatTrack("cub", np.array([0.0, 2.0]), np.array([1.0, 3.0]), I.CUBICSPLINE,
                     tan_in=np.array([0.0, -1.0]), tan_out=np.array([1.0, 0.0]))
    pack = FloatPack.build([lin, step, cub])
    out = pack.sample(np.array([-5.0, 0.0, 0.5, 1.0, 2.0, 3.0, 9.0]))
    np.testing.assert_allclose(out[:, 0], [0, 0, 1, 2, 0, -2, -2])
    np.testing.assert_allclose(out[:, 1], [0, 0, 0, 2, 2, -2, -2])
    # cub at t=0.5 (u=0.25): h00=0.84375 h10=0.140625 h01=0.15625 h11=-0.046875, Δt=2
    expected = 0.84375 * 1 + 0.140625 * 2 * 1 + 0.15625 * 3 + (-0.046875) * 2 * (-1)
    assert out[2, 2] == pytest.approx(expected)
    assert out[4, 2] == pytest.approx(3.0)      # t=2: last key
    assert out[0, 2] == pytest.approx(1.0)      # held before the first key
    assert out[6, 2] == pytest.approx(3.0)      # held after the last key


def test_step_takes_key_value_at_key_times_uniform_and_not():
    values = np.array([5.0, 6.0, 7.0, 8.0])
    for times in (np.arange(4) / 120.0, np.array([0.0, 0.1, 0.35, 0.4])):
        pack = FloatPack.build([FloatTrack("s", times, values, I.STEP)])
        np.testing.assert_array_equal(pack.sample(times)[:, 0], values)
        mid = (times[:-1] + times[1:]) / 2
        np.testing.assert_array_equal(pack.sample(mid)[:, 0], values[:-1])


def test_single_key_holds_everywhere():
    pack = FloatPack.build([FloatTrack("one", np.array([0.7]), np.array([3.5]), I.LINEAR)])
    np.testing.assert_array_equal(pack.sample(np.array([-1.0, 0.7, 5.0]))[:, 0], [3.5, 3.5, 3.5])
    q = np.array([[0.0, 0.0, 2.0, 0.0]])
    qpack = QuatPack.build([QuatTrack("q", np.array([0.2]), q)])
    np.testing.assert_allclose(qpack.sample(np.array([0.0, 1.0])), [[[0, 0, 1, 0]]] * 2)


def test_groups_share_times_and_keep_track_order():
    ta, tb = np.arange(5) * 0.5, np.array([0.0, 0.3, 1.9])
    tracks = [FloatTrack("a0", ta, np.arange(5.0), I.LINEAR),
              FloatTrack("b0", tb, np.array([1.0, 2.0, 0.0]), I.LINEAR),
              FloatTrack("a1", ta, -np.arange(5.0), I.LINEAR),
              FloatTrack("a2", ta, np.arange(5.0) ** 2, I.STEP)]
    pack = FloatPack.build(tracks)
    assert len(pack.groups) == 3                  # (ta, LINEAR), (tb, LINEAR), (ta, STEP)
    times = np.linspace(-0.5, 2.5, 31)
    out = pack.sample(times)
    for c, track in enumerate(tracks):
        np.testing.assert_allclose(out[:, c], [ref_float(track, t) for t in times], atol=1e-12)


def test_uniform_detection():
    assert Segments.build(np.arange(10) / 30.0).uniform_step == pytest.approx(1 / 30)
    # float32-rounded 30 keys/s times (as glTF stores them) still count as uniform
    assert Segments.build((np.arange(50) / 30.0).astype(np.float32)).uniform_step > 0
    assert Segments.build(np.array([0.0, 0.1, 0.5, 0.6])).uniform_step == 0


def test_quat_linear_is_short_way_and_unit():
    a = np.array([1.0, 0.0, 0.0, 0.0])
    half = np.array([np.cos(np.pi / 4), 0.0, np.sin(np.pi / 4), 0.0])   # 90° about y
    track = QuatTrack("j", np.array([0.0, 1.0]), np.stack([a, -half]), I.LINEAR)   # -half: same rotation
    out = QuatPack.build([track]).sample(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0)
    # midway is 45° about y (short way), not 135°
    expected = np.array([np.cos(np.pi / 8), 0.0, np.sin(np.pi / 8), 0.0])
    assert same_rotation(out[1, 0], expected)
    assert same_rotation(out[2, 0], half)


def test_quat_q_and_minus_q_keys_blend_identically():
    rng = np.random.default_rng(3)
    keys = rng.normal(size=(6, 4))
    keys /= np.linalg.norm(keys, axis=1, keepdims=True)
    flipped = keys * np.array([1, -1, 1, -1, -1, 1])[:, None]
    times = np.cumsum(rng.uniform(0.1, 0.5, 6))
    s = np.linspace(times[0] - 0.2, times[-1] + 0.2, 41)
    a = QuatPack.build([QuatTrack("a", times, keys)]).sample(s)
    b = QuatPack.build([QuatTrack("b", times, flipped)]).sample(s)
    assert same_rotation(a, b)


def test_quat_cubicspline_is_normalised_hermite():
    rng = np.random.default_rng(7)
    k = 4
    times = np.array([0.0, 0.4, 0.9, 1.5])
    values = rng.normal(size=(k, 4))
    values /= np.linalg.norm(values, axis=1, keepdims=True)
    a, b = rng.normal(size=(k, 4)), rng.normal(size=(k, 4))
    track = QuatTrack("c", times, values, I.CUBICSPLINE, tan_in=a, tan_out=b)
    s = np.linspace(-0.1, 1.6, 35)
    out = QuatPack.build([track]).sample(s)
    np.testing.assert_allclose(out[:, 0], np.array([ref_quat(track, t) for t in s]), atol=1e-12)
    at_keys = QuatPack.build([track]).sample(times)[:, 0]
    np.testing.assert_allclose(at_keys, values, atol=1e-12)


def test_non_sampled_interpolation_is_refused():
    track = FloatTrack("h", np.array([0.0, 1.0]), np.array([0.0, 1.0]), I.HERMITE,
                       tan_in=np.zeros(2), tan_out=np.zeros(2))
    with pytest.raises(ValueError, match="hermite"):
        FloatPack.build([track])


def test_empty_pack_and_dtype():
    assert FloatPack.build([]).sample(np.zeros(3)).shape == (3, 0)
    assert QuatPack.build([]).sample(np.zeros(3)).shape == (3, 0, 4)
    pack = FloatPack.build([FloatTrack("a", np.array([0.0, 1.0]), np.array([0.0, 1.0]), I.LINEAR)],
                           dtype=np.float32)
    assert pack.sample(np.array([0.25])).dtype == np.float32


# -- property tests against the reference ------------------------------------------------
key_times = st.lists(st.floats(0.01, 1.0), min_size=1, max_size=8).map(
    lambda gaps: np.cumsum(np.asarray(gaps)) - 0.5)


@settings(max_examples=60, deadline=None)
@given(times=key_times, seed=st.integers(0, 2**16),
       interp=st.sampled_from([I.LINEAR, I.STEP, I.CUBICSPLINE]), uniform=st.booleans())
@example(times=np.array([-0.125, 0.466796875, 1.05859375]), seed=0, interp=I.STEP, uniform=False)
def test_floats_match_reference(times, seed, interp, uniform):
    rng = np.random.default_rng(seed)
    if uniform:
        times = times[0] + 0.1 * np.arange(len(times))
    k = len(times)
    track = FloatTrack("x", times, rng.normal(size=k), interp,
                       tan_in=rng.normal(size=k), tan_out=rng.normal(size=k))
    s = np.concatenate([np.linspace(times[0] - 0.3, times[-1] + 0.3, 23), times])
    out = FloatPack.build([track]).sample(s)[:, 0]
    np.testing.assert_allclose(out, [ref_float(track, t) for t in s], atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(times=key_times, seed=st.integers(0, 2**16),
       interp=st.sampled_from([I.LINEAR, I.STEP, I.CUBICSPLINE]))
def test_quats_match_reference(times, seed, interp):
    rng = np.random.default_rng(seed)
    k = len(times)
    values = rng.normal(size=(k, 4))
    values /= np.linalg.norm(values, axis=1, keepdims=True)
    track = QuatTrack("q", times, values, interp,
                      tan_in=0.1 * rng.normal(size=(k, 4)), tan_out=0.1 * rng.normal(size=(k, 4)))
    s = np.concatenate([np.linspace(times[0] - 0.3, times[-1] + 0.3, 23), times])
    out = QuatPack.build([track]).sample(s)[:, 0]
    np.testing.assert_allclose(np.linalg.norm(out, axis=-1), 1.0, atol=1e-12)
    expected = np.array([ref_quat(track, t) for t in s])
    assert same_rotation(out, expected, atol=1e-9)


def test_out_argument_and_float32_quats():
    rng = np.random.default_rng(11)
    times = np.array([0.0, 0.5, 1.0, 1.5])
    keys = rng.normal(size=(4, 4))
    tracks = [QuatTrack("a", times, keys), QuatTrack("b", times[:3], keys[:3], I.STEP),
              QuatTrack("c", times, keys[::-1])]
    s = np.linspace(-0.2, 1.7, 19)
    ref = QuatPack.build(tracks).sample(s)
    out = np.full((19, 3, 4), np.nan)
    assert QuatPack.build(tracks).sample(s, out=out) is out
    np.testing.assert_array_equal(out, ref)
    low = QuatPack.build(tracks, dtype=np.float32).sample(s)
    assert low.dtype == np.float32
    np.testing.assert_allclose(low, ref, atol=1e-6)
    ftracks = [FloatTrack("x", times, keys[:, 0], I.LINEAR), FloatTrack("y", times[:2], keys[:2, 1], I.LINEAR)]
    fout = np.empty((19, 2))
    FloatPack.build(ftracks).sample(s, out=fout)
    np.testing.assert_allclose(fout[:, 0], [ref_float(ftracks[0], t) for t in s])
    np.testing.assert_allclose(fout[:, 1], [ref_float(ftracks[1], t) for t in s])


def test_repeated_calls_with_different_batch_sizes():
    """Scratch buffers are reused per shape: results never leak between calls."""
    times = np.arange(6) / 30.0
    track = QuatTrack("q", times, np.tile([1.0, 0.0, 0.0, 0.0], (6, 1)) + np.arange(6)[:, None] * [0, 0.1, 0, 0])
    pack = QuatPack.build([track])
    a = pack.sample(np.array([0.05, 0.1]))
    pack.sample(np.linspace(0, 0.2, 50))
    np.testing.assert_array_equal(pack.sample(np.array([0.05, 0.1])), a)
    np.testing.assert_allclose(a[:, 0], [ref_quat(track, 0.05), ref_quat(track, 0.1)], atol=1e-12)
