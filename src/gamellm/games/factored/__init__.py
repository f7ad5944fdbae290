"""Factored (polymatrix / graphical) team games: unary + pairwise scores, one common value.

`FactoredGame` holds the scores; `team_optimum` finds an optimal joint action by exact variable
elimination on the interaction graph (cost set by its induced width, not by the number of joint
actions); `pure_equilibria`, `is_pure_equilibrium` and `deviation_gains` check unilateral
deviations; `to_normal_form`, `factor_normal_form` and `fit_factored` convert to and from joint
tables (the last one by least squares, with `factoring_regret` for what the fit loses).
`FactoredGameFile` is its written form (format "factored-game", as decision records keep it).
"""

from __future__ import annotations

from gamellm.games.factored.elimination import (
    EliminationOrder,
    FactoredSolution,
    elimination_order,
    team_optimum,
)
from gamellm.games.factored.file import FactoredGameFile, FactoredPairFile
from gamellm.games.factored.fit import (
    FactoredFit,
    factor_normal_form,
    factoring_regret,
    fit_factored,
    to_normal_form,
)
from gamellm.games.factored.game import Edge, FactoredGame
from gamellm.games.factored.pure import deviation_gains, is_pure_equilibrium, pure_equilibria

__all__ = [
    "Edge",
    "EliminationOrder",
    "FactoredFit",
    "FactoredGame",
    "FactoredGameFile",
    "FactoredPairFile",
    "FactoredSolution",
    "deviation_gains",
    "elimination_order",
    "factor_normal_form",
    "factoring_regret",
    "fit_factored",
    "is_pure_equilibrium",
    "pure_equilibria",
    "team_optimum",
    "to_normal_form",
]
