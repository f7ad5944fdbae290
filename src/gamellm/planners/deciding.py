"""What the LLM planners share per decision, one job per piece:

- `DecisionSeeds`: the random streams of one decision, derived from the episode seed;
- `show_options`: each agent's options in the order the model is shown them (seeded or fixed);
- `plan_calls`: how the decision's model calls are made (`CallPlan`);
- `score_count`: how many numbers a designer is asked for at a decision;
- `TieCount`: the designed tables' cells and those tied with their table's best;
- `Decision` and `DecisionTrace`: the record of one decision, built in `DecisionTrace.add` only,
  and an episode's records with what their calls cost.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Annotated, Any

import numpy as np
from pydantic import Field
from typing_extensions import TypeAliasType

from gamellm.design import (
    FACTORED,
    CallLog,
    CallPlan,
    DecisionPrompt,
    asked_pairs,
    factored_count,
)
from gamellm.errors import RunError
from gamellm.games import NormalFormGame, solve
from gamellm.games.factored import FactoredGame, FactoredGameFile, team_optimum, to_normal_form
from gamellm.llm import Usage
from gamellm.planners.base import JointAction, LegalActions, PromptAdapter
from gamellm.planners.options import DesignOptions
from gamellm.typed import Record

SEED_SPACE = 2**31  # call seeds stay within what every backend accepts
#: two cells of a designed table whose team values (the players' summed payoffs) differ by no
#: more than this are tied; the model's scores are small numbers, so the tolerance is absolute
TIE_TOLERANCE = 1e-9
#: the most cells of a factored design's joint table that is ever built (ties, other concepts)
FULL_TABLE_LIMIT = 20_000

# The options' streams of one decision: the order shown, and the tie-breaks of its calls.
_ORDER_STREAM = 1
_TIE_STREAM = 2

if TYPE_CHECKING:  # mypy does not follow a recursive TypeAliasType
    Payoffs = Any
else:
    Payoffs = TypeAliasType(
        "Payoffs",
        Annotated[
            float | list["Payoffs"],
            Field(title="payoffs", description="A number, or a list of nested payoffs."),
        ],
    )


class DecisionError(Record):
    """Why no decision was reached (chosen is then empty)."""

    type: str
    """The error's class name."""
    message: str
    """The error's message."""
    last_answer: str | None = None
    """The model's last answer, which never validated."""
    problems: list[str] | None = None
    """What was wrong with it."""

    @classmethod
    def of(cls, exc: Exception) -> DecisionError:
        """What the record keeps of `exc`: its class and message, and the answer the model
        gave that never validated (when it carries one)."""
        raw = getattr(exc, "raw_text", None)
        if raw is None:
            return cls(type=type(exc).__name__, message=str(exc))
        return cls(
            type=type(exc).__name__,
            message=str(exc),
            last_answer=str(raw),
            problems=[str(p) for p in getattr(exc, "errors", [])],
        )


class Decision(Record):
    """One decision of an LLM planner (direct-llm, game-llm): what the model was shown, what it
    answered, what was chosen and what it cost."""

    decision: int = Field(ge=0)
    """The decision's index in the episode, from 0."""
    scene: str
    """The scene text the model was shown."""
    objective: str
    """The objective text it was shown."""
    options: dict[str, list[str]]
    """Each agent's options, in the order shown."""
    order: dict[str, list[Annotated[int, Field(ge=0)]]]
    """Each agent's order shown, as indices into the task's own order of options."""
    chosen: dict[str, str]
    """The action chosen for each agent (empty when the decision failed)."""
    answers: list[str]
    """The model's raw answers, one per call or vote."""
    llm: Usage
    """What this decision's model calls cost."""
    seconds: float = Field(ge=0)
    """Seconds the decision took."""
    error: DecisionError | None = None
    """Why no decision was reached (absent when one was)."""
    kept: dict[str, list[str]] | None = None
    """game-llm with --prune: the options the first call kept (the table's rows and columns),
    in the order shown; absent when pruning kept every option."""
    table: dict[str, Payoffs] | None = None
    """The game game-llm designed: each agent's payoffs, one nested list level per agent (the
    options in the order shown)."""
    tied_cells: int | None = Field(default=None, ge=0)
    """Cells of the table tied with its best (0 when one is best; absent for a factored
    design too large to list its joint actions)."""
    factored: FactoredGameFile | None = None
    """game-llm with --scores factored: the designed parts (`FactoredGame.to_json`: each
    agent's scores and each interacting pair's table, the options in the order shown)."""
    scores: int | None = Field(default=None, ge=0)
    """How many numbers the designer was asked for (all votes; absent for direct-llm)."""

    def to_json(self) -> dict[str, Any]:
        """The record's JSON object (the keys that do not apply are left out)."""
        out = self.model_dump(mode="json", exclude_none=True)
        out["llm"] = self.llm.as_dict()
        return out


@dataclass(frozen=True)
class DecisionSeeds:
    """The random streams of decision `decision` of the episode seeded `episode_seed`: the same
    seeds give the same order shown, call seeds and tie-breaks on every run."""

    episode_seed: int
    decision: int

    def generator(self, stream: int) -> np.random.Generator:
        return np.random.default_rng([self.episode_seed, self.decision, stream])

    def call_seed(self) -> int:
        """The sampling seed of the decision's first call (its votes count up from it)."""
        return (self.episode_seed * 7919 + self.decision * 101) % SEED_SPACE


def show_options(
    prompt: DecisionPrompt, seeds: DecisionSeeds | None
) -> tuple[DecisionPrompt, dict[str, list[int]]]:
    """The prompt with each agent's options in the order shown (seeded by `seeds`; the task's
    own order without), and that order as indices into the task's order."""
    rng = seeds.generator(_ORDER_STREAM) if seeds is not None else None
    order: dict[str, list[int]] = {}
    options: dict[str, list[str]] = {}
    for agent, labels in prompt.options.items():
        idx = list(range(len(labels)))
        if rng is not None:
            idx = [int(i) for i in rng.permutation(len(labels))]
        order[agent] = idx
        options[agent] = [labels[i] for i in idx]
    return prompt.with_options(options), order


def score_count(prompt: DecisionPrompt, design: DesignOptions) -> int:
    """How many numbers the designer is asked for at a decision over `prompt`'s options: one
    per joint action (one per player and joint action with per-player scores), or the factored
    parts (one per option, one per pair of options of each interacting pair); times the votes."""
    sizes = prompt.sizes
    if design.scores == FACTORED:
        per_answer = factored_count(sizes, asked_pairs(prompt))
    else:
        per_answer = math.prod(sizes) * (len(sizes) if design.scores == "per-player" else 1)
    return per_answer * design.votes


def plan_calls(design: DesignOptions, seeds: DecisionSeeds) -> CallPlan:
    """How one decision's model calls are made: the design's scoring, votes and temperature,
    sampling seeds when it samples, and the seeded tie-breaks when options are shuffled."""
    return CallPlan(
        scoring=design.scoring,
        votes=design.votes,
        temperature=design.temperature,
        seed=seeds.call_seed() if design.temperature > 0.0 else None,
        rng=seeds.generator(_TIE_STREAM) if design.shuffled else None,
    )


def tied_with_best(game: NormalFormGame) -> tuple[int, int]:
    """A designed table's cells and how many of them tie with its best team value (0 when one
    cell is best); team values are the players' payoffs summed."""
    values = np.asarray(game.payoffs, dtype=float).sum(axis=0).ravel()
    top = int(np.sum(values >= values.max() - TIE_TOLERANCE))
    return values.size, top if top > 1 else 0


@dataclass
class TieCount:
    """The designed tables of one episode: how many, their cells, and the cells tied with their
    table's best (the figures the harness adds to the episode's record)."""

    tables: int = 0
    cells: int = 0
    tied_cells: int = 0

    def add(self, game: NormalFormGame) -> int:
        """Count one table; its tied cells."""
        cells, tied = tied_with_best(game)
        self.tables += 1
        self.cells += cells
        self.tied_cells += tied
        return tied

    def figures(self) -> dict[str, int]:
        if not self.tables:
            return {}
        return {"tables": self.tables, "cells": self.cells, "tied_cells": self.tied_cells}


@dataclass
class DecisionTrace:
    """One episode's decision records, in order, and what all their model calls cost."""

    usage: Usage = field(default_factory=lambda: Usage())
    decisions: list[Decision] = field(default_factory=list)

    def add(
        self,
        prompt: DecisionPrompt,
        order: Mapping[str, Sequence[int]],
        calls: CallLog,
        started: float,
        chosen: Mapping[str, str],
        *,
        error: Exception | None = None,
        kept: Mapping[str, Sequence[str]] | None = None,
        table: NormalFormGame | None = None,
        tied_cells: int | None = None,
        factored: FactoredGame | None = None,
        scores: int | None = None,
    ) -> Decision:
        """Record the next decision: the prompt as shown, its order, the calls' answers and
        cost (which join the episode's usage), the choice (or the error) and game-llm's table."""
        self.usage.add(calls.usage)
        decision = Decision(
            decision=len(self.decisions),
            scene=prompt.scene,
            objective=prompt.objective,
            options={a: list(o) for a, o in prompt.options.items()},
            order={a: [int(i) for i in o] for a, o in order.items()},
            chosen=dict(chosen),
            answers=list(calls.answers),
            llm=Usage.from_dict(calls.usage.as_dict()),
            seconds=round(time.perf_counter() - started, 6),
            error=DecisionError.of(error) if error is not None else None,
            kept={a: list(o) for a, o in kept.items()} if kept is not None else None,
            table=(
                {p: table.payoffs[i].tolist() for i, p in enumerate(table.players)}
                if table is not None
                else None
            ),
            tied_cells=tied_cells,
            factored=factored.to_file() if factored is not None else None,
            scores=scores,
        )
        self.decisions.append(decision)
        return decision


class LLMPlanner:
    """What the LLM planners share: the model client, the task's prompt adapter, the design
    options, the episode's seed, its decision trace and its tie count."""

    def __init__(
        self, client: Any, adapter: PromptAdapter, design: DesignOptions | None = None
    ) -> None:
        self.client = client
        self.adapter = adapter
        self.design = design or DesignOptions()
        self.seed = 0
        self.decisions = DecisionTrace()
        self.ties = TieCount()

    def reset(self, seed: int) -> None:
        self.seed = seed
        self.decisions = DecisionTrace()
        self.ties = TieCount()

    def play(
        self, game: NormalFormGame, rng: np.random.Generator | None
    ) -> tuple[JointAction, int]:
        """The joint action of `game`'s selected `design.concept` solution (seeded tie-breaks
        `rng`) and the table's tied cells, counted; RunError when the solver finds none."""
        tied = self.ties.add(game)
        result = solve(game, concept=self.design.concept, rng=rng)
        joint = result.joint_action()
        if not result.success or joint is None:
            raise RunError(
                f"{getattr(self, 'name', 'planner')}: no {self.design.concept} solution of its "
                f"table ({result.message})"
            )
        return dict(joint), tied

    def play_factored(
        self, game: FactoredGame, rng: np.random.Generator | None
    ) -> tuple[JointAction, int | None]:
        """The joint action of a factored design: the team optimum by variable elimination on
        its interaction graph (concept team, any size), or, for another concept, `play` on its
        joint table, built only while it has at most `FULL_TABLE_LIMIT` cells (RunError past
        that). Ties are counted where the joint table is that small."""
        if self.design.concept != "team":
            if game.cells > FULL_TABLE_LIMIT:
                raise RunError(
                    f"{getattr(self, 'name', 'planner')}: concept {self.design.concept} needs the "
                    f"joint table of the factored design, {game.cells} cells (over "
                    f"{FULL_TABLE_LIMIT}); use --concept team, which solves the parts directly"
                )
            return self.play(to_normal_form(game, max_cells=FULL_TABLE_LIMIT), rng)
        tied = None
        if game.cells <= FULL_TABLE_LIMIT:
            tied = self.ties.add(to_normal_form(game, max_cells=FULL_TABLE_LIMIT))
        return dict(team_optimum(game, rng=rng).joint), tied

    def next_seeds(self) -> DecisionSeeds:
        """The seeds of the decision about to be made."""
        return DecisionSeeds(self.seed, len(self.decisions.decisions))

    def shown(
        self, observation: Any, legal_actions: LegalActions
    ) -> tuple[DecisionPrompt, dict[str, list[int]]]:
        """The task's prompt for this decision, its options in the order the design shows."""
        seeds = self.next_seeds() if self.design.shuffled else None
        return show_options(self.adapter(observation, legal_actions), seeds)

    @property
    def usage(self) -> Usage:
        """What this episode's model calls cost so far."""
        return self.decisions.usage

    @property
    def trace(self) -> list[Decision]:
        """This episode's decision records (the harness writes them to decisions.jsonl)."""
        return self.decisions.decisions

    def figures(self) -> dict[str, Any]:
        """The figures the harness adds to the episode's record (designed tables and ties)."""
        return self.ties.figures()
