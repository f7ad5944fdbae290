"""The design knobs of the LLM planners, shared by every task's command (`--concept`, ...)."""

from __future__ import annotations

from dataclasses import dataclass

from gamellm.design import SCORE_MODES, SCORINGS
from gamellm.errors import InputError
from gamellm.games import concept_names

OPTION_ORDERS = ("shuffled", "fixed")
#: the design fields that, of the LLM planners, only game-llm reads (direct-llm ignores them;
#: a task's own game-solving planners, such as Stop-the-Poacher's rollouts, read `concept`)
GAME_DESIGN_FIELDS = ("concept", "scores", "prune")
#: the planners that design a game from the model's scores
GAME_DESIGNERS = frozenset({"game-llm"})


@dataclass(frozen=True)
class DesignOptions:
    """How the LLM planners ask and decide (every field is part of a run's fingerprint).

    - `concept`: the solution concept of game-llm's designed game (team = the cooperative
      optimum); `scores`: one team score per joint action, or one score per player;
    - `prune`: a first call keeps the K most sensible options of each agent (None: score all);
    - `option_order`: "shuffled" presents each agent's options in a seeded random order at
      every decision and breaks ties (between team optima, equally good equilibria, equally
      rated options, equally voted letters) with the same seeded generator, so that no action
      wins for its position; "fixed" keeps the task's order and deterministic tie-breaks (the
      earlier option), which is how position bias is measured;
    - `scoring`: "greedy" takes the model's one answer per cell; "expected" takes each cell's
      expected score (direct-llm: the most probable letter) from the model's probabilities of
      the allowed values;
    - `votes` answers per call (self-consistency), sampled at `temperature` (votes above 1 need
      a temperature above 0): tables are averaged before solving, letters go by majority;
    - `hints`: add the task's strategy hints to the objective (a variant with its own rows).
    """

    concept: str = "team"
    scores: str = "team"
    prune: int | None = None
    option_order: str = "shuffled"
    scoring: str = "greedy"
    votes: int = 1
    temperature: float = 0.0
    hints: bool = False

    def __post_init__(self) -> None:
        if self.concept not in concept_names():
            raise InputError(f"--concept: expected one of {', '.join(concept_names())}")
        if self.scores not in SCORE_MODES:
            raise InputError(f"--scores: expected one of {', '.join(SCORE_MODES)}")
        if self.concept == "zero-sum" and self.scores == "team":
            raise InputError(
                "--concept zero-sum: a team table gives both agents the same score, so it is "
                "constant-sum only where every cell ties; use another concept, or game-llm with "
                "--scores per-player"
            )
        if self.prune is not None and self.prune < 1:
            raise InputError(f"--prune: K must be at least 1, got {self.prune}")
        if self.option_order not in OPTION_ORDERS:
            raise InputError(f"--option-order: expected one of {', '.join(OPTION_ORDERS)}")
        if self.scoring not in SCORINGS:
            raise InputError(f"--scoring: expected one of {', '.join(SCORINGS)}")
        if self.votes < 1:
            raise InputError(f"--votes: expected at least 1, got {self.votes}")
        if not 0.0 <= self.temperature <= 2.0:
            raise InputError(f"--temperature: expected a number in [0, 2], got {self.temperature}")
        if self.votes > 1 and self.temperature == 0.0:
            raise InputError(
                "--votes above 1 needs --temperature above 0: at temperature 0 every vote is "
                "the same answer"
            )

    @property
    def shuffled(self) -> bool:
        return self.option_order == "shuffled"
