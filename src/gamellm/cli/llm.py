"""`gamellm llm check`: one structured round trip to the configured model."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from gamellm.cli._output import emit_json, note
from gamellm.errors import RunError
from gamellm.llm import SPEC_HELP, LLMConfigError, LLMOutputError, make_client, parse_spec

CHECK_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "sum": {"type": "integer"},
        "word": {"type": "string", "maxLength": 24},
    },
    "required": ["sum", "word"],
    "additionalProperties": False,
}
CHECK_MESSAGES = [
    {"role": "system", "content": "You answer with one JSON object and nothing else."},
    {
        "role": "user",
        "content": 'What is 2 + 3? Put the number in "sum" and any one English word in "word".',
    },
]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add `gamellm llm check`."""
    parser = subparsers.add_parser(
        "llm",
        help="language model utilities",
        description="Language model utilities: check makes one structured round trip.",
    )
    verbs = parser.add_subparsers(dest="llm_command", metavar="VERB")
    check = verbs.add_parser(
        "check",
        help="one structured round trip to the model",
        description="Ask the model one small structured question and report how it went "
        "(validity, tokens, seconds). Exit 0: a valid answer; 1: the model failed or never "
        "gave a valid answer; 2: a bad model spec or configuration.",
    )
    check.add_argument("--model", metavar="SPEC", default=None, help=SPEC_HELP)
    check.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    check.set_defaults(func=run_check)
    parser.set_defaults(func=lambda args: _no_verb(parser))


def _no_verb(parser: argparse.ArgumentParser) -> int:
    parser.print_help(sys.stderr)
    return 2


def _one_line(text: object) -> str:
    return " ".join(str(text).split())[:300]


def run_check(args: argparse.Namespace) -> int:
    """Make the round trip; exit 0 valid answer, 1 no valid answer, 2 bad spec."""
    result: dict[str, Any] = {
        "model": args.model or "",
        "ok": False,
        "schema_valid": False,
        "latency_s": None,
        "retries": 0,
        "prompt_tokens": 0,
        "completion_tokens": 0,
        "error": None,
    }
    code = 0
    load_s = None
    started = time.perf_counter()
    client = None
    try:
        parsed = parse_spec(args.model)
        result["model"] = f"{parsed.kind}:{parsed.model}" if parsed.model else parsed.kind
        client = make_client(args.model, cache=False)
        result["model"] = client.spec
        load = getattr(client.backend, "load", None)
        if callable(load):  # an embedded model: load first, so latency is the round trip
            load()
            load_s = time.perf_counter() - started
        started = time.perf_counter()
        response = client.complete(CHECK_MESSAGES, schema=CHECK_SCHEMA, max_tokens=100)
        result.update(
            ok=True,
            schema_valid=True,
            retries=response.retries,
            prompt_tokens=response.prompt_tokens,
            completion_tokens=response.completion_tokens,
        )
    except LLMConfigError as exc:
        result["error"] = _one_line(exc)
        code = 2
    except LLMOutputError as exc:
        result["error"] = _one_line(exc)
        code = 1
    except RunError as exc:
        result["error"] = _one_line(exc)
        code = 1
    result["latency_s"] = round(time.perf_counter() - started, 4)
    if client is not None and code != 0:
        stats = client.stats.as_dict()
        result.update(
            retries=stats["retries"],
            prompt_tokens=stats["prompt_tokens"],
            completion_tokens=stats["completion_tokens"],
        )
    _report(result, load_s)
    if args.json:
        emit_json(result)
    return code


def _report(result: dict[str, Any], load_s: float | None) -> None:
    if result["error"]:
        note(f"gamellm llm check: {result['model']}: failed: {result['error']}")
        return
    latency = result["latency_s"] or 0.0
    rate = result["completion_tokens"] / latency if latency > 0 else 0.0
    note(
        f"model {result['model']}: schema-valid answer in {latency:.2f} s "
        f"({result['completion_tokens']} tokens, {rate:.1f} tokens/s, "
        f"{result['retries']} re-prompt(s) after an invalid answer)"
        + (f"; model loaded in {load_s:.2f} s" if load_s is not None else "")
    )
