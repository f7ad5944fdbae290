"""The argument parser of every `gamellm` command: a flag mistake is one line, not a usage block.

argparse answers a mistake with the whole usage block and then the error. A user who typed
`--planner gme-llm` needs the one line that names the flag, the closest valid value and where
the usage is (`--help`); so does an unknown flag (with the closest known flag) and a flag
without its value. Sub-parsers inherit the class, so every command gets the same behaviour.
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
from collections.abc import Iterable, Sequence
from typing import Any, NoReturn


def closest(word: str, candidates: Iterable[str]) -> str | None:
    """The candidate closest to `word` when one is close enough to be a likely typo."""
    matches = difflib.get_close_matches(word, list(candidates), n=1, cutoff=0.6)
    return matches[0] if matches else None


class Parser(argparse.ArgumentParser):
    """`argparse.ArgumentParser` whose errors are one line on stderr (exit status 2)."""

    def error(self, message: str) -> NoReturn:
        """Print `PROG: error: MESSAGE (see PROG --help)` and exit 2."""
        message = re.sub(r"^argument ([^:]+): ", r"\1: ", message)
        message = message.replace("expected one argument", "needs a value")
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(2)

    def _check_value(self, action: argparse.Action, value: Any) -> None:
        """Refuse a value outside `action.choices`, naming the closest one when there is one."""
        choices = action.choices
        if choices is None or value in choices:
            return
        names = [str(c) for c in choices]
        match = closest(str(value), names)
        hint = f"did you mean {match!r}?" if match else f"choose from {', '.join(names)}"
        if isinstance(action, argparse._SubParsersAction):
            raise argparse.ArgumentError(None, f"unknown command {value!r} ({hint})")
        raise argparse.ArgumentError(action, f"unknown value {value!r} ({hint})")

    def parse_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> argparse.Namespace:
        """Parse like argparse, but name an unknown flag in the parser of its command (with the
        closest flag that command knows), not in the top-level one."""
        parsed, extra = self.parse_known_args(args, namespace)
        if extra:
            owner = self._command_parser(parsed)
            word = extra[0]
            flag = word.split("=", 1)[0]
            known = [s for a in owner._actions for s in a.option_strings]
            what = "unknown flag" if flag.startswith("-") else "unexpected argument"
            match = closest(flag, known) if flag.startswith("-") else None
            owner.error(f"{what} {word!r}" + (f" (did you mean {match}?)" if match else ""))
        return parsed

    def _command_parser(self, parsed: argparse.Namespace) -> Parser:
        """The deepest sub-command parser the parsed arguments chose (self when none)."""
        parser: Parser = self
        while True:
            sub = next(
                (a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None
            )
            if sub is None:
                return parser
            chosen = getattr(parsed, sub.dest, None) if sub.dest != argparse.SUPPRESS else None
            child = sub.choices.get(chosen) if chosen is not None else None
            if not isinstance(child, Parser):
                return parser
            parser = child
