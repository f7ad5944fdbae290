"""Generalized Nash trajectory games (paper §4.1, appendix A.0.1) and an ALGAMES-style solver.

>>> from gamellm.games.trajectory import load_scenario, TrajectoryGame, solve_game
>>> sc = load_scenario("highway"); game = TrajectoryGame(sc)
>>> res = solve_game(game, {"Green": {"target_lane": "right"}})
"""

from __future__ import annotations

from gamellm.games.trajectory.behaviour import BehaviourSummary, summarize_behaviour
from gamellm.games.trajectory.dynamics import Dynamics, Unicycle
from gamellm.games.trajectory.game import TrajectoryGame
from gamellm.games.trajectory.loading import list_scenarios, load_scenario, scenario_from_dict
from gamellm.games.trajectory.mpc import MPCResult, simulate_mpc
from gamellm.games.trajectory.options import SolverOptions
from gamellm.games.trajectory.params import (
    PARAM_BOUNDS,
    PARAM_FIELDS,
    load_params,
    param_bounds,
    validate_params,
)
from gamellm.games.trajectory.scenario import Scenario
from gamellm.games.trajectory.solver import (
    TrajectoryResult,
    WarmStart,
    shift_warm_start,
    solve_game,
)

__all__ = [
    "PARAM_BOUNDS",
    "PARAM_FIELDS",
    "BehaviourSummary",
    "Dynamics",
    "MPCResult",
    "Scenario",
    "SolverOptions",
    "TrajectoryGame",
    "TrajectoryResult",
    "Unicycle",
    "WarmStart",
    "list_scenarios",
    "load_params",
    "load_scenario",
    "param_bounds",
    "scenario_from_dict",
    "shift_warm_start",
    "simulate_mpc",
    "solve_game",
    "summarize_behaviour",
    "validate_params",
]
