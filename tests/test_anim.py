"""CSE169 .anim reader: key values, tangent rules, Hermite values and extrapolation on the
course's files, checked against hand-written Hermite formulas and a naive reference."""
from __future__ import annotations

import random

import numpy as np
import pytest

import graphrt
from conftest import shared_file
from graphrt.diagnostics import FormatError
from graphrt.formats.anim import parse_anim, resolve_tangents
from hermite_reference import evaluate, hermite_value, read_anim_keys, resolve

ANIMS = ["anim/sample.anim", "anim/wasp_walk.anim", "anim/wasp2_walk.anim"]


def h(t, t0, t1, p0, p1, m0, m1):
    """Hermite basis written out: h00 p0 + h10 Δ m0 + h01 p1 + h11 Δ m1."""
    d = t1 - t0
    s = (t - t0) / d
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    return h00 * p0 + h10 * d * m0 + h01 * p1 + h11 * d * m1


# -- sample.anim, by hand --------------------------------------------------------------
def test_sample_header_and_extrapolation_modes():
    clip = graphrt.load_clip(shared_file("anim/sample.anim"))
    assert (clip.start, clip.end, clip.wrap) == (0.0, 2.0, "extrapolate")
    assert clip.float_names == ("channel0", "channel1", "channel2")
    modes = [(t.extrap_in.value, t.extrap_out.value) for t in clip.float_tracks]
    assert modes == [("constant", "linear"), ("cycle", "cycle_offset"), ("bounce", "constant")]
    assert [len(t.times) for t in clip.float_tracks] == [4, 4, 4]


def test_sample_tangent_rules_resolved():
    ch0 = graphrt.load_clip(shared_file("anim/sample.anim")).float_tracks[0]
    # keys: (0, 0.1, smooth, smooth) (0.5, -0.3, flat, flat) (0.75, 0.25, linear, linear) (1.1, 0.4, 13.7, -0.22)
    np.testing.assert_allclose(ch0.times, [0.0, 0.5, 0.75, 1.1])
    np.testing.assert_allclose(ch0.values, [0.1, -0.3, 0.25, 0.4])
    first = (-0.3 - 0.1) / 0.5                  # smooth at the first key = linear to the next
    np.testing.assert_allclose(ch0.tan_in, [first, 0.0, (0.25 + 0.3) / 0.25, 13.7])
    np.testing.assert_allclose(ch0.tan_out, [first, 0.0, (0.4 - 0.25) / 0.35, -0.22])
    ch1 = graphrt.load_clip(shared_file("anim/sample.anim")).float_tracks[1]
    # all smooth: Catmull-Rom inside, linear at the ends
    expect = [(0.5 - 0.1) / 0.2, (-0.2 - 0.1) / 0.4, (0.3 - 0.5) / 0.4, (0.3 + 0.2) / 0.2]
    np.testing.assert_allclose(ch1.tan_in, expect)
    np.testing.assert_allclose(ch1.tan_out, expect)


def test_sample_values_at_and_between_keys():
    clip = graphrt.load_clip(shared_file("anim/sample.anim"))
    times = np.array([0.0, 0.5, 0.75, 1.1, 0.25, 0.6, 0.9, 0.1, 0.3, 0.45])
    got = clip.evaluate(times).floats
    np.testing.assert_array_equal(got[:4, 0], [0.1, -0.3, 0.25, 0.4])      # exact at keys
    m = (0.4 - 0.25) / 0.35
    assert got[4, 0] == pytest.approx(h(0.25, 0.0, 0.5, 0.1, -0.3, -0.8, 0.0), abs=1e-12)
    assert got[5, 0] == pytest.approx(h(0.6, 0.5, 0.75, -0.3, 0.25, 0.0, 2.2), abs=1e-12)
    assert got[6, 0] == pytest.approx(h(0.9, 0.75, 1.1, 0.25, 0.4, m, 13.7), abs=1e-12)
    assert got[7, 1] == pytest.approx(h(0.1, 0.0, 0.2, 0.1, 0.5, 2.0, -0.75), abs=1e-12)
    assert got[8, 1] == pytest.approx(h(0.3, 0.2, 0.4, 0.5, -0.2, -0.75, -0.5), abs=1e-12)
    assert got[9, 1] == pytest.approx(h(0.45, 0.4, 0.6, -0.2, 0.3, -0.5, 2.5), abs=1e-12)
    assert got[4, 2] == pytest.approx(h(0.25, 0.0, 0.5, 0.0, 1.0, 0.0, 0.0), abs=1e-12)


def test_sample_extrapolation_beyond_both_ends():
    clip = graphrt.load_clip(shared_file("anim/sample.anim"))
    inside = lambda t: clip.evaluate([t]).floats[0]          # noqa: E731
    got = clip.evaluate([-1.0, 1.5, 3.0, -0.1, -0.5, 0.7, 1.3, -0.3, -3.7, -0.7, 2.5]).floats
    # channel 0: constant before, linear after along the last out-tangent (-0.22)
    assert got[0, 0] == 0.1
    assert got[1, 0] == pytest.approx(0.4 - 0.22 * 0.4, abs=1e-12)
    assert got[2, 0] == pytest.approx(0.4 - 0.22 * 1.9, abs=1e-12)
    # channel 1: cycle before (span 0.6), cycle_offset after (+0.2 per period)
    assert got[3, 1] == pytest.approx(inside(0.5)[1], abs=1e-12)
    assert got[4, 1] == pytest.approx(inside(0.1)[1], abs=1e-12)
    assert got[5, 1] == pytest.approx(inside(0.1)[1] + 0.2, abs=1e-12)
    assert got[6, 1] == pytest.approx(inside(0.1)[1] + 0.4, abs=1e-12)
    # channel 2: bounce before (span 2: odd periods run backwards), constant after
    assert got[7, 2] == pytest.approx(inside(0.3)[2], abs=1e-12)           # period -1: mirrored
    assert got[8, 2] == pytest.approx(inside(0.3)[2], abs=1e-12)           # period -2: forwards
    assert got[9, 2] == pytest.approx(inside(0.7)[2], abs=1e-12)            # period -1: mirrored
    assert got[10, 2] == 0.0


def test_last_key_is_exact_and_extrapolation_strictly_outside():
    clip = graphrt.load_clip(shared_file("anim/sample.anim"))
    got = clip.evaluate([0.6, 0.0]).floats
    assert got[0, 1] == 0.3          # the last key, not the cycle_offset of the first
    assert got[1, 1] == 0.1


# -- wasp_walk.anim, by hand -----------------------------------------------------------
def test_wasp_walk_root_travel_cycle_offset():
    clip = graphrt.load_clip(shared_file("anim/wasp_walk.anim"))
    tz = clip.float_tracks[2]
    np.testing.assert_allclose(tz.times, [0.0, 2.0])
    np.testing.assert_allclose(tz.values, [0.45, -0.45])
    slope = -0.45                    # two smooth keys: a straight line
    got = clip.evaluate([0.5, 1.0, 2.0, 3.0, 5.0, -1.0]).floats[:, 2]
    expect = [h(0.5, 0, 2, 0.45, -0.45, slope, slope), 0.0, -0.45,
              h(1.0, 0, 2, 0.45, -0.45, slope, slope) - 0.9, h(1.0, 0, 2, 0.45, -0.45, slope, slope) - 1.8,
              h(1.0, 0, 2, 0.45, -0.45, slope, slope) + 0.9]
    np.testing.assert_allclose(got, expect, atol=1e-12)


def test_wasp_walk_flat_cycle_channel():
    clip = graphrt.load_clip(shared_file("anim/wasp_walk.anim"))
    tr = clip.float_tracks[6]        # flat keys every 0.5 s from -0.166667, cycle/cycle
    t0, t1, v0, v1 = -0.166667, 0.333333, -0.05236, 0.05236
    np.testing.assert_allclose(tr.tan_in, 0.0)
    got = clip.evaluate([0.0, 0.2, t1, 2.0, -0.5]).floats[:, 6]
    span = 1.833333 - t0
    assert got[0] == pytest.approx(h(0.0, t0, t1, v0, v1, 0, 0), abs=1e-12)
    assert got[1] == pytest.approx(h(0.2, t0, t1, v0, v1, 0, 0), abs=1e-12)
    assert got[2] == v1
    assert got[3] == pytest.approx(h(2.0 - span, t0, t1, v0, v1, 0, 0), abs=1e-12)
    assert got[4] == pytest.approx(h(-0.5 + span, 1.333333, 1.833333, v1, v0, 0, 0), abs=1e-12)


# -- every file against the naive reference ------------------------------------------------
@pytest.mark.parametrize("name", ANIMS)
def test_every_channel_matches_reference(name):
    path = shared_file(name)
    clip = graphrt.load_clip(path)
    channels = read_anim_keys(path)
    assert len(channels) == len(clip.float_tracks)
    rng = np.random.default_rng(7)
    times = np.concatenate([rng.uniform(clip.start - 7.0, clip.end + 9.0, 300),
                            np.unique(np.concatenate([c["times"] for c in channels]))])
    got = clip.evaluate(times).floats
    for c, ch in enumerate(channels):
        tin, tout = resolve(ch["times"], ch["values"], ch["rules"])
        np.testing.assert_allclose(clip.float_tracks[c].tan_in, tin, atol=1e-12)
        np.testing.assert_allclose(clip.float_tracks[c].tan_out, tout, atol=1e-12)
        expect = [evaluate(ch["times"], ch["values"], tin, tout, ch["in"], ch["out"], t) for t in times]
        np.testing.assert_allclose(got[:, c], expect, atol=1e-9, err_msg=f"{name} channel {c}")


def test_wasp_and_wasp2_walk_are_identical():
    a = graphrt.load_clip(shared_file("anim/wasp_walk.anim"))
    b = graphrt.load_clip(shared_file("anim/wasp2_walk.anim"))
    times = np.linspace(-10.0, 14.0, 2401)
    np.testing.assert_array_equal(a.evaluate(times).floats, b.evaluate(times).floats)
    assert a.evaluate(times).floats.std(axis=0).max() > 0.1      # it does move


def test_with_rig_channels_map_in_skel_order():
    rig = graphrt.load_rig(shared_file("anim/wasp.skel"))
    clip = graphrt.load_clip(shared_file("anim/wasp_walk.anim"), rig=rig)
    assert clip.float_names == tuple(rig.float_names)
    assert [t.name for t in clip.float_tracks][:7] == ["root.tx", "root.ty", "root.tz", "root.rx", "root.ry",
                                                       "root.rz", "head.rx"]
    plain = graphrt.load_clip(shared_file("anim/wasp_walk.anim"))
    times = np.linspace(0, 4, 9)
    np.testing.assert_array_equal(clip.evaluate(times).floats, plain.evaluate(times).floats)


def test_rig_channel_count_mismatch_is_an_error():
    rig = graphrt.load_rig(shared_file("anim/test.skel"))
    with pytest.raises(FormatError) as err:
        graphrt.load_clip(shared_file("anim/wasp_walk.anim"), rig=rig)
    assert err.value.errors[0].code == "anim-rig"
    assert "72 channels" in err.value.errors[0].message and "21 floats" in err.value.errors[0].message


def test_scale_option_scales_root_translation_only():
    a = graphrt.load_clip(shared_file("anim/wasp_walk.anim"))
    b = graphrt.load_clip(shared_file("anim/wasp_walk.anim"), scale=100.0)
    times = np.linspace(-1, 5, 13)
    fa, fb = a.evaluate(times).floats, b.evaluate(times).floats
    np.testing.assert_allclose(fb[:, :3], 100.0 * fa[:, :3], atol=1e-12)
    np.testing.assert_array_equal(fb[:, 3:], fa[:, 3:])


# -- tangent rules on small cases ----------------------------------------------------------
def test_one_key_is_constant_and_two_smooth_keys_are_linear():
    tin, tout = resolve_tangents(np.array([1.0]), np.array([3.0]), [("smooth", "linear")])
    assert (tin[0], tout[0]) == (0.0, 0.0)
    tin, tout = resolve_tangents(np.array([0.0, 2.0]), np.array([1.0, 5.0]), [("smooth", "smooth")] * 2)
    np.testing.assert_array_equal(tin, [2.0, 2.0])
    np.testing.assert_array_equal(tout, [2.0, 2.0])


ANIM_TEMPLATE = """animation {{
  range 0 2
  numchannels {n}
{body}}}
"""
CHANNEL = """  channel {{
    extrapolate {ein} {eout}
    keys {k} {{
{rows}    }}
  }}
"""


def _anim(rows: list[str], ein="constant", eout="constant", n=1, k=None) -> str:
    body = CHANNEL.format(ein=ein, eout=eout, k=len(rows) if k is None else k,
                          rows="".join(f"      {r}\n" for r in rows))
    return ANIM_TEMPLATE.format(n=n, body=body)


def _error(text: str):
    with pytest.raises(FormatError) as err:
        parse_anim(text, "bad.anim")
    return err.value.errors[0]


GOOD = ["0 0 flat flat", "1 1 smooth smooth"]


def test_good_synthetic_file_parses():
    anim = parse_anim(_anim(GOOD), "good.anim")
    assert len(anim.channels) == 1


@pytest.mark.parametrize("text, code, line, col", [
    (_anim(["0 zero flat flat", "1 1 flat flat"]), "anim-number", 7, 9),
    (_anim(["0 nan flat flat", "1 1 flat flat"]), "anim-number", 7, 9),
    (_anim(["0 0 flat flat", "inf 1 flat flat"]), "anim-number", 8, 7),
    (_anim(["0 0 flat flat", "1e999 1 flat flat"]), "anim-number", 8, 7),
    (_anim(["1 0 flat flat", "0.5 1 flat flat"]), "anim-key-order", 8, 7),
    (_anim(["1 0 flat flat", "1 1 flat flat"]), "anim-key-order", 8, 7),
    (_anim(GOOD, ein="repeat"), "anim-extrapolation", 5, 17),
    (_anim([], k=0), "anim-empty", 4, 3),
    (_anim(GOOD, n=2), "anim-count", 3, 3),
    (_anim(GOOD, k=3), "anim-count", 9, 5),
    (_anim(GOOD, k=1), "anim-count", 8, 7),
    (_anim(["0 0 flat flat", "1 1 smoth flat"]), "anim-tangent", 8, 11),
    (_anim(GOOD) + "}\n", "anim-syntax", 12, 1),
    (_anim(GOOD).replace("range 0 2", "range 2 0"), "anim-range", 2, 3),
    (_anim(GOOD).replace("channel {", "channel 3 {"), "anim-channel-index", 4, 11),
    (_anim(GOOD).replace("numchannels 1", "numchannels -1"), "anim-count", 3, 15),
    (_anim(GOOD).replace("numchannels 1", "numchannels one"), "anim-number", 3, 15),
    (_anim(GOOD).replace("animation", "animaton"), "anim-syntax", 1, 1),
    (_anim(GOOD, k=10**15), "anim-count", 9, 5),
    ("", "anim-truncated", 1, 1),
    (_anim(GOOD)[:-3], "anim-truncated", 10, 4),
])
def test_bad_files_report_code_line_and_column(text, code, line, col):
    d = _error(text)
    assert (d.code, d.line, d.column) == (code, line, col), d.format()
    assert d.file == "bad.anim"
    assert d.format().startswith(f"bad.anim:{line}:{col}: error[{code}]")


def test_missing_file():
    with pytest.raises(FormatError) as err:
        graphrt.load_clip("/nonexistent/walk.anim")
    assert err.value.errors[0].code == "file-not-found"


@pytest.mark.parametrize("name", ANIMS)
def test_truncated_real_files_are_format_errors(name):
    text = open(shared_file(name), newline="").read()
    end = text.rindex("}")
    rng = random.Random(name)
    for cut in sorted(rng.sample(range(end), 60)) + [0, end]:
        with pytest.raises(FormatError) as err:
            parse_anim(text[:cut], name)
        d = err.value.errors[0]
        assert d.code.startswith("anim-") and d.line >= 1, d.format()


@pytest.mark.parametrize("name", ANIMS)
def test_corrupted_real_files_are_format_errors_or_parse(name):
    """Replace a random token by junk: never anything but a FormatError."""
    text = open(shared_file(name), newline="").read()
    words = text.split(" ")
    rng = random.Random(name + "junk")
    for _ in range(60):
        i = rng.randrange(len(words))
        junk = rng.choice(["x", "{", "}", "nan", "-", "1e400", "keys", "channel", ""])
        mutated = " ".join(words[:i] + [junk] + words[i + 1:])
        try:
            parse_anim(mutated, name)
        except FormatError as exc:
            assert exc.errors[0].code.startswith("anim-")
