"""The paper's hand-designed Stop-the-Poacher heuristic (§4.2.3), vectorised over a batch.

While nothing is perceived, the agents explore opposite halves of the park in a fixed order
(Responder S, SW, W, NW; Drone N, NE, E, SE), skipping completely searched regions and then
falling back to the remaining regions. When the Rhino or the Poacher is perceived both agents go
to it; once both are known they go to the one closer to the Responder (only it can act on it).
The batch form is also the rollout planner's default policy; planners and the batched runner
call it on what the team knows only (`observation_batch`, `known_only`).
"""

from __future__ import annotations

import numpy as np

from gamellm.planners.base import JointAction, LegalActions
from gamellm.tasks.poacher.config import (
    ACTION_LABELS,
    AGENTS,
    GO_POACHER,
    GO_RHINO,
    POACHER,
    REGIONS,
    RHINO,
)
from gamellm.tasks.poacher.dynamics import BatchState, Geometry, geometry, region_done
from gamellm.tasks.poacher.observation import PoacherObservation

FAR_AWAY = np.array([1e9, 1e9])  # where an animal the team has not perceived is "seen" to be

RESPONDER_ORDER: tuple[str, ...] = ("S", "SW", "W", "NW", "C", "SE", "E", "NE", "N")
DRONE_ORDER: tuple[str, ...] = ("N", "NE", "E", "SE", "C", "NW", "W", "SW", "S")
_ORDERS = np.array([[REGIONS.index(r) for r in order] for order in (RESPONDER_ORDER, DRONE_ORDER)])


def heuristic_actions(state: BatchState, legal: np.ndarray, geo: Geometry) -> np.ndarray:
    """(B, 2) action codes for every episode of the batch, given its (B, 11) legal mask."""
    n = state.size
    unsearched = ~region_done(state, geo)
    actions = np.empty((n, 2), dtype=np.int64)
    for agent in range(2):
        order = _ORDERS[agent]
        open_in_order = unsearched[:, order] & legal[:, order]  # (B, 9)
        first = open_in_order.argmax(axis=1)
        # No legal region left: any legal code (only approach actions remain then).
        actions[:, agent] = np.where(open_in_order.any(axis=1), order[first], legal.argmax(axis=1))
    rhino_known = state.detected[:, RHINO]
    poacher_known = state.detected[:, POACHER]
    responder = state.team[:, 0, :]
    poacher_closer = np.linalg.norm(state.poacher - responder, axis=1) <= np.linalg.norm(
        state.rhino - responder, axis=1
    )
    chase = np.where(
        rhino_known & poacher_known,
        np.where(poacher_closer, GO_POACHER, GO_RHINO),
        np.where(poacher_known, GO_POACHER, GO_RHINO),
    )
    known = rhino_known | poacher_known
    actions[known] = chase[known, None]
    return actions


class HeuristicPlanner:
    """Scalar wrapper of `heuristic_actions` for one episode."""

    name = "heuristic"

    def reset(self, seed: int) -> None:
        """The heuristic is deterministic; nothing to reseed."""

    def act(self, observation: PoacherObservation, legal_actions: LegalActions) -> JointAction:
        state = observation_batch(observation)
        geo = geometry(observation.config)
        legal = np.zeros((1, len(ACTION_LABELS)), dtype=bool)
        for label in legal_actions[AGENTS[0]]:
            legal[0, ACTION_LABELS.index(label)] = True
        codes = heuristic_actions(state, legal, geo)[0]
        return {agent: ACTION_LABELS[int(codes[i])] for i, agent in enumerate(AGENTS)}


def observation_batch(obs: PoacherObservation) -> BatchState:
    """A batch of one holding what the team knows (unknown animals placed far off the map)."""
    rhino = obs.rhino if obs.rhino is not None else FAR_AWAY
    poacher = obs.poacher if obs.poacher is not None else FAR_AWAY
    return BatchState(
        team=obs.team[None].copy(),
        rhino=np.asarray(rhino, float)[None].copy(),
        poacher=np.asarray(poacher, float)[None].copy(),
        covered=obs.covered[None].copy(),
        detected=np.array([[obs.rhino is not None, obs.poacher is not None]]),
        seen_by=perceived_by(obs)[None].copy(),
        outcome=np.zeros(1, dtype=np.int8),
        tick=np.array([obs.tick]),
        actions=np.zeros((1, 2), dtype=np.int64),
    )


def perceived_by(obs: PoacherObservation) -> np.ndarray:
    """(2, 2) bool: [agent, (rhino, poacher)] perceived by that agent itself (from the
    observation; an observation without it counts a known animal as seen by both)."""
    if obs.perceived_by is not None:
        return np.asarray(obs.perceived_by, dtype=bool)
    known = np.array([obs.rhino is not None, obs.poacher is not None])
    return np.repeat(known[None], 2, axis=0)


def known_only(state: BatchState) -> BatchState:
    """A copy of a batch in which the animals nobody has perceived are far away: what a planner
    working on the simulator's batch (the batched runner) may look at."""
    seen = state.take(np.arange(state.size))
    seen.rhino[~seen.detected[:, RHINO]] = FAR_AWAY
    seen.poacher[~seen.detected[:, POACHER]] = FAR_AWAY
    return seen
