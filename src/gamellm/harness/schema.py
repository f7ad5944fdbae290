"""JSON Schemas of an episodes run folder's files (see `store`): one line of episodes.jsonl and
of decisions.jsonl, summary.json, and what run.json holds for this kind of run.

Derived from the code where the code has a model: the shared fields of an episode record
(`COMMON_KEYS`, typed by the `EpisodeRecord` dataclass), what a model call costs (the `Usage`
dataclass), a planner's summary row (the `Summary` dataclass) and the design options of the LLM
planners (the `DesignOptions` model). The decision log, the paired
comparisons and the run's arguments are dicts built in place; their schemas are written here
and forbid other keys, so the tests over real run folders catch a key added without a word.
A task's own figures (episode records and summary rows) are declared nowhere: they are open.
"""

from __future__ import annotations

from typing import Any

from gamellm.harness.records import COMMON_KEYS, SHARED_OUTCOMES, EpisodeRecord, Summary
from gamellm.harness.store import DECISIONS_FILE, EPISODES_FILE, RUN_KIND, SUMMARY_FILE
from gamellm.llm.usage import usage_schema
from gamellm.planners import DesignOptions
from gamellm.schema_parts import (
    dataclass_properties,
    described,
    document,
    nullable,
    required_fields,
)

EPISODE_RECORD = "episode-record"
DECISION_RECORD = "decision-record"
SUMMARY = "summary"

# --- episodes.jsonl ---------------------------------------------------------------------------

EPISODE_DESCRIPTIONS: dict[str, str] = {
    "planner": "The planner that played the episode.",
    "episode": "The episode's index in the run, from 0.",
    "seed": "The episode's seed: the run's seed plus the episode index.",
    "outcome": "How the episode ended: one of the task's outcomes, or "
    + " / ".join(SHARED_OUTCOMES)
    + " (error: no decision could be reached, see message; capped: --max-decisions ended it).",
    "decisions": "Decisions the planner made.",
    "message": "Why the episode ended early (empty otherwise).",
    "llm": "What the planner's model calls cost in this episode.",
    "decision_s": "Mean seconds per decision.",
    "elapsed_s": "Seconds for the whole episode.",
}

#: Figures the harness and the LLM planners add to a record, whatever the task.
SHARED_FIGURES: dict[str, dict[str, Any]] = {
    "tables": described(
        "tables", "Tables the game-llm planner designed.", {"type": "integer", "minimum": 0}
    ),
    "cells": described("cells", "Cells of those tables.", {"type": "integer", "minimum": 0}),
    "tied_cells": described(
        "tied_cells",
        "Cells tied with their table's best (counted where more than one is best).",
        {"type": "integer", "minimum": 0},
    ),
    "plot": described("plot", "The episode's figure (with --plot).", {"type": "string"}),
    "traceback": described(
        "traceback", "Where an unexpected error came from (outcome error).", {"type": "string"}
    ),
}


def _episode_properties() -> dict[str, Any]:
    properties = dataclass_properties(
        EpisodeRecord,
        EPISODE_DESCRIPTIONS,
        names=COMMON_KEYS,
        schemas={"llm": usage_schema(EPISODE_DESCRIPTIONS["llm"])},
        defaults=False,
    )
    for name in ("episode", "decisions", "decision_s", "elapsed_s"):
        properties[name]["minimum"] = 0
    return properties


def episode_record_schema() -> dict[str, Any]:
    """The JSON Schema of one line of episodes.jsonl (`EpisodeRecord.to_json`)."""
    return document(
        EPISODE_RECORD,
        "Episode record",
        f"One line of {EPISODES_FILE}: one finished episode of one planner. The shared fields "
        "come first; the task's own figures follow as further keys (declared by each task, "
        "not here), with the figures below that any task may carry.",
        {
            "type": "object",
            "required": list(COMMON_KEYS),
            "properties": {**_episode_properties(), **SHARED_FIGURES},
            "additionalProperties": True,
        },
    )


# --- decisions.jsonl --------------------------------------------------------------------------


def _labels_by_agent(title: str, description: str, item: dict[str, Any]) -> dict[str, Any]:
    return described(
        title,
        description,
        {"type": "object", "additionalProperties": {"type": "array", "items": item}},
    )


def _decision_error() -> dict[str, Any]:
    return described(
        "error",
        "Why no decision was reached (chosen is then empty).",
        {
            "type": "object",
            "required": ["type", "message"],
            "properties": {
                "type": described("type", "The error's class name.", {"type": "string"}),
                "message": described("message", "The error's message.", {"type": "string"}),
                "last_answer": described(
                    "last_answer",
                    "The model's last answer, which never validated.",
                    {"type": "string"},
                ),
                "problems": described(
                    "problems",
                    "What was wrong with it.",
                    {"type": "array", "items": {"type": "string"}},
                ),
            },
            "additionalProperties": False,
        },
    )


def _payoff_table() -> dict[str, Any]:
    return described(
        "table",
        "The game game-llm designed: each agent's payoffs, one nested list level per agent "
        "(the options in the order shown).",
        {
            "type": "object",
            "additionalProperties": {"$ref": "#/$defs/payoffs"},
        },
    )


def decision_record_schema() -> dict[str, Any]:
    """The JSON Schema of one line of decisions.jsonl (an LLM planner's decision log)."""
    properties: dict[str, Any] = {
        "planner": described("planner", "The planner that decided.", {"type": "string"}),
        "episode": described("episode", "The episode's index in the run.", {"type": "integer"}),
        "seed": described("seed", "The episode's seed.", {"type": "integer"}),
        "decision": described(
            "decision", "The decision's index in the episode, from 0.", {"type": "integer"}
        ),
        "scene": described("scene", "The scene text the model was shown.", {"type": "string"}),
        "objective": described("objective", "The objective text it was shown.", {"type": "string"}),
        "options": _labels_by_agent(
            "options", "Each agent's options, in the order shown.", {"type": "string"}
        ),
        "order": _labels_by_agent(
            "order",
            "Each agent's order shown, as indices into the task's own order of options.",
            {"type": "integer", "minimum": 0},
        ),
        "chosen": described(
            "chosen",
            "The action chosen for each agent (empty when the decision failed).",
            {"type": "object", "additionalProperties": {"type": "string"}},
        ),
        "answers": described(
            "answers",
            "The model's raw answers, one per call or vote.",
            {"type": "array", "items": {"type": "string"}},
        ),
        "llm": usage_schema("What this decision's model calls cost."),
        "seconds": described(
            "seconds", "Seconds the decision took.", {"type": "number", "minimum": 0}
        ),
        "error": _decision_error(),
        "kept": _labels_by_agent(
            "kept",
            "game-llm with --prune: the options the first call kept (the table's rows and "
            "columns), in the order shown; absent when pruning kept every option.",
            {"type": "string"},
        ),
        "table": _payoff_table(),
        "tied_cells": described(
            "tied_cells",
            "Cells of the table tied with its best (0 when one is best).",
            {"type": "integer", "minimum": 0},
        ),
    }
    required = [k for k in properties if k not in ("error", "kept", "table", "tied_cells")]
    payoffs = {
        "title": "payoffs",
        "description": "A number, or a list of nested payoffs.",
        "anyOf": [{"type": "number"}, {"type": "array", "items": {"$ref": "#/$defs/payoffs"}}],
    }
    return document(
        DECISION_RECORD,
        "Decision record",
        f"One line of {DECISIONS_FILE}: one decision of an LLM planner (direct-llm, game-llm): "
        "what the model was shown, what it answered, what was chosen and what it cost. Written "
        "with the episode's record, so an episode cut short leaves no decisions.",
        {
            "type": "object",
            "required": required,
            "properties": properties,
            "additionalProperties": False,
            "$defs": {"payoffs": payoffs},
        },
    )


# --- run.json and summary.json ----------------------------------------------------------------


def design_schema() -> dict[str, Any]:
    """The `design` object: the JSON Schema of `DesignOptions`, or null."""
    body = DesignOptions.model_json_schema(mode="serialization")
    body.pop("title", None)
    body.pop("description", None)
    return described(
        "design",
        "How the LLM planners asked and decided (null when the run has no LLM planner).",
        nullable(body),
    )


def arguments_schema() -> dict[str, Any]:
    """The `arguments` of an episodes run (run.json and summary.json): its fingerprint."""
    properties: dict[str, Any] = {
        "task": described("task", "The task's name.", {"type": "string"}),
        "planners": described(
            "planners",
            "The planners asked for, in table order.",
            {"type": "array", "items": {"type": "string"}, "minItems": 1},
        ),
        "episodes": described(
            "episodes", "Episodes per planner.", {"type": "integer", "minimum": 1}
        ),
        "seed": described("seed", "The seed of episode 0.", {"type": "integer"}),
        "model": described(
            "model",
            "The resolved model spec (null when no planner needs a model).",
            nullable({"type": "string"}),
        ),
        "max_decisions": described(
            "max_decisions",
            "The --max-decisions cap per episode (null: none).",
            nullable({"type": "integer", "minimum": 1}),
        ),
        "design": design_schema(),
        "options": described(
            "options", "The task's own options (its fingerprint).", {"type": "object"}
        ),
    }
    return described(
        "arguments",
        "Everything that changes an episodes run's results; a resume must repeat them.",
        {
            "type": "object",
            "required": list(properties),
            "properties": properties,
            "additionalProperties": False,
        },
    )


def run_part() -> dict[str, Any]:
    """What run.json of an episodes run holds beyond the common keys (for `run_file_schema`)."""
    return {
        "title": f"{RUN_KIND} run",
        "description": "run.json of gamellm poacher, transport and every other task command.",
        "properties": {"arguments": arguments_schema()},
    }


SUMMARY_DESCRIPTIONS: dict[str, str] = {
    "planner": "The planner of this row.",
    "episodes": "Episodes it played.",
    "errors": "Episodes that ended in outcome error.",
    "capped": "Episodes that --max-decisions ended.",
    "llm": "What its model calls cost over all episodes.",
}


def summary_row_schema() -> dict[str, Any]:
    """One planner's row (`Summary.to_json`): the shared counts, then the task's figures."""
    names = list(SUMMARY_DESCRIPTIONS)
    properties = dataclass_properties(
        Summary,
        SUMMARY_DESCRIPTIONS,
        names=names,
        schemas={"llm": usage_schema(SUMMARY_DESCRIPTIONS["llm"])},
    )
    for name in ("episodes", "errors", "capped"):
        properties[name]["minimum"] = 0
    properties["tables"] = described(
        "tables", "Tables game-llm designed (planners that design tables).", {"type": "integer"}
    )
    properties["tied_cell_fraction"] = described(
        "tied_cell_fraction",
        "Share of those tables' cells tied with their table's best.",
        {"type": "number", "minimum": 0, "maximum": 1},
    )
    return described(
        "summary row",
        "One planner's figures over its episodes; the task's own figures are further keys.",
        {
            "type": "object",
            "required": required_fields(Summary, names),
            "properties": properties,
            "additionalProperties": True,
        },
    )


def _pair_schema() -> dict[str, Any]:
    count = {"type": "integer", "minimum": 0}
    base: dict[str, Any] = {
        "a": described("a", "The first planner.", {"type": "string"}),
        "b": described("b", "The second planner.", {"type": "string"}),
        "episodes": described(
            "episodes", "Episodes both played (same seeds).", {"type": "integer"}
        ),
    }
    by_success = {
        **base,
        "won_only_by_a": described("won_only_by_a", "Episodes only a won.", count),
        "won_only_by_b": described("won_only_by_b", "Episodes only b won.", count),
        "difference": described(
            "difference", "a's success rate minus b's on these episodes.", {"type": "number"}
        ),
        "mcnemar_p": described(
            "mcnemar_p",
            "Two-sided exact McNemar p-value that both succeed equally often.",
            {"type": "number", "minimum": 0, "maximum": 1},
        ),
    }
    by_metric = {
        **base,
        "metric": described("metric", "The per-episode figure compared.", {"type": "string"}),
        "mean_difference": described(
            "mean_difference", "Mean of a's figure minus b's per episode.", {"type": "number"}
        ),
        "ci95": described(
            "ci95",
            "95 % Student-t interval of that mean (null below two episodes).",
            nullable({"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}),
        ),
    }

    def variant(title: str, description: str, properties: dict[str, Any]) -> dict[str, Any]:
        return described(
            title,
            description,
            {
                "type": "object",
                "required": list(properties),
                "properties": properties,
                "additionalProperties": False,
            },
        )

    return described(
        "paired comparison",
        "Two planners compared on the episodes both played: by success (McNemar), or by a "
        "per-episode figure (mean difference) when the task names one.",
        {
            "oneOf": [
                variant("by success", "Tasks whose episodes succeed or fail.", by_success),
                variant("by figure", "Tasks compared by a per-episode figure.", by_metric),
            ]
        },
    )


def summary_schema() -> dict[str, Any]:
    """The JSON Schema of an episodes run's summary.json."""
    properties: dict[str, Any] = {
        "arguments": arguments_schema(),
        "summaries": described(
            "summaries",
            "One row per planner asked for, in table order.",
            {"type": "array", "items": summary_row_schema()},
        ),
        "paired": described(
            "paired",
            "Every two planners compared, in table order.",
            {"type": "array", "items": _pair_schema()},
        ),
        "reference": described(
            "reference",
            "The task's reference planner, run beside the others for the summaries (null: none).",
            nullable({"type": "string"}),
        ),
    }
    return document(
        SUMMARY,
        "Run summary",
        f"{SUMMARY_FILE} of an episodes run: its arguments, each planner's figures and the "
        "paired comparisons; rewritten when the run (or a resume of it) finishes.",
        {
            "type": "object",
            "required": list(properties),
            "properties": properties,
            "additionalProperties": False,
        },
    )
