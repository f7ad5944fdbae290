"""What a solution concept is: a name, its methods, and the rules `solve` applies to them.

Every concept, the built-in five (`builtin`) and any plug-in (`concepts`), is a `Concept`. A
plug-in gives one function from a game (and optional player weights) to the list of its
solutions; that function is the concept's one method. A concept with several algorithms lists
them as `Method` objects instead, and may override the hooks below ("auto"'s chain, a check of
the game, exact arithmetic, a note on what a method may leave out).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from gamellm.errors import InputError
from gamellm.games.equilibria.result import Equilibrium
from gamellm.games.normal_form import NormalFormGame

ConceptFunction = Callable[[NormalFormGame, Sequence[float] | None], list[Equilibrium]]


@dataclass(frozen=True)
class Attempt:
    """What one method found: its solutions, whether the method is exhaustive (so that an empty
    list can prove there is none), and a note on why it found nothing."""

    equilibria: list[Equilibrium]
    exhaustive: bool
    message: str = ""


#: how a method runs, from the game, the weights and whether to be exact, to an Attempt
MethodRun = Callable[[NormalFormGame, Sequence[float] | None, bool], Attempt]


@dataclass(frozen=True)
class Method:
    """One algorithm of a concept, as `solve(..., method=name)` runs it.

    `lists_all`: a success lists every solution of its kind (`SolveResult.complete`);
    `players`: offered only for games of that many players; `gambit`: pygambit's, offered only
    where pygambit is installed; `exact_default`: the method has an exact (fractions) mode, on by
    default where this returns True; `imports`: libraries imported before the solve is timed.
    """

    name: str
    description: str
    run: MethodRun
    lists_all: bool = False
    players: int | None = None
    gambit: bool = False
    exact_default: Callable[[NormalFormGame], bool] | None = None
    imports: tuple[str, ...] = ()


@dataclass(frozen=True)
class Concept:
    """A solution concept: `function(game, weights)` returns its solutions.

    `method` names the algorithm in results (`SolveResult.method`); `complete` says whether the
    list is every solution of the concept (as for "pure" and "team"); `equilibrium` says the
    solutions are equilibria, so that `solve` verifies each one's regrets and drops any that
    fails (leave it False for concepts such as a welfare optimum, whose solutions may have
    positive regret by design). `noun` is how messages name one solution (default
    "NAME solution"); `may_not_exist` says an exhaustive empty answer proves the game has none
    (as for pure equilibria; for other concepts it is a numerical failure). A concept with
    several algorithms gives them as `algorithms` and no `function`.
    """

    name: str
    function: ConceptFunction | None
    description: str
    method: str = "custom"
    complete: bool = True
    equilibrium: bool = False
    noun: str = ""
    may_not_exist: bool = False
    algorithms: tuple[Method, ...] = ()

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[a-z][a-z0-9-]*", self.name):
            raise InputError(
                f"concept name {self.name!r}: use lower-case letters, digits and '-' "
                "(it becomes a --concept value)"
            )
        if self.method == "auto" or not re.fullmatch(r"[a-z][a-z0-9-]*", self.method):
            raise InputError(f"concept {self.name}: method name {self.method!r} is not usable")
        if self.function is None and not self.algorithms:
            raise InputError(f"concept {self.name}: give its function (or its algorithms)")

    @property
    def solution_noun(self) -> str:
        """How a message names one solution, e.g. "pure Nash equilibrium"."""
        return self.noun or f"{self.name} solution"

    def all_methods(self) -> tuple[Method, ...]:
        """Every method of the concept, whatever the game."""
        if self.algorithms:
            return self.algorithms
        return (Method(self.method, self.description, self._run_function, self.complete),)

    def methods(self, n_players: int, with_gambit: bool) -> dict[str, Method]:
        """The methods offered for games of `n_players` players, by name, in their order."""
        return {
            m.name: m
            for m in self.all_methods()
            if (m.players is None or m.players == n_players) and (with_gambit or not m.gambit)
        }

    def _run_function(
        self, game: NormalFormGame, weights: Sequence[float] | None, exact: bool
    ) -> Attempt:
        assert self.function is not None  # __post_init__: a concept without algorithms has one
        return Attempt(list(self.function(game, weights)), exhaustive=self.complete)

    # --- hooks a concept with several algorithms may override ---------------------------

    def auto_methods(
        self,
        game: NormalFormGame,
        offered: Mapping[str, Method],
        exact: bool | None,
        enumerate_all: bool,
    ) -> list[str]:
        """The methods "auto" tries, in order, until one finds something, from those `offered`
        for this game (default: the first that is not pygambit's)."""
        return [next(name for name, m in offered.items() if not m.gambit)]

    def auto_with_pure(self, game: NormalFormGame) -> bool:
        """Whether "auto" lists the (exhaustive, cheap) pure equilibria beside its chain's."""
        return False

    def check_game(self, game: NormalFormGame) -> None:
        """InputError if the concept does not apply to `game` (default: it applies to any)."""

    def check_exact(self, game: NormalFormGame, method: str) -> None:
        """InputError unless exact arithmetic applies to `method` on `game`."""
        raise InputError(
            f"exact: exact arithmetic is for mixed Nash equilibria of 2-player games "
            f"(concept nash), not concept {self.name}"
        )

    def incomplete_note(self, game: NormalFormGame, used: str) -> str:
        """Plain words on why a successful list may leave solutions out (empty: nothing)."""
        return ""
