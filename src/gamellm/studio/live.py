"""One tuning run open in the studio: its session, its current job, and the view the page reads.

A job (design, edit, feedback) runs in its own thread, one at a time per run; request handlers
never touch the `TuningSession` while it works. They read the view the job last published (a
JSON copy of the rounds, made under the lock) plus the job's progress. Every change bumps
`version`, and `wait` returns as soon as the version passes the one the page has (long poll),
so the page hears of a finished round within a few milliseconds and never blocks.
"""

from __future__ import annotations

import asyncio
import json
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.design.tuning.session import TuningSession
from gamellm.games.trajectory.scenario import Scenario
from gamellm.runfolder import json_safe
from gamellm.studio.errors import StudioError
from gamellm.studio.progress import Progress, ProgressClient
from gamellm.studio.scenarios import UPLOAD_NAME, scene_view

log = logging.getLogger("gamellm.studio")
POLL_S = 0.02


@dataclass
class LiveRun:
    """A tuning run the studio holds open (see the module docstring)."""

    id: str
    path: str  # below --runs, POSIX
    folder: Path
    scenario: Scenario
    session: TuningSession
    client: ProgressClient | None
    settings: dict[str, Any]
    version: int = 0
    progress: Progress | None = None
    error: str | None = None
    lock: threading.RLock = field(default_factory=threading.RLock)
    _records: list[dict[str, Any]] = field(default_factory=list)
    _scene: dict[str, Any] = field(default_factory=dict)
    _yaml: str | None = None  # an uploaded scenario's text (None for a shipped one)

    def __post_init__(self) -> None:
        self._scene = scene_view(self.scenario)
        copy = self.folder / UPLOAD_NAME
        if copy.is_file():
            self._yaml = copy.read_text(encoding="utf-8")
        self.publish()

    # --- jobs ----------------------------------------------------------------------------

    @property
    def busy(self) -> bool:
        return self.progress is not None

    def start(self, job: str, stage: str, work: Callable[[Progress], None]) -> None:
        """Run `work` in a thread as this run's one job (409 if another is running)."""
        with self.lock:
            if self.progress is not None:
                raise StudioError(409, f"busy: {self.progress.stage}; wait for it to finish")
            progress = Progress(job, stage, self.bump)
            self.progress, self.error = progress, None
            if self.client is not None:
                self.client.progress = progress
            self.version += 1
        thread = threading.Thread(
            target=self._run, args=(work, progress), name=f"studio-{job}", daemon=True
        )
        thread.start()

    def _run(self, work: Callable[[Progress], None], progress: Progress) -> None:
        try:
            work(progress)
        except Exception as exc:  # shown on the page as a message, never a blank page
            log.exception("studio: %s failed", progress.job)
            text = " ".join(str(exc).split()) or type(exc).__name__
            with self.lock:
                self.error = f"{progress.stage}: {text}"
        finally:
            with self.lock:
                self.progress = None
                if self.client is not None:
                    self.client.progress = None
            self.publish()

    # --- the view ------------------------------------------------------------------------

    def bump(self) -> None:
        with self.lock:
            self.version += 1

    def publish(self) -> None:
        """Copy the session's rounds for readers (called by the job's thread between steps)."""
        records = json.loads(json.dumps(json_safe([r.as_dict() for r in self.session.records])))
        with self.lock:
            self._records = records
            self.version += 1

    def view(self) -> dict[str, Any]:
        """What the tuning page shows: scenario, settings, rounds, state, progress."""
        with self.lock:
            session = self.session
            result = session.result
            pending = session.pending
            can_design = not self.busy and (
                session.can_propose
                or (result is not None and result.status in ("failed", "exhausted"))
            )
            return {
                "id": self.id,
                "path": self.path,
                "scenario": self._scene,
                "scenario_yaml": self._yaml,
                "goal": session.goal,
                **self.settings,
                "rounds": session.rounds,
                "status": result.status if result is not None else "running",
                "message": result.message if result is not None else "",
                "success": result.success if result is not None else None,
                "records": self._records,
                "pending": pending.round if pending is not None and not self.busy else None,
                "can_design": can_design,
                "can_feedback": pending is not None and not self.busy and result is None,
                "busy": self.progress.view() if self.progress is not None else None,
                "error": self.error,
                "version": self.version,
            }

    async def wait(self, since: int, timeout_s: float) -> dict[str, Any]:
        """The view once `version` passes `since`, or after `timeout_s` (long poll)."""
        deadline = time.monotonic() + max(0.0, timeout_s)
        while self.version <= since and time.monotonic() < deadline:
            await asyncio.sleep(POLL_S)
        return self.view()
