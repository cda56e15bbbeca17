"""`graphrt inspect FILE`: a readable summary of a rig, clip or skin file.

Works for every format `graphrt.formats` reads (.skel .anim .skin .bvh .gltf .glb).
Exit codes: 0 printed, 1 the file is bad (the diagnostic goes to stderr),
2 the file does not exist (or a usage error).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graphrt.diagnostics import FormatError

_USAGE_CODES = {"file-not-found"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="a .skel .anim .skin .bvh .gltf or .glb file")
    parser.add_argument("--rig", metavar="SKEL", default=None,
                        help="name an .anim's channels after this rig's floats")


def run(args: argparse.Namespace) -> int:
    from graphrt import formats

    path = Path(args.file)
    if args.rig and path.suffix.lower() != ".anim":
        print(f"graphrt: --rig applies to .anim files only, not '{path.name}'", file=sys.stderr)
        return 2
    try:
        options = {"rig": formats.load_rig(args.rig)} if args.rig else {}
        text = formats.describe(path, **options)
    except FormatError as exc:
        for diagnostic in exc.errors:
            print(diagnostic.format(), file=sys.stderr)
        return 2 if any(d.code in _USAGE_CODES for d in exc.errors) else 1
    print(text)
    return 0
