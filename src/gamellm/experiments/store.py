"""A run folder: run.json (the arguments), episodes.jsonl (one line per finished episode, appended
at once), summary.json; resuming continues without duplicates and refuses changed arguments.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from gamellm.errors import InputError

RUN_FILE = "run.json"
EPISODES_FILE = "episodes.jsonl"
SUMMARY_FILE = "summary.json"
TRANSCRIPT_FILE = "transcript.jsonl"


def _describe_difference(old: Mapping[str, Any], new: Mapping[str, Any]) -> str:
    keys = sorted(set(old) | set(new))
    diffs = [
        f"{k}: was {old.get(k)!r}, now {new.get(k)!r}" for k in keys if old.get(k) != new.get(k)
    ]
    return "; ".join(diffs)


class RunStore:
    """Owns one output folder. `open()` validates it for a fresh start or a resume."""

    def __init__(self, out_dir: str | Path) -> None:
        self.dir = Path(out_dir)
        self.episodes_path = self.dir / EPISODES_FILE
        self.run_path = self.dir / RUN_FILE

    def open(self, arguments: Mapping[str, Any], resume: bool) -> list[dict[str, Any]]:
        """Prepare the folder; returns the episode records already there (resume) or [].

        Without `resume` an existing run is refused; with it, a folder holding no run starts one
        (so a command with --resume can simply be repeated).
        """
        arguments = json.loads(json.dumps(arguments))  # normalise tuples etc.
        exists = self.run_path.exists() or self.episodes_path.exists()
        if not resume or not exists:  # --resume on an empty folder simply starts the run
            if exists:
                raise InputError(
                    f"--out {self.dir}: already holds a run; pass --resume to continue it or "
                    "choose another folder"
                )
            self.dir.mkdir(parents=True, exist_ok=True)
            self.run_path.write_text(json.dumps(arguments, indent=2) + "\n", encoding="utf-8")
            return []
        if not self.run_path.exists():
            raise InputError(
                f"--resume: {self.dir} holds episodes but no {RUN_FILE}; it was not written by "
                "this harness (choose another --out)"
            )
        try:
            previous = json.loads(self.run_path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise InputError(f"--resume: {self.run_path} is not valid JSON ({exc})") from None
        if previous != arguments:
            raise InputError(
                f"--resume: {self.dir} was started with different arguments "
                f"({_describe_difference(previous, arguments)}); repeat the original arguments "
                "or choose another --out"
            )
        return self._load_episodes()

    def _load_episodes(self) -> list[dict[str, Any]]:
        """Complete, unique records; a line cut short by a kill is dropped (file repaired)."""
        if not self.episodes_path.exists():
            return []
        good_lines: list[str] = []
        records: list[dict[str, Any]] = []
        seen: set[tuple[str, int]] = set()
        repaired = False
        for line in self.episodes_path.read_text(encoding="utf-8").splitlines():
            try:
                record = json.loads(line)
                key = (str(record["planner"]), int(record["episode"]))
            except (json.JSONDecodeError, KeyError, TypeError, ValueError):
                repaired = True
                continue
            if key in seen:
                repaired = True
                continue
            seen.add(key)
            good_lines.append(line)
            records.append(record)
        if repaired:
            tmp = self.episodes_path.with_suffix(".jsonl.tmp")
            tmp.write_text("".join(x + "\n" for x in good_lines), encoding="utf-8")
            os.replace(tmp, self.episodes_path)
        return records

    def append(self, record: Mapping[str, Any]) -> None:
        """Write one finished episode at once (flushed, so a kill loses nothing written)."""
        with self.episodes_path.open("a", encoding="utf-8") as fh:
            fh.write(json.dumps(record, separators=(",", ":")) + "\n")
            fh.flush()
            os.fsync(fh.fileno())

    def write_summary(self, summary: Any) -> None:
        path = self.dir / SUMMARY_FILE
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
        os.replace(tmp, path)
