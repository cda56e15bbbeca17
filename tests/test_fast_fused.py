"""The fused blend space of clips (graphrt.fast.fused): its one kernel gives exactly
what the per-op path gives (each clip sampled by `fast.sampling`, then
`fast.blend.weighted_pose`), declines what it does not cover, and the runtime uses it
only where it applies — with the same frames as the numpy reference either way.

numba is a test dependency: these tests fail, not skip, without it.
"""
from __future__ import annotations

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


def random_floats(layout: PoseLayout, kk: int, batch: int, rng, dtype) -> np.ndarray:
    """(K, B, M) floats by kind: the angle and scale rules of the mean are exercised."""
    return np.stack([random_pose(layout, batch, rng, dtype).floats for _ in range(kk)])


def per_op(layout: PoseLayout, groups, times, floats, e, used, heavy, dtype):
    """The unfused result: each clip sampled into a component-major pose, then the mean."""
    kk, batch = times.shape
    width = groups[0].width
    poses = []
    for k, group in enumerate(groups):
        pose = new_pose(layout, batch, width, dtype)
        pose.floats[...] = floats[k]
        assert FS.sample_quat_group(group, times[k], pose.quats)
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


@pytest.fixture(scope="module")
def crowd_path(tmp_path_factory):
    from graphrt.bench.reference import write_reference_graph
    return write_reference_graph(tmp_path_factory.mktemp("crowd"))


def crowd_groups(path, dtype):
    """The crowd graph's layout and the quaternion groups of its nine aim clips."""
    g = graphrt.load(path, dtype=dtype)
    names = [f"aim_{a}{b}" for a in range(3) for b in range(3)]
    clips = {c.name: c.clip for c in g.clips}
    return g.layout, [clips[n]._plan(np.dtype(dtype)).quat_pack.groups[0] for n in names]


@pytest.mark.parametrize("dtype", DTYPES)
def test_fused_equals_per_op_on_the_aim_grid(crowd_path, dtype):
    layout, groups = crowd_groups(crowd_path, dtype)
    rng = np.random.default_rng(3)
    batch, kk = 300, len(groups)
    tables = FF.clip_tables(groups, dtype)
    assert tables is not None and tables.q0.shape[1:] == (4, layout.num_quats)
    times = np.stack([probe_times(np.asarray(g.segments.times), rng, batch)[:batch] for g in groups])
    floats = random_floats(layout, kk, batch, rng, dtype)
    e, used, heavy = random_coefficients(rng, batch, kk, dtype, live=4)
    out = layout.new_pose(batch, dtype)
    assert FF.weighted_clips(layout, tables, times, floats, e, used, heavy, out)
    want = per_op(layout, groups, times, floats, e, used, heavy, dtype)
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
    times before, at and after the keys, equal and antipodal keys."""
    rng = np.random.default_rng(11)
    width = 5
    layout = mixed_layout()
    groups = [QuatPack.build(quat_tracks(key_times(kind, k, rng), I.LINEAR, width, rng), dtype=dtype).groups[0]
              for k in (2, 5, 31)]
    tables = FF.clip_tables(groups, dtype)
    batch = 120
    times = np.stack([probe_times(np.asarray(g.segments.times), rng, batch)[:batch] for g in groups])
    floats = random_floats(layout, 3, batch, rng, dtype)
    e, used, heavy = random_coefficients(rng, batch, 3, dtype, live=2)
    out = new_pose(layout, batch, width, dtype)
    assert FF.weighted_clips(layout, tables, times, floats, e, used, heavy, out)
    want = per_op(layout, groups, times, floats, e, used, heavy, dtype)
    np.testing.assert_array_equal(out.floats, want.floats)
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
    tables = FF.clip_tables(groups, dtype)
    span = np.asarray(group.segments.times)
    times = rng.uniform(span[0], span[-1], size=(3, batch))
    floats = random_floats(layout, 3, batch, rng, dtype)
    e, used, heavy = random_coefficients(rng, batch, 3, dtype, live=2)
    out = new_pose(layout, batch, group.width, dtype)
    assert FF.weighted_clips(layout, tables, times, floats, e, used, heavy, out)
    want = per_op(layout, groups, times, floats, e, used, heavy, dtype)
    np.testing.assert_array_equal(out.quats, want.quats)
    assert np.abs(np.linalg.norm(out.quats[(e > 0).any(axis=1)], axis=-1) - 1).max() < 1e-5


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


def test_weighted_clips_declines_bad_arguments():
    layout = mixed_layout()
    rng = np.random.default_rng(1)
    group = QuatPack.build(quat_tracks(key_times("uniform", 6, rng), I.LINEAR, layout.num_quats, rng)).groups[0]
    tables = FF.clip_tables([group, group], np.float64)
    batch = 4
    times = np.zeros((2, batch))
    floats = np.zeros((2, batch, layout.num_floats))
    e, used, heavy = random_coefficients(rng, batch, 2, np.float64, live=1)
    out = layout.new_pose(batch, np.float64)
    out.quats[...] = 7.0
    bad = [dict(e=e.astype(np.float32)), dict(times=times[:1]), dict(floats=floats[:, :2]),
           dict(heavy=heavy.astype(float)), dict(used=[]), dict(times=times.astype(np.float32))]
    for change in bad:
        args = dict(times=times, floats=floats, e=e, used=used, heavy=heavy) | change
        assert FF.weighted_clips(layout, tables, args["times"], args["floats"], args["e"], args["used"],
                                 args["heavy"], out) is False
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
