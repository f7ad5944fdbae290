"""The `gamellm` command: one thin sub-command module per command, over the Python API.

Each module in `COMMANDS` exposes `register(subparsers)`, which adds its parser and sets
`func(args) -> int` as the handler; every task known to the registry (the built-in ones,
package entry points, $GAMELLM_TASKS) gets the one episodes command (`cli.episodes`).
Exit codes: 0 done, 1 the run could not reach its result, 2 a user mistake (one line on stderr,
no traceback; a flag mistake too, by `cli._parser.Parser`); 130 after Ctrl-C or SIGTERM, which
a run folder records as "interrupted".
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import signal
import sys
import threading
from collections.abc import Iterator, Sequence
from types import FrameType

from gamellm import __version__
from gamellm.cli._parser import Parser
from gamellm.errors import InputError, RunError, Terminated
from gamellm.games.equilibria.concepts import discovery_problems
from gamellm.harness.registry import env_problems as task_env_problems
from gamellm.harness.registry import get_task, register_path, task_names
from gamellm.knobs import KnobError
from gamellm.tasks import BUILTIN_TASKS

COMMANDS: tuple[str, ...] = (
    "solve",
    "llm",
    "drive",
    "scenario",
    "tune",
    "schema",
    "studio",
    "sweep",
    "probe",
)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """Assemble the top-level parser: the command modules, then one episodes command per task.

    With `command` (the name a process was started with), only that command's parser is
    registered, so that a process does not import every other command's modules (the trajectory
    solver for `gamellm poacher`, the task simulators for `gamellm solve`); a name that is
    neither a command nor a task registers everything, for the full help and the suggestions."""
    from gamellm.cli.episodes import register_task_command

    parser = Parser(
        prog="gamellm",
        description="LLMs design game-theoretic objectives; solvers play the games.",
    )
    parser.add_argument("--version", action="version", version=f"gamellm {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for problem in discovery_problems():
        print(f"gamellm: warning: concept not loaded: {problem}", file=sys.stderr)
    for problem in task_env_problems():
        print(f"gamellm: warning: task not loaded: {problem}", file=sys.stderr)
    for name, path in BUILTIN_TASKS.items():
        register_path(name, path)
    tasks = [name for name in task_names() if name not in COMMANDS]
    if command in COMMANDS:
        commands, tasks = [command], []
    elif command in tasks:
        commands, tasks = [], [command]
    else:
        commands = list(COMMANDS)
    for name in commands:
        importlib.import_module(f"gamellm.cli.{name}").register(subparsers)
    for name in tasks:
        try:
            task = get_task(name)
        except InputError as exc:
            print(f"gamellm: warning: task {name!r} not loaded: {exc}", file=sys.stderr)
            continue
        register_task_command(subparsers, task)
    return parser


def _command_name(argv: Sequence[str] | None) -> str | None:
    """The command a command line names: its first word, unless that is an option."""
    words = list(sys.argv[1:] if argv is None else argv)
    return words[0] if words and not words[0].startswith("-") else None


def command_parsers() -> dict[str, argparse.ArgumentParser]:
    """Every command's and sub-command's parser by its full name ('' is `gamellm` itself), for
    the generated CLI reference and the help-text checks."""
    out: dict[str, argparse.ArgumentParser] = {}

    def walk(parser: argparse.ArgumentParser, name: str) -> None:
        out[name] = parser
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for sub_name, sub in action.choices.items():
                    walk(sub, f"{name} {sub_name}".strip())

    walk(build_parser(), "")
    return out


def _terminate(signum: int, frame: FrameType | None) -> None:
    raise Terminated("terminated (SIGTERM)")


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """While a command runs, SIGTERM raises `Terminated` (as Ctrl-C raises KeyboardInterrupt),
    so that the run folder records the interruption; the previous handler comes back after."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    parser = build_parser(_command_name(argv))
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        with _sigterm_raises():
            return int(args.func(args) or 0)
    except KnobError as exc:  # the library names fields; a command's user knows them as flags
        print(f"gamellm {args.command}: error: {exc.with_flags()}", file=sys.stderr)
        return 2
    except InputError as exc:
        print(f"gamellm {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"gamellm {args.command}: failed: {exc}", file=sys.stderr)
        return 1
    except Terminated as exc:  # as Ctrl-C, and as `gamellm sweep` treats SIGTERM
        print(f"gamellm {args.command}: {exc}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print(f"gamellm {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
