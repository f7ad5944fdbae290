"""The openai backend against a real loopback HTTP server that misbehaves on purpose:
429 with Retry-After, 500, garbage bodies, truncated JSON, slow answers, auth and model errors.
Nothing may crash, retries stay bounded, errors say what happened."""

from __future__ import annotations

import json
import sys
import threading
import time
from collections.abc import Iterator
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from gamellm.llm import LLMConfigError, LLMOutputError, LLMUnavailableError, make_client

SCHEMA = {"type": "object", "properties": {"a": {"type": "integer"}}, "required": ["a"]}
BOUNDED = {
    "type": "object",
    "properties": {"a": {"type": "integer", "minimum": 0, "maximum": 2}},
    "required": ["a"],
}
ASK = [{"role": "user", "content": "Give a."}]
SECRET = "sk-test-SECRET-0123456789abcdef"


def completion(content: str, finish_reason: str = "stop") -> dict:
    return {
        "id": "chatcmpl-1",
        "object": "chat.completion",
        "created": 0,
        "model": "m",
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": content},
                "finish_reason": finish_reason,
            }
        ],
        "usage": {"prompt_tokens": 5, "completion_tokens": 3, "total_tokens": 8},
    }


class QuietServer(ThreadingHTTPServer):
    """A client that gave up (a timeout under test) leaves a broken pipe: expected here, so
    not printed as a traceback into the test run's output."""

    def handle_error(self, request, client_address) -> None:
        if not isinstance(sys.exc_info()[1], ConnectionError):
            super().handle_error(request, client_address)


class FaultServer:
    """Serves one scripted behaviour per request (the last one repeats); records requests."""

    def __init__(self, behaviours: list[tuple]) -> None:
        self.behaviours = list(behaviours)
        self.requests: list[dict] = []
        self.times: list[float] = []
        outer = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):  # keep test output clean
                pass

            def do_POST(self):
                length = int(self.headers.get("Content-Length", 0))
                body = json.loads(self.rfile.read(length) or b"{}")
                outer.requests.append({"body": body, "auth": self.headers.get("Authorization")})
                outer.times.append(time.monotonic())
                index = min(len(outer.requests) - 1, len(outer.behaviours) - 1)
                outer.serve(self, outer.behaviours[index])

        self.httpd = QuietServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        # a 0.05 s poll: shutdown() returns at once, not after the default 0.5 s
        self.thread = threading.Thread(
            target=self.httpd.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        )

    @staticmethod
    def _send(handler, status: int, body: bytes, ctype: str, headers=None, length=None):
        handler.send_response(status)
        handler.send_header("Content-Type", ctype)
        handler.send_header("Content-Length", str(len(body) if length is None else length))
        for key, value in (headers or {}).items():
            handler.send_header(key, value)
        handler.end_headers()
        handler.wfile.write(body)
        handler.wfile.flush()

    def serve(self, handler, behaviour: tuple) -> None:
        kind = behaviour[0]
        if kind == "ok":
            self._send(
                handler, 200, json.dumps(completion(behaviour[1])).encode(), "application/json"
            )
        elif kind == "cut_off":  # the model hit max_tokens mid-answer
            body = json.dumps(completion(behaviour[1], "length")).encode()
            self._send(handler, 200, body, "application/json")
        elif kind == "status":
            status, headers = behaviour[1], behaviour[2] if len(behaviour) > 2 else {}
            payload = {
                "error": {"message": behaviour[3] if len(behaviour) > 3 else f"err {status}"}
            }
            self._send(handler, status, json.dumps(payload).encode(), "application/json", headers)
        elif kind == "garbage":
            self._send(handler, 200, b"<html>definitely not json</html>", "text/html")
        elif kind == "garbage_json":
            self._send(handler, 200, b'{"choices": [{"mess', "application/json")
        elif kind == "cut":  # promise more bytes than sent, then hang up
            body = json.dumps(completion('{"a": 1}')).encode()
            self._send(handler, 200, body[:20], "application/json", length=len(body))
            handler.close_connection = True
        elif kind == "held":  # answer only once the test sets the event (or after a minute)
            behaviour[1].wait(60)
            self._send(
                handler, 200, json.dumps(completion('{"a": 7}')).encode(), "application/json"
            )
        else:  # pragma: no cover - test bug
            raise AssertionError(kind)

    def __enter__(self) -> FaultServer:
        self.thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


@pytest.fixture(autouse=True)
def _env(monkeypatch, tmp_path):
    monkeypatch.setenv("GAMELLM_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setenv("OPENAI_API_KEY", SECRET)
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    monkeypatch.delenv("GAMELLM_OPENAI_DIALECT", raising=False)


@pytest.fixture
def serve() -> Iterator:
    servers: list[FaultServer] = []

    def start(*behaviours: tuple) -> FaultServer:
        server = FaultServer(list(behaviours)).__enter__()
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.__exit__()


def client_for(server: FaultServer, sleeps: list[float] | None = None, **options):
    options.setdefault("max_attempts", 4)
    options.setdefault("base_delay", 0.001)
    options.setdefault("timeout", 2.0)
    record = sleeps if sleeps is not None else []
    return make_client(
        f"openai:test-model@{server.url}", cache=False, sleep=record.append, **options
    )


def test_structured_call_uses_json_schema_and_returns_data(serve):
    server = serve(("ok", '{"a": 5}'))
    client = client_for(server)
    resp = client.complete(ASK, schema=SCHEMA, seed=3)
    assert resp.data == {"a": 5} and resp.prompt_tokens == 5 and resp.completion_tokens == 3
    body = server.requests[0]["body"]
    assert body["response_format"]["type"] == "json_schema"
    assert body["response_format"]["json_schema"]["schema"] == SCHEMA
    assert body["temperature"] == 0.0 and body["top_p"] == 1.0 and body["seed"] == 3
    assert server.requests[0]["auth"] == f"Bearer {SECRET}"


def test_429_honours_retry_after_then_succeeds(serve):
    server = serve(("status", 429, {"Retry-After": "2"}), ("ok", '{"a": 1}'))
    sleeps: list[float] = []
    resp = client_for(server, sleeps).complete(ASK, schema=SCHEMA)
    assert resp.data == {"a": 1}
    assert sleeps == [2.0]


def test_500s_back_off_exponentially_and_stay_bounded(serve):
    server = serve(("status", 500))
    sleeps: list[float] = []
    client = client_for(server, sleeps, max_attempts=4, base_delay=0.1)
    with pytest.raises(LLMUnavailableError, match=r"HTTP 500.*sent the request 4 times"):
        client.complete(ASK, schema=SCHEMA)
    assert len(server.requests) == 4 and len(sleeps) == 3
    for k, delay in enumerate(sleeps):  # jitter in [0.5, 1] x 0.1 * 2^k
        assert 0.05 * 2**k <= delay <= 0.1 * 2**k
    assert client.stats.as_dict()["failures"] == 1


def test_garbage_bodies_are_retried_then_reported(serve):
    server = serve(("garbage",), ("garbage_json",), ("garbage",))
    client = client_for(server, max_attempts=3)
    with pytest.raises(LLMUnavailableError, match=r"malformed|without message content"):
        client.complete(ASK, schema=SCHEMA)
    assert len(server.requests) == 3


def test_garbage_then_good_recovers(serve):
    server = serve(("garbage",), ("ok", '{"a": 2}'))
    assert client_for(server).complete(ASK, schema=SCHEMA).data == {"a": 2}


def test_truncated_http_body_is_retried(serve):
    server = serve(("cut",), ("ok", '{"a": 3}'))
    assert client_for(server).complete(ASK, schema=SCHEMA).data == {"a": 3}
    assert len(server.requests) == 2


def test_truncated_json_content_is_reprompted_not_repaired(serve):
    server = serve(("ok", '{"a": 1'), ("ok", '{"a": 1'), ("ok", '{"a": 1'))
    client = client_for(server)
    with pytest.raises(LLMOutputError, match="truncated") as info:
        client.complete(ASK, schema=SCHEMA, retries=2)
    assert info.value.raw_text == '{"a": 1'
    assert len(server.requests) == 3
    last_messages = server.requests[-1]["body"]["messages"]
    assert "truncated" in last_messages[-1]["content"]


def test_answer_cut_off_at_max_tokens_says_so(serve):
    server = serve(("cut_off", '{"a": 12'))
    with pytest.raises(LLMOutputError, match=r"cut off at max_tokens=5") as info:
        client_for(server).complete(ASK, schema=SCHEMA, max_tokens=5, retries=1)
    assert "max_tokens=5" in server.requests[1]["body"]["messages"][-1]["content"]
    assert len(info.value.errors) == 2


def test_slow_server_times_out_with_bounded_attempts(serve):
    # The server withholds every answer until the test releases it (after the call), so the
    # only way the call can end in an error is the client's own 0.2 s timeout: a client that
    # ignored it would get the answer and the call would succeed. No wall-clock bound, which
    # a busy machine could break.
    release = threading.Event()
    server = serve(("held", release))
    client = client_for(server, max_attempts=2, timeout=0.2)
    try:
        with pytest.raises(LLMUnavailableError, match=r"no answer within 0\.2 s"):
            client.complete(ASK, schema=SCHEMA)
    finally:
        release.set()
    assert len(server.requests) == 2


def test_refused_connection_is_clear(serve):
    server = serve(("ok", "{}"))
    url = server.url
    server.__exit__()
    client = make_client(
        f"openai:m@{url}", cache=False, max_attempts=2, base_delay=0.001, sleep=lambda s: None
    )
    with pytest.raises(LLMUnavailableError, match="cannot connect"):
        client.complete(ASK, schema=SCHEMA)


def test_a_host_name_that_does_not_resolve_is_not_retried(monkeypatch):
    import socket

    looked_up: list[str] = []

    def no_such_host(host, *args, **kwargs):
        looked_up.append(host)
        raise socket.gaierror(socket.EAI_NONAME, "Name or service not known")

    monkeypatch.setattr(socket, "getaddrinfo", no_such_host)
    sleeps: list[float] = []
    client = make_client(
        "openai:m@http://no-such-host.invalid:8000/v1",
        cache=False,
        max_attempts=4,
        sleep=sleeps.append,
    )
    with pytest.raises(LLMUnavailableError, match="the host name does not resolve") as info:
        client.complete(ASK, schema=SCHEMA)
    assert "sent the request" not in str(info.value)
    assert looked_up == ["no-such-host.invalid"] and sleeps == []


def test_a_resolver_that_may_answer_later_is_retried(monkeypatch):
    import socket

    looked_up: list[str] = []

    def resolver_down(host, *args, **kwargs):
        looked_up.append(host)
        raise socket.gaierror(socket.EAI_AGAIN, "Temporary failure in name resolution")

    monkeypatch.setattr(socket, "getaddrinfo", resolver_down)
    client = make_client(
        "openai:m@http://example.invalid:8000/v1", cache=False, max_attempts=3, sleep=lambda s: 0
    )
    with pytest.raises(LLMUnavailableError, match="sent the request 3 times"):
        client.complete(ASK, schema=SCHEMA)
    assert len(looked_up) == 3


@pytest.mark.slow
def test_the_totals_line_and_the_error_count_the_same_things(serve, capsys, monkeypatch):
    from cli_run import run_cli

    server = serve(("ok", "{}"))
    url = server.url
    server.__exit__()  # a refused connection: resent, never answered
    done = run_cli(
        ["llm", "check", "--model", f"openai:m@{url}"],
        capsys,
        env={"GAMELLM_LLM_MAX_ATTEMPTS": "2"},
    )
    assert done.returncode == 1
    assert "cannot connect" in done.stderr and "(sent the request 2 times;" in done.stderr
    episodes = run_cli(
        ["poacher", "--planner", "direct-llm", "--episodes", "1", "--model", f"openai:m@{url}"],
        capsys,
        env={"GAMELLM_LLM_MAX_ATTEMPTS": "2", "MPLBACKEND": "Agg"},
    )
    assert episodes.returncode == 1
    totals = next(line for line in episodes.stderr.splitlines() if line.startswith("llm "))
    assert "1 call(s) (0 cached), 0 re-prompt(s) after an invalid answer, 1 failure(s)" in totals
    assert "(sent the request 2 times;" in episodes.stderr


def test_auth_error_fails_fast_naming_the_variable_and_hiding_the_key(serve):
    server = serve(("status", 401, {}, f"Incorrect API key provided: {SECRET}"))
    client = client_for(server)
    with pytest.raises(LLMConfigError, match="OPENAI_API_KEY") as info:
        client.complete(ASK, schema=SCHEMA)
    assert SECRET not in str(info.value)
    assert len(server.requests) == 1


def test_key_is_scrubbed_from_server_messages(serve):
    server = serve(("status", 503, {}, f"overloaded for key {SECRET}"))
    with pytest.raises(LLMUnavailableError) as info:
        client_for(server, max_attempts=2).complete(ASK, schema=SCHEMA)
    assert SECRET not in str(info.value) and "[key]" in str(info.value)


def test_unknown_model_fails_fast_naming_the_flag(serve):
    server = serve(("status", 404, {}, "model 'test-model' not found"))
    with pytest.raises(LLMConfigError, match="--model"):
        client_for(server).complete(ASK, schema=SCHEMA)
    assert len(server.requests) == 1


def test_auto_dialect_falls_back_to_llama_cpp_form_then_remembers_it(serve):
    server = serve(
        ("status", 500, {}, "response_format.type: Input should be 'text' or 'json_object'"),
        ("ok", '{"a": 4}'),
        ("ok", '{"a": 5}'),
    )
    client = client_for(server)
    assert client.complete(ASK, schema=SCHEMA).data == {"a": 4}
    assert client.complete([{"role": "user", "content": "again"}], schema=SCHEMA).data == {"a": 5}
    kinds = [r["body"]["response_format"]["type"] for r in server.requests]
    assert kinds == ["json_schema", "json_object", "json_object"]
    assert server.requests[1]["body"]["response_format"]["schema"]["required"] == ["a"]


def test_auto_dialect_ends_with_plain_text_and_schema_in_the_prompt(serve):
    server = serve(
        ("status", 400, {}, "unknown field response_format"),
        ("status", 400, {}, "unknown field response_format"),
        ("ok", 'Here: {"a": 6}'),
    )
    assert client_for(server).complete(ASK, schema=SCHEMA).data == {"a": 6}
    last = server.requests[-1]["body"]
    assert "response_format" not in last
    assert '"required":["a"]' in last["messages"][0]["content"]


def test_reasoning_model_parameter_errors_adapt_once(serve):
    server = serve(
        (
            "status",
            400,
            {},
            "Unsupported value: 'temperature' does not support 0.0 with this model",
        ),
        ("status", 400, {}, "Unsupported parameter: 'max_tokens'; use 'max_completion_tokens'"),
        ("ok", '{"a": 1}'),
    )
    assert client_for(server).complete(ASK, schema=SCHEMA).data == {"a": 1}
    last = server.requests[-1]["body"]
    assert "temperature" not in last and "top_p" not in last and "max_tokens" not in last
    assert last["max_completion_tokens"] == 1024
    assert last["response_format"]["type"] == "json_schema"


def test_other_bad_requests_are_reported_not_retried(serve):
    server = serve(("status", 400, {}, "messages: too many"))
    with pytest.raises(LLMUnavailableError, match="rejected the request: messages: too many"):
        client_for(server).complete(ASK)
    assert len(server.requests) == 1


def test_fixed_dialect_from_environment(serve, monkeypatch):
    monkeypatch.setenv("GAMELLM_OPENAI_DIALECT", "json_object")
    server = serve(("ok", '{"a": 8}'))
    assert client_for(server).complete(ASK, schema=SCHEMA).data == {"a": 8}
    assert server.requests[0]["body"]["response_format"] == {
        "type": "json_object",
        "schema": SCHEMA,
    }


def test_bad_dialect_is_a_config_error(serve, monkeypatch):
    monkeypatch.setenv("GAMELLM_OPENAI_DIALECT", "xml")
    server = serve(("ok", "{}"))
    with pytest.raises(LLMConfigError, match="GAMELLM_OPENAI_DIALECT"):
        client_for(server)


def test_base_url_from_environment(serve, monkeypatch):
    server = serve(("ok", '{"a": 9}'))
    monkeypatch.setenv("OPENAI_BASE_URL", server.url)
    client = make_client("openai:test-model", cache=False, max_attempts=1)
    assert client.complete(ASK, schema=SCHEMA).data == {"a": 9}


def test_cli_check_against_the_fault_server(serve, capsys, monkeypatch):
    from gamellm.cli import main

    server = serve(("ok", '{"sum": 5, "word": "five"}'))
    assert main(["llm", "check", "--model", f"openai:test-model@{server.url}", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] and out["schema_valid"] and out["error"] is None
    assert out["model"] == "openai:test-model" and out["completion_tokens"] == 3

    bad = serve(("ok", "no json at all"))
    assert main(["llm", "check", "--model", f"openai:test-model@{bad.url}", "--json"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert not out["ok"] and not out["schema_valid"] and out["retries"] == 2
    assert "no JSON" in out["error"]
