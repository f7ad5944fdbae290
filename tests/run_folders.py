"""Every run folder a test writes, checked against the published schemas (`gamellm schema`).

`problems(root)` finds each run folder under `root` (a folder with a run.json) and validates its
files with the schema each is published under: run.json ("run"), every line of episodes.jsonl
("episode-record") and decisions.jsonl ("decision-record"), summary.json ("summary"; a probe's
"probe-summary", and its answers.jsonl "probe-answer"; a tuning suite's "suite-summary"), every
round of history.json ("tuning-round") and each round's params.json ("params"). A line torn by a
kill is not a record (the readers drop it) and is skipped. conftest runs it after every test
over the folders the test wrote, and once at the end over the folders module and session
fixtures wrote.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from jsonschema import Draft202012Validator

from gamellm.runfolder import RUN_FILE
from gamellm.schemas import schema

#: files of a run folder that hold one record, and the format each is published as
RECORD_FILES = {RUN_FILE: "run", "summary.json": "summary"}
#: files that hold one record per line
LINE_FILES = {"episodes.jsonl": "episode-record", "decisions.jsonl": "decision-record"}
#: where a kind of run (run.json's `kind`) publishes a file under another format
BY_KIND = {
    "probe": {"summary.json": "probe-summary", "answers.jsonl": "probe-answer"},
    "tuning-suite": {"summary.json": "suite-summary"},
}
#: files that hold a list of records
LIST_FILES = {"history.json": "tuning-round"}
#: files of each round's folder of a tuning run
ROUND_FILES = {"params.json": "params"}


@functools.cache
def validator(name: str) -> Draft202012Validator:
    return Draft202012Validator(schema(name))


def run_folders(root: Path) -> Iterator[Path]:
    """Every folder under `root` (itself included) that holds a run.json."""
    if not root.is_dir():
        return
    for path in sorted(root.rglob(RUN_FILE)):
        if path.is_file():
            yield path.parent


def _errors(name: str, data: Any, where: str) -> list[str]:
    return [
        f"{where}: {'/'.join(map(str, e.absolute_path)) or '(top)'}: {e.message[:300]}"
        for e in validator(name).iter_errors(data)
    ]


def _json(path: Path) -> tuple[bool, Any]:
    try:
        return True, json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False, None


def folder_problems(folder: Path) -> list[str]:
    """What in run folder `folder` does not fit its published schema."""
    found: list[str] = []
    ok, run = _json(folder / RUN_FILE)
    own = BY_KIND.get(run.get("kind"), {}) if ok and isinstance(run, dict) else {}
    records = {**RECORD_FILES, **{f: n for f, n in own.items() if f in RECORD_FILES}}
    lines = {**LINE_FILES, **{f: n for f, n in own.items() if f.endswith(".jsonl")}}
    for file, name in records.items():
        path = folder / file
        if path.is_file():
            ok, data = _json(path)
            found += _errors(name, data, str(path)) if ok else [f"{path}: not JSON"]
    for file, name in lines.items():
        path = folder / file
        if not path.is_file():
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            try:
                data = json.loads(line)
            except ValueError:
                continue  # a line torn by a kill: the readers drop it
            found += _errors(name, data, f"{path}:{number}")
    for file, name in LIST_FILES.items():
        path = folder / file
        if path.is_file():
            ok, data = _json(path)
            if not ok or not isinstance(data, list):
                found.append(f"{path}: not a JSON list")
                continue
            for index, item in enumerate(data):
                found += _errors(name, item, f"{path}[{index}]")
    for round_dir in sorted(folder.glob("round_*")):
        for file, name in ROUND_FILES.items():
            path = round_dir / file
            if path.is_file():
                ok, data = _json(path)
                found += _errors(name, data, str(path)) if ok else [f"{path}: not JSON"]
    return found


def problems(root: Path) -> list[str]:
    """What in every run folder under `root` does not fit the published schemas."""
    return [problem for folder in run_folders(root) for problem in folder_problems(folder)]
