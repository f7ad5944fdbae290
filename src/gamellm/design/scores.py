"""Score tables (paper §3.1.1): the model scores every joint action in one call.

The answer is a compact table whose shape the JSON schema fixes (rows = first agent's options,
columns = second agent's, deeper levels for more agents; integers SCORE_MIN..SCORE_MAX, enforced
at decoding where the backend can). It is validated again (a missing, duplicated, extra or
non-numeric entry is re-asked with the problem quoted, never filled in) and becomes a
`NormalFormGame`.
"""

from __future__ import annotations

import math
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
    letters,
    log_for,
)
from gamellm.errors import InputError
from gamellm.games import NormalFormGame
from gamellm.llm import Usage
from gamellm.templates import render_file

SCORE_MIN, SCORE_MAX = 0, 10
#: the full tables' modes: one team score per joint action, or one score per player
TABLE_MODES = ("team", "per-player")
#: every `--scores` mode: the full tables', and the factored parts (`design.factored`)
SCORE_MODES = (*TABLE_MODES, "factored")


def nested_schema(sizes: Sequence[int]) -> dict[str, Any]:
    """A fixed-shape nested array of integers in [SCORE_MIN, SCORE_MAX]."""
    inner: dict[str, Any] = {"type": "integer", "minimum": SCORE_MIN, "maximum": SCORE_MAX}
    for n in reversed(sizes):
        inner = {"type": "array", "items": inner, "minItems": n, "maxItems": n}
    return inner


def table_schema(sizes: Sequence[int], agents: Sequence[str], scores: str = "team") -> dict:
    """JSON schema of the score table: {"scores": nested} or {"scores": {agent: nested}}."""
    if scores not in TABLE_MODES:
        raise InputError(f"scores: expected one of {', '.join(TABLE_MODES)}, got {scores!r}")
    nested = nested_schema(sizes)
    if scores == "team":
        body: dict[str, Any] = nested
    else:
        body = {
            "type": "object",
            "properties": {agent: nested for agent in agents},
            "required": list(agents),
            "additionalProperties": False,
        }
    return {
        "type": "object",
        "properties": {"scores": body},
        "required": ["scores"],
        "additionalProperties": False,
    }


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and np.isfinite(value)


def check_table(
    table: Any,
    sizes: Sequence[int],
    agents: Sequence[str],
    where: str = "scores",
) -> np.ndarray:
    """The table as an array of shape `sizes`, or ValueError naming the first bad entry.

    Each level must hold exactly one entry per option of its agent: fewer is "missing", more is
    "extra" (a duplicated row shows up as one too many); entries must be numbers in range.
    """
    if not isinstance(table, list):
        raise ValueError(
            f"{where} must be a list (one entry per {agents[0]} option), got {type(table).__name__}"
        )
    n = sizes[0]
    tags = letters(n)
    if len(table) < n:
        raise ValueError(
            f"{where} is missing entries: it has {len(table)}, expected {n} (one per "
            f"{agents[0]} option {tags[0]}..{tags[-1]}, in that order)"
        )
    if len(table) > n:
        raise ValueError(
            f"{where} has extra entries: it has {len(table)}, expected exactly {n} (one per "
            f"{agents[0]} option {tags[0]}..{tags[-1]}; no option may appear twice)"
        )
    if len(sizes) == 1:
        out = np.empty(n)
        for k, value in enumerate(table):
            if not _is_number(value):
                raise ValueError(f"{where}[{k}] (option {tags[k]}) is {value!r}, not a number")
            if not SCORE_MIN <= value <= SCORE_MAX:
                raise ValueError(
                    f"{where}[{k}] (option {tags[k]}) is {value}, outside {SCORE_MIN}..{SCORE_MAX}"
                )
            out[k] = float(value)
        return out
    return np.stack(
        [
            check_table(row, sizes[1:], agents[1:], f"{where}[{k}] ({agents[0]} {tags[k]})")
            for k, row in enumerate(table)
        ]
    )


def parse_scores(
    data: Any, sizes: Sequence[int], agents: Sequence[str], scores: str = "team"
) -> np.ndarray:
    """Validate an answer and return payoffs of shape ``(n_agents, *sizes)``; ValueError if bad."""
    if not isinstance(data, Mapping):
        raise ValueError('the answer must be a JSON object with the key "scores"')
    extra = sorted(set(data) - {"scores"})
    if extra:
        raise ValueError(f'unexpected key(s) {", ".join(map(repr, extra))}: only "scores"')
    if "scores" not in data:
        raise ValueError('the key "scores" is missing')
    body = data["scores"]
    if scores == "team":
        team = check_table(body, sizes, agents)
        return np.stack([team] * len(agents))
    if not isinstance(body, Mapping):
        raise ValueError('"scores" must be an object with one table per agent')
    missing = [a for a in agents if a not in body]
    if missing:
        raise ValueError(f'"scores" is missing the table of {", ".join(missing)}')
    unknown = sorted(set(body) - set(agents))
    if unknown:
        raise ValueError(f'"scores" has tables for unknown agents {", ".join(unknown)}')
    return np.stack([check_table(body[a], sizes, agents, f"scores[{a}]") for a in agents])


def _table_instructions(prompt: DecisionPrompt, scores: str) -> str:
    agents = prompt.agents
    sizes = [len(prompt.options[a]) for a in agents]
    first, second = agents[0], agents[1]
    rows = (
        f"{sizes[0]} rows, one per {first} option {letters(sizes[0])[0]}..{letters(sizes[0])[-1]}"
    )
    cols = (
        f"{sizes[1]} integers per row, one per {second} option "
        f"{letters(sizes[1])[0]}..{letters(sizes[1])[-1]}"
    )
    deeper = "".join(f", then one level per {a} option" for a in agents[2:])
    shape = f"{rows}; {cols}{deeper}"
    if scores == "team":
        return render_file(
            "gamellm.design",
            "prompts/payoff_team_format.txt",
            shape=shape,
            lo=SCORE_MIN,
            hi=SCORE_MAX,
        )
    return render_file(
        "gamellm.design",
        "prompts/payoff_per_player_format.txt",
        shape=shape,
        lo=SCORE_MIN,
        hi=SCORE_MAX,
        agents=", ".join(agents),
    )


def _expected_payoffs(
    response: Any, greedy: np.ndarray, agents: Sequence[str], scores: str
) -> np.ndarray:
    """Each cell's expected score under the model's value probabilities."""
    out = np.empty_like(greedy)
    for index in np.ndindex(*greedy.shape):
        player, cell = index[0], index[1:]
        if scores == "team":
            if player:
                out[index] = out[(0, *cell)]
                continue
            path: tuple[str | int, ...] = ("scores", *cell)
        else:
            path = ("scores", agents[player], *cell)
        out[index] = expected_leaf(response, path, float(greedy[index]))
    return out


def design_game(
    prompt: DecisionPrompt,
    client: Any,
    scores: str = "team",
    usage: Usage | None = None,
    max_tokens: int | None = None,
    retries: int = 2,
    plan: CallPlan | None = None,
    log: CallLog | None = None,
) -> NormalFormGame:
    """The model scores every joint action; returns the validated `NormalFormGame`.

    One call, or `plan.votes` calls whose tables are averaged; with `plan.scoring ==
    "expected"` each cell is the expected score under the model's probabilities of the allowed
    scores instead of its one greedy integer. Raises `gamellm.llm.LLMOutputError` if no valid
    table came back after `retries` re-asks.
    """
    check_prompt(prompt)
    if scores not in TABLE_MODES:
        raise InputError(
            f"scores: expected one of {', '.join(TABLE_MODES)}, got {scores!r} (factored "
            "scores: gamellm.design.design_factored_game)"
        )
    plan, log = plan or CallPlan(), log_for(usage, log)
    agents = prompt.agents
    sizes = [len(prompt.options[a]) for a in agents]
    responses = ask(
        prompt,
        client,
        "payoff_user.txt",
        schema=table_schema(sizes, agents, scores),
        validate=lambda data: parse_scores(data, sizes, agents, scores),
        max_tokens=max_tokens
        or answer_budget(math.prod(sizes) * (1 if scores == "team" else len(sizes))),
        plan=plan,
        log=log,
        retries=retries,
        format=_table_instructions(prompt, scores),
    )
    tables = [
        _expected_payoffs(r, r.data, agents, scores) if plan.scoring == "expected" else r.data
        for r in responses
    ]
    payoffs = np.mean(np.stack(tables), axis=0)
    return NormalFormGame(
        agents, [list(prompt.options[a]) for a in agents], payoffs, name="llm-designed"
    )
