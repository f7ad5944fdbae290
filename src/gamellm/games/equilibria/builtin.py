"""The five built-in solution concepts as `Concept` objects, registered like any plug-in.

"nash" (mixed Nash), "pure" (all pure Nash), "team" (cooperative optimum), "zero-sum" (value
and maximin strategies by LP) and "correlated" (welfare-maximising correlated equilibrium by
LP). Each lists its own methods and, where pygambit is installed, pygambit's.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from gamellm.errors import InputError
from gamellm.games.equilibria import bimatrix, gambit, lp, pure
from gamellm.games.equilibria.concept import Attempt, Concept, Method
from gamellm.games.normal_form import NormalFormGame

# Methods with an exact (fractions) mode, all for 2-player Nash equilibria (in messages' order).
EXACT_METHODS: tuple[str, ...] = ("vertex-enumeration", "support-enumeration", "lemke-howson")


def _gambit(name: str, players: int | None = None, lists_all: bool = False) -> Method:
    """pygambit's method `name`, offered where pygambit is installed."""

    def run(game: NormalFormGame, weights: Sequence[float] | None, exact: bool) -> Attempt:
        return Attempt(*gambit.run(game, name))

    return Method(
        name,
        gambit.DESCRIPTIONS[name],
        run,
        lists_all=lists_all,
        players=players,
        gambit=True,
        imports=("pygambit",),
    )


def _team(game: NormalFormGame, weights: Sequence[float] | None, exact: bool) -> Attempt:
    return Attempt(pure.team_optimum(game, weights), exhaustive=True)


def _pure(game: NormalFormGame, weights: Sequence[float] | None, exact: bool) -> Attempt:
    return Attempt(pure.pure_nash(game), exhaustive=True)


def _zero_sum(game: NormalFormGame, weights: Sequence[float] | None, exact: bool) -> Attempt:
    return Attempt([lp.zero_sum(game)], exhaustive=True)


def _correlated(game: NormalFormGame, weights: Sequence[float] | None, exact: bool) -> Attempt:
    return Attempt([lp.correlated_equilibrium(game, weights)], exhaustive=True)


def _lemke_howson(game: NormalFormGame, weights: Sequence[float] | None, exact: bool) -> Attempt:
    return Attempt(*bimatrix.lemke_howson_robust(game, exact=exact))


def _vertices(game: NormalFormGame, weights: Sequence[float] | None, exact: bool) -> Attempt:
    return Attempt(bimatrix.vertex_enumeration(game, exact=exact), exhaustive=True)


def _supports(game: NormalFormGame, weights: Sequence[float] | None, exact: bool) -> Attempt:
    return Attempt(bimatrix.support_enumeration(game, exact=exact), exhaustive=False)


class NashConcept(Concept):
    """Mixed Nash equilibria: gamellm's 2-player methods (exact where cheap), pygambit's for
    more players, the pure equilibria listed beside a mixed one there."""

    def auto_methods(
        self,
        game: NormalFormGame,
        offered: Mapping[str, Method],
        exact: bool | None,
        enumerate_all: bool,
    ) -> list[str]:
        if game.n_players == 2:
            if enumerate_all:
                return ["vertex-enumeration"]
            limit = bimatrix.AUTO_VERTEX_SUBSETS if exact is False else bimatrix.AUTO_EXACT_SUBSETS
            if bimatrix.vertex_enumeration_feasible(game, limit):
                return ["vertex-enumeration", "lemke-howson"]
            return ["lemke-howson"]
        chain = [name for name in gambit.N_PLAYER_CHAIN if name in offered]
        if not chain:
            raise InputError(
                f"concept nash: mixed Nash equilibria of a {game.n_players}-player game need "
                "pygambit: install 'gamellm[gambit]' or use --concept pure|team|correlated"
            )
        return chain

    def auto_with_pure(self, game: NormalFormGame) -> bool:
        return game.n_players > 2

    def check_exact(self, game: NormalFormGame, method: str) -> None:
        if game.n_players != 2:
            raise InputError(f"exact: needs a 2-player game, this one has {game.n_players} players")
        if method != "auto" and method not in EXACT_METHODS:
            raise InputError(
                f"exact: method {method} has no exact mode (use {', '.join(EXACT_METHODS)})"
            )

    def incomplete_note(self, game: NormalFormGame, used: str) -> str:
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


class ZeroSumConcept(Concept):
    """The value and maximin strategies of a 2-player constant-sum game."""

    def check_game(self, game: NormalFormGame) -> None:
        if game.n_players != 2 or not game.is_constant_sum():
            raise InputError(
                "concept zero-sum: needs a 2-player constant-sum game (the payoffs must add up "
                "to the same number at every joint action); use --concept nash or correlated"
            )


NASH = NashConcept(
    "nash",
    None,
    "mixed Nash equilibria",
    equilibrium=True,
    noun="Nash equilibrium",
    algorithms=(
        Method(
            "lemke-howson",
            "one equilibrium, lexicographic Lemke–Howson (degenerate-safe; exact up to 8x8)",
            _lemke_howson,
            players=2,
            exact_default=bimatrix.exact_by_default,
            imports=("scipy.linalg.blas",),
        ),
        Method(
            "vertex-enumeration",
            "all extreme equilibria by best-response polytope vertices "
            "(exact fractions by default)",
            _vertices,
            lists_all=True,
            players=2,
            exact_default=lambda game: True,
        ),
        Method(
            "support-enumeration",
            "equilibria with equal-size supports (nondegenerate games)",
            _supports,
            players=2,
            exact_default=lambda game: False,
        ),
        _gambit("gambit-lcp", players=2),
        _gambit("gambit-enummixed", players=2, lists_all=True),
        _gambit("gambit-logit"),
        _gambit("gambit-gnm"),
        _gambit("gambit-ipa"),
        _gambit("gambit-simpdiv"),
        _gambit("gambit-liap"),
        _gambit("gambit-enumpoly"),
    ),
)
PURE = Concept(
    "pure",
    None,
    "every pure Nash equilibrium",
    equilibrium=True,
    noun="pure Nash equilibrium",
    may_not_exist=True,
    algorithms=(
        Method(
            "enumeration",
            "vectorised best-response test over the payoff array (any N)",
            _pure,
            lists_all=True,
        ),
        _gambit("gambit-enumpure", lists_all=True),
    ),
)
TEAM = Concept(
    "team",
    None,
    "the cooperative optimum: the joint actions of greatest (weighted) total payoff",
    noun="team optimum",
    algorithms=(
        Method(
            "argmax",
            "argmax of the (weighted) total payoff over all joint actions",
            _team,
            lists_all=True,
        ),
    ),
)
ZERO_SUM = ZeroSumConcept(
    "zero-sum",
    None,
    "the value and maximin strategies of a 2-player constant-sum game",
    equilibrium=True,
    noun="zero-sum solution",
    algorithms=(
        Method(
            "linprog",
            "maximin linear programs solved by scipy HiGHS (2 players)",
            _zero_sum,
            imports=("scipy.optimize",),
        ),
        _gambit("gambit-lp", players=2),
    ),
)
CORRELATED = Concept(
    "correlated",
    None,
    "the welfare-maximising correlated equilibrium",
    equilibrium=True,
    noun="correlated equilibrium",
    algorithms=(
        Method(
            "linprog",
            "welfare-maximising correlated equilibrium LP (scipy HiGHS)",
            _correlated,
            imports=("scipy.optimize",),
        ),
    ),
)

#: the built-in concepts, in the order `concept_names()` lists them
BUILTIN: tuple[Concept, ...] = (NASH, PURE, TEAM, ZERO_SUM, CORRELATED)
