"""`graphrt plot CLIP_OR_GRAPH [-o FILE.png]`: curves over time, or stick figures.

    graphrt plot graphs/clips/walk.anim --rig graphs/rigs/humanoid.skel -o walk.png
    graphrt plot graphs/clips/walk.anim --rig graphs/rigs/humanoid.skel --pose --frames 8 -o walk_pose.png
    graphrt plot graphs/complex_jump.yaml --event 0.2:JUMP_PRESS --event 0.9:JUMP_RELEASE --duration 3
    graphrt plot graphs/locomotion.yaml --set speed=2 --pose --frames 6 --duration 3

A clip file (.anim .bvh .gltf .glb) plots its channel curves (`--channel GLOB` picks
channels; `--start`/`--duration` the time span); a graph document (.yaml .yml .json)
is run for `--duration` seconds at `--fps` with `--set` and `--event` (as `graphrt run`)
and plots its parameters, state timelines, mover and events. `--pose` draws stick
figures instead: `--frames` evenly spaced frames, front and side views (`--views`).
A `.anim` needs `--rig` for names and for `--pose`; BVH and glTF files carry their rig.

Needs matplotlib (`pip install 'graphrt[plot]'`). Exit codes: 0 written, 1 a bad
input file or graph (diagnostics on stderr), a `--channel` that matches nothing or
matplotlib missing, 2 usage (also `--frames` below 1, `--fps`/`--duration` not positive).
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from fnmatch import fnmatchcase
from pathlib import Path

from graphrt.diagnostics import GraphrtError

GRAPH_SUFFIXES = (".yaml", ".yml", ".json")
CLIP_SUFFIXES = (".anim", ".bvh", ".gltf", ".glb")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("source", metavar="CLIP_OR_GRAPH", help="a clip file or a graph document")
    parser.add_argument("-o", "--output", metavar="FILE.png", default=None,
                        help="the picture (default: SOURCE's name with .png, in the current folder)")
    parser.add_argument("--rig", metavar="FILE", default=None, help="rig for an .anim clip (.skel)")
    parser.add_argument("--animation", metavar="NAME", default=None, help="glTF: animation name or index")
    parser.add_argument("--scale", type=float, default=None, help="unit scale for BVH/glTF translations")
    parser.add_argument("--channel", metavar="GLOB", action="append", default=None,
                        help="clip channels to draw (repeatable; default: every channel that moves)")
    parser.add_argument("--start", type=float, default=None, help="clip time to start at (s)")
    parser.add_argument("--duration", type=float, default=None,
                        help="seconds to plot (clip: its range or two loops; graph: 3)")
    parser.add_argument("--fps", type=float, default=60.0, help="graph runs: updates per second")
    parser.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                        help="graph runs: a parameter value (repeatable)")
    parser.add_argument("--event", metavar="TIME:NAME", action="append", default=[],
                        help="graph runs: send NAME at TIME seconds (repeatable)")
    parser.add_argument("--root", metavar="DIR", action="append", default=[],
                        help="graph runs: an extra folder the graph may read assets from")
    parser.add_argument("--pose", action="store_true", help="stick figures instead of curves")
    parser.add_argument("--frames", type=int, default=6, help="with --pose: how many frames")
    parser.add_argument("--views", default="front,side", help="with --pose: views, from front,side,top")


def _parse_sets(items: list[str]) -> dict[str, float]:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name:
            raise ValueError(f"--set expects NAME=VALUE, got {item!r}")
        low = value.strip().lower()
        out[name.strip()] = 1.0 if low == "true" else 0.0 if low == "false" else float(value)
    return out


def _parse_events(items: list[str]) -> list[tuple[float, str]]:
    out = []
    for item in items:
        time, sep, name = item.partition(":")
        if not sep or not name:
            raise ValueError(f"--event expects TIME:NAME, got {item!r}")
        try:
            out.append((float(time), name.strip()))
        except ValueError:
            raise ValueError(f"--event expects TIME:NAME with TIME in seconds, got {item!r}") from None
    return out


class _InputProblem(Exception):
    """An unknown parameter or event, a value the parameter refuses, a `--channel` that
    matches nothing: a problem in the input (exit 1), as for `graphrt run`."""


def _number_problem(args: argparse.Namespace) -> str | None:
    """The usage error in the numeric options, or None: checked before any file is read,
    so `--frames 0` or `--fps 0` is one line, not an error from deep in numpy."""
    if args.frames < 1:
        return "--frames must be at least 1"
    if not (args.fps > 0 and math.isfinite(args.fps)):
        return "--fps must be a positive number"
    if args.duration is not None and not (args.duration > 0 and math.isfinite(args.duration)):
        return "--duration must be a positive number of seconds"
    if args.start is not None and not math.isfinite(args.start):
        return "--start must be a number of seconds"
    return None


def _check_channels(patterns: list[str] | None, clip) -> None:
    """Every `--channel GLOB` must match a channel of the clip: a pattern that matches
    nothing would draw an empty panel, so it is an input problem with the names to pick."""
    names = list(clip.float_names) + list(clip.quat_names)
    for pattern in patterns or ():
        if any(fnmatchcase(n, pattern) for n in names):
            continue
        import difflib
        close = difflib.get_close_matches(pattern, names, n=3)
        hint = f"did you mean {', '.join(repr(c) for c in close)}?" if close else \
            "channels: " + ", ".join(names[:8]) + (f" … ({len(names)} in all)" if len(names) > 8 else "")
        raise _InputProblem(f"--channel {pattern!r} matches no channel of clip '{clip.name}' ({hint})")


def _check_run_inputs(graph, sets: dict, events: list) -> None:
    crowd = graph.instantiate(1)
    try:
        for name, value in sets.items():
            crowd.set(name, value)
        for _, name in events:
            graph.event_id(name)
    except (KeyError, ValueError, TypeError) as exc:
        raise _InputProblem(str(exc.args[0]) if exc.args else str(exc)) from None


def run(args: argparse.Namespace) -> int:
    source = Path(args.source)
    if not source.is_file():
        print(f"graphrt: error: no such file: {source}", file=sys.stderr)
        return 2
    suffix = source.suffix.lower()
    if suffix not in GRAPH_SUFFIXES + CLIP_SUFFIXES:
        print(f"graphrt: error: cannot plot '{source.name}': give a clip ({' '.join(CLIP_SUFFIXES)}) "
              f"or a graph ({' '.join(GRAPH_SUFFIXES)})", file=sys.stderr)
        return 2
    out = Path(args.output) if args.output else Path(source.stem + (".pose" if args.pose else "") + ".png")
    if out.suffix.lower() != ".png":
        print(f"graphrt: error: plots are PNG files, not '{out.name}'", file=sys.stderr)
        return 2
    problem = _number_problem(args)
    if problem:
        print(f"graphrt: error: {problem}", file=sys.stderr)
        return 2
    views = tuple(v.strip() for v in args.views.split(",") if v.strip())
    try:
        sets = _parse_sets(args.set)
        events = _parse_events(args.event)
        if suffix in GRAPH_SUFFIXES:
            _plot_graph(args, source, out, sets, events, views)
        else:
            _plot_clip(args, source, out, views)
    except _InputProblem as exc:
        print(f"graphrt plot: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:
        print(f"graphrt: error: {exc}", file=sys.stderr)
        return 2
    except GraphrtError as exc:
        for diagnostic in exc.errors:
            # a picture problem (matplotlib missing) has no input position: name the output
            print((diagnostic if diagnostic.file else dataclasses.replace(diagnostic, file=str(out))).format(),
                  file=sys.stderr)
        return 1
    print(out)
    return 0


def _plot_clip(args: argparse.Namespace, source: Path, out: Path, views: tuple[str, ...]) -> None:
    import graphrt
    from graphrt.viz.plot import plot_clip
    from graphrt.viz.pose import draw_clip_frames

    options = {} if args.scale is None else {"scale": args.scale}
    rig = None
    if args.rig:
        rig = graphrt.load_rig(args.rig)
    elif source.suffix.lower() != ".anim":
        rig = graphrt.load_rig(source, **options)
    clip_options = dict(options)
    if args.animation is not None:
        clip_options["animation"] = int(args.animation) if args.animation.isdigit() else args.animation
    clip = graphrt.load_clip(source, rig=rig, **clip_options)
    _check_channels(args.channel, clip)
    if args.pose:
        if rig is None:
            raise ValueError("--pose on an .anim clip needs --rig FILE.skel")
        start = clip.start if args.start is None else args.start
        end = clip.end if args.duration is None else start + args.duration
        draw_clip_frames(rig, clip, out, frames=args.frames, start=start, end=end, views=views)
    else:
        plot_clip(clip, out, duration=args.duration, start=args.start, channels=args.channel)


def _plot_graph(args: argparse.Namespace, source: Path, out: Path, sets: dict, events: list,
                views: tuple[str, ...]) -> None:
    import graphrt
    from graphrt.viz.plot import plot_record, record_run

    duration = 3.0 if args.duration is None else args.duration
    graph = graphrt.load(source, roots=args.root)
    _check_run_inputs(graph, sets, events)
    if not args.pose:
        rec = record_run(graph, duration=duration, fps=args.fps, sets=sets, events=events)
        plot_record(rec, out, title=f"{source.name}: {duration:g} s at {args.fps:g} fps")
        return
    from graphrt.viz.pose import run_frames
    run_frames(graph, out, duration=duration, fps=args.fps, sets=sets, events=events, frames=args.frames,
               views=views)
