"""The request bodies the studio accepts; anything else is 422 naming the field."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field

MAX_TEXT = 4000
MAX_YAML = 200_000


class Body(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ScenarioText(Body):
    yaml: str = Field(max_length=MAX_YAML)


class NewTuning(Body):
    scenario: str | None = Field(default=None, max_length=200)
    yaml: str | None = Field(default=None, max_length=MAX_YAML)
    goal: str | None = Field(default=None, max_length=MAX_TEXT)
    tuner: Literal["llm", "baseline"] = "llm"
    model: str | None = Field(default=None, max_length=500)
    rounds: int = Field(default=8, ge=1, le=100)
    seed: int | None = Field(default=None, ge=0, le=2**31 - 1)
    temperature: float = Field(default=0.0, ge=0.0, le=2.0)


class OpenRun(Body):
    path: str = Field(max_length=1000)


class Design(Body):
    rounds: int | None = Field(default=None, ge=1, le=100)


class Edit(Body):
    params: dict[str, Any]


class Verdict(Body):
    decision: Literal["accept", "retry", "stop"]
    text: str = Field(default="", max_length=MAX_TEXT)
    design_next: bool = True
