"""`graphrt convert STATE_MACHINE.txt [--rig FILE] [--clips DIR] [-o FILE.yaml]`

Turns the lecture's text form of a state machine into a graph document (rules in
`graphrt.document.textform`). With `--rig` and `--clips` the document is complete and
is validated before it is written; without them it carries placeholder paths.
Exit 0 written, 1 a problem in the input (syntax, missing clips, invalid result), 2 usage.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..diagnostics import GraphrtError
from ..document import textform


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("input", metavar="STATE_MACHINE.txt", help="the text form: `stand { JUMP_PRESS crouch }` per line")
    parser.add_argument("--rig", metavar="FILE", help="the rig file (.skel, .bvh, .gltf) the document names")
    parser.add_argument("--clips", metavar="DIR", help="folder holding one clip per state, named <state>.anim (or .bvh/.gltf/.glb)")
    parser.add_argument("-o", "--output", metavar="FILE.yaml", help="where to write (default: standard output)")
    parser.add_argument("--name", help="machine and document name (default: the input file's stem)")


def _fail(message: str, code: int) -> int:
    print(f"graphrt convert: {message}", file=sys.stderr)
    return code


def run(args: argparse.Namespace) -> int:
    source = Path(args.input)
    if not source.is_file():
        return _fail(f"no such file: {source}", 2)
    if args.rig and not Path(args.rig).is_file():
        return _fail(f"--rig: no such file: {args.rig}", 2)
    if args.clips and not Path(args.clips).is_dir():
        return _fail(f"--clips: no such folder: {args.clips}", 2)
    output = Path(args.output) if args.output else None
    out_dir = output.resolve().parent if output else Path.cwd()
    try:
        machine = textform.read_text_machine(source)
        if args.name:
            machine.name = textform.machine_name(args.name)
        rig_ref = textform.relative_ref(Path(args.rig), out_dir) if args.rig else None
        clip_refs = None
        if args.clips:
            found = textform.find_clips(machine, Path(args.clips))
            clip_refs = {state: textform.relative_ref(path, out_dir) for state, path in found.items()}
    except GraphrtError as exc:
        for d in exc.errors:
            print(d.format(), file=sys.stderr)
        return 1
    doc = textform.to_document(machine, rig=rig_ref, clips=clip_refs)
    complete = rig_ref is not None and clip_refs is not None
    header = None if complete else (
        f"Converted from {source.name} by graphrt convert. The rig and clip paths are placeholders:\n"
        f"fill them in, or run `graphrt convert {source.name} --rig RIG --clips DIR`.")
    text = textform.dump_yaml(doc, schema_ref=textform.schema_reference(output), header=header)
    if complete:
        problems = _validate(text, output, out_dir)
        if problems is not None:
            for line in problems:
                print(line, file=sys.stderr)
            return 1
    if output is None:
        sys.stdout.write(text)
    else:
        try:
            output.parent.mkdir(parents=True, exist_ok=True)
            output.write_text(text, encoding="utf-8")
        except OSError as exc:
            return _fail(f"cannot write {output}: {exc.strerror or exc}", 1)
    outside = [r for r in [rig_ref, *(clip_refs or {}).values()] if r and (r.startswith("../") or r.startswith("/"))]
    if outside:
        print(f"graphrt convert: note: {len(outside)} file(s) lie outside the output's folder; "
              "validate with --root DIR naming their folder", file=sys.stderr)
    return 0


def _validate(text: str, output: Path | None, out_dir: Path) -> list[str] | None:
    """Errors of the converted document (None when valid). Files outside the output
    folder are allowed here: the user named them on the command line."""
    from ..compile.validate import validate_text
    name = str(output) if output else str(out_dir / "<converted>.yaml")
    result = validate_text(text, file=name, base_dir=out_dir, roots=("/",))
    errors = [d for d in result.diagnostics if d.is_error]
    if not errors:
        return None
    return ["graphrt convert: the converted document does not validate:"] + [d.format() for d in errors]
