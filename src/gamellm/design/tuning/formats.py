"""JSON Schemas of a tuning run folder's files (see `rundir`): the round records of history.json
(one per round, also each round's check.json and summary.json), and what run.json holds.

Derived from the code's models: the fields of `RoundRecord`, the solver keys a round keeps
(`SOLVE_KEYS`), the feedback decisions (`ACCEPT`, `RETRY`, `STOP`), the parameters (the
trajectory package's parameter schema), the behaviour summary (`BehaviourSummary`), a check's
conditions (`ConditionResult`), the tuners' names and the model-call counts (`Usage`).
"""

from __future__ import annotations

from typing import Any

from gamellm.design.tuning.baseline import BaselineTuner
from gamellm.design.tuning.expectations import ConditionResult
from gamellm.design.tuning.llm_tuner import LLMTuner
from gamellm.design.tuning.loop import ACCEPT, RETRY, SOLVE_KEYS, STOP
from gamellm.design.tuning.rundir import HISTORY_FILE, RUN_KIND, RoundRecord
from gamellm.games.trajectory.schema import behaviour_summary_schema, player_params_schema
from gamellm.llm.usage import usage_schema
from gamellm.schema_parts import (
    check_described,
    dataclass_properties,
    described,
    document,
    nullable,
)

TUNING_ROUND = "tuning-round"

SOLVE_DESCRIPTIONS: dict[str, str] = {
    "success": "Whether the solver converged.",
    "status": "The solver's status word (converged, ...).",
    "message": "The solver's message.",
    "outer_iterations": "Outer iterations it ran.",
    "inner_iterations": "Newton steps it ran in all.",
    "solve_ms": "Milliseconds the solve took.",
    "max_violation": "The largest constraint violation of the solution.",
    "warm_started": "Whether the solution came from a retry warm-started at the last solved round.",
}

_SOLVE_TYPES: dict[str, dict[str, Any]] = {
    "success": {"type": "boolean"},
    "status": {"type": "string"},
    "message": {"type": "string"},
    "outer_iterations": {"type": ["integer", "null"]},
    "inner_iterations": {"type": ["integer", "null"]},
    "solve_ms": {"type": ["number", "null"]},
    "max_violation": {"type": ["number", "null"]},
    "warm_started": {"type": "boolean"},
}

CONDITION_DESCRIPTIONS: dict[str, str] = {
    "name": "The condition (solved and no_collision are implicit in every check).",
    "ok": "Whether it holds.",
    "margin": "By how much, signed: positive iff it holds (m or m/s; null: infinite).",
    "text": "The condition's verdict in a sentence (the automatic feedback).",
}

ROUND_DESCRIPTIONS: dict[str, str] = {
    "round": "The round's number, from 1.",
    "params": "Every player's complete parameters the round solved with.",
    "solve": "How the solve went.",
    "summary": "The solution's behaviour.",
    "summary_text": "The same in sentences.",
    "check": "The scenario's expectation checked on the solution (null: no expect block).",
    "description": "The LLM tuner's stage-1 motion description (null: baseline tuner).",
    "description_slots": "The slots of that description as the model filled them.",
    "feedback": "The feedback text (null until given).",
    "decision": "The verdict: accept, retry or stop (null until given).",
    "llm": "What the round's model calls cost (empty for the baseline tuner).",
    "timing": "Seconds: round_s the whole round, cpu_s its CPU time, solve_and_write_s the "
    "solve and files.",
    "edit": "A person's correction of the proposed values (only in rounds someone edited).",
    "flags": "What in the tuner's answer does not hold together (empty: nothing); also in the "
    "round's flags.json.",
}


def _solve_schema() -> dict[str, Any]:
    names = [*SOLVE_KEYS, "warm_started"]
    check_described(names, SOLVE_DESCRIPTIONS, "SOLVE_KEYS")
    properties = {
        name: described(name, SOLVE_DESCRIPTIONS[name], _SOLVE_TYPES[name]) for name in names
    }
    return {"type": "object", "required": names, "properties": properties}


def check_schema() -> dict[str, Any]:
    """A check of the expectation (`CheckResult.as_dict()`, a round's check.json)."""
    condition = {
        "type": "object",
        "required": ["name", "ok", "margin", "text"],
        "properties": dataclass_properties(
            ConditionResult,
            CONDITION_DESCRIPTIONS,
            schemas={"margin": {"type": ["number", "null"]}},
        ),
        "additionalProperties": False,
    }
    return {
        "type": "object",
        "required": ["ok", "margin", "conditions", "feedback"],
        "properties": {
            "ok": described("ok", "Whether every condition holds.", {"type": "boolean"}),
            "margin": described(
                "margin",
                "The smallest margin of the wanted conditions: positive iff all hold.",
                {"type": ["number", "null"]},
            ),
            "conditions": described(
                "conditions",
                "Each condition's verdict, the implicit ones first.",
                {
                    "type": "array",
                    "items": described("condition", "One condition's verdict.", condition),
                },
            ),
            "feedback": described(
                "feedback", "What was wanted and what happened, in words.", {"type": "string"}
            ),
        },
        "additionalProperties": False,
    }


def _round_llm_schema() -> dict[str, Any]:
    usage = usage_schema()
    properties = {
        **usage["properties"],
        "repeat_reask": described(
            "repeat_reask",
            "The earlier round the model first repeated (it was asked again).",
            {"type": "integer", "minimum": 1},
        ),
        "repeat": described(
            "repeat",
            "The model insisted on an earlier round, which was played.",
            {"type": "boolean"},
        ),
    }
    return {"type": "object", "properties": properties, "additionalProperties": False}


def round_record_schema() -> dict[str, Any]:
    """The JSON Schema of one round record: an item of history.json (`RoundRecord.as_dict`)."""
    schemas: dict[str, dict[str, Any]] = {
        "round": {"type": "integer", "minimum": 1},
        "params": {"type": "object", "additionalProperties": {"$ref": "#/$defs/player_params"}},
        "solve": _solve_schema(),
        "summary": behaviour_summary_schema(),
        "check": nullable(check_schema()),
        "description_slots": {"type": ["object", "null"]},
        "decision": nullable({"type": "string", "enum": [ACCEPT, RETRY, STOP]}),
        "llm": _round_llm_schema(),
        "timing": {"type": "object", "additionalProperties": {"type": "number"}},
        "edit": {
            "type": "object",
            "required": ["by", "proposed", "changes"],
            "properties": {
                "by": described("by", "Who edited (a person, in the studio).", {"type": "string"}),
                "proposed": described(
                    "proposed",
                    "The values the tuner proposed, before the edit.",
                    {"type": "object", "additionalProperties": {"$ref": "#/$defs/player_params"}},
                ),
                "changes": described(
                    "changes",
                    "Every (player, field) the edit changed, with its value before and after.",
                    {
                        "type": "array",
                        "items": {
                            "type": "object",
                            "required": ["player", "field", "from", "to"],
                            "properties": {
                                "player": described("player", "The player.", {"type": "string"}),
                                "field": described("field", "The parameter.", {"type": "string"}),
                                "from": described("from", "The proposed value.", {}),
                                "to": described("to", "The value after the edit.", {}),
                            },
                            "additionalProperties": False,
                        },
                    },
                ),
            },
            "additionalProperties": False,
        },
        "flags": {
            "type": "array",
            "items": {
                "type": "object",
                "required": ["kind", "player", "field", "text"],
                "properties": {
                    "kind": described(
                        "kind",
                        "contradiction: the parameters do not match a lane or speed the motion "
                        "description stated; unchanged: the previous round's parameters again "
                        "although its feedback asked for a change.",
                        {"type": "string", "enum": ["contradiction", "unchanged"]},
                    ),
                    "player": described(
                        "player", "The car (null: the whole round).", {"type": ["string", "null"]}
                    ),
                    "field": described(
                        "field", "The parameter (null: all of them).", {"type": ["string", "null"]}
                    ),
                    "text": described("text", "The flag in a sentence.", {"type": "string"}),
                },
                "additionalProperties": False,
            },
        },
    }
    properties = dataclass_properties(
        RoundRecord, ROUND_DESCRIPTIONS, schemas=schemas, defaults=False
    )
    return document(
        TUNING_ROUND,
        "Tuning round record",
        f"One round of a tuning run (gamellm tune): {HISTORY_FILE} is the list of them, "
        "oldest first; a round's folder holds the same pieces as files (params.json, "
        "summary.json, check.json, feedback.txt).",
        {
            "type": "object",
            "required": [name for name in properties if name != "edit"],
            "properties": properties,
            "additionalProperties": False,
            "$defs": {"player_params": player_params_schema()},
        },
    )


def run_part() -> dict[str, Any]:
    """What run.json of a tuning run holds beyond the common keys (for `run_file_schema`)."""
    tuners = [LLMTuner.name, BaselineTuner.name]
    arguments = {
        "scenario": described("scenario", "The scenario's name.", {"type": "string"}),
        "game": described(
            "game",
            "A digest of what decides the scenario's solved game (road, cars, horizon, solver "
            "options): a resume under an edited scenario is refused.",
            {"type": "string", "pattern": "^[0-9a-f]{16}$"},
        ),
        "goal": described("goal", "The goal text the tuner worked towards.", {"type": "string"}),
        "tuner": described("tuner", "Which tuner proposed the parameters.", {"enum": tuners}),
        "model": described(
            "model", "The resolved model spec (null: baseline tuner).", nullable({"type": "string"})
        ),
        "seed": described("seed", "The sampling seed (null: none).", nullable({"type": "integer"})),
        "temperature": described("temperature", "The sampling temperature.", {"type": "number"}),
    }
    return {
        "title": f"{RUN_KIND} run",
        "description": "run.json of gamellm tune.",
        "required": ["scenario_source", "feedback", "rounds", "expect"],
        "properties": {
            "arguments": described(
                "arguments",
                "What decides the results: scenario and its game, goal, tuner, sampling settings.",
                {
                    "type": "object",
                    "required": ["scenario", "game", "goal", "tuner"],
                    "properties": arguments,
                    "additionalProperties": False,
                },
            ),
            "scenario_source": described(
                "scenario_source", "The scenario file the run read.", {"type": "string"}
            ),
            "feedback": described(
                "feedback", "Who judged the rounds: human or auto.", {"type": "string"}
            ),
            "rounds": described("rounds", "The round cap.", {"type": "integer", "minimum": 1}),
            "expect": described(
                "expect",
                "The expectation's conditions in words.",
                {"type": "array", "items": {"type": "string"}},
            ),
            "success": described(
                "success",
                "Whether the run reached the goal (the expectation held, or was accepted).",
                {"type": "boolean"},
            ),
            "rounds_played": described(
                "rounds_played", "Rounds played so far.", {"type": "integer", "minimum": 0}
            ),
        },
    }
