"""The optional anthropic backend against a loopback server speaking the Messages API."""

from __future__ import annotations

import importlib.util
import json
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from gamellm.llm import LLMConfigError, LLMUnavailableError, make_client

# the package is found, not imported, at collection: importing it takes seconds, and the backend
# imports it when a test makes a client
pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("anthropic") is None, reason="the extra gamellm[anthropic]"
)

SCHEMA = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}
ASK = [{"role": "system", "content": "Be brief."}, {"role": "user", "content": "Give a."}]


def message(content: list[dict], stop: str = "tool_use") -> dict:
    return {
        "id": "msg_1",
        "type": "message",
        "role": "assistant",
        "model": "claude-test",
        "content": content,
        "stop_reason": stop,
        "stop_sequence": None,
        "usage": {"input_tokens": 11, "output_tokens": 4},
    }


class MessagesServer:
    """Answers POST /v1/messages with scripted (status, headers, body) triples, in order."""

    def __init__(self, answers: list[tuple[int, dict, dict]]) -> None:
        self.answers = answers
        self.requests: list[dict] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                outer.requests.append({"body": body, "key": self.headers.get("x-api-key")})
                status, headers, payload = outer.answers[
                    min(len(outer.requests), len(outer.answers)) - 1
                ]
                data = json.dumps(payload).encode()
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                for key, value in headers.items():
                    self.send_header(key, value)
                self.end_headers()
                self.wfile.write(data)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}"
        threading.Thread(
            target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        ).start()  # a 0.05 s poll: shutdown() returns at once, not after the default 0.5 s

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture
def server_with(monkeypatch, tmp_path):
    monkeypatch.setenv("ANTHROPIC_API_KEY", "sk-ant-test-0123456789")
    monkeypatch.setenv("GAMELLM_CACHE_DIR", str(tmp_path))
    started: list[MessagesServer] = []

    def start(*answers):
        server = MessagesServer(list(answers))
        started.append(server)
        monkeypatch.setenv("ANTHROPIC_BASE_URL", server.url)
        return server

    yield start
    for server in started:
        server.close()


def client(**options):
    return make_client("anthropic:claude-test", cache=False, base_delay=0.001, **options)


@pytest.mark.slow
def test_schema_is_forced_as_a_tool_and_its_input_is_the_answer(server_with):
    tool = {"type": "tool_use", "id": "t1", "name": "answer", "input": {"a": 3}}
    server = server_with((200, {}, message([tool])))
    resp = client().complete(ASK, schema=SCHEMA)
    assert resp.data == {"a": 3} and resp.prompt_tokens == 11 and resp.completion_tokens == 4
    body = server.requests[0]["body"]
    assert body["tool_choice"] == {"type": "tool", "name": "answer"}
    assert body["tools"][0]["input_schema"] == SCHEMA
    assert body["system"] == "Be brief." and [m["role"] for m in body["messages"]] == ["user"]
    assert "top_p" not in body


@pytest.mark.slow
def test_overloaded_then_ok_and_auth_failure(server_with):
    tool = {"type": "tool_use", "id": "t1", "name": "answer", "input": {"a": 1}}
    busy = {"type": "error", "error": {"type": "overloaded_error", "message": "busy"}}
    sleeps: list[float] = []
    server_with((529, {"retry-after": "1"}, busy), (200, {}, message([tool])))
    assert client(sleep=sleeps.append).complete(ASK, schema=SCHEMA).data == {"a": 1}
    assert sleeps == [1.0]

    denied = {"type": "error", "error": {"type": "authentication_error", "message": "bad key"}}
    server_with((401, {}, denied))
    with pytest.raises(LLMConfigError, match="ANTHROPIC_API_KEY"):
        client().complete(ASK, schema=SCHEMA)


def test_persistent_500_is_bounded(server_with):
    boom = {"type": "error", "error": {"type": "api_error", "message": "boom"}}
    server = server_with((500, {}, boom))
    with pytest.raises(LLMUnavailableError, match="sent the request 3 times"):
        client(max_attempts=3, sleep=lambda s: None).complete(ASK, schema=SCHEMA)
    assert len(server.requests) == 3


def test_missing_key_names_the_variable(monkeypatch):
    monkeypatch.delenv("ANTHROPIC_API_KEY", raising=False)
    with pytest.raises(LLMConfigError, match="ANTHROPIC_API_KEY"):
        make_client("anthropic:claude-test")
