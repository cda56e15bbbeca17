"""The measurements of `graphrt bench` (docs/performance.md).

- `time_crowd`: one instance set of N characters driven by the workload; after a
  warm-up, `repeats` runs of `frames` updates each; the figure is the median run's
  µs per character-frame (only `update()` is timed; the host's `set`/`send` calls are
  timed separately as `host_us_per_frame`).
- `time_naive`: the baseline — N single-instance sets updated one after another in a
  Python loop, with the same inputs per character.
- `state_bytes_per_instance`: bytes of per-instance state arrays (the slope of the
  instance set's array memory between two counts, so shared and fixed parts drop out;
  frames' output arrays are not state).
- `phase_shares`: the share of sampling, blending, machines, players, mover and graph
  overhead (`graphrt.bench.phases`), in a separate pass.
- `time_load`: `graphrt.load` of the reference graph, in-process after the imports.
"""
from __future__ import annotations

import gc
import statistics
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Iterable

import numpy as np

from .phases import PHASE_NAMES, PhaseTimer
from .workload import CrowdHost, NaiveHost, Workload

DT = 1.0 / 60.0
MACHINE = "body"


@dataclass
class Row:
    """One line of the benchmark table (and one object of `--json`'s "rows")."""

    mode: str                          # "graphrt" | "naive"
    count: int
    dtype: str
    us_per_char_frame: float           # median over runs
    ms_per_frame: float                # median over runs
    bytes_per_instance: float
    frames: int
    repeats: int
    min_us_per_char_frame: float
    runs_us_per_char_frame: list[float]
    host_us_per_frame: float = 0.0
    cpu_us_per_char_frame: float = 0.0  # median over runs of process CPU time (steadier on a busy machine)
    scratch_bytes_per_instance: float = 0.0   # reused frame buffers, not state
    states: dict[str, float] = field(default_factory=dict)   # share of instances per state
    shares: dict[str, float] | None = None                    # phase shares (graphrt rows)
    naive_ratio: float | None = None   # naive µs / graphrt µs at this count, same run
    backend: str = "numpy"             # kernel backend (graphrt.runtime.backend)

    def as_dict(self) -> dict:
        return asdict(self)


# -- loading ---------------------------------------------------------------------------------

def write_graph(folder: str | Path) -> Path:
    from .reference import write_reference_graph
    return write_reference_graph(folder)


def import_runtime() -> None:
    """Import everything `graphrt.load` and an update use, so that timings start after
    the imports (the issue measures load "in-process after the imports")."""
    import graphrt.compile.validate  # noqa: F401
    import graphrt.formats.gltf  # noqa: F401
    import graphrt.runtime.graph  # noqa: F401
    import graphrt.runtime.instances  # noqa: F401


def load(path: str | Path, dtype: str = "float64", backend: str = "numpy"):
    import graphrt
    return graphrt.load(path, dtype=np.dtype(dtype), backend=backend)


def time_load(path: str | Path, repeats: int = 3, dtype: str = "float64") -> dict:
    """Seconds of `graphrt.load(path)`: the first call in this process and the median of
    `repeats` more (validation + asset loading + compilation)."""
    import_runtime()
    t0 = time.perf_counter()
    load(path, dtype)
    first = time.perf_counter() - t0
    again = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        load(path, dtype)
        again.append(time.perf_counter() - t0)
    return {"first_ms": first * 1e3, "median_ms": statistics.median(again) * 1e3 if again else first * 1e3,
            "min_ms": min(again + [first]) * 1e3}


# -- memory ----------------------------------------------------------------------------------

def _array_bytes(obj, depth: int = 0, seen: set | None = None) -> int:
    """nbytes of the numpy arrays reachable from `obj`'s attributes, dicts and lists
    (two levels down), each array counted once; compiled graphs are not followed."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return 0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        base = obj if obj.base is None else obj.base
        if isinstance(base, np.ndarray) and base is not obj:
            if id(base) in seen:
                return 0
            seen.add(id(base))
            return int(base.nbytes)
        return int(obj.nbytes)
    if depth > 3 or type(obj).__name__ == "CompiledGraph":
        return 0
    if isinstance(obj, dict):
        items: Iterable = obj.values()
    elif isinstance(obj, (list, tuple)):
        items = obj
    elif hasattr(obj, "__dict__"):
        items = [v for k, v in vars(obj).items() if k not in SCRATCH]
    else:
        return 0
    return sum(_array_bytes(v, depth + 1, seen) for v in items)


SCRATCH = ("_scatter_buffers",)
"""Attributes of the runtime state that are scratch (reused frame buffers), not state."""


def instance_set_bytes(crowd) -> int:
    """All array memory held by an instance set (its state, queues, mover), scratch
    buffers excluded (`scratch_bytes`)."""
    return _array_bytes(crowd)


def scratch_bytes(crowd) -> int:
    """Array memory of the frame buffers the runtime keeps for reuse (not state)."""
    st = getattr(crowd, "_st", None)
    return sum(_array_bytes(getattr(st, k, None) or {}) for k in SCRATCH) if st is not None else 0


def state_bytes_per_instance(graph, counts: tuple[int, int] = (256, 512)) -> float:
    """Per-instance state bytes: the slope of `instance_set_bytes` between two counts
    (after a few updates, so lazily grown buffers are counted)."""
    return _slopes(graph, counts)[0]


def _slopes(graph, counts: tuple[int, int]) -> tuple[float, float]:
    sizes, scratch = [], []
    for n in counts:
        crowd = graph.instantiate(n)
        host = CrowdHost(crowd, Workload.build(n, 10, seed=3))
        for k in range(10):
            host.apply(k)
            crowd.update(DT)
        sizes.append(instance_set_bytes(crowd))
        scratch.append(scratch_bytes(crowd))
    span = counts[1] - counts[0]
    return (sizes[1] - sizes[0]) / span, (scratch[1] - scratch[0]) / span


def scratch_bytes_per_instance(graph, counts: tuple[int, int] = (256, 512)) -> float:
    """Per-instance bytes of reused frame buffers (`scratch_bytes`), for the record."""
    return _slopes(graph, counts)[1]


# -- timing ----------------------------------------------------------------------------------

def _state_mix(crowd) -> dict[str, float]:
    names, counts = np.unique(crowd.state(MACHINE), return_counts=True)
    mix = {str(n): float(c) / crowd.count for n, c in zip(names, counts)}
    st = getattr(crowd, "_st", None)      # private: the share of instances mid-fade
    if st is not None and hasattr(st, "src"):
        mix["fading"] = float(np.mean(st.src[0] != -1))
    return mix


def time_crowd(graph, count: int, frames: int = 60, repeats: int = 5, warmup: int = 60,
               seed: int = 1) -> Row:
    """Median µs per character-frame of one batched instance set (module docstring)."""
    workload = Workload.build(count, warmup + frames * repeats, seed=seed)
    crowd = graph.instantiate(count)
    host = CrowdHost(crowd, workload)
    k = 0
    for _ in range(warmup):
        host.apply(k)
        crowd.update(DT)
        k += 1
    runs, cpu_runs, host_time = [], [], 0.0
    clock, cpu = time.perf_counter, time.process_time
    gc_was = gc.isenabled()
    gc.disable()
    try:
        for _ in range(repeats):
            spent = spent_cpu = 0.0
            for _ in range(frames):
                h0 = clock()
                host.apply(k)
                c0 = cpu()
                t0 = clock()
                crowd.update(DT)
                t1 = clock()
                spent_cpu += cpu() - c0
                spent += t1 - t0
                host_time += t0 - h0
                k += 1
            runs.append(spent / frames)
            cpu_runs.append(spent_cpu / frames)
    finally:
        if gc_was:
            gc.enable()
    med = statistics.median(runs)
    return Row("graphrt", count, str(graph.dtype), med / count * 1e6, med * 1e3, 0.0, frames, repeats,
               min(runs) / count * 1e6, [r / count * 1e6 for r in runs],
               host_us_per_frame=host_time / (frames * repeats) * 1e6,
               cpu_us_per_char_frame=statistics.median(cpu_runs) / count * 1e6, states=_state_mix(crowd))


def time_naive(graph, count: int, frames: int = 10, warmup: int = 10, seed: int = 1) -> Row:
    """The naive baseline: `count` single-instance sets in a Python loop, same inputs."""
    workload = Workload.build(count, warmup + frames, seed=seed)
    crowds = [graph.instantiate(1) for _ in range(count)]
    host = NaiveHost(crowds, workload)
    k = 0
    for _ in range(warmup):
        host.apply(k)
        for c in crowds:
            c.update(DT)
        k += 1
    clock, cpu = time.perf_counter, time.process_time
    per_frame, per_frame_cpu = [], []
    gc_was = gc.isenabled()
    gc.disable()
    try:
        for _ in range(frames):
            host.apply(k)
            c0 = cpu()
            t0 = clock()
            for c in crowds:
                c.update(DT)
            per_frame.append(clock() - t0)
            per_frame_cpu.append(cpu() - c0)
            k += 1
    finally:
        if gc_was:
            gc.enable()
    med = statistics.median(per_frame)
    mix: dict[str, float] = {}
    for c in crowds:
        s = str(c.state(MACHINE)[0])
        mix[s] = mix.get(s, 0.0) + 1.0 / count
    return Row("naive", count, str(graph.dtype), med / count * 1e6, med * 1e3, 0.0, frames, 1,
               min(per_frame) / count * 1e6, [p / count * 1e6 for p in per_frame],
               cpu_us_per_char_frame=statistics.median(per_frame_cpu) / count * 1e6, states=mix)


def phase_shares(graph, count: int, frames: int = 20, warmup: int = 60, seed: int = 1) -> dict[str, float]:
    """Share of each phase (`graphrt.bench.phases.PHASE_NAMES`) over `frames` updates."""
    workload = Workload.build(count, warmup + frames, seed=seed)
    crowd = graph.instantiate(count)
    host = CrowdHost(crowd, workload)
    for k in range(warmup):
        host.apply(k)
        crowd.update(DT)
    timer = PhaseTimer()
    with timer.active():
        for k in range(warmup, warmup + frames):
            host.apply(k)
            crowd.update(DT)
    return {name: timer.shares()[name] for name in PHASE_NAMES}
