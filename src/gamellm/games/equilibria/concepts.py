"""Solution concepts beyond the built-in five, added by a program or a package.

A concept is a name and a function from a game (and optional player weights) to the list of
its solutions as `Equilibrium` objects. Once registered, `solve(game, concept=name)` runs it,
selects among its solutions like any other concept, and `gamellm solve --concept NAME` and the
planners' `--concept NAME` accept it. Packages declare concepts under the entry-point group
`gamellm.concepts` (`egalitarian = "mypkg.concepts:EGALITARIAN"`, an attribute holding a
`Concept`); `GAMELLM_CONCEPTS` adds `module:attribute` entries (comma-separated) without
installing anything; `register_concept` adds one in-process.
"""

from __future__ import annotations

import importlib
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib.metadata import entry_points

from gamellm.errors import InputError
from gamellm.games.equilibria.result import Equilibrium
from gamellm.games.normal_form import NormalFormGame

BUILTIN_CONCEPTS: tuple[str, ...] = ("nash", "pure", "team", "zero-sum", "correlated")
ENTRY_POINT_GROUP = "gamellm.concepts"
ENV_VAR = "GAMELLM_CONCEPTS"

ConceptFunction = Callable[[NormalFormGame, Sequence[float] | None], list[Equilibrium]]


@dataclass(frozen=True)
class Concept:
    """A solution concept: `function(game, weights)` returns its solutions.

    `method` names the algorithm in results (`SolveResult.method`); `complete` says whether the
    list is every solution of the concept (as for "pure" and "team"); `equilibrium` says the
    solutions are equilibria, so that `solve` verifies each one's regrets and drops any that
    fails (leave it False for concepts such as a welfare optimum, whose solutions may have
    positive regret by design).
    """

    name: str
    function: ConceptFunction
    description: str
    method: str = "custom"
    complete: bool = True
    equilibrium: bool = False

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[a-z][a-z0-9-]*", self.name):
            raise InputError(
                f"concept name {self.name!r}: use lower-case letters, digits and '-' "
                "(it becomes a --concept value)"
            )
        if self.method == "auto" or not re.fullmatch(r"[a-z][a-z0-9-]*", self.method):
            raise InputError(f"concept {self.name}: method name {self.method!r} is not usable")


_registered: dict[str, Concept] = {}
_problems: list[str] = []
_discovered = False


def register_concept(concept: Concept) -> None:
    """Make `concept` known in this process; a built-in name cannot be replaced."""
    if concept.name in BUILTIN_CONCEPTS:
        raise InputError(f"concept {concept.name}: a built-in concept cannot be replaced")
    _registered[concept.name] = concept


def _load(path: str, origin: str) -> Concept:
    module_name, sep, attribute = path.partition(":")
    if not sep or not module_name or not attribute:
        raise InputError(f"{origin}: expected module:attribute, got {path!r}")
    try:
        value = getattr(importlib.import_module(module_name), attribute)
    except Exception as exc:  # a plug-in's import can fail in any way; name it, do not crash
        raise InputError(f"{origin}: cannot import {path} ({type(exc).__name__}: {exc})") from None
    if not isinstance(value, Concept):
        raise InputError(f"{origin}: {path} is a {type(value).__name__}, not a Concept")
    return value


def _discover() -> None:
    """Load the concepts named by $GAMELLM_CONCEPTS and by installed packages, once."""
    global _discovered
    if _discovered:
        return
    _discovered = True
    found = [(p.strip(), ENV_VAR) for p in os.environ.get(ENV_VAR, "").split(",") if p.strip()]
    found += [(e.value, f"entry point {e.name}") for e in entry_points(group=ENTRY_POINT_GROUP)]
    for path, origin in found:
        try:
            concept = _load(path, origin)
        except InputError as exc:  # one broken plug-in must not take the others down
            _problems.append(str(exc))
            continue
        if concept.name in BUILTIN_CONCEPTS:
            _problems.append(f"{origin}: {concept.name!r} is a built-in concept; not replaced")
            continue
        _registered.setdefault(concept.name, concept)


def discovery_problems() -> list[str]:
    """Why a declared concept could not be loaded (empty when every one loaded)."""
    _discover()
    return list(_problems)


def registered_concepts() -> dict[str, Concept]:
    """The concepts added to the built-in five, by name."""
    _discover()
    return dict(_registered)


def concept_names() -> tuple[str, ...]:
    """Every concept `solve` accepts: the built-in ones first, then the registered ones."""
    return BUILTIN_CONCEPTS + tuple(sorted(registered_concepts()))


def check_concept(concept: str, flag: str = "concept") -> None:
    """InputError naming the known concepts unless `concept` is one."""
    known = concept_names()
    if concept not in known:
        raise InputError(f"{flag}: unknown concept {concept!r} (choose from {', '.join(known)})")
