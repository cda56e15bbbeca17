"""Angle wrapping and the short-way lerp across ±π."""
from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from graphrt.angles import angle_lerp, difference, wrap

any_angle = st.floats(-50.0, 50.0, allow_nan=False)
quick = settings(deadline=None)


@quick
@given(any_angle)
def test_wrap_range_and_equivalence(a):
    w = float(wrap(a))
    assert -np.pi < w <= np.pi
    turns = (a - w) / (2 * np.pi)
    assert abs(turns - round(turns)) < 1e-9


def test_wrap_boundaries():
    assert wrap(np.pi) == np.pi
    assert wrap(-np.pi) == np.pi
    assert np.isclose(wrap(3 * np.pi), np.pi)
    assert wrap(0.25) == 0.25


def test_lerp_across_pi_takes_the_short_way():
    a, b = np.radians(170.0), np.radians(-170.0)
    assert np.isclose(angle_lerp(a, b, 0.5), np.pi)
    assert np.isclose(angle_lerp(a, b, 0.25), np.radians(175.0))
    # The other way round goes through ±180° too.
    assert np.isclose(wrap(angle_lerp(b, a, 0.5)), np.pi)


@quick
@given(any_angle, any_angle, st.floats(0.0, 1.0))
def test_lerp_is_short_and_exact_at_ends(a, b, t):
    r = float(angle_lerp(a, b, t))
    assert float(angle_lerp(a, b, 0.0)) == a
    end = float(angle_lerp(a, b, 1.0))
    assert abs(float(difference(end, b))) < 1e-9
    # The blend never travels more than half a turn in total.
    assert abs(r - a) <= t * np.pi + 1e-9


def test_lerp_exact_b_without_wrap():
    assert angle_lerp(0.1, 0.3, 1.0) == 0.3


def test_difference():
    assert np.isclose(difference(np.radians(-170.0), np.radians(170.0)), np.radians(20.0))
    assert np.isclose(difference(0.5, 0.2), 0.3)


def test_float32_kept():
    a = np.array([3.0, -3.0], dtype=np.float32)
    b = np.array([-3.0, 1.0], dtype=np.float32)
    for r in (wrap(a), difference(a, b), angle_lerp(a, b, 0.3), angle_lerp(a, b, np.float32(0.3))):
        assert r.dtype == np.float32
    # -3 → 1 is 4 rad forwards, so the short way goes backwards through -π.
    assert np.allclose(angle_lerp(a, b, 0.5), [np.pi, -3.0 + (4.0 - 2 * np.pi) / 2], atol=1e-6)
