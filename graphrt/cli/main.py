"""`graphrt` entry point: dispatches to one module per subcommand.

Each `graphrt/cli/cmd_<name>.py` defines `add_arguments(parser)` and `run(args) -> int`
(the exit code). Exit codes: 0 success, 1 a problem in the input, 2 a usage error.
"""
from __future__ import annotations

import argparse
import importlib
import sys

COMMANDS: dict[str, str] = {
    "validate": "check graph documents (exit 0 valid, 1 invalid input, 2 usage)",
    "run": "run a graph for a number of frames and write the poses",
    "schema": "write the JSON Schema of the document format",
    "convert": "convert the lecture's text form of a state machine to YAML",
    "draw": "draw a graph and its machines (.svg, .png or .dot)",
    "plot": "plot a clip's channel curves, or a run's parameters, weights and states",
    "inspect": "summarise a .skel .skin .anim .bvh .gltf .glb file",
    "bench": "measure µs per character-frame on the reference crowd graph",
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # usage errors exit 2, as argparse does, with our prefix
        self.print_usage(sys.stderr)
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="graphrt", description="Animation blend graphs and state machines.")
    from graphrt import __version__
    parser.add_argument("--version", action="version", version=f"graphrt {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, help_text in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        try:
            module = importlib.import_module(f"graphrt.cli.cmd_{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"graphrt.cli.cmd_{name}":
                raise
            p.set_defaults(_module=None)
            continue
        module.add_arguments(p)
        p.set_defaults(_module=module)
    return parser


def _subparser(parser: argparse.ArgumentParser, name: str) -> argparse.ArgumentParser | None:
    for action in parser._subparsers._group_actions if parser._subparsers else ():
        if isinstance(action, argparse._SubParsersAction):
            return action.choices.get(name)
    return None


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        # Report unknown options with the subcommand's own usage, not the top level's.
        sub = _subparser(parser, args.command) if args.command else None
        (sub or parser).error(f"unrecognized arguments: {' '.join(extra)}")
    if not args.command:
        parser.print_help()
        return 2
    if args._module is None:
        print(f"graphrt: '{args.command}' is not available in this build", file=sys.stderr)
        return 2
    try:
        return int(args._module.run(args) or 0)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
