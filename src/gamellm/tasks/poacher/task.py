"""Stop-the-Poacher as a task of the one harness (paper §4.2, Table 1): `gamellm poacher`."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from gamellm.design import DecisionPrompt
from gamellm.harness.records import EpisodeJob, EpisodeRecord
from gamellm.harness.statistics import count_outcomes, wilson_interval
from gamellm.harness.tables import Column, interval, percent
from gamellm.harness.task import Task
from gamellm.planners import DesignOptions, LegalActions, Planner
from gamellm.planners.reference import ReferenceTable
from gamellm.tasks.poacher.batch import BATCH_PLANNERS, run_episodes
from gamellm.tasks.poacher.config import SUCCESS_OUTCOMES, responder_mask
from gamellm.tasks.poacher.env import PoacherEnv
from gamellm.tasks.poacher.heuristic import HeuristicPlanner
from gamellm.tasks.poacher.observation import PoacherObservation
from gamellm.tasks.poacher.options import PoacherOptions
from gamellm.tasks.poacher.perception import describe, objective_text
from gamellm.tasks.poacher.rollout import (
    OracleRolloutPlanner,
    RolloutPlanner,
    belief_samples,
    reference_outcomes,
)
from gamellm.templates import template_text


class PoacherTask(Task):
    """Responder + Drone (or another team of 2 to 4, `--team`) protect a Rhino from a Poacher;
    success = intercepted or secured."""

    name = "poacher"
    title = "Stop-the-Poacher"
    help = "Stop-the-Poacher matrix-game planning (paper §4.2, Table 1)"
    planners = ("random", "heuristic", "direct-llm", "game-llm", "game-rollout")
    extra_planners = ("oracle",)
    batch_planners = BATCH_PLANNERS
    success_outcomes = SUCCESS_OUTCOMES
    summary_order = (
        "planner",
        "episodes",
        "poaches",
        "interceptions",
        "secured",
        "errors",
        "success_rate",
        "ci95",
        "llm",
    )
    default_episodes = 64
    paper_figures = MappingProxyType(  # the paper's GPT-4 rows
        {
            "success_rate": {
                "random": 0.14,
                "heuristic": 0.8125,
                "direct-llm": 0.687,
                "game-llm": 0.8594,
            }
        }
    )
    paper_source = "paper Table 1 (GPT-4, N = 64)"

    bank_planners = ("random", "heuristic", "game-rollout")
    # binary outcomes: 0.5 / sqrt(640) < 0.02 at worst; sized for two members (121 cells), a
    # bank of a larger team is built with fewer (`probe build --samples`, recorded in the bank)
    reference_samples = 640
    observation_type = PoacherObservation
    default_bank = ("gamellm.tasks.poacher", "data/bank.json.gz")

    def default_options(self) -> PoacherOptions:
        return PoacherOptions()

    def make_env(
        self, options: PoacherOptions, episode: int, seed: int, planner: str = ""
    ) -> PoacherEnv:
        return PoacherEnv(
            options.config, full_information=options.full_information, team=options.roles
        )

    def prompt(
        self, observation: PoacherObservation, legal_actions: LegalActions
    ) -> DecisionPrompt:
        agents = tuple(legal_actions)
        return DecisionPrompt(
            scene=describe(observation, agents),
            objective=objective_text(agents),
            options={agent: list(legal_actions[agent]) for agent in agents},
        )

    def hints(self) -> str:
        return template_text("gamellm.tasks.poacher", "templates/hints.txt")

    def make_planner(
        self, name: str, options: PoacherOptions, client: Any, design: DesignOptions
    ) -> Planner | None:
        if name == "heuristic":
            return HeuristicPlanner()
        if name == "game-rollout":
            return RolloutPlanner(samples=options.rollout_samples, concept=design.concept)
        if name == "oracle":
            return OracleRolloutPlanner(samples=options.rollout_samples, concept=design.concept)
        return None

    def reference_table(
        self,
        observation: PoacherObservation,
        legal_actions: LegalActions,
        samples: int,
        seed: Sequence[int],
    ) -> ReferenceTable:
        """Success frequency of every joint action over `samples` hidden positions drawn from
        the belief (`belief.sample_hidden`), each rolled out with game-rollout's continuation.

        The table has a cell per joint action: 11^N for N members at most (121, 1331, 14641);
        `samples` is taken as given (a three-member bank is built with fewer, e.g.
        `gamellm probe build --task poacher --option team=responder,responder,drone
        --samples 64`), and the table records how many there were."""
        rng = np.random.default_rng([*seed, 0xBA4C])
        rhino, poacher = belief_samples(observation, rng, samples)
        if rhino.shape[0] == 0:
            raise ValueError("no hidden positions fit this observation")
        return self._table(observation, legal_actions, rhino, poacher)

    def full_information_table(
        self, env: PoacherEnv, legal_actions: LegalActions, samples: int, seed: Sequence[int]
    ) -> ReferenceTable:
        """The same on the true positions: one exact rollout per joint action."""
        state = env.state()
        if state.rhino is None or state.poacher is None:  # pragma: no cover - state() knows both
            raise ValueError("the full-information state lacks an animal")
        return self._table(state, legal_actions, state.rhino[None], state.poacher[None])

    @staticmethod
    def _table(
        observation: PoacherObservation,
        legal_actions: LegalActions,
        rhino: np.ndarray,
        poacher: np.ndarray,
    ) -> ReferenceTable:
        agents = tuple(legal_actions)
        labels = list(legal_actions[agents[0]])
        if any(list(legal_actions[a]) != labels for a in agents):
            raise ValueError("reference values assume every agent shares one action list")
        value, stderr = reference_outcomes(
            observation, labels, rhino, poacher, responders=responder_mask(agents)
        )
        return ReferenceTable(
            agents, {a: labels for a in agents}, value, stderr, samples=int(rhino.shape[0])
        )

    def episode_figures(self, env: PoacherEnv) -> dict[str, Any]:
        return {
            "ticks": env.tick_count,
            "actions": [
                [h["tick"], *(h["actions"][a] for a in env.possible_agents)] for h in env.history
            ],
        }

    def run_chunk(
        self, options: PoacherOptions, jobs: Sequence[EpisodeJob], max_decisions: int | None = None
    ) -> list[EpisodeRecord]:
        return run_episodes(options, jobs, max_decisions)

    def summarise(
        self,
        planner: str,
        records: Sequence[EpisodeRecord],
        reference: Sequence[EpisodeRecord] | None = None,
    ) -> dict[str, Any]:
        """Table 1's counts and the success rate over all episodes (errors count as failures)."""
        counts = count_outcomes(r.outcome for r in records)
        wins = sum(counts.get(o, 0) for o in SUCCESS_OUTCOMES)
        n = len(records)
        lo, hi = wilson_interval(wins, n)
        return {
            "poaches": counts.get("poached", 0),
            "interceptions": counts.get("intercepted", 0),
            "secured": counts.get("secured", 0),
            "success_rate": wins / n if n else 0.0,
            "ci95": [lo, hi],
        }

    def table_columns(self) -> list[Column]:
        return [
            Column("planner", "planner", left=True),
            Column("poached", "poaches"),
            Column("intercepted", "interceptions"),
            Column("secured", "secured"),
            Column("errors", "errors"),
            Column("success rate", "success_rate", percent),
            Column("95 % interval", "ci95", interval),
            Column("model calls", "llm", lambda u: str(u["calls"] or "")),
        ]

    def plot_episode(self, env: PoacherEnv, record: EpisodeRecord, path: Path) -> None:
        from gamellm.tasks.poacher.plots import plot_episode

        plot_episode(env.trajectories(), env.config, record.to_json(), path)


TASK = PoacherTask()
