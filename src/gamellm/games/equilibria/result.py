"""Result objects of every solver: an `Equilibrium` per solution and one `SolveResult` per call.

They follow the scipy `OptimizeResult` convention: a failed solve is a result with
`success=False` and a message, not an exception; only invalid input raises.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from gamellm.games.normal_form import NormalFormGame

# Status codes of SolveResult.
FOUND = 0  # at least one solution of the asked kind was found
NONE_EXISTS = 1  # the method is exhaustive and proved there is none (e.g. no pure equilibrium)
NOT_FOUND = 2  # the method (and its fallbacks) found nothing, though one may exist
INACCURATE = 3  # solutions were found but failed verification (regret above tolerance)

STATUS_NAMES = {
    FOUND: "found",
    NONE_EXISTS: "none exists",
    NOT_FOUND: "not found",
    INACCURATE: "inaccurate",
}


@dataclass(frozen=True, eq=False)
class Equilibrium:
    """One solution: a mixed strategy per player with its payoffs and regrets.

    `regrets[i]` is player i's best gain from a unilateral pure deviation (for a correlated
    equilibrium: from the best deviation *plan* given each recommendation). `distribution`
    is the joint distribution (shape `(A1, ..., AN)`) of a correlated equilibrium, `value` the
    first player's value of a zero-sum game. An equilibrium from an exact solver also carries
    `exact_strategies` and `exact_payoffs` as fractions; its regrets were computed exactly.
    """

    strategies: tuple[np.ndarray, ...]
    payoffs: np.ndarray
    regrets: np.ndarray
    distribution: np.ndarray | None = None
    value: float | None = None
    exact_strategies: tuple[tuple[Fraction, ...], ...] | None = None
    exact_payoffs: tuple[Fraction, ...] | None = None

    @property
    def is_exact(self) -> bool:
        """True when the strategies are exact fractions, verified with exact arithmetic."""
        return self.exact_strategies is not None

    @property
    def max_regret(self) -> float:
        """The largest regret over the players (0 for an exact equilibrium)."""
        return float(np.max(self.regrets)) if len(self.regrets) else 0.0

    @property
    def welfare(self) -> float:
        """Sum of the players' payoffs."""
        return float(np.sum(self.payoffs))

    @property
    def is_pure(self) -> bool:
        """True when every player plays one action with probability one."""
        if self.distribution is not None:
            return int(np.count_nonzero(self.distribution > 1e-12)) == 1
        return all(float(s.max()) >= 1 - 1e-12 for s in self.strategies)

    @property
    def action_indices(self) -> tuple[int, ...]:
        """Each player's most probable action index (the joint action for a pure equilibrium)."""
        if self.distribution is not None:
            flat = int(np.argmax(self.distribution))
            return tuple(int(k) for k in np.unravel_index(flat, self.distribution.shape))
        return tuple(int(np.argmax(s)) for s in self.strategies)

    def joint_action(self, game: NormalFormGame) -> dict[str, str]:
        """The most probable joint action as {player: action label}."""
        return game.joint_labels(self.action_indices)

    def sample(self, game: NormalFormGame, rng: np.random.Generator) -> dict[str, str]:
        """Draw one joint action (from the joint distribution if correlated)."""
        if self.distribution is not None:
            flat = rng.choice(self.distribution.size, p=self.distribution.ravel())
            idx = np.unravel_index(int(flat), self.distribution.shape)
        else:
            return game.joint_labels(
                [int(rng.choice(len(s), p=s / s.sum())) for s in self.strategies]
            )
        return game.joint_labels([int(i) for i in idx])

    def to_dict(self, game: NormalFormGame) -> dict[str, Any]:
        """The CLI's JSON form: strategies, payoffs and regrets keyed by labels."""
        out: dict[str, Any] = {
            "strategies": {
                p: {a: float(s[k]) for k, a in enumerate(game.actions[i])}
                for i, (p, s) in enumerate(zip(game.players, self.strategies, strict=True))
            },
            "payoffs": {p: float(v) for p, v in zip(game.players, self.payoffs, strict=True)},
            "regrets": {p: float(v) for p, v in zip(game.players, self.regrets, strict=True)},
            "max_regret": self.max_regret,
        }
        if self.distribution is not None:
            support = np.argwhere(self.distribution > 0)
            out["distribution"] = [
                {
                    "actions": game.joint_labels([int(i) for i in idx]),
                    "probability": float(self.distribution[tuple(idx)]),
                }
                for idx in support
            ]
        if self.value is not None:
            out["value"] = float(self.value)
        if self.exact_strategies is not None and self.exact_payoffs is not None:
            out["fractions"] = {
                "strategies": {
                    p: {a: str(s[k]) for k, a in enumerate(game.actions[i])}
                    for i, (p, s) in enumerate(
                        zip(game.players, self.exact_strategies, strict=True)
                    )
                },
                "payoffs": {
                    p: str(v) for p, v in zip(game.players, self.exact_payoffs, strict=True)
                },
            }
        return out


def _clean_strategy(strategy: Any) -> np.ndarray:
    s = np.clip(np.asarray(strategy, dtype=float), 0.0, None)
    s[s < 1e-12] = 0.0
    total = s.sum()
    return np.asarray(s / total if total > 0 else s, dtype=float)


def exact_equilibrium(
    strategies: tuple[tuple[Fraction, ...], ...],
    payoffs: tuple[Fraction, ...],
    regrets: tuple[Fraction, ...],
) -> Equilibrium:
    """An `Equilibrium` from exact strategies, payoffs and regrets (floats derived from them)."""
    return Equilibrium(
        strategies=tuple(np.array([float(p) for p in s]) for s in strategies),
        payoffs=np.array([float(v) for v in payoffs]),
        regrets=np.array([float(r) for r in regrets]),
        exact_strategies=strategies,
        exact_payoffs=payoffs,
    )


def make_equilibrium(
    game: NormalFormGame, strategies: Any, value: float | None = None
) -> Equilibrium:
    """An `Equilibrium` for independent mixed strategies, with payoffs and regrets computed.

    Probabilities below 1e-12 (round-off of the solvers) are set to zero before the payoffs and
    regrets are computed, so a pure answer reads as exactly pure.
    """
    profile = tuple(_clean_strategy(s) for s in strategies)
    return Equilibrium(
        strategies=profile,
        payoffs=game.expected_payoffs(profile),
        regrets=game.regrets(profile),
        value=value,
    )


@dataclass(eq=False)
class SolveResult:
    """What `solve` returns: the solutions found, the selected one, and how it went.

    `equilibria` lists every solution the method found (selected one first), `selected` is the
    one chosen by the selection rule (None if nothing was found). `elapsed` is in seconds.
    `attempts` records each method tried in a fallback chain with its outcome. `complete` is
    True when `equilibria` is every solution of its kind (every extreme equilibrium for mixed
    Nash, every pure one for "pure"); `exact` when every equilibrium is exact fractions; `note`
    says in words why the list may leave solutions out.
    """

    game: NormalFormGame
    concept: str
    method: str
    equilibria: list[Equilibrium]
    success: bool
    status: int
    message: str
    elapsed: float = 0.0
    attempts: list[str] = field(default_factory=list)
    complete: bool = False
    exact: bool = False
    note: str = ""

    @property
    def selected(self) -> Equilibrium | None:
        """The selected equilibrium (the first of `equilibria`), or None."""
        return self.equilibria[0] if self.equilibria else None

    @property
    def count(self) -> int:
        """Number of equilibria found (all of them, also when one is selected)."""
        return len(self.equilibria)

    @property
    def max_regret(self) -> float:
        """Largest max-regret over the returned equilibria (0 when there are none)."""
        return max((e.max_regret for e in self.equilibria), default=0.0)

    def joint_action(self) -> dict[str, str] | None:
        """The selected equilibrium's (most probable) joint action, or None if none was found."""
        eq = self.selected
        return None if eq is None else eq.joint_action(self.game)

    def to_dict(self, all_equilibria: bool = False) -> dict[str, Any]:
        """The CLI's JSON output: concept, method, elapsed_ms, equilibria, and the list's status.

        `count` is the number of equilibria found (also when one is printed), `complete`,
        `exact` and `note` as on the result.
        """
        chosen = self.equilibria if all_equilibria else self.equilibria[:1]
        return {
            "concept": self.concept,
            "method": self.method,
            "elapsed_ms": round(self.elapsed * 1000.0, 6),
            "equilibria": [e.to_dict(self.game) for e in chosen],
            "count": self.count,
            "complete": self.complete,
            "exact": self.exact,
            "note": self.note,
        }

    def __repr__(self) -> str:
        return (
            f"SolveResult(concept={self.concept!r}, method={self.method!r}, "
            f"success={self.success}, "
            f"status={self.status}, n={len(self.equilibria)}, message={self.message!r})"
        )
