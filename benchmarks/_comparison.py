"""Planner comparisons shared by benchmarks/planning.py and benchmarks/transport.py.

A comparison is a list of rows (a planner, the model it asks, its design options) run through
the harness on the same seeds. Every row writes its own run folder under OUT and resumes from
it, so an interrupted comparison loses nothing and several processes can run disjoint rows at
once (`--only`); the printed lines are built from the folders. The paired block compares the
rows that answer the project's questions: every row against the heuristic, game-llm against
direct-llm with the same model and scoring, the embedded model against `null:random`, and a
fixed option order against the shuffled one.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from gamellm.harness import run_experiment
from gamellm.harness.paired import compare
from gamellm.harness.records import EpisodeRecord
from gamellm.harness.task import Task

#: what `--models` means by default: the two no-judgement controls and the embedded model
DEFAULT_MODELS = ("null:first", "null:random", "local")


@dataclass(frozen=True)
class Row:
    """One line of a comparison: `planner` asking `model` with `design` changes."""

    name: str
    planner: str
    model: str | None = None
    design: dict[str, Any] = field(default_factory=dict)

    @property
    def slug(self) -> str:
        """The row's folder name under OUT."""
        return re.sub(r"[^A-Za-z0-9_.-]+", "_", self.name).strip("_")

    @property
    def scoring(self) -> str | None:
        return self.design.get("scoring", "greedy") if self.model else None


def emit(**fields: Any) -> None:
    print(json.dumps(fields), flush=True)


def llm_rows(models: Iterable[str], option_order: str = "shuffled") -> list[Row]:
    """direct-llm and game-llm, greedy and expected, for every model."""
    rows = []
    suffix = "" if option_order == "shuffled" else f" order={option_order}"
    for model in models:
        for planner in ("direct-llm", "game-llm"):
            for scoring in ("greedy", "expected"):
                rows.append(
                    Row(
                        f"{planner} {model} {scoring}{suffix}",
                        planner,
                        model,
                        {"scoring": scoring, "option_order": option_order},
                    )
                )
    return rows


def bias_rows(model: str = "null:first") -> list[Row]:
    """The position-bias probe: a model with no judgement, options fixed vs shuffled."""
    return [
        Row(f"{planner} {model} order={order}", planner, model, {"option_order": order})
        for planner in ("direct-llm", "game-llm")
        for order in ("fixed", "shuffled")
    ]


def chosen(rows: Sequence[Row], skip: Sequence[str] = ()) -> list[Row]:
    """The rows whose name contains none of the `skip` texts (`--skip`)."""
    return [row for row in rows if not any(text in row.name for text in skip)]


@dataclass
class PartialResult:
    """A row read from its folder as it stands (`--partial`): the episodes finished so far."""

    records: dict[str, list[EpisodeRecord]]
    summaries: list[Any]
    partial: bool = True


def read_row(task: Task, row: Row, folder: Path) -> PartialResult | None:
    """The finished episodes of a row's folder (read only: a writer may still be appending)."""
    from gamellm.harness.runner import records_by_planner, summarise

    path = folder / "episodes.jsonl"
    if not path.exists():
        return None
    records = []
    for text in path.read_text(encoding="utf-8").splitlines():
        try:
            records.append(EpisodeRecord.from_json(json.loads(text)))
        except (json.JSONDecodeError, KeyError, TypeError):
            continue  # a line still being written
    by_planner = records_by_planner(records)
    own = by_planner.get(row.planner, [])
    if not own:
        return None
    reference = by_planner.get(task.reference_planner) if task.reference_planner else None
    return PartialResult({row.planner: own}, [summarise(task, row.planner, own, reference)])


def run_rows(
    task: Task,
    rows: Sequence[Row],
    *,
    episodes: int | None,
    seed: int,
    out: Path,
    options: Any = None,
    workers: int = 1,
    only: Sequence[str] = (),
    max_decisions: int | None = None,
    partial: bool = False,
) -> dict[str, Any]:
    """Each row's ExperimentResult (run, or resumed from OUT/<row>), by row name; with
    `partial`, nothing runs: each row as its folder holds it (`read_row`)."""
    from gamellm.llm import make_client

    results: dict[str, Any] = {}
    for row in rows:
        if only and not any(pattern in row.name for pattern in only):
            continue
        if partial:
            found = read_row(task, row, out / row.slug)
            if found is not None:
                wanted = task.episode_count(
                    options if options is not None else task.default_options(), episodes
                )
                found.partial = len(found.records[row.planner]) < wanted
                results[row.name] = found
            continue
        client = make_client(row.model, cache=False) if row.model else None
        design = replace(task.default_design, **row.design)
        results[row.name] = run_experiment(
            task,
            [row.planner],
            episodes=episodes,
            seed=seed,
            options=options,
            design=design,
            client=client,
            model_spec=row.model,
            workers=workers if row.model is None else 1,
            out_dir=out / row.slug,
            resume=True,
            progress=False,
            max_decisions=max_decisions,
        )
    return results


def row_records(result: Any, row: Row, offset: int = 0) -> list[EpisodeRecord]:
    """The row's records renamed to the row (and shifted by `offset` episodes, so that two
    splits can be paired as one list)."""
    own = result.records[row.planner]
    return [replace(r, planner=row.name, episode=r.episode + offset) for r in own]


def key_pairs(rows: Sequence[Row]) -> list[tuple[str, str]]:
    """The pairs the paired block reports (see the module docstring), each once."""
    names = {r.name: r for r in rows}
    pairs: list[tuple[str, str]] = []

    def add(a: str, b: str) -> None:
        if a in names and b in names and a != b and (a, b) not in pairs and (b, a) not in pairs:
            pairs.append((a, b))

    for row in rows:
        add(row.name, "heuristic")
    for row in rows:
        if row.planner == "game-llm":
            add(row.name, row.name.replace("game-llm", "direct-llm", 1))
        if row.model == "local":
            add(row.name, row.name.replace(" local ", " null:random ", 1))
        if "order=fixed" in row.name:
            add(row.name, row.name.replace("order=fixed", "order=shuffled"))
    return pairs


def paired_block(
    task: Task, rows: Sequence[Row], records: dict[str, list[EpisodeRecord]], **context: Any
) -> None:
    """Print one `paired` line per key pair that both rows played."""
    for a, b in key_pairs([r for r in rows if r.name in records]):
        result = compare(task, a, b, records[a], records[b])
        if result is not None:
            emit(**{"benchmark": f"{task.name}-paired", **context, **result})


def row_line(task: Task, row: Row, summary: dict[str, Any], **context: Any) -> dict[str, Any]:
    """The JSON fields of one row's summary line."""
    line: dict[str, Any] = {
        "benchmark": f"{task.name}-comparison",
        **context,
        "row": row.name,
        "planner": row.planner,
        "model": row.model,
        "scoring": row.scoring,
        "option_order": row.design.get("option_order", "shuffled") if row.model else None,
    }
    for key, value in summary.items():
        if key in ("planner", "llm"):
            continue
        line[key] = _rounded(value)
    if row.model:
        usage = summary["llm"]
        line["llm_calls"] = usage["calls"]
        line["llm_failures"] = usage["failures"]
    return line


def _rounded(value: Any) -> Any:
    if isinstance(value, float):
        return round(value, 4)
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return value


def tied_lines(task: Task, rows: Sequence[Row], summaries: dict[str, dict[str, Any]]) -> None:
    """The share of tied table cells per model and scoring (game-llm rows only)."""
    for row in rows:
        s = summaries.get(row.name)
        if row.planner != "game-llm" or s is None or "tied_cell_fraction" not in s:
            continue
        emit(
            benchmark=f"{task.name}-tied-cells",
            model=row.model,
            scoring=row.scoring,
            option_order=row.design.get("option_order", "shuffled"),
            tables=s["tables"],
            tied_cell_fraction=round(s["tied_cell_fraction"], 4),
        )


def report(
    task: Task, rows: Sequence[Row], results: dict[str, Any], **context: Any
) -> dict[str, list[EpisodeRecord]]:
    """Print the row lines, the tied-cell lines and the paired block of one run of `rows`;
    return each row's records (renamed to the row) for further pairing."""
    summaries, records = {}, {}
    for row in rows:
        if row.name not in results:
            continue
        summaries[row.name] = results[row.name].summaries[0].to_json()
        records[row.name] = row_records(results[row.name], row)
        line = row_line(task, row, summaries[row.name], **context)
        if getattr(results[row.name], "partial", False):
            played = sorted(r.seed for r in records[row.name])
            line.update(partial=True, seeds=[played[0], played[-1]])
        emit(**line)
    tied_lines(task, rows, summaries)
    paired_block(task, rows, records, **context)
    return records
