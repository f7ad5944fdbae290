"""Checks shared by the game type and its file readers, with errors that name the field."""

from __future__ import annotations

import math
from collections.abc import Sequence
from decimal import Decimal
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.errors import InputError


def label_list(field: str, labels: Any) -> tuple[str, ...]:
    """Validate a list of labels: non-empty strings (numbers are accepted), unique."""
    if isinstance(labels, str | bytes) or not isinstance(labels, Sequence):
        raise InputError(f"{field}: expected a list of labels, got {type(labels).__name__}")
    out: list[str] = []
    for k, label in enumerate(labels):
        if isinstance(label, bool) or not isinstance(label, str | int | float):
            raise InputError(f"{field}[{k}]: expected a string label, got {type(label).__name__}")
        text = str(label).strip()
        if not text:
            raise InputError(f"{field}[{k}]: empty label")
        if text in out:
            raise InputError(f"{field}: duplicate label {text!r}")
        out.append(text)
    return tuple(out)


def first_bad_index(arr: NDArray[np.float64]) -> tuple[int, ...]:
    """Index of the first non-finite entry of `arr` (which must have one)."""
    return tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])


def _holds_bool(value: Any) -> bool:
    if isinstance(value, list | tuple):
        return any(_holds_bool(v) for v in value)
    return isinstance(value, bool | np.bool_)


def float_array(field: str, value: Any) -> NDArray[np.float64]:
    """Convert nested lists to a float array with errors that name the field."""
    if _holds_bool(value):
        raise InputError(f"{field}: expected numbers, got true/false")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{field}: not a rectangular array of numbers ({exc})") from None
    except OverflowError:
        raise InputError(f"{field}: a number is too large for a float") from None
    if arr.dtype == object:
        raise InputError(f"{field}: not a rectangular array of numbers")
    return arr


def to_fraction(value: Any) -> Fraction:
    """One payoff as an exact fraction; a float counts as the shortest decimal that is it.

    `Fraction(repr(x))` gives back the number as written in a JSON or YAML file (`0.1` is
    1/10, not the binary double nearest to it), which is the game its author meant.
    """
    if isinstance(value, Fraction):
        return value
    if isinstance(value, bool):
        raise TypeError("a boolean is not a payoff")
    if isinstance(value, int | np.integer):
        return Fraction(int(value))
    if isinstance(value, Decimal):
        return Fraction(value)
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"not a finite number ({number})")
    return Fraction(repr(number))


def exact_array(field: str, value: Any) -> NDArray[np.object_] | None:
    """The payoffs as an object array of `Fraction` when `value` holds any Fraction, else None.

    A float array (the common case) is never scanned; exact payoffs come from `.nfg` files or
    from callers that pass `fractions.Fraction` entries on purpose.
    """
    if isinstance(value, np.ndarray) and value.dtype != object:
        return None
    try:
        arr = np.asarray(value, dtype=object)
    except ValueError:
        return None  # ragged: float_array reports it
    flat = arr.ravel()
    if not any(isinstance(v, Fraction) for v in flat):
        return None
    out = np.empty(arr.shape, dtype=object)
    out_flat = out.reshape(-1)
    for k, v in enumerate(flat):
        try:
            out_flat[k] = to_fraction(v)
        except (TypeError, ValueError) as exc:
            idx = "][".join(map(str, np.unravel_index(k, arr.shape)))
            raise InputError(f"{field}[{idx}]: not an exact number ({exc})") from None
    return out


def players_and_actions(
    players: Sequence[Any], actions: Any
) -> tuple[tuple[str, ...], list[tuple[str, ...]]]:
    """A game's players (at least 2, distinct labels) and one non-empty list of distinct
    action labels per player, or an InputError naming the first problem."""
    players_t = label_list("players", players)
    if len(players_t) < 2:
        raise InputError(f"players: a game needs at least 2 players, got {len(players_t)}")
    if isinstance(actions, str | bytes) or not isinstance(actions, Sequence):
        raise InputError("actions: expected one list of action labels per player")
    if len(actions) != len(players_t):
        raise InputError(
            f"actions: expected {len(players_t)} action lists (one per player), got {len(actions)}"
        )
    actions_t = []
    for i, acts in enumerate(actions):
        labels = label_list(f"actions[{i}] ({players_t[i]})", acts)
        if not labels:
            raise InputError(f"actions[{i}] ({players_t[i]}): empty action list")
        actions_t.append(labels)
    return players_t, actions_t
