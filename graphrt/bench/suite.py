"""The whole benchmark: reference graph → load time → batched and naive rows.

`run_benchmark(BenchConfig(...))` is what `graphrt bench` and `benchmarks/crowd.py`
call; it returns a plain dict (JSON-ready): ``{"rows": [...], "load": {...},
"machine": {...}, "config": {...}}``. `format_table` renders it for people.

For each dtype and each count N: one batched row ("graphrt") and, for N up to
`naive_max`, one naive row measured in the same run, whose `naive_ratio` is
naive µs / batched µs. The naive loop is slow by design, so it runs fewer frames
(about `naive_budget` single-instance updates in all) after a shorter warm-up.
"""
from __future__ import annotations

import os
import platform
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from . import measure

DEFAULT_COUNTS = (1, 100, 1000, 10000)
LARGE_COUNT = 100_000


@dataclass
class BenchConfig:
    counts: Sequence[int] = DEFAULT_COUNTS
    dtypes: Sequence[str] = ("float64",)
    backends: Sequence[str] = ("numpy",)   # kernel backends (graphrt.runtime.backend), each a set of rows
    frames: int = 60                 # timed updates per run
    repeats: int = 5                 # runs per row (the median is reported)
    warmup: int = 60                 # updates before timing (spreads the states)
    naive: bool = True
    naive_max: int = 1000
    naive_budget: int = 20_000       # single-instance updates per naive row, about
    shares: bool = True              # measure phase shares (separate pass)
    shares_frames: int = 20
    load_repeats: int = 3            # loads timed after the first
    tune_allocator: bool = False     # glibc mallopt (graphrt.runtime.kernels.tune_allocator), process-wide
    folder: str | None = None        # where to write the reference graph (temp when None)
    seed: int = 1


def machine_info() -> dict:
    """CPU model (lscpu's "Model name" line), cores, Python and numpy versions, and the
    environment variables that change numpy's speed here."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    env = {k: os.environ[k] for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "MALLOC_MMAP_THRESHOLD_",
                                      "MALLOC_TRIM_THRESHOLD_", "OMP_NUM_THREADS") if k in os.environ}
    return {"cpu": model, "cores": os.cpu_count(), "python": platform.python_version(),
            "numpy": np.__version__, "env": env}


def _naive_plan(count: int, config: BenchConfig) -> tuple[int, int]:
    """(frames, warm-up) of a naive row: about `naive_budget` instance-updates in all."""
    frames = max(3, min(config.frames, config.naive_budget // max(count, 1)))
    warmup = max(2, min(config.warmup, config.naive_budget // max(count, 1)))
    return frames, warmup


def run_benchmark(config: BenchConfig, progress: Callable[[str], None] | None = None) -> dict:
    say = progress or (lambda _msg: None)
    measure.import_runtime()
    tuned = False
    if config.tune_allocator:
        from graphrt.runtime.kernels import tune_allocator
        tuned = tune_allocator()
    with tempfile.TemporaryDirectory(prefix="graphrt-bench-") as tmp:
        folder = Path(config.folder or tmp)
        path = measure.write_graph(folder)
        say(f"reference graph: {path}")
        load = measure.time_load(path, config.load_repeats)
        say(f"load + compile: first {load['first_ms']:.0f} ms, then {load['median_ms']:.0f} ms")
        rows: list[dict] = []
        for backend, dtype in ((b, d) for b in config.backends for d in config.dtypes):
            graph = measure.load(path, dtype, backend)
            if backend != "numpy":
                say(f"{backend} {dtype}: compiling the kernels (loaded from numba's cache after the first run)")
                say(f"{backend} {dtype}: kernels ready in {graph.warm_up():.1f} s")
            per_instance, scratch = measure._slopes(graph, (256, 512))
            for n in config.counts:
                say(f"{backend} {dtype} N={n}: batched")
                row = measure.time_crowd(graph, n, config.frames, config.repeats, config.warmup, config.seed)
                row.bytes_per_instance = per_instance
                row.scratch_bytes_per_instance = scratch
                if config.shares:
                    row.shares = measure.phase_shares(graph, n, config.shares_frames, config.warmup, config.seed)
                naive_row = None
                if config.naive and n <= config.naive_max:
                    frames, warmup = _naive_plan(n, config)
                    say(f"{backend} {dtype} N={n}: naive ({frames} frames)")
                    naive_row = measure.time_naive(graph, n, frames, warmup, config.seed)
                    naive_row.bytes_per_instance = per_instance_naive(graph)
                    ratio = naive_row.us_per_char_frame / row.us_per_char_frame
                    naive_row.naive_ratio = row.naive_ratio = ratio
                row.backend = graph.backend or "numpy"
                if naive_row is not None:
                    naive_row.backend = row.backend
                rows.append(row.as_dict())
                if naive_row is not None:
                    rows.append(naive_row.as_dict())
    _numpy_ratios(rows)
    scaling = scaling_summary(rows)
    machine = machine_info()
    machine["allocator_tuned"] = tuned
    if "numba" in config.backends:
        import numba
        machine["numba"] = numba.__version__
    return {"rows": rows, "scaling": scaling, "load": load, "machine": machine, "config": asdict(config)}


def _numpy_ratios(rows: list[dict]) -> None:
    """Each row of another backend gets ``numpy_ratio``: the numpy row's µs (same mode,
    count and dtype, same run) divided by its own."""
    ref = {(r["mode"], r["count"], r["dtype"]): r["us_per_char_frame"] for r in rows if r["backend"] == "numpy"}
    for r in rows:
        base = ref.get((r["mode"], r["count"], r["dtype"]))
        r["numpy_ratio"] = None if base is None or r["backend"] == "numpy" else base / r["us_per_char_frame"]


SCALING_FROM = 100
"""The linearity target counts from this N (issue 6: "linear from 100 to 100,000")."""


def scaling_summary(rows: list[dict], start: int = SCALING_FROM) -> list[dict]:
    """How the batched cost grows with N, per backend and dtype, over the rows with
    N ≥ `start`: ``spread`` (the largest µs per character-frame over the smallest: 1.2
    means "linear within 20 %"), and a least-squares fit of µs per character-frame
    against 1/N — cost per update = ``fixed_us_per_update`` + N · ``us_per_char`` — which
    says how much of a small crowd's frame is the fixed per-update cost (the schedule
    walk and the calls whatever N) rather than work per character. Groups with fewer
    than two such counts are left out."""
    groups: dict[tuple[str, str], list[tuple[int, float]]] = {}
    for r in rows:
        if r["mode"] == "graphrt" and r["count"] >= start:
            groups.setdefault((r.get("backend", "numpy"), r["dtype"]), []).append(
                (r["count"], r["us_per_char_frame"]))
    out = []
    for (backend, dtype), pts in groups.items():
        if len({n for n, _ in pts}) < 2:
            continue
        inv_n = np.array([1.0 / n for n, _ in pts])
        per_char = np.array([u for _, u in pts])
        fixed, marginal = np.polyfit(inv_n, per_char, 1)   # µs/char = marginal + fixed / N
        out.append({"backend": backend, "dtype": dtype, "counts": sorted(n for n, _ in pts),
                    "spread": float(per_char.max() / per_char.min()),
                    "fixed_us_per_update": float(fixed), "us_per_char": float(marginal)})
    return out


def per_instance_naive(graph) -> float:
    """Bytes of one single-instance set (what each character costs in the naive loop)."""
    crowd = graph.instantiate(1)
    return float(measure.instance_set_bytes(crowd))


# -- output ----------------------------------------------------------------------------------

def format_table(result: dict) -> str:
    """The rows as an aligned text table, with the load time and the machine."""
    head = ["mode", "backend", "N", "dtype", "µs/char-frame", "cpu µs", "ms/frame", "bytes/inst", "×naive", "×numpy",
            "sample", "blend", "machines", "players", "mover", "graph"]
    lines = []
    for r in result["rows"]:
        shares = r.get("shares") or {}
        ratio = r.get("naive_ratio")
        lines.append([
            r["mode"], r.get("backend", "numpy"), f"{r['count']:,}", r["dtype"], f"{r['us_per_char_frame']:.2f}",
            f"{r.get('cpu_us_per_char_frame', 0.0):.2f}",
            f"{r['ms_per_frame']:.3f}", f"{r['bytes_per_instance']:.0f}",
            "" if ratio is None else f"{ratio:.1f}",
            "" if r.get("numpy_ratio") is None else f"{r['numpy_ratio']:.1f}",
            *(f"{100 * shares[k]:.0f}%" if k in shares else "" for k in
              ("sampling", "blending", "machines", "players", "mover", "graph")),
        ])
    widths = [max(len(h), *(len(l[i]) for l in lines)) if lines else len(h) for i, h in enumerate(head)]
    out = ["  ".join(h.rjust(w) if i else h.ljust(w) for i, (h, w) in enumerate(zip(head, widths)))]
    out += ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(l, widths))) for l in lines]
    for sc in result.get("scaling", []):
        out.append(f"scaling {sc['backend']} {sc['dtype']}, N = {sc['counts'][0]:,} … {sc['counts'][-1]:,}: "
                   f"largest ÷ smallest µs/char-frame {sc['spread']:.2f}; fit: "
                   f"{sc['fixed_us_per_update']:.0f} µs per update + {sc['us_per_char']:.2f} µs per character")
    load = result.get("load")
    if load:
        out.append(f"load + compile of the reference graph: {load['first_ms']:.0f} ms first, "
                   f"{load['median_ms']:.0f} ms median of repeats")
    m = result.get("machine", {})
    if m:
        env = ", ".join(f"{k}={v}" for k, v in m.get("env", {}).items()) or "none"
        numba = f", numba {m['numba']}" if m.get("numba") else ""
        out.append(f"machine: {m.get('cpu')} ({m.get('cores')} cores), Python {m.get('python')}, "
                   f"numpy {m.get('numpy')}{numba}; env: {env}; allocator tuned: {m.get('allocator_tuned', False)}")
    return "\n".join(out)
