"""Which solution concepts exist: one registry of `Concept` objects, built-in and plug-in alike.

Once registered, `solve(game, concept=name)` runs a concept, selects among its solutions like any
other, and `gamellm solve --concept NAME` and the planners' `--concept NAME` accept it. The
built-in five (`builtin`) are registered first. Plug-ins are declared the way every plug-in is
(`gamellm.plugins`): an entry point of the group `gamellm.concepts`
(`egalitarian = "mypkg.concepts:EGALITARIAN"`, an attribute holding a `Concept`), or an entry
`name=module:attribute` of $GAMELLM_CONCEPTS (comma-separated) without installing anything;
`register_concept` adds one in-process. The declared name must be the concept's own.
"""

from __future__ import annotations

from gamellm.errors import InputError
from gamellm.games.equilibria.builtin import BUILTIN
from gamellm.games.equilibria.concept import Attempt, Concept, ConceptFunction, Method
from gamellm.plugins import PluginKind, import_object

__all__ = [
    "BUILTIN_CONCEPTS",
    "ENTRY_POINT_GROUP",
    "ENV_VAR",
    "Attempt",
    "Concept",
    "ConceptFunction",
    "Method",
    "check_concept",
    "concept_names",
    "discovery_problems",
    "get_concept",
    "register_concept",
    "registered_concepts",
]

BUILTIN_CONCEPTS: tuple[str, ...] = tuple(c.name for c in BUILTIN)
KIND = PluginKind("concept", group="gamellm.concepts", env_var="GAMELLM_CONCEPTS")
ENTRY_POINT_GROUP = KIND.group
ENV_VAR = KIND.env_var

_registered: dict[str, Concept] = {}
_problems: list[str] = []
_discovered = False


def register_concept(concept: Concept) -> None:
    """Make `concept` known in this process; a built-in name cannot be replaced."""
    if concept.name in BUILTIN_CONCEPTS:
        raise InputError(f"concept {concept.name}: a built-in concept cannot be replaced")
    _registered[concept.name] = concept


def _discover() -> None:
    """Register the built-in concepts, then the declared ones, once."""
    global _discovered
    if _discovered:
        return
    _discovered = True
    for concept in BUILTIN:
        _registered.setdefault(concept.name, concept)
    _problems.extend(KIND.problems())
    for name, path in KIND.declared().items():
        origin = KIND.origin(name)
        try:
            concept = import_object(path, origin)
        except InputError as exc:  # one broken plug-in must not take the others down
            _problems.append(str(exc))
            continue
        if not isinstance(concept, Concept):
            _problems.append(f"{origin}: {path} is a {type(concept).__name__}, not a Concept")
        elif concept.name in BUILTIN_CONCEPTS:
            _problems.append(f"{origin}: {concept.name!r} is a built-in concept; not replaced")
        elif concept.name != name:
            _problems.append(
                f"{origin}: {path} is the concept {concept.name!r}; declare it as "
                f"{concept.name}={path}"
            )
        else:
            _registered.setdefault(name, concept)


def discovery_problems() -> list[str]:
    """Why a declared concept could not be loaded (empty when every one loaded)."""
    _discover()
    return list(_problems)


def registered_concepts() -> dict[str, Concept]:
    """Every known concept by name, the built-in ones first."""
    _discover()
    return {name: _registered[name] for name in concept_names()}


def concept_names() -> tuple[str, ...]:
    """Every concept `solve` accepts: the built-in ones first, then the registered ones."""
    _discover()
    builtin = tuple(n for n in BUILTIN_CONCEPTS if n in _registered)
    return builtin + tuple(sorted(n for n in _registered if n not in BUILTIN_CONCEPTS))


def check_concept(concept: str, flag: str = "concept") -> None:
    """InputError naming the known concepts unless `concept` is one."""
    known = concept_names()
    if concept not in known:
        raise InputError(f"{flag}: unknown concept {concept!r} (choose from {', '.join(known)})")


def get_concept(concept: str) -> Concept:
    """The concept called `concept` (InputError naming the known ones otherwise)."""
    check_concept(concept)
    return _registered[concept]
