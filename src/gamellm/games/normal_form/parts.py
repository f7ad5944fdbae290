"""`GameParts`: what every game-file reader returns (labels and payoffs, no game object)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray


class GameParts(NamedTuple):
    """What a game file holds: players, actions per player, payoffs (n, A1, ..., An), name.

    `exact` is the payoff array as `fractions.Fraction` objects when the file gives exact
    numbers (a Gambit `.nfg` file: `3/4`, `1.5e3`), else None; `comment` is the file's comment.
    """

    players: tuple[str, ...]
    actions: tuple[tuple[str, ...], ...]
    payoffs: NDArray[np.float64]
    name: str
    exact: NDArray[np.object_] | None = None
    comment: str = ""
