"""Exception types shared by every layer.

`InputError` is a user mistake (bad file, flag, spec): the CLI prints its one-line message and
exits 2. `RunError` means a run could not reach its result (solver failed, the model never gave a
valid answer): exit 1. Anything else escaping to the CLI is a bug in gamellm.
"""

from __future__ import annotations


class GameLLMError(Exception):
    """Base class of every error gamellm raises on purpose."""


class InputError(GameLLMError, ValueError):
    """Invalid user input; the message names the field and the problem in one line."""


class RunError(GameLLMError, RuntimeError):
    """A run could not reach its result; the message says why."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised by the CLI where the program is (as Ctrl-C raises KeyboardInterrupt), so
    that a run can record that it was interrupted before the process ends."""
