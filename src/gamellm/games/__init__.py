"""gamellm.games: pure game theory (normal-form games and their equilibria, trajectory games).

Normal-form part: `NormalFormGame` and `solve(game, concept, method)` plus the direct solver
functions and result types re-exported from `gamellm.games.equilibria`.
"""

from __future__ import annotations

from gamellm.games.equilibria import (
    CONCEPTS,
    SELECTION_RULES,
    Concept,
    Equilibrium,
    SolveResult,
    concept_names,
    correlated_equilibrium,
    lemke_howson,
    make_equilibrium,
    methods,
    order_equilibria,
    pure_equilibria_at,
    pure_nash,
    register_concept,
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
    "Concept",
    "Equilibrium",
    "NormalFormGame",
    "SolveResult",
    "concept_names",
    "correlated_equilibrium",
    "lemke_howson",
    "make_equilibrium",
    "methods",
    "order_equilibria",
    "pure_equilibria_at",
    "pure_nash",
    "pygambit_available",
    "register_concept",
    "solve",
    "support_enumeration",
    "team_optimum",
    "vertex_enumeration",
    "zero_sum",
]
