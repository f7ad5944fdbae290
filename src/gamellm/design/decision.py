"""One decision as the payoff designer sees it, and the one way it asks the model about it.

Task-neutral: a `DecisionPrompt` carries the scene text, the objective text and each agent's
legal actions, with no task-specific types. `ask` renders a prompt template (a file under
`design/prompts/`), sends it with the paper's sampling settings and a JSON schema, validates the
answer through the client's `validate` hook (a bad answer is re-asked with the problem quoted,
never filled in) and counts what it cost.
"""

from __future__ import annotations

import string
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from gamellm.errors import InputError
from gamellm.llm import Usage
from gamellm.templates import render_file, template_text

PROMPTS = "gamellm.design"


@dataclass(frozen=True)
class DecisionPrompt:
    """Everything a prompt needs about one decision."""

    scene: str
    objective: str
    options: Mapping[str, Sequence[str]]  # agent -> legal action labels, in the order shown
    system: str = ""

    @property
    def agents(self) -> tuple[str, ...]:
        return tuple(self.options)

    @property
    def sizes(self) -> list[int]:
        """Number of options of each agent, in agent order."""
        return [len(self.options[a]) for a in self.agents]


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
    usage: Usage | None,
    retries: int,
    **fields: Any,
) -> Any:
    """One structured call: the user template filled with the scene, objective, options and
    `fields`, the prompt's (or the default) system text, temperature 0 and top-p 1; the cost is
    added to `usage`. Returns the validated data."""
    user = render_file(
        PROMPTS,
        f"prompts/{template}",
        scene=prompt.scene,
        objective=prompt.objective,
        options=option_block(prompt),
        **fields,
    )
    system = prompt.system or template_text(PROMPTS, "prompts/payoff_system.txt")
    response = client.complete(
        [
            {"role": "system", "content": system.strip()},
            {"role": "user", "content": user.strip()},
        ],
        schema=schema,
        validate=validate,
        temperature=0.0,
        top_p=1.0,
        max_tokens=max_tokens,
        retries=retries,
    )
    if usage is not None:
        usage.add_response(response)
    return response.data
