"""Equilibrium solvers for normal-form games, behind `solve` and as direct functions."""

from __future__ import annotations

from gamellm.games.equilibria.bimatrix import (
    lemke_howson,
    support_enumeration,
    vertex_enumeration,
)
from gamellm.games.equilibria.concepts import (
    Attempt,
    Concept,
    Method,
    concept_names,
    register_concept,
)
from gamellm.games.equilibria.dispatch import CONCEPTS, methods, solve
from gamellm.games.equilibria.lp import correlated_equilibrium, zero_sum
from gamellm.games.equilibria.pure import pure_equilibria_at, pure_nash, team_optimum
from gamellm.games.equilibria.result import (
    FOUND,
    INACCURATE,
    NONE_EXISTS,
    NOT_FOUND,
    Equilibrium,
    SolveResult,
    make_equilibrium,
)
from gamellm.games.equilibria.selection import SELECTION_RULES, order_equilibria

__all__ = [
    "CONCEPTS",
    "FOUND",
    "INACCURATE",
    "NONE_EXISTS",
    "NOT_FOUND",
    "SELECTION_RULES",
    "Attempt",
    "Concept",
    "Equilibrium",
    "Method",
    "SolveResult",
    "concept_names",
    "correlated_equilibrium",
    "lemke_howson",
    "make_equilibrium",
    "methods",
    "order_equilibria",
    "pure_equilibria_at",
    "pure_nash",
    "register_concept",
    "solve",
    "support_enumeration",
    "team_optimum",
    "vertex_enumeration",
    "zero_sum",
]
