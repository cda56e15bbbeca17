"""`graphrt run GRAPH`: step a graph for a while and write what it did.

    graphrt run graphs/complex_jump.yaml --duration 3 --event 0.5:JUMP_PRESS \\
        --event 0.8:JUMP_RELEASE --out run.npz --trace

Update i (1-based) covers ((i−1)·dt, i·dt] with dt = 1/fps; an `--event T:NAME` is sent
before the first update that starts at or after T − 1e-9. Output layouts (.npz, .csv,
.json) are described in docs/api.md. Exit codes: 0 ok, 1 a problem in the input (an
invalid graph, an unknown parameter or event, a value out of range), 2 usage.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time as _time
from pathlib import Path

import numpy as np

FLOAT_DTYPES = {"float64": np.float64, "float32": np.float32}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("graph", metavar="GRAPH", help="graph document, YAML or JSON (.yaml, .yml, .json)")
    parser.add_argument("--root", action="append", default=[], metavar="DIR",
                        help="extra folder the graph may read assets from (repeatable)")
    parser.add_argument("--count", type=int, default=1, metavar="N", help="number of instances (default 1)")
    parser.add_argument("--fps", type=float, default=60.0, help="updates per second (default 60)")
    parser.add_argument("--duration", type=float, default=2.0, metavar="S", help="seconds to run (default 2)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", dest="sets",
                        help="set a parameter for every instance before the first update (repeatable)")
    parser.add_argument("--event", action="append", default=[], metavar="TIME:NAME", dest="events",
                        help="send event NAME to every instance at TIME seconds (repeatable)")
    parser.add_argument("--out", metavar="FILE", help="write the run to FILE.npz, FILE.csv or FILE.json")
    parser.add_argument("--trace", action="store_true", help="print every transition")
    parser.add_argument("--explain", metavar="STATE",
                        help="after the run, list the ways out of STATE (a name, MACHINE/STATE, or a "
                             "state path as the summary shows it, e.g. air/float) "
                             "and what each waited for")
    parser.add_argument("--dtype", choices=sorted(FLOAT_DTYPES), default="float64", help="pose dtype")
    parser.add_argument("--backend", choices=("numpy", "numba", "auto"), default=None,
                        help="kernel backend (default numpy or $GRAPHRT_BACKEND; numba needs graphrt[fast])")


def _usage(message: str) -> int:
    print(f"graphrt run: error: {message}", file=sys.stderr)
    return 2


def _problem(message: str) -> int:
    print(f"graphrt run: {message}", file=sys.stderr)
    return 1


def _parse_value(text: str):
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    return float(text)


def run(args: argparse.Namespace) -> int:
    import graphrt
    from graphrt.diagnostics import GraphrtError

    from graphrt.runtime.backend import resolve
    if args.count < 1:
        return _usage("--count must be at least 1")
    try:
        # --backend, else $GRAPHRT_BACKEND: checked before any work, so a bad name or a
        # missing numba is one line, not a traceback.
        args.backend = resolve(args.backend)
    except ValueError as err:
        return _usage(str(err) + " (from $GRAPHRT_BACKEND)")
    except ImportError as err:
        return _problem(str(err))
    if not (args.fps > 0 and np.isfinite(args.fps)):
        return _usage("--fps must be a positive number")
    if not (args.duration >= 0 and np.isfinite(args.duration)):
        return _usage("--duration must be a non-negative number")
    if args.duration > 0 and round(args.duration * args.fps) == 0:
        return _usage(f"--duration {args.duration:g} is under half an update at {args.fps:g} fps: "
                      "no update would run (the run is rounded to whole updates)")
    if args.out and Path(args.out).suffix.lower() not in (".npz", ".csv", ".json"):
        return _usage(f"--out must end in .npz, .csv or .json, got {args.out!r}")
    sets, events = [], []
    for item in args.sets:
        name, sep, value = item.partition("=")
        if not sep or not name:
            return _usage(f"--set expects NAME=VALUE, got {item!r}")
        try:
            sets.append((name.strip(), _parse_value(value)))
        except ValueError:
            return _usage(f"--set {item!r}: VALUE must be a number, true or false")
    for item in args.events:
        when, sep, name = item.partition(":")
        try:
            t = float(when)
        except ValueError:
            t = None
        if not sep or not name or t is None or not np.isfinite(t):
            return _usage(f"--event expects TIME:NAME, got {item!r}")
        events.append((t, name.strip()))
    events.sort(key=lambda e: e[0])
    if not os.path.exists(args.graph):
        return _usage(f"no such file: {args.graph}")

    try:
        graph = graphrt.load(args.graph, roots=args.root, dtype=FLOAT_DTYPES[args.dtype], backend=args.backend)
    except GraphrtError as err:
        for d in err.errors:
            print(d.format(), file=sys.stderr)
        from .hints import wrong_kind_hint
        hint = wrong_kind_hint("run", args.graph)
        if hint:
            print(hint, file=sys.stderr)
        return 1
    crowd = graph.instantiate(args.count)
    try:
        for name, value in sets:
            crowd.set(name, value)
        for _, name in events:
            graph.event_id(name)
    except (KeyError, ValueError, TypeError) as err:
        return _problem(str(err.args[0]) if err.args else str(err))
    if args.explain:
        args.explain = _explain_name(graph, args.explain)
        try:
            crowd.explain(args.explain)
        except KeyError:
            if not graph.machines:
                return _problem(f"--explain {args.explain!r}: this graph has no state machine, so no states "
                                "to explain")
            states = ", ".join(f"{m.path}/{s.name}" for m in graph.machines for s in m.states)
            return _problem(f"--explain {args.explain!r}: no such state; states: {states}")

    recording = _run(crowd, args.fps, args.duration, events, graph)
    for when, name in recording.unsent:
        print(f"graphrt run: note: --event {when:g}:{name} comes after the last update of the run "
              f"(it ends at {recording.frames / args.fps:g} s): not sent", file=sys.stderr)
    if args.out:
        try:
            _write(args.out, recording, graph, args)
        except OSError as err:
            return _problem(f"cannot write {args.out}: {err}")
    print(_summary(recording, graph, crowd, args))
    if args.trace:
        text = crowd.trace().format()
        print("transitions:" if text else "transitions: none")
        if text:
            print(text)
    if args.explain:
        from graphrt.runtime.trace import format_explain
        print(format_explain(crowd.explain(args.explain)))
    return 0


def _explain_name(graph, name: str) -> str:
    """`--explain` also takes a state path as `state()` and the summary show it: `air/float`
    of the top machine `main` is the state `main/air/float`. Names the runtime resolves
    itself (a state name, or MACHINE_PATH/STATE) pass unchanged."""
    prefix = name.rpartition("/")[0]
    if not prefix or prefix in graph.machine_index:
        return name
    for m in graph.machines:
        if not m.ancestors and f"{m.path}/{prefix}" in graph.machine_index:
            return f"{m.path}/{name}"
    return name


class _Recording:
    def __init__(self, frames: int, count: int, graph, dtype):
        M, N = len(graph.float_names), len(graph.quat_names)
        self.time = np.zeros(frames)
        self.floats = np.zeros((frames, count, M), dtype=dtype)
        self.quats = np.zeros((frames, count, N, 4), dtype=dtype)
        self.mover = np.zeros((frames, count, 4, 4), dtype=dtype)
        self.states: dict[str, list[np.ndarray]] = {m.path: [] for m in graph.machines}
        self.events: list[dict] = []
        self.sent = 0
        self.unsent: list[tuple[float, str]] = []     # events after the last update's start
        self.wall = 0.0
        self.frames = frames


def _progress(total: int):
    """A tqdm bar on a TTY when tqdm is installed, else None."""
    if not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=total, unit="frame", leave=False, file=sys.stderr)


def _run(crowd, fps: float, duration: float, events, graph) -> _Recording:
    dt = 1.0 / fps
    frames = int(round(duration * fps))
    rec = _Recording(frames, crowd.count, graph, graph.dtype)
    pending = list(events)
    bar = None
    start = _time.perf_counter()
    for i in range(frames):
        t_start = i * dt
        while pending and t_start >= pending[0][0] - 1e-9:
            crowd.send(pending.pop(0)[1])
            rec.sent += 1
        frame = crowd.update(dt)
        rec.time[i] = frame.time
        rec.floats[i] = frame.pose.floats
        rec.quats[i] = frame.pose.quats
        rec.mover[i] = frame.mover
        for m in graph.machines:
            rec.states[m.path].append(_live_states(crowd, m))
        if len(frame.events):
            rec.events.extend(frame.events.records())
        if bar is None and i == 9 and frames > 10:
            per = (_time.perf_counter() - start) / 10
            if per * frames > 2.0:
                bar = _progress(frames)
                if bar is not None:
                    bar.update(10)
        elif bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    rec.wall = _time.perf_counter() - start
    rec.unsent = pending
    return rec


def _live_states(crowd, m) -> np.ndarray:
    """State paths of machine m, "" where it is not live (its parent state is not current)."""
    paths = crowd.state(m.path)
    if m.ancestors:
        paths = np.where(crowd.is_live(m.path), paths, "")
    return paths


def _state_array(rec: _Recording, path: str) -> np.ndarray:
    rows = rec.states[path]
    if not rows:        # a zero-length run still has the (F, count) shape
        return np.zeros((0, rec.floats.shape[1]), dtype="<U1")
    return np.array(rows, dtype=str)


def _write(path: str, rec: _Recording, graph, args) -> None:
    suffix = Path(path).suffix.lower()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    names_f = np.array(graph.float_names, dtype=str)
    names_q = np.array(graph.quat_names, dtype=str)
    if suffix == ".npz":
        arrays = {"time": rec.time, "floats": rec.floats, "quats": rec.quats, "mover": rec.mover,
                  "float_names": names_f, "quat_names": names_q}
        for m in graph.machines:
            arrays[f"state/{m.path}"] = _state_array(rec, m.path)
        np.savez_compressed(path, **arrays)
    elif suffix == ".json":
        doc = {"graph": graph.name, "fps": args.fps, "dt": 1.0 / args.fps, "count": int(rec.floats.shape[1]),
               "time": rec.time.tolist(), "float_names": list(graph.float_names),
               "quat_names": list(graph.quat_names),
               "floats": rec.floats.tolist(), "quats": rec.quats.tolist(), "mover": rec.mover.tolist(),
               "states": {m.path: _state_array(rec, m.path).tolist() for m in graph.machines},
               "events": rec.events}
        with open(path, "w") as fh:
            json.dump(doc, fh)
    else:
        _write_csv(path, rec, graph)


def _write_csv(path: str, rec: _Recording, graph) -> None:
    """One row per (frame, instance): frame, time, instance, state/PATH…, the mover's
    position and yaw, the floats by name, the quaternion slots as NAME.qw … NAME.qz.
    Values are written as the shortest text that reads back to the same number of the
    run's dtype (`str` of the numpy scalar): float32 runs get `0.02`, not float64's
    `0.019999999552965164`."""
    F, B = rec.floats.shape[:2]
    machines = [m.path for m in graph.machines]
    header = (["frame", "time", "instance"] + [f"state/{p}" for p in machines] +
              ["mover.x", "mover.y", "mover.z", "mover.yaw"] + list(graph.float_names) +
              [f"{q}.q{c}" for q in graph.quat_names for c in "wxyz"])
    states = {p: _state_array(rec, p) for p in machines}
    yaw = np.arctan2(rec.mover[:, :, 0, 2], rec.mover[:, :, 2, 2])
    with open(path, "w") as fh:
        fh.write(",".join(header) + "\n")
        for i in range(F):
            num = np.concatenate([rec.mover[i, :, :3, 3], yaw[i][:, None], rec.floats[i],
                                  rec.quats[i].reshape(B, -1)], axis=1)
            for b in range(B):
                cells = [str(i), repr(float(rec.time[i])), str(b)] + [str(states[p][i, b]) for p in machines]
                cells += [str(v) for v in num[b]]
                fh.write(",".join(cells) + "\n")


def _summary(rec: _Recording, graph, crowd, args) -> str:
    F = rec.frames
    count = crowd.count
    per = f"{rec.wall / (F * count) * 1e6:.1f}" if F else "-"      # no frames: no per-frame figure
    rounded = "" if abs(F / args.fps - args.duration) < 1e-9 else f", --duration {args.duration:g} rounded"
    lines = [f"{graph.name}: {F} frames at {args.fps:g} fps ({F / args.fps:g} s{rounded}), {count} instance(s), "
             f"{rec.wall * 1000:.1f} ms wall ({per} µs per character-frame, {crowd.backend} backend)",
             f"events sent: {rec.sent}; events raised: {len(rec.events)}; transitions: {len(crowd.trace())}"]
    for m in graph.machines:
        if m.ancestors:
            continue
        col = [row[0] for row in rec.states[m.path]]
        if not col:
            continue
        # A change seen in frame i happened inside that update: show the transition's own
        # time from the trace (the last one of instance 0 in the update, whose external events
        # apply at its start).
        first = crowd.trace().for_instance(0)
        timeline = []
        prev = None
        for i, s in enumerate(col):
            if s != prev:
                if i:
                    lo = rec.time[i - 1]
                    inside = first.time[(first.time >= lo - 1e-9) & (first.time <= rec.time[i] + 1e-9)]
                    at = float(inside.max()) if inside.size else float(rec.time[i])
                    timeline.append(f"{s} (at {at:.3f})")
                else:
                    timeline.append(f"{s}")
                prev = s
        shown = timeline[:12] + (["…"] if len(timeline) > 12 else [])
        lines.append(f"{m.path}, instance 0: " + " → ".join(shown))
    if args.out:
        lines.append(f"wrote {args.out}")
    return "\n".join(lines)
