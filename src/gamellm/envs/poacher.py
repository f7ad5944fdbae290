"""Stop-the-Poacher (paper §4.2.1): a Responder and a Drone protect a Rhino from a Poacher.

The park is a square split into a 3×3 grid of regions named by direction from the centre
(C, N, NE, E, SE, S, SW, W, NW). Responder and Drone start at the centre, move at the same speed
(faster than the Poacher) and share what either perceives within `perception_radius`. The Rhino
stands still; the Poacher knows where it is and walks straight to it. Each region is divided into
square coverage cells; "explore R" sweeps R by going to the nearest cell of R whose centre nobody
has perceived yet, until every cell centre of R has been perceived ("completely searched"). Once
perceived, an animal stays tracked (the team shares positions), and "go to Rhino" / "go to
Poacher" become available. A new decision comes when a region becomes completely searched or a
new agent is perceived. Outcomes: intercepted (Responder reaches the Poacher), secured (Responder
reaches the Rhino first), poached (Poacher reaches the Rhino first).

The dynamics are written once, over a batch of independent episodes (numpy arrays with a leading
batch axis): `PoacherEnv` runs a batch of one, and the rollout planner runs thousands of
hypothetical continuations with the very same code.
"""

from __future__ import annotations

import functools
import importlib.resources
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gamellm.envs.perception import render_template
from gamellm.errors import InputError

AGENTS: tuple[str, str] = ("Responder", "Drone")
REGIONS: tuple[str, ...] = ("C", "N", "NE", "E", "SE", "S", "SW", "W", "NW")
# (column west->east, row south->north) of each region in the 3×3 grid.
REGION_GRID: dict[str, tuple[int, int]] = {
    "C": (1, 1),
    "N": (1, 2),
    "NE": (2, 2),
    "E": (2, 1),
    "SE": (2, 0),
    "S": (1, 0),
    "SW": (0, 0),
    "W": (0, 1),
    "NW": (0, 2),
}
GO_RHINO = len(REGIONS)  # action code 9
GO_POACHER = len(REGIONS) + 1  # action code 10
N_ACTIONS = len(REGIONS) + 2
ACTION_LABELS: tuple[str, ...] = (
    *(f"explore {r}" for r in REGIONS),
    "go to Rhino",
    "go to Poacher",
)
ACTION_CODE: dict[str, int] = {label: i for i, label in enumerate(ACTION_LABELS)}

RUNNING, POACHED, INTERCEPTED, SECURED = 0, 1, 2, 3
OUTCOME_NAMES: dict[int, str] = {
    RUNNING: "running",
    POACHED: "poached",
    INTERCEPTED: "intercepted",
    SECURED: "secured",
}
RHINO, POACHER = 0, 1  # index into `detected`


@dataclass(frozen=True)
class PoacherConfig:
    """Map, speeds and perception; the defaults are the calibrated values (see the README).

    Lengths are metres, speeds metres per tick (one tick is one second).
    """

    map_size: float = 300.0
    cells_per_region: int = 4
    team_speed: float = 4.0
    poacher_speed: float = 2.4
    perception_radius: float = 85.0
    capture_radius: float = 2.5
    max_ticks: int = 2000

    def __post_init__(self) -> None:
        checks = {
            "map_size": self.map_size > 0,
            "cells_per_region": self.cells_per_region >= 1,
            "team_speed": self.team_speed > 0,
            "poacher_speed": 0 < self.poacher_speed < self.team_speed,
            "perception_radius": self.perception_radius > 0,
            # Capture is checked after both moved: the radius must exceed the Poacher's step.
            "capture_radius": self.poacher_speed < self.capture_radius < self.perception_radius,
            "max_ticks": self.max_ticks > 0,
        }
        for name, ok in checks.items():
            if not ok:
                raise InputError(f"PoacherConfig.{name}={getattr(self, name)!r} is out of range")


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
    """B independent episodes; agent axis is (Responder, Drone)."""

    team: np.ndarray  # (B, 2, 2) positions
    rhino: np.ndarray  # (B, 2)
    poacher: np.ndarray  # (B, 2)
    covered: np.ndarray  # (B, n_cells) bool: cell centre perceived by the team
    detected: np.ndarray  # (B, 2) bool: (rhino, poacher) perceived
    outcome: np.ndarray  # (B,) int8
    tick: np.ndarray  # (B,) int64
    actions: np.ndarray  # (B, 2) int64 current action codes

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
    config: PoacherConfig, geo: Geometry, rhino: np.ndarray, poacher: np.ndarray
) -> BatchState:
    """Team at the centre, animals where given; the team perceives once before deciding."""
    n = rhino.shape[0]
    centre = config.map_size / 2
    state = BatchState(
        team=np.full((n, 2, 2), centre, dtype=np.float64),
        rhino=np.asarray(rhino, dtype=np.float64).copy(),
        poacher=np.asarray(poacher, dtype=np.float64).copy(),
        covered=np.zeros((n, geo.centres.shape[0]), dtype=bool),
        detected=np.zeros((n, 2), dtype=bool),
        outcome=np.zeros(n, dtype=np.int8),
        tick=np.zeros(n, dtype=np.int64),
        actions=np.zeros((n, 2), dtype=np.int64),
    )
    perceive(state, config, geo)
    cap = config.capture_radius
    state.outcome[_norm(state.team[:, 0] - state.rhino) <= cap] = SECURED
    state.outcome[_norm(state.team[:, 0] - state.poacher) <= cap] = INTERCEPTED
    return state


def ordered_labels(legal_row: np.ndarray, searched_row: np.ndarray) -> list[str]:
    """Legal action labels of one episode: approaching a perceived animal first, then regions
    not yet completely searched, then searched ones (prompts letter options in this order)."""
    order = [GO_RHINO, GO_POACHER]
    order += [i for i in range(len(REGIONS)) if not searched_row[i]]
    order += [i for i in range(len(REGIONS)) if searched_row[i]]
    return [ACTION_LABELS[i] for i in order if legal_row[i]]


def region_done(state: BatchState, geo: Geometry) -> np.ndarray:
    """(B, 9) bool: region completely searched."""
    return state.covered[:, geo.region_cells].all(axis=2)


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
    """Update coverage and detections; returns (B,) bool: a new animal was perceived."""
    r2 = config.perception_radius**2
    dx = geo.axis[None, None, :] - state.team[:, :, 0, None]  # (B, agent, column)
    dy = geo.axis[None, None, :] - state.team[:, :, 1, None]  # (B, agent, row)
    within = (dy[:, :, :, None] ** 2 + dx[:, :, None, :] ** 2 <= r2).any(axis=1)
    state.covered |= within.reshape(state.size, -1)
    seen = np.stack(
        [
            (_norm(state.team - state.rhino[:, None, :]) ** 2 <= r2).any(axis=1),
            (_norm(state.team - state.poacher[:, None, :]) ** 2 <= r2).any(axis=1),
        ],
        axis=1,
    )
    new = seen & ~state.detected
    state.detected |= seen
    return new.any(axis=1)


def _targets(state: BatchState, geo: Geometry) -> np.ndarray:
    """(B, 2, 2) where each agent heads this tick."""
    acts = state.actions
    regions = np.where(acts < len(REGIONS), acts, 0)
    cells = geo.region_cells[regions]  # (B, 2, K)
    covered = state.covered[np.arange(state.size)[:, None, None], cells]
    centres = geo.centres[cells]  # (B, 2, K, 2)
    dx = centres[..., 0] - state.team[:, :, None, 0]
    dy = centres[..., 1] - state.team[:, :, None, 1]
    d2 = np.where(covered, np.inf, dx * dx + dy * dy)
    nearest = d2.argmin(axis=2)
    b, a = np.indices(nearest.shape)
    target = centres[b, a, nearest]
    searched = covered.all(axis=2)  # exploring a searched region: go to its centre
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
    reached the centre of an already searched region it was sent to, or a new animal was
    perceived). Episodes that ended this tick have their outcome set and no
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
    region = np.where(exploring, acts, 0)  # (B, 2)
    rows = np.arange(state.size)[:, None]
    at_centre = _norm(state.team - geo.region_centres[region]) < 1e-6
    revisited = exploring & before_done[rows, region] & at_centre
    completed = (newly_done.any(axis=1) | revisited.any(axis=1)) & running

    cap = config.capture_radius
    responder = state.team[:, 0, :]
    intercepted = _norm(responder - state.poacher) <= cap
    secured = _norm(responder - state.rhino) <= cap
    poached = _norm(state.poacher - state.rhino) <= cap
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


# --------------------------------------------------------------------------- single episode API


@dataclass(frozen=True)
class PoacherObservation:
    """What the team knows at a decision: nothing here reveals an unperceived animal."""

    tick: int
    config: PoacherConfig
    team: np.ndarray  # (2, 2)
    covered: np.ndarray  # (n_cells,) bool
    searched: tuple[str, ...]  # completely searched regions
    rhino: np.ndarray | None  # known position or None
    poacher: np.ndarray | None
    rhino_seen_tick: int | None
    poacher_seen_tick: int | None
    team_track: np.ndarray  # (tick + 1, 2, 2) team positions since the start
    history: tuple[dict[str, Any], ...]  # past decisions: {"tick", "actions": {agent: label}}

    @functools.cached_property
    def text(self) -> str:
        """The perception module's description of all the above (rendered on first use)."""
        return describe(self)


@dataclass
class PoacherEnv:
    """One episode of Stop-the-Poacher with a PettingZoo-parallel-like interface."""

    config: PoacherConfig = field(default_factory=PoacherConfig)
    possible_agents: tuple[str, str] = AGENTS

    def __post_init__(self) -> None:
        self.geo = Geometry.of(self.config)
        self.state: BatchState | None = None
        self.seed: int | None = None

    # -- lifecycle
    def reset(self, seed: int, rhino: Any = None, poacher: Any = None) -> PoacherObservation:
        """Start an episode; positions come from `seed` unless given (hand-built tests)."""
        self.seed = seed
        rng = np.random.default_rng(seed)
        spawned_rhino, spawned_poacher = spawn(self.config, rng)
        rhino_xy = spawned_rhino if rhino is None else np.asarray(rhino, float).reshape(1, 2)
        poacher_xy = (
            spawned_poacher if poacher is None else np.asarray(poacher, float).reshape(1, 2)
        )
        self.state = initial_state(self.config, self.geo, rhino_xy, poacher_xy)
        self.track: list[np.ndarray] = [self.state.team[0].copy()]
        self.poacher_track: list[np.ndarray] = [self.state.poacher[0].copy()]
        self.history: list[dict[str, Any]] = []
        self.seen_tick: list[int | None] = [
            0 if self.state.detected[0, i] else None for i in (RHINO, POACHER)
        ]
        return self.observe()

    @property
    def done(self) -> bool:
        return self._require().outcome[0] != RUNNING

    @property
    def outcome(self) -> str:
        return OUTCOME_NAMES[int(self._require().outcome[0])]

    @property
    def tick_count(self) -> int:
        return int(self._require().tick[0])

    def _require(self) -> BatchState:
        if self.state is None:
            raise RuntimeError("PoacherEnv.reset(seed) must be called first")
        return self.state

    # -- decisions
    def legal_actions(self) -> dict[str, list[str]]:
        """Each agent's legal action labels (both agents share one action space).

        Order: approaching a perceived animal first, then regions not yet completely searched,
        then searched ones (prompts letter the options in this order).
        """
        state = self._require()
        mask = legal_mask(state, self.geo)[0]
        labels = ordered_labels(mask, region_done(state, self.geo)[0])
        return {agent: list(labels) for agent in AGENTS}

    def step(self, joint_action: Mapping[str, str]) -> PoacherObservation:
        """Apply one action per agent and simulate until the next decision or the end."""
        state = self._require()
        if self.done:
            raise RuntimeError("episode is over")
        legal = self.legal_actions()
        codes = []
        for agent in AGENTS:
            label = joint_action.get(agent)
            if label not in legal[agent]:
                raise ValueError(f"{agent}: {label!r} is not legal now ({legal[agent]})")
            codes.append(ACTION_CODE[label])
        state.actions[0] = codes
        self.history.append({"tick": self.tick_count, "actions": dict(joint_action)})
        due = False
        while not due and not self.done:
            due = bool(tick(state, self.config, self.geo)[0])
            self.track.append(state.team[0].copy())
            self.poacher_track.append(state.poacher[0].copy())
            for i in (RHINO, POACHER):
                if self.seen_tick[i] is None and state.detected[0, i]:
                    self.seen_tick[i] = self.tick_count
        return self.observe()

    def observe(self) -> PoacherObservation:
        """The team's knowledge now, with its text description."""
        s = self._require()
        done = region_done(s, self.geo)[0]
        obs = PoacherObservation(
            tick=self.tick_count,
            config=self.config,
            team=s.team[0].copy(),
            covered=s.covered[0].copy(),
            searched=tuple(REGIONS[i] for i in range(len(REGIONS)) if done[i]),
            rhino=s.rhino[0].copy() if s.detected[0, RHINO] else None,
            poacher=s.poacher[0].copy() if s.detected[0, POACHER] else None,
            rhino_seen_tick=self.seen_tick[RHINO],
            poacher_seen_tick=self.seen_tick[POACHER],
            team_track=np.asarray(self.track),
            history=tuple(self.history),
        )
        return obs

    def trajectories(self) -> dict[str, np.ndarray]:
        """Positions per tick of every moving agent, plus the Rhino (for plots)."""
        track = np.asarray(self.track)
        return {
            "Responder": track[:, 0, :],
            "Drone": track[:, 1, :],
            "Poacher": np.asarray(self.poacher_track),
            "Rhino": self._require().rhino[0].copy(),
        }


# --------------------------------------------------------------------------- perception module


def _xy(point: np.ndarray) -> str:
    return f"({point[0]:.0f}, {point[1]:.0f}) m"


def _animal_line(
    name: str, pos: np.ndarray | None, seen: int | None, obs: PoacherObservation
) -> str:
    if pos is None:
        return f"{name}: not perceived yet."
    dists = ", ".join(
        f"{np.linalg.norm(pos - obs.team[i]):.0f} m from the {agent}"
        for i, agent in enumerate(AGENTS)
    )
    return (
        f"{name}: perceived at tick {seen}, now at {_xy(pos)} in region "
        f"{region_name_at(pos, obs.config)}; {dists}."
    )


def describe(obs: PoacherObservation) -> str:
    """Perception module: the team's knowledge and history as text, from poacher_scene.txt."""
    cfg = obs.config
    searched = set(obs.searched)
    history = obs.history[-6:]
    past = "; ".join(
        f"tick {h['tick']}: " + ", ".join(f"{a} {h['actions'][a]}" for a in AGENTS) for h in history
    )
    last = history[-1]["actions"] if history else {}
    fields = {
        "tick": obs.tick,
        "map_size": f"{cfg.map_size:.0f}",
        "region_size": f"{cfg.map_size / 3:.0f}",
        "team_speed": f"{cfg.team_speed:g}",
        "poacher_speed": f"{cfg.poacher_speed:g}",
        "perception_radius": f"{cfg.perception_radius:g}",
        "searched": ", ".join(r for r in REGIONS if r in searched) or "none",
        "unsearched": ", ".join(r for r in REGIONS if r not in searched) or "none",
        "rhino": _animal_line("Rhino", obs.rhino, obs.rhino_seen_tick, obs),
        "poacher": _animal_line("Poacher", obs.poacher, obs.poacher_seen_tick, obs),
        "past_decisions": past or "none yet",
    }
    for i, agent in enumerate(AGENTS):
        key = agent.lower()
        fields[f"{key}_position"] = _xy(obs.team[i])
        fields[f"{key}_region"] = region_name_at(obs.team[i], cfg)
        fields[f"{key}_last"] = last.get(agent, "none")
    return render_template(template_text("poacher_scene.txt"), fields)


def objective_text() -> str:
    """The team's goal, as the planners' prompts state it."""
    return template_text("poacher_objective.txt").strip()


@functools.lru_cache(maxsize=16)
def template_text(name: str) -> str:
    """Read a perception template shipped in gamellm/envs/templates/."""
    return (importlib.resources.files("gamellm.envs") / "templates" / name).read_text("utf-8")
