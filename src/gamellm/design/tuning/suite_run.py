"""A tuning suite run: every scenario of a suite tuned with automatic feedback, resumable.

Layout of the run folder (OUT)::

    OUT/run.json                  the suite run: suite, tuner, model, rounds ... and status
    OUT/scenarios/ID/             one ordinary tuning run per scenario (`rundir`), no plots
    OUT/stage2-alone/ID/          the LLM tuner's stage 2 handed the ground truth (--tuner llm)
    OUT/summary.json              the report (`gamellm tune --suite ... --json` prints it)
    OUT/transcript.jsonl          every model call

A resume (`resume=True`) reopens run.json (same suite, tuner and settings; the round cap may
grow) and every scenario's folder: a finished scenario is read back without a model call, an
interrupted one goes on from its last round. `run_suite` returns one record per scenario
(`case_record`); the statistics over them are the command's (`gamellm.cli.tune_suite`).
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Callable, Iterable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

from pydantic import ConfigDict, Field

from gamellm.design.tuning.baseline import BaselineTuner
from gamellm.design.tuning.graded import (
    GradedTuner,
    stage1_accuracy,
    stage2_consistency,
    truth_slots,
)
from gamellm.design.tuning.llm_tuner import GivenDescriptionTuner, LLMTuner
from gamellm.design.tuning.loop import tune
from gamellm.design.tuning.result import TuneResult
from gamellm.design.tuning.session import game_digest
from gamellm.design.tuning.suite import Case, Suite
from gamellm.errors import InputError
from gamellm.llm import Usage
from gamellm.runfolder import INTERRUPTED, RunFolder, RunRecord, write_json
from gamellm.typed import Record

SUITE_KIND = "tuning-suite"
CASES_DIR, ALONE_DIR, SUMMARY_FILE = "scenarios", "stage2-alone", "summary.json"
TUNERS = ("llm", "baseline", "graded")


class SuiteArguments(Record):
    """What decides a suite run's results; a resume must repeat them (rounds may grow)."""

    suite: str
    """The suite and part (drive-suite:heldout, or a file's path)."""
    suite_digest: str = Field(pattern="^[0-9a-f]{16}$")
    """A digest of the suite's scenarios, ground truth and parameters."""
    tuner: Literal["llm", "baseline", "graded"]
    """Which tuner proposed the parameters (graded: the reference row)."""
    rounds: int = Field(ge=1)
    """The round cap of every scenario (the graded tuner plays one)."""
    model: str | None
    """The resolved model spec (null: no model)."""
    seed: int | None
    """The sampling seed (the baseline's and the graded tuner's draw too)."""
    temperature: float
    """The sampling temperature."""
    corrupt: int | None
    """The graded tuner's number of spoiled fields (null: another tuner)."""
    stage2_alone: bool
    """Whether stage 2 was also run handed the ground truth (stage2-alone/)."""


class TuningSuiteRun(RunRecord[SuiteArguments]):
    """run.json of gamellm tune --suite."""

    model_config = ConfigDict(extra="forbid")

    kind: Literal["tuning-suite"]
    """Which command's run this is."""
    arguments: SuiteArguments
    """What decides the results: the suite, the tuner and its settings."""
    scenarios: int = Field(ge=1)
    """How many scenarios the run tunes."""


MapFn = Callable[[Callable[[Any], Any], Iterable[Any]], Iterator[tuple[Any, Any]]]


@dataclass(frozen=True)
class SuiteSettings:
    """What decides a suite run's results (its fingerprint, with the suite)."""

    tuner: str
    rounds: int
    model: str | None = None
    seed: int | None = None
    temperature: float = 0.0
    corrupt: int | None = None
    stage2_alone: bool = False

    @property
    def played_rounds(self) -> int:
        """The graded tuner's answer ignores feedback: it plays one round."""
        return 1 if self.tuner == "graded" else self.rounds


def suite_digest(suite: Suite) -> str:
    """A short digest of the scenarios, their ground truth and parameters: a resume under an
    edited suite is refused."""
    items = [
        [c.id, game_digest(c.scenario), c.goal, c.scenario.raw.get("expect"), c.truth, c.params]
        for c in suite.cases
    ]
    return hashlib.sha256(json.dumps(items, sort_keys=True).encode()).hexdigest()[:16]


def _serial(fn: Callable[[Any], Any], items: Iterable[Any]) -> Iterator[tuple[Any, Any]]:
    for item in items:
        yield item, fn(item)


def run_suite(
    suite: Suite,
    out: str | Path,
    settings: SuiteSettings,
    *,
    client: Any = None,
    resume: bool = False,
    map_unordered: MapFn | None = None,
    on_case: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Tune every scenario of `suite` into `out` (see the module); the case records in the
    suite's order. `map_unordered(fn, items)` runs the scenarios (default: one after another;
    the command passes a thread pool for --workers). `client` is the LLM client (--tuner llm)."""
    if settings.tuner not in TUNERS:
        raise InputError(f"--tuner: unknown tuner {settings.tuner!r} ({', '.join(TUNERS)})")
    if settings.tuner == "llm" and client is None:
        raise InputError("--tuner llm: needs a model client")
    folder = RunFolder(out)
    fingerprint = {
        "suite": suite.label,
        "suite_digest": suite_digest(suite),
        **asdict(settings),
    }
    stored = folder.open(
        SUITE_KIND,
        fingerprint,
        resume,
        also=(CASES_DIR,),
        extra={"scenarios": len(suite.cases)},
        grows=("rounds",),
    )
    if stored is not None:
        folder.parse_run(TuningSuiteRun)
    folder.update(status="running", message="")

    def one(case: Case) -> dict[str, Any]:
        return run_case(case, Path(out), settings, client)

    records: dict[str, dict[str, Any]] = {}
    try:
        for case, record in (map_unordered or _serial)(one, suite.cases):
            records[case.id] = record
            if on_case is not None:
                on_case(record)
    except BaseException as exc:
        what = str(exc) if not isinstance(exc, KeyboardInterrupt) else "interrupted (Ctrl-C)"
        folder.update(
            status=INTERRUPTED,
            message=f"{what or type(exc).__name__}; {len(records)} of {len(suite.cases)} "
            "scenario(s) finished; --resume continues",
        )
        raise
    ordered = [records[c.id] for c in suite.cases]
    folder.update(status="done", message=f"{len(ordered)} scenario(s) tuned")
    return ordered


def write_summary(out: str | Path, summary: dict[str, Any]) -> Path:
    path = Path(out) / SUMMARY_FILE
    write_json(path, summary)
    return path


def read_summary(out: str | Path, flag: str = "--compare") -> dict[str, Any]:
    """A finished suite run's summary.json (InputError when there is none)."""
    path = Path(out) / SUMMARY_FILE
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError:
        raise InputError(f"{flag}: {out} holds no finished suite run ({SUMMARY_FILE})") from None
    except ValueError as exc:
        raise InputError(f"{flag}: {path} is not valid JSON ({exc})") from None
    if not isinstance(data, dict) or not isinstance(data.get("per_scenario"), list):
        raise InputError(f"{flag}: {path} is not a suite summary")
    return data


def _tuner(case: Case, settings: SuiteSettings, client: Any) -> Any:
    if settings.tuner == "llm":
        return LLMTuner(
            client, case.scenario, case.goal, temperature=settings.temperature, seed=settings.seed
        )
    if settings.tuner == "baseline":
        return BaselineTuner(case.scenario, seed=0 if settings.seed is None else settings.seed)
    seed = f"{case.id}:{settings.corrupt}:{settings.seed or 0}"
    return GradedTuner(case.scenario, case.truth, case.params, settings.corrupt or 0, seed)


def run_case(case: Case, out: Path, settings: SuiteSettings, client: Any = None) -> dict[str, Any]:
    """Tune one scenario (and, with `stage2_alone`, its stage 2 alone); its record."""
    run_settings: dict[str, Any] = {
        "model": settings.model,
        "seed": settings.seed,
        "temperature": settings.temperature if settings.tuner == "llm" else None,
    }
    if settings.tuner == "graded":
        run_settings["corrupt"] = settings.corrupt or 0

    def play(tuner: Any, folder: str) -> TuneResult:
        return tune(
            case.scenario,
            tuner,
            out / folder / case.id,
            goal=case.goal,
            rounds=settings.played_rounds,
            resume=True,
            settings=run_settings,
            plots=False,
        )

    result = play(_tuner(case, settings, client), CASES_DIR)
    alone = None
    if settings.stage2_alone and settings.tuner == "llm":
        slots = truth_slots(case.scenario, case.truth, case.params)
        tuner = GivenDescriptionTuner(
            client,
            case.scenario,
            case.goal,
            slots,
            temperature=settings.temperature,
            seed=settings.seed,
        )
        alone = play(tuner, ALONE_DIR)
    return case_record(case, result, alone)


def _met_round(result: TuneResult) -> int | None:
    return next((r.round for r in result.records if r.expectation_met), None)


def case_record(case: Case, result: TuneResult, alone: TuneResult | None = None) -> dict[str, Any]:
    """One scenario's outcome: success and rounds, solver failures, model calls and tokens,
    wall time, and for each answer with a description its stage-1 accuracy and stage-2
    consistency."""
    records = result.records
    answers = []
    for r in records:
        if r.description_slots is None:
            continue
        proposed = r.edit["proposed"] if r.edit else r.params
        answers.append(
            {
                "round": r.round,
                "stage1": stage1_accuracy(r.description_slots, case.truth),
                "stage2": stage2_consistency(r.description_slots, proposed),
            }
        )
    return {
        "id": case.id,
        "template": case.template,
        "part": case.part,
        "players": len(case.scenario.players),
        "lanes": len(case.scenario.road.lanes),
        **_run_outcome(result),
        "message": result.message,
        "solver_failures": sum(1 for r in records if not r.solve.get("success")),
        "wall_s": round(sum(float(r.timing.get("round_s", 0.0)) for r in records), 4),
        "answers": answers,
        "stage2_alone": None if alone is None else _run_outcome(alone),
    }


def _run_outcome(result: TuneResult) -> dict[str, Any]:
    """How one tuning run ended and what its model calls cost (the `RunOutcome` fields)."""
    usage = Usage.total(r.llm for r in result.records)
    return {
        "success": bool(result.success),
        "status": result.status,
        "rounds": result.rounds,
        "rounds_to_success": _met_round(result) if result.success else None,
        "calls": usage.calls,
        "prompt_tokens": usage.prompt_tokens,
        "completion_tokens": usage.completion_tokens,
    }


__all__ = [
    "SUITE_KIND",
    "TUNERS",
    "SuiteArguments",
    "SuiteSettings",
    "TuningSuiteRun",
    "case_record",
    "read_summary",
    "run_case",
    "run_suite",
    "suite_digest",
    "write_summary",
]
