"""The `gamellm` command: one sub-command module per task, each a thin layer over the API.

Each module in `COMMANDS` exposes `register(subparsers)`, which adds its parser and sets
`func(args) -> int` as the handler. Exit codes: 0 done, 1 the run could not reach its result,
2 a user mistake (one line on stderr, no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from gamellm import __version__
from gamellm.errors import InputError, RunError

COMMANDS: tuple[str, ...] = ("solve", "llm", "drive", "tune", "transport", "poacher")


def build_parser() -> argparse.ArgumentParser:
    """Assemble the top-level parser from every registered command module."""
    parser = argparse.ArgumentParser(
        prog="gamellm",
        description="LLMs design game-theoretic objectives; solvers play the games.",
    )
    parser.add_argument("--version", action="version", version=f"gamellm {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        importlib.import_module(f"gamellm.cli.{name}").register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"gamellm {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"gamellm {args.command}: failed: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"gamellm {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
