"""What one probed decision scores: rank agreement, regrets, ties and position bias.

A designed table (game-llm's, or the graded designer's) is compared with the bank state's
reference values on the cells it has (all joint actions, or the pruned ones), by Spearman's ρ of
the team values (the players' payoffs summed). A planner's choice is scored by its regret,
(best − value of the choice) / (best − mean value), over every joint action of the state. The
aggregates over decisions come with 95 % bootstrap intervals (`scipy.stats.bootstrap`).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from pydantic import Field

from gamellm.games.factored import FactoredGame, FactoredGameFile
from gamellm.planners.reference import ReferenceTable, regret
from gamellm.typed import Record

BOOTSTRAP_RESAMPLES = 2000
CONFIDENCE = 0.95


def _spearman(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman's ρ; 0 when either side is constant (no ranking to agree with)."""
    from scipy import stats

    if x.size < 2 or np.ptp(x) <= 1e-12 or np.ptp(y) <= 1e-12:
        return 0.0
    return float(stats.spearmanr(x, y).statistic)


def team_values(table: Mapping[str, Any]) -> np.ndarray:
    """A recorded table (one nested payoff list per agent) as the players' summed payoffs."""
    return np.sum([np.asarray(v, dtype=float) for v in table.values()], axis=0)


def reference_cells(reference: ReferenceTable, axes: Mapping[str, Sequence[str]]) -> np.ndarray:
    """The reference values of the cells of a table whose axes hold the options `axes`."""
    index = [
        [list(reference.options[a]).index(label) for label in axes[a]] for a in reference.agents
    ]
    return reference.value[np.ix_(*index)]


class GameScore(Record):
    """How a designed table and the choice made from it score at one decision."""

    valid: bool
    """Whether a table came back (false: refused, or no valid answer)."""
    chosen: dict[str, str] = Field(default_factory=dict)
    """The joint action played (empty when invalid)."""
    rank_agreement: float | None = None
    """Spearman's ρ of the table's team values and the reference values (null: invalid, or
    every joint action is worth the same)."""
    regret: float | None = None
    """(best − value of the choice) / (best − mean) (null: invalid, or no spread)."""
    cells: int = 0
    """Cells of the designed table."""
    tied_cells: int = 0
    """Cells tied with the table's best (0 when one is best)."""
    position_bias: float | None = None
    """Spearman's ρ of the cells' scores and their shown positions (null: invalid)."""


class DirectScore(Record):
    """How a direct choice scores at one decision."""

    valid: bool
    """Whether a choice came back."""
    chosen: dict[str, str] = Field(default_factory=dict)
    """The joint action chosen (empty when invalid)."""
    regret: float | None = None
    """(best − value of the choice) / (best − mean) (null: invalid, or no spread)."""


def designed_team(table: Mapping[str, Any] | None, factored: FactoredGameFile | None) -> Any:
    """The team values of a recorded design: a full table's summed payoffs, or every joint
    action's sum of the factored parts (None when the decision recorded neither)."""
    if table is not None:
        return team_values(table)
    if factored is None:
        return None
    return FactoredGame.from_json(factored).table(max_cells=10**7)


def score_table(
    reference: ReferenceTable,
    team: np.ndarray | None,
    axes: Mapping[str, Sequence[str]],
    chosen: Mapping[str, str],
    tied_cells: int | None,
) -> GameScore:
    """The score of a design's team values over options `axes` (as shown) and the choice
    from it."""
    if team is None or not chosen:
        return GameScore(valid=False)
    flat = np.asarray(team, dtype=float).ravel()
    spread = reference.spread > 1e-12
    return GameScore(
        valid=True,
        chosen=dict(chosen),
        rank_agreement=_spearman(flat, reference_cells(reference, axes).ravel())
        if spread
        else None,
        regret=regret(reference, chosen),
        cells=int(flat.size),
        tied_cells=int(tied_cells or 0),
        position_bias=_spearman(flat, np.arange(flat.size, dtype=float)),
    )


def score_choice(reference: ReferenceTable, chosen: Mapping[str, str] | None) -> DirectScore:
    """The score of a direct choice."""
    if not chosen:
        return DirectScore(valid=False)
    return DirectScore(valid=True, chosen=dict(chosen), regret=regret(reference, chosen))


class Estimate(Record):
    """A figure over the probed decisions with its 95 % bootstrap interval."""

    value: float
    """The mean over the decisions it covers."""
    ci95: list[float]
    """95 % percentile bootstrap interval over decisions (the value twice below 2 of them)."""
    n: int
    """Decisions it covers."""


def estimate(values: Sequence[float | None], seed: int = 0) -> Estimate | None:
    """Mean of `values` with its bootstrap interval (None for no values)."""
    data = np.asarray([v for v in values if v is not None], dtype=float)
    if data.size == 0:
        return None
    mean = float(data.mean())
    if data.size < 2 or np.ptp(data) == 0:
        return Estimate(value=mean, ci95=[mean, mean], n=int(data.size))
    from scipy import stats

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        result = stats.bootstrap(
            (data,),
            np.mean,
            n_resamples=BOOTSTRAP_RESAMPLES,
            confidence_level=CONFIDENCE,
            method="percentile",
            rng=np.random.default_rng(seed),
        )
    low, high = result.confidence_interval
    return Estimate(value=mean, ci95=[float(low), float(high)], n=int(data.size))
