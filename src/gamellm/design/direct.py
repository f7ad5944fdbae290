"""The Direct-LLM baseline's one call: the model names one lettered option per agent."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from gamellm.design.decision import DecisionPrompt, ask, check_prompt, letters
from gamellm.llm import Usage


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
    prompt: DecisionPrompt, client: Any, usage: Usage | None = None, retries: int = 2
) -> dict[str, str]:
    """The Direct-LLM baseline: one call, one option letter per agent, zero-shot."""
    check_prompt(prompt)
    choice = ask(
        prompt,
        client,
        "direct_user.txt",
        schema=_choice_schema(prompt),
        validate=lambda data: _parse_choice(data, prompt),
        max_tokens=64,
        usage=usage,
        retries=retries,
        agents=", ".join(prompt.agents),
    )
    return dict(choice)
