"""`graphrt convert STATE_MACHINE.txt [--rig FILE] [--clips DIR] [-o FILE.yaml]`

Turns the lecture's text form of a state machine into a graph document (rules in
`graphrt.document.textform`). With `--rig` and `--clips` the document is complete and
is validated before it is written; without them it carries placeholder paths. Warnings
of the converted document (a machine that waits for NEAR_GROUND needs a `mover:`) go to
standard error either way.
Exit 0 written, 1 a problem in the input (syntax, missing clips, invalid result), 2 usage.
"""
from __future__ import annotations

import argparse
import os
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
    notes = [] if complete else [
        f"Converted from {source.name} by graphrt convert. The rig and clip paths are placeholders:\n"
        f"fill them in, or run `graphrt convert {source.name} --rig RIG --clips DIR`."]
    mover = textform.mover_note(machine)
    if mover:
        notes.append(mover)
    header = "\n".join(notes) or None
    schema_ref = textform.schema_reference(output)
    text = textform.dump_yaml(doc, schema_ref=schema_ref, header=header)
    errors, warnings = _validate(text, output, out_dir, load_assets=complete)
    if complete and errors:
        print("graphrt convert: the converted document does not validate:", file=sys.stderr)
        for d in errors:
            print(d.format(), file=sys.stderr)
        return 1
    for d in warnings:              # e.g. needs-mover: the lecture's jump waits for NEAR_GROUND
        print(d.format(), file=sys.stderr)
    if output is None:
        sys.stdout.write(text)
    else:
        try:
            output.parent.mkdir(parents=True, exist_ok=True)
            output.write_text(text, encoding="utf-8")
        except OSError as exc:
            return _fail(f"cannot write {output}: {exc.strerror or exc}", 1)
    _note_missing_schema(schema_ref, out_dir)
    outside = [r for r in [rig_ref, *(clip_refs or {}).values()] if r and (r.startswith("../") or r.startswith("/"))]
    if outside:
        print(f"graphrt convert: note: {len(outside)} file(s) lie outside the output's folder; "
              "validate with --root DIR naming their folder", file=sys.stderr)
    return 0


def _validate(text: str, output: Path | None, out_dir: Path, *, load_assets: bool):
    """(errors, warnings) of the converted document. Files outside the output folder are
    allowed here: the user named them on the command line. A template (placeholder
    paths) is checked without its assets: its errors are the missing files, expected;
    its warnings still count."""
    from ..compile.validate import validate_text
    name = str(output) if output else "<stdout>"
    result = validate_text(text, file=name, base_dir=out_dir, roots=("/",), load_assets=load_assets)
    return result.errors, result.warnings


def _note_missing_schema(schema_ref: str, out_dir: Path) -> None:
    """The modeline's last fallback names `schemas/graph.schema.json` beside the output
    (no repository schema above it, and an installed graphrt carries no schema file):
    say how to make the file the modeline points at, so editors can check the YAML."""
    if (out_dir / schema_ref).is_file():
        return
    target = os.path.relpath(out_dir / schema_ref)
    print(f"graphrt convert: note: the modeline points at {schema_ref} beside the output, which does not "
          f"exist; `graphrt schema -o {target}` writes it (editors with the YAML language server then "
          "complete and check the document)", file=sys.stderr)
