"""Factored score tables (`--scores factored`): the model scores parts, not every joint action.

A full table asks for one number per joint action, A^N for N agents with A options each. A
factored answer asks for each agent's options on their own (one integer per option) and, for
each pair of agents whose choices interact (`DecisionPrompt.pairs`, which the task declares)
and who both have a choice (`asked_pairs`), one table of the two agents' options; a joint
action's team value is the sum of its unary and pairwise parts, a polymatrix team game
(`gamellm.games.FactoredGame`). That is N·A + A² per
pair numbers: quadratic in the agents, not exponential. The answer's shape is fixed by its JSON
schema (integers SCORE_MIN..SCORE_MAX) and validated again; a bad answer is re-asked with the
problem quoted, never filled in.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from gamellm.design.decision import (
    CallLog,
    CallPlan,
    DecisionPrompt,
    answer_budget,
    ask,
    check_prompt,
    expected_leaf,
    log_for,
)
from gamellm.design.scores import SCORE_MAX, SCORE_MIN, check_table, nested_schema
from gamellm.games import FactoredGame
from gamellm.llm import Usage
from gamellm.templates import render_file

#: the `--scores` value of factored tables
FACTORED = "factored"
#: the score that says two options neither help nor hurt each other
PAIR_NEUTRAL = (SCORE_MIN + SCORE_MAX) // 2


def pair_key(first: str, second: str) -> str:
    """The answer's key of the table of agents `first` and `second`."""
    return f"{first} & {second}"


def asked_pairs(prompt: DecisionPrompt) -> list[tuple[int, int]]:
    """The pairs a factored answer has a table for: the interacting pairs in which both agents
    have a choice (an agent with one option adds a constant to any pair it is in)."""
    sizes = prompt.sizes
    return [(i, j) for i, j in prompt.pairs if sizes[i] > 1 and sizes[j] > 1]


def factored_count(sizes: Sequence[int], pairs: Sequence[tuple[int, int]]) -> int:
    """How many numbers a factored answer holds: one per option, one per pair of options."""
    return int(sum(sizes) + sum(sizes[i] * sizes[j] for i, j in pairs))


def factored_schema(
    sizes: Sequence[int], agents: Sequence[str], pairs: Sequence[tuple[int, int]]
) -> dict[str, Any]:
    """JSON schema of a factored answer: {"unary": {agent: [...]}, "pairs": {"A & B": [[...]]}}
    ("pairs" only when some pair interacts)."""
    unary = {
        "type": "object",
        "properties": {a: nested_schema([n]) for a, n in zip(agents, sizes, strict=True)},
        "required": list(agents),
        "additionalProperties": False,
    }
    properties: dict[str, Any] = {"unary": unary}
    if pairs:
        keys = [pair_key(agents[i], agents[j]) for i, j in pairs]
        properties["pairs"] = {
            "type": "object",
            "properties": {
                key: nested_schema([sizes[i], sizes[j]])
                for key, (i, j) in zip(keys, pairs, strict=True)
            },
            "required": keys,
            "additionalProperties": False,
        }
    return {
        "type": "object",
        "properties": properties,
        "required": list(properties),
        "additionalProperties": False,
    }


def _strict_keys(body: Any, wanted: Sequence[str], where: str) -> Mapping[str, Any]:
    if not isinstance(body, Mapping):
        raise ValueError(f"{where} must be a JSON object, got {type(body).__name__}")
    missing = [k for k in wanted if k not in body]
    if missing:
        raise ValueError(f"{where} is missing {', '.join(map(repr, missing))}")
    unknown = sorted(set(body) - set(wanted))
    if unknown:
        raise ValueError(
            f"{where} has unexpected key(s) {', '.join(map(repr, unknown))}; expected exactly "
            f"{', '.join(map(repr, wanted))}"
        )
    return body


def parse_factored(
    data: Any, sizes: Sequence[int], agents: Sequence[str], pairs: Sequence[tuple[int, int]]
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Validate a factored answer: each agent's unary scores and each pair's table, in the
    order of `agents` and `pairs`; ValueError naming the first bad entry."""
    top = ["unary", "pairs"] if pairs else ["unary"]
    body = _strict_keys(data, top, "the answer")
    unary_body = _strict_keys(body["unary"], list(agents), '"unary"')
    unary = [
        check_table(unary_body[a], [n], [a], f"unary[{a}]")
        for a, n in zip(agents, sizes, strict=True)
    ]
    pairwise: list[np.ndarray] = []
    if pairs:
        keys = [pair_key(agents[i], agents[j]) for i, j in pairs]
        pair_body = _strict_keys(body["pairs"], keys, '"pairs"')
        for key, (i, j) in zip(keys, pairs, strict=True):
            pairwise.append(
                check_table(
                    pair_body[key], [sizes[i], sizes[j]], [agents[i], agents[j]], f"pairs[{key}]"
                )
            )
    return unary, pairwise


def _instructions(prompt: DecisionPrompt, pairs: Sequence[tuple[int, int]]) -> str:
    agents = prompt.agents
    pairs_text = ""
    if pairs:
        pairs_text = render_file(
            "gamellm.design",
            "prompts/factored_pairs_format.txt",
            pairs=", ".join(f'"{pair_key(agents[i], agents[j])}"' for i, j in pairs),
            lo=SCORE_MIN,
            hi=SCORE_MAX,
            mid=PAIR_NEUTRAL,
        )
    head = render_file(
        "gamellm.design",
        "prompts/factored_format.txt",
        pairs_key=', "pairs": {...}' if pairs else "",
        agents=", ".join(agents),
        lo=SCORE_MIN,
        hi=SCORE_MAX,
    )
    return f"{head}\n{pairs_text}".strip()


def _expected(
    response: Any, agents: Sequence[str], pairs: Sequence[tuple[int, int]]
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The answer's parts with every integer replaced by its expected score under the model's
    value probabilities (its greedy value where it has none)."""
    unary, pairwise = response.data
    exp_unary = [
        np.array([expected_leaf(response, ("unary", a, k), float(v)) for k, v in enumerate(u)])
        for a, u in zip(agents, unary, strict=True)
    ]
    exp_pairs = []
    for (i, j), table in zip(pairs, pairwise, strict=True):
        key = pair_key(agents[i], agents[j])
        out = np.empty_like(table)
        for r, c in np.ndindex(*table.shape):
            out[r, c] = expected_leaf(response, ("pairs", key, r, c), float(table[r, c]))
        exp_pairs.append(out)
    return exp_unary, exp_pairs


def design_factored_game(
    prompt: DecisionPrompt,
    client: Any,
    usage: Usage | None = None,
    max_tokens: int | None = None,
    retries: int = 2,
    plan: CallPlan | None = None,
    log: CallLog | None = None,
) -> FactoredGame:
    """The model scores each agent's options and each interacting pair's; returns the
    validated `FactoredGame` (votes averaged; expected scores with `plan.scoring ==
    "expected"`). Raises `gamellm.llm.LLMOutputError` if no valid answer came back after
    `retries` re-asks. `max_tokens` defaults to `answer_budget` of the answer's numbers."""
    check_prompt(prompt)
    plan, log = plan or CallPlan(), log_for(usage, log)
    agents, sizes, pairs = prompt.agents, prompt.sizes, asked_pairs(prompt)
    responses = ask(
        prompt,
        client,
        "factored_user.txt",
        schema=factored_schema(sizes, agents, pairs),
        validate=lambda data: parse_factored(data, sizes, agents, pairs),
        max_tokens=max_tokens or answer_budget(factored_count(sizes, pairs)),
        plan=plan,
        log=log,
        retries=retries,
        format=_instructions(prompt, pairs),
    )
    answers = [
        _expected(r, agents, pairs) if plan.scoring == "expected" else r.data for r in responses
    ]
    unary = [np.mean([a[0][k] for a in answers], axis=0) for k in range(len(agents))]
    pairwise = {pair: np.mean([a[1][n] for a in answers], axis=0) for n, pair in enumerate(pairs)}
    return FactoredGame(
        agents,
        [list(prompt.options[a]) for a in agents],
        unary,
        pairwise,
        name="llm-designed",
    )
