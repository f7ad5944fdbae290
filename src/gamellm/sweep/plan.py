"""`--dry-run`: the cells, the episodes and the model calls a sweep expects, without running it.

An LLM cell's calls are estimated from one pilot episode of its planner and design, played with
the instant `null:first` model (no cache, nothing written): calls per episode × episodes. A
real model's episodes can be longer or shorter, and re-asks come on top. A tuning run with the
LLM tuner makes at most 3 calls per round (2, plus a re-ask when it repeats a round).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from gamellm.errors import GameLLMError
from gamellm.harness.episode import play_episode
from gamellm.harness.records import EpisodeJob
from gamellm.harness.registry import get_task
from gamellm.llm import make_client
from gamellm.planners import DesignOptions
from gamellm.sweep.cells import EPISODES, Cell, Expansion, units
from gamellm.sweep.spec import SweepSpec

PILOT_MODEL = "null:first"
TUNING_CALLS_PER_ROUND = 3


@dataclass
class Plan:
    """What a sweep would run."""

    cells: list[dict[str, Any]]
    episodes: int
    tuning_runs: int
    model_calls: dict[str, int]
    not_applicable: int
    excluded: int
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {
            "dry_run": True,
            "cells": self.cells,
            "episodes": self.episodes,
            "tuning_runs": self.tuning_runs,
            "model_calls": self.model_calls,
            "skipped": {"not_applicable": self.not_applicable, "excluded": self.excluded},
            "notes": self.notes,
        }


def _pilot_calls(spec: SweepSpec, cell: Cell, cache: dict[str, int | None]) -> int | None:
    """Model calls of one pilot episode of the cell's planner and design (None: it failed)."""
    params = cell.params
    key = json.dumps(
        [
            params["task"],
            params["planner"],
            params["design"],
            params["options"],
            params["max_decisions"],
            params["seed"],
        ],
        sort_keys=True,
    )
    if key not in cache:
        task = get_task(str(params["task"]))
        client = make_client(PILOT_MODEL, cache=False)
        job = EpisodeJob(str(params["planner"]), 0, int(params["seed"]))
        try:
            record = play_episode(
                task,
                spec.tasks[task.name].parsed,
                DesignOptions(**params["design"]),
                job,
                client,
                params["max_decisions"],
            )
            cache[key] = record.llm.calls
        except (GameLLMError, ValueError, RuntimeError):
            cache[key] = None
    return cache[key]


def plan_sweep(spec: SweepSpec, expansion: Expansion, pilot: bool = True) -> Plan:
    """The plan of `expansion` (see the module docstring)."""
    rows: list[dict[str, Any]] = []
    calls: dict[str, int] = {}
    pilots: dict[str, int | None] = {}
    episodes = tuning_runs = 0
    unknown = False
    for cell in expansion.cells:
        params = cell.params
        expected: int | None = 0
        if cell.kind == EPISODES:
            task = get_task(str(params["task"]))
            count = units(cell, task)
            episodes += count
            if cell.model is not None:
                per = _pilot_calls(spec, cell, pilots) if pilot else None
                expected = None if per is None else per * int(params["episodes"])
        else:
            count = 1
            tuning_runs += 1
            if cell.model is not None:
                expected = TUNING_CALLS_PER_ROUND * int(params["rounds"])
        if cell.model is not None:
            if expected is None:
                unknown = True
            else:
                calls[cell.model] = calls.get(cell.model, 0) + expected
        rows.append(
            {
                "id": cell.id,
                "kind": cell.kind,
                "label": cell.label(),
                "model": cell.model,
                "episodes": count if cell.kind == EPISODES else 0,
                "model_calls": expected if cell.model is not None else 0,
                "params": dict(params),
            }
        )
    notes = []
    if any(c.model is not None and c.kind == EPISODES for c in expansion.cells):
        notes.append(
            f"model calls of LLM cells: one pilot episode per planner setting with {PILOT_MODEL}"
            " × episodes (a real model's episodes differ; re-asks come on top)"
        )
    if any(c.model is not None and c.kind != EPISODES for c in expansion.cells):
        notes.append(f"LLM tuning runs: at most {TUNING_CALLS_PER_ROUND} calls per round")
    if unknown:
        notes.append("some pilot episodes failed: their cells' calls are unknown ('?')")
    for name, expected in calls.items():
        budget = spec.models[name].limits.budget
        if budget is not None and expected > budget:
            notes.append(f"model {name}: about {expected} calls expected, budget {budget}")
    return Plan(
        rows, episodes, tuning_runs, calls, expansion.not_applicable, expansion.excluded, notes
    )


def plan_rows(plan: Plan) -> Sequence[dict[str, Any]]:
    """Rows of the dry run's table."""
    return [
        {
            **row,
            "model": row["model"] or "-",
            "calls": "?" if row["model_calls"] is None else str(row["model_calls"] or ""),
        }
        for row in plan.cells
    ]
