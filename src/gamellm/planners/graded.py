"""`game-noisy`: the graded designer, a designer of known quality (the probe's positive control).

Its table is the decision's reference values (`Task.reference_table`: belief rollouts, no bonus)
mapped linearly onto the score scale the LLM answers on (the worst joint action to SCORE_MIN,
the best to SCORE_MAX), plus Gaussian noise of standard deviation `noise` in score units, plus
`position_bias` × each cell's shown position, rounded and clipped to the scale. Everything else
is game-llm's path: the options in the seeded order shown, the table as a `NormalFormGame`,
`gamellm.games.solve` with the seeded tie-breaks, and the same decision records. At noise 0 it
is the unbiased rollout designer; as the noise grows it carries less and less information. With
`--scores factored` it answers in parts instead (`graded_parts`): the best factored approximation
of the same values, with the same noise on each number. A reference row like `oracle`: never
part of `--planner all`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from gamellm.design import FACTORED, SCORE_MAX, SCORE_MIN, CallLog, asked_pairs
from gamellm.errors import RunError
from gamellm.games import FactoredGame, NormalFormGame, fit_factored
from gamellm.planners.base import JointAction, LegalActions
from gamellm.planners.deciding import DecisionSeeds, LLMPlanner, plan_calls, score_count
from gamellm.planners.options import DesignOptions
from gamellm.planners.reference import ReferenceTable

#: the planner's name, and the random stream of its noise within a decision's seeds
GRADED = "game-noisy"
_NOISE_STREAM = 3

#: (observation, legal actions, the decision's seeds) -> its reference table
ValueSource = Callable[[Any, LegalActions, DecisionSeeds], ReferenceTable]


def scaled_values(reference: ReferenceTable, shown: Mapping[str, Sequence[str]]) -> np.ndarray:
    """The reference values over the options as `shown` (one axis per agent, in that order),
    mapped linearly onto the score scale (the worst joint action to SCORE_MIN, the best to
    SCORE_MAX; the middle of the scale where all are worth the same)."""
    agents = reference.agents
    index = [[list(reference.options[a]).index(label) for label in shown[a]] for a in agents]
    values = reference.value[np.ix_(*index)]
    low, high = float(values.min()), float(values.max())
    if high - low > 1e-12:
        return SCORE_MIN + (values - low) / (high - low) * (SCORE_MAX - SCORE_MIN)
    return np.full(values.shape, (SCORE_MIN + SCORE_MAX) / 2.0)


def _graded(
    scores: np.ndarray, noise: float, position_bias: float, rng: np.random.Generator
) -> np.ndarray:
    """Scores with the noise and the position bias added, rounded and clipped to the scale."""
    if noise > 0:
        scores = scores + rng.normal(0.0, noise, size=scores.shape)
    if position_bias:
        scores = scores + position_bias * np.arange(scores.size).reshape(scores.shape)
    return np.clip(np.rint(scores), SCORE_MIN, SCORE_MAX)


def graded_scores(
    reference: ReferenceTable,
    shown: Mapping[str, Sequence[str]],
    noise: float,
    position_bias: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """The graded table over the options as `shown` (one axis per agent, in that order)."""
    return _graded(scaled_values(reference, shown), noise, position_bias, rng)


def graded_parts(
    reference: ReferenceTable,
    shown: Mapping[str, Sequence[str]],
    pairs: Sequence[tuple[int, int]],
    noise: float,
    position_bias: float,
    rng: np.random.Generator,
) -> FactoredGame:
    """The graded factored design over the options as `shown`: the least-squares factored
    approximation of the scaled reference values (`fit_factored` onto each agent's and each
    interacting pair's terms), each part centred on the middle of the scale, then the same noise,
    position bias (by position within its part), rounding and clipping as a full table."""
    agents = list(reference.agents)
    fit = fit_factored(scaled_values(reference, shown), list(pairs))
    mid = (SCORE_MIN + SCORE_MAX) / 2.0
    unary = [_graded(u - u.mean() + mid, noise, position_bias, rng) for u in fit.game.unary]
    pairwise = {
        pair: _graded(table - table.mean() + mid, noise, position_bias, rng)
        for pair, table in fit.game.pairwise.items()
    }
    return FactoredGame(agents, [list(shown[a]) for a in agents], unary, pairwise, name=GRADED)


class GradedPlanner(LLMPlanner):
    """The reference values plus controlled noise, solved like a designed game."""

    name = GRADED

    def __init__(
        self, values: ValueSource, adapter: Any, design: DesignOptions | None = None
    ) -> None:
        super().__init__(None, adapter, design)
        if self.design.noise is None:
            raise RunError(f"{GRADED}: needs --noise SIGMA (0 for the noise-free designer)")
        self.values = values
        self.last_game: NormalFormGame | FactoredGame | None = None

    def act(self, observation: Any, legal_actions: LegalActions) -> JointAction:
        started = time.perf_counter()
        seeds = self.next_seeds()
        shown, order = self.shown(observation, legal_actions)
        plan = plan_calls(self.design, seeds)
        reference = self.values(observation, legal_actions, seeds)
        asked = score_count(shown, self.design)
        if self.design.scores == FACTORED:
            parts = graded_parts(
                reference,
                shown.options,
                asked_pairs(shown),
                float(self.design.noise or 0.0),
                self.design.position_bias,
                seeds.generator(_NOISE_STREAM),
            )
            self.last_game = parts
            chosen, tied = self.play_factored(parts, plan.rng)
            self.decisions.add(
                shown,
                order,
                CallLog(),
                started,
                chosen,
                tied_cells=tied,
                factored=parts,
                scores=asked,
            )
            return chosen
        scores = graded_scores(
            reference,
            shown.options,
            float(self.design.noise or 0.0),
            self.design.position_bias,
            seeds.generator(_NOISE_STREAM),
        )
        agents = list(reference.agents)
        game = NormalFormGame(
            agents,
            [list(shown.options[a]) for a in agents],
            np.stack([scores] * len(agents)),
            name=GRADED,
        )
        self.last_game = game
        chosen, tied = self.play(game, plan.rng)
        self.decisions.add(
            shown, order, CallLog(), started, chosen, table=game, tied_cells=tied, scores=asked
        )
        return chosen
