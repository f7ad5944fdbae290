"""Checks shared by the game type and its file readers, with errors that name the field."""

from __future__ import annotations

from collections.abc import Sequence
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


def float_array(field: str, value: Any) -> NDArray[np.float64]:
    """Convert nested lists to a float array with errors that name the field."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{field}: not a rectangular array of numbers ({exc})") from None
    if arr.dtype == object:
        raise InputError(f"{field}: not a rectangular array of numbers")
    return arr
