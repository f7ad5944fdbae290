"""The paper's hand-designed Stop-the-Poacher heuristic (§4.2.3), vectorised over a batch, and
its generalisation to teams of 2 to 4 members (`--team`).

While nothing is perceived, the members sweep their own arcs of the eight outer regions: the
ring N, NE, E, SE, S, SW, W, NW is cut into N contiguous arcs (4+4 for two members, 3+3+2 for
three, 2+2+2+2 for four), the drones taking the first arcs and the responders the next, in team
order. A member sweeps its arc, then C, then the other regions walking the ring backwards from
the start of its arc, skipping completely searched regions and then falling back to the
remaining ones. For the paper's two-member team this is exactly its order (Responder S, SW, W,
NW; Drone N, NE, E, SE). When the Rhino or the Poacher is perceived every member goes to it;
once both are known each responder goes to the one closer to itself (only responders can act
on it, so with several responders one may secure the Rhino while another chases the Poacher),
and the drones follow the first responder's choice. The batch form is also the rollout
planner's default policy; planners and the batched runner call it on what the team knows only
(`observation_batch`, `known_only`).

Tuned (seeds 1000-1099 only, the three-member team responder,responder,drone): which members
take the first arcs (drones first, as the paper's Drone takes N..SE, versus team order) and
whether each responder picks its own closer animal (versus all following the first
responder); see the task's docs page, "Teams", for the figures.
"""

from __future__ import annotations

import functools

import numpy as np

from gamellm.planners.base import JointAction, LegalActions
from gamellm.tasks.poacher.config import (
    ACTION_LABELS,
    GO_POACHER,
    GO_RHINO,
    POACHER,
    REGIONS,
    RHINO,
    responder_mask,
)
from gamellm.tasks.poacher.dynamics import BatchState, Geometry, geometry, region_done
from gamellm.tasks.poacher.observation import PoacherObservation

FAR_AWAY = np.array([1e9, 1e9])  # where an animal the team has not perceived is "seen" to be

RESPONDER_ORDER: tuple[str, ...] = ("S", "SW", "W", "NW", "C", "SE", "E", "NE", "N")
DRONE_ORDER: tuple[str, ...] = ("N", "NE", "E", "SE", "C", "NW", "W", "SW", "S")
RING: tuple[str, ...] = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")  # clockwise from N


@functools.lru_cache(maxsize=64)
def sweep_orders(responders: tuple[bool, ...]) -> np.ndarray:
    """(N, 9) region codes: the order in which each member explores (see the module docstring)."""
    n = len(responders)
    sizes = [len(RING) // n + (1 if i < len(RING) % n else 0) for i in range(n)]
    starts = np.cumsum([0, *sizes[:-1]])
    # Drones take the first arcs, then the responders, each group in team order.
    takers = [i for i in range(n) if not responders[i]] + [i for i in range(n) if responders[i]]
    orders = np.zeros((n, len(REGIONS)), dtype=np.int64)
    for arc, member in enumerate(takers):
        start, size = int(starts[arc]), sizes[arc]
        own = [RING[(start + j) % len(RING)] for j in range(size)]
        back = [RING[(start - j) % len(RING)] for j in range(1, len(RING))]
        order = [*own, "C", *(r for r in back if r not in own)]
        orders[member] = [REGIONS.index(r) for r in order]
    return orders


def heuristic_actions(state: BatchState, legal: np.ndarray, geo: Geometry) -> np.ndarray:
    """(B, N) action codes for every episode of the batch, given its (B, 11) legal mask.

    The members' roles are the batch's `responder` mask (the same in every episode)."""
    n, members = state.size, state.team.shape[1]
    roles = state.responder[0] if n else np.zeros(members, dtype=bool)
    orders = sweep_orders(tuple(bool(r) for r in roles))
    unsearched = ~region_done(state, geo)
    actions = np.empty((n, members), dtype=np.int64)
    for agent in range(members):
        order = orders[agent]
        open_in_order = unsearched[:, order] & legal[:, order]  # (B, 9)
        first = open_in_order.argmax(axis=1)
        # No legal region left: any legal code (only approach actions remain then).
        actions[:, agent] = np.where(open_in_order.any(axis=1), order[first], legal.argmax(axis=1))
    rhino_known = state.detected[:, RHINO]
    poacher_known = state.detected[:, POACHER]
    poacher_closer = np.linalg.norm(
        state.poacher[:, None, :] - state.team, axis=2
    ) <= np.linalg.norm(state.rhino[:, None, :] - state.team, axis=2)  # (B, N)
    chase = np.where(
        (rhino_known & poacher_known)[:, None],
        np.where(poacher_closer, GO_POACHER, GO_RHINO),
        np.where(poacher_known, GO_POACHER, GO_RHINO)[:, None],
    )
    # Drones follow the first responder's choice.
    lead = int(np.argmax(roles))
    chase = np.where(roles[None, :], chase, chase[:, lead : lead + 1])
    known = rhino_known | poacher_known
    actions[known] = chase[known]
    return actions


class HeuristicPlanner:
    """Scalar wrapper of `heuristic_actions` for one episode."""

    name = "heuristic"

    def reset(self, seed: int) -> None:
        """The heuristic is deterministic; nothing to reseed."""

    def act(self, observation: PoacherObservation, legal_actions: LegalActions) -> JointAction:
        geo = geometry(observation.config)
        agents = list(legal_actions)
        legal = np.zeros((1, len(ACTION_LABELS)), dtype=bool)
        for label in legal_actions[agents[0]]:
            legal[0, ACTION_LABELS.index(label)] = True
        state = observation_batch(observation, responder_mask(agents))
        codes = heuristic_actions(state, legal, geo)[0]
        return {agent: ACTION_LABELS[int(codes[i])] for i, agent in enumerate(agents)}


def observation_batch(obs: PoacherObservation, responders: np.ndarray) -> BatchState:
    """A batch of one holding what the team knows (unknown animals placed far off the map);
    `responders` (N,) bool: which members are responders (`config.responder_mask`)."""
    rhino = obs.rhino if obs.rhino is not None else FAR_AWAY
    poacher = obs.poacher if obs.poacher is not None else FAR_AWAY
    members = obs.team.shape[0]
    return BatchState(
        team=obs.team[None].copy(),
        rhino=np.asarray(rhino, float)[None].copy(),
        poacher=np.asarray(poacher, float)[None].copy(),
        covered=obs.covered[None].copy(),
        detected=np.array([[obs.rhino is not None, obs.poacher is not None]]),
        seen_by=perceived_by(obs)[None].copy(),
        outcome=np.zeros(1, dtype=np.int8),
        tick=np.array([obs.tick]),
        actions=np.zeros((1, members), dtype=np.int64),
        responder=np.asarray(responders, dtype=bool)[None].copy(),
    )


def perceived_by(obs: PoacherObservation) -> np.ndarray:
    """(N, 2) bool: [agent, (rhino, poacher)] perceived by that agent itself (from the
    observation; an observation without it counts a known animal as seen by every member)."""
    if obs.perceived_by is not None:
        return np.asarray(obs.perceived_by, dtype=bool)
    known = np.array([obs.rhino is not None, obs.poacher is not None])
    return np.repeat(known[None], obs.team.shape[0], axis=0)


def known_only(state: BatchState) -> BatchState:
    """A copy of a batch in which the animals nobody has perceived are far away: what a planner
    working on the simulator's batch (the batched runner) may look at."""
    seen = state.take(np.arange(state.size))
    seen.rhino[~seen.detected[:, RHINO]] = FAR_AWAY
    seen.poacher[~seen.detected[:, POACHER]] = FAR_AWAY
    return seen
