"""One-call conversions between payoff arrays and nashpy / pygambit (both optional imports)."""

from __future__ import annotations

import importlib.util
import io
from collections.abc import Sequence
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gamellm.errors import InputError
from gamellm.games.normal_form.nfg import nfg_text
from gamellm.games.normal_form.parts import GameParts


def import_pygambit(what: str) -> Any:
    """Import pygambit or raise an InputError saying how to install it."""
    try:
        import pygambit
    except ImportError:
        raise InputError(
            f"{what}: pygambit is not installed (pip install 'gamellm[gambit]')"
        ) from None
    return pygambit


def pygambit_available() -> bool:
    """True when the optional pygambit package is installed (found without importing it)."""
    return importlib.util.find_spec("pygambit") is not None


def nashpy_game(payoffs: NDArray[np.float64]) -> Any:
    """A `nashpy.Game` of a two-player payoff array (nashpy is an optional dependency)."""
    if payoffs.shape[0] != 2:
        raise InputError(f"to_nashpy: nashpy handles 2 players, this game has {payoffs.shape[0]}")
    try:
        import nashpy
    except ImportError:
        raise InputError("to_nashpy: nashpy is not installed (pip install nashpy)") from None
    return nashpy.Game(np.array(payoffs[0]), np.array(payoffs[1]))


def _payoff_list_text(payoffs: NDArray[np.float64], name: str) -> str:
    """Gambit's payoff-list `.nfg` format with numbered labels: the first player varies fastest."""
    n = payoffs.shape[0]
    by_profile = np.moveaxis(np.asarray(payoffs), 0, -1)  # (A1, ..., AN, n)
    by_profile = by_profile.transpose(*reversed(range(n)), n)  # C order: A1 fastest
    body = " ".join(map(repr, by_profile.ravel().tolist()))
    players = " ".join(f'"{k + 1}"' for k in range(n))
    shape = " ".join(map(str, payoffs.shape[1:]))
    title = (name or "gamellm game").replace('"', "'")
    return f'NFG 1 R "{title}" {{ {players} }} {{ {shape} }}\n\n{body}\n'


def pygambit_game(
    players: Sequence[str],
    actions: Sequence[Sequence[str]],
    payoffs: NDArray[np.float64],
    name: str = "",
    exact_payoffs: NDArray[np.object_] | None = None,
) -> Any:
    """A `pygambit.StrategicGame` with these labels.

    The payoffs travel as a Gambit `.nfg` text (far faster than `from_arrays` for large games):
    `exact_payoffs` (fractions) where given, else the floats as their shortest decimals. Labels
    are set afterwards through pygambit's API, so no label depends on its string escaping.
    """
    gbt = import_pygambit("to_pygambit")
    if exact_payoffs is not None:
        numbered = [[str(k + 1) for k in range(n)] for n in payoffs.shape[1:]]
        players_n = [str(k + 1) for k in range(len(players))]
        text = nfg_text(
            players_n, numbered, exact_payoffs, (name or "gamellm game").replace('"', "'")
        )
    else:
        text = _payoff_list_text(payoffs, name)
    game = gbt.read_nfg(io.StringIO(text))
    game.title = name or "gamellm game"
    default_players = list(game.players)
    game.relabel_players(dict(zip(default_players, players, strict=True)))
    for i, player in enumerate(players):
        default_actions = game.get_strategies(player)
        game.relabel_strategies(player, dict(zip(default_actions, actions[i], strict=True)))
    return game


def parts_from_pygambit(game: Any) -> GameParts:
    """Labels and payoffs of a strategic-form pygambit game."""
    players = tuple(str(p) for p in game.players)
    actions = tuple(tuple(str(s) for s in game.get_strategies(p)) for p in players)
    exact = np.stack(game.to_arrays(dtype=Fraction))
    comment = str(getattr(game, "description", "") or "")
    return GameParts(
        players, actions, exact.astype(float), str(game.title or ""), exact=exact, comment=comment
    )
