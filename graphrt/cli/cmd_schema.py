"""`graphrt schema [-o FILE]`: write the JSON Schema of the document format."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("-o", "--output", metavar="FILE",
                        help="write the schema to FILE (e.g. schemas/graph.schema.json) "
                             "instead of standard output")


def run(args: argparse.Namespace) -> int:
    from ..document.schema import schema_text

    text = schema_text()
    if not args.output:
        sys.stdout.write(text)
        return 0
    try:
        # as `graphrt run --out` and `convert -o`: the folder is made when missing
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text(text, encoding="utf-8")
    except OSError as exc:
        print(f"graphrt schema: cannot write {args.output}: {exc.strerror or exc}", file=sys.stderr)
        return 1
    return 0
