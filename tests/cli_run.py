"""Run the `gamellm` command in this process, as a test's subprocess would have run it, without
the interpreter start-up and imports (about 0.9 s a run).

`run_cli(argv, capture)` calls `gamellm.cli.main(argv)` and gives what a finished process gives:
the exit status (a `SystemExit` from argparse, `--help` or `--version` becomes its code, as in
`sys.exit`), stdout and stderr. Pass pytest's `capfd` where worker processes or C libraries may
write (what they print to the file descriptors is captured, as from a subprocess), else `capsys`.
For the duration of the run, `env` changes the environment (None removes a variable), `cwd` is
the working directory, and the concept and task registries start empty, as in a new process
(both remember what they found or were given; a run would otherwise see the test's
registrations and an earlier run's $GAMELLM_CONCEPTS). Everything is restored afterwards.

A subprocess stays where the test is about the process: signals and kills, the console script
or `python -m gamellm` themselves, state that a run leaves behind in its process.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from os import PathLike

import pytest

from gamellm.cli import main
from gamellm.games.equilibria import concepts
from gamellm.harness import registry


@dataclass(frozen=True)
class CliResult:
    """A finished in-process run, read like `subprocess.CompletedProcess`."""

    returncode: int
    stdout: str
    stderr: str


def exit_status(code: object) -> int:
    """The exit status of a process that ends with `sys.exit(code)`."""
    if code is None:
        return 0
    if isinstance(code, int):
        return code
    print(code, file=sys.stderr)  # as the interpreter does with a non-integer code
    return 1


def run_cli(
    argv: Sequence[str | PathLike[str]],
    capture: pytest.CaptureFixture[str],
    *,
    env: Mapping[str, str | None] | None = None,
    cwd: str | PathLike[str] | None = None,
) -> CliResult:
    """`gamellm ARGV` in this process: its exit status, stdout and stderr (see the module)."""
    capture.readouterr()  # drop what the test printed before
    with pytest.MonkeyPatch.context() as patch:
        for name, value in (env or {}).items():
            if value is None:
                patch.delenv(name, raising=False)
            else:
                patch.setenv(name, value)
        if cwd is not None:
            patch.chdir(cwd)
        patch.setattr(concepts, "_registered", {})
        patch.setattr(concepts, "_problems", [])
        patch.setattr(concepts, "_discovered", False)
        patch.setattr(registry, "_paths", {})
        patch.setattr(registry, "_loaded", {})
        try:
            code = main([str(arg) for arg in argv])
        except SystemExit as stop:
            code = exit_status(stop.code)
        sys.stdout.flush()
        sys.stderr.flush()
        out, err = capture.readouterr()
    return CliResult(code, out, err)
