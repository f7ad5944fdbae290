"""The model knobs of every command that talks to a model: which model, its cache, its budget.

`ModelOptions` is the one definition of `--model`, `--cache`/`--no-cache`, `--cache-dir` and
`--max-calls`: the flags are generated from its fields (`gamellm.knobs.add_flags`), and
`client()` turns the chosen values into a ready `LLMClient`.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

from gamellm.knobs import Knob, Knobs
from gamellm.llm.client import LLMClient
from gamellm.llm.spec import SPEC_HELP, make_client


class ModelOptions(Knobs):
    """Which language model a command asks, and how its answers are cached and budgeted."""

    model: Annotated[str | None, Knob("--model", SPEC_HELP, metavar="SPEC", axis=False)] = None
    cache: Annotated[
        bool,
        Knob(
            "--cache",
            "read and write the answer cache (default; --no-cache: neither)",
            axis=False,
        ),
    ] = True
    cache_dir: Annotated[
        str | None,
        Knob(
            "--cache-dir",
            "answer cache folder (default: $GAMELLM_CACHE_DIR, else ~/.cache/gamellm)",
            metavar="DIR",
            axis=False,
        ),
    ] = None
    max_calls: Annotated[
        int | None,
        Field(ge=1),
        Knob(
            "--max-calls",
            "stop cleanly before making more than N model calls",
            metavar="N",
            axis=False,
        ),
    ] = None

    def client(self, transcript_path: str | None = None) -> LLMClient:
        """The client these options describe; its transcript goes to `transcript_path`."""
        return make_client(
            spec=self.model,
            cache=None if self.cache else False,
            cache_dir=self.cache_dir,
            transcript_path=transcript_path,
            max_calls=self.max_calls,
        )
