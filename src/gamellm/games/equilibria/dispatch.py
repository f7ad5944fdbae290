"""One entry point, `solve(game, concept, method)`, over every solution concept and method.

Concepts: "nash" (mixed Nash), "pure" (all pure Nash), "team" (cooperative optimum),
"zero-sum" (value and maximin strategies by LP), "correlated" (welfare-maximising correlated
equilibrium by LP), and any concept registered in `gamellm.games.equilibria.concepts`. Each
concept has an "auto" method that picks a sound default and, where a method can come back
empty-handed, falls back to the next one. Two-player Nash methods also run in exact rational
arithmetic (`exact=`), by default where that is cheap.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from gamellm.errors import InputError, RunError
from gamellm.games.equilibria import bimatrix, gambit, lp, pure
from gamellm.games.equilibria.concepts import (
    BUILTIN_CONCEPTS,
    check_concept,
    concept_names,
    registered_concepts,
)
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

#: the built-in concepts (`concept_names()` adds the registered ones)
CONCEPTS: tuple[str, ...] = BUILTIN_CONCEPTS
# Methods with an exact (fractions) mode, all for 2-player Nash equilibria.
EXACT_METHODS: tuple[str, ...] = ("vertex-enumeration", "support-enumeration", "lemke-howson")
# Methods whose answer is every solution of its kind (every extreme one for mixed Nash).
_COMPLETE = {"vertex-enumeration", "enumeration", "argmax", "gambit-enummixed", "gambit-enumpure"}

# Accuracy a returned equilibrium must reach: each player's regret relative to that player's
# payoff range (see `NormalFormGame.regret_tolerance`), so a shift or a scaling changes nothing.
PURE_REGRET_TOL = 1e-9
MIXED_REGRET_TOL = 1e-6


@dataclass(frozen=True)
class _Attempt:
    """The outcome of one method: equilibria found, and whether it enumerates exhaustively."""

    equilibria: list[Equilibrium]
    exhaustive: bool
    message: str = ""


Method = Callable[[NormalFormGame], _Attempt]


def _own_methods(concept: str, n_players: int) -> dict[str, str]:
    """Methods implemented in gamellm, name -> one-line description."""
    if concept == "team":
        return {"argmax": "argmax of the (weighted) total payoff over all joint actions"}
    if concept == "pure":
        return {"enumeration": "vectorised best-response test over the payoff array (any N)"}
    if concept == "zero-sum":
        return {"linprog": "maximin linear programs solved by scipy HiGHS (2 players)"}
    if concept == "correlated":
        return {"linprog": "welfare-maximising correlated equilibrium LP (scipy HiGHS)"}
    if n_players == 2:
        return {
            "lemke-howson": "one equilibrium, lexicographic Lemke–Howson (degenerate-safe; "
            "exact up to 8x8)",
            "vertex-enumeration": "all extreme equilibria by best-response polytope vertices "
            "(exact fractions by default)",
            "support-enumeration": "equilibria with equal-size supports (nondegenerate games)",
        }
    return {}


def methods(concept: str, n_players: int = 2) -> dict[str, str]:
    """Every method available for a concept (including pygambit's when it is installed)."""
    check_concept(concept)
    out = {"auto": "a sound default with fallbacks"}
    custom = registered_concepts().get(concept)
    if custom is not None and concept not in BUILTIN_CONCEPTS:
        out[custom.method] = custom.description
        return out
    out.update(_own_methods(concept, n_players))
    if pygambit_available():
        out.update(gambit.gambit_methods(concept, n_players))
    return out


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


def _exact_for(game: NormalFormGame, method: str, exact: bool | None) -> bool:
    """Whether `method` runs exactly: as asked, else by default where it is cheap.

    Exact vertex enumeration was as fast as the float one at every size measured, so it is the
    default; exact Lemke–Howson is the default on games up to 8x8 (`exact_by_default`); exact
    support enumeration (one fraction system per support pair) only on request.
    """
    if method not in EXACT_METHODS:
        return False
    if exact is not None:
        return exact
    if method == "vertex-enumeration":
        return True
    return method == "lemke-howson" and bimatrix.exact_by_default(game)


def _run(
    game: NormalFormGame,
    concept: str,
    method: str,
    weights: Sequence[float] | None,
    exact: bool = False,
) -> _Attempt:
    """Run one named method (never "auto")."""
    if method.startswith("gambit-"):
        return _Attempt(*gambit.run(game, method))
    custom = None if concept in BUILTIN_CONCEPTS else registered_concepts().get(concept)
    if custom is not None:
        try:
            found = list(custom.function(game, weights))
        except RunError as exc:
            return _Attempt([], exhaustive=False, message=str(exc))
        bad = [e for e in found if not isinstance(e, Equilibrium)]
        if bad:
            raise RunError(
                f"concept {concept}: its function returned a {type(bad[0]).__name__}, "
                "expected Equilibrium objects"
            )
        return _Attempt(found, exhaustive=custom.complete)
    try:
        if concept == "team":
            return _Attempt(pure.team_optimum(game, weights), exhaustive=True)
        if concept == "pure":
            return _Attempt(pure.pure_nash(game), exhaustive=True)
        if concept == "zero-sum":
            return _Attempt([lp.zero_sum(game)], exhaustive=True)
        if concept == "correlated":
            return _Attempt([lp.correlated_equilibrium(game, weights)], exhaustive=True)
        if method == "lemke-howson":
            return _Attempt(*bimatrix.lemke_howson_robust(game, exact=exact))
        if method == "vertex-enumeration":
            return _Attempt(bimatrix.vertex_enumeration(game, exact=exact), exhaustive=True)
        if method == "support-enumeration":
            return _Attempt(bimatrix.support_enumeration(game, exact=exact), exhaustive=False)
    except RunError as exc:
        return _Attempt([], exhaustive=False, message=str(exc))
    raise InputError(f"method: unknown method {method!r} for concept {concept!r}")


def _auto_chain(
    game: NormalFormGame, concept: str, exact: bool | None, enumerate_all: bool
) -> list[str]:
    """The methods "auto" tries, in order, until one finds something."""
    if concept == "team":
        return ["argmax"]
    if concept == "pure":
        return ["enumeration"]
    if concept in ("zero-sum", "correlated"):
        return ["linprog"]
    if concept not in BUILTIN_CONCEPTS:
        return [registered_concepts()[concept].method]
    if game.n_players == 2:
        if enumerate_all:
            return ["vertex-enumeration"]
        limit = bimatrix.AUTO_VERTEX_SUBSETS if exact is False else bimatrix.AUTO_EXACT_SUBSETS
        if bimatrix.vertex_enumeration_feasible(game, limit):
            return ["vertex-enumeration", "lemke-howson"]
        return ["lemke-howson"]
    if not pygambit_available():
        raise InputError(
            f"concept nash: mixed Nash equilibria of a {game.n_players}-player game need pygambit: "
            "install 'gamellm[gambit]' or use --concept pure|team|correlated"
        )
    return gambit.N_PLAYER_CHAIN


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
    available = methods(concept, game.n_players)
    if method.startswith("gambit-") and method not in available and not pygambit_available():
        raise InputError(
            f"method {method}: needs pygambit, which is not installed "
            "(pip install 'gamellm[gambit]')"
        )
    if method not in available:
        raise InputError(
            f"method: unknown method {method!r} for concept {concept!r} with {game.n_players} "
            f"players (choose from {', '.join(available)})"
        )
    if weights is not None:
        weights = list(pure.team_weights(game, weights))
    if concept == "zero-sum" and (game.n_players != 2 or not game.is_constant_sum()):
        raise InputError(
            "concept zero-sum: needs a 2-player constant-sum game (the payoffs must add up to "
            "the same number at every joint action); use --concept nash or correlated"
        )
    if exact:
        _check_exact(game, concept, method)
    chain = _auto_chain(game, concept, exact, enumerate_all) if method == "auto" else [method]
    # With 3+ players "auto" adds the (exhaustive, cheap) pure equilibria to pygambit's mixed one.
    with_pure = method == "auto" and concept == "nash" and game.n_players > 2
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
    for name in chain:
        used = name
        attempt = _run(game, concept, name, weights, _exact_for(game, name, exact))
        good = attempt.equilibria
        if _verified(concept):
            good = [e for e in attempt.equilibria if _accurate(game, e)]
        bad = len(attempt.equilibria) - len(good)
        rejected += bad
        attempts.append(
            f"{name}: {len(good)} found"
            + (f", {bad} rejected (regret)" if bad else "")
            + (f" ({attempt.message})" if attempt.message else "")
        )
        if good:
            found = _deduplicate([*found, *good]) if found else good
            exhaustive = attempt.exhaustive
            chain_found = True
            break
        # Only pure equilibria can fail to exist; an empty answer for any other concept (whose
        # solutions always exist) is a numerical failure, and the chain goes on.
        if concept == "pure" and attempt.exhaustive and not attempt.equilibria:
            exhaustive = True
            break
    if with_pure:
        used = f"enumeration+{used}" if chain_found else "enumeration"
    ordered = order_equilibria(game, found, rule=select, weights=weights, rng=rng)
    elapsed = time.perf_counter() - start
    if ordered:
        status, success = FOUND, True
        message = f"{len(ordered)} {'solution' if len(ordered) == 1 else 'solutions'} found"
    elif rejected:
        status, success = INACCURATE, False
        message = f"{rejected} candidate(s) failed the regret check"
    elif exhaustive:
        status, success = NONE_EXISTS, True
        message = f"the game has no {_describe(concept)}"
    else:
        status, success = NOT_FOUND, False
        message = f"no {_describe(concept)} found by {', '.join(chain)}"
    complete = success and not rejected and (used in _COMPLETE or _complete_custom(concept))
    return SolveResult(
        game=game,
        concept=concept,
        method=used,
        equilibria=ordered,
        success=success,
        status=status,
        message=message,
        elapsed=elapsed,
        attempts=attempts,
        complete=complete,
        exact=bool(ordered) and all(e.is_exact for e in ordered),
        note="" if complete or not success else _incomplete_note(game, concept, used),
    )


def _verified(concept: str) -> bool:
    """Whether the solutions of `concept` are equilibria whose regrets `solve` checks."""
    if concept in BUILTIN_CONCEPTS:
        return concept != "team"
    return registered_concepts()[concept].equilibrium


def _complete_custom(concept: str) -> bool:
    custom = None if concept in BUILTIN_CONCEPTS else registered_concepts().get(concept)
    return custom is not None and custom.complete


def _check_exact(game: NormalFormGame, concept: str, method: str) -> None:
    """InputError unless an exact method applies (2-player Nash, an exact-capable method)."""
    if concept != "nash":
        raise InputError(
            f"exact: exact arithmetic is for mixed Nash equilibria of 2-player games "
            f"(concept nash), not concept {concept}"
        )
    if game.n_players != 2:
        raise InputError(f"exact: needs a 2-player game, this one has {game.n_players} players")
    if method != "auto" and method not in EXACT_METHODS:
        raise InputError(
            f"exact: method {method} has no exact mode (use {', '.join(EXACT_METHODS)})"
        )


def _incomplete_note(game: NormalFormGame, concept: str, used: str) -> str:
    """Plain words on why the list may leave solutions out (empty when there is nothing to say)."""
    if concept != "nash":
        return ""
    if game.n_players > 2:
        n = game.n_players
        if "+" in used:
            mixed = used.split("+", 1)[1]
            return (
                f"{n}-player game: the mixed equilibria come from {mixed}, which finds some "
                "equilibria, not all (the pure ones listed are all of them)"
            )
        if used == "enumeration":
            return (
                f"{n}-player game: no mixed-equilibrium method found one; the list holds the "
                "pure equilibria (all of them) and may miss mixed ones"
            )
        return f"{n}-player game: {used} finds some equilibria, not all"
    if used == "support-enumeration":
        return (
            "support-enumeration lists equilibria with equal-size supports: all of them only "
            "in a nondegenerate game (vertex-enumeration lists every extreme one)"
        )
    return (
        f"{used} finds one equilibrium, not all; --all (enumerate_all=True) lists every "
        "extreme equilibrium by vertex enumeration"
    )


def _warm_imports(chain: Sequence[str]) -> None:
    """Import the libraries a chain needs (pygambit alone takes about a second) before timing."""
    if any(name.startswith("gambit-") for name in chain):
        import pygambit  # noqa: F401
    if "linprog" in chain:
        import scipy.optimize
    if "lemke-howson" in chain:
        import scipy.linalg.blas  # noqa: F401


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


def _describe(concept: str) -> str:
    return {
        "nash": "Nash equilibrium",
        "pure": "pure Nash equilibrium",
        "team": "team optimum",
        "zero-sum": "zero-sum solution",
        "correlated": "correlated equilibrium",
    }.get(concept, f"{concept} solution")
