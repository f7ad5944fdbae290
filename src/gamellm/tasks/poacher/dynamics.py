"""Stop-the-Poacher's simulator (paper §4.2.1), written once over a batch of episodes.

The park is a square split into a 3×3 grid of regions named by direction from the centre
(C, N, NE, E, SE, S, SW, W, NW). The team — by default a Responder and a Drone, in general 2 to 4
members, each a responder or a drone (`--team`) — starts at the centre, moves at one speed
(faster than the Poacher) and shares what any member perceives within `perception_radius`. The Rhino
stands still; the Poacher knows where it is and walks straight to it. Each region is divided into
square coverage cells; "explore R" sweeps R by going to the nearest cell of R whose centre nobody
has perceived yet, until every cell centre of R has been perceived ("completely searched"). Once
perceived, an animal stays tracked, and "go to Rhino" / "go to Poacher" become available. A new
decision comes when a region becomes completely searched, an agent reaches the centre of a
searched region it was sent to, or an agent perceives an animal it had not perceived itself
before (the paper's "a new agent is perceived", read per team member: every member has a
perception radius, §4.2.1 — so a member's first sight of an animal another had found is a
decision too; at most 2N such events per episode for N members). Outcomes: intercepted (a
responder reaches the Poacher), secured (a responder reaches the Rhino first), poached (the
Poacher reaches the Rhino first). Drones only perceive.

All state is numpy arrays with a leading batch axis: `env.PoacherEnv` runs a batch of one, the
batched runner (`batch.py`) many episodes at once, and the rollout planner thousands of
hypothetical continuations with the very same code.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from gamellm.tasks.poacher.config import (
    ACTION_LABELS,
    GO_POACHER,
    GO_RHINO,
    INTERCEPTED,
    POACHED,
    REGION_GRID,
    REGIONS,
    RUNNING,
    SECURED,
    PoacherConfig,
)

#: which members of the default team (Responder, Drone) are responders
DEFAULT_RESPONDERS = np.array([True, False])


@dataclass(frozen=True)
class Geometry:
    """Precomputed cell centres and the cells of each region for one configuration."""

    centres: np.ndarray  # (n_cells, 2), cells in row-major grid order (south row first)
    region_of_cell: np.ndarray  # (n_cells,)
    region_cells: np.ndarray  # (9, cells_per_region**2) indices into centres
    region_centres: np.ndarray  # (9, 2)
    region_size: float
    axis: np.ndarray  # (3k,) cell-centre coordinate along x (= along y)

    @staticmethod
    def of(config: PoacherConfig) -> Geometry:
        k = config.cells_per_region
        side = 3 * k
        cell = config.map_size / side
        axis = (np.arange(side) + 0.5) * cell
        gx, gy = np.meshgrid(axis, axis)  # gy[row, col]: row-major, south row first
        centres = np.stack([gx.ravel(), gy.ravel()], axis=1)
        region_of_cell = np.zeros(side * side, dtype=np.int64)
        region_cells = np.zeros((len(REGIONS), k * k), dtype=np.int64)
        for r, name in enumerate(REGIONS):
            col, row = REGION_GRID[name]
            for j in range(k):
                for i in range(k):
                    index = (row * k + j) * side + (col * k + i)
                    region_cells[r, j * k + i] = index
                    region_of_cell[index] = r
        return Geometry(
            centres=centres,
            region_of_cell=region_of_cell,
            region_cells=region_cells,
            region_centres=np.asarray(
                [
                    ((c + 0.5) * config.map_size / 3, (r + 0.5) * config.map_size / 3)
                    for c, r in (REGION_GRID[name] for name in REGIONS)
                ]
            ),
            region_size=config.map_size / 3,
            axis=axis,
        )


@dataclass
class BatchState:
    """B independent episodes; the agent axis (size N) is the team in order (`--team`)."""

    team: np.ndarray  # (B, N, 2) positions
    rhino: np.ndarray  # (B, 2)
    poacher: np.ndarray  # (B, 2)
    covered: np.ndarray  # (B, n_cells) bool: cell centre perceived by the team
    detected: np.ndarray  # (B, 2) bool: (rhino, poacher) known to the team
    seen_by: np.ndarray  # (B, N, 2) bool: [agent, (rhino, poacher)] perceived by that agent itself
    outcome: np.ndarray  # (B,) int8
    tick: np.ndarray  # (B,) int64
    actions: np.ndarray  # (B, N) int64 current action codes
    responder: np.ndarray  # (B, N) bool: the member is a responder (can intercept / secure)

    @property
    def size(self) -> int:
        return int(self.team.shape[0])

    def copy(self) -> BatchState:
        return BatchState(**{k: v.copy() for k, v in self.__dict__.items()})

    def take(self, index: np.ndarray) -> BatchState:
        """A new batch holding the episodes at `index` (fancy indexing copies)."""
        return BatchState(**{k: v[index] for k, v in self.__dict__.items()})


def spawn(config: PoacherConfig, rng: np.random.Generator, n: int = 1) -> tuple[np.ndarray, ...]:
    """Rhino and Poacher start positions, uniform over the map (outside mutual capture range)."""
    rhino = rng.uniform(0.0, config.map_size, size=(n, 2))
    poacher = rng.uniform(0.0, config.map_size, size=(n, 2))
    too_close = np.linalg.norm(rhino - poacher, axis=1) <= config.capture_radius
    while too_close.any():
        poacher[too_close] = rng.uniform(0.0, config.map_size, size=(int(too_close.sum()), 2))
        too_close = np.linalg.norm(rhino - poacher, axis=1) <= config.capture_radius
    return rhino, poacher


def initial_state(
    config: PoacherConfig,
    geo: Geometry,
    rhino: np.ndarray,
    poacher: np.ndarray,
    responders: np.ndarray = DEFAULT_RESPONDERS,
) -> BatchState:
    """Team at the centre, animals where given; the team perceives once before deciding.

    `responders` (N,) bool says which members are responders (`config.responder_mask`; the
    default is the Responder + Drone team)."""
    n = rhino.shape[0]
    members = len(responders)
    centre = config.map_size / 2
    state = BatchState(
        team=np.full((n, members, 2), centre, dtype=np.float64),
        rhino=np.asarray(rhino, dtype=np.float64).copy(),
        poacher=np.asarray(poacher, dtype=np.float64).copy(),
        covered=np.zeros((n, geo.centres.shape[0]), dtype=bool),
        detected=np.zeros((n, 2), dtype=bool),
        seen_by=np.zeros((n, members, 2), dtype=bool),
        outcome=np.zeros(n, dtype=np.int8),
        tick=np.zeros(n, dtype=np.int64),
        actions=np.zeros((n, members), dtype=np.int64),
        responder=np.repeat(np.asarray(responders, dtype=bool)[None], n, axis=0),
    )
    perceive(state, config, geo)
    secured, intercepted = _reached(state, config)
    state.outcome[secured] = SECURED
    state.outcome[intercepted] = INTERCEPTED
    return state


def _reached(state: BatchState, config: PoacherConfig) -> tuple[np.ndarray, np.ndarray]:
    """(B,) bool each: a responder is within capture range of the Rhino / of the Poacher."""
    cap = config.capture_radius
    at_rhino = (_norm(state.team - state.rhino[:, None, :]) <= cap) & state.responder
    at_poacher = (_norm(state.team - state.poacher[:, None, :]) <= cap) & state.responder
    return at_rhino.any(axis=1), at_poacher.any(axis=1)


def ordered_labels(legal_row: np.ndarray, searched_row: np.ndarray) -> list[str]:
    """Legal action labels of one episode: approaching a perceived animal first, then regions
    not yet completely searched, then searched ones (prompts letter options in this order)."""
    order = [GO_RHINO, GO_POACHER]
    order += [i for i in range(len(REGIONS)) if not searched_row[i]]
    order += [i for i in range(len(REGIONS)) if searched_row[i]]
    return [ACTION_LABELS[i] for i in order if legal_row[i]]


def region_done(state: BatchState, geo: Geometry) -> np.ndarray:
    """(B, 9) bool: region completely searched."""
    return np.asarray(state.covered[:, geo.region_cells].all(axis=2))


def legal_mask(state: BatchState, geo: Geometry) -> np.ndarray:
    """(B, 11) bool: every region can be explored; perceived animals can be approached.

    Exploring a completely searched region means going back to its centre (a wasted move the
    planner is free to make).

    If every region is searched and no animal is known (an animal slipped between cell centres,
    or the Poacher walked into searched ground), the team's search memory is cleared so that
    exploring is possible again; that mutates `state.covered` on purpose.
    """
    done = region_done(state, geo)
    stuck = done.all(axis=1) & ~state.detected.any(axis=1)
    if stuck.any():
        state.covered[stuck] = False
        done[stuck] = False
    return np.concatenate([np.ones_like(done), state.detected], axis=1)


def perceive(state: BatchState, config: PoacherConfig, geo: Geometry) -> np.ndarray:
    """Update coverage and detections; returns (B,) bool: an agent perceived an animal for the
    first time itself (the team's first sight of an animal is one such event)."""
    r2 = config.perception_radius**2
    dx = geo.axis[None, None, :] - state.team[:, :, 0, None]  # (B, agent, column)
    dy = geo.axis[None, None, :] - state.team[:, :, 1, None]  # (B, agent, row)
    dx2, dy2 = dx * dx, dy * dy
    for agent in range(dx.shape[1]):  # one agent at a time: no (B, agent, row, column) array
        within = dy2[:, agent, :, None] + dx2[:, agent, None, :] <= r2
        state.covered |= within.reshape(state.size, -1)
    in_view = np.stack(  # (B, agent, animal)
        [
            _norm(state.team - state.rhino[:, None, :]) ** 2 <= r2,
            _norm(state.team - state.poacher[:, None, :]) ** 2 <= r2,
        ],
        axis=2,
    )
    new = in_view & ~state.seen_by
    state.seen_by |= in_view
    state.detected |= in_view.any(axis=1)
    return np.asarray(new.any(axis=(1, 2)))


def _targets(state: BatchState, geo: Geometry) -> np.ndarray:
    """(B, N, 2) where each agent heads this tick."""
    acts = state.actions
    regions = np.where(acts < len(REGIONS), acts, 0)
    cells = geo.region_cells[regions]  # (B, N, K)
    covered = np.take_along_axis(state.covered, cells.reshape(state.size, -1), axis=1)
    covered = covered.reshape(cells.shape)
    cx, cy = geo.centres[:, 0][cells], geo.centres[:, 1][cells]  # (B, N, K) each
    dx = cx - state.team[:, :, None, 0]
    dy = cy - state.team[:, :, None, 1]
    d2 = np.where(covered, np.inf, dx * dx + dy * dy)
    nearest = d2.argmin(axis=2)[..., None]
    target = np.concatenate(
        [np.take_along_axis(cx, nearest, axis=2), np.take_along_axis(cy, nearest, axis=2)], axis=2
    )
    searched = np.asarray(covered.all(axis=2))  # exploring a searched region: go to its centre
    target = np.where(searched[..., None], geo.region_centres[regions], target)
    target = np.where((acts == GO_RHINO)[..., None], state.rhino[:, None, :], target)
    return np.where((acts == GO_POACHER)[..., None], state.poacher[:, None, :], target)


def _norm(delta: np.ndarray) -> np.ndarray:
    return np.sqrt((delta * delta).sum(axis=-1))


def _move(pos: np.ndarray, target: np.ndarray, speed: float) -> np.ndarray:
    delta = target - pos
    scale = np.minimum(1.0, speed / np.maximum(_norm(delta), 1e-12))
    return pos + delta * scale[..., None]


def tick(
    state: BatchState, config: PoacherConfig, geo: Geometry, active: np.ndarray | None = None
) -> np.ndarray:
    """Advance the running episodes (or those in `active`) by one tick.

    Returns (B,) bool: a decision is due (a region became completely searched, or an agent
    reached the centre of an already searched region it was sent to, or an agent perceived an
    animal for the first time itself). Episodes that ended this tick have their outcome set and no
    decision due.
    """
    running = state.outcome == RUNNING
    if active is not None:
        running &= active
    if not running.any():
        return np.zeros(state.size, dtype=bool)
    before_done = region_done(state, geo)
    target = _targets(state, geo)
    state.team = np.where(
        running[:, None, None], _move(state.team, target, config.team_speed), state.team
    )
    state.poacher = np.where(
        running[:, None], _move(state.poacher, state.rhino, config.poacher_speed), state.poacher
    )
    state.tick = state.tick + running
    new_seen = perceive(state, config, geo) & running
    newly_done = region_done(state, geo) & ~before_done  # (B, 9)
    acts = state.actions
    exploring = acts < len(REGIONS)
    region = np.where(exploring, acts, 0)  # (B, N)
    rows = np.arange(state.size)[:, None]
    at_centre = _norm(state.team - geo.region_centres[region]) < 1e-6
    revisited = exploring & before_done[rows, region] & at_centre
    completed = (newly_done.any(axis=1) | revisited.any(axis=1)) & running

    secured, intercepted = _reached(state, config)
    poached = _norm(state.poacher - state.rhino) <= config.capture_radius
    outcome = np.where(poached, POACHED, RUNNING)
    outcome = np.where(secured, SECURED, outcome)
    outcome = np.where(intercepted, INTERCEPTED, outcome)
    # Safety net: the Poacher reaches a still Rhino in bounded time; max_ticks guards bugs.
    outcome = np.where((outcome == RUNNING) & (state.tick >= config.max_ticks), POACHED, outcome)
    state.outcome = np.where(running, outcome, state.outcome).astype(np.int8)
    return (new_seen | completed) & (state.outcome == RUNNING)


def run_until_decision(
    state: BatchState, config: PoacherConfig, geo: Geometry, active: np.ndarray | None = None
) -> np.ndarray:
    """Tick the active running episodes until each needs a decision or ends; the due mask."""
    pending = state.outcome == RUNNING
    if active is not None:
        pending &= active
    due = np.zeros(state.size, dtype=bool)
    while pending.any():
        now_due = tick(state, config, geo, pending)
        due |= now_due
        pending &= ~now_due & (state.outcome == RUNNING)
    return due


def region_name_at(point: np.ndarray, config: PoacherConfig) -> str:
    """Which of the nine regions contains `point`."""
    third = config.map_size / 3
    col = int(np.clip(point[0] // third, 0, 2))
    row = int(np.clip(point[1] // third, 0, 2))
    return next(name for name, cr in REGION_GRID.items() if cr == (col, row))


@functools.lru_cache(maxsize=16)
def geometry(config: PoacherConfig) -> Geometry:
    """The (cached) geometry of a configuration."""
    return Geometry.of(config)
