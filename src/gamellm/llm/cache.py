"""On-disk SQLite cache of answers, so reruns at temperature 0 are free and replayable.

One file is shared by every thread and process on a machine: it runs in WAL mode (readers
never wait for the writer), every connection waits up to 30 s for a lock (`busy_timeout`), each
write is one short `BEGIN IMMEDIATE` transaction, and a write or read that still meets a busy
database is retried with backoff, so concurrent writers never fail with `database is locked`.
`RecordingCache` remembers what it stores, so that a worker on another machine can send its
new answers home to the sweep's cache.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import random
import sqlite3
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol, TypeVar

from gamellm.llm import value_probs
from gamellm.llm.errors import LLMConfigError
from gamellm.llm.types import BackendReply, Message, SamplingParams

CACHE_FILE = "llm-cache.sqlite3"
#: how long a read or write waits for a busy database before it fails
BUSY_PATIENCE_S = 60.0
T = TypeVar("T")


def default_cache_dir() -> Path:
    """GAMELLM_CACHE_DIR, else $XDG_CACHE_HOME/gamellm, else ~/.cache/gamellm."""
    explicit = os.environ.get("GAMELLM_CACHE_DIR")
    if explicit:
        return Path(explicit).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "gamellm"


def cache_key(
    identity: str,
    messages: list[Message],
    schema: dict[str, Any] | None,
    params: SamplingParams,
) -> str:
    """SHA-256 over backend identity, messages, schema and sampling parameters."""
    payload = {
        "identity": identity,
        "messages": messages,
        "schema": schema,
        "temperature": params.temperature,
        "top_p": params.top_p,
        "max_tokens": params.max_tokens,
        "seed": params.seed,
    }
    if params.value_probs:  # keys of plain calls stay what they were
        payload["value_probs"] = True
    blob = json.dumps(payload, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


class AnswerCache(Protocol):
    """What `LLMClient` needs of a cache: look an answer up, store one, let go of the file."""

    def get(self, key: str) -> BackendReply | None:
        """The stored reply for `key`, or None."""
        ...

    def put(self, key: str, reply: BackendReply) -> None:
        """Store (or replace) the reply for `key`."""
        ...

    def close(self) -> None:
        """Release the file (the cache may be reopened later)."""
        ...


def _is_busy(exc: sqlite3.Error) -> bool:
    text = str(exc).lower()
    return isinstance(exc, sqlite3.OperationalError) and ("locked" in text or "busy" in text)


def _with_retry(action: Callable[[], T], patience_s: float = BUSY_PATIENCE_S) -> T:
    """Run a database action, retrying while the database is busy (bounded by patience)."""
    deadline = time.monotonic() + patience_s
    delay = 0.005
    while True:
        try:
            return action()
        except sqlite3.OperationalError as exc:
            if not _is_busy(exc) or time.monotonic() >= deadline:
                raise
        time.sleep(delay * (0.5 + random.random()))
        delay = min(delay * 2, 0.25)


class ResponseCache:
    """Key -> raw reply (text and usage), one SQLite file, shared safely between threads and
    processes (see the module docstring)."""

    def __init__(self, directory: Path | str | None = None) -> None:
        self.directory = Path(directory).expanduser() if directory else default_cache_dir()
        self.path = self.directory / CACHE_FILE
        self._lock = threading.Lock()
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            # autocommit: every transaction is explicit and short
            self._db = sqlite3.connect(
                self.path, check_same_thread=False, timeout=BUSY_PATIENCE_S, isolation_level=None
            )
            self._db.execute(f"PRAGMA busy_timeout = {int(BUSY_PATIENCE_S * 1000)}")
            _with_retry(self._prepare)
        except (OSError, sqlite3.Error) as exc:
            raise LLMConfigError(
                f"cannot use the answer cache at {self.path}: {exc} (choose another with "
                "--cache-dir / GAMELLM_CACHE_DIR, or pass --no-cache)"
            ) from None

    def _prepare(self) -> None:
        """WAL mode and the table (idempotent; several processes may do it at once)."""
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.execute(
            "CREATE TABLE IF NOT EXISTS answers (key TEXT PRIMARY KEY, text TEXT NOT NULL,"
            " prompt_tokens INTEGER NOT NULL, completion_tokens INTEGER NOT NULL,"
            " extra TEXT)"
        )
        columns = {row[1] for row in self._db.execute("PRAGMA table_info(answers)")}
        if "extra" not in columns:  # a cache written by an earlier gamellm
            # (another process may add it at the same moment)
            with contextlib.suppress(sqlite3.OperationalError):
                self._db.execute("ALTER TABLE answers ADD COLUMN extra TEXT")

    def get(self, key: str) -> BackendReply | None:
        """The stored reply for `key`, or None."""

        def read() -> Any:
            return self._db.execute(
                "SELECT text, prompt_tokens, completion_tokens, extra FROM answers WHERE key = ?",
                (key,),
            ).fetchone()

        with self._lock:
            row = _with_retry(read)
        if row is None:
            return None
        extra = json.loads(row[3]) if row[3] else {}
        return BackendReply(
            text=row[0],
            prompt_tokens=row[1],
            completion_tokens=row[2],
            value_probs=value_probs.from_json(extra.get("value_probs")),
        )

    def put(self, key: str, reply: BackendReply) -> None:
        """Store (or replace) the reply for `key` (one short write transaction)."""
        extra = (
            json.dumps({"value_probs": value_probs.to_json(reply.value_probs)})
            if reply.value_probs is not None
            else None
        )
        row = (key, reply.text, reply.prompt_tokens, reply.completion_tokens, extra)

        def write() -> None:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                self._db.execute(
                    "INSERT OR REPLACE INTO answers"
                    " (key, text, prompt_tokens, completion_tokens, extra) VALUES (?, ?, ?, ?, ?)",
                    row,
                )
                self._db.execute("COMMIT")
            except BaseException:
                if self._db.in_transaction:
                    self._db.execute("ROLLBACK")
                raise

        with self._lock:
            _with_retry(write)

    def close(self) -> None:
        """Close the database connection."""
        with self._lock:
            self._db.close()


class RecordingCache:
    """A cache that opens its inner cache on first use and remembers every answer it stores
    (`entries`), so that a worker can send them home (see the module docstring)."""

    def __init__(self, open_inner: Callable[[], AnswerCache]) -> None:
        self._open = open_inner
        self._inner: AnswerCache | None = None
        self.entries: list[tuple[str, BackendReply]] = []
        self._lock = threading.Lock()

    def _cache(self) -> AnswerCache:
        with self._lock:
            if self._inner is None:
                self._inner = self._open()
            return self._inner

    def get(self, key: str) -> BackendReply | None:
        return self._cache().get(key)

    def put(self, key: str, reply: BackendReply) -> None:
        self._cache().put(key, reply)
        with self._lock:
            self.entries.append((key, reply))

    def close(self) -> None:
        """Nothing to release here: the inner cache belongs to whoever opened it."""
