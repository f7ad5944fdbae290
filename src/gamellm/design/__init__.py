"""gamellm.design: the game translator — a language model designs the game a solver plays.

Matrix games for planning: `design_game` (score tables), `prune_options` (the optional first
call of `--prune K`) and `choose_directly` (the Direct-LLM baseline), all over a task-neutral
`DecisionPrompt`. Cost tuning for trajectory games lives in `gamellm.design.tuning`.
"""

from __future__ import annotations

from gamellm.design.decision import SCORINGS, CallLog, CallPlan, DecisionPrompt, letters
from gamellm.design.direct import choose_directly
from gamellm.design.pruning import prune_options
from gamellm.design.scores import SCORE_MAX, SCORE_MIN, SCORE_MODES, design_game, parse_scores

__all__ = [
    "SCORE_MAX",
    "SCORE_MIN",
    "SCORE_MODES",
    "SCORINGS",
    "CallLog",
    "CallPlan",
    "DecisionPrompt",
    "choose_directly",
    "design_game",
    "letters",
    "parse_scores",
    "prune_options",
]
