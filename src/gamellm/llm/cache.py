"""On-disk SQLite cache of answers, so reruns at temperature 0 are free and replayable."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sqlite3
import threading
from pathlib import Path
from typing import Any

from gamellm.llm import value_probs
from gamellm.llm.errors import LLMConfigError
from gamellm.llm.types import BackendReply, Message, SamplingParams

CACHE_FILE = "llm-cache.sqlite3"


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


class ResponseCache:
    """Key -> raw reply (text and usage), one SQLite file, shared safely between threads."""

    def __init__(self, directory: Path | str | None = None) -> None:
        self.directory = Path(directory).expanduser() if directory else default_cache_dir()
        self.path = self.directory / CACHE_FILE
        self._lock = threading.Lock()
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path, check_same_thread=False, timeout=30.0)
            self._db.execute("PRAGMA journal_mode=WAL")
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
            self._db.commit()
        except (OSError, sqlite3.Error) as exc:
            raise LLMConfigError(
                f"cannot use the answer cache at {self.path}: {exc} (choose another with "
                "--cache-dir / GAMELLM_CACHE_DIR, or pass --no-cache)"
            ) from None

    def get(self, key: str) -> BackendReply | None:
        """The stored reply for `key`, or None."""
        with self._lock:
            row = self._db.execute(
                "SELECT text, prompt_tokens, completion_tokens, extra FROM answers WHERE key = ?",
                (key,),
            ).fetchone()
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
        """Store (or replace) the reply for `key`."""
        with self._lock:
            extra = (
                json.dumps({"value_probs": value_probs.to_json(reply.value_probs)})
                if reply.value_probs is not None
                else None
            )
            self._db.execute(
                "INSERT OR REPLACE INTO answers"
                " (key, text, prompt_tokens, completion_tokens, extra) VALUES (?, ?, ?, ?, ?)",
                (key, reply.text, reply.prompt_tokens, reply.completion_tokens, extra),
            )
            self._db.commit()

    def close(self) -> None:
        """Close the database connection."""
        with self._lock:
            self._db.close()
