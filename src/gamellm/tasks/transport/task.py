"""Household transport as a task of the one harness (paper §4.3, Table 2): `gamellm transport`.

Episodes are the 24 TDW-MAT test layouts (episode i = test episode i) or generated houses
(house i built from seed S + i). The `single` planner (one heuristic agent) is the reference run
beside every other planner, so that EI is computed on the same episodes. `--agents N` (2..4,
default 2) sets the team's size (Alice, Bob, Carol, Dave); the test layouts give start
positions for two agents only, so a larger team needs `--generated` (refused otherwise).

Reference values (decision banks, the probe, `game-noisy`): `reference_table` scores every joint
action of a decision by its mean transport rate over `reference_samples` houses drawn from the
belief, with game-rollout's rollouts (`rollout.reference_values`); `full_information_table` plays
the true house with every object known. The task-neutral `random` planner gives the banks
bad play (a bank planner, not one of the command's).
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Annotated, Any

from pydantic import Field, model_validator

from gamellm.design import DecisionPrompt
from gamellm.errors import InputError
from gamellm.harness.records import EpisodeRecord
from gamellm.harness.tables import Column, interval
from gamellm.harness.task import Task
from gamellm.knobs import Knob, KnobError, Knobs
from gamellm.planners import DesignOptions, LegalActions, Planner
from gamellm.planners.reference import ReferenceTable
from gamellm.tasks.transport.env import TransportEnv
from gamellm.tasks.transport.frames import DEFAULT_FRAMES, FramesModel
from gamellm.tasks.transport.heuristic import TransportHeuristicPlanner
from gamellm.tasks.transport.houses import generate_layout
from gamellm.tasks.transport.layouts import MAX_AGENTS, Layout, load_layouts
from gamellm.tasks.transport.metrics import transport_summary
from gamellm.tasks.transport.observation import TransportObservation, known_world
from gamellm.tasks.transport.perception import describe, objective_text
from gamellm.tasks.transport.rollout import (
    DEFAULT_SAMPLES,
    OracleRolloutPlanner,
    TransportRolloutPlanner,
    belief_worlds,
    omniscient,
    reference_rng,
    reference_values,
)
from gamellm.tasks.transport.view import DEFAULT_VIEW, ViewModel
from gamellm.templates import template_text

TEST_EPISODES = 24
SINGLE_AGENT_PLANNERS = ("single",)


@functools.cache
def test_layouts() -> tuple[Layout, ...]:
    """The 24 shipped TDW-MAT test layouts."""
    return tuple(load_layouts())


class TransportOptions(Knobs):
    """Which houses a run uses, how long actions take and what a look around sees (part of
    the run's fingerprint)."""

    generated: Annotated[
        int | None,
        Field(ge=1),
        Knob(
            "--generated",
            "run N generated houses instead of the test layouts (house i from seed S + i)",
            metavar="N",
        ),
    ] = None
    agents: Annotated[
        int,
        Field(ge=2, le=MAX_AGENTS),
        Knob(
            "--agents",
            "the team's size, 2..4: Alice, Bob, Carol, Dave (default %(default)s; more than 2 "
            "needs --generated: the test layouts give two start positions)",
            metavar="N",
            omit_default=True,  # runs recorded before the knob existed were two-agent runs
        ),
    ] = 2
    frames: FramesModel = DEFAULT_FRAMES
    view: ViewModel = DEFAULT_VIEW
    rollout_samples: Annotated[
        int,
        Field(ge=1),
        Knob(
            "--samples",
            "game-rollout / oracle: sampled houses per decision (default %(default)s)",
            metavar="N",
        ),
    ] = DEFAULT_SAMPLES
    #: Whether the environment gives everything from the first tick (an omniscient team). The
    #: harness turns it on for the episodes of a privileged planner (`oracle`, whose row is a
    #: reference); it is not part of the fingerprint, which the planner names.
    full_information: Annotated[bool, Field(exclude=True)] = False

    @model_validator(mode="after")
    def _starts_for_everyone(self) -> TransportOptions:
        if self.agents > 2 and self.generated is None:
            raise KnobError(
                "{agents} " + str(self.agents) + ": the TDW-MAT test layouts give start "
                "positions for two agents only; add {generated} N (generated houses give "
                f"every agent a start, up to {MAX_AGENTS})",
                ("agents", "generated"),
            )
        return self


def agents_for(planner: str, agents: int = 2) -> int:
    """One agent for `single` (the reference of the efficiency gain), the team's `agents`
    (`--agents`, default two) for every other planner."""
    return 1 if planner in SINGLE_AGENT_PLANNERS else agents


def _fmt(value: float | None, pct: bool = False) -> str:
    if value is None:
        return "-"
    return f"{100 * value:.1f}%" if pct else f"{value:.3f}"


class TransportTask(Task):
    """Alice and Bob (and Carol, Dave with `--agents`) carry targets to the bed with
    containers; transport rate and EI."""

    name = "transport"
    title = "Household transport"
    growing_options = ("generated",)
    help = "household multi-agent transport on the TDW-MAT test layouts (paper Table 2)"
    planners = ("single", "heuristic", "direct-llm", "game-llm", "game-rollout")
    #: reference rows, by name only: the omniscient team, and the task-neutral `random` (a
    #: floor: a uniformly random legal option per idle agent)
    extra_planners = ("oracle", "random")
    reference_planner = "single"
    paired_metric = "transport_rate"
    summary_order = (
        "planner",
        "episodes",
        "transport_rate",
        "ci95",
        "ei",
        "ei_excluded",
        "frames_mean",
        "errors",
        "llm",
        "ei_ci95",
    )
    default_episodes = TEST_EPISODES
    paper_figures = MappingProxyType(  # the paper's GPT-4 rows
        {
            "transport_rate": {"direct-llm": 0.64, "game-llm": 0.67},
            "ei": {"direct-llm": 0.19, "game-llm": 0.22},
        }
    )
    paper_source = "paper Table 2 (GPT-4, 24 episodes)"
    default_design = DesignOptions(prune=5)

    bank_planners = ("random", "heuristic", "game-rollout")
    #: R: the largest stderr over a decision's joint actions was under 0.02 at 230 of 233
    #: decisions (max 0.0202; R = 32: 62 %), benchmarks/transport_reference.py; a sure bound,
    #: 0.5 / sqrt(R) < 0.02, would need R = 625
    reference_samples = 64
    observation_type = TransportObservation
    default_bank = ("gamellm.tasks.transport", "data/bank.json.gz")

    def default_options(self) -> TransportOptions:
        return TransportOptions()

    def bank_options(self) -> TransportOptions:
        """A bank's episodes play generated houses, each built from its episode's seed (300000
        up: houses no tuning and no comparison has used; the 24 test layouts would run out).
        A bank of a larger team: `.replace(agents=3)` (`gamellm probe build --option agents=3`)."""
        return self.default_options().replace(generated=1)

    def options_from_args(self, args: argparse.Namespace) -> TransportOptions:
        episodes = getattr(args, "episodes", None)  # a sweep's task options have no count
        if args.generated is not None and episodes is not None and episodes != args.generated:
            raise InputError(
                f"--episodes {episodes} with --generated {args.generated}: the generated houses "
                "are the episodes; give one of the two"
            )
        options: TransportOptions = super().options_from_args(args)
        return options

    def episode_count(self, options: TransportOptions, requested: int | None) -> int:
        if options.generated is not None:
            return options.generated
        count = TEST_EPISODES if requested is None else requested
        if not 1 <= count <= TEST_EPISODES:
            raise KnobError(f"{{episodes}}: expected 1..{TEST_EPISODES}, got {count}", ["episodes"])
        return count

    def layout(self, options: TransportOptions, episode: int, seed: int) -> Layout:
        """Episode `episode`'s house: test episode i, or the house generated from `seed`."""
        if options.generated is not None:
            return generate_layout(seed)
        return test_layouts()[episode]

    def make_env(
        self, options: TransportOptions, episode: int, seed: int, planner: str = ""
    ) -> TransportEnv:
        return TransportEnv(
            self.layout(options, episode, seed),
            agents_for(planner, options.agents),
            options.frames,
            options.view,
            full_information=options.full_information,
        )

    def prompt(
        self, observation: TransportObservation, legal_actions: LegalActions
    ) -> DecisionPrompt:
        return DecisionPrompt(
            scene=describe(observation),
            objective=objective_text(observation.house.frames),
            options={agent: list(labels) for agent, labels in legal_actions.items()},
        )

    def hints(self) -> str:
        return template_text("gamellm.tasks.transport", "templates/hints.txt")

    def make_planner(
        self, name: str, options: TransportOptions, client: Any, design: DesignOptions
    ) -> Planner | None:
        if name in ("single", "heuristic"):
            return TransportHeuristicPlanner(name)
        if name == "game-rollout":
            return TransportRolloutPlanner(samples=options.rollout_samples)
        if name == "oracle":
            return OracleRolloutPlanner(samples=options.rollout_samples)
        return None

    def reference_table(
        self,
        observation: TransportObservation,
        legal_actions: LegalActions,
        samples: int,
        seed: int | Sequence[int],
    ) -> ReferenceTable:
        """Transport rate (0..1) of every joint action of the labels, averaged over `samples`
        houses drawn from the belief (`belief.sample_world`, seeded by `seed`), each rolled out
        as game-rollout does (the joint action now, then the heuristic to the end); the same
        houses for every joint action. When nothing that matters is unseen
        (`rollout.nothing_unseen`) the one known world is exact: one sample, stderr 0."""
        if samples < 1:
            raise ValueError(f"samples: expected at least 1, got {samples}")
        worlds = belief_worlds(observation, samples, reference_rng(seed))
        return reference_values(known_world(observation), worlds, legal_actions)

    def full_information_table(
        self,
        env: TransportEnv,
        legal_actions: LegalActions,
        samples: int,
        seed: int | Sequence[int],
    ) -> ReferenceTable:
        """The same on the true house with every object known to the team (the `oracle`'s
        knowledge, `rollout.omniscient`): one rollout per joint action, exact."""
        world = omniscient(env.state())
        return reference_values(world, [world], legal_actions)

    def episode_figures(self, env: TransportEnv) -> dict[str, Any]:
        world = env.world
        return {
            "layout": env.layout.name,
            "agents": world.n_agents,
            "delivered": world.delivered,
            "targets": world.n_targets,
            "transport_rate": world.transport_rate,
            "frames": world.frame,
            "deliveries": delivery_curve(world.history),
            "trace": list(env.decisions),
        }

    def summarise(
        self,
        planner: str,
        records: Sequence[EpisodeRecord],
        reference: Sequence[EpisodeRecord] | None = None,
    ) -> dict[str, Any]:
        singles = None if planner == "single" or reference is None else reference
        summary = transport_summary(
            [r.to_json() for r in records], [r.to_json() for r in singles] if singles else None
        )
        return {
            "transport_rate": summary["transport_rate"],
            "ci95": summary["ci95"],
            "ei": summary["ei"],
            "ei_excluded": summary["ei_excluded"],
            "frames_mean": summary["frames_mean"],
            "ei_ci95": summary["ei_ci95"],
        }

    def table_columns(self) -> list[Column]:
        return [
            Column("planner", "planner", left=True),
            Column("transport rate", "transport_rate", _fmt),
            Column("95 % interval", "ci95", lambda ci: interval(ci, scale=1.0, digits=3)),
            Column("efficiency gain", "ei", lambda v: _fmt(v, pct=True)),
            Column("its 95 % interval", "ei_ci95", interval),
            Column("nothing delivered", "ei_excluded"),
            Column("frames", "frames_mean", lambda v: f"{v:.0f}"),
            Column("errors", "errors"),
        ]

    def table_title(self, episodes: int, seed: int) -> str:
        return (
            f"Household transport, {episodes} episodes (efficiency gain: over the single agent, "
            "on the episodes where the planner delivered something)"
        )

    def plot_run(self, records: Mapping[str, Sequence[EpisodeRecord]], out_dir: Path) -> list[Path]:
        from gamellm.tasks.transport.plots import plot_run

        return plot_run({p: [r.to_json() for r in rs] for p, rs in records.items()}, out_dir)


def delivery_curve(history: Sequence[tuple[int, str, str, str]]) -> list[list[int]]:
    """[frame, delivered so far] at the start and after every delivery (for plots)."""
    curve = [[0, 0]]
    total = 0
    for frame, _, _, outcome in history:
        if outcome.startswith("delivered ") and outcome != "delivered 0":
            total += int(outcome.split()[1])
            curve.append([frame, total])
    return curve


TASK = TransportTask()
