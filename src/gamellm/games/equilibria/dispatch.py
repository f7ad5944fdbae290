"""One entry point, `solve(game, concept, method)`, over every solution concept and method.

Every concept is a registered `Concept` (`concepts`: the built-in "nash", "pure", "team",
"zero-sum" and "correlated" of `builtin`, and any plug-in), which lists its methods. Each
concept has an "auto" method that picks a sound default and, where a method can come back
empty-handed, falls back to the next one. Two-player Nash methods also run in exact rational
arithmetic (`exact=`), by default where that is cheap.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Sequence

import numpy as np

from gamellm.errors import InputError, RunError
from gamellm.games.equilibria import pure
from gamellm.games.equilibria.builtin import EXACT_METHODS
from gamellm.games.equilibria.concept import Attempt, Method
from gamellm.games.equilibria.concepts import BUILTIN_CONCEPTS, concept_names, get_concept
from gamellm.games.equilibria.result import (
    FOUND,
    INACCURATE,
    NONE_EXISTS,
    NOT_FOUND,
    Equilibrium,
    SolveResult,
)
from gamellm.games.equilibria.selection import order_equilibria
from gamellm.games.normal_form import NormalFormGame, pygambit_available

__all__ = ["CONCEPTS", "EXACT_METHODS", "all_method_names", "methods", "solve"]

#: the built-in concepts (`concept_names()` adds the registered ones)
CONCEPTS: tuple[str, ...] = BUILTIN_CONCEPTS

# Accuracy a returned equilibrium must reach: each player's regret relative to that player's
# payoff range (see `NormalFormGame.regret_tolerance`), so a shift or a scaling changes nothing.
PURE_REGRET_TOL = 1e-9
MIXED_REGRET_TOL = 1e-6


def _methods(concept: str, n_players: int) -> dict[str, Method]:
    """The methods of `concept` offered for `n_players` players (pygambit's where installed)."""
    return get_concept(concept).methods(n_players, with_gambit=pygambit_available())


def methods(concept: str, n_players: int = 2) -> dict[str, str]:
    """Every method available for a concept (including pygambit's when it is installed)."""
    found = _methods(concept, n_players)
    return {
        "auto": "a sound default with fallbacks",
        **{n: m.description for n, m in found.items()},
    }


def all_method_names() -> dict[str, list[str]]:
    """For `--help`: concept -> method names (2-player and N-player together)."""
    out: dict[str, list[str]] = {}
    for concept in concept_names():
        names = list(methods(concept, 2))
        names += [m for m in methods(concept, 3) if m not in names]
        out[concept] = names
    return out


def _accurate(game: NormalFormGame, eq: Equilibrium) -> bool:
    """Every player's regret within tolerance, relative to that player's payoff range."""
    rtol = PURE_REGRET_TOL if eq.is_pure else MIXED_REGRET_TOL
    return bool(np.all(eq.regrets <= game.regret_tolerance(rtol)))


def _exact_for(method: Method, game: NormalFormGame, exact: bool | None) -> bool:
    """Whether `method` runs exactly: as asked, else by default where it is cheap.

    Exact vertex enumeration was as fast as the float one at every size measured, so it is the
    default; exact Lemke–Howson is the default on games up to 8x8 (`exact_by_default`); exact
    support enumeration (one fraction system per support pair) only on request.
    """
    if method.exact_default is None:
        return False
    return exact if exact is not None else method.exact_default(game)


def _run(
    game: NormalFormGame,
    concept: str,
    method: Method,
    weights: Sequence[float] | None,
    exact: bool,
) -> Attempt:
    """Run one method (never "auto"); a RunError is an attempt that found nothing."""
    try:
        attempt = method.run(game, weights, exact)
    except RunError as exc:
        return Attempt([], exhaustive=False, message=str(exc))
    bad = [e for e in attempt.equilibria if not isinstance(e, Equilibrium)]
    if bad:
        raise RunError(
            f"concept {concept}: its function returned a {type(bad[0]).__name__}, "
            "expected Equilibrium objects"
        )
    return attempt


def solve(
    game: NormalFormGame,
    concept: str = "nash",
    method: str = "auto",
    *,
    select: str = "welfare",
    weights: Sequence[float] | None = None,
    exact: bool | None = None,
    enumerate_all: bool = False,
    rng: np.random.Generator | None = None,
) -> SolveResult:
    """Solve `game` for a solution concept; the selected equilibrium comes first in the result.

    `select` is the selection rule (see `order_equilibria`); `weights` weigh the players in the
    team objective and in welfare selection. `exact=True` solves a 2-player Nash problem in
    exact rational arithmetic (every equilibrium as fractions, verified exactly), `False` in
    floats, `None` exactly where that is cheap: vertex enumeration, and Lemke–Howson on games
    with C(m+n, m) ≤ 12 870 (up to 8x8), where "auto" enumerates every extreme equilibrium.
    `enumerate_all=True` makes 2-player Nash "auto" list every extreme equilibrium whatever the
    size (vertex enumeration). `rng` breaks ties between equally selected equilibria at random
    (without it they go to a deterministic order). `SolveResult.complete` says whether the
    list is every solution of its kind. Invalid input (unknown concept or method, a 3-player
    "nash" without pygambit, a non-constant-sum game for "zero-sum", `exact=True` where no exact
    method applies) raises `InputError`; a method that finds nothing returns `success=False`
    (or, for an exhaustive method, `status=NONE_EXISTS`).
    """
    if not isinstance(game, NormalFormGame):
        raise InputError(f"game: expected a NormalFormGame, got {type(game).__name__}")
    solution = get_concept(concept)
    available = _methods(concept, game.n_players)
    if method.startswith("gambit-") and method not in available and not pygambit_available():
        raise InputError(
            f"method {method}: needs pygambit, which is not installed "
            "(pip install 'gamellm[gambit]')"
        )
    if method != "auto" and method not in available:
        names = ", ".join(methods(concept, game.n_players))
        raise InputError(
            f"method: unknown method {method!r} for concept {concept!r} with {game.n_players} "
            f"players (choose from {names})"
        )
    if weights is not None:
        weights = list(pure.team_weights(game, weights))
    solution.check_game(game)
    if exact:
        solution.check_exact(game, method)
    if method == "auto":
        chain = [
            available[name] for name in solution.auto_methods(game, available, exact, enumerate_all)
        ]
    else:
        chain = [available[method]]
    # "auto" may add the (exhaustive, cheap) pure equilibria to the chain's (3+ player Nash).
    with_pure = method == "auto" and solution.auto_with_pure(game)
    _warm_imports(chain)  # one-off library imports are not part of the solve time
    start = time.perf_counter()
    attempts: list[str] = []
    found: list[Equilibrium] = pure.pure_nash(game) if with_pure else []
    if with_pure:
        attempts.append(f"enumeration: {len(found)} pure found")
    used = chain[0]
    exhaustive = False
    chain_found = False
    rejected = 0
    for step in chain:
        used = step
        attempt = _run(game, concept, step, weights, _exact_for(step, game, exact))
        good = attempt.equilibria
        if solution.equilibrium:
            good = [e for e in attempt.equilibria if _accurate(game, e)]
        bad = len(attempt.equilibria) - len(good)
        rejected += bad
        attempts.append(
            f"{step.name}: {len(good)} found"
            + (f", {bad} rejected (regret)" if bad else "")
            + (f" ({attempt.message})" if attempt.message else "")
        )
        if good:
            found = _deduplicate([*found, *good]) if found else good
            exhaustive = attempt.exhaustive
            chain_found = True
            break
        # Only a concept whose solutions may not exist (pure equilibria) can prove there is
        # none; an empty answer for any other concept is a numerical failure, and the chain goes
        # on.
        if solution.may_not_exist and attempt.exhaustive and not attempt.equilibria:
            exhaustive = True
            break
    method_used = used.name
    if with_pure:
        method_used = f"enumeration+{used.name}" if chain_found else "enumeration"
    ordered = order_equilibria(game, found, rule=select, weights=weights, rng=rng)
    elapsed = time.perf_counter() - start
    noun = solution.solution_noun
    if ordered:
        status, success = FOUND, True
        message = f"{len(ordered)} {'solution' if len(ordered) == 1 else 'solutions'} found"
    elif rejected:
        status, success = INACCURATE, False
        message = f"{rejected} candidate(s) failed the regret check"
    elif exhaustive:
        status, success = NONE_EXISTS, True
        message = f"the game has no {noun}"
    else:
        status, success = NOT_FOUND, False
        message = f"no {noun} found by {', '.join(m.name for m in chain)}"
    complete = success and not rejected and not with_pure and used.lists_all
    return SolveResult(
        game=game,
        concept=concept,
        method=method_used,
        equilibria=ordered,
        success=success,
        status=status,
        message=message,
        elapsed=elapsed,
        attempts=attempts,
        complete=complete,
        exact=bool(ordered) and all(e.is_exact for e in ordered),
        note="" if complete or not success else solution.incomplete_note(game, method_used),
    )


def _warm_imports(chain: Sequence[Method]) -> None:
    """Import the libraries a chain needs (pygambit alone takes about a second) before timing."""
    for step in chain:
        for module in step.imports:
            importlib.import_module(module)


def _deduplicate(equilibria: list[Equilibrium]) -> list[Equilibrium]:
    """Drop equilibria equal (to 1e-6) to an earlier one, e.g. a mixed method's pure answer."""
    seen: set[tuple[float, ...]] = set()
    out = []
    for eq in equilibria:
        key = tuple(np.round(np.concatenate(eq.strategies), 6).tolist())
        if key not in seen:
            seen.add(key)
            out.append(eq)
    return out
