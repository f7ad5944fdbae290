"""What in a run folder does not fit its published format, so that the inspector says so.

The inspector reads run folders tolerantly (a hostile or half-written folder must still open
safely), and that tolerance must not pass a malformed record off as data. Every file it shows
is therefore also checked against the model it is published under (`gamellm schema`): run.json
by its kind, summary.json, each line of episodes.jsonl and decisions.jsonl, each round of
history.json. Each problem is one line naming the file (and line or round) and the first thing
wrong; the page lists them above the run. A torn last line of a run still being written is
not a problem (the writer has not finished it).
"""

from __future__ import annotations

import json
from typing import Any

from pydantic import BaseModel, ValidationError

from gamellm.design.tuning.rundir import HISTORY_FILE, RoundRecord, TuningRun
from gamellm.design.tuning.suite_formats import SuiteSummary
from gamellm.design.tuning.suite_run import TuningSuiteRun
from gamellm.harness.probe import ProbeRun, ProbeSummary
from gamellm.harness.records import EpisodeRecord
from gamellm.harness.store import (
    DECISIONS_FILE,
    EPISODES_FILE,
    SUMMARY_FILE,
    DecisionRecord,
    EpisodesRun,
    RunSummary,
)
from gamellm.runfolder import RUN_FILE
from gamellm.studio.files import RunsTree
from gamellm.typed import explain

#: at most this many problems are listed per run (and how many more there are)
MAX_PROBLEMS = 5
RUN_MODELS: dict[str, type[BaseModel]] = {
    "episodes": EpisodesRun,
    "tuning": TuningRun,
    "tuning-suite": TuningSuiteRun,
    "probe": ProbeRun,
}
SUMMARY_MODELS: dict[str, type[BaseModel]] = {
    "episodes": RunSummary,
    "probe": ProbeSummary,
    "tuning-suite": SuiteSummary,
}
LINE_MODELS: dict[str, type[BaseModel]] = {
    EPISODES_FILE: EpisodeRecord,
    DECISIONS_FILE: DecisionRecord,
}


def _problem(model: type[BaseModel], data: Any, where: str) -> str | None:
    try:
        model.model_validate(data)
    except ValidationError as exc:
        return explain(exc, model, data, where)
    return None


def _read(tree: RunsTree, name: str) -> str | None:
    try:
        return tree.read_text(name)
    except OSError:
        return None


def _json_file(tree: RunsTree, run: str, file: str) -> tuple[bool, Any]:
    """(present, content); content is a `ValueError` for a file that is not JSON."""
    text = _read(tree, f"{run}/{file}")
    if text is None:
        return False, None
    try:
        return True, json.loads(text)
    except ValueError as exc:
        return True, exc


def _line_problems(tree: RunsTree, run: str, file: str, model: type[BaseModel]) -> list[str]:
    text = _read(tree, f"{run}/{file}")
    if text is None:
        return []
    lines = text.splitlines()
    found = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except ValueError:
            torn = number == len(lines) and not text.endswith("\n")
            if not torn:
                found.append(f"{file} line {number}: not a JSON record")
            continue
        problem = _problem(model, record, f"{file} line {number}")
        if problem is not None:
            found.append(problem)
    return found


def folder_problems(tree: RunsTree, run: str) -> list[str]:
    """Every way run folder `run`'s files break their formats, one line each (at most
    MAX_PROBLEMS, then a count of the rest); [] for a folder that fits."""
    found: list[str] = []
    present, stored = _json_file(tree, run, RUN_FILE)
    kind = stored.get("kind") if isinstance(stored, dict) else None
    run_model = RUN_MODELS.get(kind) if isinstance(kind, str) else None
    if isinstance(stored, ValueError):
        found.append(f"{RUN_FILE}: not JSON ({stored})")
    elif present and run_model is None:
        found.append(f"{RUN_FILE}: kind {kind!r} is no kind of run gamellm writes")
    elif present and run_model is not None:
        problem = _problem(run_model, stored, RUN_FILE)
        found += [problem] if problem else []
    summary_model = SUMMARY_MODELS.get(str(kind))
    present, summary = _json_file(tree, run, SUMMARY_FILE)
    if present and summary_model is not None:
        if isinstance(summary, ValueError):
            found.append(f"{SUMMARY_FILE}: not JSON ({summary})")
        else:
            problem = _problem(summary_model, summary, SUMMARY_FILE)
            found += [problem] if problem else []
    for file, model in LINE_MODELS.items():
        found += _line_problems(tree, run, file, model)
    present, history = _json_file(tree, run, HISTORY_FILE)
    if present and kind == "tuning":
        if not isinstance(history, list):
            found.append(f"{HISTORY_FILE}: not a JSON list of rounds")
        else:
            for number, record in enumerate(history, start=1):
                problem = _problem(RoundRecord, record, f"{HISTORY_FILE} round {number}")
                found += [problem] if problem else []
    if len(found) > MAX_PROBLEMS:
        rest = len(found) - MAX_PROBLEMS
        found = [*found[:MAX_PROBLEMS], f"and {rest} more problem{'s' if rest > 1 else ''}"]
    return found
