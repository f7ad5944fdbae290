"""LLM layer over the scripted double: extraction, validation, re-prompts, cache, transcript,
budget, accounting, async, spec parsing and the CLI flags."""

from __future__ import annotations

import argparse
import asyncio
import json
import threading
import time

import jsonschema
import pytest
from pydantic import BaseModel, Field

from gamellm.cli._llm_args import add_llm_arguments, client_from_args, report_llm
from gamellm.errors import InputError, RunError
from gamellm.llm import (
    CallBudgetExceeded,
    LLMConfigError,
    LLMOutputError,
    extract_json,
    make_client,
    parse_spec,
)
from gamellm.llm.structured import OutputRejected

PAIR = {
    "type": "object",
    "properties": {
        "row": {"type": "integer", "minimum": 0, "maximum": 10},
        "col": {"type": "integer"},
    },
    "required": ["row", "col"],
}
ASK = [{"role": "user", "content": "Give row and col."}]


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GAMELLM_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("GAMELLM_MODEL", raising=False)


# -- extraction ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('{"a": 1}', {"a": 1}),
        ('```json\n{"a": [1, 2]}\n```', {"a": [1, 2]}),
        ('Sure! Here it is: {"a": {"b": 2}} Hope that helps.', {"a": {"b": 2}}),
        ('```\n{"a": 3}\n```\nand more {"z": 0}', {"a": 3}),
        ("[1, 2, 3]", [1, 2, 3]),
    ],
)
def test_extract_json_tolerates_fences_and_prose(text, expected):
    assert extract_json(text) == expected


def test_extract_json_prefers_the_wanted_type():
    assert extract_json('see [1] then {"x": 3}', dict) == {"x": 3}


@pytest.mark.parametrize(
    ("text", "fragment"),
    [("", "empty"), ("no json here", "no JSON"), ('{"a": [1, 2', "truncated")],
)
def test_extract_json_errors_are_specific(text, fragment):
    with pytest.raises(OutputRejected, match=fragment):
        extract_json(text)


# -- validation and re-prompts ---------------------------------------------------------------


def test_valid_first_answer_needs_no_retry():
    client = make_client("scripted", replies=['{"row": 3, "col": 4}'])
    resp = client.complete(ASK, schema=PAIR)
    assert resp.data == {"row": 3, "col": 4}
    assert resp.retries == 0 and not resp.cached and resp.model == "scripted"
    assert client.stats.as_dict()["calls"] == 1


def test_invalid_answer_is_reprompted_with_the_quoted_error():
    client = make_client(
        "scripted", replies=['{"row": 11, "col": 4}', 'Fixed: ```json\n{"row": 10, "col": 4}\n```']
    )
    resp = client.complete(ASK, schema=PAIR)
    assert resp.data == {"row": 10, "col": 4} and resp.retries == 1
    second = client.backend.received[1]
    assert second[: len(ASK)] == ASK
    assert second[-2] == {"role": "assistant", "content": '{"row": 11, "col": 4}'}
    assert second[-1]["role"] == "user"
    assert "$.row" in second[-1]["content"] and "maximum of 10" in second[-1]["content"]
    stats = client.stats.as_dict()
    assert (stats["calls"], stats["retries"], stats["failures"]) == (1, 1, 0)


def test_retries_are_bounded_and_the_error_carries_raw_text():
    client = make_client(
        "scripted", replies=['{"row": 1', "nothing", '{"row": "x", "col": 1}', "x"]
    )
    with pytest.raises(LLMOutputError) as info:
        client.complete(ASK, schema=PAIR, retries=2)
    err = info.value
    assert err.raw_text == '{"row": "x", "col": 1}'
    assert len(err.errors) == 3
    assert "truncated" in err.errors[0] and "no JSON" in err.errors[1] and "$.row" in err.errors[2]
    assert len(client.backend.received) == 3  # never a 4th attempt
    assert client.stats.as_dict()["failures"] == 1
    assert client.stats.as_dict()["retries"] == 2


def test_missing_field_is_never_invented():
    client = make_client("scripted", replies=['{"row": 1}'] * 3)
    with pytest.raises(LLMOutputError, match="'col' is a required property"):
        client.complete(ASK, schema=PAIR)


def test_validate_hook_rejection_reaches_the_prompt_and_its_value_is_returned():
    def distinct(data):
        if data["row"] == data["col"]:
            raise ValueError("row and col must differ")
        return (data["row"], data["col"])

    client = make_client("scripted", replies=['{"row": 2, "col": 2}', '{"row": 2, "col": 5}'])
    resp = client.complete(ASK, schema=PAIR, validate=distinct)
    assert resp.data == (2, 5)
    assert "row and col must differ" in client.backend.received[1][-1]["content"]


def test_pydantic_schema_gives_an_instance_and_reaches_the_backend():
    class Pair(BaseModel):
        row: int = Field(ge=0, le=10)
        col: int

    client = make_client("scripted", replies=['{"row": -1, "col": 0}', '{"row": 1, "col": 0}'])
    resp = client.complete(ASK, schema=Pair)
    assert isinstance(resp.data, Pair) and resp.data.row == 1
    assert client.backend.schemas[0]["properties"]["row"]["maximum"] == 10
    assert "row" in client.backend.received[1][-1]["content"]


def test_no_schema_returns_text_only():
    client = make_client("scripted", replies=["free text"])
    resp = client.complete(ASK)
    assert resp.text == "free text" and resp.data is None


def test_callable_replies_see_the_messages():
    client = make_client(
        "scripted", replies=[lambda msgs: json.dumps({"row": len(msgs), "col": 0})]
    )
    assert client.complete(ASK, schema=PAIR).data == {"row": 1, "col": 0}


def test_running_out_of_scripted_replies_is_a_run_error():
    client = make_client("scripted", replies=[])
    with pytest.raises(RunError, match="scripted"):
        client.complete(ASK)


def test_bad_messages_and_schema_are_rejected_before_any_call():
    client = make_client("scripted", replies=["{}"])
    with pytest.raises(TypeError):
        client.complete([{"role": "robot", "content": "x"}])
    with pytest.raises(jsonschema.SchemaError):
        client.complete(ASK, schema={"type": "no-such-type"})
    assert client.backend.received == []


# -- accounting and budget ----------------------------------------------------------------


def test_stats_keys_are_exactly_the_contract():
    client = make_client("scripted", replies=['{"row": 1, "col": 1}'])
    client.complete(ASK, schema=PAIR)
    stats = client.stats.as_dict()
    assert list(stats)[:-1] == [
        "calls",
        "retries",
        "failures",
        "prompt_tokens",
        "completion_tokens",
        "latency_s",
    ]
    assert list(stats)[-1] == "cached" and stats["cached"] == 0  # added: cache hits
    assert stats["prompt_tokens"] > 0 and stats["completion_tokens"] > 0


def test_max_calls_stops_before_the_call():
    client = make_client("scripted", replies=['{"row": 1, "col": 1}'] * 5, max_calls=2)
    client.complete(ASK, schema=PAIR)
    client.complete(ASK, schema=PAIR)
    with pytest.raises(CallBudgetExceeded, match="--max-calls 2"):
        client.complete(ASK, schema=PAIR)
    assert len(client.backend.received) == 2
    assert isinstance(CallBudgetExceeded("x"), RunError)


def test_retries_do_not_consume_the_call_budget():
    client = make_client("scripted", replies=["bad", '{"row": 1, "col": 1}'], max_calls=1)
    assert client.complete(ASK, schema=PAIR).retries == 1


# -- cache and transcript -------------------------------------------------------------------


def test_cache_serves_identical_calls_and_separates_different_ones(tmp_path):
    replies = ['{"row": 1, "col": 1}', '{"row": 2, "col": 2}', '{"row": 3, "col": 3}']
    client = make_client("scripted", replies=replies, cache=True, cache_dir=str(tmp_path / "c"))
    first = client.complete(ASK, schema=PAIR)
    again = client.complete(ASK, schema=PAIR)
    assert again.cached and again.data == first.data and len(client.backend.received) == 1
    other_params = client.complete(ASK, schema=PAIR, max_tokens=7)
    assert not other_params.cached and other_params.data == {"row": 2, "col": 2}
    other_text = client.complete([{"role": "user", "content": "other"}], schema=PAIR)
    assert not other_text.cached
    stats = client.stats.as_dict()
    assert stats["calls"] == 4 and client.stats.cached == 1
    # a fresh client (a rerun) reads the same file
    rerun = make_client("scripted", replies=[], cache=True, cache_dir=str(tmp_path / "c"))
    assert rerun.complete(ASK, schema=PAIR).cached


def test_cache_is_off_by_default_above_temperature_zero_and_when_disabled(tmp_path):
    replies = ['{"row": 1, "col": 1}'] * 4
    client = make_client("scripted", replies=replies, cache=None, cache_dir=str(tmp_path))
    client.complete(ASK, schema=PAIR)
    assert not client.complete(ASK, schema=PAIR).cached  # scripted: off unless asked
    off = make_client("scripted", replies=replies, cache=False, cache_dir=str(tmp_path))
    off.complete(ASK, schema=PAIR)
    assert not off.complete(ASK, schema=PAIR).cached


def test_a_cached_answer_that_fails_a_new_hook_is_not_served(tmp_path):
    replies = ['{"row": 1, "col": 1}', '{"row": 1, "col": 2}']
    client = make_client("scripted", replies=replies, cache=True, cache_dir=str(tmp_path))
    client.complete(ASK, schema=PAIR)

    def differ(data):
        if data["row"] == data["col"]:
            raise ValueError("must differ")
        return data

    resp = client.complete(ASK, schema=PAIR, validate=differ)
    assert not resp.cached and resp.data == {"row": 1, "col": 2}


def test_transcript_records_every_attempt(tmp_path):
    path = tmp_path / "run" / "transcript.jsonl"
    client = make_client(
        "scripted",
        replies=["oops", '{"row": 1, "col": 1}'],
        transcript_path=str(path),
        cache=True,
        cache_dir=str(tmp_path / "c"),
    )
    client.complete(ASK, schema=PAIR)
    client.complete(ASK, schema=PAIR)
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert [(r["attempt"], r["cached"], r["error"] is None) for r in lines] == [
        (0, False, False),
        (1, False, True),
        (0, True, True),
    ]
    for record in lines:
        assert {"messages", "response", "usage", "latency_s", "cached", "model"} <= set(record)
    assert lines[1]["messages"][-1]["role"] == "user"


# -- async ----------------------------------------------------------------------------------


def test_acomplete_runs_concurrently_up_to_the_limit():
    in_flight = 0
    peak = 0
    lock = threading.Lock()

    def slow(_msgs):
        nonlocal in_flight, peak
        with lock:
            in_flight += 1
            peak = max(peak, in_flight)
        time.sleep(0.05)
        with lock:
            in_flight -= 1
        return '{"row": 1, "col": 1}'

    client = make_client("scripted", replies=[*([slow] * 6), "again"], max_concurrency=2)

    async def main():
        return await asyncio.gather(*(client.acomplete(ASK, schema=PAIR) for _ in range(6)))

    results = asyncio.run(main())
    assert all(r.data == {"row": 1, "col": 1} for r in results)
    assert peak == 2
    assert client.stats.as_dict()["calls"] == 6
    # the client works in a second event loop too
    assert asyncio.run(client.acomplete(ASK)).text == "again"


# -- specs and CLI helpers ------------------------------------------------------------------


def test_spec_parsing():
    assert parse_spec("openai:llama3:8b@http://host:11434/v1").model == "llama3:8b"
    assert parse_spec("openai:llama3:8b@http://host:11434/v1").base_url == "http://host:11434/v1"
    assert parse_spec("openai:gpt-4o").base_url is None
    assert parse_spec("local:/x/m.gguf").model == "/x/m.gguf"
    assert parse_spec(None).kind == "local"


def test_spec_from_environment(monkeypatch):
    monkeypatch.setenv("GAMELLM_MODEL", "openai:m@http://127.0.0.1:1/v1")
    assert parse_spec(None).model == "m"


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [
        ("bogus:x", "unknown backend"),
        ("openai:", "missing model"),
        ("openai:m@ftp://x", "http"),
        ("local:/no/such/file.gguf", "no such GGUF"),
    ],
)
def test_bad_specs_are_config_errors(spec, fragment):
    with pytest.raises(LLMConfigError, match=fragment) as info:
        make_client(spec)
    assert isinstance(info.value, InputError)


@pytest.mark.slow
def test_openai_without_key_names_the_variable(monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    with pytest.raises(LLMConfigError, match="OPENAI_API_KEY"):
        make_client("openai:gpt-4o")


def test_cli_helpers_build_the_client(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    add_llm_arguments(parser)
    args = parser.parse_args(
        ["--model", "scripted", "--no-cache", "--cache-dir", str(tmp_path), "--max-calls", "3"]
    )
    client = client_from_args(args, run_dir=tmp_path / "run")
    assert client.max_calls == 3 and client.transcript is not None
    assert str(client.transcript.path).endswith("run/transcript.jsonl")
    report_llm(client)
    assert "0 call(s)" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        parser.parse_args(["--max-calls", "0"])


def test_cli_check_bad_spec_exits_2_with_json(capsys):
    from gamellm.cli import main

    assert main(["llm", "check", "--model", "nope:x", "--json"]) == 2
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] is False and "unknown backend" in out["error"]
    assert set(out) == {
        "model",
        "ok",
        "schema_valid",
        "latency_s",
        "retries",
        "prompt_tokens",
        "completion_tokens",
        "error",
    }


def test_decoding_schema_enumerates_small_integer_ranges_only():
    from gamellm.llm.decoding.grammar import grammar_friendly

    schema = {
        "type": "object",
        "properties": {
            "a": {"type": "integer", "minimum": -2, "maximum": 2, "description": "d"},
            "b": {
                "type": "array",
                "items": {"type": "integer", "exclusiveMinimum": 0, "maximum": 3},
            },
            "c": {"type": "number", "minimum": 0, "maximum": 1},
            "d": {"type": "integer", "minimum": 0, "maximum": 10**6},
        },
    }
    out = grammar_friendly(schema)
    assert out["properties"]["a"] == {"description": "d", "enum": [-2, -1, 0, 1, 2]}
    assert out["properties"]["b"]["items"] == {"enum": [1, 2, 3]}
    assert out["properties"]["c"] == schema["properties"]["c"]
    assert out["properties"]["d"] == schema["properties"]["d"]
    assert schema["properties"]["a"]["type"] == "integer"  # the original is untouched


def test_unusable_cache_folder_is_a_config_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    client = make_client("scripted", replies=["{}"], cache=True, cache_dir=str(blocker / "sub"))
    with pytest.raises(LLMConfigError, match="--cache-dir"):
        client.complete(ASK, schema={"type": "object"})


@pytest.mark.parametrize(
    "bad", [{"retries": -1}, {"max_tokens": 0}, {"temperature": -0.1}, {"top_p": 0.0}]
)
def test_nonsense_call_parameters_are_rejected_before_any_call(bad):
    client = make_client("scripted", replies=["{}"])
    with pytest.raises(ValueError):
        client.complete(ASK, **bad)
    assert client.backend.received == [] and client.stats.as_dict()["calls"] == 0


def test_a_file_that_is_not_a_gguf_model_is_a_config_error(tmp_path):
    junk = tmp_path / "junk.gguf"
    junk.write_bytes(b"GGUF? no: " + bytes(range(256)) * 4)
    client = make_client(f"local:{junk}")
    with pytest.raises(LLMConfigError, match="cannot load GGUF model"):
        client.complete(ASK)
