"""The Direct-LLM baseline's one call: the model names one lettered option per agent."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from gamellm.design.decision import (
    CallLog,
    CallPlan,
    DecisionPrompt,
    ask,
    check_prompt,
    letters,
    log_for,
)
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
    prompt: DecisionPrompt,
    client: Any,
    usage: Usage | None = None,
    retries: int = 2,
    plan: CallPlan | None = None,
    log: CallLog | None = None,
) -> dict[str, str]:
    """The Direct-LLM baseline: the model names one option letter per agent, zero-shot.

    With several votes each agent's option is the majority's; with `plan.scoring ==
    "expected"` it is the option the model gives the highest probability (summed over votes).
    Ties go by the plan's tie-break order (the earlier option without a generator).
    """
    check_prompt(prompt)
    plan, log = plan or CallPlan(), log_for(usage, log)
    responses = ask(
        prompt,
        client,
        "direct_user.txt",
        schema=_choice_schema(prompt),
        validate=lambda data: _parse_choice(data, prompt),
        max_tokens=64,
        plan=plan,
        log=log,
        retries=retries,
        agents=", ".join(prompt.agents),
    )
    if len(responses) == 1 and plan.scoring == "greedy":
        return dict(responses[0].data)
    out: dict[str, str] = {}
    for agent, opts in prompt.options.items():
        tags = letters(len(opts))
        weight = dict.fromkeys(opts, 0.0)
        for response in responses:
            probs = (response.value_probs or {}).get((agent,))
            if plan.scoring == "expected" and probs:
                for tag, p in probs.items():
                    if tag in tags:
                        weight[opts[tags.index(tag)]] += float(p)
            else:
                weight[response.data[agent]] += 1.0
        ties = plan.order(len(opts))
        best = max(range(len(opts)), key=lambda i: (weight[opts[i]], -ties[i]))
        out[agent] = opts[best]
    return out
