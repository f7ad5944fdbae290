"""The models the page may use are fixed when the studio starts (issue 22): `--model` specs, the
null models and the baseline tuner. A request naming any other spec gets 403 with one line, and
nothing is contacted or opened: a real HTTP listener on 127.0.0.1 must see no connection."""

from __future__ import annotations

import json
import shutil
import socket
import threading
from pathlib import Path
from typing import Any

import pytest
from starlette.testclient import TestClient
from studio_helpers import BASE_URL, SCENARIO, settle

from gamellm.cli import main
from gamellm.studio import StudioConfig, create_app
from gamellm.studio.config import default_client_factory

KEY = "sk-canary-key-9d2c"  # what the server holds as OPENAI_API_KEY


class Listener:
    """An HTTP listener on a free loopback port, in a thread: it records every connection and
    request head, and answers each request 401 (so that a client that calls it stops soon)."""

    def __init__(self) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.url = f"http://127.0.0.1:{self.port}/v1"
        self.connections = 0
        self.heads: list[str] = []
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        while not self._stop.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            self.connections += 1
            with conn:
                conn.settimeout(5)
                data = b""
                try:
                    while b"\r\n\r\n" not in data:
                        chunk = conn.recv(65536)
                        if not chunk:
                            break
                        data += chunk
                    self.heads.append(data.split(b"\r\n\r\n")[0].decode("latin-1"))
                    body = b'{"error": {"message": "no", "type": "invalid_request_error"}}'
                    conn.sendall(
                        b"HTTP/1.1 401 Unauthorized\r\nContent-Type: application/json\r\n"
                        + f"Content-Length: {len(body)}\r\nConnection: close\r\n\r\n".encode()
                        + body
                    )
                except OSError:
                    pass

    def close(self) -> None:
        self._stop.set()
        self.thread.join(timeout=5)
        self.sock.close()


def studio(runs: Path, **config: Any) -> TestClient:
    """A test client of a studio over `runs` started with `config` (its --model flags)."""
    return TestClient(create_app(StudioConfig(runs=runs, **config)), base_url=BASE_URL)


@pytest.fixture
def listener():
    server = Listener()
    yield server
    server.close()


@pytest.fixture
def recorded(monkeypatch):
    """The real client factory, recording every spec it was asked for."""
    monkeypatch.setenv("OPENAI_API_KEY", KEY)
    monkeypatch.delenv("GAMELLM_MODEL", raising=False)
    calls: list[Any] = []

    def factory(spec: str | None, run_dir: Path) -> Any:
        calls.append(spec)
        return default_client_factory(spec, run_dir)

    factory.calls = calls  # type: ignore[attr-defined]
    return factory


def refused_specs(listener: Listener) -> list[str]:
    return [
        f"openai:gpt-4o@{listener.url}",
        f"openai:gpt-4o@{listener.url}/",
        f"OPENAI:gpt-4o@{listener.url}",
        "local:/etc/passwd",
        "local:../../../../etc/passwd",
        "anthropic:claude-3",
        "openai:gpt-4o",
        "scripted",
        "gpt",
        "NULL:first",
        "null:first\n",
        "x" * 400,
    ]


def test_a_spec_not_offered_gets_403_and_nothing_is_contacted(runs, listener, recorded):
    with studio(runs, client_factory=recorded) as client:
        offered = client.get("/api/config").json()["models"]
        assert offered == ["local", "null:first", "null:random"]
        for spec in refused_specs(listener):
            for tuner in ("llm", "baseline"):
                answer = client.post(
                    "/api/tuning", json={"scenario": SCENARIO, "tuner": tuner, "model": spec}
                )
                assert answer.status_code == 403, (spec, tuner, answer.text)
                detail = answer.json()["detail"]
                assert detail["field"] == "model" and "not offered" in detail["message"]
                assert "\n" not in detail["message"] and len(detail["message"]) < 400
        assert not any(runs.iterdir())  # no run folder was started
    assert recorded.calls == []  # no client was made: no file opened, no URL contacted
    assert listener.connections == 0 and listener.heads == []


def test_an_offered_spec_is_the_only_way_to_the_listener(runs, listener, recorded):
    """The control: the same listener does get the key when the person who started the
    studio offered it with --model (so the test above would see a leak)."""
    spec = f"openai:gpt-test@{listener.url}"
    with studio(runs, models=(spec,), client_factory=recorded) as client:
        assert client.get("/api/config").json()["models"] == [spec, "null:first", "null:random"]
        other = client.post(
            "/api/tuning", json={"scenario": SCENARIO, "model": f"openai:gpt-4o@{listener.url}"}
        )
        assert other.status_code == 403 and listener.connections == 0
        view = client.post("/api/tuning", json={"scenario": SCENARIO, "model": spec}).json()
        assert view["model"] == spec
        answer = client.post(f"/api/tuning/{view['id']}/design", json={})
        view = settle(client, answer.json())
    assert recorded.calls == [spec]
    assert listener.connections >= 1
    assert any(f"authorization: bearer {KEY}" in head.lower() for head in listener.heads)
    assert view["status"] == "failed" or view["error"]


def test_no_spec_means_the_first_offered_and_the_null_models_always_work(runs, recorded):
    with studio(runs, models=("null:random",), client_factory=recorded) as client:
        assert client.get("/api/config").json() == {
            "model": "null:random",
            "models": ["null:random", "null:first"],
            "tuners": ["llm", "baseline"],
            "runs": "runs",
        }
        view = client.post("/api/tuning", json={"scenario": SCENARIO, "tuner": "llm"}).json()
        assert view["model"] == "null:random"
        first = client.post("/api/tuning", json={"scenario": SCENARIO, "model": "null:first"})
        assert first.status_code == 201 and first.json()["model"] == "null:first"
    assert recorded.calls == ["null:random", "null:first"]


@pytest.mark.broken_run_folders  # it writes model specs no run records, 7 among them
@pytest.mark.slow
def test_a_run_tuned_with_a_model_not_offered_is_not_reopened(runs, listener, recorded):
    out = runs / "cli-run"
    args = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    assert main([*args, "--out", str(out)]) == 1  # goal not met: exit 1
    stored = json.loads((out / "run.json").read_text())
    for spec in (f"openai:gpt-4o@{listener.url}", "local:/etc/passwd", None, 7):
        stored["arguments"].update(tuner="llm", model=spec)
        (out / "run.json").write_text(json.dumps(stored))
        with studio(runs, client_factory=recorded) as client:
            answer = client.post("/api/tuning/open", json={"path": "cli-run"})
        assert answer.status_code == 403, (spec, answer.text)
        assert "does not offer" in answer.json()["detail"]["message"]
    assert recorded.calls == [] and listener.connections == 0


def test_the_command_offers_every_model_flag(monkeypatch, tmp_path, capsys):
    import gamellm.studio.server as server

    seen: dict[str, Any] = {}
    monkeypatch.setattr(server, "serve", lambda config, open_browser=False: seen.update(c=config))
    first, second = "null:first", "openai:m@http://127.0.0.1:9/v1"
    assert main(["studio", "--runs", str(tmp_path), "--model", second, "--model", first]) == 0
    assert seen["c"].offered == (second, first, "null:random")
    assert main(["studio", "--runs", str(tmp_path), "--model", "bogus:x"]) == 2
    assert "unknown backend" in capsys.readouterr().err
    shutil.rmtree(tmp_path, ignore_errors=True)
