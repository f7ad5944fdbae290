"""Security and bad input: traversal, token, Host, body size, malformed bodies, CSP, canaries."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from starlette.testclient import TestClient
from studio_helpers import SCENARIO, ScriptedModels, act, studio_client

from gamellm.studio import StudioConfig, create_app
from gamellm.studio.app import static_dir

# The studio must show hostile and malformed run folders safely: these tests write them.
pytestmark = pytest.mark.broken_run_folders

RUN = {"format": "gamellm.run/1", "kind": "episodes", "arguments": {}, "status": "done"}


def make_run(folder: Path, **extra) -> Path:
    folder.mkdir(parents=True)
    (folder / "run.json").write_text(json.dumps({**RUN, **extra}))
    (folder / "plots").mkdir()
    (folder / "plots" / "a.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    return folder


@pytest.fixture
def secured(runs, tmp_path):
    make_run(runs / "ok")
    make_run(tmp_path / "outside")  # a run folder next to --runs, not below it
    (runs / "link-out").symlink_to(tmp_path / "outside")
    (runs / "link-in").symlink_to(runs / "ok")
    (runs / "ok" / "plots" / "out.png").symlink_to(tmp_path / "outside" / "plots" / "a.png")
    (runs / "ok" / "secret.json").write_text("{}")
    with studio_client(runs, ScriptedModels()) as client:
        yield client


@pytest.mark.parametrize(
    "path",
    [
        "../outside",
        "/etc",
        "ok/../../outside",
        "link-out",
        "link-in",
        "",
        ".",
        "ok/.",
        "a\\b",
        "C:/x",
        "nope",
        "ok/plots",
    ],
)
@pytest.mark.slow
def test_run_paths_outside_the_runs_folder_are_404(secured, path):
    for url in ("/api/run", "/api/run/wait"):
        answer = secured.get(url, params={"path": path, "wait": 0})
        assert answer.status_code == 404, (url, path)
        assert answer.json()["detail"]["message"] == f"run {path!r}: not found"  # nothing more
    assert secured.post("/api/tuning/open", json={"path": path}).status_code == 404


@pytest.mark.parametrize(
    "name",
    [
        "../run.json",
        "run.json",
        "secret.json",
        "plots/../../outside/plots/a.png",
        "plots/out.png",
        "/etc/passwd",
        "plots/missing.png",
        "plots",
    ],
)
@pytest.mark.slow
def test_files_outside_a_run_or_not_images_are_404(secured, name):
    answer = secured.get("/api/run/file", params={"path": "ok", "name": name})
    assert answer.status_code == 404, name


def test_a_run_file_inside_is_served(secured):
    answer = secured.get("/api/run/file", params={"path": "ok", "name": "plots/a.png"})
    assert answer.status_code == 200 and answer.headers["x-content-type-options"] == "nosniff"


def test_a_token_is_required_on_every_request(runs):
    app = create_app(StudioConfig(runs=runs, host="0.0.0.0", token="s3cret-token"))
    with TestClient(app, base_url="http://192.0.2.10:8765", follow_redirects=False) as client:
        for url in ("/", "/static/js/main.js", "/api/runs", "/api/config"):
            answer = client.get(url)
            assert answer.status_code == 401, url
            assert "token" in answer.json()["detail"]["message"]
        assert client.get("/api/runs", headers={"Authorization": "Bearer wrong"}).status_code == 401
        assert client.post("/api/tuning", json={}).status_code == 401
        bearer = {"Authorization": "Bearer s3cret-token"}
        assert client.get("/api/runs", headers=bearer).status_code == 200
        entry = client.get("/?token=s3cret-token")
        assert entry.status_code == 303 and entry.headers["location"] == "/"
        cookie = entry.headers["set-cookie"]
        assert "HttpOnly" in cookie and "SameSite=Strict" in cookie
        # the cookie set by the redirect lets the page (and its scripts) in
        assert client.get("/").status_code == 200
        assert client.get("/static/js/main.js").status_code == 200


def test_a_loopback_server_answers_loopback_names_only(runs):
    with studio_client(runs, ScriptedModels()) as client:
        assert client.get("/api/runs").status_code == 200
        rebound = client.get("/api/runs", headers={"Host": "evil.example:8765"})
        assert rebound.status_code == 403
        assert client.get("/api/runs", headers={"Host": "localhost:8765"}).status_code == 200


def test_oversized_bodies_are_refused(runs):
    with studio_client(runs, ScriptedModels(), max_body_bytes=4096) as client:
        big = {"yaml": "x" * 5000}
        answer = client.post("/api/scenarios/check", json=big)
        assert answer.status_code == 413 and "larger than" in answer.json()["detail"]["message"]

        def chunks():
            yield b'{"yaml": "'
            for _ in range(10):
                yield b"y" * 1000
            yield b'"}'

        streamed = client.post(
            "/api/scenarios/check", content=chunks(), headers={"Content-Type": "application/json"}
        )
        assert streamed.status_code == 413
        assert client.get("/api/runs").status_code == 200  # still serving


@pytest.mark.parametrize(
    ("url", "body", "field", "words"),
    [
        ("/api/tuning", b"{not json", "body", "not valid JSON"),
        ("/api/tuning", {"scenario": SCENARIO, "rounds": "many"}, "rounds", "integer"),
        ("/api/tuning", {"scenario": SCENARIO, "rounds": 0}, "rounds", "greater than"),
        ("/api/tuning", {"scenario": SCENARIO, "colour": "red"}, "colour", "unknown field"),
        ("/api/tuning", {"scenario": SCENARIO, "tuner": "magic"}, "tuner", "llm"),
        ("/api/tuning", {"scenario": "../../etc/passwd"}, "scenario", "no shipped scenario"),
        ("/api/tuning", {}, "scenario", "shipped scenario name or YAML"),
        ("/api/tuning", {"scenario": "highway"}, "goal", "goal"),
        ("/api/scenarios/check", {}, "yaml", "required"),
        ("/api/scenarios/check", [1, 2], "body", "valid dictionary"),
        ("/api/tuning/open", {"path": 7}, "path", "string"),
    ],
)
def test_malformed_bodies_get_422_naming_the_field(client, url, body, field, words):
    if isinstance(body, bytes):
        answer = client.post(url, content=body, headers={"Content-Type": "application/json"})
    else:
        answer = client.post(url, json=body)
    assert answer.status_code == 422, answer.text
    detail = answer.json()["detail"]
    assert detail["field"] == field and words in detail["message"], detail
    assert detail["message"].startswith(field) or field == "body"


def test_action_bodies_are_checked_too(client, models):
    started = client.post("/api/tuning", json={"scenario": SCENARIO, "tuner": "baseline"})
    view = act(client, started.json(), "design", {})
    base = f"/api/tuning/{view['id']}"
    cases = [
        ("feedback", {"text": "x"}, "decision"),
        ("feedback", {"decision": "maybe"}, "decision"),
        ("feedback", {"decision": "retry", "text": 5}, "text"),
        ("edit", {"params": "all of them"}, "params"),
        ("edit", {"params": {"Blue": {}}}, "Blue"),
        ("edit", {"params": {"Red": {"w_lane": "NaN"}, "Green": {}}}, "Red.w_lane"),
        ("design", {"rounds": -1}, "rounds"),
    ]
    for action, body, field in cases:
        answer = client.post(f"{base}/{action}", json=body)
        assert answer.status_code == 422, (action, body, answer.text)
        assert answer.json()["detail"]["field"] == field, (action, body, answer.json())
    assert "Blue: unknown player" in client.post(f"{base}/edit", json=cases[4][1]).text


def test_writes_must_be_json_from_this_origin(client):
    form = client.post(
        "/api/tuning",
        content=b"scenario=tune_force_overtake",
        headers={"Content-Type": "application/x-www-form-urlencoded"},
    )
    assert form.status_code == 415
    plain = client.post("/api/tuning", content=b"{}", headers={"Content-Type": "text/plain"})
    assert plain.status_code == 415
    other = client.post(
        "/api/tuning", json={"scenario": SCENARIO}, headers={"Origin": "http://evil.example"}
    )
    assert other.status_code == 403
    same = client.post(
        "/api/tuning",
        json={"scenario": SCENARIO, "tuner": "baseline"},
        headers={"Origin": "http://127.0.0.1:8765"},
    )
    assert same.status_code == 201


def test_every_answer_carries_the_content_security_policy(client):
    for url in ("/", "/static/js/main.js", "/api/runs", "/api/run?path=..%2Fx"):
        headers = client.get(url).headers
        csp = headers["content-security-policy"]
        assert "script-src 'self'" in csp and "default-src 'none'" in csp and "unsafe" not in csp
        assert headers["x-frame-options"] == "DENY"


def test_the_page_has_no_inline_script_and_never_parses_data_as_html():
    html = (static_dir() / "index.html").read_text()
    for tag in re.findall(r"<script\b[^>]*>", html):
        assert 'src="/static/' in tag, tag
    assert all(
        not body.strip() for body in re.findall(r"<script\b[^>]*>(.*?)</script>", html, re.S)
    )
    assert not re.search(r"\son[a-z]+=", html)  # no inline event handlers
    for script in (static_dir() / "js").glob("*.js"):
        code = script.read_text()
        for banned in (
            "innerHTML",
            "outerHTML",
            "insertAdjacentHTML",
            "document.write",
            "eval(",
            "new Function",
            "setTimeout('",
            'setTimeout("',
        ):
            assert banned not in code, f"{script.name}: {banned}"
        assert not re.search(r"""\bimport\s*\(?\s*['"]https?:""", code)  # nothing from outside
    assert "http" not in (static_dir() / "studio.css").read_text()


def test_model_text_is_data_never_executed(client, models, runs, tmp_path):
    """The canary: a model that answers with code and markup gets re-asked; nothing runs."""
    canary = tmp_path / "CANARY"
    code = f"__import__('os').system('touch {canary}')"
    markup = "<img src=x onerror=\"fetch('/api/tuning')\"><script>alert(1)</script>"
    models.queue([code, markup, f'{{"Red": "{markup}"}}'])
    view = client.post("/api/tuning", json={"scenario": SCENARIO}).json()
    view = act(client, view, "design", {})
    assert not canary.exists()
    assert view["status"] == "failed" and "no usable answer" in view["error"]
    assert "<script>" not in json.dumps(view["records"])
    # the raw answers are in the transcript as text, and nowhere else
    transcript = (runs / view["path"] / "transcript.jsonl").read_text()
    assert "__import__" in transcript and "onerror" in transcript


def test_raw_answers_in_a_decision_log_come_back_as_json_text(runs):
    folder = make_run(runs / "canary", arguments={"task": "poacher", "planners": ["game-llm"]})
    payload = '<img src=x onerror="window.__pwned=1">'
    decision = {
        "planner": "game-llm",
        "episode": 0,
        "seed": 0,
        "decision": 0,
        "scene": payload,
        "options": {"A": [payload, "b"], "B": ["c", "d"]},
        "chosen": {"A": payload, "B": "d"},
        "answers": [f'{payload} {{"scores": [[1, 2], [3, 4]]}}'],
        "table": {"A": [[1, 2], [3, 4]], "B": [[1, 2], [3, 4]]},
        "llm": {"calls": 1},
    }
    (folder / "decisions.jsonl").write_text(json.dumps(decision) + "\n")
    with studio_client(runs, ScriptedModels()) as client:
        answer = client.get(
            "/api/run/decisions", params={"path": "canary", "planner": "game-llm", "episode": 0}
        )
    assert answer.headers["content-type"] == "application/json"
    (back,) = answer.json()["decisions"]
    assert back["scene"] == payload and back["answers"][0].startswith(payload)
    assert back["chosen_index"] == {"A": 0, "B": 1}


def test_nothing_crashes_the_server(client):
    """After each kind of bad request the server answers the next one normally."""
    bad = [
        ("get", "/api/run", {"params": {"path": "\x00"}}),
        ("get", "/api/run/decisions", {"params": {"path": "x", "planner": "p", "episode": "-1"}}),
        ("get", "/api/tuning/zzz", {"params": {"wait": "forever"}}),
        ("get", "/api/tuning/zzz", {"params": {"wait": 1e9}}),
        ("post", "/api/scenarios/check", {"json": {"yaml": "a: [1, 2"}}),
        ("post", "/api/scenarios/check", {"json": {"yaml": "a: &x [1]\nb: *x\n"}}),
        ("get", "/api/nope", {}),
        ("get", "/static/../pyproject.toml", {}),
    ]
    for method, url, options in bad:
        answer = getattr(client, method)(url, **options)
        assert 400 <= answer.status_code < 500, (url, answer.status_code, answer.text)
        assert "Traceback" not in answer.text
        assert client.get("/api/config").status_code == 200


def test_every_error_has_the_one_shape(client):
    """Bodies the parser cannot even read, unknown addresses and methods: one line, one shape."""
    cases = [
        ("post", "/api/tuning", {"content": b"\xff\xfe\x00"}, 400, "body"),
        (
            "post",
            "/api/tuning",
            {"content": b'{"a": ' + b"[" * 5000 + b"]" * 5000 + b"}"},
            400,
            "body",
        ),
        ("get", "/api/nope", {}, 404, None),
        ("put", "/api/tuning", {"json": {}}, 405, None),
    ]
    for method, url, options, status, field in cases:
        headers = {"Content-Type": "application/json"} if "content" in options else {}
        answer = getattr(client, method)(url, headers=headers, **options)
        assert answer.status_code == status, (url, answer.text)
        detail = answer.json()["detail"]
        assert detail["field"] == field and "\n" not in detail["message"], detail
