"""gamellm.games: pure game theory (normal-form games and their equilibria, trajectory games).

Normal-form part: `NormalFormGame` and `solve(game, concept, method)` plus the direct solver
functions and result types re-exported from `gamellm.games.equilibria`.
"""

from __future__ import annotations

from gamellm.games.equilibria import (
    CONCEPTS,
    SELECTION_RULES,
    Equilibrium,
    SolveResult,
    correlated_equilibrium,
    lemke_howson,
    methods,
    order_equilibria,
    pure_nash,
    solve,
    support_enumeration,
    team_optimum,
    vertex_enumeration,
    zero_sum,
)
from gamellm.games.normal_form import NormalFormGame, pygambit_available

__all__ = [
    "CONCEPTS",
    "SELECTION_RULES",
    "Equilibrium",
    "NormalFormGame",
    "SolveResult",
    "correlated_equilibrium",
    "lemke_howson",
    "methods",
    "order_equilibria",
    "pure_nash",
    "pygambit_available",
    "solve",
    "support_enumeration",
    "team_optimum",
    "vertex_enumeration",
    "zero_sum",
]
