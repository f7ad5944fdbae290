"""What runs inside a distributed worker process (no Ray import here: the engine wraps it).

A worker runs one item at a time (an episode, a chunk of episodes, a tuning run). The model is
built once per worker process (`process_backend`: the embedded model loads once per process,
not once per episode) and each item gets a fresh `LLMClient` around it whose transcript lines
and new cache answers are kept in memory (`Capture`) and sent home with the item's result, so
the sweep folder gets every line and answer exactly once, even from another machine; an item
whose worker died sends nothing, and its rerun sends its own.

`WorkerClient` is the picklable stand-in for a model client that travels with the items: its
`complete` builds (once per item) the real client in the worker that runs the item.
"""

from __future__ import annotations

import contextvars
import os
import shutil
import tempfile
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.llm import LLMClient, LLMResponse
from gamellm.llm.cache import RecordingCache, ResponseCache
from gamellm.llm.limits import CallLimiter
from gamellm.llm.spec import make_backend, parse_spec
from gamellm.llm.transcript import TranscriptBuffer

_backends: dict[str, Any] = {}
_caches: dict[str, ResponseCache] = {}
_process_lock = threading.Lock()
#: how many backends this process built (one per model; the tests read it)
BUILT: dict[str, int] = {}


def process_backend(spec: str) -> Any:
    """The backend of model `spec` in this process, built on first use."""
    with _process_lock:
        if spec not in _backends:
            _backends[spec] = make_backend(parse_spec(spec))
            BUILT[spec] = BUILT.get(spec, 0) + 1
        return _backends[spec]


def process_cache(directory: str | None) -> ResponseCache:
    """This process's connection to the answer cache in `directory` (None: the default)."""
    key = directory or ""
    with _process_lock:
        if key not in _caches:
            _caches[key] = ResponseCache(directory)
        return _caches[key]


@dataclass(frozen=True)
class WorkerClient:
    """A model client's description that travels to workers (see the module docstring)."""

    spec: str
    cache: bool | None = None
    cache_dir: str | None = None
    limiter: CallLimiter | None = field(default=None, compare=False)
    max_concurrency: int = 4

    def complete(self, *args: Any, **kwargs: Any) -> LLMResponse:
        """`LLMClient.complete` on this item's client for the model."""
        return current_capture().client(self).complete(*args, **kwargs)


class Capture:
    """One item's model clients, transcript lines and new cache answers."""

    def __init__(self) -> None:
        self.transcript = TranscriptBuffer()
        self.caches: list[tuple[str | None, RecordingCache]] = []
        self._clients: dict[tuple[str, bool | None, str | None], LLMClient] = {}
        self._lock = threading.Lock()

    def client(self, handle: WorkerClient, transcript: bool = True) -> LLMClient:
        """The real client for `handle` (one per model per item)."""
        key = (handle.spec, handle.cache, handle.cache_dir)
        with self._lock:
            if key not in self._clients:
                cache = RecordingCache(lambda: process_cache(handle.cache_dir))
                self.caches.append((handle.cache_dir, cache))
                self._clients[key] = LLMClient(
                    process_backend(handle.spec),
                    cache=handle.cache,
                    cache_dir=handle.cache_dir,
                    max_concurrency=handle.max_concurrency,
                    limiter=handle.limiter,
                    response_cache=cache,
                    transcript=self.transcript if transcript else None,
                )
            return self._clients[key]

    def extras(self) -> dict[str, Any]:
        """What goes home with the result: transcript lines and new cache answers (each with
        the cache folder it belongs to)."""
        entries = [(where, *entry) for where, cache in self.caches for entry in cache.entries]
        return {"transcript": self.transcript.drain(), "cache": entries}


_current: contextvars.ContextVar[Capture | None] = contextvars.ContextVar(
    "gamellm_sweep_capture", default=None
)


def current_capture() -> Capture:
    """The capture of the item running in this context (RuntimeError outside an item)."""
    capture = _current.get()
    if capture is None:
        raise RuntimeError("a WorkerClient is used only inside an item run by `execute`")
    return capture


def execute(fn: Callable[[Any], Any], item: Any) -> tuple[str, Any, dict[str, Any]]:
    """Run `fn(item)` as one item: ("ok", result, extras) or ("raise", the exception, extras).

    Exceptions travel back as values, so the driver re-raises the gamellm error itself (a user
    mistake stays a one-line InputError, a spent budget a CallBudgetExceeded).
    """
    capture = Capture()
    token = _current.set(capture)
    try:
        result: Any = fn(item)
        status = "ok"
    except Exception as exc:
        result, status = _portable(exc), "raise"
    finally:
        _current.reset(token)
    return status, result, capture.extras()


def _portable(exc: Exception) -> Exception:
    """The exception itself if it survives pickling, else a RuntimeError with its text."""
    import pickle

    try:
        pickle.loads(pickle.dumps(exc))
    except Exception:
        return RuntimeError(f"{type(exc).__name__}: {exc}")
    return exc


def read_folder(root: Path, skip: tuple[str, ...] = ()) -> dict[str, bytes]:
    """Every file under `root` by relative path (the files named in `skip` left out)."""
    out: dict[str, bytes] = {}
    if not root.exists():
        return out
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root).as_posix()
        if path.is_file() and rel not in skip and not rel.endswith(".tmp"):
            out[rel] = path.read_bytes()
    return out


def write_folder(root: Path, files: Mapping[str, bytes], last: tuple[str, ...] = ()) -> None:
    """Write `files` under `root`, each atomically; the files named in `last` last."""
    order = sorted(files, key=lambda rel: (rel in last, rel))
    for rel in order:
        target = root / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        tmp = target.with_name(target.name + ".tmp")
        tmp.write_bytes(files[rel])
        os.replace(tmp, target)


def in_scratch_folder(
    files: Mapping[str, bytes],
    work: Callable[[Path], Any],
    skip: tuple[str, ...] = (),
) -> tuple[Any, dict[str, bytes]]:
    """Run `work(folder)` in a scratch copy of a run folder; its result and the files after."""
    scratch = Path(tempfile.mkdtemp(prefix="gamellm-cell-"))
    try:
        folder = scratch / "cell"
        folder.mkdir()
        write_folder(folder, files)
        result = work(folder)
        return result, read_folder(folder, skip)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
