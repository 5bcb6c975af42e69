"""The `redarm` command line: one subcommand per module redarm/cli/cmd_*.py, found at start-up."""
import argparse
import importlib
import json
import pkgutil
import sys

from ..errors import RedarmError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="redarm",
        description="Drive, plan for, analyse and simulate the redarm planar redundant arm.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if info.name.startswith("cmd_"):
            module = importlib.import_module(f"{__name__}.{info.name}")
            module.register(sub)  # each adds its parser and sets func=handler(args) -> int
    return parser


def emit_json(obj) -> None:
    """Print one JSON document on stdout (the --json output of every command)."""
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except RedarmError as exc:
        print(f"redarm {args.command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"redarm {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `redarm ... | head`: the reader left; no trace, and none at exit
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
