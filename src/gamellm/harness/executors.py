"""Where episodes run: in this thread, in a thread pool (shared LLM client, concurrent calls up to
the pool size) or in worker processes (CPU-bound simulation). One small interface, so that a
distributed engine (e.g. Ray: submit a remote task per item, yield results as they finish) can
be added without touching the harness (`run_experiment(executor=...)` takes a factory).

A worker process that dies mid-item (killed, out of memory) breaks a process pool: the items
that had not come back are run again in a fresh pool, a bounded number of times, so every item
is yielded exactly once. Worker processes end when their parent dies (Linux: the parent-death
signal), so a run killed with SIGKILL leaves no idle workers behind.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import os
import signal
import sys
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Protocol

from gamellm.errors import RunError


class Executor(Protocol):
    """Runs `fn(item)` for every item; yields `(item, result)` as each finishes (any order)."""

    def map_unordered(
        self, fn: Callable[[Any], Any], items: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]: ...


class SerialExecutor:
    """Everything in the calling thread, in order (the deterministic reference)."""

    def map_unordered(
        self, fn: Callable[[Any], Any], items: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        for item in items:
            yield item, fn(item)


def die_with_parent(parent: int) -> None:
    """In a worker process: end when process `parent` ends (Linux; elsewhere nothing), and end
    at SIGTERM, whatever handler the parent set for itself (the CLI's raises an exception)."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent died before the signal was armed
        os._exit(1)


class _PoolExecutor:
    pool_class: Callable[..., cf.Executor] = cf.ThreadPoolExecutor

    def __init__(self, workers: int) -> None:
        if workers < 1:
            raise ValueError("workers must be at least 1")
        self.workers = workers

    def _pool(self) -> cf.Executor:
        return self.pool_class(max_workers=self.workers)

    def map_unordered(
        self, fn: Callable[[Any], Any], items: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        pool = self._pool()
        try:
            futures = {pool.submit(fn, item): item for item in items}
            for future in cf.as_completed(futures):
                yield futures[future], future.result()
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


class ThreadExecutor(_PoolExecutor):
    """A thread pool: for episodes that mostly wait on a (thread-safe) LLM client."""

    pool_class = cf.ThreadPoolExecutor


class ProcessExecutor(_PoolExecutor):
    """Worker processes: `fn` and the items must be picklable (module-level functions). Items
    lost with a dead worker are rerun in a fresh pool, at most `max_restarts` times."""

    pool_class = cf.ProcessPoolExecutor
    max_restarts = 3

    def _pool(self) -> cf.Executor:
        return cf.ProcessPoolExecutor(
            max_workers=self.workers, initializer=die_with_parent, initargs=(os.getpid(),)
        )

    def map_unordered(
        self, fn: Callable[[Any], Any], items: Iterable[Any]
    ) -> Iterator[tuple[Any, Any]]:
        pending = list(items)
        restarts = 0
        while pending:
            lost: list[Any] = []
            pool = self._pool()
            try:
                futures: dict[cf.Future[Any], Any] = {}
                for index, item in enumerate(pending):
                    try:
                        futures[pool.submit(fn, item)] = item
                    except BrokenProcessPool:
                        lost.extend(pending[index:])
                        break
                for future in cf.as_completed(futures):
                    try:
                        result = future.result()
                    except BrokenProcessPool:
                        lost.append(futures[future])
                        continue
                    yield futures[future], result
            finally:
                pool.shutdown(wait=True, cancel_futures=True)
            if lost:
                restarts += 1
                if restarts > self.max_restarts:
                    raise RunError(
                        f"worker processes died {restarts} times; {len(lost)} item(s) could not "
                        "be run (out of memory? see the system log)"
                    )
            pending = lost


class ExecutorFactory(Protocol):
    """What `run_experiment(executor=...)` takes: an executor for `workers` parallel items,
    told whether the items share a model client."""

    def __call__(self, workers: int, uses_llm: bool) -> Executor: ...


def make_executor(workers: int, uses_llm: bool) -> Executor:
    """Serial for one worker; threads when episodes share an LLM client; processes otherwise."""
    if workers <= 1:
        return SerialExecutor()
    return ThreadExecutor(workers) if uses_llm else ProcessExecutor(workers)
