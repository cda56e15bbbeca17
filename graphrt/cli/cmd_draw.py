"""`graphrt draw GRAPH [-o FILE.svg|.png|.dot]`: the graph and its machines as a picture.

The picture comes from the typed DAG (see graphrt.viz.draw): dataflow nodes left to
right, machines as state boxes with labelled transitions, nested machines and
subgraphs as frames inside the frame that uses them. `.svg` and `.dot` need nothing
beyond graphrt; `.png` needs matplotlib (`pip install 'graphrt[plot]'`).

Exit codes: 0 written, 1 the document cannot be read (diagnostics on stderr) or the
picture cannot be made (matplotlib missing), 2 usage (unknown suffix, no such file).
A document that reads but does not validate is drawn, with a note on stderr giving
its number of errors.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from graphrt.diagnostics import GraphrtError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("graph", metavar="GRAPH", help="a graph document (.yaml, .yml or .json)")
    parser.add_argument("-o", "--output", metavar="FILE", default=None,
                        help="FILE.svg, FILE.png or FILE.dot (default: GRAPH with .svg beside it)")
    parser.add_argument("--root", metavar="DIR", action="append", default=[],
                        help="accepted for symmetry with validate/run; drawing reads no asset files")


def run(args: argparse.Namespace) -> int:
    from graphrt.viz.draw import FORMATS, draw

    source = Path(args.graph)
    if not source.is_file():
        print(f"graphrt: error: no such graph file: {source}", file=sys.stderr)
        return 2
    out = Path(args.output) if args.output else source.with_suffix(".svg")
    if out.suffix.lower() not in FORMATS:
        print(f"graphrt: error: cannot draw to '{out.name}': choose a .svg, .png or .dot file", file=sys.stderr)
        return 2
    try:
        draw(source, out)
    except GraphrtError as exc:
        for diagnostic in exc.errors:
            # a picture problem (matplotlib missing) has no input position: name the output
            print((diagnostic if diagnostic.file else dataclasses.replace(diagnostic, file=str(out))).format(),
                  file=sys.stderr)
        from .hints import wrong_kind_hint
        hint = wrong_kind_hint("draw", source)
        if hint:
            print(hint, file=sys.stderr)
        return 1
    print(out)
    _note_problems(source, args.root)
    return 0


def _note_problems(source: Path, roots: list[str]) -> None:
    """An invalid document is drawn (the picture helps to see a cycle or a stray
    reference), but not silently: say how many errors `graphrt validate` lists."""
    from graphrt.compile.validate import validate_file

    errors = validate_file(source, roots, load_assets=False).errors
    if errors:
        print(f"graphrt draw: note: the document has {len(errors)} error{'s' if len(errors) > 1 else ''} "
              f"(the first: {errors[0].code}); `graphrt validate {source}` lists them", file=sys.stderr)
