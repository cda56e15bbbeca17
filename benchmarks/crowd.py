"""The crowd benchmark as a script: the same measurements as `graphrt bench`.

    .venv/bin/python benchmarks/crowd.py                       # table
    .venv/bin/python benchmarks/crowd.py --count 1000 --json   # one JSON object
    .venv/bin/python benchmarks/crowd.py --large --dtype float32

Every option of `graphrt bench` is accepted (see `graphrt bench --help`);
docs/performance.md explains the figures.
"""
from __future__ import annotations

import argparse
import sys

from graphrt.cli import cmd_bench


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="benchmarks/crowd.py", description=__doc__.splitlines()[0])
    cmd_bench.add_arguments(parser)
    return cmd_bench.run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
