"""What the LLM planners share per decision: seeded option order and tie-breaks, the call plan,
and the decision log (scene, options as shown, the table, the choice, raw answers, cost).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from gamellm.design import CallPlan, DecisionPrompt
from gamellm.llm import Usage
from gamellm.planners.base import PromptAdapter
from gamellm.planners.options import DesignOptions

SEED_SPACE = 2**31  # call seeds stay within what every backend accepts


def failure(exc: Exception) -> dict[str, Any]:
    """What the decision log keeps of a decision that failed: the error and the answers the
    model gave that never validated."""
    out: dict[str, Any] = {"type": type(exc).__name__, "message": str(exc)}
    raw = getattr(exc, "raw_text", None)
    if raw is not None:
        out["last_answer"] = raw
        out["problems"] = list(getattr(exc, "errors", []))
    return out


class DecisionLog:
    """The per-decision bookkeeping of an LLM planner within one episode."""

    def __init__(self, design: DesignOptions) -> None:
        self.design = design
        self.seed = 0
        self.count = 0
        self.usage = Usage()
        self.trace: list[dict[str, Any]] = []
        self.tables = 0
        self.cells = 0
        self.tied_cells = 0

    def reset(self, seed: int) -> None:
        self.seed = seed
        self.count = 0
        self.usage = Usage()
        self.trace = []
        self.tables = self.cells = self.tied_cells = 0

    def generator(self, stream: int) -> np.random.Generator:
        """A generator for this decision (deterministic under the episode seed)."""
        return np.random.default_rng([self.seed, self.count, stream])

    def present(self, prompt: DecisionPrompt) -> tuple[DecisionPrompt, dict[str, list[int]]]:
        """The prompt with each agent's options in the order shown, and that order (indices into
        the task's order)."""
        order: dict[str, list[int]] = {}
        options: dict[str, list[str]] = {}
        rng = self.generator(1)
        for agent, labels in prompt.options.items():
            idx = list(range(len(labels)))
            if self.design.shuffled:
                idx = [int(i) for i in rng.permutation(len(labels))]
            order[agent] = idx
            options[agent] = [labels[i] for i in idx]
        return DecisionPrompt(prompt.scene, prompt.objective, options, prompt.system), order

    def plan(self) -> CallPlan:
        """The call plan of this decision: scoring, votes, seeds and the tie-break generator."""
        design = self.design
        seed = None
        if design.temperature > 0.0:
            seed = (self.seed * 7919 + self.count * 101) % SEED_SPACE
        return CallPlan(
            scoring=design.scoring,
            votes=design.votes,
            temperature=design.temperature,
            seed=seed,
            rng=self.generator(2) if design.shuffled else None,
            usage=self.usage,
        )

    def count_ties(self, team_values: np.ndarray) -> int:
        """Count a designed table's cells and those tied with its best (when more than one)."""
        values = np.asarray(team_values, dtype=float).ravel()
        top = int(np.sum(np.isclose(values, values.max(), rtol=0.0, atol=1e-9)))
        self.tables += 1
        self.cells += values.size
        tied = top if top > 1 else 0
        self.tied_cells += tied
        return tied

    def record(
        self,
        prompt: DecisionPrompt,
        order: Mapping[str, Sequence[int]],
        plan: CallPlan,
        before: Usage,
        started: float,
        chosen: Mapping[str, str],
        **extra: Any,
    ) -> None:
        """Append this decision to the log and move on to the next."""
        spent = self.usage.as_dict()
        for key, value in before.as_dict().items():
            spent[key] = round(spent[key] - value, 6) if key == "latency_s" else spent[key] - value
        self.trace.append(
            {
                "decision": self.count,
                "scene": prompt.scene,
                "objective": prompt.objective,
                "options": {a: list(o) for a, o in prompt.options.items()},
                "order": {a: list(o) for a, o in order.items()},
                "chosen": dict(chosen),
                "answers": list(plan.answers),
                "llm": spent,
                "seconds": round(time.perf_counter() - started, 6),
                **extra,
            }
        )
        self.count += 1

    def figures(self) -> dict[str, Any]:
        """The episode's figures the harness adds to its record."""
        if not self.tables:
            return {}
        return {"tables": self.tables, "cells": self.cells, "tied_cells": self.tied_cells}


class LoggedLLMPlanner:
    """What the LLM planners share: the model client, the task's prompt adapter, the design
    options and the decision log that keeps their usage, trace and figures."""

    def __init__(
        self, client: Any, adapter: PromptAdapter, design: DesignOptions | None = None
    ) -> None:
        self.client = client
        self.adapter = adapter
        self.design = design or DesignOptions()
        self.log = DecisionLog(self.design)

    @property
    def usage(self) -> Usage:
        return self.log.usage

    @property
    def trace(self) -> list[dict[str, Any]]:
        return self.log.trace

    def figures(self) -> dict[str, Any]:
        return self.log.figures()

    def reset(self, seed: int) -> None:
        self.log.reset(seed)
