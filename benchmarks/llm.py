"""LLM layer benchmark (JSON lines): embedded model cold load, one structured answer of at most
100 output tokens, prompt processing speed, and cache hits — each next to its peer in the same
process (raw llama-cpp-python call; a real model call for the cache) — and the two local
decoders side by side on the same prompts: "fill" (forces the JSON skeleton, the default) against
"grammar" (llama.cpp's grammar-constrained sampling), prompt already evaluated, so only the
answer's cost is compared — and the fill decoder with and without its guessed continuations
(`gamellm.llm.decoding.drafts`), on the same cases and a 9x9 score table like the main job's.

    .venv/bin/python benchmarks/llm.py [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from typing import Any

ANSWER_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "payoffs": {
            "type": "array",
            "minItems": 4,
            "maxItems": 4,
            "items": {
                "type": "array",
                "minItems": 2,
                "maxItems": 2,
                "items": {"type": "integer", "minimum": -10, "maximum": 10},
            },
        }
    },
    "required": ["payoffs"],
    "additionalProperties": False,
}
MESSAGES = [
    {"role": "system", "content": "You design payoffs of two-player games. Answer in JSON only."},
    {
        "role": "user",
        "content": "Joint actions (C,C), (C,D), (D,C), (D,D) of a prisoner's dilemma. Give the "
        "[row, column] payoffs of each joint action as integers from -10 to 10.",
    },
]


def emit(**fields: Any) -> None:
    print(json.dumps(fields), flush=True)


def decoder_cases() -> list[tuple[str, list[dict[str, str]], dict[str, Any]]]:
    """(name, messages, schema): a payoff table, and the cost tuner's two stages."""
    from gamellm.design.tuning.llm_tuner import LLMTuner
    from gamellm.design.tuning.loop import scenario_goal
    from gamellm.games.trajectory import load_scenario

    scenario = load_scenario("tune_force_overtake")
    tuner = LLMTuner(None, scenario, scenario_goal(scenario, None))
    description = "\n".join(
        f"{car} aims to drive at {speed} m/s in the {lane} lane."
        for car, speed, lane in (("Red", 0.6, "left"), ("Green", 0.9, "right"))
    )
    return [
        ("payoff_table_4x2", MESSAGES, ANSWER_SCHEMA),
        ("tuner_stage1_motion", tuner.motion_messages([]), tuner.motion_schema),
        ("tuner_stage2_params", tuner.cost_messages(description, []), tuner.params_schema),
    ]


REGIONS = ("SW", "NE", "W", "SE", "S", "NW", "C", "E", "N")


def score_table_case() -> tuple[str, list[dict[str, str]], dict[str, Any]]:
    """A 9x9 team score table, the shape of a Stop-the-Poacher decision."""
    from gamellm.design.scores import table_schema

    options = "\n".join(f"  {chr(65 + i)}) explore {r}" for i, r in enumerate(REGIONS))
    content = (
        "Objective: protect the Rhino from the Poacher.\n\nResponder options:\n"
        + options
        + "\nDrone options:\n"
        + options
        + '\n\nScore every combination of one option per agent. Answer {"scores": [[...],'
        " ...]}: 9 rows, one per Responder option A..I; 9 integers per row, one per Drone "
        "option A..I, each from 0 (worst) to 10 (best)."
    )
    messages = [
        {"role": "system", "content": "You judge joint actions. You answer with JSON only."},
        {"role": "user", "content": content},
    ]
    return "score_table_9x9", messages, table_schema([9, 9], ["Responder", "Drone"])


def drafts_row(
    model: Any, name: str, messages: list[dict[str, str]], schema: dict[str, Any], repeats: int
) -> dict[str, Any]:
    """The fill decoder on one case without and with guesses: median answer time (the prompt
    evaluated from its last reused chunk, the same on both sides), forward passes, answers."""
    from gamellm.llm import make_client
    from gamellm.llm.backends.local_fill import _adapter

    feeder = _adapter(model).feeder
    default = feeder.drafting
    row: dict[str, Any] = {"bench": "llm.drafts", "case": name}
    try:
        for label, drafting in (("plain", False), ("drafts", True)):
            feeder.drafting = drafting
            client = make_client("local", cache=False, decoder="fill")
            client.complete(messages, schema=schema, max_tokens=400)  # prompt into the KV cache
            times, passes, answer = [], 0, None
            for _ in range(max(1, repeats)):
                before = feeder.passes
                resp = client.complete(messages, schema=schema, max_tokens=400)
                times.append(resp.latency_s)
                passes, answer = feeder.passes - before, resp.data
            row[f"{label}_s"] = round(statistics.median(times), 4)
            row[f"{label}_passes"] = passes
            row[f"{label}_answer"] = answer
    finally:
        feeder.drafting = default
    row["speedup"] = round(row["plain_s"] / row["drafts_s"], 2) if row["drafts_s"] else None
    row["same_answer"] = row["plain_answer"] == row["drafts_answer"]
    return row


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3, help="timed answers after the first")
    args = parser.parse_args()

    started = time.perf_counter()
    from gamellm.llm import make_client
    from gamellm.llm.backends.local import LocalBackend

    import_s = time.perf_counter() - started
    backend = LocalBackend()
    started = time.perf_counter()
    model = backend.load()
    load_s = time.perf_counter() - started
    emit(
        bench="llm.cold_load",
        model=backend.model,
        n_threads=backend.n_threads,
        n_ctx=backend.n_ctx,
        import_s=round(import_s, 4),
        load_s=round(load_s, 4),
        goal_s=1.0,
        met=load_s <= 1.0,
    )

    with tempfile.TemporaryDirectory() as cache_dir:
        client = make_client("local", cache=False, cache_dir=cache_dir)
        answers = []
        for _ in range(args.repeats + 1):
            resp = client.complete(MESSAGES, schema=ANSWER_SCHEMA, max_tokens=100)
            answers.append(resp)
        warm = answers[1:] or answers
        latency = statistics.median(r.latency_s for r in warm)
        tokens = statistics.median(r.completion_tokens for r in warm)

        # Peer: the same request straight to llama-cpp-python, no client layer.
        from gamellm.llm.decoding.grammar import grammar_friendly

        raw_times = []
        for _ in range(max(1, args.repeats)):
            t0 = time.perf_counter()
            model.create_chat_completion(
                messages=MESSAGES,
                temperature=0.0,
                top_k=1,
                max_tokens=100,
                response_format={"type": "json_object", "schema": grammar_friendly(ANSWER_SCHEMA)},
            )
            raw_times.append(time.perf_counter() - t0)
        raw = statistics.median(raw_times)
        emit(
            bench="llm.structured_answer",
            model=backend.model,
            first_s=round(answers[0].latency_s, 4),
            median_s=round(latency, 4),
            completion_tokens=tokens,
            prompt_tokens=answers[0].prompt_tokens,
            tokens_per_s=round(tokens / latency, 1) if latency else None,
            raw_llama_cpp_s=round(raw, 4),
            ratio_vs_raw=round(latency / raw, 3) if raw else None,
            retries=sum(r.retries for r in answers),
            goal_s=3.0,
            met=latency <= 3.0 and tokens <= 100,
        )

        # Prompt processing: a long prompt (payoff tables for large games are long).
        filler = " ".join(f"joint action {i}: (a{i % 11}, b{i // 11})." for i in range(121))
        tokens_in = model.tokenize(filler.encode())
        model.reset()
        t0 = time.perf_counter()
        model.eval(tokens_in)
        eval_s = time.perf_counter() - t0
        model.reset()
        emit(
            bench="llm.prompt_processing",
            prompt_tokens=len(tokens_in),
            seconds=round(eval_s, 4),
            tokens_per_s=round(len(tokens_in) / eval_s, 1),
        )

        for name, messages, schema in decoder_cases():
            row: dict[str, Any] = {"bench": "llm.decoders", "case": name}
            for decoder in ("grammar", "fill"):
                peer = make_client("local", cache=False, decoder=decoder)
                peer.complete(messages, schema=schema, max_tokens=400)  # prompt into the KV cache
                runs = [
                    peer.complete(messages, schema=schema, max_tokens=400)
                    for _ in range(max(1, args.repeats))
                ]
                row[f"{decoder}_s"] = round(statistics.median(r.latency_s for r in runs), 4)
                row[f"{decoder}_tokens"] = runs[0].completion_tokens
                row[f"{decoder}_answer"] = runs[0].data
            row["speedup"] = round(row["grammar_s"] / row["fill_s"], 2) if row["fill_s"] else None
            emit(**row)

        for name, messages, schema in [*decoder_cases(), score_table_case()]:
            emit(**drafts_row(model, name, messages, schema, args.repeats))

        cached = make_client("local", cache=True, cache_dir=cache_dir)
        first = cached.complete(MESSAGES, schema=ANSWER_SCHEMA, max_tokens=100)
        hits = []
        for _ in range(50):
            resp = cached.complete(MESSAGES, schema=ANSWER_SCHEMA, max_tokens=100)
            assert resp.cached
            hits.append(resp.latency_s)
        hit = statistics.median(hits)
        emit(
            bench="llm.cache_hit",
            median_ms=round(hit * 1000, 3),
            max_ms=round(max(hits) * 1000, 3),
            model_call_s=round(first.latency_s, 4),
            ratio_vs_model_call=round(hit / first.latency_s, 6) if first.latency_s else None,
            goal_ms=5.0,
            met=hit <= 0.005,
        )
        cached.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
