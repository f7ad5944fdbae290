"""The design knobs of the LLM planners, shared by every task's command (`--concept`, ...).

Each field of `DesignOptions` is the one definition of its knob: its flag, help, range and
whether a sweep grid may list it come from the field (`gamellm.knobs`), so the episodes
command, the sweep file, the run fingerprint and the JSON Schema follow it without an edit.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Field, model_validator

from gamellm.design import SCORE_MODES, SCORINGS
from gamellm.games import concept_names
from gamellm.knobs import Knob, KnobError, Knobs, knob_fields

OPTION_ORDERS = ("shuffled", "fixed")
#: the planners that design a game: from the model's scores, or graded from reference values
GAME_DESIGNERS = frozenset({"game-llm", "game-noisy"})
#: the design knobs only the graded designer (`game-noisy`) reads
GRADED_FIELDS = ("noise", "position_bias", "reference_samples")


class DesignOptions(Knobs):
    """How the LLM planners ask and decide (every field is part of a run's fingerprint)."""

    concept: Annotated[
        str,
        Knob(
            "--concept",
            "solution concept of the designed game (default %(default)s; team = the "
            "cooperative optimum)",
            choices=concept_names,
            game=True,
            solvers=True,
        ),
    ] = "team"
    scores: Annotated[
        str,
        Knob(
            "--scores",
            "game-llm / game-noisy: team = one team score per joint action; per-player = one "
            "score per player and joint action; factored = each agent's options on their own "
            "and each interacting pair's options together, summed (numbers grow with the "
            "square of the agents, not as A^N)",
            choices=SCORE_MODES,
            game=True,
        ),
    ] = "team"
    prune: Annotated[
        int | None,
        Field(ge=1),
        Knob(
            "--prune",
            "game-llm: a first call keeps the K most sensible actions per agent "
            "(0 = off; default %(default)s)",
            metavar="K",
            off=0,
            game=True,
        ),
    ] = None
    option_order: Annotated[
        str,
        Knob(
            "--option-order",
            "shuffled (default): each decision's options in a seeded random order and seeded "
            "tie-breaks (no action wins for its position); fixed: the task's order and the "
            "earlier option on ties (how position bias is measured)",
            choices=OPTION_ORDERS,
        ),
    ] = "shuffled"
    scoring: Annotated[
        str,
        Knob(
            "--scoring",
            "greedy (default): the model's one score per cell; expected: each cell's expected "
            "score from the model's probabilities (direct-llm: the most probable letter)",
            choices=SCORINGS,
        ),
    ] = "greedy"
    votes: Annotated[
        int,
        Field(ge=1),
        Knob(
            "--votes",
            "K answers per call (needs --temperature above 0): tables averaged, letters by "
            "majority; K calls per decision (2K with --prune)",
            metavar="K",
        ),
    ] = 1
    temperature: Annotated[
        float,
        Field(ge=0.0, le=2.0),
        Knob(
            "--temperature",
            "sampling temperature of the LLM planners (default %(default)g)",
            metavar="T",
        ),
    ] = 0.0
    noise: Annotated[
        float | None,
        Field(ge=0.0),
        Knob(
            "--noise",
            "game-noisy: standard deviation, in score units (0..10), of the Gaussian noise "
            "added to the reference values (0: the noise-free rollout designer)",
            metavar="SIGMA",
            game=True,
            omit_default=True,
        ),
    ] = None
    position_bias: Annotated[
        float,
        Knob(
            "--position-bias",
            "game-noisy: add B x each cell's shown position (0, 1, ... in the order shown) to "
            "its score (default %(default)g)",
            metavar="B",
            game=True,
            omit_default=True,
        ),
    ] = 0.0
    reference_samples: Annotated[
        int | None,
        Field(ge=1),
        Knob(
            "--reference-samples",
            "game-noisy in episodes: rollouts per reference value (default: the task's R, as "
            "its banks); fewer make large teams affordable, at a larger standard error",
            metavar="R",
            game=True,
            omit_default=True,
        ),
    ] = None
    hints: Annotated[
        bool,
        Knob(
            "--hints",
            "add the task's strategy hints to the objective (a variant: its rows are its own)",
        ),
    ] = False

    @model_validator(mode="after")
    def _consistent(self) -> DesignOptions:
        if self.concept == "zero-sum" and self.scores == "team":
            raise KnobError(
                "{concept} zero-sum: a team table gives both agents the same score, so it is "
                "constant-sum only where every cell ties; use another concept, or game-llm with "
                "{scores} per-player",
                ("concept", "scores"),
            )
        if self.concept == "zero-sum" and self.scores == "factored":
            raise KnobError(
                "{concept} zero-sum: factored scores give every agent the same team value; use "
                "another concept, or {scores} per-player",
                ("concept", "scores"),
            )
        if self.votes > 1 and self.temperature == 0.0:
            raise KnobError(
                "{votes} above 1 needs {temperature} above 0: at temperature 0 every vote is "
                "the same answer",
                ("votes", "temperature"),
            )
        return self

    @property
    def shuffled(self) -> bool:
        """Whether options are shown (and ties broken) in a seeded random order."""
        return self.option_order == "shuffled"


def game_design_fields() -> tuple[str, ...]:
    """The design fields that, of the LLM planners, only the game designers read (direct-llm
    ignores them; a task's own game-solving planners may read some, such as `concept`)."""
    return tuple(name for name, (_, knob) in knob_fields(DesignOptions).items() if knob.game)


#: the fields only game-llm reads (`Knob.game`), by name
GAME_DESIGN_FIELDS = game_design_fields()


def design_schema() -> dict[str, Any]:
    """The JSON Schema of a recorded `design` object (run.json, summary.json)."""
    return DesignOptions.model_json_schema(mode="serialization")
