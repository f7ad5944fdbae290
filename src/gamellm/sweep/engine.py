"""Where a sweep's cells run: the protocol every engine follows, and the local engine.

The local engine is the harness's own: cells one after another, each cell's episodes in worker
processes (planners without a model) or in threads sharing one model client (LLM planners),
`--workers N` of them; tuning runs in this process. Each model has one `LocalLimiter`, shared
by every client of that model, so its limits hold over the whole sweep. The Ray engine
(`gamellm.sweep.ray_engine`) follows the same protocol across a cluster.
"""

from __future__ import annotations

import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Protocol

from gamellm.harness.executors import ExecutorFactory
from gamellm.llm import make_client
from gamellm.llm.limits import LocalLimiter
from gamellm.runfolder import TRANSCRIPT_FILE
from gamellm.sweep.cells import Cell
from gamellm.sweep.spec import ModelEntry
from gamellm.sweep.tuning import run_tuning


class SweepStopped(Exception):
    """The sweep is being stopped (Ctrl-C, SIGTERM): a cell stops waiting and stays unfinished."""


class Engine(Protocol):
    """What the sweep asks of an engine (see the module docstring)."""

    name: str
    workers: int
    #: how many cells may run at once
    cell_concurrency: int
    #: set when the sweep is being stopped by Ctrl-C or SIGTERM; engines then stop waiting
    stop: threading.Event

    def start(self, models: Mapping[str, ModelEntry], spent: Mapping[str, int]) -> None:
        """Get ready (start or join a runtime, one limiter per model)."""
        ...

    def info(self) -> dict[str, Any]:
        """What sweep.json and `--json` say about the engine."""
        ...

    def episode_client(self, model: ModelEntry, cell_dir: Path) -> Any:
        """The model client the LLM planners of one cell use."""
        ...

    def executor_factory(self, cell: Cell, cell_dir: Path) -> ExecutorFactory | None:
        """Where a cell's episodes run (None: the harness's local executors)."""
        ...

    def run_tuning(self, cell: Cell, cell_dir: Path, model: ModelEntry | None) -> dict[str, Any]:
        """Run (or resume) one tuning cell into `cell_dir`; its row."""
        ...

    def exhausted(self, model: str) -> bool:
        """True once the model's budget is spent."""
        ...

    def limiter_stats(self) -> dict[str, dict[str, Any]]:
        """Per model: calls spent, in flight, the most ever in flight."""
        ...

    def close(self) -> None:
        """Release everything started (idempotent)."""
        ...


class LocalEngine:
    """The harness's executors on this machine (see the module docstring)."""

    name = "local"
    cell_concurrency = 1

    def __init__(self, workers: int = 1) -> None:
        self.workers = max(1, int(workers))
        self.stop = threading.Event()
        self.limiters: dict[str, LocalLimiter] = {}

    def start(self, models: Mapping[str, ModelEntry], spent: Mapping[str, int]) -> None:
        self.limiters = {
            name: LocalLimiter(name, entry.limits, spent.get(name, 0))
            for name, entry in models.items()
        }

    def info(self) -> dict[str, Any]:
        return {"name": self.name, "workers": self.workers}

    def _client(self, model: ModelEntry, cell_dir: Path) -> Any:
        cell_dir.mkdir(parents=True, exist_ok=True)
        client = make_client(
            model.spec,
            cache=model.cache,
            cache_dir=model.cache_dir,
            transcript_path=str(cell_dir / TRANSCRIPT_FILE),
        )
        client.limiter = self.limiters.get(model.name)
        return client

    def episode_client(self, model: ModelEntry, cell_dir: Path) -> Any:
        return self._client(model, cell_dir)

    def executor_factory(self, cell: Cell, cell_dir: Path) -> ExecutorFactory | None:
        return None

    def run_tuning(self, cell: Cell, cell_dir: Path, model: ModelEntry | None) -> dict[str, Any]:
        client = self._client(model, cell_dir) if model is not None else None
        try:
            return run_tuning(cell.params, cell_dir, client)
        finally:
            if client is not None:
                client.close()

    def exhausted(self, model: str) -> bool:
        limiter = self.limiters.get(model)
        return bool(limiter is not None and limiter.exhausted)

    def limiter_stats(self) -> dict[str, dict[str, Any]]:
        return {name: limiter.snapshot() for name, limiter in self.limiters.items()}

    def close(self) -> None:
        self.limiters = {}
