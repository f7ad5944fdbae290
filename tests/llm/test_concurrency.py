"""The answer cache and the transcript under many concurrent writers: processes sharing one
SQLite file (no `database is locked`, nothing lost), a writer that holds the lock for a while,
the recording cache a remote worker sends home, and transcript lines that stay whole."""

from __future__ import annotations

import json
import multiprocessing
import sqlite3
import threading
import time

import pytest

from gamellm.llm.cache import CACHE_FILE, RecordingCache, ResponseCache
from gamellm.llm.transcript import Transcript, TranscriptBuffer, append_lines, tagged
from gamellm.llm.types import BackendReply

WRITERS, PUTS = 6, 150


def _writer(directory: str, worker: int, start, errors) -> None:
    try:
        start.wait(timeout=60)  # every writer opens the new file at the same moment
        cache = ResponseCache(directory)
        for i in range(PUTS):
            key = f"k{worker}-{i}"
            cache.put(key, BackendReply(text=f"answer {worker} {i}", prompt_tokens=i))
            assert cache.get(key) is not None
            cache.get(f"k{(worker + 1) % WRITERS}-{i}")  # read what another process writes
        cache.close()
    except Exception as exc:  # reported to the test, not lost in the child
        errors.put(f"{type(exc).__name__}: {exc}")


@pytest.mark.slow
def test_processes_writing_one_cache_at_once_lose_nothing_and_never_fail(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    errors = ctx.Queue()
    start = ctx.Barrier(WRITERS)  # released once every process has started
    procs = [
        ctx.Process(target=_writer, args=(str(tmp_path), w, start, errors)) for w in range(WRITERS)
    ]
    for proc in procs:
        proc.start()
    for proc in procs:
        proc.join(timeout=120)
    problems = []
    while not errors.empty():
        problems.append(errors.get())
    assert problems == [] and all(p.exitcode == 0 for p in procs)
    db = sqlite3.connect(tmp_path / CACHE_FILE)
    assert db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    rows = dict(db.execute("SELECT key, text FROM answers").fetchall())
    assert len(rows) == WRITERS * PUTS
    assert rows["k3-149"] == "answer 3 149"


@pytest.mark.slow
def test_a_writer_waits_for_a_lock_held_by_another_connection(tmp_path):
    cache = ResponseCache(tmp_path)
    holder = sqlite3.connect(tmp_path / CACHE_FILE, isolation_level=None, check_same_thread=False)
    holder.execute("BEGIN IMMEDIATE")
    holder.execute("INSERT INTO answers VALUES ('held', 'x', 0, 0, NULL)")
    release = threading.Timer(0.8, lambda: holder.execute("COMMIT"))
    release.start()
    started = time.monotonic()
    cache.put("mine", BackendReply(text="y"))  # blocked until the holder commits
    assert time.monotonic() - started >= 0.5
    release.join()
    assert cache.get("mine").text == "y" and cache.get("held").text == "x"


def test_the_recording_cache_opens_lazily_and_remembers_what_it_stores(tmp_path):
    opened = []

    def open_inner():
        opened.append(1)
        return ResponseCache(tmp_path)

    cache = RecordingCache(open_inner)
    assert opened == []
    assert cache.get("a") is None and opened == [1]
    cache.put("a", BackendReply(text="1"))
    cache.put("b", BackendReply(text="2"))
    assert [(k, r.text) for k, r in cache.entries] == [("a", "1"), ("b", "2")]
    assert ResponseCache(tmp_path).get("b").text == "2"


def test_transcript_lines_carry_the_context_tags_and_stay_whole_under_threads(tmp_path):
    path = tmp_path / "t.jsonl"
    transcript = Transcript(path)

    def episode(k: int) -> None:
        with tagged(planner="p", episode=k):
            for i in range(50):
                transcript.write({"response": "x" * 500, "i": i})

    threads = [threading.Thread(target=episode, args=(k,)) for k in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    lines = [json.loads(x) for x in path.read_text().splitlines()]
    assert len(lines) == 300
    assert sorted({(x["planner"], x["episode"]) for x in lines}) == [("p", k) for k in range(6)]
    assert list(lines[0])[:3] == ["time", "planner", "episode"]


def test_buffered_lines_are_appended_in_one_piece_each(tmp_path):
    path = tmp_path / "t.jsonl"
    buffers = []
    for k in range(4):
        buffer = TranscriptBuffer()
        with tagged(episode=k):
            for i in range(30):
                buffer.write({"i": i})
        buffers.append(buffer.drain())
        assert buffer.drain() == []

    threads = [threading.Thread(target=append_lines, args=(path, lines)) for lines in buffers]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    episodes = [json.loads(x)["episode"] for x in path.read_text().splitlines()]
    assert len(episodes) == 120
    # each episode's 30 lines are contiguous: no interleaving
    runs = [episodes[i] for i in range(0, 120, 30)]
    assert sorted(runs) == [0, 1, 2, 3] and all(
        episodes[i : i + 30] == [runs[i // 30]] * 30 for i in range(0, 120, 30)
    )
    assert append_lines(path, []) == 0


@pytest.mark.parametrize("busy", ["database is locked", "database table is locked"])
def test_busy_errors_are_retried_until_patience_runs_out(busy):
    from gamellm.llm import cache as module

    calls = []

    def flaky():
        calls.append(1)
        if len(calls) < 3:
            raise sqlite3.OperationalError(busy)
        return "ok"

    assert module._with_retry(flaky) == "ok" and len(calls) == 3
    with pytest.raises(sqlite3.OperationalError):
        module._with_retry(
            lambda: (_ for _ in ()).throw(sqlite3.OperationalError(busy)), patience_s=0.05
        )
    with pytest.raises(sqlite3.OperationalError, match="no such table"):
        module._with_retry(lambda: (_ for _ in ()).throw(sqlite3.OperationalError("no such table")))
