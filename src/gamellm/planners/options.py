"""The design knobs of the LLM planners, shared by every task's command (`--concept`, ...)."""

from __future__ import annotations

from dataclasses import dataclass

from gamellm.design import SCORE_MODES
from gamellm.errors import InputError
from gamellm.games import CONCEPTS


@dataclass(frozen=True)
class DesignOptions:
    """How game-llm designs and solves each decision's game (and what direct-llm is asked).

    `concept`: the solution concept of the designed game (team = the cooperative optimum);
    `scores`: one team score per joint action, or one score per player; `prune`: a first call
    keeps the K most sensible options of each agent (None: score every pair).
    """

    concept: str = "team"
    scores: str = "team"
    prune: int | None = None

    def __post_init__(self) -> None:
        if self.concept not in CONCEPTS:
            raise InputError(f"--concept: expected one of {', '.join(CONCEPTS)}")
        if self.scores not in SCORE_MODES:
            raise InputError(f"--scores: expected one of {', '.join(SCORE_MODES)}")
        if self.prune is not None and self.prune < 1:
            raise InputError(f"--prune: K must be at least 1, got {self.prune}")
