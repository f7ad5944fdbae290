"""Model flags shared by every command that talks to a model, and the totals line at the end."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from gamellm.knobs import add_flags, from_flags
from gamellm.llm import LLMClient
from gamellm.llm.options import ModelOptions
from gamellm.runfolder import TRANSCRIPT_FILE


def add_llm_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the `ModelOptions` flags (--model SPEC, --no-cache, --cache-dir DIR, --max-calls N)."""
    add_flags(parser.add_argument_group("language model"), ModelOptions())


def model_options(args: argparse.Namespace) -> ModelOptions:
    """The model options that parsed flags (`add_llm_arguments`) give."""
    return from_flags(ModelOptions(), args)


def client_from_args(args: argparse.Namespace, run_dir: str | Path | None = None) -> LLMClient:
    """The client the flags describe; its transcript goes to RUN_DIR/transcript.jsonl if given."""
    transcript = str(Path(run_dir) / TRANSCRIPT_FILE) if run_dir is not None else None
    return model_options(args).client(transcript_path=transcript)


def llm_totals(client: LLMClient) -> dict[str, Any]:
    """The accounting object every --json output carries under "llm"."""
    return client.stats.as_dict()


def report_llm(client: LLMClient) -> None:
    """Print the model totals line to stderr."""
    s = client.stats.as_dict()
    hits = client.stats.cached
    print(
        f"llm {client.spec}: {s['calls']} call(s) ({hits} cached), "
        f"{s['retries']} re-prompt(s) after an invalid answer, {s['failures']} failure(s), "
        f"{s['prompt_tokens']}+{s['completion_tokens']} tokens, {s['latency_s']:.2f} s",
        file=sys.stderr,
    )
