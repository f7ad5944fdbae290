"""Model flags shared by every command that talks to a model, and the totals line at the end."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from gamellm.argtypes import int_at_least
from gamellm.llm import SPEC_HELP, LLMClient, make_client
from gamellm.runfolder import TRANSCRIPT_FILE


def add_llm_arguments(parser: argparse.ArgumentParser) -> None:
    """Add --model SPEC, --no-cache, --cache-dir DIR and --max-calls N to `parser`."""
    group = parser.add_argument_group("language model")
    group.add_argument("--model", metavar="SPEC", default=None, help=SPEC_HELP)
    group.add_argument(
        "--no-cache", action="store_true", help="do not read or write the answer cache"
    )
    group.add_argument(
        "--cache-dir",
        metavar="DIR",
        default=None,
        help="answer cache folder (default: $GAMELLM_CACHE_DIR, else ~/.cache/gamellm)",
    )
    group.add_argument(
        "--max-calls",
        metavar="N",
        type=int_at_least(1, "max-calls"),
        default=None,
        help="stop cleanly before making more than N model calls",
    )


def client_from_args(args: argparse.Namespace, run_dir: str | Path | None = None) -> LLMClient:
    """The client the flags describe; its transcript goes to RUN_DIR/transcript.jsonl if given."""
    transcript = str(Path(run_dir) / TRANSCRIPT_FILE) if run_dir is not None else None
    return make_client(
        spec=getattr(args, "model", None),
        cache=False if getattr(args, "no_cache", False) else None,
        cache_dir=getattr(args, "cache_dir", None),
        transcript_path=transcript,
        max_calls=getattr(args, "max_calls", None),
    )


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
