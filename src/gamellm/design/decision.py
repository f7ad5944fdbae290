"""One decision as the payoff designer sees it, and the one way it asks the model about it.

Task-neutral: a `DecisionPrompt` carries the scene text, the objective text and each agent's
legal actions, with no task-specific types. `ask` renders a prompt template (a file under
`design/prompts/`), sends it with a JSON schema, validates each answer through the client's
`validate` hook (a bad answer is re-asked with the problem quoted, never filled in) and counts
what it cost. A `CallPlan` says how: greedy answers or the model's value probabilities
(`scoring`), how many answers to combine (`votes`, sampled at `temperature` with seeds from
`seed`), and the generator that breaks ties (None: the first option wins). A `CallLog` keeps
what the calls gave back: their raw answers and their cost.
"""

from __future__ import annotations

import dataclasses
import string
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gamellm.errors import InputError
from gamellm.llm import LLMResponse, Usage
from gamellm.templates import render_file, template_text

PROMPTS = "gamellm.design"
SCORINGS = ("greedy", "expected")


@dataclass
class CallPlan:
    """How the model calls of one decision are made (see the module docstring). Its values
    are checked where users choose them (`gamellm.planners.DesignOptions`)."""

    scoring: str = "greedy"
    votes: int = 1
    temperature: float = 0.0
    seed: int | None = None
    rng: np.random.Generator | None = None

    def order(self, n: int) -> list[int]:
        """Tie-break ranks of n options: a seeded random order, or 0..n-1 without a generator."""
        return list(range(n)) if self.rng is None else [int(v) for v in self.rng.permutation(n)]


@dataclass
class CallLog:
    """What the model calls of one decision gave back: every raw answer text in call order,
    and what they cost."""

    usage: Usage = field(default_factory=Usage)
    answers: list[str] = field(default_factory=list)

    def add(self, response: LLMResponse) -> None:
        self.usage.add_response(response)
        self.answers.append(response.text)


@dataclass(frozen=True)
class DecisionPrompt:
    """Everything a prompt needs about one decision."""

    scene: str
    objective: str
    options: Mapping[str, Sequence[str]]  # agent -> legal action labels, in the order shown
    system: str = ""
    #: the pairs of agents whose choices interact (factored scores ask a table per pair);
    #: None: every pair
    interactions: tuple[tuple[str, str], ...] | None = None

    @property
    def agents(self) -> tuple[str, ...]:
        return tuple(self.options)

    @property
    def sizes(self) -> list[int]:
        """Number of options of each agent, in agent order."""
        return [len(self.options[a]) for a in self.agents]

    @property
    def pairs(self) -> list[tuple[int, int]]:
        """The interacting pairs as agent indices (i < j), in agent order; InputError when a
        declared pair names an unknown agent or the same agent twice."""
        agents = self.agents
        if self.interactions is None:
            return [(i, j) for i in range(len(agents)) for j in range(i + 1, len(agents))]
        out = set()
        for a, b in self.interactions:
            if a not in agents or b not in agents:
                unknown = a if a not in agents else b
                raise InputError(f"interactions: unknown agent {unknown!r}")
            if a == b:
                raise InputError(f"interactions: {a!r} is paired with itself")
            i, j = sorted((agents.index(a), agents.index(b)))
            out.add((i, j))
        return sorted(out)

    def with_options(self, options: Mapping[str, Sequence[str]]) -> DecisionPrompt:
        """The same decision with other (reordered or kept) options."""
        return dataclasses.replace(self, options=options)


#: the completion budget of a score answer: the paper's 1024 tokens, more for a longer answer
#: (about 6 tokens a number in the longest answer the schema allows, with room for its keys)
BASE_BUDGET, TOKENS_PER_SCORE, BUDGET_SLACK = 1024, 6, 256


def answer_budget(numbers: int) -> int:
    """The completion tokens allowed for an answer of `numbers` scores (1024 up to about 128
    of them, as every two-agent table of today's tasks)."""
    return max(BASE_BUDGET, TOKENS_PER_SCORE * numbers + BUDGET_SLACK)


def letters(n: int) -> list[str]:
    """Option letters A, B, C, ... (then AA, AB, ... past 26)."""
    alphabet = string.ascii_uppercase
    return [alphabet[i] if i < 26 else alphabet[i // 26 - 1] + alphabet[i % 26] for i in range(n)]


def option_block(prompt: DecisionPrompt) -> str:
    """Every agent's options, lettered, in the order shown."""
    lines = []
    for agent, options in prompt.options.items():
        lines.append(f"{agent} options:")
        lines.extend(
            f"  {tag}) {label}" for tag, label in zip(letters(len(options)), options, strict=True)
        )
    return "\n".join(lines)


def check_prompt(prompt: DecisionPrompt) -> None:
    """A joint decision needs two agents or more, each with distinct legal actions."""
    if len(prompt.options) < 2:
        raise InputError("options: a joint decision needs at least two agents")
    for agent, options in prompt.options.items():
        if not options:
            raise InputError(f"options[{agent}]: no legal action")
        if len(set(options)) != len(options):
            raise InputError(f"options[{agent}]: duplicated action labels")


def ask(
    prompt: DecisionPrompt,
    client: Any,
    template: str,
    *,
    schema: dict[str, Any],
    validate: Callable[[Any], Any],
    max_tokens: int,
    plan: CallPlan,
    log: CallLog,
    retries: int,
    **fields: Any,
) -> list[LLMResponse]:
    """`plan.votes` structured calls: the user template filled with the scene, objective,
    options and `fields`, the prompt's (or the default) system text, top-p 1, the plan's
    temperature and seeds; each answer validated and kept in `log`."""
    user = render_file(
        PROMPTS,
        f"prompts/{template}",
        scene=prompt.scene,
        objective=prompt.objective,
        options=option_block(prompt),
        **fields,
    )
    system = prompt.system or template_text(PROMPTS, "prompts/payoff_system.txt")
    messages = [
        {"role": "system", "content": system.strip()},
        {"role": "user", "content": user.strip()},
    ]
    responses = []
    for vote in range(plan.votes):
        response = client.complete(
            messages,
            schema=schema,
            validate=validate,
            temperature=plan.temperature,
            top_p=1.0,
            max_tokens=max_tokens,
            seed=None if plan.seed is None else plan.seed + vote,
            retries=retries,
            value_probs=plan.scoring == "expected",
        )
        log.add(response)
        responses.append(response)
    return responses


def log_for(usage: Usage | None, log: CallLog | None) -> CallLog:
    """Where the calls are kept: `log`, else a fresh log that counts their cost in `usage`
    (when given)."""
    if log is not None:
        if usage is not None:
            raise ValueError("give the calls' usage or their log, not both")
        return log
    return CallLog(usage if usage is not None else Usage())


def expected_leaf(response: LLMResponse, path: tuple[str | int, ...], given: float) -> float:
    """The expected value at one leaf of an answer (its greedy value when it has no
    distribution there)."""
    from gamellm.llm.value_probs import expected_value

    probs = (response.value_probs or {}).get(path)
    return expected_value(probs) if probs else float(given)
