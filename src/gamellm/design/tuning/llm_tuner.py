"""The two-stage LLM tuner: motion descriptor (stage 1), then cost tuner (stage 2).

Every call is the same system message (the world's rules, the scene, the goal, the template and
the parameter table; fixed for the run) and one user message: the history of earlier rounds,
oldest first (each round's description, its parameters, what happened and the feedback), then
the stage's request. A history entry, once written, never changes and reads the same in both
stages, and this round's stage-2 request opens with the text that starts its entry next round; so
a local model, which reuses the evaluated prefix shared with its previous prompt, evaluates only
the new request within a round and only the new entry and request from one round to the next.
Past FULL_HISTORY_ROUNDS earlier rounds, the oldest are condensed to one line each, in steps of
CONDENSE_STEP rounds, so that the prompt stays bounded. Both answers are JSON checked against
schemas built from the scenario and re-asked (quoting the error) when invalid; parameters that
repeat an earlier round are re-asked once. Nothing the model writes is executed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from gamellm.design.tuning.motion import compact_json, fill, motion_template, param_meanings
from gamellm.design.tuning.rundir import RoundRecord
from gamellm.design.tuning.scene import scene_text
from gamellm.design.tuning.schema import (
    lane_names,
    params_schema,
    params_validator,
    player_names,
    required_fields,
)
from gamellm.games.trajectory import PARAM_FIELDS, param_bounds, validate_params
from gamellm.llm import LLMOutputError, Usage
from gamellm.llm.structured import repair_prompt

REPEAT_MESSAGE = "these are exactly the parameters of round"
# Up to this many earlier rounds the history is append-only (each call's prompt extends the
# previous one's); beyond it, the oldest rounds are told in one line each, CONDENSE_STEP rounds
# at a time, so that the prompt stays bounded and its prefix is shared between the steps.
FULL_HISTORY_ROUNDS = 8
CONDENSE_STEP = 4


@dataclass
class Proposal:
    """One round's candidate: checked parameters, and for the LLM tuner its description."""

    params: dict[str, dict[str, Any]]
    description: str | None = None
    description_slots: dict[str, Any] | None = None
    llm: dict[str, Any] = field(default_factory=dict)


def param_table(scenario: Any) -> str:
    """The parameters: meaning and allowed range (no suggested values), weights grouped."""
    meanings = param_meanings()
    bounds = param_bounds(scenario)
    required = set(required_fields())

    def label(name: str) -> str:
        return name if name in required else f"{name} (optional)"

    def span(name: str) -> str:
        lo, hi = bounds[name]
        return f"{lo:g} to {hi:g}"

    weights = [name for name in PARAM_FIELDS if name.startswith("w_")]
    shared = {bounds[name] for name in weights}
    lines = []
    for name in PARAM_FIELDS:
        if name in weights:
            continue
        meaning = meanings.get(name, name.replace("_", " "))
        allowed = _one_of(lane_names(scenario)) if name == "target_lane" else span(name)
        lines.append(f"{label(name)}: {meaning}, {allowed}")
    if weights:
        each = f" ({span(weights[0])})" if len(shared) == 1 else ""
        lines.append(f"Weights{each}:")
        for name in weights:
            meaning = meanings.get(name, name.removeprefix("w_").replace("_", " "))
            lines.append(f"{label(name)}: {meaning}" + ("" if each else f"; {span(name)}"))
    return "\n".join(lines)


def _one_of(words: Sequence[str]) -> str:
    if len(words) <= 2:
        return " or ".join(words)
    return f"one of {', '.join(words)}"


class LLMTuner:
    """Proposes parameters with a language model, round after round."""

    name = "llm"

    def __init__(
        self,
        client: Any,
        scenario: Any,
        goal: str,
        temperature: float = 0.0,
        seed: int | None = None,
        retries: int = 2,
    ) -> None:
        self.client = client
        self.scenario = scenario
        self.goal = goal
        self.temperature = temperature
        self.seed = seed
        self.retries = retries
        self.template = motion_template(player_names(scenario), lane_names(scenario))
        self.motion_schema = self.template.schema()
        self.params_schema = params_schema(scenario)
        self._check_params = params_validator(scenario)
        # Both stages start with the same system message, so a local model reuses its evaluated
        # prefix from one call to the next; the scene, the goal, the template, the parameters
        # and everything that does not change between calls lives in it (evaluated once per run).
        self._system = fill(
            "tune_system.txt",
            scene=scene_text(scenario),
            goal=goal,
            motion_task=fill("motion_task.txt", template=self.template.text()),
            cost_task=fill("cost_task.txt", param_table=param_table(scenario)),
        )

    def observe(self, record: RoundRecord) -> None:
        """Nothing to update: the history is rebuilt from the records each round."""

    # --- prompts -------------------------------------------------------------------------

    def history_text(self, history: Sequence[RoundRecord]) -> str:
        """The history block that opens every user message: one entry per earlier round.

        Up to FULL_HISTORY_ROUNDS rounds it only grows (an entry never changes); each entry and
        the block end with a blank line, so the block is a prefix of the whole user message.
        """
        older, recent = _split_history(history)
        parts = []
        if older:
            parts.append("\n".join(_brief(r) for r in older))
        first = len(history) - len(recent)
        parts.extend(self._entry(r, history[: first + i]) for i, r in enumerate(recent))
        return "".join(f"{part}\n\n" for part in parts)

    def _entry(self, record: RoundRecord, earlier: Sequence[RoundRecord]) -> str:
        """One round told in full, except that parameters, outcome or feedback identical to an
        earlier round's are told by reference ("the same as in round 2"): a model that repeats
        itself would otherwise fill the prompt with copies. Depends only on rounds up to this
        one, so the entry never changes once written."""
        slots = record.description_slots
        description = record.description if slots is None else slots
        told = _entry_parts(record)
        for before in reversed(earlier):
            for name, text in _entry_parts(before).items():
                if told[name] == text:
                    told[name] = f"the same as in round {before.round}"
        return fill("tune_history.txt", head=_head(record.round, description), **told)

    def motion_messages(self, history: Sequence[RoundRecord]) -> list[dict[str, str]]:
        """Stage-1 prompt: the history, then the request to fill in the template."""
        request = fill("motion_user.txt", round=len(history) + 1)
        return self._messages(history, request)

    def cost_messages(
        self, description: str | Mapping[str, Any], history: Sequence[RoundRecord]
    ) -> list[dict[str, str]]:
        """Stage-2 prompt: the history, then this round's description and the request.

        `description` is the stage-1 answer (its slots, told as in the history) or a text.
        """
        number = len(history) + 1
        request = fill("cost_user.txt", head=_head(number, description), round=number)
        return self._messages(history, request)

    def _messages(self, history: Sequence[RoundRecord], request: str) -> list[dict[str, str]]:
        return [
            {"role": "system", "content": self._system},
            {"role": "user", "content": self.history_text(history) + request},
        ]

    # --- the two calls -------------------------------------------------------------------

    def _validate_motion(self, data: Any) -> dict[str, Any]:
        values = self.template.validate(data)
        self.template.render(values)  # raises ValueError if any slot is still unfilled
        return values

    def repeated_round(
        self, params: dict[str, dict[str, Any]], history: Sequence[RoundRecord]
    ) -> RoundRecord | None:
        """The earlier round whose parameters these are (defaults filled in), if any."""
        full = validate_params(params, self.scenario)
        for record in history:
            if validate_params(record.params, self.scenario) == full:
                return record
        return None

    def describe(
        self, history: Sequence[RoundRecord], common: Mapping[str, Any]
    ) -> tuple[dict[str, Any], Any]:
        """Stage 1: the motion description's slots, and the model's response."""
        first = self.client.complete(
            self.motion_messages(history),
            schema=self.motion_schema,
            validate=self._validate_motion,
            max_tokens=60 * len(self.template.cars) + 120,
            retries=self.retries,
            **common,
        )
        return first.data, first

    def propose(self, history: Sequence[RoundRecord]) -> Proposal:
        """Ask stage 1 for a description, then stage 2 for parameters; both validated.

        Parameters that repeat an earlier round would waste a round: they are re-asked once,
        quoting the round; if the model repeats (or the re-ask gives no valid answer), the
        repeat is played and marked `"repeat": true` in the record.
        """
        seed = None if self.seed is None else self.seed + 1000 * len(history)
        common = {"temperature": self.temperature, "seed": seed}
        max_tokens = 110 * len(self.template.cars) + 120
        slots, first = self.describe(history, common)
        description = self.template.render(slots)
        messages = self.cost_messages(slots, history)
        second = self.client.complete(
            messages,
            schema=self.params_schema,
            validate=self._check_params,
            max_tokens=max_tokens,
            retries=self.retries,
            **common,
        )
        usage = Usage()
        if first is not None:
            usage.add_response(first)
        usage.add_response(second)
        params = second.data
        repeated = repeated_first = self.repeated_round(params, history)
        repeat, repeat_reask = False, 0
        if repeated is not None:
            repeat_reask = repeated.round
            reask = [
                *messages,
                {"role": "assistant", "content": second.text},
                {"role": "user", "content": repair_prompt(_repeat_problem(repeated))},
            ]
            before = _client_usage(self.client)
            try:
                third = self.client.complete(
                    reask,
                    schema=self.params_schema,
                    validate=self._check_params,
                    max_tokens=max_tokens,
                    retries=0,
                    **common,
                )
            except LLMOutputError:
                # No valid answer to the re-ask: the repeat (valid) is played. The failed
                # attempt's cost is known only from the client's totals.
                usage.add(_spent_since(self.client, before))
            else:
                usage.add_response(third)
                params = third.data
                repeated = self.repeated_round(params, history)
            if repeated is not None:
                # The model insists on a round it already played: play it (the parameters are
                # valid) rather than stop the run, and say so in the record.
                repeat = True
        record: dict[str, Any] = usage.as_dict()
        if repeated_first is not None:
            record["repeat_reask"] = repeat_reask
        if repeat:
            record["repeat"] = True
        return Proposal(params, description, slots, record)


def _client_usage(client: Any) -> Usage | None:
    stats = getattr(client, "stats", None)
    return stats.snapshot() if stats is not None else None


def _spent_since(client: Any, before: Usage | None) -> dict[str, Any]:
    """What the client spent since `before` (a failed call the response does not report)."""
    after = _client_usage(client)
    if after is None or before is None:
        return {"calls": 1}
    return {
        key: getattr(after, key) - getattr(before, key)
        for key in (
            "calls",
            "retries",
            "failures",
            "prompt_tokens",
            "completion_tokens",
            "latency_s",
            "cached",
        )
    }


def _repeat_problem(record: RoundRecord) -> str:
    verdict = "" if record.expectation_met else ", which did not reach the goal"
    return f"{REPEAT_MESSAGE} {record.round}{verdict}; change at least one value"


def _head(number: int, description: str | Mapping[str, Any] | None) -> str:
    """The opening of a round's entry: its number and its description."""
    if description is None:
        text = "(none)"
    elif isinstance(description, Mapping):
        text = compact_json(dict(description))
    else:
        text = description
    return fill("tune_round.txt", round=number, description=text)


def _split_history(
    history: Sequence[RoundRecord],
) -> tuple[Sequence[RoundRecord], Sequence[RoundRecord]]:
    """Rounds told in one line each and rounds told in full.

    All in full up to FULL_HISTORY_ROUNDS; beyond, the oldest are condensed CONDENSE_STEP at a
    time, which leaves between FULL_HISTORY_ROUNDS - CONDENSE_STEP + 1 and FULL_HISTORY_ROUNDS
    rounds in full.
    """
    extra = len(history) - FULL_HISTORY_ROUNDS
    if extra <= 0:
        return history[:0], history
    cut = CONDENSE_STEP * ((extra - 1) // CONDENSE_STEP + 1)
    return history[:cut], history[cut:]


def _brief(record: RoundRecord) -> str:
    """One older round in brief: whether it reached the goal, and its parameters."""
    verdict = "reached the goal" if record.expectation_met else "did not reach the goal"
    return fill(
        "tune_brief.txt", round=record.round, verdict=verdict, params=compact_json(record.params)
    )


def _entry_parts(record: RoundRecord) -> dict[str, str]:
    """What a history entry tells after the description: parameters, outcome, feedback."""
    return {
        "params": compact_json(record.params),
        "outcome": _outcome(record),
        "feedback": record.feedback or "(none)",
    }


def _outcome(record: RoundRecord) -> str:
    if not record.solve.get("success", False):
        return (
            f"the solver failed ({record.solve.get('message', '')}). {record.summary_text}".strip()
        )
    return record.summary_text


class GivenDescriptionTuner(LLMTuner):
    """Stage 2 alone: the LLM tuner with stage 1's answer given (the ground truth of a suite
    scenario), so that stage 2's own success can be told from the whole pipeline's. The
    description is the same every round; only the parameters are asked for."""

    name = "llm-stage2"

    def __init__(
        self, client: Any, scenario: Any, goal: str, slots: Mapping[str, Any], **options: Any
    ) -> None:
        super().__init__(client, scenario, goal, **options)
        self.slots = self._validate_motion(dict(slots))

    def describe(
        self, history: Sequence[RoundRecord], common: Mapping[str, Any]
    ) -> tuple[dict[str, Any], Any]:
        """The given description; no model call."""
        return {car: dict(values) for car, values in self.slots.items()}, None
