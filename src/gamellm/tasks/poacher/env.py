"""One Stop-the-Poacher episode behind the PettingZoo parallel API.

`PoacherEnv.reset(seed=...)` and `step({agent: action})` return PettingZoo's tuples; actions are
labels ("explore NE", "go to Rhino") or their indices in `config.ACTION_LABELS`; each agent's
`infos` carry `legal_actions` (labels, in the order prompts letter them) and `action_mask`.
Every agent shares one observation: a `PoacherObservation`, which holds what the team has
perceived and nothing else — an animal's position appears only once it has been seen
(`perception.describe` turns it into the text the LLM planners read). `state()` gives the same
type with everything filled in. `PoacherEnv(full_information=True)` is the episode of an
omniscient team, which perceives both animals from the first tick (the `oracle` reference).
`PoacherEnv(team=("responder", "responder", "drone"))` is a team of other members (2 to 4,
`config.parse_team`); its agents are named by `config.team_names`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import numpy as np
from gymnasium import spaces

from gamellm.harness.spaces import SharedSpaces, TypedSpace, action_mask
from gamellm.tasks.poacher.config import (
    ACTION_CODE,
    ACTION_LABELS,
    DEFAULT_TEAM,
    N_ACTIONS,
    OUTCOME_NAMES,
    POACHER,
    REGIONS,
    RHINO,
    RUNNING,
    SUCCESS_OUTCOMES,
    PoacherConfig,
    parse_team,
    team_names,
)
from gamellm.tasks.poacher.dynamics import (
    BatchState,
    geometry,
    initial_state,
    legal_mask,
    ordered_labels,
    region_done,
    spawn,
    tick,
)
from gamellm.tasks.poacher.observation import PoacherObservation


def _consistent_with(members: int) -> Any:
    def consistent(obs: PoacherObservation) -> bool:
        return obs.team.shape == (members, 2) and obs.team_track.shape[1:] == (members, 2)

    return consistent


class PoacherEnv(SharedSpaces):
    """Stop-the-Poacher with PettingZoo's parallel API (see the module docstring)."""

    metadata: ClassVar[dict[str, Any]] = {"name": "stop_the_poacher_v1", "render_modes": []}

    def __init__(
        self,
        config: PoacherConfig | None = None,
        full_information: bool = False,
        team: tuple[str, ...] = DEFAULT_TEAM,
    ) -> None:
        self.config = config or PoacherConfig()
        self.full_information = full_information
        self.geo = geometry(self.config)
        self.roles = parse_team(",".join(team))
        self.responders = np.array([r == "responder" for r in self.roles])
        self.possible_agents: list[str] = list(team_names(self.roles))
        self.agents: list[str] = []
        self._obs_space = TypedSpace(PoacherObservation, _consistent_with(len(self.roles)))
        self._action_space = spaces.Discrete(N_ACTIONS)
        self.sim: BatchState | None = None
        self.seed: int | None = None
        self.max_cycles: int | None = None

    # --- PettingZoo API (spaces from SharedSpaces) ---------------------------------------

    def reset(
        self, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, PoacherObservation], dict[str, dict[str, Any]]]:
        """Start an episode; the animals spawn from `seed` unless `options` places them
        (`{"rhino": (x, y), "poacher": (x, y)}`, for hand-built situations)."""
        if seed is None:
            seed = int(np.random.default_rng().integers(2**31))
        self.seed = seed
        rng = np.random.default_rng(seed)
        spawned_rhino, spawned_poacher = spawn(self.config, rng)
        where = options or {}
        rhino = where.get("rhino")
        poacher = where.get("poacher")
        rhino_xy = spawned_rhino if rhino is None else np.asarray(rhino, float).reshape(1, 2)
        poacher_xy = (
            spawned_poacher if poacher is None else np.asarray(poacher, float).reshape(1, 2)
        )
        self.sim = initial_state(self.config, self.geo, rhino_xy, poacher_xy, self.responders)
        if self.full_information:  # an omniscient team: both animals known from the start
            self.sim.detected[:] = True
        self.track: list[np.ndarray] = [self.sim.team[0].copy()]
        self.poacher_track: list[np.ndarray] = [self.sim.poacher[0].copy()]
        self.history: list[dict[str, Any]] = []
        self.seen_tick: list[int | None] = [
            0 if self.sim.detected[0, i] else None for i in (RHINO, POACHER)
        ]
        self.agents = [] if self.done else list(self.possible_agents)
        return self._observations(), self._infos()

    def step(
        self, actions: Mapping[str, str | int]
    ) -> tuple[
        dict[str, PoacherObservation],
        dict[str, float],
        dict[str, bool],
        dict[str, bool],
        dict[str, dict[str, Any]],
    ]:
        """Apply one action per agent and simulate until the next decision or the end."""
        sim = self._require()
        if not self.agents:
            raise RuntimeError("the episode is over; call reset()")
        legal = self.legal_actions()
        codes = []
        labels = {}
        for agent in self.possible_agents:
            action = actions.get(agent)
            label = ACTION_LABELS[int(action)] if isinstance(action, int | np.integer) else action
            if label not in legal[agent]:
                raise ValueError(f"{agent}: {action!r} is not legal now ({legal[agent]})")
            codes.append(ACTION_CODE[str(label)])
            labels[agent] = str(label)
        sim.actions[0] = codes
        self.history.append({"tick": self.tick_count, "actions": labels})
        due = False
        while not due and not self.done:
            due = bool(tick(sim, self.config, self.geo)[0])
            self.track.append(sim.team[0].copy())
            self.poacher_track.append(sim.poacher[0].copy())
            for i in (RHINO, POACHER):
                if self.seen_tick[i] is None and sim.detected[0, i]:
                    self.seen_tick[i] = self.tick_count
        acting = list(self.agents)
        done = self.done
        reward = 1.0 if done and self.outcome in SUCCESS_OUTCOMES else 0.0
        observations, infos = self._observations(acting), self._infos(acting)
        if done:
            self.agents = []
        return (
            observations,
            dict.fromkeys(acting, reward),
            dict.fromkeys(acting, done),
            dict.fromkeys(acting, False),
            infos,
        )

    def state(self) -> PoacherObservation:
        """The team's view with full information (both animals' positions), for references."""
        obs = self.observe()
        sim = self._require()
        return PoacherObservation(
            **{
                **obs.__dict__,
                "rhino": sim.rhino[0].copy(),
                "poacher": sim.poacher[0].copy(),
                "rhino_seen_tick": obs.rhino_seen_tick if obs.rhino is not None else 0,
                "poacher_seen_tick": obs.poacher_seen_tick if obs.poacher is not None else 0,
                "full_information": True,
            }
        )

    def close(self) -> None:
        """Nothing to release."""

    def render(self) -> None:
        """No rendering (see `tasks.poacher.plots` for figures)."""

    # --- episode facts -------------------------------------------------------------------

    @property
    def done(self) -> bool:
        return self._require().outcome[0] != RUNNING

    @property
    def outcome(self) -> str:
        return OUTCOME_NAMES[int(self._require().outcome[0])]

    @property
    def tick_count(self) -> int:
        return int(self._require().tick[0])

    def legal_actions(self) -> dict[str, list[str]]:
        """Each agent's legal action labels (every agent shares one action space).

        Order: approaching a perceived animal first, then regions not yet completely searched,
        then searched ones (the order prompts letter them in).
        """
        sim = self._require()
        mask = legal_mask(sim, self.geo)[0]
        labels = ordered_labels(mask, region_done(sim, self.geo)[0])
        return {agent: list(labels) for agent in self.possible_agents}

    def observe(self) -> PoacherObservation:
        """The team's knowledge now."""
        s = self._require()
        done = region_done(s, self.geo)[0]
        return PoacherObservation(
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
            perceived_by=s.seen_by[0].copy(),
        )

    def trajectories(self) -> dict[str, np.ndarray]:
        """Positions per tick of every moving agent, plus the Rhino (for plots)."""
        track = np.asarray(self.track)
        return {
            **{agent: track[:, i, :] for i, agent in enumerate(self.possible_agents)},
            "Poacher": np.asarray(self.poacher_track),
            "Rhino": self._require().rhino[0].copy(),
        }

    # --- helpers -------------------------------------------------------------------------

    def _require(self) -> BatchState:
        if self.sim is None:
            raise RuntimeError("PoacherEnv.reset(seed=...) must be called first")
        return self.sim

    def _observations(self, agents: list[str] | None = None) -> dict[str, PoacherObservation]:
        obs = self.observe()
        return dict.fromkeys(self.agents if agents is None else agents, obs)

    def _infos(self, agents: list[str] | None = None) -> dict[str, dict[str, Any]]:
        agents = self.agents if agents is None else agents
        if not agents or self.done:
            return {
                agent: {"legal_actions": [], "action_mask": action_mask(N_ACTIONS, [])}
                for agent in agents
            }
        legal = self.legal_actions()
        return {
            agent: {
                "legal_actions": legal[agent],
                "action_mask": action_mask(N_ACTIONS, [ACTION_CODE[a] for a in legal[agent]]),
            }
            for agent in agents
        }
