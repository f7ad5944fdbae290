"""The Ray engine: a sweep's episodes and tuning runs as Ray tasks, on this machine or a cluster.

`--ray` starts a local runtime (`--workers N` CPUs, else all), `--ray ADDRESS` joins a running
cluster (gamellm must be installed on its nodes; the `GAMELLM_*` variables of this shell go
with the job). Every item — an episode, a chunk of cheap episodes, a tuning run — is one Ray
task; several cells run at once, so the cluster stays busy. Ray reruns a task whose worker
died (`max_retries`); an item is stored only when its result comes home, once.

Each model with limits has one limiter actor (`LimiterActor`, asyncio, no CPU); every worker's
client asks it before each request, so the limits hold across the whole cluster. A ticket held
longer than `LEASE_S` (its worker died mid-call) is taken back. Worker-side transcript lines and
new cache answers come home with each result (`gamellm.sweep.worker`) and are written here: the
lines to the cell's transcript.jsonl in one piece, the answers to this machine's cache.
A tuning run travels with a copy of its folder, runs in a scratch folder, and its files come
back with the result. Ray is imported only here, and only when the engine starts.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import math
import os
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

from gamellm.errors import InputError, RunError
from gamellm.harness.executors import Executor, ExecutorFactory
from gamellm.llm.errors import CallBudgetExceeded
from gamellm.llm.limits import Limits, LimitState
from gamellm.llm.transcript import append_lines
from gamellm.runfolder import TRANSCRIPT_FILE
from gamellm.sweep.cells import Cell
from gamellm.sweep.engine import SweepStopped
from gamellm.sweep.procs import RUNTIME_FILE, record_runtime
from gamellm.sweep.spec import ModelEntry
from gamellm.sweep.tuning import run_tuning
from gamellm.sweep.worker import (
    WorkerClient,
    current_capture,
    execute,
    in_scratch_folder,
    process_cache,
    read_folder,
    write_folder,
)

EXTRA = "gamellm[ray]"
#: a limiter ticket held longer than this is taken back (its holder died mid-call)
LEASE_S = 900.0
POLL_S = 0.5
#: tasks of API models mostly wait, so several share a CPU
API_KINDS = ("openai", "anthropic")
API_CPUS = 0.25


def ray_available() -> bool:
    """True when Ray can be imported."""
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def require_ray() -> Any:
    """The ray module, or an InputError naming the extra."""
    try:
        import ray
    except ImportError:
        raise InputError(
            f"--ray: needs Ray, the optional extra {EXTRA} (pip install '{EXTRA}')"
        ) from None
    return ray


class LimiterActor:
    """One model's limits for the whole cluster (see the module docstring); run as an asyncio
    Ray actor."""

    def __init__(self, name: str, limits: Limits, spent: int, lease_s: float = LEASE_S) -> None:
        self.state = LimitState(name, limits, spent)
        self.lease_s = lease_s
        self._cond: asyncio.Condition | None = None

    def _condition(self) -> asyncio.Condition:
        if self._cond is None:
            self._cond = asyncio.Condition()
        return self._cond

    async def acquire(self) -> tuple[str, Any]:
        """("ok", ticket) once a request may start, ("budget", message) once it is spent."""
        cond = self._condition()
        async with cond:
            while True:
                now = time.monotonic()
                self.state.expire(now, self.lease_s)
                try:
                    ticket, wait = self.state.try_acquire(now)
                except CallBudgetExceeded as exc:
                    return "budget", str(exc)
                if ticket is not None:
                    return "ok", ticket
                with contextlib.suppress(asyncio.TimeoutError):
                    await asyncio.wait_for(cond.wait(), timeout=min(wait, 5.0))

    async def release(self, ticket: int) -> None:
        """The request of `ticket` is over."""
        cond = self._condition()
        async with cond:
            self.state.release(ticket)
            cond.notify_all()

    async def stats(self) -> dict[str, Any]:
        """Calls spent, in flight, most in flight, and whether the budget is spent."""
        return {**self.state.snapshot(), "exhausted": self.state.exhausted}


class RayLimiter:
    """A `CallLimiter` that asks a model's `LimiterActor` (picklable: travels to workers)."""

    def __init__(self, actor: Any) -> None:
        self.actor = actor

    def acquire(self) -> int:
        import ray

        status, value = ray.get(self.actor.acquire.remote())
        if status == "budget":
            raise CallBudgetExceeded(str(value))
        return int(value)

    def release(self, ticket: int) -> None:
        import ray

        # waited for, so that the slot is free before the caller makes its next request
        ray.get(self.actor.release.remote(ticket))


class CellSink:
    """Writes what items send home: transcript lines to the cell's file, answers to the cache."""

    def __init__(self, transcript: Path) -> None:
        self.transcript = transcript
        self._lock = threading.Lock()

    def accept(self, extras: Mapping[str, Any]) -> None:
        lines = extras.get("transcript") or []
        with self._lock:
            if lines:
                append_lines(self.transcript, lines)
            for where, key, reply in extras.get("cache") or []:
                process_cache(where).put(key, reply)


def _tuning_item(payload: tuple[Mapping[str, Any], dict[str, bytes], WorkerClient | None]) -> Any:
    """A tuning run in a worker: in a scratch copy of its folder; its row and files."""
    params, files, handle = payload

    def work(folder: Path) -> dict[str, Any]:
        client = current_capture().client(handle) if handle is not None else None
        return run_tuning(params, folder, client)

    return in_scratch_folder(files, work, skip=(TRANSCRIPT_FILE,))


def _unwrap(outcome: tuple[str, Any, Mapping[str, Any]], sink: CellSink) -> Any:
    status, payload, extras = outcome
    sink.accept(extras)
    if status == "raise":
        raise payload
    return payload


class RayExecutor:
    """The harness's `Executor` over Ray tasks (results as they finish, in any order)."""

    def __init__(self, engine: RayEngine, sink: CellSink, cpus: float) -> None:
        self.engine, self.sink, self.cpus = engine, sink, cpus

    def map_unordered(
        self, fn: Callable[[Any], Any], items: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        ray = self.engine.ray
        remote = self.engine.remote.options(num_cpus=self.cpus, max_retries=self.engine.retries)
        fn_ref = ray.put(fn)
        queue = deque(items)
        running: dict[Any, Any] = {}
        limit = max(4, math.ceil(2 * self.engine.cpus / self.cpus))
        try:
            while queue or running:
                while queue and len(running) < limit:
                    item = queue.popleft()
                    running[remote.remote(fn_ref, item)] = item
                ready, rest = ray.wait(list(running), num_returns=1, timeout=POLL_S)
                if ready and rest:
                    more, _ = ray.wait(rest, num_returns=len(rest), timeout=0)
                    ready += more
                if self.engine.stop.is_set():
                    raise SweepStopped("stopped")
                for ref in ready:
                    item = running.pop(ref)
                    yield item, _unwrap(self.engine.get(ref), self.sink)
        finally:
            for ref in running:
                with contextlib.suppress(Exception):
                    ray.cancel(ref)


class RayEngine:
    """The sweep on Ray (see the module docstring)."""

    name = "ray"

    def __init__(
        self, address: str | None = None, workers: int | None = None, retries: int = 3
    ) -> None:
        self.address = address
        self.requested_workers = workers
        self.retries = retries
        self.stop = threading.Event()
        self.ray: Any = None
        self.remote: Any = None
        self.cpus = 1.0
        self.workers = 1
        self.cell_concurrency = 1
        self.startup_s = 0.0
        self.runtime_file: Path | None = None
        self._owns = False
        self._actors: dict[str, Any] = {}

    def start(self, models: Mapping[str, ModelEntry], spent: Mapping[str, int]) -> None:
        ray = require_ray()
        started = time.perf_counter()
        if not ray.is_initialized():
            options: dict[str, Any] = {
                "logging_level": logging.ERROR,
                "log_to_driver": False,
                "include_dashboard": False,
            }
            if self.address is None:
                options["num_cpus"] = self.requested_workers or os.cpu_count() or 1
            else:
                variables = {k: v for k, v in os.environ.items() if k.startswith("GAMELLM_")}
                options["address"] = self.address
                if variables:
                    options["runtime_env"] = {"env_vars": variables}
            try:
                ray.init(**options)
            except (ConnectionError, ValueError, RuntimeError) as exc:
                where = self.address or "local"
                raise InputError(f"--ray {where}: cannot start or join Ray ({exc})") from None
            self._owns = True
            if self.address is None and self.runtime_file is not None:
                record_runtime(self.runtime_file)
        self.ray = ray
        self.remote = ray.remote(execute)
        self.cpus = float(ray.cluster_resources().get("CPU", 1.0))
        self.workers = max(1, int(self.cpus))
        self.cell_concurrency = max(2, min(32, 2 * self.workers))
        actor = ray.remote(num_cpus=0)(LimiterActor)
        self._actors = {
            name: actor.remote(name, entry.limits, spent.get(name, 0))
            for name, entry in models.items()
            if entry.limits.limited
        }
        self.startup_s = time.perf_counter() - started

    def info(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "address": self.address or "local",
            "cpus": self.cpus,
            "startup_s": round(self.startup_s, 3),
        }

    def get(self, ref: Any) -> Any:
        """A task's result; a task Ray gave up on is a RunError."""
        try:
            return self.ray.get(ref)
        except self.ray.exceptions.RayError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
            raise RunError(
                f"Ray could not run an item ({type(exc).__name__}"
                + (f": {first}" if first else "")
                + f"; retried {self.retries} time(s))"
            ) from None

    def episode_client(self, model: ModelEntry, cell_dir: Path) -> Any:
        actor = self._actors.get(model.name)
        return WorkerClient(
            model.spec,
            cache=model.cache,
            cache_dir=model.cache_dir,
            limiter=RayLimiter(actor) if actor is not None else None,
        )

    def executor_factory(self, cell: Cell, cell_dir: Path) -> ExecutorFactory | None:
        sink = CellSink(cell_dir / TRANSCRIPT_FILE)
        model = cell.params.get("spec")
        cpus = API_CPUS if model and str(model).partition(":")[0] in API_KINDS else 1.0

        def factory(workers: int, uses_llm: bool) -> Executor:
            return RayExecutor(self, sink, cpus)

        return factory

    def run_tuning(self, cell: Cell, cell_dir: Path, model: ModelEntry | None) -> dict[str, Any]:
        handle = self.episode_client(model, cell_dir) if model is not None else None
        files = read_folder(cell_dir, skip=(TRANSCRIPT_FILE,))
        remote = self.remote.options(num_cpus=1.0, max_retries=self.retries)
        ref = remote.remote(_tuning_item, (dict(cell.params), files, handle))
        try:
            while not self.ray.wait([ref], timeout=POLL_S)[0]:
                if self.stop.is_set():
                    raise SweepStopped("stopped")
        except SweepStopped:
            with contextlib.suppress(Exception):
                self.ray.cancel(ref)
            raise
        row, after = _unwrap(self.get(ref), CellSink(cell_dir / TRANSCRIPT_FILE))
        write_folder(cell_dir, after, last=("history.json", "run.json"))
        return dict(row)

    def exhausted(self, model: str) -> bool:
        actor = self._actors.get(model)
        return bool(actor is not None and self.ray.get(actor.stats.remote())["exhausted"])

    def limiter_stats(self) -> dict[str, dict[str, Any]]:
        if self.ray is None:
            return {}
        return {name: self.ray.get(actor.stats.remote()) for name, actor in self._actors.items()}

    def close(self) -> None:
        if self.ray is None:
            return
        for actor in self._actors.values():
            with contextlib.suppress(Exception):
                self.ray.kill(actor)
        self._actors = {}
        if self._owns:
            self.ray.shutdown()
            if self.runtime_file is not None:
                self.runtime_file.unlink(missing_ok=True)
        self.ray = None


__all__ = [
    "EXTRA",
    "RUNTIME_FILE",
    "CellSink",
    "LimiterActor",
    "RayEngine",
    "RayExecutor",
    "RayLimiter",
    "SweepStopped",
    "ray_available",
    "require_ray",
]
