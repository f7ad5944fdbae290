"""A loopback OpenAI-compatible chat server with no model behind it, and a many-threaded caller.

For checking call limits and server outages without a model: the server answers every chat
completion with a `null:first` answer to the request's JSON schema after `delay_s`, and counts
how many requests it serves at once. `with LoopbackServer() as server: call_many(server.url, …)`.
"""

from __future__ import annotations

import json
import os
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from types import TracebackType
from typing import Any

from gamellm.llm.backends.null import NullBackend
from gamellm.llm.types import SamplingParams

_CALL_SCHEMA = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}


class LoopbackServer:
    """Serves on 127.0.0.1 (`port=0`: any free port) until closed; `max_requests` bounds it
    (later requests get HTTP 503). `requests`, `in_flight` and `max_in_flight` count what it
    served; reset `max_in_flight` between measurements."""

    def __init__(self, delay_s: float = 0.05, max_requests: int = 2000, port: int = 0) -> None:
        self.delay_s = delay_s
        self.max_requests = max_requests
        self.requests = 0
        self.in_flight = 0
        self.max_in_flight = 0
        self._lock = threading.Lock()
        self._null = NullBackend("first")
        self._httpd = ThreadingHTTPServer(("127.0.0.1", port), self._handler())
        self._httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self._httpd.server_address[1]}/v1"
        # a 0.05 s poll: close() returns at once, not after serve_forever's default 0.5 s
        self._thread = threading.Thread(
            target=self._httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        )
        self._started = False

    def _handler(self) -> type[BaseHTTPRequestHandler]:
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: Any) -> None:
                pass

            def do_POST(self) -> None:
                length = int(self.headers.get("Content-Length", 0))
                body = json.loads(self.rfile.read(length) or b"{}")
                with server._lock:
                    server.requests += 1
                    over = server.requests > server.max_requests
                    server.in_flight += 1
                    server.max_in_flight = max(server.max_in_flight, server.in_flight)
                # a request leaves the count once its answer is ready, before it is written: a
                # client that got its answer may send the next request before this thread would
                # get round to a decrement after the write, and that is not an overlap
                try:
                    if over:
                        status, payload = 503, {"error": {"message": "request bound reached"}}
                    else:
                        time.sleep(server.delay_s)
                        status, payload = 200, server.completion(body)
                finally:
                    with server._lock:
                        server.in_flight -= 1
                self._send(status, payload)

            def _send(self, status: int, payload: dict[str, Any]) -> None:
                data = json.dumps(payload).encode()
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        return Handler

    def completion(self, body: dict[str, Any]) -> dict[str, Any]:
        """The chat-completion response to one request body."""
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

    def start(self) -> LoopbackServer:
        """Begin serving (once)."""
        if not self._started:
            self._started = True
            self._thread.start()
        return self

    def close(self) -> None:
        """Stop serving and free the port."""
        if self._started:
            self._httpd.shutdown()
        self._httpd.server_close()

    def __enter__(self) -> LoopbackServer:
        return self.start()

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()


def call_many(url: str, limiter: Any, threads: int, calls: int, timeout_s: float = 120) -> int:
    """`threads` threads, each making `calls` structured calls through one client of the server
    at `url` under `limiter` (None: unlimited); how many answers came back. Importable by worker
    processes, so a Ray task can run it."""
    from gamellm.llm import make_client

    client = make_client(f"openai:loopback@{url}", cache=False, timeout=20, max_attempts=2)
    client.limiter = limiter
    answers: list[Any] = []

    def work(k: int) -> None:
        for i in range(calls):
            messages = [{"role": "user", "content": f"caller {os.getpid()} {k} {i}"}]
            answers.append(client.complete(messages, schema=_CALL_SCHEMA).data)

    pool = [threading.Thread(target=work, args=(k,)) for k in range(threads)]
    for thread in pool:
        thread.start()
    for thread in pool:
        thread.join(timeout=timeout_s)
    return len(answers)
