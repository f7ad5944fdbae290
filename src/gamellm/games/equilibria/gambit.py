"""pygambit's equilibrium methods behind gamellm's result objects (optional `gamellm[gambit]`).

pygambit is GPL-2.0 and therefore only an optional extra; it is imported lazily. It is the one
source of mixed equilibria for games of three or more players, where methods can come back
empty-handed: `N_PLAYER_CHAIN` is the order "auto" tries them in. Which concept offers which
method is said by the concepts (`builtin`).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from gamellm.errors import InputError
from gamellm.games.equilibria.result import Equilibrium, make_equilibrium
from gamellm.games.normal_form import NormalFormGame
from gamellm.games.normal_form.interop import import_pygambit

# Methods that can fail to find an equilibrium are tried in this order by "auto" (N ≥ 3).
N_PLAYER_CHAIN: list[str] = [
    "gambit-logit",
    "gambit-gnm",
    "gambit-simpdiv",
    "gambit-ipa",
    "gambit-liap",
]

DESCRIPTIONS = {
    "gambit-enumpure": "pygambit enumpure: all pure equilibria",
    "gambit-enummixed": "pygambit enummixed: all extreme equilibria (2 players)",
    "gambit-lcp": "pygambit lcp: Lemke–Howson-type LCP (2 players)",
    "gambit-lp": "pygambit lp: linear program (2-player constant-sum)",
    "gambit-logit": "pygambit logit: quantal-response path following",
    "gambit-gnm": "pygambit gnm: global Newton method",
    "gambit-ipa": "pygambit ipa: iterated polymatrix approximation",
    "gambit-simpdiv": "pygambit simpdiv: simplicial subdivision",
    "gambit-liap": "pygambit liap: Lyapunov function minimisation",
    "gambit-enumpoly": "pygambit enumpoly: polynomial systems over supports",
}

# True where the method enumerates every solution of its kind (an empty answer then proves none).
_EXHAUSTIVE = {"gambit-enumpure", "gambit-enummixed", "gambit-lp"}


def _profiles(result: Any) -> list[Any]:
    """The equilibrium profiles of any pygambit result object."""
    eqs = getattr(result, "equilibria", None)
    if eqs is None:
        eq = getattr(result, "equilibrium", None)
        eqs = [] if eq is None else [eq]
    return list(eqs)


def _to_equilibrium(game: NormalFormGame, profile: Any) -> Equilibrium:
    strategies = []
    for i, player in enumerate(game.players):
        probs = np.array([float(profile[player][a]) for a in game.actions[i]])
        probs = np.clip(probs, 0.0, None)
        strategies.append(probs / probs.sum())
    return make_equilibrium(game, strategies)


def _perturbation(gbt_game: Any) -> Any:
    """A deterministic, generic starting profile for the path-following methods."""
    return gbt_game.random_strategy_profile(gen=np.random.default_rng(0))


def _solvers(gbt: Any) -> dict[str, Callable[[Any], Any]]:
    nash = gbt.nash
    return {
        "gambit-enumpure": nash.enumpure_solve,
        "gambit-enummixed": lambda g: nash.enummixed_solve(g, rational=False),
        "gambit-lcp": lambda g: nash.lcp_solve(g, rational=False, stop_after=1),
        "gambit-lp": lambda g: nash.lp_solve(g, rational=False),
        "gambit-logit": nash.logit_solve,
        # A seeded random perturbation: the default (every player's first strategy) can send
        # gnm along an endless path on symmetric games such as the volunteer's dilemma.
        "gambit-gnm": lambda g: nash.gnm_solve(_perturbation(g)),
        "gambit-ipa": lambda g: nash.ipa_solve(_perturbation(g)),
        "gambit-simpdiv": lambda g: nash.simpdiv_solve(g.mixed_strategy_profile(rational=True)),
        "gambit-liap": lambda g: nash.liap_solve(g.mixed_strategy_profile(), maxregret=1e-9),
        "gambit-enumpoly": lambda g: nash.enumpoly_solve(g, use_strategic=True),
    }


def run(game: NormalFormGame, method: str) -> tuple[list[Equilibrium], bool, str]:
    """Run one pygambit method; returns (equilibria, exhaustive, message) for `solve`."""
    if method not in DESCRIPTIONS:
        raise InputError(f"method: unknown method {method!r}")
    gbt = import_pygambit(f"method {method}")
    gbt_game = game.to_pygambit()
    try:
        result = _solvers(gbt)[method](gbt_game)
    except (RuntimeError, ValueError, ArithmeticError) as exc:
        return [], False, f"pygambit raised {type(exc).__name__}: {exc}"
    eqs = [_to_equilibrium(game, p) for p in _profiles(result)]
    message = "" if getattr(result, "success", True) else "pygambit reported no success"
    return eqs, method in _EXHAUSTIVE, message
