"""Helpers of the sweep tests, importable by worker processes (Ray workers find this folder on
PYTHONPATH): a loopback OpenAI-compatible server that answers any schema and records how many
requests it serves at once, a task whose worker dies once mid-episode, and record comparisons.
"""

from __future__ import annotations

import json
import os
import signal
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from gamellm.llm.backends.null import NullBackend
from gamellm.llm.types import SamplingParams
from gamellm.tasks.poacher.task import PoacherTask

HERE = Path(__file__).resolve().parent
SRC = HERE.parents[1] / "src"
KILL_DIR = "GAMELLM_TEST_KILL_DIR"


class SchemaServer:
    """Answers every chat completion with a schema-valid `null:first` answer after `delay_s`;
    records the most requests it ever served at once. Loopback only; `max_requests` bounds it
    (later requests get HTTP 503)."""

    def __init__(self, delay_s: float = 0.05, max_requests: int = 2000, port: int = 0) -> None:
        self.delay_s = delay_s
        self.max_requests = max_requests
        self.requests = 0
        self.in_flight = 0
        self.max_in_flight = 0
        self._lock = threading.Lock()
        self._null = NullBackend("first")
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: Any) -> None:
                pass

            def do_POST(self) -> None:
                length = int(self.headers.get("Content-Length", 0))
                body = json.loads(self.rfile.read(length) or b"{}")
                with outer._lock:
                    outer.requests += 1
                    over = outer.requests > outer.max_requests
                    outer.in_flight += 1
                    outer.max_in_flight = max(outer.max_in_flight, outer.in_flight)
                try:
                    if over:
                        self._send(503, {"error": {"message": "request bound reached"}})
                        return
                    time.sleep(outer.delay_s)
                    self._send(200, outer.completion(body))
                finally:
                    with outer._lock:
                        outer.in_flight -= 1

            def _send(self, status: int, payload: dict) -> None:
                data = json.dumps(payload).encode()
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", port), Handler)
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)

    def completion(self, body: dict) -> dict:
        schema = (body.get("response_format") or {}).get("json_schema", {}).get("schema")
        reply = self._null.generate(body.get("messages") or [], schema, SamplingParams())
        return {
            "id": "chatcmpl-1",
            "object": "chat.completion",
            "created": 0,
            "model": body.get("model", "m"),
            "choices": [
                {
                    "index": 0,
                    "message": {"role": "assistant", "content": reply.text},
                    "finish_reason": "stop",
                }
            ],
            "usage": {"prompt_tokens": 5, "completion_tokens": 3, "total_tokens": 8},
        }

    def __enter__(self) -> SchemaServer:
        self.thread.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


def call_many(url: str, limiter: Any, threads: int, calls: int) -> int:
    """`threads` threads, each making `calls` structured calls through one client; how many
    answers came back. Runs in a worker process too (a Ray task of the limiter test)."""
    from gamellm.llm import make_client

    client = make_client(f"openai:fake@{url}", cache=False, timeout=20, max_attempts=2)
    client.limiter = limiter
    schema = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}
    answers = []

    def work(k: int) -> None:
        for i in range(calls):
            messages = [{"role": "user", "content": f"caller {os.getpid()} {k} {i}"}]
            answers.append(client.complete(messages, schema=schema).data)

    pool = [threading.Thread(target=work, args=(k,)) for k in range(threads)]
    for thread in pool:
        thread.start()
    for thread in pool:
        thread.join(timeout=120)
    return len(answers)


class KillOncePoacher(PoacherTask):
    """Stop-the-Poacher whose worker process dies (SIGKILL) the first time episode 2 starts,
    as a machine losing a worker would; the marker file makes the rerun go through."""

    name = "poacher-kill"
    batch_planners = frozenset()

    def make_env(self, options: Any, episode: int, seed: int, planner: str = "") -> Any:
        folder = os.environ.get(KILL_DIR)
        if folder and episode == 2:
            marker = Path(folder) / f"killed-{planner}-{episode}"
            if not marker.exists():
                marker.write_text(str(os.getpid()))
                os.kill(os.getpid(), signal.SIGKILL)
        return super().make_env(options, episode, seed, planner)


KILL_ONCE = KillOncePoacher()
KILL_ONCE_PATH = "sweep_helpers:KILL_ONCE"
KILL_ONCE_TASKS = f"poacher-kill={KILL_ONCE_PATH}"


def without_timing(record: dict) -> dict:
    """An episodes.jsonl line without what depends on the clock."""
    out = {k: v for k, v in record.items() if k not in ("elapsed_s", "decision_s")}
    if isinstance(out.get("llm"), dict):
        out["llm"] = {k: v for k, v in out["llm"].items() if k != "latency_s"}
    return out


def episode_lines(folder: Path) -> list[dict]:
    """Every episodes.jsonl line of a run folder, without timing, sorted by planner/episode."""
    path = folder / "episodes.jsonl"
    lines = [json.loads(x) for x in path.read_text().splitlines()] if path.exists() else []
    return sorted((without_timing(x) for x in lines), key=lambda r: (r["planner"], r["episode"]))


def summary_rows(folder: Path) -> list[dict]:
    """A run folder's summary.json rows without timing."""
    data = json.loads((folder / "summary.json").read_text())
    rows = []
    for row in data["summaries"]:
        row = dict(row)
        row["llm"] = {k: v for k, v in row["llm"].items() if k != "latency_s"}
        rows.append(row)
    return rows


def history_without_timing(folder: Path) -> list[dict]:
    """A tuning run's history.json without timing fields."""
    history = json.loads((folder / "history.json").read_text())
    out = []
    for record in history:
        record = {k: v for k, v in record.items() if k != "timing"}
        record["solve"] = {k: v for k, v in record["solve"].items() if k != "solve_ms"}
        out.append(record)
    return out


def ask_and_report(handle: Any, item: int) -> tuple[int, int]:
    """One structured call through a worker's client; (this process, backends it built)."""
    from gamellm.sweep import worker

    schema = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}
    handle.complete([{"role": "user", "content": f"item {item}"}], schema=schema)
    return os.getpid(), worker.BUILT[handle.spec]


def worker_env(**extra: str) -> dict[str, str]:
    """The environment of a `gamellm` subprocess or a Ray worker: these sources first, the
    helpers importable, the test tasks known."""
    path = os.pathsep.join(p for p in (str(SRC), str(HERE), os.environ.get("PYTHONPATH")) if p)
    env = {k: v for k, v in os.environ.items() if k != "GAMELLM_MODEL"}
    env.update(
        PYTHONPATH=path, MPLBACKEND="Agg", GAMELLM_TASKS="poacher-kill=sweep_helpers:KILL_ONCE"
    )
    env.update(extra)
    return env
