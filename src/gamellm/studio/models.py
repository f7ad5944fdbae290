"""The request bodies the studio accepts, each a registered format (`gamellm schema
studio-tuning`); anything else is 422 naming the field.

They need only pydantic, so `gamellm schema` lists them without the studio extra installed.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import ConfigDict, Field

from gamellm.typed import Strict, register_format

MAX_TEXT = 4000
MAX_YAML = 200_000


class ScenarioText(Strict):
    """POST /api/scenarios/check: a scenario's YAML text to validate and draw."""

    model_config = ConfigDict(defer_build=False, title="Studio: check a scenario")

    yaml: str = Field(max_length=MAX_YAML)
    """The scenario file's text."""


class NewTuning(Strict):
    """POST /api/tuning: start a tuning session on a shipped scenario or on YAML text."""

    model_config = ConfigDict(defer_build=False, title="Studio: start a tuning session")

    scenario: str | None = Field(default=None, max_length=200)
    """A shipped scenario's name (when no yaml is given)."""
    yaml: str | None = Field(default=None, max_length=MAX_YAML)
    """A scenario file's text (instead of a shipped name)."""
    goal: str | None = Field(default=None, max_length=MAX_TEXT)
    """The wanted behaviour in words (default: the scenario's goal)."""
    tuner: Literal["llm", "baseline"] = "llm"
    """Who proposes the parameters: the LLM tuner or the non-LLM baseline."""
    model: str | None = Field(default=None, max_length=500)
    """One of the model specs the studio was started with (default: the first)."""
    rounds: int = Field(default=8, ge=1, le=100)
    """The most rounds the session runs."""
    seed: int | None = Field(default=None, ge=0, le=2**31 - 1)
    """The seed of the model's sampling (default: none)."""
    temperature: float = Field(default=0.0, ge=0.0, le=2.0)
    """The model's sampling temperature."""


class OpenRun(Strict):
    """POST /api/tuning/open: reopen a tuning run folder below the runs folder."""

    model_config = ConfigDict(defer_build=False, title="Studio: reopen a tuning run")

    path: str = Field(max_length=1000)
    """The run folder, relative to the runs folder."""


class Design(Strict):
    """POST /api/tuning/{id}/design: let the tuner propose the next round."""

    model_config = ConfigDict(defer_build=False, title="Studio: design the next round")

    rounds: int | None = Field(default=None, ge=1, le=100)
    """A new round cap for the session (default: keep it)."""


class Edit(Strict):
    """POST /api/tuning/{id}/edit: a person's correction of the proposed parameters."""

    model_config = ConfigDict(defer_build=False, title="Studio: edit the parameters")

    params: dict[str, Any]
    """Player name to the parameters to change (as in a parameter file)."""


class Verdict(Strict):
    """POST /api/tuning/{id}/feedback: a person's verdict on the last round."""

    model_config = ConfigDict(defer_build=False, title="Studio: give feedback")

    decision: Literal["accept", "retry", "stop"]
    """Accept the round, retry with the feedback, or stop the session."""
    text: str = Field(default="", max_length=MAX_TEXT)
    """The feedback in words (what should change)."""
    design_next: bool = True
    """When the session goes on, let the tuner propose the next round at once."""


for _name, _model, _what in (
    ("studio-check", ScenarioText, "the studio's scenario check request"),
    ("studio-tuning", NewTuning, "the studio's new tuning session request"),
    ("studio-open", OpenRun, "the studio's reopen request"),
    ("studio-design", Design, "the studio's design request"),
    ("studio-edit", Edit, "the studio's edit request"),
    ("studio-feedback", Verdict, "the studio's feedback request"),
):
    register_format(_name, _model, _what, f"{_what} body (JSON)")
