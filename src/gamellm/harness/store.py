"""The run folder of an episodes run, the same for every task::

    OUT/run.json         what the run is (task, planners, episodes, seed, model, options) + status
    OUT/episodes.jsonl   one `EpisodeRecord` per finished episode, appended at once
    OUT/summary.json     the arguments, every planner's `Summary` (and the reference planner's)
    OUT/decisions.jsonl  every decision of the LLM planners: scene, options as shown, the
                         designed table, the choice, the raw answers and what they cost
    OUT/transcript.jsonl every model call (written by the LLM layer)
    OUT/plots/           per-episode and per-run figures, when asked for

Start and resume follow `gamellm.runfolder.RunFolder`: a resume continues without duplicates
(a line torn by a kill is dropped), extends the run when it asks for more episodes, and refuses
a run started with other arguments. A run that ends by Ctrl-C or a signal says so (`interrupted`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from gamellm.harness.records import EpisodeRecord
from gamellm.runfolder import RunFolder, append_jsonl, read_jsonl, write_json

RUN_KIND = "episodes"
EPISODES_FILE = "episodes.jsonl"
SUMMARY_FILE = "summary.json"
DECISIONS_FILE = "decisions.jsonl"
PLOTS_DIR = "plots"


class RunStore(RunFolder):
    """Owns one output folder of episodes."""

    @property
    def episodes_path(self) -> Path:
        return self.root / EPISODES_FILE

    @property
    def plots_dir(self) -> Path:
        return self.root / PLOTS_DIR

    def start(
        self, arguments: Mapping[str, Any], resume: bool, grows: Sequence[str] = ("episodes",)
    ) -> list[EpisodeRecord]:
        """Prepare the folder; the episode records already there (resume) or []. A resume may
        raise the numbers `grows` names (the episode count): the run goes on to the new count."""
        stored = self.open(RUN_KIND, arguments, resume, also=(EPISODES_FILE,), grows=grows)
        if stored is None:
            return []
        if stored.get("status") != "running":  # e.g. "stopped" by a server that was down
            self.update(status="running", message="")
        records = self.records()
        self._drop_unfinished_decisions({r.key for r in records})
        return records

    def _drop_unfinished_decisions(self, finished: set[tuple[str, int]]) -> None:
        """Keep the decisions of finished episodes only: an episode cut short runs again and
        writes its decisions again."""
        path = self.root / DECISIONS_FILE
        if not path.exists():
            return
        lines = read_jsonl(path)
        kept = [d for d in lines if (str(d.get("planner")), int(d.get("episode", -1))) in finished]
        if len(kept) != len(lines):
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text("".join(json.dumps(d) + "\n" for d in kept), encoding="utf-8")
            os.replace(tmp, path)

    def records(self) -> list[EpisodeRecord]:
        """Every whole, unique record in the folder (the file is repaired if needed)."""
        lines = read_jsonl(self.episodes_path, key=lambda r: (str(r["planner"]), int(r["episode"])))
        out = []
        for line in lines:
            try:
                out.append(EpisodeRecord.from_json(line))
            except (KeyError, TypeError, ValueError):
                continue
        return out

    def append(self, record: EpisodeRecord) -> None:
        """Write one finished episode at once (flushed, so a kill loses nothing written): its
        decisions first, then its record (which marks the episode finished)."""
        for decision in record.decision_log:
            append_jsonl(
                self.root / DECISIONS_FILE,
                {
                    "planner": record.planner,
                    "episode": record.episode,
                    "seed": record.seed,
                    **decision,
                },
            )
        append_jsonl(self.episodes_path, record.to_json())

    def write_summary(self, summary: Mapping[str, Any]) -> None:
        write_json(self.root / SUMMARY_FILE, summary)
