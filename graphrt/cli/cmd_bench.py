"""`graphrt bench`: µs per character-frame of the reference crowd graph.

    graphrt bench                          # N = 1, 100, 1,000, 10,000 in float64
    graphrt bench --count 1000 --dtype float32 --json
    graphrt bench --large                  # also N = 100,000

Prints a table (or, with --json, one JSON object ``{"rows": [...], ...}``); progress
goes to stderr. What is measured and how: docs/performance.md.
"""
from __future__ import annotations

import argparse
import json
import sys


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--count", type=int, action="append", metavar="N",
                        help="number of characters (repeatable; default 1, 100, 1000, 10000)")
    parser.add_argument("--large", action="store_true", help="also measure N = 100,000")
    parser.add_argument("--json", action="store_true", help='print one JSON object {"rows": [...]}')
    parser.add_argument("--frames", type=int, default=60, metavar="F", help="timed updates per run (default 60)")
    parser.add_argument("--repeats", type=int, default=5, help="runs per row; the median is reported (default 5)")
    parser.add_argument("--warmup", type=int, default=60, help="updates before timing (default 60)")
    parser.add_argument("--load-repeats", type=int, default=3, metavar="K",
                        help="loads of the reference graph timed after the first (default 3)")
    parser.add_argument("--dtype", action="append", choices=("float64", "float32"),
                        help="pose dtype (repeatable; default float64)")
    parser.add_argument("--backend", action="append", choices=("numpy", "numba", "auto"),
                        help="kernel backend (repeatable; default $GRAPHRT_BACKEND or numpy; numba needs graphrt[fast])")
    parser.add_argument("--no-naive", action="store_true", help="skip the naive per-character baseline")
    parser.add_argument("--no-shares", action="store_true", help="skip the phase shares pass")
    parser.add_argument("--write", metavar="DIR", help="write the reference graph and assets into DIR and keep them")
    parser.add_argument("--tune-allocator", action="store_true",
                        help="raise glibc's mmap/trim thresholds first (process-wide; see docs/performance.md)")
    parser.add_argument("--quiet", action="store_true", help="no progress on stderr")


def run(args: argparse.Namespace) -> int:
    from graphrt.bench.suite import DEFAULT_COUNTS, LARGE_COUNT, BenchConfig, format_table, run_benchmark

    counts = list(args.count or DEFAULT_COUNTS)
    if args.large and LARGE_COUNT not in counts:
        counts.append(LARGE_COUNT)
    bad = [n for n in counts if n < 1]
    if bad or args.frames < 1 or args.repeats < 1 or args.warmup < 0:
        print("graphrt bench: --count, --frames and --repeats must be positive, --warmup not negative",
              file=sys.stderr)
        return 2
    from graphrt.runtime.backend import resolve
    try:
        # --backend (repeatable), else $GRAPHRT_BACKEND, else numpy.
        backends = tuple(dict.fromkeys(resolve(b) for b in (args.backend or (None,))))
    except ValueError as exc:
        print(f"graphrt bench: {exc} (from $GRAPHRT_BACKEND)", file=sys.stderr)
        return 2
    except ImportError as exc:
        print(f"graphrt bench: {exc}", file=sys.stderr)
        return 1
    config = BenchConfig(counts=tuple(counts), dtypes=tuple(args.dtype or ("float64",)), backends=backends,
                         frames=args.frames,
                         repeats=args.repeats, warmup=args.warmup, naive=not args.no_naive,
                         shares=not args.no_shares, folder=args.write,
                         load_repeats=max(0, args.load_repeats), tune_allocator=args.tune_allocator)
    progress = None if args.quiet else (lambda msg: print(f"graphrt bench: {msg}", file=sys.stderr, flush=True))
    result = run_benchmark(config, progress)
    if args.json:
        print(json.dumps(result, indent=None))
    else:
        print(format_table(result))
    return 0
