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
import math
from dataclasses import dataclass
from typing import Any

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
    cells_per_region: int  # k
    region_origin: np.ndarray  # (9, 2) int: (column, row) of each region's first cell
    block: np.ndarray  # (k*k,) offsets of a region's cells from its first, region_cells order
    #: (9*k,) index of each region's rows of cells among the (n_cells / k,) row segments of k
    #: cells (a region's cells in one grid row), region by region (`_searched`)
    region_segments: np.ndarray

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
        region_segments = np.zeros((len(REGIONS), k), dtype=np.int64)
        for r, name in enumerate(REGIONS):
            col, row = REGION_GRID[name]
            for j in range(k):
                region_segments[r, j] = (row * k + j) * 3 + col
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
            cells_per_region=k,
            region_origin=np.asarray(
                [(c * k, r * k) for c, r in (REGION_GRID[name] for name in REGIONS)],
                dtype=np.int64,
            ),
            block=(np.arange(k)[:, None] * side + np.arange(k)[None, :]).ravel(),
            region_segments=region_segments.ravel(),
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
    at_rhino = (_distance(state.team, state.rhino[:, None, :]) <= cap) & state.responder
    at_poacher = (_distance(state.team, state.poacher[:, None, :]) <= cap) & state.responder
    return _any_member(at_rhino), _any_member(at_poacher)


def ordered_labels(legal_row: np.ndarray, searched_row: np.ndarray) -> list[str]:
    """Legal action labels of one episode: approaching a perceived animal first, then regions
    not yet completely searched, then searched ones (prompts letter options in this order)."""
    order = [GO_RHINO, GO_POACHER]
    order += [i for i in range(len(REGIONS)) if not searched_row[i]]
    order += [i for i in range(len(REGIONS)) if searched_row[i]]
    return [ACTION_LABELS[i] for i in order if legal_row[i]]


def region_done(state: BatchState, geo: Geometry) -> np.ndarray:
    """(B, 9) bool: region completely searched."""
    return _searched(state.covered, geo)


#: the unsigned integer of k bytes: a row segment of a region (k cells) read as one word
_WORDS: dict[int, type[np.unsignedinteger[Any]]] = {
    1: np.uint8,
    2: np.uint16,
    4: np.uint32,
    8: np.uint64,
}


def _searched(covered: np.ndarray, geo: Geometry) -> np.ndarray:
    """(B, 9) bool: region completely searched, from a (B, n_cells) coverage.

    Where a region's row of k cells fits a machine word (k = 1, 2, 4, 8) it is read as one: the
    word of k True bytes is 0x01...01, so a row is covered when its word equals that, and a
    region when the k row results, read as one word again, do. That avoids gathering every
    cell. Otherwise (and for a coverage that is not contiguous) the cells are gathered."""
    k = geo.cells_per_region
    word = _WORDS.get(k)
    if word is None or covered.dtype != np.bool_ or not covered.flags.c_contiguous:
        return np.asarray(covered[:, geo.region_cells].all(axis=2))
    full = word(int.from_bytes(b"\x01" * k, "little"))
    rows = np.take(covered.view(word) == full, geo.region_segments, axis=1)
    return np.asarray(rows.view(word) == full)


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


#: episodes whose perceived cells are computed together: enough to amortise numpy's cost per
#: call, few enough that the temporaries stay in the cache (not a power of two: turning a
#: block's cells round is far slower at such strides)
BLOCK = 1000
#: batches from this size on look for runs of alike episodes (`_Runs`)
RUNS_FROM = 64


def perceive(state: BatchState, config: PoacherConfig, geo: Geometry) -> np.ndarray:
    """Update coverage and detections; returns (B,) bool: an agent perceived an animal for the
    first time itself (the team's first sight of an animal is one such event)."""
    runs = _Runs(None, None)
    if state.size >= RUNS_FROM:
        alike = np.zeros(state.size, dtype=bool)
        alike[1:] = ~_differs(state.team)
        runs = _Runs.of(alike)
    return _perceive(
        state.team,
        _distance(state.team, state.rhino[:, None, :]),
        _distance(state.team, state.poacher[:, None, :]),
        state.covered,
        state.seen_by,
        state.detected,
        config.perception_radius**2,
        geo,
        runs,
    )


def _perceive(
    team: np.ndarray,
    to_rhino: np.ndarray,
    to_poacher: np.ndarray,
    covered: np.ndarray,
    seen_by: np.ndarray,
    detected: np.ndarray,
    r2: float,
    geo: Geometry,
    runs: _Runs,
) -> np.ndarray:
    """`perceive` given the (B, N) distances from each agent to the animals; updates `covered`,
    `seen_by` and `detected` in place. The cells are computed once per run of episodes whose
    teams stand alike (`runs`)."""
    covered |= runs.spread(_within(runs.pick(team), r2, geo.axis))
    rhino_in_view = to_rhino**2 <= r2  # (B, N)
    poacher_in_view = to_poacher**2 <= r2
    new = (rhino_in_view & ~seen_by[:, :, 0]) | (poacher_in_view & ~seen_by[:, :, 1])
    seen_by[:, :, 0] |= rhino_in_view
    seen_by[:, :, 1] |= poacher_in_view
    detected[:, 0] |= _any_member(rhino_in_view)
    detected[:, 1] |= _any_member(poacher_in_view)
    return _any_member(new)


@dataclass(frozen=True)
class _Runs:
    """Runs of consecutive episodes that compute alike (a rollout's samples of one joint action,
    until an animal is seen): what depends only on what they share is computed at each run's
    first episode and copied to the others, when the runs are few enough to pay for the
    copies."""

    first: np.ndarray | None  # (R,) the runs' first episodes; None: compute everywhere
    index: np.ndarray | None  # (B,) the run of each episode

    @staticmethod
    def of(alike: np.ndarray) -> _Runs:
        """The runs of an (B,) mask: episode i computes as episode i - 1."""
        starts = ~alike
        if 4 * int(np.count_nonzero(starts)) >= 3 * starts.shape[0]:
            return _Runs(None, None)
        return _Runs(np.flatnonzero(starts), np.cumsum(starts) - 1)

    def pick(self, array: np.ndarray) -> np.ndarray:
        """The rows of `array` (B, ...) of the runs' first episodes."""
        return array if self.first is None else array[self.first]

    def spread(self, values: np.ndarray) -> np.ndarray:
        """Per-run `values` back to every episode."""
        return values if self.index is None else values[self.index]


def _any_member(flags: np.ndarray) -> np.ndarray:
    """(B,) bool: any of the (B, N) flags (an `or` per member: numpy's reduction along a
    short axis costs far more)."""
    out = flags[:, 0].copy()
    for member in range(1, flags.shape[1]):
        out |= flags[:, member]
    return out


def _differs(rows: np.ndarray) -> np.ndarray:
    """(B - 1,) bool: episode i + 1's row of `rows` (B, ...) differs from episode i's in its
    bytes (equal bytes, equal values; -0.0 and 0.0 count as different, which only costs work).

    The rows are compared a machine word at a time."""
    n = rows.shape[0]
    raw = np.ascontiguousarray(rows).reshape(n, -1).view(np.uint8)
    size = next(s for s in (8, 4, 2, 1) if raw.shape[1] % s == 0)
    words = raw.view(_WORDS[size])
    unequal = words[1:] != words[:-1]  # (B - 1, words)
    if unequal.shape[1] > 8:
        return np.asarray(unequal.any(axis=1))
    return _any_member(unequal)


def _as_rows(array: np.ndarray) -> np.ndarray:
    """(B,) opaque items, one per episode, holding the bytes of its row of `array` (B, ...):
    comparing them compares whole rows at once."""
    flat = np.ascontiguousarray(array).reshape(array.shape[0], math.prod(array.shape[1:]))
    return flat.view(np.dtype((np.void, flat.shape[1] * flat.itemsize))).reshape(-1)


def _within(team: np.ndarray, r2: float, axis: np.ndarray) -> np.ndarray:
    """(B, n_cells) bool: the cell centre is within the perception radius of a member.

    Computed `BLOCK` episodes at a time with the episodes last (every operation runs along
    them, rather than along a row of cells) in buffers reused from block to block, each block
    turned round once at the end."""
    n, side = team.shape[0], axis.shape[0]
    out = np.empty((n, side * side), dtype=bool)
    size = min(n, BLOCK)
    d2 = np.empty((side, side, size))  # [row, column, episode]
    hit = np.empty((side, side, size), dtype=bool)
    within = np.empty((side, side, size), dtype=bool)
    for start in range(0, n, BLOCK):
        part = team[start : start + BLOCK]
        b = part.shape[0]
        for agent in range(part.shape[1]):
            dx = axis[:, None] - part[:, agent, 0]  # (column, episode)
            dy = axis[:, None] - part[:, agent, 1]  # (row, episode)
            np.add((dy * dy)[:, None, :], (dx * dx)[None, :, :], out=d2[:, :, :b])
            if agent == 0:
                np.less_equal(d2[:, :, :b], r2, out=within[:, :, :b])
            else:
                np.less_equal(d2[:, :, :b], r2, out=hit[:, :, :b])
                within[:, :, :b] |= hit[:, :, :b]
        out[start : start + BLOCK] = within[:, :, :b].reshape(side * side, b).T
    return out


def _targets(
    team: np.ndarray,
    actions: np.ndarray,
    covered: np.ndarray,
    searched: np.ndarray,
    rhino: np.ndarray,
    poacher: np.ndarray,
    geo: Geometry,
    runs: _Runs,
) -> tuple[np.ndarray, np.ndarray]:
    """(B, N) x and y of where each agent heads this tick, for a batch whose regions are
    `searched` (B, 9): exploring, the nearest cell centre of the region nobody has perceived
    (the first in the region's cell order among equals), or its centre once it is completely
    searched; approaching, the animal. The exploring targets are computed once per run of
    episodes with the same team, actions and coverage (`runs`)."""
    go_rhino = actions == GO_RHINO
    go_poacher = actions == GO_POACHER
    ex = ey = np.zeros(actions.shape)
    if not (go_rhino | go_poacher).all():
        ex, ey = _explore_targets(
            runs.pick(team), runs.pick(actions), covered, searched, geo, runs.first
        )
        ex, ey = runs.spread(ex), runs.spread(ey)
    tx = np.where(go_rhino, rhino[:, 0, None], np.where(go_poacher, poacher[:, 0, None], ex))
    ty = np.where(go_rhino, rhino[:, 1, None], np.where(go_poacher, poacher[:, 1, None], ey))
    return tx, ty


def _explore_targets(
    team: np.ndarray,
    actions: np.ndarray,
    covered: np.ndarray,
    searched: np.ndarray,
    geo: Geometry,
    rows: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """`_targets` of the exploring agents, (b, N) x and y (0 for the approaching agents), of
    the episodes `rows` (b,) of the batch whose `covered` and `searched` are given (those of
    `team` and `actions`; all of them when None)."""
    members = actions.shape[1]
    tx, ty = np.zeros(actions.shape), np.zeros(actions.shape)
    exploring = np.flatnonzero((actions != GO_RHINO) & (actions != GO_POACHER))  # of B * N
    k, side = geo.cells_per_region, geo.axis.shape[0]
    codes = actions.reshape(-1)[exploring]
    region = np.where(codes < len(REGIONS), codes, 0)
    episode = exploring // members
    if rows is not None:
        episode = rows[episode]
    col, row = geo.region_origin[region, 0], geo.region_origin[region, 1]
    offsets = np.arange(k)[:, None]
    # agents last: every operation below runs along the agents
    dx = geo.axis[col + offsets] - team[:, :, 0].reshape(-1)[exploring]  # (k, E)
    dy = geo.axis[row + offsets] - team[:, :, 1].reshape(-1)[exploring]
    # [j, i, e]: the region's cell j * k + i (row j, column i), as in region_cells
    d2 = ((dx * dx)[None, :, :] + (dy * dy)[:, None, :]).reshape(k * k, -1)
    seen = np.take(covered, episode * (side * side) + row * side + col + geo.block[:, None])
    np.putmask(d2, seen, np.inf)
    nearest = d2.argmin(axis=0)
    j, i = np.divmod(nearest, k)
    done = np.take(searched, episode * searched.shape[1] + region)
    tx.reshape(-1)[exploring] = np.where(done, geo.region_centres[region, 0], geo.axis[col + i])
    ty.reshape(-1)[exploring] = np.where(done, geo.region_centres[region, 1], geo.axis[row + j])
    return tx, ty


def _distance(points: np.ndarray, to: np.ndarray) -> np.ndarray:
    """Euclidean distance over the last axis (of size 2), computed as sqrt(dx*dx + dy*dy)."""
    dx = points[..., 0] - to[..., 0]
    dy = points[..., 1] - to[..., 1]
    return np.asarray(np.sqrt(dx * dx + dy * dy))


def _step(
    x: np.ndarray, y: np.ndarray, tx: np.ndarray, ty: np.ndarray, speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Positions `speed` further towards the targets (the target itself when nearer)."""
    dx = tx - x
    dy = ty - y
    scale = np.minimum(1.0, speed / np.maximum(np.sqrt(dx * dx + dy * dy), 1e-12))
    return x + dx * scale, y + dy * scale


def tick(
    state: BatchState, config: PoacherConfig, geo: Geometry, active: np.ndarray | None = None
) -> np.ndarray:
    """Advance the running episodes (or those in `active`) by one tick.

    Returns (B,) bool: a decision is due (a region became completely searched, or an agent
    reached the centre of an already searched region it was sent to, or an agent perceived an
    animal for the first time itself). Episodes that ended this tick have their outcome set and no
    decision due. Coverage and sightings are updated in place for every episode, advanced or
    not (as perception always was); `team`, `poacher`, `tick` and `outcome` become new arrays.
    Work that depends only on what consecutive alike episodes share is done once per run of
    them (`_Runs`).
    """
    running = state.outcome == RUNNING
    if active is not None:
        running &= active
    if not running.any():
        return np.zeros(state.size, dtype=bool)
    n = state.size
    team, rhino, poacher = state.team, state.rhino, state.poacher
    covered, actions = state.covered, state.actions
    # Episodes alike: the same team, actions and coverage explore towards the same cells; if
    # nobody approaches an animal (whose position differs) and both run or both wait, the team
    # also moves and perceives alike.
    starts = moves = _Runs(None, None)  # (a small batch is not worth looking for runs)
    if n >= RUNS_FROM:
        alike = np.zeros(n, dtype=bool)  # episode i starts as episode i - 1
        alike[1:] = ~(_differs(team) | _differs(actions) | _differs(covered))
        starts = _Runs.of(alike)
        moves_alike = alike & ~_any_member((actions == GO_RHINO) | (actions == GO_POACHER))
        moves_alike[1:] &= running[1:] == running[:-1]
        moves = _Runs.of(moves_alike)
    before_done = _searched(covered, geo)
    tx, ty = _targets(team, actions, covered, before_done, rhino, poacher, geo, starts)
    x, y = _step(team[:, :, 0], team[:, :, 1], tx, ty, config.team_speed)
    px, py = _step(poacher[:, 0], poacher[:, 1], rhino[:, 0], rhino[:, 1], config.poacher_speed)
    if not running.all():
        x = np.where(running[:, None], x, team[:, :, 0])
        y = np.where(running[:, None], y, team[:, :, 1])
        px = np.where(running, px, poacher[:, 0])
        py = np.where(running, py, poacher[:, 1])
    team = state.team = np.stack([x, y], axis=2)
    poacher = state.poacher = np.stack([px, py], axis=1)
    state.tick = state.tick + running
    to_rhino = _distance(team, rhino[:, None, :])  # (B, N)
    to_poacher = _distance(team, poacher[:, None, :])
    r2 = config.perception_radius**2
    new_seen = _perceive(
        team, to_rhino, to_poacher, covered, state.seen_by, state.detected, r2, geo, moves
    )
    # coverage only grew since `before_done`: a region became searched iff the rows differ
    after_done = _searched(covered, geo)
    newly_done = _as_rows(after_done) != _as_rows(before_done)
    # an agent sent to a region searched before this tick that now stands at its centre
    exploring = actions < len(REGIONS)
    region = np.where(exploring, actions, 0)  # (B, N)
    rows = np.arange(n)[:, None]
    sent_back = np.flatnonzero(exploring & before_done[rows, region])  # of the B * N agents
    completed = newly_done
    if sent_back.size:
        spot = team.reshape(-1, 2)[sent_back]
        centre = geo.region_centres[region.reshape(-1)[sent_back]]
        arrived = sent_back[_distance(spot, centre) < 1e-6] // actions.shape[1]
        completed = newly_done.copy()
        completed[arrived] = True

    cap = config.capture_radius
    secured = _any_member((to_rhino <= cap) & state.responder)
    intercepted = _any_member((to_poacher <= cap) & state.responder)
    poached = _distance(poacher, rhino) <= cap
    outcome = np.where(poached, POACHED, RUNNING)
    outcome = np.where(secured, SECURED, outcome)
    outcome = np.where(intercepted, INTERCEPTED, outcome)
    # Safety net: the Poacher reaches a still Rhino in bounded time; max_ticks guards bugs.
    outcome = np.where((outcome == RUNNING) & (state.tick >= config.max_ticks), POACHED, outcome)
    state.outcome = np.where(running, outcome, state.outcome).astype(np.int8)
    return np.asarray((new_seen | completed) & running & (state.outcome == RUNNING))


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
