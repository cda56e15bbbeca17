"""Do states that no instance is in cost anything? The reference crowd against the same
crowd with 20 more states (each a copy of the locomotion graph, entered only on an event
that is never sent), CPU µs per character-frame, minimum of interleaved runs of both
crowds in one process.

    .venv/bin/python benchmarks/inactive_states.py --backend numba --count 1000
"""
from __future__ import annotations

import argparse
import pathlib
import tempfile
import time

import graphrt
from graphrt.bench.reference import reference_document, write_reference_graph
from graphrt.bench.workload import CrowdHost, Workload


def spare_states_document(spares: int = 20) -> str:
    doc = reference_document()
    states = "".join(f"      spare_{i}: {{graph: locomotion}}\n" for i in range(spares))
    anchor = "      jump: {clip: jump, end: event, on_enter: {launch: 3.0}}\n"
    doc = doc.replace(anchor, anchor + states)
    ways = "".join(f'      - {{from: spare_{i}, when: "aim_x > 0.99", to: idle}}\n'
                   f"      - {{from: idle, on: SPARE, to: spare_{i}}}\n" for i in range(spares))
    return doc.replace("    transitions:\n", "    transitions:\n" + ways, 1).replace("events: [JUMP]", "events: [JUMP, SPARE]")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--backend", default="numpy")
    ap.add_argument("--count", type=int, default=1000)
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    folder = pathlib.Path(tempfile.mkdtemp())
    plain = write_reference_graph(folder)
    spare = folder / "spare.yaml"
    spare.write_text(spare_states_document())
    n = args.count
    sets = {}
    for name, path in (("crowd", plain), ("crowd + 20 idle states", spare)):
        crowd = graphrt.load(path, backend=args.backend).instantiate(n)
        host = CrowdHost(crowd, Workload.build(n, 400))
        for k in range(40):
            host.apply(k)
            crowd.update(1 / 60)
        sets[name] = (crowd, host, [40])
    best = {name: float("inf") for name in sets}
    for _ in range(args.rounds):
        for name, (crowd, host, k) in sets.items():
            t0 = time.process_time()
            for _ in range(15):
                host.apply(k[0] % 400)
                crowd.update(1 / 60)
                k[0] += 1
            best[name] = min(best[name], (time.process_time() - t0) / 15 / n * 1e6)
    for name, us in best.items():
        print(f"{args.backend} N={n}: {name}: {us:.2f} µs per character-frame (CPU)")


if __name__ == "__main__":
    main()
