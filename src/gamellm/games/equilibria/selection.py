"""Equilibrium selection when a game has several: welfare or payoff dominance, then risk
dominance (2×2 games with two pure equilibria), then a deterministic tie-break.

A team of agents that all run the same solver must pick the *same* equilibrium, so the final
tie-break depends only on the equilibria themselves (lowest regret, pure first, lowest action
indices), never on the order in which a method happened to find them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from gamellm.errors import InputError
from gamellm.games.equilibria.result import Equilibrium
from gamellm.games.normal_form import NormalFormGame

SELECTION_RULES: tuple[str, ...] = ("welfare", "payoff-dominance", "risk-dominance")


def _close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= 1e-9 * scale


def tie_break_key(eq: Equilibrium) -> tuple[Any, ...]:
    """Deterministic order: lower max regret (rounded), pure first, then action probabilities."""
    probs = tuple((-np.round(np.concatenate(eq.strategies), 9)).tolist())
    return (round(eq.max_regret, 9), not eq.is_pure, probs)


def risk_dominance_product(game: NormalFormGame, eq: Equilibrium) -> float:
    """Harsanyi–Selten Nash product of deviation losses at a pure equilibrium of a 2×2 game."""
    idx = eq.action_indices
    product = 1.0
    for i in range(2):
        other = list(idx)
        other[i] = 1 - idx[i]
        loss = game.payoffs[(i, *idx)] - game.payoffs[(i, *other)]
        product *= float(loss)
    return product


def _pareto_undominated(cands: list[Equilibrium], scale: float) -> list[Equilibrium]:
    tol = 1e-9 * scale
    keep = []
    for e in cands:
        dominated = any(
            np.all(o.payoffs >= e.payoffs - tol) and np.any(o.payoffs > e.payoffs + tol)
            for o in cands
            if o is not e
        )
        if not dominated:
            keep.append(e)
    return keep


def order_equilibria(
    game: NormalFormGame,
    equilibria: Sequence[Equilibrium],
    rule: str = "welfare",
    weights: Sequence[float] | None = None,
    rng: np.random.Generator | None = None,
) -> list[Equilibrium]:
    """Return the equilibria with the selected one first, the rest in tie-break order.

    `rule`: "welfare" keeps those maximising the (weighted) total payoff; "payoff-dominance"
    keeps those no other equilibrium Pareto-dominates; "risk-dominance" applies the 2×2 risk
    dominance test first. Remaining ties go to risk dominance (2×2), then to `rng` (a uniform
    draw among the tied, so that no action wins for its position) or, without one, to the
    deterministic `tie_break_key` (agents solving the same game independently agree).
    """
    if rule not in SELECTION_RULES:
        raise InputError(
            f"select: unknown rule {rule!r} (choose from {', '.join(SELECTION_RULES)})"
        )
    eqs = sorted(equilibria, key=tie_break_key)
    if len(eqs) <= 1:
        return eqs
    scale = game.payoff_scale
    w = np.ones(game.n_players) if weights is None else np.asarray(weights, dtype=float)
    cands = list(eqs)

    def risk_filter(cs: list[Equilibrium]) -> list[Equilibrium]:
        pure = [e for e in cs if e.is_pure]
        if game.shape != (2, 2) or len(pure) < 2:
            return cs
        products = [risk_dominance_product(game, e) for e in pure]
        best = max(products)
        return [e for e, p in zip(pure, products, strict=True) if _close(p, best, scale * scale)]

    if rule == "risk-dominance":
        cands = risk_filter(cands)
    if rule == "payoff-dominance":
        cands = _pareto_undominated(cands, scale)
    else:
        welfare = [float(w @ e.payoffs) for e in cands]
        top = max(welfare)
        cands = [e for e, v in zip(cands, welfare, strict=True) if _close(v, top, scale * len(w))]
    cands = risk_filter(cands)
    chosen = cands[0] if rng is None or len(cands) == 1 else cands[int(rng.integers(len(cands)))]
    return [chosen, *[e for e in eqs if e is not chosen]]
