"""The fused blend space of clips (graphrt.fast.fused): its one kernel gives exactly
what the per-op path gives (each clip sampled by `fast.sampling`, then
`fast.blend.weighted_pose`), declines what it does not cover, and the runtime uses it
only where it applies — with the same frames as the numpy reference either way.

numba is a test dependency: these tests fail, not skip, without it.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import numba  # noqa: F401  (a missing numba must fail these tests)

from conftest import shared_file
from node_rigs import mixed_layout, random_pose
from test_fast_sampling import key_times, probe_times, quat_tracks

import graphrt
from graphrt.clip import Interpolation as I
from graphrt.fast import blend as FB
from graphrt.fast import fused as FF
from graphrt.fast import sampling as FS
from graphrt.formats import gltf
from graphrt.pose import Pose
from graphrt.runtime import backend
from graphrt.runtime import evaluate as EV
from graphrt.runtime.layout import PoseLayout
from graphrt.sampling import QuatPack

DTYPES = [np.float64, np.float32]


def new_pose(layout: PoseLayout, batch: int, width: int, dtype) -> Pose:
    """A component-major pose of the layout's floats and `width` quaternion slots (the
    kernels read the slot count from the arrays)."""
    return Pose(np.zeros((batch, layout.num_floats), dtype),
                np.zeros((4, batch, width), dtype).transpose(1, 2, 0))


def per_op(layout: PoseLayout, groups, times, rest, e, used, heavy, dtype, clips=None, delta=None):
    """The unfused result: each clip sampled into a component-major pose (`clips`: real
    clips through `Clip.evaluate` with the numba kernels, plus root-motion `delta`; else
    quaternion `groups` over `rest` floats), then `weighted_pose`."""
    kk, batch = times.shape
    width = groups[0].width
    poses = []
    for k, group in enumerate(groups):
        pose = new_pose(layout, batch, width, dtype)
        if clips is not None:
            clips[k].evaluate(times[k], dtype=dtype, out=pose, kernels=backend.kernels_for("numba"))
            if delta is not None:
                pose.floats[:, layout.mover_columns] = delta[k]
        else:
            pose.floats[...] = rest[k]
            assert FS.sample_quat_group(group, times[k], pose.quats)
            if delta is not None and delta[k].any():
                pose.floats[:, layout.mover_columns] = delta[k]
        poses.append(pose)
    out = new_pose(layout, batch, width, dtype)
    assert FB.weighted_pose(layout, poses, e, used, heavy, out)
    return out


def random_coefficients(rng, batch: int, kk: int, dtype, live: int) -> tuple[np.ndarray, list[int], np.ndarray]:
    """(e, used, heavy) with `live` non-zero inputs per row (as a grid's corners), some
    rows dead (all zero), one input never used."""
    e = np.zeros((batch, kk))
    for r in range(batch):
        cols = rng.choice(kk - 1, size=min(live, kk - 1), replace=False)
        e[r, cols] = rng.uniform(0.05, 1.0, cols.size)
    e[::7] = 0.0                                         # dead rows
    e /= np.where(e.sum(axis=1, keepdims=True) > 0, e.sum(axis=1, keepdims=True), 1.0)
    used = [k for k in range(kk) if e[:, k].any()]
    return e.astype(dtype), used, np.argmax(e, axis=1)


def quats_only(groups, layout: PoseLayout, rng, dtype):
    """`clip_tables` of quaternion groups whose clips sample no floats (random rest values)."""
    rest = [random_pose(layout, 1, rng, dtype).floats[0].astype(np.float64) for _ in groups]
    tables = FF.clip_tables(groups, dtype, [(r, []) for r in rest])
    return tables, np.stack(rest).astype(dtype)


def no_delta(kk: int, batch: int) -> tuple[np.ndarray, np.ndarray]:
    return np.zeros((kk, batch, 6)), np.zeros(kk, dtype=bool)


@pytest.fixture(scope="module")
def crowd_path(tmp_path_factory):
    from graphrt.bench.reference import write_reference_graph
    return write_reference_graph(tmp_path_factory.mktemp("crowd"))


def fused_blends(path, dtype):
    """The crowd on numba: its layout and every fused blend space's (`_FusedBlend`, clips)."""
    g = graphrt.load(path, dtype=np.dtype(dtype), backend="numba")
    crowd = g.instantiate(4)
    out = []
    for sid in range(len(g.scopes)):
        plan = EV._fusion_plan(crowd._st, sid)
        if plan is not None:
            for fb in plan.blends.values():
                out.append((fb, [g.clips[g.players[int(p)].clip].clip for p in fb.players]))
    return g.layout, out


@pytest.mark.parametrize("dtype", DTYPES)
def test_fused_equals_per_op_on_the_crowd(crowd_path, dtype):
    """The gait (root motion, synced) and the 3×3 aim grid, with the tables the runtime
    builds: bit for bit the per-op result (each clip through `Clip.evaluate`)."""
    layout, blends = fused_blends(crowd_path, dtype)
    assert sorted(len(fb.players) for fb, _ in blends) == [3, 9]
    rng = np.random.default_rng(3)
    batch = 300
    for fb, clips in blends:
        kk = len(clips)
        groups = [c._plan(np.dtype(dtype)).quat_pack.groups[0] for c in clips]
        times = np.stack([probe_times(np.array([c.start, c.end]), rng, batch)[:batch] for c in clips])
        times = np.stack([c.wrap_times(np.clip(t, -10.0, 10.0)) for c, t in zip(clips, times)])  # source times
        delta = rng.normal(size=(kk, batch, 6)) * fb.has_delta[:, None, None]
        e, used, heavy = random_coefficients(rng, batch, kk, dtype, live=4 if kk == 9 else 2)
        out = layout.new_pose(batch, dtype)
        assert FF.weighted_clips(layout, fb.tables, times, delta, fb.has_delta, e, used, heavy, out)
        want = per_op(layout, groups, times, None, e, used, heavy, dtype, clips=clips,
                      delta=delta if fb.has_delta.any() else None)
        # The same arithmetic in the same order: bit for bit.
        np.testing.assert_array_equal(out.floats, want.floats)
        np.testing.assert_array_equal(out.quats, want.quats)
        dead = ~(e > 0).any(axis=1)
        assert dead.any()
        np.testing.assert_array_equal(out.quats[dead][..., 0], 1.0)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("kind", ["uniform", "irregular"])
def test_fused_equals_per_op_on_random_tracks(dtype, kind):
    """Clips of different key counts and spacings (uniform search and binary search),
    times before, at and after the keys, equal and antipodal keys; floats by kind."""
    rng = np.random.default_rng(11)
    width = 5
    layout = mixed_layout()
    groups = [QuatPack.build(quat_tracks(key_times(kind, k, rng), I.LINEAR, width, rng), dtype=dtype).groups[0]
              for k in (2, 5, 31)]
    tables, rest = quats_only(groups, layout, rng, dtype)
    batch = 120
    times = np.stack([probe_times(np.asarray(g.segments.times), rng, batch)[:batch] for g in groups])
    e, used, heavy = random_coefficients(rng, batch, 3, dtype, live=2)
    out = new_pose(layout, batch, width, dtype)
    delta, has_delta = no_delta(3, batch)
    delta[1] = rng.normal(size=(batch, 6))          # a root-motion clip: its mover columns
    has_delta[1] = True
    assert FF.weighted_clips(layout, tables, times, delta, has_delta, e, used, heavy, out)
    want = per_op(layout, groups, times, rest, e, used, heavy, dtype, delta=delta)
    np.testing.assert_array_equal(out.floats, want.floats)
    assert np.abs(out.floats[:, layout.mover_columns]).max() > 0.1
    np.testing.assert_array_equal(out.quats, want.quats)


@pytest.mark.parametrize("dtype", DTYPES)
def test_fused_on_a_real_clip(dtype):
    """A real glTF clip's rotation tracks (Fox: its LINEAR group of the most slots) as
    three clips sampled at different times."""
    path = shared_file("gltf/Fox.glb")
    clip = gltf.load_clip(path, animation=1)
    pack = clip._plan(np.dtype(dtype)).quat_pack
    group = max((g for g in pack.groups if g.interpolation is I.LINEAR), key=lambda g: g.width)
    layout = mixed_layout()
    rng = np.random.default_rng(5)
    batch = 200
    groups = [group] * 3
    tables, rest = quats_only(groups, layout, rng, dtype)
    span = np.asarray(group.segments.times)
    times = rng.uniform(span[0], span[-1], size=(3, batch))
    e, used, heavy = random_coefficients(rng, batch, 3, dtype, live=2)
    out = new_pose(layout, batch, group.width, dtype)
    assert FF.weighted_clips(layout, tables, times, *no_delta(3, batch), e, used, heavy, out)
    want = per_op(layout, groups, times, rest, e, used, heavy, dtype)
    np.testing.assert_array_equal(out.quats, want.quats)
    assert np.abs(np.linalg.norm(out.quats[(e > 0).any(axis=1)], axis=-1) - 1).max() < 1e-5


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("partial", [False, True])
def test_weighted_clips_into_a_combine_equals_weighted_then_combine(dtype, partial):
    """With a `mask`, the kernel computes the mean on the mask's columns only (tables cut
    by `mask_tables`) and combines it into rows `rows` of a larger result that holds the
    base: the same values as the whole mean (rest pose on dead rows) copied in, or
    dissolved in by `fast.blend.combine_part` where alpha > 0 — dead rows, alpha 0 and 1
    and angle / scale columns included."""
    from graphrt.runtime.layout import MaskIndices
    rng = np.random.default_rng(21)
    layout = mixed_layout()
    width = layout.num_quats
    groups = [QuatPack.build(quat_tracks(key_times(kind, k, rng), I.LINEAR, width, rng), dtype=dtype).groups[0]
              for kind, k in (("uniform", 2), ("irregular", 5), ("uniform", 31))]
    tables, rest = quats_only(groups, layout, rng, dtype)
    mask = MaskIndices(np.array([1, 3, 4, 9, 10]), np.array([0, 2, 3]))      # linear, angle, scale; two slot runs
    masked = FF.clip_tables(groups, dtype, [(r.astype(np.float64), []) for r in rest], slots=mask.quats)
    batch, size = 90, 130
    times = np.stack([probe_times(np.asarray(g.segments.times), rng, batch)[:batch] for g in groups])
    e, used, heavy = random_coefficients(rng, batch, 3, dtype, live=2)
    dead = ~(e > 0).any(axis=1)
    delta, has_delta = no_delta(3, batch)
    rows = np.sort(rng.choice(size, batch, replace=False)).astype(np.intp)
    base = random_pose(layout, size, rng, dtype)
    result = new_pose(layout, size, width, dtype)
    result.floats[...], result.quats[...] = base.floats, base.quats
    # The reference: the whole mean on the batch's rows, rest pose where dead …
    whole = new_pose(layout, batch, width, dtype)
    assert FF.weighted_clips(layout, tables, times, delta, has_delta, e, used, heavy, whole)
    c = layout.constants(np.dtype(dtype))
    whole.floats[dead], whole.quats[dead] = c["rest_floats"], c["rest_quats"].astype(dtype)
    want = new_pose(layout, size, width, dtype)
    want.floats[...], want.quats[...] = base.floats, base.quats
    if partial:
        # … dissolved in by alpha (0 off the batch's rows and on some of them, 1 on others)
        alpha = np.zeros(size, dtype=dtype)
        alpha[rows] = np.where(rng.random(batch) < 0.2, 0.0, np.where(rng.random(batch) < 0.2, 1.0,
                                                                        rng.uniform(0, 1, batch)))
        alpha[rows[dead][:3]] = 0.5                      # dead rows dissolve towards the rest pose
        part = new_pose(layout, size, width, dtype)
        part.floats[rows], part.quats[rows] = whole.floats, whole.quats
        assert FB.combine_part(layout, want, part, mask.floats, mask.quats, alpha)
    else:
        # … or copied in
        alpha = None
        want.floats[rows[:, None], mask.floats] = whole.floats[:, mask.floats]
        want.quats[rows[:, None], mask.quats] = whole.quats[:, mask.quats]
    assert FF.weighted_clips(layout, masked, times, delta, has_delta, e, used, heavy, result, mask=mask,
                             rows=rows, alpha=alpha, dead=dead)
    np.testing.assert_array_equal(result.floats, want.floats)
    np.testing.assert_array_equal(result.quats, want.quats)
    assert (result.quats != base.quats).any(axis=(1, 2)).sum() >= batch // 2
    # The mask's kernel declines what it does not cover: the whole tables, rows out of range.
    assert not FF.weighted_clips(layout, tables, times, delta, has_delta, e, used, heavy, result, mask=mask,
                                 rows=rows, alpha=alpha, dead=dead)
    bad = rows.copy()
    bad[-1] = size
    assert not FF.weighted_clips(layout, masked, times, delta, has_delta, e, used, heavy, result, mask=mask,
                                 rows=bad, alpha=alpha, dead=dead)
    # … tables cut to another mask of as many slots (they would give that mask's joints
    # here), and cut tables without a mask
    before = result.quats.copy()
    other = MaskIndices(mask.floats, np.array([0, 1, 3]))
    assert FF.clip_tables(groups, dtype, [(r.astype(np.float64), []) for r in rest], slots=other.quats) is not None
    assert not FF.weighted_clips(layout, FF.mask_tables(tables, other.quats), times, delta, has_delta, e, used,
                                 heavy, result, mask=mask, rows=rows, alpha=alpha, dead=dead)
    assert not FF.weighted_clips(layout, masked, times, delta, has_delta, e, used, heavy, result, mask=other,
                                 rows=rows, alpha=alpha, dead=dead)
    np.testing.assert_array_equal(result.quats, before)
    same = MaskIndices(mask.floats, mask.quats.copy())            # equal slots, another array: taken
    assert FF.weighted_clips(layout, masked, times, delta, has_delta, e, used, heavy, result, mask=same,
                             rows=rows, alpha=alpha, dead=dead)
    if not partial:                                              # (a copy again: the same values)
        np.testing.assert_array_equal(result.quats, want.quats)
    narrow = new_pose(layout, batch, 3, dtype)
    assert not FF.weighted_clips(layout, masked, times, delta, has_delta, e, used, heavy, narrow)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("partial", [False, True])
def test_the_mask_kernel_samples_float_groups(dtype, partial):
    """The mask kernel's float half with sampled float groups (a LINEAR group and a
    constant one per clip, on masked and unmasked columns of linear and angle kind): the
    masked columns are those of the whole mean (the unmasked kernel, rest values on dead
    rows) copied in or dissolved in by alpha, bit for bit; unmasked columns keep the
    base; and the whole mean's floats are numpy's (`blend.weighted` of the clips' floats
    sampled by `graphrt.sampling`)."""
    from graphrt.runtime import blend as RB
    from graphrt.runtime.layout import MaskIndices
    from graphrt.sampling import FloatPack
    from test_fast_sampling import float_tracks
    rng = np.random.default_rng(33)
    layout = mixed_layout()
    width, m = layout.num_quats, layout.num_floats
    groups = [QuatPack.build(quat_tracks(key_times(kind, k, rng), I.LINEAR, width, rng), dtype=dtype).groups[0]
              for kind, k in (("uniform", 3), ("irregular", 6), ("uniform", 31))]
    mask = MaskIndices(np.array([1, 3, 4, 9, 10]), np.array([0, 2, 3]))
    lin_cols, const_cols = np.array([1, 4, 6]), np.array([10, 2])        # masked and unmasked columns
    floats, samplers = [], []
    for k in range(3):
        rest = random_pose(layout, 1, rng, dtype).floats[0].astype(np.float64)
        keys = key_times("irregular" if k == 1 else "uniform", 4 + 3 * k, rng)
        lin = FloatPack.build(float_tracks(keys, I.LINEAR, 3, rng), dtype=dtype)
        const = FloatPack.build(float_tracks(keys[:1], I.LINEAR, 2, rng), dtype=dtype)
        floats.append((rest, [(lin.groups[0], lin_cols), (const.groups[0], const_cols)]))
        samplers.append((rest, lin, const))
    tables = FF.clip_tables(groups, dtype, floats)
    masked = FF.clip_tables(groups, dtype, floats, slots=mask.quats)
    assert tables is not None and masked is not None
    batch, size = 80, 110
    times = np.stack([probe_times(np.asarray(g.segments.times), rng, batch)[:batch] for g in groups])
    e, used, heavy = random_coefficients(rng, batch, 3, dtype, live=2)
    dead = ~(e > 0).any(axis=1)
    delta, has_delta = no_delta(3, batch)
    whole = new_pose(layout, batch, width, dtype)
    assert FF.weighted_clips(layout, tables, times, delta, has_delta, e, used, heavy, whole)
    # numba against numpy: the clips' floats sampled by graphrt.sampling, then blend.weighted
    poses = []
    for k, (rest, lin, const) in enumerate(samplers):
        f = np.tile(rest.astype(dtype), (batch, 1))
        f[:, lin_cols] = lin.sample(times[k])
        f[:, const_cols] = const.sample(times[k])
        poses.append(Pose(f, np.tile(np.array([1.0, 0, 0, 0], dtype=dtype), (batch, width, 1))))
    want_w, _ = RB.weighted(layout, poses, np.ones((batch, 3)), e.astype(np.float64))
    live = ~dead
    tol = dict(rtol=1e-12, atol=1e-12) if np.dtype(dtype) == np.float64 else dict(rtol=2e-6, atol=2e-5)
    np.testing.assert_allclose(whole.floats[live], want_w.floats[live], **tol)
    assert np.ptp(whole.floats[live][:, lin_cols], axis=0).min() > 0.01     # really sampled, not constant
    # the mask kernel against the whole mean combined in
    c = layout.constants(np.dtype(dtype))
    whole.floats[dead], whole.quats[dead] = c["rest_floats"], c["rest_quats"].astype(dtype)
    rows = np.sort(rng.choice(size, batch, replace=False)).astype(np.intp)
    base = random_pose(layout, size, rng, dtype)
    result = new_pose(layout, size, width, dtype)
    result.floats[...], result.quats[...] = base.floats, base.quats
    want = new_pose(layout, size, width, dtype)
    want.floats[...], want.quats[...] = base.floats, base.quats
    alpha = None
    if partial:
        alpha = np.zeros(size, dtype=dtype)
        alpha[rows] = np.where(rng.random(batch) < 0.2, 1.0, rng.uniform(0, 1, batch))
        part = new_pose(layout, size, width, dtype)
        part.floats[rows], part.quats[rows] = whole.floats, whole.quats
        assert FB.combine_part(layout, want, part, mask.floats, mask.quats, alpha)
    else:
        want.floats[rows[:, None], mask.floats] = whole.floats[:, mask.floats]
        want.quats[rows[:, None], mask.quats] = whole.quats[:, mask.quats]
    assert FF.weighted_clips(layout, masked, times, delta, has_delta, e, used, heavy, result, mask=mask,
                             rows=rows, alpha=alpha, dead=dead)
    np.testing.assert_array_equal(result.floats, want.floats)
    np.testing.assert_array_equal(result.quats, want.quats)
    unmasked = np.setdiff1d(np.arange(m), mask.floats)
    np.testing.assert_array_equal(result.floats[:, unmasked], base.floats[:, unmasked])


def test_clip_tables_decline_what_the_kernel_does_not_cover():
    rng = np.random.default_rng(0)
    times = key_times("uniform", 6, rng)
    linear = QuatPack.build(quat_tracks(times, I.LINEAR, 3, rng)).groups[0]
    step = QuatPack.build(quat_tracks(times, I.STEP, 3, rng)).groups[0]
    cubic = QuatPack.build(quat_tracks(times, I.CUBICSPLINE, 3, rng)).groups[0]
    narrow = QuatPack.build(quat_tracks(times, I.LINEAR, 2, rng)).groups[0]
    one_key = QuatPack.build(quat_tracks(times[:1], I.LINEAR, 3, rng)).groups[0]
    assert FF.clip_tables([linear, linear], np.float64) is not None
    for groups in ([linear, step], [cubic], [linear, narrow], [one_key], []):
        assert FF.clip_tables(groups, np.float64) is None
    assert FF.clip_tables([linear], np.float32) is None          # tables are float64
    # Floats: only a LINEAR group (or none) over the rest values.
    from graphrt.sampling import FloatPack
    from test_fast_sampling import float_tracks
    rest = np.zeros(4)
    f_step = FloatPack.build(float_tracks(times, I.STEP, 2, rng)).groups[0]
    f_linear = FloatPack.build(float_tracks(times, I.LINEAR, 2, rng)).groups[0]
    cols = np.array([0, 2])
    f_const = FloatPack.build(float_tracks(times[:1], I.LINEAR, 2, rng)).groups[0]
    assert FF.clip_tables([linear], np.float64, [(rest, [(f_linear, cols), (f_const, cols + 1)])]) is not None
    assert FF.clip_tables([linear], np.float64, [(rest, [(f_step, cols)])]) is None
    assert FF.clip_tables([linear, linear], np.float64, [(rest, []), (np.zeros(3), [])]) is None


def test_weighted_clips_declines_bad_arguments():
    layout = mixed_layout()
    rng = np.random.default_rng(1)
    group = QuatPack.build(quat_tracks(key_times("uniform", 6, rng), I.LINEAR, layout.num_quats, rng)).groups[0]
    tables, _ = quats_only([group, group], layout, rng, np.float64)
    batch = 4
    times = np.zeros((2, batch))
    delta, has_delta = no_delta(2, batch)
    e, used, heavy = random_coefficients(rng, batch, 2, np.float64, live=1)
    out = layout.new_pose(batch, np.float64)
    out.quats[...] = 7.0
    bad = [dict(e=e.astype(np.float32)), dict(times=times[:1]), dict(delta=delta[:, :, :3], has_delta=np.ones(2, dtype=bool)),
           dict(heavy=heavy.astype(float)), dict(used=[]), dict(times=times.astype(np.float32)),
           dict(has_delta=has_delta[:1])]
    for change in bad:
        a = dict(times=times, delta=delta, has_delta=has_delta, e=e, used=used, heavy=heavy) | change
        assert FF.weighted_clips(layout, tables, a["times"], a["delta"], a["has_delta"], a["e"], a["used"],
                                 a["heavy"], out) is False
        assert np.all(out.quats == 7.0)


# -- in the runtime -------------------------------------------------------------------------

def test_the_crowd_fuses_its_gait_and_aim(crowd_path):
    g = graphrt.load(crowd_path, backend="numba")
    crowd = g.instantiate(16)
    crowd.update(1 / 60)
    st = crowd._st
    fused = {}
    for sid, scope in enumerate(g.scopes):
        plan = EV._fusion_plan(st, sid)
        if plan is not None:
            fused.update({scope.ops[i].name: len(scope.ops[i].inputs) for i in plan.blends})
    assert sorted(fused.values()) == [3, 9], fused
    # numpy has no fused kernel: the reference path runs there.
    ref = graphrt.load(crowd_path, backend="numpy").instantiate(4)
    assert all(EV._fusion_plan(ref._st, sid) is None for sid in range(len(g.scopes)))


def root_motion_crowd(crowd_path):
    """The crowd with walk and run extracting root motion (constant and LINEAR float
    groups, mover deltas) and the mover following it."""
    from graphrt.bench.reference import reference_document
    doc = reference_document()
    for gait in ("walk", "run"):
        head = f"{gait}: {{source: crowd.gltf, animation: {gait}, "
        start = doc.index(head)
        end = doc.index("}}", start) + 1
        doc = doc[:end] + ", root_motion: extract" + doc[end:]
    doc = doc.replace("mover:\n", "mover:\n  root_motion: true\n", 1)
    path = crowd_path.parent / "root_motion.yaml"
    path.write_text(doc)
    return path


@pytest.mark.parametrize("dtype", DTYPES)
def test_root_motion_gait_fuses_and_matches_numpy(crowd_path, dtype):
    from graphrt.bench.workload import CrowdHost, Workload
    path = root_motion_crowd(crowd_path)
    frames = {}
    for name in ("numpy", "numba"):
        g = graphrt.load(path, dtype=np.dtype(dtype), backend=name)
        crowd = g.instantiate(40)
        host = CrowdHost(crowd, Workload.build(40, 120, seed=6))
        out = []
        for k in range(120):
            host.apply(k)
            f = crowd.update(1 / 60)
            out.append((f.pose.floats, f.pose.quats, f.mover))
        frames[name] = out
        if name == "numba":
            plans = [EV._fusion_plan(crowd._st, sid) for sid in range(len(g.scopes))]
            deltas = [fb.has_delta.tolist() for p in plans if p for fb in p.blends.values()]
            assert [False, True, True] in deltas, deltas       # idle, walk, run
    tol = 1e-12 if np.dtype(dtype) == np.float64 else 4e-6
    for (f0, q0, m0), (f1, q1, m1) in zip(frames["numpy"], frames["numba"]):
        np.testing.assert_allclose(f1, f0, rtol=tol, atol=tol)
        np.testing.assert_allclose(q1, q0, rtol=0, atol=tol)
        np.testing.assert_allclose(m1, m0, rtol=tol, atol=tol)
    assert np.abs(frames["numba"][-1][2][:, :3, 3]).max() > 0.1, "the crowd moved"


@pytest.mark.parametrize("dtype", DTYPES)
def test_a_declining_kernel_gives_the_same_frames(monkeypatch, crowd_path, dtype):
    """If `weighted_clips` declines at run time, the per-op fallback samples the clips
    after all: the frames are those of the fused run."""
    from graphrt.bench.workload import CrowdHost, Workload

    def run():
        g = graphrt.load(crowd_path, dtype=np.dtype(dtype), backend="numba")
        crowd = g.instantiate(48)
        host = CrowdHost(crowd, Workload.build(48, 90, seed=4))
        frames = []
        for k in range(90):
            host.apply(k)
            f = crowd.update(1 / 60)
            frames.append((f.pose.floats, f.pose.quats))
        return frames

    fused = run()
    real = backend.kernels_for("numba")
    fields = {f: getattr(real, f) for f in backend.Kernels.__dataclass_fields__ if f != "name"}
    fields["weighted_clips"] = lambda *args, **kwargs: False
    monkeypatch.setitem(backend._LOADED, "numba", backend.Kernels("numba", **fields))
    declined = run()
    for (f0, q0), (f1, q1) in zip(fused, declined):
        np.testing.assert_array_equal(f1, f0)
        np.testing.assert_array_equal(q1, q0)


# -- fused against per-op runs of the same document -------------------------------------------

def _variant(crowd_path: Path, name: str) -> Path:
    """The crowd with players and clips the fused path must treat as the per-op path does."""
    from graphrt.bench.reference import reference_document
    d = reference_document()
    if name == "stop_hold":             # an unsynced gait whose players stop, hold, run fast
        d = d.replace("        sync: true\n", "")
        d = d.replace("idle_p: {type: clip, clip: idle}", "idle_p: {type: clip, clip: idle, end: stop}")
        d = d.replace("walk_p: {type: clip, clip: walk}", "walk_p: {type: clip, clip: walk, end: hold}")
        d = d.replace("run_p: {type: clip, clip: run}", "run_p: {type: clip, clip: run, end: stop, rate: 1.7}")
    elif name == "aim_stop":            # aim corners that stop: weight 0 on some rows
        for i in ("00", "11", "22"):
            d = d.replace(f"aim_{i}_p: {{type: clip, clip: aim_{i}}}",
                          f"aim_{i}_p: {{type: clip, clip: aim_{i}, end: stop, rate: 3.0}}")
    elif name == "cuts":                # clips cut to odd ranges (cycle wrap inside the range)
        for i, (a, b) in zip(("00", "01", "12", "21"), ((0.1, 0.7333), (0.0, 0.3), (0.25, 0.2500001), (0.3, 0.9))):
            d = d.replace(f"aim_{i}: {{source: crowd.gltf, animation: aim_{i}}}",
                          f"aim_{i}: {{source: crowd.gltf, animation: aim_{i}, range: [{a}, {b}]}}")
        d = d.replace("walk: {source: crowd.gltf, animation: walk,", "walk: {source: crowd.gltf, animation: walk, range: [0.05, 0.6123],")
    elif name == "aim_weight":          # a partial combine: the aim grid runs on some rows only
        d = d.replace("parts: [{input: aim, mask: upper}]", "parts: [{input: aim, mask: upper, weight: aim_w}]")
        d = d.replace("  aim_y: {type: float", "  aim_w: {type: float, default: 1.0, min: 0.0, max: 1.0}\n  aim_y: {type: float")
    elif name == "aim_half":            # a constant partial combine: α = 0.6 on every row
        d = d.replace("parts: [{input: aim, mask: upper}]", "parts: [{input: aim, mask: upper, weight: 0.6}]")
    elif name == "aim_weight_stop":     # a partial combine of a grid whose corners stop
        d = d.replace("parts: [{input: aim, mask: upper}]", "parts: [{input: aim, mask: upper, weight: aim_w}]")
        d = d.replace("  aim_y: {type: float", "  aim_w: {type: float, default: 1.0, min: 0.0, max: 1.0}\n  aim_y: {type: float")
        for i in ("00", "02", "11", "20", "22"):
            d = d.replace(f"aim_{i}_p: {{type: clip, clip: aim_{i}}}",
                          f"aim_{i}_p: {{type: clip, clip: aim_{i}, end: stop, rate: 2.5}}")
    elif name == "shared":              # a player read twice: that blend space is not fused
        d = d.replace("- {at: [1, 1], input: aim_22_p}", "- {at: [1, 1], input: aim_00_p}")
    elif name == "aim_read_twice":      # the grid read by its combine and by a dissolve
        d = d.replace("output: aimed\n", "  mixed: {type: dissolve, a: aimed, b: aim, t: 0.5}\noutput: mixed\n")
    elif name == "two_masks":           # the grid in two combines, masks of equal size
        d = d.replace("    upper: ['spine_02/**']\n",
                      "    upper: ['spine_02/**']\n    lefty: ['hand_l/**']\n    righty: ['hand_r/**']\n")
        d = d.replace("    parts: [{input: aim, mask: upper}]\noutput: aimed\n",
                      "    parts: [{input: aim, mask: lefty}]\n  aimed2:\n    type: combine\n    base: aimed\n"
                      "    parts: [{input: aim, mask: righty}]\noutput: aimed2\n")
    path = crowd_path.parent / f"variant_{name}.yaml"
    path.write_text(d)
    return path


def _numba_frames(path, dtype, fused: bool, monkeypatch, n: int = 64, frames: int = 120, direct: bool = True,
                  calls: list | None = None):
    """Frames of a numba run: `fused` False takes the per-op path (players sampled
    apart); `direct` False makes `weighted_clips` decline a combine's mask (the blend
    space's whole pose is computed and combined instead). `calls` collects the masks
    `weighted_clips` was asked to combine."""
    real = backend.kernels_for("numba")
    fields = {f: getattr(real, f) for f in backend.Kernels.__dataclass_fields__ if f != "name"}
    if not fused:
        fields["weighted_clips"] = None            # the per-op path: players sampled apart
    else:
        def weighted_clips(*args, mask=None, **kwargs):
            if mask is not None:
                if calls is not None:
                    calls.append(kwargs["alpha"] is None)
                if not direct:
                    return False
            return real.weighted_clips(*args, mask=mask, **kwargs)
        fields["weighted_clips"] = weighted_clips
    monkeypatch.setitem(backend._LOADED, "numba", backend.Kernels("numba", **fields))
    g = graphrt.load(path, dtype=np.dtype(dtype), backend="numba")
    crowd = g.instantiate(n, seed=1)
    rng = np.random.default_rng(3)
    out = []
    for k in range(frames):
        if k % 20 == 0:
            crowd.set("speed", np.where(rng.random(n) < 0.3, 0.0, rng.uniform(0.0, 3.5, n)))
            crowd.set("aim_x", rng.uniform(-1, 1, n))
            crowd.set("aim_y", rng.uniform(-1, 1, n))
            if "aim_w" in g.parameters.names:
                crowd.set("aim_w", np.where(rng.random(n) < 0.5, 0.0, rng.uniform(0.0, 1.0, n)))
        f = crowd.update(1 / 60)
        out.append((f.pose.floats.copy(), np.array(f.pose.quats)))
    plans = [EV._fusion_plan(crowd._st, sid) for sid in range(len(g.scopes))]
    return out, sum(len(p.blends) for p in plans if p)


VARIANTS = ["stop_hold", "aim_stop", "cuts", "aim_weight", "aim_half", "aim_weight_stop", "shared",
            "aim_read_twice", "two_masks"]
NOT_DIRECT = ("shared", "aim_read_twice", "two_masks")
"""Variants whose aim grid is not combined straight into a base: a shared player (the grid
is not fused), or a grid that something besides its one combine reads."""


@pytest.mark.parametrize("name", VARIANTS)
@pytest.mark.parametrize("dtype", DTYPES)
def test_fused_runs_equal_per_op_runs(crowd_path, monkeypatch, name, dtype):
    """`_fused_inputs` re-derives what the players would give (clip times, cycle wraps,
    stop weights), and the aim grid writes its mask straight into the combine's base —
    copied, or (a combine weight below 1, stopped corners, rows where the grid is pruned
    because the weight is 0) dissolved in: the whole run equals the per-op run bit for
    bit."""
    path = _variant(crowd_path, name)
    calls: list = []
    fused, n_fused = _numba_frames(path, dtype, True, monkeypatch, calls=calls)
    per_op, n_none = _numba_frames(path, dtype, False, monkeypatch)
    assert n_none == 0 and n_fused == (1 if name == "shared" else 2)
    if name in NOT_DIRECT:
        assert not calls                           # combined from the grid's own pose
    else:
        assert len(calls) == 120                   # the grid combined itself every frame
        partial = name in ("aim_weight", "aim_half", "aim_weight_stop")
        assert (not all(calls)) if partial else all(calls), calls
    for k, ((f0, q0), (f1, q1)) in enumerate(zip(per_op, fused)):
        np.testing.assert_array_equal(f1, f0, err_msg=f"frame {k}")
        np.testing.assert_array_equal(q1, q0, err_msg=f"frame {k}")


@pytest.mark.parametrize("name", ["aim_weight", "aim_weight_stop", "cuts"])
@pytest.mark.parametrize("dtype", DTYPES)
def test_a_declining_combine_kernel_gives_the_same_frames(crowd_path, monkeypatch, name, dtype):
    """If `weighted_clips` declines a combine's mask, the blend space's whole pose is
    computed (on its rows only) and combined as before: the frames are equal."""
    path = _variant(crowd_path, name)
    calls: list = []
    direct, _ = _numba_frames(path, dtype, True, monkeypatch, frames=60)
    declined, _ = _numba_frames(path, dtype, True, monkeypatch, frames=60, direct=False, calls=calls)
    assert len(calls) == 60
    for k, ((f0, q0), (f1, q1)) in enumerate(zip(direct, declined)):
        np.testing.assert_array_equal(f1, f0, err_msg=f"frame {k}")
        np.testing.assert_array_equal(q1, q0, err_msg=f"frame {k}")


@pytest.mark.parametrize("dtype", DTYPES)
def test_a_grid_that_is_the_output_is_not_combined_straight_into_an_unread_combine(crowd_path, monkeypatch, dtype):
    """`output: aim` leaves the combine `aimed` unread; without pruning it still runs, and
    the grid — read by the combine and as the output — must build its own pose."""
    from graphrt.bench.reference import reference_document
    path = crowd_path.parent / "variant_output_is_part.yaml"
    path.write_text(reference_document().replace("output: aimed\n", "output: aim\n"))
    frames = {}
    for be in ("numpy", "numba"):
        crowd = graphrt.load(path, dtype=np.dtype(dtype), backend=be).instantiate(4, prune=False)
        crowd.set("aim_x", np.array([-1.0, -0.3, 0.4, 1.0]))
        crowd.set("aim_y", np.array([0.5, -0.8, 0.0, 0.9]))
        frames[be] = [np.array(crowd.update(1 / 60).pose.quats) for _ in range(5)]
    tol = 1e-12 if np.dtype(dtype) == np.float64 else 4e-6
    for a, b in zip(frames["numpy"], frames["numba"]):
        np.testing.assert_allclose(b, a, rtol=0, atol=tol)


# -- the weight rules in one pass (fast.fused.blend_plan) -------------------------------------

@pytest.mark.parametrize("dtype", DTYPES)
def test_blend_plan_equals_the_numpy_steps(dtype):
    """`blend_plan` gives `evaluate._fused_inputs`' times and weights and
    `blend.weight_plan`'s rules bit for bit: looping players on clips that do not cycle,
    stopping players (done on some rows), cycling clips, zero coefficients, rows out of
    order, dead rows; None where a cycling clip's time lies outside its range."""
    from graphrt.runtime import blend as RB
    rng = np.random.default_rng(21)
    kk, count, m = 5, 40, 17
    players = np.array([3, 0, 4, 1, 6], dtype=np.intp)
    start = np.array([0.0, 0.25, 0.1, 0.0, 1.5])
    end = np.array([1.0, 0.9, 0.1, 2.0, 2.75])
    duration = end - start
    cycle = np.array([True, True, True, False, False])
    loops = np.array([False, False, False, True, True])
    stops = np.array([False, True, False, True, False])
    p_time = np.zeros((8, count))
    for k, pid in enumerate(players):
        p_time[pid] = rng.uniform(0.0, duration[k], count)
    p_loops = rng.integers(0, 4, size=(8, count))
    p_done = rng.random((8, count)) < 0.3
    rows = rng.permutation(count)[:m].astype(np.intp)
    coeffs = rng.random((m, kk))
    coeffs[coeffs < 0.35] = 0.0
    coeffs[4] = 0.0                                   # a dead row
    coeffs[:, 2] = 0.0                                # an unused input
    nz = coeffs != 0
    hit = FF.blend_plan(p_time, p_loops, p_done, players, rows, start, end, duration, cycle, loops, stops,
                        coeffs, nz, dtype)
    assert hit is not None
    times, ws, ef, out_w, dead, used, heavy = hit
    fb = EV._FusedBlend(None, players, stops, start, end, duration, cycle, loops, np.zeros(kk, dtype=bool),
                        True, True, True, False)

    class _State:                                     # what `_fused_inputs` reads
        pass
    st = _State()
    st.p_time, st.p_loops, st.p_done, st.p_delta = p_time, p_loops, p_done, {}
    t0, w0, _ = EV._fused_inputs(st, fb, rows)
    ws0 = w0.T * nz
    want = RB.weight_plan(coeffs, ws0, dtype)
    np.testing.assert_array_equal(times, t0)
    np.testing.assert_array_equal(ws, ws0)
    for got, exp in zip((ef, out_w, dead), want[:3]):
        assert got.dtype == exp.dtype
        np.testing.assert_array_equal(got, exp)
    assert used == want[3] == [0, 1, 3, 4]
    np.testing.assert_array_equal(heavy, want[4])
    assert dead[4] and not dead.all()
    assert (ws[:, 1] == 0).any() and (ws[:, 1] == 1).any()   # the stopping player, done on some rows
    # a cycling clip outside its range: left to numpy's wrap
    p_time[players[0], rows[3]] = 1.25
    assert FF.blend_plan(p_time, p_loops, p_done, players, rows, start, end, duration, cycle, loops, stops,
                         coeffs, nz, dtype) is None
    # kinds it does not take
    assert FF.blend_plan(p_time, p_loops, p_done, players, rows.astype(np.int32), start, end, duration, cycle,
                         loops, stops, coeffs, nz, dtype) is None
    assert FF.blend_plan(p_time, p_loops, p_done, players, rows, start, end, duration, cycle, loops, stops,
                         coeffs, nz.astype(np.float64), dtype) is None


@pytest.mark.parametrize("name", ["stop_hold", "cuts"])
def test_runs_with_the_compiled_plan_equal_runs_without(crowd_path, monkeypatch, name):
    """The crowd variants whose players stop, hold and loop and whose clips are cut (so
    cycle wraps happen): the same frames with `FUSED_PLAN` off."""
    path = _variant(crowd_path, name)
    on, _ = _numba_frames(path, np.float64, True, monkeypatch, frames=80)
    monkeypatch.setattr(EV, "FUSED_PLAN", False)
    off, _ = _numba_frames(path, np.float64, True, monkeypatch, frames=80)
    for k, ((f0, q0), (f1, q1)) in enumerate(zip(off, on)):
        np.testing.assert_array_equal(f1, f0, err_msg=f"frame {k}")
        np.testing.assert_array_equal(q1, q0, err_msg=f"frame {k}")
