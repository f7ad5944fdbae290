"""A solution concept added from outside gamellm: the egalitarian (max-min) joint actions.

The example of the documentation's how-to "Add a solution concept": every joint action whose
worst-off player is as well off as possible. Register it with `register_concept(EGALITARIAN)`,
or without code through `GAMELLM_CONCEPTS=egalitarian=egalitarian_concept:EGALITARIAN`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from gamellm.games import Concept, Equilibrium, NormalFormGame, pure_equilibria_at


def egalitarian(game: NormalFormGame, weights: Sequence[float] | None) -> list[Equilibrium]:
    """Every joint action that maximises the smallest (weighted) payoff of any player."""
    payoffs = game.payoffs
    if weights is not None:
        payoffs = payoffs * np.asarray(weights, dtype=float).reshape(-1, *[1] * game.n_players)
    worst = payoffs.min(axis=0)  # the worst-off player's payoff at each joint action
    scale = max(float(np.abs(payoffs).max()), 1.0)
    best = np.argwhere(worst >= worst.max() - 1e-12 * scale)
    return pure_equilibria_at(game, best)


EGALITARIAN = Concept(
    name="egalitarian",
    function=egalitarian,
    description="joint actions that maximise the worst-off player's payoff (max-min)",
    method="max-min",
)
