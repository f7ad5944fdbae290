"""One household-transport episode behind the PettingZoo parallel API.

`TransportEnv(layout, n_agents).reset(seed=...)` and `step({agent: action})` return PettingZoo's
tuples. Actions are option labels (`"go to <Kitchen> (3000)"`) or indices into a fixed catalogue:
one `go to` per room, `explore current room`, one `go grasp` per object slot (a fixed number, so
the catalogue's size does not tell how many objects the house holds), `put`, `transport`,
`continue`. Each agent's `infos` carry `legal_actions` (labels) and `action_mask`. Both agents
share one observation, a `TransportObservation` (what the team has perceived; see
`observation.py`); `state()` returns a copy of the whole simulator, for reference planners only.
`TransportEnv(..., full_information=True)` is the episode of an omniscient team: every object is
known from the start (the `oracle` reference). The seed of `reset` fixes what looks around see.
Rewards are the targets delivered by the step, for every agent; the episode terminates when all
targets are delivered and is truncated when the frame budget is spent.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from gamellm.harness.spaces import SharedSpaces, TypedSpace, action_mask
from gamellm.tasks.transport.frames import DEFAULT_FRAMES, FramesModel
from gamellm.tasks.transport.layouts import Layout
from gamellm.tasks.transport.observation import (
    PublicHouse,
    TransportObservation,
    observe,
    public_house,
)
from gamellm.tasks.transport.view import DEFAULT_VIEW, ViewModel
from gamellm.tasks.transport.world import Action, TransportWorld

CONTAINER_SLOTS = 8  # object slots beyond the targets in the action catalogue


def _consistent(obs: TransportObservation) -> bool:
    return len(obs.explored) == len(obs.house.rooms) and obs.delivered <= obs.house.n_targets


class TransportEnv(SharedSpaces):
    """Household transport with PettingZoo's parallel API (see the module docstring)."""

    metadata: ClassVar[dict[str, Any]] = {"name": "household_transport_v1", "render_modes": []}

    def __init__(
        self,
        layout: Layout,
        n_agents: int = 2,
        frames: FramesModel = DEFAULT_FRAMES,
        view: ViewModel = DEFAULT_VIEW,
        full_information: bool = False,
    ) -> None:
        self.world = TransportWorld(layout, n_agents, frames, view, full_information)
        self.layout = layout
        self.possible_agents: list[str] = list(self.world.possible_agents)
        self.agents: list[str] = []
        self.house: PublicHouse = public_house(self.world)
        n_rooms = len(layout.rooms)
        slots = max(len(self.world.items), self.world.n_targets + CONTAINER_SLOTS)
        self._grasp0 = n_rooms + 1
        self._put = self._grasp0 + slots
        self._n_actions = self._put + 3  # put, transport, continue
        self._obs_space = TypedSpace(TransportObservation, _consistent)
        self._action_space = spaces.Discrete(self._n_actions)
        self.decisions: list[dict[str, Any]] = []
        self.max_cycles: int | None = None

    # --- PettingZoo API (spaces from SharedSpaces) ---------------------------------------

    def reset(
        self, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, TransportObservation], dict[str, dict[str, Any]]]:
        """Back to the episode start (the house is fixed by the layout; `seed` fixes what each look
        around sees, so an episode is deterministic under its seed)."""
        self.world.reset(seed)
        self.decisions = []
        self.agents = list(self.possible_agents)
        return self._observations(), self._infos()

    def step(
        self, actions: Mapping[str, str | int]
    ) -> tuple[
        dict[str, TransportObservation],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Apply one action per agent (busy agents: `continue`) and run to the next decision."""
        if not self.agents:
            raise RuntimeError("the episode is over; call reset()")
        missing = [a for a in self.possible_agents if a not in actions]
        if missing:
            raise ValueError(f"no action for {', '.join(missing)}")
        internal = [self._internal(k, actions[name]) for k, name in enumerate(self.possible_agents)]
        self.decisions.append(
            {
                "frame": self.world.frame,
                "joint": {
                    n: self.world.label(a)
                    for n, a in zip(self.possible_agents, internal, strict=True)
                },
            }
        )
        before = self.world.delivered
        self.world.step_actions(internal)
        gained = float(self.world.delivered - before)
        acting = list(self.agents)
        world = self.world
        terminated = world.delivered >= world.n_targets
        truncated = not terminated and world.frame >= world.frames_model.max_frames
        observations, infos = self._observations(acting), self._infos(acting)
        if terminated or truncated:
            self.agents = []
        return (
            observations,
            dict.fromkeys(acting, gained),
            dict.fromkeys(acting, terminated),
            dict.fromkeys(acting, truncated),
            infos,
        )

    def state(self) -> TransportWorld:
        """A copy of the whole simulator, unseen objects included (reference planners only)."""
        return self.world.clone()

    def close(self) -> None:
        """Nothing to release."""

    def render(self) -> None:
        """No rendering (see `tasks.transport.plots` for figures)."""

    # --- episode facts -------------------------------------------------------------------

    @property
    def done(self) -> bool:
        return self.world.done

    @property
    def outcome(self) -> str:
        """ "done" once the episode has ended (every target delivered or the frames spent)."""
        return "done" if self.world.done else "running"

    def observe(self) -> TransportObservation:
        """The team's knowledge now."""
        return observe(self.world, self.house)

    def legal_actions(self) -> dict[str, list[str]]:
        """Every agent's legal options as labels."""
        return self.world.legal_actions()

    def action_index(self, agent: int, action: Action) -> int:
        """The catalogue index of an internal action of agent `agent`."""
        kind, x, _ = action
        if kind == "goto":
            return x
        if kind == "explore":
            return len(self.layout.rooms)
        if kind == "grasp":
            return self._grasp0 + x
        if kind == "put":
            return self._put
        if kind == "transport":
            return self._put + 1
        return self._put + 2

    # --- helpers -------------------------------------------------------------------------

    def _internal(self, k: int, action: str | int) -> Action:
        if isinstance(action, int | np.integer):
            for act in self.world.legal(k):
                if self.action_index(k, act) == int(action):
                    return act
            raise ValueError(f"{self.possible_agents[k]}: action {action} is not legal now")
        return self.world.parse(k, str(action))

    def _observations(self, agents: list[str] | None = None) -> dict[str, TransportObservation]:
        obs = self.observe()
        return dict.fromkeys(self.agents if agents is None else agents, obs)

    def _infos(self, agents: list[str] | None = None) -> dict[str, dict[str, Any]]:
        agents = self.agents if agents is None else agents
        out: dict[str, dict[str, Any]] = {}
        for k, name in enumerate(self.possible_agents):
            if name not in agents:
                continue
            legal = [] if self.world.done else self.world.legal(k)
            out[name] = {
                "legal_actions": [self.world.label(a) for a in legal],
                "action_mask": action_mask(
                    self._n_actions, [self.action_index(k, a) for a in legal]
                ),
            }
        return out
