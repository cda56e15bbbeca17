"""Benchmark: `graphrt validate` on 1,000 copies of a 200-node graph (target: under 10 s).

    .venv/bin/python benchmarks/validate_many.py [--copies 1000] [--keep DIR] [--jobs N]

Writes a tiny rig and clips (the test fixtures of tests/data/valid/assets) and N copies
of one generated document into a temporary folder, then times the CLI in-process
(`graphrt.cli.main.main(["validate", FOLDER])`), which reads, checks and loads the
assets of every copy (the asset cache reads each rig/clip file once). Prints the wall
time, the per-document time and the exit code. Not a test: nothing here asserts a time.

The document: 200 graph nodes and states — 12 players, blend chains (dissolve, add,
subtract, scale, add_scale, mirror, clamp), blendspaces, combines by masks, pose nodes,
a subgraph, and a 40-state machine with conditions and events; about 25 KB of YAML.
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ASSETS = HERE.parent / "tests" / "data" / "valid" / "assets"
CLIPS = ("stand", "walk", "run", "wave")


def document(players: int = 12, states: int = 40) -> tuple[str, int]:
    """The YAML of the benchmark graph and its number of nodes + states."""
    lines = ["# yaml-language-server: $schema=../schemas/graph.schema.json", "graphrt: 1",
             "name: bench", "rig: assets/tiny.skel", "clips:"]
    lines += [f"  {c}: {{source: assets/{c}.anim, velocity: {1.0 + i}, markers: {{tick_{c}: [0.25]}}}}"
              for i, c in enumerate(CLIPS)]
    lines += ["parameters:",
              "  speed: {type: float, default: 0.0, min: 0.0, max: 6.0}",
              "  turn: {type: float, default: 0.0, min: -1.0, max: 1.0}",
              "  aim: {type: float, default: 0.5, min: 0.0, max: 1.0}",
              "  armed: {type: bool, default: false}",
              "events: [GO, STOP, DIE]",
              "masks:", "  left: [arm_l]", "  right: ['arm_r/**']",
              "nodes:"]
    count = 0
    nodes: list[str] = []

    def add(name: str, body: str) -> None:
        nonlocal count
        lines.append(f"  {name}: {body}")
        nodes.append(name)
        count += 1

    for i in range(players):
        add(f"p{i}", f"{{type: clip, clip: {CLIPS[i % len(CLIPS)]}, rate: \"1 + 0.1 * speed\"}}")
    prev = "p0"
    kinds = ("dissolve", "add", "subtract", "scale", "add_scale", "mirror", "clamp", "blendspace", "combine", "pose")
    i = 0
    while count < 150:
        kind = kinds[i % len(kinds)]
        other = f"p{i % players}"
        name = f"n{i}"
        if kind == "dissolve":
            add(name, f"{{type: dissolve, a: {prev}, b: {other}, t: \"clamp((speed - {i % 5}) / 2.0, 0, 1)\"}}")
        elif kind in ("add", "subtract"):
            add(name, f"{{type: {kind}, a: {prev}, b: {other}}}")
        elif kind == "scale":
            add(name, f"{{type: scale, input: {prev}, f: \"lerp(aim, 0.5, 1.0)\"}}")
        elif kind == "add_scale":
            add(name, f"{{type: add_scale, base: {prev}, delta: {other}, f: turn}}")
        elif kind in ("mirror", "clamp"):
            add(name, f"{{type: {kind}, input: {prev}}}")
        elif kind == "blendspace":
            add(name, f"{{type: blendspace, x: speed, samples: [{{at: [0.0], input: {prev}}}, "
                      f"{{at: [1.5], input: {other}}}, {{at: [3.5], input: p{(i + 1) % players}}}]}}")
        elif kind == "combine":
            add(name, f"{{type: combine, base: {prev}, parts: [{{input: {other}, mask: left, weight: aim}}, "
                      f"{{input: p{(i + 2) % players}, mask: [\"arm_r\"]}}]}}")
        else:
            # a pose node joins the chain through an add, so that every node reaches the output
            add(name, "{type: pose, values: {arm_l.rz: \"0.5 * aim\", arm_r.rz: -0.5}}")
            add(f"{name}_add", f"{{type: add, a: {prev}, b: {name}}}")
            name = f"{name}_add"
        prev = name
        i += 1
    add("loco", "{type: graph, graph: locomotion}")
    add("main", "{type: state_machine, machine: top}")
    add("out", f"{{type: dissolve, a: {prev}, b: main, t: \"0.25 + 0.5 * aim\"}}")
    add("final_out", "{type: combine, base: out, parts: [{input: loco, mask: right, weight: 0.5}]}")
    lines.append("output: final_out")
    sub = ["graphs:", "  locomotion:", "    nodes:"]
    for k in range(6):
        sub.append(f"      w{k}: {{type: clip, clip: {CLIPS[k % 4]}, sync: gait}}")
    sub.append("      mix0: {type: dissolve, a: w0, b: w1, t: \"clamp(speed / 3, 0, 1)\", sync: true}")
    for k in range(1, 4):
        sub.append(f"      mix{k}: {{type: dissolve, a: mix{k - 1}, b: w{k + 1}, t: aim}}")
    sub.append("      mix4: {type: dissolve, a: mix3, b: w5, t: 0.5}")
    sub.append("    output: mix4")
    count += 11
    lines += sub
    lines += ["machines:", "  top:", "    initial: s0", "    states:"]
    for k in range(states):
        body = f"clip: {CLIPS[k % 4]}" if k % 5 else "graph: locomotion"
        extra = ", end: event" if k % 3 == 0 and k % 5 else ""
        enter = ", on_enter: {set: {armed: true}, send: [GO]}" if k % 7 == 0 else ""
        lines.append(f"      s{k}: {{{body}{extra}{enter}}}")
        count += 1
    lines.append(f"      dead: {{clip: stand, final: true}}")
    count += 1
    lines.append("    transitions:")
    for k in range(states):
        nxt = (k + 1) % states
        lines.append(f"      - {{from: s{k}, when: \"speed > {k % 6} and time_in_state > 0.2\", to: s{nxt}, fade: 0.2}}")
        lines.append(f"      - {{from: s{k}, on: STOP, to: s{(k + 2) % states}}}")
        lines.append(f"      - {{from: s{k}, on: GO, to: s{(k + 3) % states}}}")
    lines.append("      - {from: '*', on: DIE, to: dead, fade: 0.1}")
    return "\n".join(lines) + "\n", count


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=1000)
    parser.add_argument("--keep", metavar="DIR", help="write the documents here and keep them")
    parser.add_argument("--jobs", type=int, default=0, help="passed to graphrt validate (0: one worker per CPU)")
    args = parser.parse_args(argv)
    from graphrt.cli.main import main as graphrt_main

    text, count = document()
    # every copy differs (its name), so nothing can be answered from a cache of texts
    folder = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="graphrt-bench-"))
    try:
        folder.mkdir(parents=True, exist_ok=True)
        shutil.copytree(ASSETS, folder / "assets", dirs_exist_ok=True)
        for k in range(args.copies):
            (folder / f"graph_{k:04d}.yaml").write_text(text.replace("name: bench", f"name: bench_{k:04d}", 1))
        import io
        import contextlib
        out = io.StringIO()
        start = time.perf_counter()
        with contextlib.redirect_stdout(out):
            code = graphrt_main(["validate", str(folder), "--jobs", str(args.jobs)])
        elapsed = time.perf_counter() - start
        summary = out.getvalue().strip().splitlines()[-1]
        print(f"document: {count} nodes and states, {len(text.encode()):,} bytes")
        print(f"graphrt validate {folder}: exit {code}; {summary}")
        print(f"{args.copies} documents in {elapsed:.2f} s ({1000 * elapsed / args.copies:.2f} ms each)")
        if code != 0:
            print(out.getvalue()[:2000], file=sys.stderr)
        return code
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
