"""Argument types shared by every command line, so each integer flag rejects bad values alike."""

from __future__ import annotations

import argparse
from collections.abc import Callable


def int_at_least(low: int, name: str = "integer") -> Callable[[str], int]:
    """An argparse `type=` that accepts whole numbers >= `low` with a one-line error otherwise."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be at least {low}, got {value}")
        return value

    parse.__name__ = name  # argparse names the type in its "invalid ... value" message
    return parse


def int_between(low: int, high: int, name: str = "integer") -> Callable[[str], int]:
    """An argparse `type=` that accepts whole numbers within [low, high]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"must be within [{low}, {high}], got {value}")
        return value

    parse.__name__ = name
    return parse


def float_between(low: float, high: float, name: str = "number") -> Callable[[str], float]:
    """An argparse `type=` that accepts finite numbers within [low, high]."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not low <= value <= high:  # NaN fails this too
            raise argparse.ArgumentTypeError(f"must be within [{low:g}, {high:g}], got {value}")
        return value

    parse.__name__ = name
    return parse


#: a sampling temperature in [0, 2]
temperature = float_between(0.0, 2.0, "temperature")
