"""gamellm.design: the game translator — a language model designs the game a solver plays.

Matrix games for planning: `design_game` (score tables), `design_factored_game` (each
agent's and each interacting pair's scores, for teams past two), `prune_options` (the optional first
call of `--prune K`) and `choose_directly` (the Direct-LLM baseline), all over a task-neutral
`DecisionPrompt`. Cost tuning for trajectory games lives in `gamellm.design.tuning`.
"""

from __future__ import annotations

from gamellm.design.decision import SCORINGS, CallLog, CallPlan, DecisionPrompt, letters
from gamellm.design.direct import choose_directly
from gamellm.design.factored import FACTORED, asked_pairs, design_factored_game, factored_count
from gamellm.design.pruning import prune_options
from gamellm.design.scores import (
    SCORE_MAX,
    SCORE_MIN,
    SCORE_MODES,
    TABLE_MODES,
    design_game,
    parse_scores,
)

__all__ = [
    "FACTORED",
    "SCORE_MAX",
    "SCORE_MIN",
    "SCORE_MODES",
    "SCORINGS",
    "TABLE_MODES",
    "CallLog",
    "CallPlan",
    "DecisionPrompt",
    "asked_pairs",
    "choose_directly",
    "design_factored_game",
    "design_game",
    "factored_count",
    "letters",
    "parse_scores",
    "prune_options",
]
