"""Cost of the node-math hot functions (graphrt/runtime: blend, blendspace, players,
sync, mover, rootmotion) at B = 1, 1,000 and 10,000 instances.

    .venv/bin/python benchmarks/node_math.py                  # float64 and float32 table
    .venv/bin/python benchmarks/node_math.py --counts 1 1000 --dtype float64 --json
    .venv/bin/python benchmarks/node_math.py --backend numba       # the compiled kernels

The pose is the reference crowd's shape: a 64-joint rig with one quaternion slot per
joint and a root translation, plus the seven mover extras (10 floats, 64 quaternions).
Quaternion buffers are component-major (`PoseLayout.new_pose`), as the runtime
allocates them. Each figure is the median of several timed runs; µs per call and µs per
instance (call / B).
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from typing import Callable

import numpy as np

from graphrt.pose import Pose
from graphrt.rig import FloatChannel, FloatKind, Joint, QuatSlot, Rig
from graphrt.runtime import blend as B
from graphrt.runtime import mover as MV
from graphrt.runtime import players as P
from graphrt.runtime.blendspace import Blendspace
from graphrt.runtime.layout import PoseLayout
from graphrt.runtime.rootmotion import RootMotion
from graphrt.runtime.sync import SyncGroup
from graphrt.clip import Clip, FloatTrack, Interpolation


def crowd_rig(joints: int = 64) -> Rig:
    js = [Joint("j0", -1, translation=(0, 1, 2), quat=0)]
    js += [Joint(f"j{i}", (i - 1) // 2, offset=(0.0, 0.1, 0.0), quat=i) for i in range(1, joints)]
    t = FloatKind.TRANSLATION
    floats = (FloatChannel("j0.tx", t, "x", 0), FloatChannel("j0.ty", t, "y", 0, rest=1.0),
              FloatChannel("j0.tz", t, "z", 0))
    quats = tuple(QuatSlot(f"j{i}", i) for i in range(joints))
    return Rig("crowd64", tuple(js), floats, quats, masks={"upper": tuple(f"j{i}" for i in range(32, joints))})


def random_pose(layout: PoseLayout, batch: int, rng, dtype) -> Pose:
    pose = layout.new_pose(batch, dtype)
    pose.floats[...] = rng.uniform(-1, 1, size=pose.floats.shape)
    q = rng.normal(size=(batch, layout.num_quats, 4))
    pose.quats[...] = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return pose


def timed(fn: Callable[[], object], budget: float = 0.25) -> float:
    """Median seconds per call over repeated batches of calls."""
    fn()
    start = time.perf_counter()
    fn()
    one = max(time.perf_counter() - start, 1e-7)
    inner = max(1, int(0.02 / one))
    samples = []
    deadline = time.perf_counter() + budget
    while len(samples) < 5 or (time.perf_counter() < deadline and len(samples) < 50):
        t0 = time.perf_counter()
        for _ in range(inner):
            fn()
        samples.append((time.perf_counter() - t0) / inner)
    return statistics.median(samples)


def cases(layout: PoseLayout, batch: int, dtype, kernels=None) -> dict[str, Callable[[], object]]:
    """The timed calls; `kernels` (graphrt.runtime.backend) goes to the nodes that take it."""
    k = kernels
    rng = np.random.default_rng(0)
    a, b, c, d = (random_pose(layout, batch, rng, dtype) for _ in range(4))
    out = layout.new_pose(batch, dtype)
    t = rng.random(batch)
    ones = np.ones(batch)
    mixed = (rng.random(batch) > 0.1).astype(np.float64)
    mask = layout.mask_indices("upper")
    coeffs = rng.random((batch, 3))
    coeffs /= coeffs.sum(axis=1, keepdims=True)
    bs1 = Blendspace.build([[0.0], [1.4], [3.6]])
    grid = Blendspace.build([[x, y] for y in (-0.8, 0.0, 0.8) for x in np.linspace(-2.4, 2.4, 7)])
    scat = Blendspace.build(np.random.default_rng(1).uniform(-1, 1, size=(12, 2)))
    q1 = rng.uniform(0, 4, size=(batch, 1))
    q2 = rng.uniform(-1, 1, size=(batch, 2))
    state = P.PlayerState.start(batch, 1.1, "loop", start=rng.uniform(0, 1.1, batch))
    rates = rng.uniform(0.5, 1.5, batch)
    markers = np.array([0.12, 0.62])
    group = SyncGroup.build([0.0, 0.05, 0.1], [1.2, 1.1, 0.72], [0.0, 1.4, 3.6])
    w3 = np.abs(rng.normal(size=(batch, 3)))
    cfg = MV.MoverConfig(acceleration=4.0, deceleration=6.0, max_turn_rate=3.0,
                         plane_normals=[[-1, 0, 0]], plane_offsets=[-50.0], box_min=[[5, 0, 5]], box_max=[[6, 1, 6]])
    ms = MV.MoverState.initial(batch, cfg)
    speed = rng.uniform(0, 4, batch)
    turn = rng.uniform(-1, 1, batch)
    times = np.linspace(0, 1.0, 31)
    walk = Clip("walk", ("mover.tx", "mover.tz", "mover.ry"), (),
                (FloatTrack("mover.tx", times, 0.05 * np.sin(6.28 * times), Interpolation.LINEAR),
                 FloatTrack("mover.tz", times, 1.4 * times, Interpolation.LINEAR),
                 FloatTrack("mover.ry", times, 0.1 * times, Interpolation.LINEAR)), (), 0.0, 1.0, wrap="cycle")
    rm = RootMotion.build(walk)
    new_state = P.advance(state, rates, 1 / 60, 1.0, "loop").state
    return {
        "dissolve": lambda: B.dissolve(layout, a, None, b, None, t, out=out, kernels=k),
        "dissolve (weights)": lambda: B.dissolve(layout, a, ones, b, mixed, t, out=out, kernels=k),
        "add": lambda: B.add(layout, a, ones, b, ones, out=out, kernels=k),
        "subtract": lambda: B.subtract(layout, a, ones, b, ones, out=out),
        "add_scale": lambda: B.add_scale(layout, a, ones, b, ones, t, out=out, kernels=k),
        "scale": lambda: B.scale(layout, a, ones, t, out=out),
        "bilinear": lambda: B.bilinear(layout, [a, b, c, d], None, t, 1 - t, out=out, kernels=k),
        "weighted K=3": lambda: B.weighted(layout, [a, b, c], None, coeffs, out=out, kernels=k),
        "combine (32 of 64)": lambda: B.combine(layout, a, ones, [B.CombinePart(b, ones, mask, 1.0)], out=out, kernels=k),
        "mirror": lambda: B.mirror(layout, a, ones, out=out),
        "clamp": lambda: B.clamp(layout, a, ones, out=out),
        "blendspace 1D weights": lambda: bs1.weights(q1),
        "blendspace grid 7x3": lambda: grid.weights(q2),
        "blendspace scattered 12": lambda: scat.weights(q2),
        "players.advance loop+markers": lambda: P.advance(state, rates, 1 / 60, 1.1, "loop", markers=markers),
        "sync rates K=3": lambda: group.rates(w3),
        "mover.step (walls)": lambda: MV.step(cfg, ms, 1 / 60, speed=speed, turn_rate=turn),
        "mover.matrices": lambda: MV.matrices(ms),
        "rootmotion.delta": lambda: rm.delta(state, new_state),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--counts", type=int, nargs="+", default=[1, 1000, 10000])
    parser.add_argument("--dtype", choices=["float64", "float32", "both"], default="both")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--backend", choices=["numpy", "numba"], default="numpy",
                        help="kernels of the blend nodes that have compiled ones (docs/performance.md)")
    parser.add_argument("--default-allocator", action="store_true",
                        help="do not call graphrt.runtime.kernels.tune_allocator()")
    args = parser.parse_args(argv)
    if not args.default_allocator:
        from graphrt.runtime.kernels import tune_allocator
        tune_allocator()
    from graphrt.runtime.backend import kernels_for
    kernels = kernels_for(args.backend)
    layout = PoseLayout.from_rig(crowd_rig())
    dtypes = ["float64", "float32"] if args.dtype == "both" else [args.dtype]
    rows = []
    for dtype in dtypes:
        for count in args.counts:
            for name, fn in cases(layout, count, np.dtype(dtype), kernels).items():
                sec = timed(fn)
                rows.append({"function": name, "dtype": dtype, "count": count, "backend": args.backend,
                             "us_per_call": sec * 1e6, "us_per_instance": sec * 1e6 / count})
    if args.json:
        print(json.dumps({"rows": rows}))
        return 0
    names = list(dict.fromkeys(r["function"] for r in rows))
    for dtype in dtypes:
        print(f"\n{dtype}: µs per call (µs per instance)   [64 quats + 10 floats per pose]")
        header = f"{'function':30s}" + "".join(f"{'B=' + str(c):>24s}" for c in args.counts)
        print(header)
        for name in names:
            cells = []
            for c in args.counts:
                r = next(x for x in rows if x["function"] == name and x["count"] == c and x["dtype"] == dtype)
                cells.append(f"{r['us_per_call']:10.1f} ({r['us_per_instance']:8.3f})")
            print(f"{name:30s}" + "".join(f"{cell:>24s}" for cell in cells))
    return 0


if __name__ == "__main__":
    sys.exit(main())
