"""A tiny third task, the one the "add a task" guide walks through: two robots in a corridor.

Two robots stand on a corridor of CELLS cells and must meet on the marked cell within STEPS
steps; each step each moves left, right or stays. It uses the real harness and the real CLI
(`GAMELLM_TASKS=rendezvous=rendezvous_task:TASK gamellm rendezvous --planner all`), with the
task-neutral planners (random, direct-llm, game-llm), one planner of its own (greedy) and two
flags of its own (`--cells`, `--steps`, from its options model).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
from gymnasium import spaces
from pydantic import Field

from gamellm.design import DecisionPrompt
from gamellm.harness import Column, EpisodeRecord, Task, wilson_interval
from gamellm.harness.spaces import TypedSpace, action_mask
from gamellm.harness.tables import interval, percent
from gamellm.knobs import Knob, Knobs

AGENTS = ("Left", "Right")
MOVES = ("move left", "stay", "move right")


class RendezvousOptions(Knobs):
    """The corridor's length and the step budget (what changes results): each field with a
    `Knob` is a flag of `gamellm rendezvous` and part of the run's fingerprint."""

    cells: Annotated[int, Field(ge=2), Knob("--cells", "corridor length", metavar="N")] = 7
    steps: Annotated[int, Field(ge=1), Knob("--steps", "steps per episode", metavar="N")] = 8


@dataclass(frozen=True)
class Corridor:
    """What both robots see: their cells, the meeting cell and the steps left."""

    positions: tuple[int, int]
    goal: int
    cells: int
    steps_left: int


class RendezvousEnv:
    """PettingZoo parallel API over the corridor."""

    metadata: dict[str, Any] = {"name": "rendezvous_v0"}  # noqa: RUF012

    def __init__(self, options: RendezvousOptions) -> None:
        self.options = options
        self.possible_agents = list(AGENTS)
        self.agents: list[str] = []
        self._obs = TypedSpace(Corridor)
        self._act = spaces.Discrete(len(MOVES))
        self.outcome = "running"

    def observation_space(self, agent: str) -> TypedSpace:
        return self._obs

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._act

    @property
    def unwrapped(self) -> RendezvousEnv:
        return self

    def reset(self, seed: int | None = None, options: Any = None) -> tuple[dict, dict]:
        rng = np.random.default_rng(seed)
        cells = self.options.cells
        self.positions = [int(rng.integers(cells)), int(rng.integers(cells))]
        self.goal = int(rng.integers(cells))
        self.steps_left = self.options.steps
        self.outcome = "running"
        self.agents = list(AGENTS)
        return self._observe(), self._infos()

    def state(self) -> Corridor:
        return self._corridor()

    def step(self, actions: dict[str, str | int]) -> tuple[dict, dict, dict, dict, dict]:
        for k, agent in enumerate(AGENTS):
            action = actions[agent]
            move = MOVES[int(action)] if isinstance(action, int | np.integer) else action
            if move not in MOVES:
                raise ValueError(f"{agent}: {action!r} is not legal")
            delta = MOVES.index(move) - 1
            self.positions[k] = min(max(self.positions[k] + delta, 0), self.options.cells - 1)
        self.steps_left -= 1
        met = self.positions[0] == self.positions[1] == self.goal
        if met:
            self.outcome = "met"
        elif self.steps_left == 0:
            self.outcome = "apart"
        acting, done = list(self.agents), self.outcome != "running"
        obs, infos = self._observe(acting), self._infos(acting)
        if done:
            self.agents = []
        reward = 1.0 if met else 0.0
        return (
            obs,
            dict.fromkeys(acting, reward),
            dict.fromkeys(acting, met),
            dict.fromkeys(acting, done and not met),
            infos,
        )

    def _corridor(self) -> Corridor:
        return Corridor(
            (self.positions[0], self.positions[1]), self.goal, self.options.cells, self.steps_left
        )

    def _observe(self, agents: list[str] | None = None) -> dict[str, Corridor]:
        return dict.fromkeys(self.agents if agents is None else agents, self._corridor())

    def _infos(self, agents: list[str] | None = None) -> dict[str, dict[str, Any]]:
        mask = action_mask(len(MOVES), [0, 1, 2])
        return {
            a: {"legal_actions": list(MOVES), "action_mask": mask}
            for a in (self.agents if agents is None else agents)
        }


class GreedyPlanner:
    """Each robot steps towards the meeting cell."""

    name = "greedy"

    def reset(self, seed: int) -> None:
        """Deterministic."""

    def act(self, observation: Corridor, legal_actions: Any) -> dict[str, str]:
        out = {}
        for agent, pos in zip(AGENTS, observation.positions, strict=True):
            out[agent] = MOVES[1 + int(np.sign(observation.goal - pos))]
        return out


class RendezvousTask(Task):
    """Two robots meet on a marked cell; success = they meet before the steps run out."""

    name = "rendezvous"
    title = "Rendezvous"
    help = "two robots meet on a corridor (the tiny example task)"
    planners = ("random", "greedy", "direct-llm", "game-llm")
    summary_order = ("planner", "episodes", "met", "success_rate", "ci95", "errors", "llm")
    default_episodes = 20

    def default_options(self) -> RendezvousOptions:
        return RendezvousOptions()

    def make_env(self, options, episode, seed, planner=""):  # type: ignore[no-untyped-def]
        return RendezvousEnv(options)

    def prompt(self, observation: Corridor, legal_actions: Any) -> DecisionPrompt:
        a, b = observation.positions
        scene = (
            f"A corridor of {observation.cells} cells (0 is the left end). Left stands on "
            f"cell {a}, Right on cell {b}; the meeting cell is {observation.goal}; "
            f"{observation.steps_left} steps remain."
        )
        return DecisionPrompt(
            scene,
            "Both robots stand on the meeting cell at the same time.",
            {agent: list(legal_actions[agent]) for agent in AGENTS},
        )

    def make_planner(self, name, options, client, design):  # type: ignore[no-untyped-def]
        return GreedyPlanner() if name == "greedy" else None

    def episode_figures(self, env: RendezvousEnv) -> dict[str, Any]:
        return {"steps": env.options.steps - env.steps_left, "goal": env.goal}

    def summarise(
        self, planner: str, records: Sequence[EpisodeRecord], reference: Any = None
    ) -> dict[str, Any]:
        met = sum(r.outcome == "met" for r in records)
        return {
            "met": met,
            "success_rate": met / len(records),
            "ci95": list(wilson_interval(met, len(records))),
        }

    def table_columns(self) -> list[Column]:
        return [
            Column("PLANNER", "planner", left=True),
            Column("MET", "met"),
            Column("SUCCESS", "success_rate", percent),
            Column("95% CI", "ci95", interval),
            Column("ERRORS", "errors"),
        ]


TASK = RendezvousTask()
