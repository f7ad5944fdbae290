"""The sweep's results, read back from its cells' run folders: one row per cell (the cell's own
`Summary`, exactly what its command prints), the paired comparisons of the cells run on the
same seeds, and the tuning runs summed per scenario, tuner and model.

Rows are grouped by task and seed; within a group each model is a panel: that model's LLM
cells beside every non-LLM cell (which use no model). Paired comparisons are made within a
panel (McNemar or the paired t-interval, `gamellm.harness.paired`); two non-LLM cells are
compared once, outside any model's panel. Each task and seed's paired table ends with the
smallest difference its comparisons detect (`gamellm.harness.power`, for the fewest episodes
a pair shares), which summary.json keeps as `detectable_difference`, one entry per task and seed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from itertools import combinations
from pathlib import Path
from typing import Any

from gamellm.harness.paired import compare, figure_words, paired_columns, paired_footer
from gamellm.harness.power import for_pairs
from gamellm.harness.records import EpisodeRecord
from gamellm.harness.registry import get_task
from gamellm.harness.runner import records_by_planner, summarise
from gamellm.harness.statistics import mean_interval, wilson_interval
from gamellm.harness.store import RunStore
from gamellm.harness.tables import Column, interval, percent, render_table
from gamellm.harness.task import Task
from gamellm.llm import Usage
from gamellm.sweep.cells import EPISODES, TUNING, Cell
from gamellm.sweep.tuning import tuning_row

SUMMARY_FILE = "summary.json"
TABLE_FILE = "table.txt"


def metric_of(task: Task) -> tuple[str | None, str]:
    """The figure a task's cells are compared by and its header in words: the task's paired
    metric (transport rate), the success rate, or none."""
    if task.paired_metric is not None:
        return task.paired_metric, figure_words(task, task.paired_metric)
    if task.success_outcomes:
        return "success_rate", "success rate"
    return None, ""


@dataclass
class CellRecords:
    """A cell's records by planner (its task's reference planner's too)."""

    cell: Cell
    records: Mapping[str, list[EpisodeRecord]]

    @property
    def own(self) -> list[EpisodeRecord]:
        return list(self.records.get(str(self.cell.params["planner"]), []))


def read_cell(cell: Cell, folder: Path) -> CellRecords:
    """The records a cell's folder holds (none if it was never started)."""
    if not (folder / "episodes.jsonl").exists():
        return CellRecords(cell, {})
    return CellRecords(cell, records_by_planner(RunStore(folder).records()))


def episode_row(task: Task, data: CellRecords, status: str) -> dict[str, Any]:
    """A cell's row: what it is, and its planner's `Summary` (None before any episode)."""
    params = data.cell.params
    own = data.own
    reference = task.reference_planner
    ref = data.records.get(reference) if reference else None
    summary = summarise(task, str(params["planner"]), own, ref).to_json() if own else None
    return {
        "cell": data.cell.id,
        "task": params["task"],
        "seed": params["seed"],
        "planner": params["planner"],
        "model": params["model"],
        "variant": params["variant"],
        "label": data.cell.label(),
        "status": status,
        "expected_episodes": params["episodes"],
        "summary": summary,
    }


@dataclass
class Results:
    """Everything the final tables, plots and summary.json show."""

    episodes: list[dict[str, Any]] = field(default_factory=list)
    paired: list[dict[str, Any]] = field(default_factory=list)
    #: per task and seed with paired comparisons: the smallest difference they detect
    detectable: list[dict[str, Any]] = field(default_factory=list)
    tuning_runs: list[dict[str, Any]] = field(default_factory=list)
    tuning: list[dict[str, Any]] = field(default_factory=list)

    def errors(self) -> int:
        """Episodes that ended in an error, over every cell."""
        return sum(int((r["summary"] or {}).get("errors") or 0) for r in self.episodes)

    def llm(self) -> dict[str, Any]:
        """Model usage over every cell."""
        usages = [(r["summary"] or {}).get("llm") for r in self.episodes]
        usages += [r["llm"] for r in self.tuning_runs]
        return Usage.total(usages).as_dict()

    def to_json(self) -> dict[str, Any]:
        return {
            "episodes": self.episodes,
            "paired": self.paired,
            "detectable_difference": self.detectable,
            "tuning": self.tuning,
            "tuning_runs": self.tuning_runs,
            "errors": self.errors(),
            "llm": self.llm(),
        }


def _groups(cells: Sequence[Cell]) -> dict[tuple[str, int], list[Cell]]:
    out: dict[tuple[str, int], list[Cell]] = {}
    for cell in cells:
        if cell.kind == EPISODES:
            out.setdefault((str(cell.params["task"]), int(cell.params["seed"])), []).append(cell)
    return out


def _pairs(cells: Sequence[Cell]) -> list[tuple[str | None, Cell, Cell]]:
    """(panel, a, b): every pair within a model's panel; non-LLM pairs once (panel None)."""
    plain = [c for c in cells if c.model is None]
    models = list(dict.fromkeys(c.model for c in cells if c.model is not None))
    out: list[tuple[str | None, Cell, Cell]] = [(None, a, b) for a, b in combinations(plain, 2)]
    for model in models:
        mine = [c for c in cells if c.model == model]
        panel = plain + mine
        for a, b in combinations(panel, 2):
            if a.model is not None or b.model is not None:
                out.append((model, a, b))
    return out


def collect(cells: Sequence[Cell], folder_of: Any, statuses: Mapping[str, str]) -> Results:
    """Read every cell back (`folder_of(cell)` is its folder) into `Results`."""
    results = Results()
    for (task_name, seed), group in _groups(cells).items():
        task = get_task(task_name)
        data = {c.id: read_cell(c, folder_of(c)) for c in group}
        for cell in group:
            results.episodes.append(episode_row(task, data[cell.id], statuses.get(cell.id, "")))
        pairs = []
        for panel, a, b in _pairs(group):
            row = compare(task, a.label(), b.label(), data[a.id].own, data[b.id].own)
            if row is not None:
                pairs.append(
                    {
                        "task": task_name,
                        "seed": a.params["seed"],
                        "panel": panel,
                        "a_cell": a.id,
                        "b_cell": b.id,
                        **row,
                    }
                )
        results.paired.extend(pairs)
        found = for_pairs(task, pairs)
        if found is not None:
            results.detectable.append({"task": task_name, "seed": seed, **found})
    for cell in cells:
        if cell.kind == TUNING:
            row = tuning_row(folder_of(cell))
            results.tuning_runs.append(
                {
                    "cell": cell.id,
                    **{k: cell.params[k] for k in ("scenario", "tuner", "model", "seed")},
                    **row,
                }
            )
    results.tuning = tuning_summary(results.tuning_runs)
    return results


def tuning_summary(runs: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per scenario, tuner and model: runs, successes (Wilson interval), rounds to success."""
    groups: dict[tuple[Any, Any, Any], list[Mapping[str, Any]]] = {}
    for run in runs:
        groups.setdefault((run["scenario"], run["tuner"], run["model"]), []).append(run)
    out = []
    for (scenario, tuner, model), rows in groups.items():
        finished = [r for r in rows if r["status"] not in ("missing", "running")]
        wins = sum(bool(r["success"]) for r in finished)
        rounds = [float(r["rounds_to_success"]) for r in finished if r["rounds_to_success"]]
        ci = mean_interval(rounds)
        if ci is not None:  # rounds are whole numbers from 1 up
            ci = (max(1.0, ci[0]), ci[1])
        out.append(
            {
                "scenario": scenario,
                "tuner": tuner,
                "model": model,
                "runs": len(finished),
                "successes": wins,
                "success_rate": wins / len(finished) if finished else None,
                "ci95": list(wilson_interval(wins, len(finished))),
                "rounds_to_success": sum(rounds) / len(rounds) if rounds else None,
                "rounds_ci95": list(ci) if ci else None,
                "failed": sum(r["status"] == "failed" for r in finished),
                "llm": Usage.total(r["llm"] for r in rows).as_dict(),
            }
        )
    return out


# --- tables --------------------------------------------------------------------------------


def _fmt_metric(metric: str | None) -> Any:
    if metric == "success_rate":
        return percent

    def rate(value: Any) -> str:
        return "-" if value is None else f"{float(value):.3f}"

    return rate


Table = tuple[str, list[dict[str, Any]], list[Column], str]


def tables(results: Results) -> list[Table]:
    """(title, rows, columns, the line under it) of every table, in order."""
    out: list[Table] = []
    groups: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for row in results.episodes:
        groups.setdefault((row["task"], row["seed"]), []).append(row)
    for (task_name, seed), rows in groups.items():
        task = get_task(task_name)
        metric, header = metric_of(task)
        fmt = _fmt_metric(metric)
        shown = []
        for row in rows:
            summary = row["summary"] or {}
            shown.append(
                {
                    **row,
                    "model": row["model"] or "-",
                    "episodes": summary.get("episodes", 0),
                    "errors": summary.get("errors", 0),
                    "capped": summary.get("capped", 0),
                    "metric": summary.get(metric) if metric else None,
                    "ci95": summary.get("ci95"),
                    "calls": (summary.get("llm") or {}).get("calls", 0),
                }
            )
        columns = [
            Column("model", "model", left=True),
            Column("planner", "label", left=True),
            Column("episodes", "episodes"),
            Column("errors", "errors"),
            Column("capped", "capped"),
        ]
        if metric:
            digits = 1 if metric == "success_rate" else 3
            scale = 100.0 if metric == "success_rate" else 1.0

            def ci_text(ci: Any, scale: float = scale, digits: int = digits) -> str:
                return interval(ci, scale, digits)

            columns += [Column(header, "metric", fmt), Column("95 % interval", "ci95", ci_text)]
        columns += [
            Column("model calls", "calls", lambda v: str(v or "")),
            Column("status", "status", left=True),
        ]
        title = f"{task.title or task.name}, seed {seed}: one row per cell"
        out.append((title, shown, columns, ""))
        pairs = [p for p in results.paired if p["task"] == task_name and p["seed"] == seed]
        if pairs:
            found = next(
                (d for d in results.detectable if (d["task"], d["seed"]) == (task_name, seed)),
                None,
            )
            out.append(_paired_table(task, seed, pairs, paired_footer(task, found)))
    if results.tuning:
        rows = [{**r, "model": r["model"] or "-"} for r in results.tuning]
        columns = [
            Column("scenario", "scenario", left=True),
            Column("tuner", "tuner", left=True),
            Column("model", "model", left=True),
            Column("runs", "runs"),
            Column("goal met", "successes"),
            Column("success rate", "success_rate", percent),
            Column("95 % interval", "ci95", interval),
            Column(
                "rounds to success", "rounds_to_success", lambda v: "-" if v is None else f"{v:.2f}"
            ),
            Column("its 95 % interval", "rounds_ci95", lambda ci: interval(ci, 1.0, 2)),
            Column("failed", "failed"),
        ]
        out.append(("Cost tuning, runs summed over seeds", rows, columns, ""))
    return out


def _paired_table(task: Task, seed: int, pairs: Sequence[Mapping[str, Any]], footer: str) -> Table:
    rows = [{**p, "panel": p["panel"] or "-", "pair": f"{p['a']} vs {p['b']}"} for p in pairs]
    columns = [
        Column("panel", "panel", left=True),
        Column("pair (A vs B)", "pair", left=True),
        *paired_columns(task),
    ]
    return (
        f"{task.title or task.name}, seed {seed}: paired on the same seeds (A vs B)",
        rows,
        columns,
        footer,
    )


def render(results: Results, stream: Any = None) -> str:
    """Every table as text (framed on a terminal `stream`, plain ASCII otherwise)."""
    parts = [
        render_table(rows, columns, title, stream, footer)
        for title, rows, columns, footer in tables(results)
    ]
    return "\n\n".join(parts)
