"""gamellm.games: pure game theory (normal-form games and their equilibria, trajectory games).

Normal-form part: `NormalFormGame` and `solve(game, concept, method)` plus the direct solver
functions and result types re-exported from `gamellm.games.equilibria`.

Factored part (`gamellm.games.factored`): `FactoredGame`, a common-interest game given by unary
and pairwise scores, with its solvers. Its `team_optimum` and `pure_equilibria` are re-exported
here as `factored_team_optimum` and `factored_pure_equilibria` (`team_optimum` here is the
normal-form one); the other names keep theirs.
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
from gamellm.games.factored import (
    EliminationOrder,
    FactoredFit,
    FactoredGame,
    FactoredSolution,
    deviation_gains,
    elimination_order,
    factor_normal_form,
    factoring_regret,
    fit_factored,
    is_pure_equilibrium,
    to_normal_form,
)
from gamellm.games.factored import pure_equilibria as factored_pure_equilibria
from gamellm.games.factored import team_optimum as factored_team_optimum
from gamellm.games.normal_form import NormalFormGame, pygambit_available

__all__ = [
    "CONCEPTS",
    "SELECTION_RULES",
    "Concept",
    "EliminationOrder",
    "Equilibrium",
    "FactoredFit",
    "FactoredGame",
    "FactoredSolution",
    "NormalFormGame",
    "SolveResult",
    "concept_names",
    "correlated_equilibrium",
    "deviation_gains",
    "elimination_order",
    "factor_normal_form",
    "factored_pure_equilibria",
    "factored_team_optimum",
    "factoring_regret",
    "fit_factored",
    "is_pure_equilibrium",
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
    "to_normal_form",
    "vertex_enumeration",
    "zero_sum",
]
