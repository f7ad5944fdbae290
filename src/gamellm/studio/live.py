"""One tuning run open in the studio: its session, its current job, and the view the page reads.

A job (design, edit, feedback) runs in its own thread, one at a time per run; request handlers
never touch the `TuningSession` while it works. They read the view the job last published (a
JSON copy of the rounds and the last round's trajectories, made under the lock) plus the job's
progress. Every change bumps `version` and wakes the long polls waiting in `wait`, so the page
hears of a finished round at once and never blocks. A job that has just published a round
waits briefly (`await_delivery`) until a page has received it before drawing the PNGs, because
matplotlib holds the interpreter while it draws and would delay the answer.
"""

from __future__ import annotations

import asyncio
import contextlib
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
from gamellm.studio.files import RunsTree
from gamellm.studio.progress import Progress, ProgressClient
from gamellm.studio.runs import round_motion
from gamellm.studio.scenarios import scene_view

log = logging.getLogger("gamellm.studio")
DELIVERY_WAIT_S = 0.3  # at most this long a job waits for a page to take a new round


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
    tree: RunsTree  # the runs folder, which the round files are read from
    yaml_text: str | None = None  # an uploaded scenario's text (None for a shipped one)
    version: int = 0
    progress: Progress | None = None
    error: str | None = None
    lock: threading.RLock = field(default_factory=threading.RLock)
    _records: list[dict[str, Any]] = field(default_factory=list)
    _motion: dict[str, Any] | None = None  # the last round's trajectories
    _scene: dict[str, Any] = field(default_factory=dict)
    _waiters: set[tuple[asyncio.AbstractEventLoop, asyncio.Event]] = field(default_factory=set)
    _published: int = 0  # the version that carried the last round
    _delivered: threading.Event = field(default_factory=threading.Event)

    def __post_init__(self) -> None:
        self._scene = scene_view(self.scenario)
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
        self.bump()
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

    def await_delivery(self) -> None:
        """Wait (briefly) until a page has received the round published last."""
        self._delivered.wait(DELIVERY_WAIT_S)

    # --- the view ------------------------------------------------------------------------

    def bump(self) -> None:
        """Something changed: a new version, and every long poll wakes up."""
        with self.lock:
            self.version += 1
            waiters = list(self._waiters)
        for loop, event in waiters:
            with contextlib.suppress(RuntimeError):  # that request's loop has closed
                loop.call_soon_threadsafe(event.set)

    def publish(self) -> None:
        """Copy the session's rounds for readers (called by the job's thread between steps)."""
        session_records = self.session.records
        records = json.loads(json.dumps(json_safe([r.as_dict() for r in session_records])))
        last = records[-1] if records else None
        motion = self._motion
        if last is not None and (motion is None or motion.get("key") != _key(last)):
            motion = self.motion_of(last["round"])
            if motion is not None:
                motion["key"] = _key(last)
        with self.lock:
            if records != self._records:
                self._delivered.clear()
                self._published = self.version + 1  # the version `bump` is about to make
            self._records, self._motion = records, motion if last is not None else None
        self.bump()

    def motion_of(self, number: int) -> dict[str, Any] | None:
        """Round `number`'s trajectories, read from its folder (None if it has none)."""
        return round_motion(self.tree, self.path, number)

    def view(self, known: int | None = None) -> dict[str, Any]:
        """What the tuning page shows: scenario, settings, rounds, state, progress. A reader
        that already has the rounds of `records_version` (`known`) gets them as null."""
        with self.lock:
            same = known is not None and known == self._published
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
                "scenario": None if same else self._scene,
                "scenario_yaml": self.yaml_text,
                "goal": session.goal,
                **self.settings,
                "rounds": session.rounds,
                "status": result.status if result is not None else "running",
                "message": result.message if result is not None else "",
                "success": result.success if result is not None else None,
                "records": None if same else self._records,
                "motion": None if same else self._motion,
                "records_version": self._published,
                "pending": pending.round if pending is not None and not self.busy else None,
                "can_design": can_design,
                "can_feedback": pending is not None and not self.busy and result is None,
                "busy": self.progress.view() if self.progress is not None else None,
                "error": self.error,
                "version": self.version,
            }

    async def wait(self, since: int, timeout_s: float, known: int | None = None) -> dict[str, Any]:
        """The view once `version` passes `since`, or after `timeout_s` (long poll)."""
        loop = asyncio.get_running_loop()
        event = asyncio.Event()
        entry = (loop, event)
        deadline = time.monotonic() + max(0.0, timeout_s)
        with self.lock:
            self._waiters.add(entry)
        try:
            while True:
                event.clear()  # before the check: a bump after it sets the event again
                remaining = deadline - time.monotonic()
                if self.version > since or remaining <= 0:
                    break
                try:
                    await asyncio.wait_for(event.wait(), remaining)
                except TimeoutError:
                    break
        finally:
            with self.lock:
                self._waiters.discard(entry)
        view = self.view(known)
        if view["version"] >= self._published:
            self._delivered.set()
        return view


def _key(record: dict[str, Any]) -> str:
    """What tells one played round from another (an edit replays the same round number)."""
    return json.dumps([record["round"], record["params"], record["solve"].get("solve_ms")])
