"""`gamellm tune --suite SUITE`: a tuner over every scenario of a suite, with intervals.

The scenarios are tuned with automatic feedback (`design.tuning.suite_run`); this module turns
the per-scenario records into the report — success rate with its Wilson interval, rounds to
success, solver failures, calls, tokens and wall time per scenario, and per LLM answer stage-1
accuracy, stage-2 consistency and stage 2 alone — and compares two finished suite runs paired
(`--compare DIR_A DIR_B`, McNemar's exact test on the scenarios both ran).
"""

from __future__ import annotations

import argparse
import statistics
from collections import Counter
from pathlib import Path
from typing import Any

from gamellm.cli._llm_args import client_from_args, llm_totals, report_llm
from gamellm.cli._output import emit_json, note
from gamellm.design.tuning.suite import load_suite
from gamellm.design.tuning.suite_formats import SuiteSummary
from gamellm.design.tuning.suite_run import (
    SuiteSettings,
    read_summary,
    run_suite,
    write_summary,
)
from gamellm.errors import InputError
from gamellm.harness.executors import SerialExecutor, ThreadExecutor
from gamellm.harness.power import mcnemar_difference
from gamellm.harness.statistics import mcnemar_exact, mean_interval, wilson_interval
from gamellm.llm import resolve_spec
from gamellm.runfolder import make_folder

REFERENCE_NOTE = (
    "reference row: stage 1 is the ground truth and stage 2 the template's own parameters, "
    "with {k} field(s) spoiled; not a model"
)


def _rate(successes: int, n: int) -> dict[str, Any]:
    low, high = wilson_interval(successes, n)
    return {
        "value": successes / n if n else None,
        "successes": successes,
        "n": n,
        "ci95": [round(low, 4), round(high, 4)],
    }


def _mean(values: list[float]) -> dict[str, Any]:
    if not values:
        return {"mean": None, "total": 0, "n": 0}
    ci = mean_interval(values)
    return {
        "mean": round(sum(values) / len(values), 4),
        "total": round(sum(values), 4),
        "n": len(values),
        # every quantity here is a count, seconds or a fraction: none falls below zero
        "ci95": None if ci is None else [round(max(ci[0], 0.0), 4), round(ci[1], 4)],
    }


def summarise(records: list[dict[str, Any]], header: dict[str, Any]) -> dict[str, Any]:
    """The report over the case records (the `--json` object and summary.json)."""
    n = len(records)
    won = [r for r in records if r["success"]]
    rounds = [int(r["rounds_to_success"]) for r in won]
    distribution = Counter(str(k) for k in rounds)
    answers = [a for r in records for a in r["answers"]]
    stage1 = [a["stage1"]["accuracy"] for a in answers if a["stage1"] is not None]
    stage2 = [a["stage2"] for a in answers if a["stage2"] is not None]
    contradicted = Counter(field.partition(".")[2] for s in stage2 for field in s["contradictions"])
    alone = [r["stage2_alone"] for r in records if r.get("stage2_alone") is not None]
    by_template: dict[str, list[bool]] = {}
    for r in records:
        by_template.setdefault(r["template"], []).append(bool(r["success"]))
    played = sum(int(r["rounds"]) for r in records)
    summary: dict[str, Any] = {
        **header,
        "scenarios": n,
        "success_rate": _rate(len(won), n),
        "rounds_to_success": {
            "median": statistics.median(rounds) if rounds else None,
            "distribution": {k: distribution[k] for k in sorted(distribution, key=int)},
            "not_met": n - len(won),
        },
        "stage1_accuracy": None
        if not stage1
        else {
            **_mean(stage1),
            "value": round(sum(stage1) / len(stage1), 4),
            "answers": len(stage1),
        },
        "stage2_consistency": None
        if not stage2
        else {
            **_rate(sum(1 for s in stage2 if s["consistent"]), len(stage2)),
            "answers": len(stage2),
            "contradictions": dict(sorted(contradicted.items())),
        },
        "stage2_alone_success": None
        if not alone
        else _rate(sum(1 for a in alone if a["success"]), len(alone)),
        "calls_per_scenario": _mean([float(r["calls"]) for r in records]),
        "tokens_per_scenario": _mean(
            [float(r["prompt_tokens"] + r["completion_tokens"]) for r in records]
        ),
        "wall_s_per_scenario": _mean([float(r["wall_s"]) for r in records]),
        "solver_failures": {
            "rounds": sum(int(r["solver_failures"]) for r in records),
            "of_rounds": played,
            "scenarios": sum(1 for r in records if r["solver_failures"]),
        },
        "by_template": {t: _rate(sum(wins), len(wins)) for t, wins in sorted(by_template.items())},
        "per_scenario": records,
    }
    return summary


def _header(args: argparse.Namespace, suite: Any, settings: SuiteSettings) -> dict[str, Any]:
    reference = settings.tuner == "graded"
    return {
        "suite": suite.label,
        "tuner": settings.tuner,
        "model": settings.model,
        "corrupt": settings.corrupt,
        "rounds": settings.played_rounds,
        "reference": reference,
        "note": REFERENCE_NOTE.format(k=settings.corrupt) if reference else None,
        "out": str(args.out_path),
    }


def _default_out(label: str, tuner: str) -> Path:
    import time

    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    return Path("runs") / f"tune-suite-{label.replace(':', '-')}-{tuner}-{stamp}"


def handle_suite(args: argparse.Namespace) -> int:
    """Run the suite as the flags say; exit 0 once every scenario was tuned (whatever the
    success rate), 2 on bad input."""
    if args.resume and args.out is None:
        raise InputError("--resume: needs --out DIR naming the suite run to continue")
    if args.feedback == "human":
        raise InputError("--suite: the scenarios are judged automatically (--feedback auto)")
    if args.goal is not None:
        raise InputError("--goal: each scenario of a suite has its own goal; leave --goal out")
    if args.corrupt is not None and args.tuner != "graded":
        raise InputError("--corrupt: only for --tuner graded")
    if args.tuner != "llm" and args.temperature != 0.0:
        raise InputError(f"--temperature: the {args.tuner} tuner does not sample")
    suite = load_suite(args.suite)
    args.out_path = Path(args.out) if args.out else _default_out(suite.label, args.tuner)
    client = None
    if args.tuner == "llm":
        make_folder(args.out_path, "--out")
        client = client_from_args(args, run_dir=args.out_path)
    settings = SuiteSettings(
        tuner=args.tuner,
        rounds=args.rounds,
        model=resolve_spec(args.model) if client is not None else None,
        seed=args.seed,
        temperature=args.temperature,
        corrupt=(args.corrupt or 0) if args.tuner == "graded" else None,
        stage2_alone=args.tuner == "llm" and not args.no_stage2_alone,
    )
    total = len(suite.cases)
    done = 0

    def progress(record: dict[str, Any]) -> None:
        nonlocal done
        done += 1
        state = (
            f"met in round {record['rounds_to_success']}"
            if record["success"]
            else f"{record['status']} after {record['rounds']} round(s)"
        )
        note(f"[{done}/{total}] {record['id']}: {state}")

    executor = ThreadExecutor(args.workers) if args.workers > 1 else SerialExecutor()
    records = run_suite(
        suite,
        args.out_path,
        settings,
        client=client,
        resume=args.resume,
        map_unordered=executor.map_unordered,
        on_case=progress,
    )
    summary = summarise(records, _header(args, suite, settings))
    if client is not None:
        summary["llm"] = llm_totals(client)
        report_llm(client)
    summary = SuiteSummary.model_validate(summary).model_dump(mode="json", exclude_unset=True)
    write_summary(args.out_path, summary)
    note(_line(summary))
    if args.json:
        emit_json(summary)
    return 0


def _pct(rate: dict[str, Any] | None) -> str:
    if not rate or rate.get("value") is None:
        return "n/a"
    low, high = rate["ci95"]
    return f"{100 * rate['value']:.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def _line(summary: dict[str, Any]) -> str:
    rate = summary["success_rate"]
    who = summary["tuner"] + (f" {summary['model']}" if summary.get("model") else "")
    if summary["reference"]:
        who += f" (reference row, k={summary['corrupt']})"
    text = (
        f"suite {summary['suite']}, {who}: {rate['successes']}/{rate['n']} met, "
        f"{_pct(rate)}; median rounds to success {summary['rounds_to_success']['median']}"
    )
    if summary["stage1_accuracy"] is not None:
        text += f"; stage-1 accuracy {summary['stage1_accuracy']['value']:.3f}"
    if summary["stage2_consistency"] is not None:
        text += f"; stage-2 consistency {_pct(summary['stage2_consistency'])}"
    if summary["stage2_alone_success"] is not None:
        text += f"; stage 2 alone {_pct(summary['stage2_alone_success'])}"
    return text + f"; summary in {summary['out']}/summary.json"


def compare(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    """Two suite runs paired on the scenarios both ran: each one's success rate, the
    discordant counts, McNemar's exact p-value, and the difference the pairing detects with
    80 % power at its discordant rate."""
    wins_a = {r["id"]: bool(r["success"]) for r in a["per_scenario"]}
    wins_b = {r["id"]: bool(r["success"]) for r in b["per_scenario"]}
    shared = [i for i in wins_a if i in wins_b]
    if not shared:
        raise InputError("--compare: the two runs share no scenario")
    only_a = sum(1 for i in shared if wins_a[i] and not wins_b[i])
    only_b = sum(1 for i in shared if wins_b[i] and not wins_a[i])
    n = len(shared)
    discordant = (only_a + only_b) / n
    detectable = mcnemar_difference(n, discordant) if discordant > 0 else None

    def row(s: dict[str, Any], wins: dict[str, bool]) -> dict[str, Any]:
        return {
            "suite": s.get("suite"),
            "tuner": s.get("tuner"),
            "model": s.get("model"),
            "corrupt": s.get("corrupt"),
            "reference": s.get("reference"),
            "out": s.get("out"),
            "success_rate": _rate(sum(wins[i] for i in shared), n),
        }

    return {
        "scenarios": n,
        "a": row(a, wins_a),
        "b": row(b, wins_b),
        "only_a": only_a,
        "only_b": only_b,
        "both": sum(1 for i in shared if wins_a[i] and wins_b[i]),
        "neither": sum(1 for i in shared if not wins_a[i] and not wins_b[i]),
        "mcnemar_p": mcnemar_exact(only_a, only_b),
        "discordant_rate": round(discordant, 4),
        "detectable_difference_80": None if detectable is None else round(detectable, 4),
        "unpaired": sorted(set(wins_a) ^ set(wins_b)),
    }


def handle_compare(args: argparse.Namespace) -> int:
    """`--compare DIR_A DIR_B`: the paired comparison of two finished suite runs."""
    first, second = (read_summary(path) for path in args.compare)
    result = compare(first, second)
    note(
        f"paired on {result['scenarios']} scenario(s): A {_pct(result['a']['success_rate'])}, "
        f"B {_pct(result['b']['success_rate'])}; only A {result['only_a']}, only B "
        f"{result['only_b']}; McNemar exact p = {result['mcnemar_p']:.4g}"
    )
    if args.json:
        emit_json(result)
    return 0


__all__ = ["compare", "handle_compare", "handle_suite", "summarise"]
