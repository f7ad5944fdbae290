"""The two-stage LLM tuner: motion descriptor (stage 1), then cost tuner (stage 2).

Both stages share one system message (the world's rules, the scene, the goal, the template and
the parameter table), so a local model evaluates it once per run. Stage 1 keeps the
conversation: for each earlier round its description, the parameters it led to, what happened and
the feedback. Stage 2 is asked afresh each round with the current description plus a compact
history of earlier rounds' parameters, outcomes and feedback, so it can step from what it tried.
Both answers are JSON checked against schemas built from the scenario and re-asked (quoting the
error) when invalid; nothing the model writes is executed.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from gamellm.design.tuner_prompts import compact_json, fill, motion_template, param_meanings
from gamellm.design.tuner_rundir import RoundRecord
from gamellm.design.tuner_scene import scene_text
from gamellm.design.tuner_schema import (
    field_bounds,
    lane_names,
    optional_fields,
    params_schema,
    params_validator,
    player_names,
    required_fields,
)
from gamellm.games.trajectory import PARAM_FIELDS, validate_params
from gamellm.llm import LLMOutputError, extract_json

REPEAT_MESSAGE = "these are exactly the parameters of round"
# The last rounds are told in full (outcome and feedback); older ones in one line each, so that
# the prompt, and a local model's time per round, stays bounded.
FULL_HISTORY_ROUNDS = 3


@dataclass
class Proposal:
    """One round's candidate: checked parameters, and for the LLM tuner its description."""

    params: dict[str, dict[str, Any]]
    description: str | None = None
    description_slots: dict[str, Any] | None = None
    llm: dict[str, Any] = field(default_factory=dict)


def param_table(scenario: Any) -> str:
    """One line per parameter: meaning and allowed range (no suggested values)."""
    meanings = param_meanings()
    bounds = field_bounds(scenario)
    lines = []
    for name in PARAM_FIELDS:
        meaning = meanings.get(name, name.replace("_", " "))
        if name == "target_lane":
            allowed = "one of " + ", ".join(lane_names(scenario))
        else:
            lo, hi = bounds[name]
            allowed = f"a number from {lo:g} to {hi:g}"
        lines.append(f"- {name}: {meaning}; {allowed}.")
    return "\n".join(lines)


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

    def motion_messages(self, history: Sequence[RoundRecord]) -> list[dict[str, str]]:
        """Stage-1 conversation: the last rounds' descriptions and feedback, older ones in brief."""
        older, recent = _split_history(history)
        first_user = fill("motion_user.txt")
        if older:
            first_user = f"{_brief(older)}\n{first_user}"
        messages = [
            {"role": "system", "content": self._system},
            {"role": "user", "content": first_user},
        ]
        for record in recent:
            if record.description_slots is not None:
                slots = json.dumps(record.description_slots, separators=(", ", ": "))
                messages.append({"role": "assistant", "content": slots})
            messages.append(
                {
                    "role": "user",
                    "content": fill(
                        "motion_feedback.txt",
                        round=record.round,
                        params=compact_json(record.params),
                        outcome=_outcome(record),
                        feedback=record.feedback or "(none)",
                    ),
                }
            )
        return messages

    def cost_messages(
        self, description: str, history: Sequence[RoundRecord]
    ) -> list[dict[str, str]]:
        """Stage-2 prompt: the description plus the earlier rounds (the oldest in brief)."""
        older, recent = _split_history(history)
        past = "\n".join(
            fill(
                "cost_history.txt",
                round=r.round,
                params=compact_json(r.params),
                outcome=_outcome(r),
                feedback=r.feedback or "(none)",
            )
            for r in recent
        )
        if older:
            past = f"{_brief(older)}\n{past}"
        history_text = f"\nEarlier rounds, oldest first:\n{past}" if past else ""
        return [
            {"role": "system", "content": self._system},
            {
                "role": "user",
                "content": fill(
                    "cost_user.txt",
                    description=description,
                    history=history_text,
                    required=", ".join(required_fields()),
                    optional=", ".join(optional_fields()) or "none",
                ),
            },
        ]

    # --- the two calls -------------------------------------------------------------------

    def _validate_motion(self, data: Any) -> dict[str, Any]:
        values = self.template.validate(data)
        self.template.render(values)  # raises ValueError if any slot is still unfilled
        return values

    def _check_new_params(
        self, data: Any, history: Sequence[RoundRecord]
    ) -> dict[str, dict[str, Any]]:
        """Valid parameters that were not already tried: a repeat would waste a round."""
        params = self._check_params(data)
        full = validate_params(params, self.scenario)
        for record in history:
            if validate_params(record.params, self.scenario) == full:
                raise ValueError(
                    f"{REPEAT_MESSAGE} {record.round}, which did not reach the goal; "
                    "change at least one value"
                )
        return params

    def propose(self, history: Sequence[RoundRecord]) -> Proposal:
        """Ask stage 1 for a description, then stage 2 for parameters; both validated."""
        seed = None if self.seed is None else self.seed + 1000 * len(history)
        common = {"temperature": self.temperature, "seed": seed, "retries": self.retries}
        first = self.client.complete(
            self.motion_messages(history),
            schema=self.motion_schema,
            validate=self._validate_motion,
            max_tokens=60 * len(self.template.cars) + 120,
            **common,
        )
        slots = first.data
        description = self.template.render(slots)
        try:
            second = self.client.complete(
                self.cost_messages(description, history),
                schema=self.params_schema,
                validate=lambda data: self._check_new_params(data, history),
                max_tokens=110 * len(self.template.cars) + 120,
                **common,
            )
        except LLMOutputError as exc:
            repeat = self._insisted_repeat(exc)
            if repeat is None:
                raise
            # The model keeps proposing a round it already played: play it (the parameters are
            # valid) rather than stop the run, and say so in the record.
            usage = {
                "prompt_tokens": first.prompt_tokens,
                "retries": first.retries + self.retries,
                "completion_tokens": first.completion_tokens,
                "repeat": True,
                "latency_s": round(first.latency_s, 4),
            }
            return Proposal(repeat, description, slots, usage)
        usage = {
            "prompt_tokens": first.prompt_tokens + second.prompt_tokens,
            "completion_tokens": first.completion_tokens + second.completion_tokens,
            "retries": first.retries + second.retries,
            "latency_s": round(first.latency_s + second.latency_s, 4),
        }
        return Proposal(second.data, description, slots, usage)

    def _insisted_repeat(self, exc: LLMOutputError) -> dict[str, dict[str, Any]] | None:
        """The last answer's parameters when its only fault was repeating an earlier round."""
        if not exc.errors or REPEAT_MESSAGE not in exc.errors[-1]:
            return None
        try:
            return self._check_params(extract_json(exc.raw_text))
        except ValueError:
            return None


def _split_history(
    history: Sequence[RoundRecord],
) -> tuple[Sequence[RoundRecord], Sequence[RoundRecord]]:
    """Rounds told in brief (all but the last FULL_HISTORY_ROUNDS) and rounds told in full."""
    cut = max(0, len(history) - FULL_HISTORY_ROUNDS)
    return history[:cut], history[cut:]


def _brief(records: Sequence[RoundRecord]) -> str:
    """One line per older round: its parameters and whether it reached the goal."""
    lines = []
    for r in records:
        verdict = "reached the goal" if r.expectation_met else "did not reach the goal"
        params = json.dumps(r.params, separators=(",", ":"))
        lines.append(f"Round {r.round} ({verdict}): {params}")
    return "Older rounds in brief:\n" + "\n".join(lines)


def _outcome(record: RoundRecord) -> str:
    if not record.solve.get("success", False):
        return (
            f"the solver failed ({record.solve.get('message', '')}). {record.summary_text}".strip()
        )
    return record.summary_text
