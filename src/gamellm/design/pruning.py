"""Pruning (`--prune K`): a first call in which the model rates each option on its own; the K
best-rated options of each agent are kept for the score table."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from gamellm.design.decision import (
    CallLog,
    CallPlan,
    DecisionPrompt,
    ask,
    check_prompt,
    expected_leaf,
    log_for,
)
from gamellm.design.scores import SCORE_MAX, SCORE_MIN, check_table
from gamellm.errors import InputError
from gamellm.llm import Usage


def _prune_schema(prompt: DecisionPrompt) -> dict[str, Any]:
    props = {
        agent: {
            "type": "array",
            "items": {"type": "integer", "minimum": SCORE_MIN, "maximum": SCORE_MAX},
            "minItems": len(opts),
            "maxItems": len(opts),
        }
        for agent, opts in prompt.options.items()
    }
    return {
        "type": "object",
        "properties": props,
        "required": list(props),
        "additionalProperties": False,
    }


def _parse_relevance(data: Any, prompt: DecisionPrompt) -> dict[str, np.ndarray]:
    if not isinstance(data, Mapping):
        raise ValueError("the answer must be a JSON object with one list per agent")
    unknown = sorted(set(data) - set(prompt.agents))
    if unknown:
        raise ValueError(f"unexpected key(s) {', '.join(unknown)}: only {', '.join(prompt.agents)}")
    out = {}
    for agent, opts in prompt.options.items():
        if agent not in data:
            raise ValueError(f"the list for {agent} is missing")
        out[agent] = check_table(data[agent], [len(opts)], [agent], where=agent)
    return out


def prune_options(
    prompt: DecisionPrompt,
    client: Any,
    keep: int,
    usage: Usage | None = None,
    retries: int = 2,
    plan: CallPlan | None = None,
    log: CallLog | None = None,
) -> DecisionPrompt:
    """First call of `--prune K`: the LLM rates each option alone; the K best per agent stay.

    Rating every option (a fixed-length list the schema enforces) instead of naming K of them
    keeps the answer always well-formed. Ratings of several votes are averaged (expected ratings
    with `plan.scoring == "expected"`); ties go by the plan's tie-break order (the earlier
    option without a generator). Options are kept in the order they were given.
    """
    plan, log = plan or CallPlan(), log_for(usage, log)
    check_prompt(prompt)
    if keep < 1:
        raise InputError(f"prune: K must be at least 1, got {keep}")
    if all(len(opts) <= keep for opts in prompt.options.values()):
        return prompt
    responses = ask(
        prompt,
        client,
        "prune_user.txt",
        schema=_prune_schema(prompt),
        validate=lambda data: _parse_relevance(data, prompt),
        max_tokens=512,
        plan=plan,
        log=log,
        retries=retries,
        keep=keep,
        lo=SCORE_MIN,
        hi=SCORE_MAX,
        agents=", ".join(prompt.agents),
    )
    kept: dict[str, list[str]] = {}
    for agent, opts in prompt.options.items():
        rating = np.mean(
            [
                [
                    expected_leaf(r, (agent, i), float(r.data[agent][i]))
                    if plan.scoring == "expected"
                    else float(r.data[agent][i])
                    for i in range(len(opts))
                ]
                for r in responses
            ],
            axis=0,
        )
        ties = plan.order(len(opts))
        order = sorted(range(len(opts)), key=lambda i: (-rating[i], ties[i]))[:keep]
        kept[agent] = [opts[i] for i in sorted(order)]
    return prompt.with_options(kept)
