"""Output helpers: machine-readable JSON on stdout, everything for people on stderr."""

from __future__ import annotations

import json
import math
import sys
from typing import Any


def _json_safe(value: Any) -> Any:
    """Turn numpy scalars/arrays and non-finite floats into plain JSON values."""
    if hasattr(value, "tolist"):
        value = value.tolist()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


def emit_json(payload: Any) -> None:
    """Print one JSON document to stdout (the only thing a --json run prints there)."""
    sys.stdout.write(json.dumps(_json_safe(payload), indent=None) + "\n")
    sys.stdout.flush()


def note(message: str) -> None:
    """A line for people: always stderr, so stdout stays parseable."""
    print(message, file=sys.stderr)
