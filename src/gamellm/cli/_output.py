"""Output helpers: machine-readable JSON on stdout, everything for people on stderr."""

from __future__ import annotations

import json
import sys
from typing import Any

from gamellm.runfolder import json_safe


def emit_json(payload: Any) -> None:
    """Print one JSON document to stdout (the only thing a --json run prints there)."""
    sys.stdout.write(json.dumps(json_safe(payload), indent=None) + "\n")
    sys.stdout.flush()


def note(message: str) -> None:
    """A line for people: always stderr, so stdout stays parseable."""
    print(message, file=sys.stderr)
