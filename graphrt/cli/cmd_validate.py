"""`graphrt validate PATH... [--root DIR]... [--strict] [--list-codes] [--format text|json|github]
[--limit NAME=N]...`

Checks graph documents and the rig/clip files they name; prints every problem found.
PATH is a file, a folder (searched recursively for *.yaml, *.yml, *.json, skipping
folders whose name starts with a dot) or a glob (``graphs/**/*.yaml``, quoted so the
shell leaves it alone).

Exit codes: 0 every document valid (warnings allowed unless --strict); 1 a problem in
the input (an invalid, oversized or unreadable document, or a file it names); 2 a usage
error (an unknown option, no PATH, a PATH that does not exist or matches nothing).

``--limit NAME=N`` changes one of the reader's limits (`graphrt.document.limits.Limits`,
docs/format.md "Limits"), e.g. ``--limit max_bytes=1000000`` for a stricter CI.

Output formats (docs/validation.md):
- ``text``: one line per problem, ``FILE:LINE:COL: error[CODE]: message (hint)``, then a
  summary line;
- ``json``: one object, ``{"version": 1, "files": [...], "summary": {...}}``;
- ``github``: GitHub Actions workflow commands, ``::error file=F,line=L,col=C,title=CODE::message``
  (``::warning`` for warnings), then the summary line.
"""
from __future__ import annotations

import argparse
import dataclasses
import gc
import glob
import json
import os
import sys
from pathlib import Path

from ..diagnostics import Diagnostic, Severity
from ..document.limits import DEFAULT_LIMITS, Limits

DOCUMENT_SUFFIXES = (".yaml", ".yml", ".json")
JSON_VERSION = 1
PARALLEL_FROM = 64      # below this many files, one process is faster than starting workers


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="*", metavar="PATH", help="graph files, folders or globs")
    parser.add_argument("--root", action="append", default=[], metavar="DIR",
                        help="another folder rig and clip files may be read from (repeatable)")
    parser.add_argument("--strict", action="store_true", help="warnings fail the run too")
    parser.add_argument("--list-codes", action="store_true", help="print the catalogue of codes and exit")
    parser.add_argument("--format", choices=("text", "json", "github"), default="text",
                        help="output format (default: text)")
    parser.add_argument("--limit", action="append", default=[], metavar="NAME=N",
                        help="change a reader limit, e.g. max_bytes=1000000 (repeatable; names: "
                             + ", ".join(f.name for f in dataclasses.fields(Limits)) + ")")
    parser.add_argument("--jobs", type=int, default=0, metavar="N",
                        help="worker processes for many files (default: one per CPU when there are "
                             f"{PARALLEL_FROM}+ files; 1: none)")


def _usage(message: str) -> int:
    print(f"graphrt validate: error: {message}", file=sys.stderr)
    return 2


def parse_limits(items: list[str]) -> tuple[Limits, str | None]:
    """`Limits` with each ``NAME=N`` of `items` applied, or a usage problem."""
    names = {f.name for f in dataclasses.fields(Limits)}
    changes: dict[str, int] = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or name not in names:
            return DEFAULT_LIMITS, f"--limit {item}: give NAME=N with NAME one of {', '.join(sorted(names))}"
        try:
            changes[name] = int(value.replace("_", ""))
        except ValueError:
            return DEFAULT_LIMITS, f"--limit {item}: {value!r} is not a whole number"
        if changes[name] < 1:
            return DEFAULT_LIMITS, f"--limit {item}: a limit must be 1 or more"
    return dataclasses.replace(DEFAULT_LIMITS, **changes), None


def expand_paths(paths: list[str]) -> tuple[list[Path], str | None]:
    """The document files PATHs name, in order, without duplicates; or a usage problem."""
    out: dict[str, Path] = {}
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found = sorted(_documents_in(p))
            if not found:
                return [], f"no *.yaml, *.yml or *.json files under {raw}"
            for f in found:
                out.setdefault(os.path.normpath(f), f)
        elif p.exists() or os.path.lexists(raw):
            out.setdefault(os.path.normpath(raw), p)
        elif glob.has_magic(raw):
            matches = sorted(glob.glob(raw, recursive=True))
            files = [Path(x) for x in matches if Path(x).is_file()]
            for d in (Path(x) for x in matches if Path(x).is_dir()):
                files += sorted(_documents_in(d))
            if not files:
                return [], f"no file matches {raw}"
            for f in files:
                out.setdefault(os.path.normpath(f), f)
        else:
            return [], f"no such file or folder: {raw}"
    return list(out.values()), None


def _documents_in(folder: Path):
    for dirpath, dirnames, filenames in os.walk(folder):
        dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
        for name in filenames:
            if name.lower().endswith(DOCUMENT_SUFFIXES):
                yield Path(dirpath) / name


def run(args: argparse.Namespace) -> int:
    if args.list_codes:
        return _list_codes(args.format)
    if not args.paths:
        return _usage("give at least one PATH (a graph file, folder or glob)")
    for root in args.root:
        if not Path(root).is_dir():
            return _usage(f"--root: no such folder: {root}")
    files, problem = expand_paths(args.paths)
    if problem is not None:
        return _usage(problem)

    if args.jobs < 0:
        return _usage("--jobs must be 0 (automatic) or more")
    limits, problem = parse_limits(args.limit)
    if problem is not None:
        return _usage(problem)
    reports = validate_all(files, args.root, args.strict, args.jobs, limits)

    out = sys.stdout
    if args.format == "json":
        json.dump(json_report(reports, args.strict), out, indent=2)
        out.write("\n")
    else:
        for _file, _ok, diags in reports:
            for d in diags:
                out.write((github_line(d) if args.format == "github" else d.format()) + "\n")
        out.write(summary_line(reports) + "\n")
    return 0 if all(ok for _f, ok, _d in reports) else 1


_since_collect = 0
COLLECT_EVERY = 100     # files between garbage collections while the collector is paused


def _paused_gc_step() -> None:
    """Validation allocates many short-lived objects; Python's cyclic collector, run on
    allocation counts, costs about a quarter of the time on a batch. The batch runs with
    it paused and collects every COLLECT_EVERY files (networkx graphs hold a few cycles)."""
    global _since_collect
    _since_collect += 1
    if _since_collect >= COLLECT_EVERY:
        _since_collect = 0
        gc.collect()


def _worker_init() -> None:
    gc.disable()


def validate_one(path: Path, roots: list[str], strict: bool,
                 limits: Limits = DEFAULT_LIMITS) -> tuple[str, bool, list[Diagnostic]]:
    """(file, passed, diagnostics) for one document; never raises."""
    from ..compile.validate import validate_file
    if not gc.isenabled():
        _paused_gc_step()
    try:
        diags = validate_file(path, roots, limits=limits).diagnostics
    except Exception as exc:  # a bug of ours must not print a traceback
        diags = [Diagnostic("internal-error", f"graphrt failed while validating this file: "
                            f"{type(exc).__name__}: {exc}", file=str(path),
                            hint="please report it with the file")]
    failed = any(d.is_error or strict for d in diags)
    return str(path), not failed, diags


def validate_all(files: list[Path], roots: list[str], strict: bool, jobs: int = 0,
                 limits: Limits = DEFAULT_LIMITS) -> list:
    """Reports for `files`, in order. Many files are spread over worker processes (each
    keeps its own asset cache); `jobs` 0 picks one per CPU from PARALLEL_FROM files on."""
    workers = jobs or (os.cpu_count() or 1)
    if jobs == 0 and len(files) < PARALLEL_FROM:
        workers = 1
    workers = min(workers, len(files))
    enabled = gc.isenabled()
    gc.disable()
    try:
        if workers <= 1:
            return [validate_one(f, roots, strict, limits) for f in files]
        import concurrent.futures
        import functools
        # The first file here: its imports and loaded assets are inherited by forked workers.
        first = validate_one(files[0], roots, strict, limits)
        rest = files[1:]
        chunk = max(1, len(rest) // (workers * 4))
        try:
            with concurrent.futures.ProcessPoolExecutor(max_workers=workers, initializer=_worker_init) as pool:
                return [first] + list(pool.map(functools.partial(validate_one, roots=roots, strict=strict, limits=limits), rest,
                                               chunksize=chunk))
        except (OSError, concurrent.futures.process.BrokenProcessPool):
            return [first] + [validate_one(f, roots, strict, limits) for f in rest]    # no processes: inline
    finally:
        if enabled:
            gc.enable()


def _counts(reports) -> dict:
    errors = sum(1 for _f, _ok, ds in reports for d in ds if d.is_error)
    warnings = sum(1 for _f, _ok, ds in reports for d in ds if not d.is_error)
    valid = sum(1 for _f, ok, _d in reports if ok)
    return {"files": len(reports), "valid": valid, "invalid": len(reports) - valid,
            "errors": errors, "warnings": warnings}


def summary_line(reports) -> str:
    c = _counts(reports)
    plural = lambda n, word: f"{n} {word}{'' if n == 1 else 's'}"  # noqa: E731
    return (f"{plural(c['files'], 'file')} checked: {c['valid']} valid, {c['invalid']} invalid "
            f"({plural(c['errors'], 'error')}, {plural(c['warnings'], 'warning')})")


def json_report(reports, strict: bool) -> dict:
    """The stable JSON structure (version 1), documented in docs/validation.md."""
    return {
        "version": JSON_VERSION,
        "strict": strict,
        "files": [{"file": f, "valid": ok,
                   "errors": sum(1 for d in ds if d.is_error),
                   "warnings": sum(1 for d in ds if not d.is_error),
                   "diagnostics": [d.to_dict() for d in ds]} for f, ok, ds in reports],
        "summary": _counts(reports),
    }


def _escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape_data(text).replace(":", "%3A").replace(",", "%2C")


def github_line(d: Diagnostic) -> str:
    """One GitHub Actions annotation: ``::error file=F,line=L,col=C,title=CODE::message``."""
    kind = "error" if d.severity is Severity.ERROR else "warning"
    props = []
    if d.file:
        props.append(f"file={_escape_property(d.file)}")
    if d.line:
        props.append(f"line={d.line}")
        props.append(f"col={d.column or 1}")
    props.append(f"title={_escape_property(d.code)}")
    message = d.message + (f" ({d.hint})" if d.hint else "")
    if d.path:
        message += f" [at {d.path_str()}]"
    return f"::{kind} {','.join(props)}::{_escape_data(message)}"


def _list_codes(fmt: str) -> int:
    from ..compile.codes import all_codes
    codes = all_codes()
    if fmt == "json":
        json.dump({"version": JSON_VERSION, "codes": [c.to_dict() for c in codes.values()]}, sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    width = max(len(c) for c in codes)
    for info in codes.values():
        sys.stdout.write(f"{info.code:<{width}}  {info.severity.value:<7}  {info.summary}\n")
    return 0
