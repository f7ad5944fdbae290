"""gamellm.games: pure game theory (normal-form games and their equilibria, trajectory games).

Normal-form part: `NormalFormGame` and `solve(game, concept, method)` plus the direct solver
functions and result types re-exported from `gamellm.games.equilibria`.

Factored part (`gamellm.games.factored`): `FactoredGame`, a common-interest game given by unary
and pairwise scores, with its solvers. Its `team_optimum` and `pure_equilibria` are re-exported
here as `factored_team_optimum` and `factored_pure_equilibria` (`team_optimum` here is the
normal-form one); the other names keep theirs.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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

#: each public name -> (module, name there): imported on first use, so that importing a part
#: (the trajectory games, say) does not load the normal-form solvers and scipy.optimize
_LAZY: dict[str, tuple[str, str]] = {
    "CONCEPTS": ("gamellm.games.equilibria", "CONCEPTS"),
    "Concept": ("gamellm.games.equilibria", "Concept"),
    "EliminationOrder": ("gamellm.games.factored", "EliminationOrder"),
    "Equilibrium": ("gamellm.games.equilibria", "Equilibrium"),
    "FactoredFit": ("gamellm.games.factored", "FactoredFit"),
    "FactoredGame": ("gamellm.games.factored", "FactoredGame"),
    "FactoredSolution": ("gamellm.games.factored", "FactoredSolution"),
    "NormalFormGame": ("gamellm.games.normal_form", "NormalFormGame"),
    "SELECTION_RULES": ("gamellm.games.equilibria", "SELECTION_RULES"),
    "SolveResult": ("gamellm.games.equilibria", "SolveResult"),
    "concept_names": ("gamellm.games.equilibria", "concept_names"),
    "correlated_equilibrium": ("gamellm.games.equilibria", "correlated_equilibrium"),
    "deviation_gains": ("gamellm.games.factored", "deviation_gains"),
    "elimination_order": ("gamellm.games.factored", "elimination_order"),
    "factor_normal_form": ("gamellm.games.factored", "factor_normal_form"),
    "factored_pure_equilibria": ("gamellm.games.factored", "pure_equilibria"),
    "factored_team_optimum": ("gamellm.games.factored", "team_optimum"),
    "factoring_regret": ("gamellm.games.factored", "factoring_regret"),
    "fit_factored": ("gamellm.games.factored", "fit_factored"),
    "is_pure_equilibrium": ("gamellm.games.factored", "is_pure_equilibrium"),
    "lemke_howson": ("gamellm.games.equilibria", "lemke_howson"),
    "make_equilibrium": ("gamellm.games.equilibria", "make_equilibrium"),
    "methods": ("gamellm.games.equilibria", "methods"),
    "order_equilibria": ("gamellm.games.equilibria", "order_equilibria"),
    "pure_equilibria_at": ("gamellm.games.equilibria", "pure_equilibria_at"),
    "pure_nash": ("gamellm.games.equilibria", "pure_nash"),
    "pygambit_available": ("gamellm.games.normal_form", "pygambit_available"),
    "register_concept": ("gamellm.games.equilibria", "register_concept"),
    "solve": ("gamellm.games.equilibria", "solve"),
    "support_enumeration": ("gamellm.games.equilibria", "support_enumeration"),
    "team_optimum": ("gamellm.games.equilibria", "team_optimum"),
    "to_normal_form": ("gamellm.games.factored", "to_normal_form"),
    "vertex_enumeration": ("gamellm.games.equilibria", "vertex_enumeration"),
    "zero_sum": ("gamellm.games.equilibria", "zero_sum"),
}


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    module, attribute = _LAZY[name]
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value
    return value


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
