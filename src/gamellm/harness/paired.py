"""Paired comparisons of every two planners of a run, on the episodes both played (same seeds).

A task whose episodes succeed or fail (`Task.success_outcomes`) is compared by McNemar's exact
test: the episodes won only by each planner, and the p-value that both succeed equally often.
A task with a rate per episode (`Task.paired_metric`, e.g. the transport rate) is compared by
the mean per-episode difference and its 95 % Student-t interval. Under the printed table,
`paired_footer` says how small a difference these comparisons detect (`gamellm.harness.power`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from itertools import combinations
from typing import Annotated, Any

from pydantic import Field

from gamellm.harness.records import EpisodeRecord
from gamellm.harness.statistics import mcnemar_exact, paired_difference
from gamellm.harness.task import Task
from gamellm.typed import Record


class Pair(Record):
    """Two planners compared on the episodes both played (same seeds)."""

    a: str
    """The first planner."""
    b: str
    """The second planner."""
    episodes: int = Field(ge=1)
    """Episodes both played (same seeds)."""


class PairBySuccess(Pair):
    """A comparison by success, for tasks whose episodes succeed or fail (McNemar's test)."""

    won_only_by_a: int = Field(ge=0)
    """Episodes only a won."""
    won_only_by_b: int = Field(ge=0)
    """Episodes only b won."""
    difference: float
    """a's success rate minus b's on these episodes."""
    mcnemar_p: float = Field(ge=0, le=1)
    """Two-sided exact McNemar p-value that both succeed equally often."""


class PairByFigure(Pair):
    """A comparison by a per-episode figure, for tasks that name one (mean difference)."""

    metric: str
    """The per-episode figure compared."""
    mean_difference: float
    """Mean of a's figure minus b's per episode."""
    ci95: Annotated[list[float], Field(min_length=2, max_length=2)] | None
    """95 % Student-t interval of that mean (null below two episodes)."""


PairedComparison = PairBySuccess | PairByFigure


def compare(
    task: Task,
    a: str,
    b: str,
    records_a: Sequence[EpisodeRecord],
    records_b: Sequence[EpisodeRecord],
) -> dict[str, Any] | None:
    """The paired comparison of planners a and b as its JSON object (None if they share no
    episode)."""
    by_a = {r.episode: r for r in records_a}
    by_b = {r.episode: r for r in records_b}
    common = sorted(set(by_a) & set(by_b))
    if not common:
        return None
    pair: PairedComparison
    if task.paired_metric is not None:
        va = [float(by_a[e].get(task.paired_metric) or 0.0) for e in common]
        vb = [float(by_b[e].get(task.paired_metric) or 0.0) for e in common]
        mean, ci = paired_difference(va, vb)
        pair = PairByFigure(
            a=a,
            b=b,
            episodes=len(common),
            metric=task.paired_metric,
            mean_difference=mean,
            ci95=list(ci) if ci else None,
        )
        return pair.model_dump(mode="json")
    if not task.success_outcomes:
        return None
    won = set(task.success_outcomes)
    wa = [by_a[e].outcome in won for e in common]
    wb = [by_b[e].outcome in won for e in common]
    only_a = sum(x and not y for x, y in zip(wa, wb, strict=True))
    only_b = sum(y and not x for x, y in zip(wa, wb, strict=True))
    pair = PairBySuccess(
        a=a,
        b=b,
        episodes=len(common),
        won_only_by_a=only_a,
        won_only_by_b=only_b,
        difference=(sum(wa) - sum(wb)) / len(common),
        mcnemar_p=mcnemar_exact(only_a, only_b),
    )
    return pair.model_dump(mode="json")


def compare_all(
    task: Task, records: Mapping[str, Sequence[EpisodeRecord]], planners: Sequence[str]
) -> list[dict[str, Any]]:
    """Every pair of `planners`, in the order given."""
    out = []
    for a, b in combinations(planners, 2):
        row = compare(task, a, b, records.get(a, ()), records.get(b, ()))
        if row is not None:
            out.append(row)
    return out


def figure_words(task: Task, key: str) -> str:
    """The words a table uses for one of the task's figures: the header of the task's own column
    that shows it, else the key in words ("transport_rate" -> "transport rate")."""
    for column in task.table_columns():
        if column.key == key:
            return column.header
    return key.replace("_", " ")


def paired_columns(task: Task) -> list[Any]:
    """The columns of a paired table after its "pair" column, headed in words."""
    from gamellm.harness.tables import Column

    columns = [Column("episodes", "episodes")]
    if task.paired_metric is not None:
        words = figure_words(task, task.paired_metric)
        return [
            *columns,
            Column(f"mean difference in {words}", "mean_difference", lambda v: f"{v:+.3f}"),
            Column(
                "95 % interval",
                "ci95",
                lambda ci: "-" if not ci else f"[{ci[0]:+.3f}, {ci[1]:+.3f}]",
            ),
        ]
    return [
        *columns,
        Column("won only by A", "won_only_by_a"),
        Column("won only by B", "won_only_by_b"),
        Column("McNemar's exact p", "mcnemar_p", lambda v: f"{v:.3g}"),
    ]


def paired_rows(
    task: Task, pairs: Sequence[Mapping[str, Any]]
) -> tuple[list[dict[str, Any]], list[Any]]:
    """Rows and columns of the printed paired table."""
    from gamellm.harness.tables import Column

    rows = [{**p, "pair": f"{p['a']} vs {p['b']}"} for p in pairs]
    return rows, [Column("pair (A vs B)", "pair", left=True), *paired_columns(task)]


def paired_footer(task: Task, detectable: Mapping[str, Any] | None) -> str:
    """The line printed under a paired table: the smallest difference its comparisons detect
    (`gamellm.harness.power`; empty without one)."""
    if detectable is None:
        return ""
    from gamellm.harness.power import sentence

    words = figure_words(task, task.paired_metric) if task.paired_metric else "success rate"
    return sentence(detectable, words)
