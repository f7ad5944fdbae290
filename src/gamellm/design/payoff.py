"""The payoff designer (paper §3.1.1): an LLM scores every joint action in one call.

Task-neutral: a `DecisionPrompt` carries the scene text, the objective text and each agent's
legal actions; the designer renders a prompt template (a file under `design/prompts/`), asks for
a compact score table whose shape is fixed by the JSON schema (rows = first agent's options,
columns = second agent's, deeper levels for more agents; integers 0..10, enforced at decoding
where the backend can), validates it through the client's `validate` hook (a missing, duplicated,
extra or non-numeric entry is re-asked with the problem quoted — never filled in) and returns a
`NormalFormGame`. `prune_options` is the optional first call that keeps the K most sensible
options per agent; `choose_directly` is the Direct-LLM baseline's single call.
"""

from __future__ import annotations

import importlib.resources
import string
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gamellm.errors import InputError
from gamellm.games import NormalFormGame

SCORE_MIN, SCORE_MAX = 0, 10
SCORE_MODES = ("team", "per-player")


@dataclass(frozen=True)
class DecisionPrompt:
    """Everything a prompt needs about one decision, with no task-specific types."""

    scene: str
    objective: str
    options: Mapping[str, Sequence[str]]  # agent -> legal action labels, in a fixed order
    system: str = ""

    @property
    def agents(self) -> tuple[str, ...]:
        return tuple(self.options)


@dataclass
class CallRecord:
    """What one designer call cost: filled in from the LLM response."""

    calls: int = 0
    retries: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_s: float = 0.0
    cached: int = 0
    raw: list[str] = field(default_factory=list)

    def add(self, response: Any) -> None:
        """Count one `LLMResponse`; like the LLM layer, a cache hit is a call that spends no
        tokens."""
        self.calls += 1
        self.retries += int(response.retries)
        if not response.cached:
            self.prompt_tokens += int(response.prompt_tokens)
            self.completion_tokens += int(response.completion_tokens)
        self.latency_s += float(response.latency_s)
        self.cached += int(bool(response.cached))
        self.raw.append(response.text)


def letters(n: int) -> list[str]:
    """Option letters A, B, C, ... (then AA, AB, ... past 26)."""
    alphabet = string.ascii_uppercase
    out = []
    for i in range(n):
        out.append(alphabet[i] if i < 26 else alphabet[i // 26 - 1] + alphabet[i % 26])
    return out


def prompt_template(name: str) -> str:
    """A prompt template shipped in gamellm/design/prompts/."""
    return (importlib.resources.files("gamellm.design") / "prompts" / name).read_text("utf-8")


def _option_block(prompt: DecisionPrompt) -> str:
    lines = []
    for agent, options in prompt.options.items():
        lines.append(f"{agent} options:")
        lines.extend(
            f"  {tag}) {label}" for tag, label in zip(letters(len(options)), options, strict=True)
        )
    return "\n".join(lines)


def _messages(system: str, user: str) -> list[dict[str, str]]:
    return [
        {"role": "system", "content": system.strip()},
        {"role": "user", "content": user.strip()},
    ]


def _ask(
    prompt: DecisionPrompt,
    client: Any,
    template: str,
    *,
    schema: dict[str, Any],
    validate: Any,
    max_tokens: int,
    record: CallRecord | None,
    retries: int,
    **fields: Any,
) -> Any:
    """One structured call: the user template filled with the scene, objective, options and
    `fields`, the prompt's (or the default) system text, the paper's sampling settings; the
    usage goes to `record`. Returns the validated data."""
    user = prompt_template(template).format(
        scene=prompt.scene.strip(),
        objective=prompt.objective.strip(),
        options=_option_block(prompt),
        **fields,
    )
    system = prompt.system or prompt_template("payoff_system.txt")
    response = client.complete(
        _messages(system, user),
        schema=schema,
        validate=validate,
        temperature=0.0,
        top_p=1.0,
        max_tokens=max_tokens,
        retries=retries,
    )
    if record is not None:
        record.add(response)
    return response.data


def _check_prompt(prompt: DecisionPrompt) -> None:
    if len(prompt.options) < 2:
        raise InputError("options: a joint decision needs at least two agents")
    for agent, options in prompt.options.items():
        if not options:
            raise InputError(f"options[{agent}]: no legal action")
        if len(set(options)) != len(options):
            raise InputError(f"options[{agent}]: duplicated action labels")


# --------------------------------------------------------------------------- score tables


def _nested_schema(sizes: Sequence[int]) -> dict[str, Any]:
    """A fixed-shape nested array of integers in [SCORE_MIN, SCORE_MAX]."""
    inner: dict[str, Any] = {"type": "integer", "minimum": SCORE_MIN, "maximum": SCORE_MAX}
    for n in reversed(sizes):
        inner = {"type": "array", "items": inner, "minItems": n, "maxItems": n}
    return inner


def table_schema(sizes: Sequence[int], agents: Sequence[str], scores: str = "team") -> dict:
    """JSON schema of the score table: {"scores": nested} or {"scores": {agent: nested}}."""
    if scores not in SCORE_MODES:
        raise InputError(f"scores: expected one of {', '.join(SCORE_MODES)}, got {scores!r}")
    nested = _nested_schema(sizes)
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
    """Validate an answer and return payoffs of shape (n_agents, *sizes); ValueError if bad."""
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
        return prompt_template("payoff_team_format.txt").format(
            shape=shape, lo=SCORE_MIN, hi=SCORE_MAX
        )
    return prompt_template("payoff_per_player_format.txt").format(
        shape=shape, lo=SCORE_MIN, hi=SCORE_MAX, agents=", ".join(agents)
    )


def design_game(
    prompt: DecisionPrompt,
    client: Any,
    scores: str = "team",
    record: CallRecord | None = None,
    max_tokens: int = 1024,
    retries: int = 2,
) -> NormalFormGame:
    """One LLM call scoring every joint action; returns the validated `NormalFormGame`.

    Raises `gamellm.llm.LLMOutputError` if no valid table came back after `retries` re-asks.
    """
    _check_prompt(prompt)
    if scores not in SCORE_MODES:
        raise InputError(f"scores: expected one of {', '.join(SCORE_MODES)}, got {scores!r}")
    agents = prompt.agents
    sizes = [len(prompt.options[a]) for a in agents]
    payoffs = _ask(
        prompt,
        client,
        "payoff_user.txt",
        schema=table_schema(sizes, agents, scores),
        validate=lambda data: parse_scores(data, sizes, agents, scores),
        max_tokens=max_tokens,
        record=record,
        retries=retries,
        format=_table_instructions(prompt, scores),
    )
    return NormalFormGame(
        agents, [list(prompt.options[a]) for a in agents], payoffs, name="llm-designed"
    )


# --------------------------------------------------------------------------- pruning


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
    record: CallRecord | None = None,
    retries: int = 2,
) -> DecisionPrompt:
    """First call of `--prune K`: the LLM rates each option alone; the K best per agent stay.

    Rating every option (a fixed-length list the schema enforces) instead of naming K of them
    keeps the answer always well-formed; ties keep the earlier option. Options are kept in their
    original order.
    """
    _check_prompt(prompt)
    if keep < 1:
        raise InputError(f"prune: K must be at least 1, got {keep}")
    if all(len(opts) <= keep for opts in prompt.options.values()):
        return prompt
    ratings = _ask(
        prompt,
        client,
        "prune_user.txt",
        schema=_prune_schema(prompt),
        validate=lambda data: _parse_relevance(data, prompt),
        max_tokens=512,
        record=record,
        retries=retries,
        keep=keep,
        lo=SCORE_MIN,
        hi=SCORE_MAX,
        agents=", ".join(prompt.agents),
    )
    kept: dict[str, list[str]] = {}
    for agent, opts in prompt.options.items():
        rating = ratings[agent]
        order = sorted(range(len(opts)), key=lambda i: (-rating[i], i))[:keep]
        kept[agent] = [opts[i] for i in sorted(order)]
    return DecisionPrompt(prompt.scene, prompt.objective, kept, prompt.system)


# --------------------------------------------------------------------------- direct choice


def _choice_schema(prompt: DecisionPrompt) -> dict[str, Any]:
    props = {
        agent: {"type": "string", "enum": letters(len(opts))}
        for agent, opts in prompt.options.items()
    }
    return {
        "type": "object",
        "properties": props,
        "required": list(props),
        "additionalProperties": False,
    }


def _parse_choice(data: Any, prompt: DecisionPrompt) -> dict[str, str]:
    if not isinstance(data, Mapping):
        raise ValueError("the answer must be a JSON object with one option letter per agent")
    out = {}
    for agent, opts in prompt.options.items():
        tag = data.get(agent)
        tags = letters(len(opts))
        if tag not in tags:
            raise ValueError(f"{agent}: {tag!r} is not one of the option letters {', '.join(tags)}")
        out[agent] = opts[tags.index(tag)]
    unknown = sorted(set(data) - set(prompt.agents))
    if unknown:
        raise ValueError(f"unexpected key(s) {', '.join(unknown)}")
    return out


def choose_directly(
    prompt: DecisionPrompt, client: Any, record: CallRecord | None = None, retries: int = 2
) -> dict[str, str]:
    """The Direct-LLM baseline: one call, one option letter per agent, zero-shot."""
    _check_prompt(prompt)
    choice = _ask(
        prompt,
        client,
        "direct_user.txt",
        schema=_choice_schema(prompt),
        validate=lambda data: _parse_choice(data, prompt),
        max_tokens=64,
        record=record,
        retries=retries,
        agents=", ".join(prompt.agents),
    )
    return dict(choice)
