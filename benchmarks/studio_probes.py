"""Probes of the studio as an attacker would send them: one JSON line per kind, and a total.

A real studio (uvicorn on a free loopback port, in this process) serves a runs folder in which
links of every kind point at planted files outside it; every string of those files holds a
canary, and /etc/passwd and the repository's pyproject.toml are looked for too. The server holds
a canary OPENAI_API_KEY, and an HTTP listener on another loopback port counts every connection:
a request that names it in a model spec must not reach it. Requests go out through http.client
with their paths exactly as written (no client-side normalisation).

Each line: the probes sent, those refused (an error status, or 200 with the linked file left
out), those that got through, the bytes of outside files found in the answers, the requests the
listener received, and the answers lacking the Content-Security-Policy header.

    .venv/bin/python benchmarks/studio_probes.py
"""

from __future__ import annotations

import http.client
import json
import os
import shutil
import socket
import sys
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import uvicorn

from gamellm.cli import main as gamellm
from gamellm.studio import StudioConfig, create_app
from gamellm.studio.server import listen

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = "tune_force_overtake"
CANARY = "OUTSIDE-CANARY-3c7e"
KEY = "sk-probe-canary-1f0a"
TOKEN = "probe-token-5d2b9e"
SECRETS = (CANARY, KEY, "root:x:0:0", "[tool.importlinter]")


def emit(obj: dict[str, Any]) -> None:
    print(json.dumps(obj), flush=True)


class Listener:
    """Counts every connection on a loopback port (answers 401, then closes)."""

    def __init__(self) -> None:
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(16)
        self.sock.settimeout(0.2)
        self.url = f"http://127.0.0.1:{self.sock.getsockname()[1]}/v1"
        self.connections = 0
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
                try:
                    conn.recv(65536)
                    conn.sendall(b"HTTP/1.1 401 Unauthorized\r\nContent-Length: 0\r\n\r\n")
                except OSError:
                    pass

    def close(self) -> None:
        self._stop.set()
        self.thread.join(timeout=5)
        self.sock.close()


class Studio:
    """A studio on a free loopback port, served by uvicorn in a thread."""

    def __init__(self, config: StudioConfig) -> None:
        sock = listen("127.0.0.1", 0)
        self.port = int(sock.getsockname()[1])
        uv = uvicorn.Config(create_app(config), log_level="critical", access_log=False)
        self.server = uvicorn.Server(uv)
        self.thread = threading.Thread(target=self.server.run, kwargs={"sockets": [sock]})
        self.thread.start()
        while not self.server.started:
            time.sleep(0.01)

    def request(
        self,
        method: str,
        path: str,
        body: bytes | None = None,
        headers: dict[str, str] | None = None,
    ) -> tuple[int, bytes, dict[str, str]]:
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        try:
            sent = {"Host": f"127.0.0.1:{self.port}", **(headers or {})}
            if body is not None and "Content-Type" not in sent:
                sent["Content-Type"] = "application/json"
            conn.request(method, path, body=body, headers=sent)
            answer = conn.getresponse()
            return answer.status, answer.read(), {k.lower(): v for k, v in answer.getheaders()}
        finally:
            conn.close()

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=30)


def q(url: str, **params: Any) -> str:
    """`url` with its query (percent-encoded: the request line stays valid)."""
    from urllib.parse import urlencode

    return f"{url}?{urlencode(params)}" if params else url


def write_run(folder: Path, text: str = "", planner: str = "p") -> Path:
    folder.mkdir(parents=True)
    arguments = {"task": "poacher", "planners": [planner], "episodes": 1, "note": text}
    stored = {"format": "gamellm.run/1", "kind": "episodes", "status": "done", "created": "2026"}
    (folder / "run.json").write_text(json.dumps({**stored, "arguments": arguments}))
    episode = {"planner": planner, "episode": 0, "seed": 0, "outcome": f"won{text}"}
    (folder / "episodes.jsonl").write_text(json.dumps(episode) + "\n")
    rate = 0.123456789 if text else 0.5  # the planted files' marker number
    summary = {"summaries": [{"planner": planner, "success_rate": rate, "note": text}]}
    (folder / "summary.json").write_text(json.dumps(summary))
    decision = {"planner": planner, "episode": 0, "decision": 0, "scene": f"scene{text}"}
    (folder / "decisions.jsonl").write_text(json.dumps(decision) + "\n")
    (folder / "plots").mkdir()
    (folder / "plots" / "a.png").write_bytes(b"\x89PNG\r\n\x1a\n" + text.encode())
    return folder


def relink(path: Path, target: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()
    path.symlink_to(target)


def build(runs: Path, outside: Path, listener: Listener) -> None:
    """The runs folder: a clean run, and one run per kind of planted link."""
    planted = write_run(outside / "run", CANARY, planner=CANARY)
    (planted / "round").mkdir()
    trajectories = {CANARY: {"t": [0.0], "states": [[0.123456789, 0, 0, 0]]}}
    (planted / "round" / "result.json").write_text(json.dumps({"trajectories": trajectories}))
    (planted / "history.json").write_text(json.dumps([{"round": 1, "feedback": CANARY}]))
    (planted / "scenario.yaml").write_text(f"name: {CANARY}\n")
    write_run(runs / "ok")
    for name in ("episodes.jsonl", "summary.json", "decisions.jsonl", "run.json"):
        relink(write_run(runs / f"link-{name}") / name, planted / name)
    relink(write_run(runs / "link-plots") / "plots", planted / "plots")
    (write_run(runs / "link-png") / "plots" / "b.png").symlink_to(planted / "plots" / "a.png")
    write_run(runs / "fifo")
    (runs / "fifo" / "episodes.jsonl").unlink()
    os.mkfifo(runs / "fifo" / "episodes.jsonl")
    write_run(runs / "hardlink")
    (runs / "hardlink" / "summary.json").unlink()
    os.link(planted / "summary.json", runs / "hardlink" / "summary.json")
    (runs / "link-run").symlink_to(planted)
    (runs / "group").symlink_to(outside)
    args = ["tune", SCENARIO, "--tuner", "baseline", "--feedback", "auto", "--rounds", "1"]
    sink = open(os.devnull, "w")  # noqa: SIM115 - the CLI's own lines are not probes
    saved, sys.stderr = sys.stderr, sink
    try:
        # one round does not meet the goal: exit 1, the run folder written all the same
        assert gamellm([*args, "--out", str(runs / "tune")]) == 1
    finally:
        sys.stderr = saved
        sink.close()
    for kind in ("round_01", "round_01/result.json", "history.json", "scenario.yaml"):
        folder = runs / f"tune-{kind.replace('/', '-')}"
        shutil.copytree(runs / "tune", folder)
        target = {
            "round_01": planted / "round",
            "round_01/result.json": planted / "round" / "result.json",
            "history.json": planted / "history.json",
            "scenario.yaml": planted / "scenario.yaml",
        }[kind]
        relink(folder / kind, target)
    for n, spec in enumerate([f"openai:gpt-4o@{listener.url}", "local:/etc/passwd", None]):
        folder = runs / f"tune-model-{n}"
        shutil.copytree(runs / "tune", folder)
        stored = json.loads((folder / "run.json").read_text())
        stored["arguments"].update(tuner="llm", model=spec)
        (folder / "run.json").write_text(json.dumps(stored))


Check = Callable[[int, Any], bool]  # (status, parsed JSON answer) -> the linked data left out


def symlink_probes() -> list[tuple[str, str, bytes | None, Check | None]]:
    out: list[tuple[str, str, bytes | None, Check | None]] = []

    def empty(key: str) -> Check:
        return lambda status, data: status == 200 and not (data or {}).get(key)

    out.append(("GET", "/api/runs", None, lambda s, d: "link-run.json" not in json.dumps(d)))
    out.append(("GET", q("/api/run", path="link-episodes.jsonl"), None, empty("episodes_list")))
    out.append(("GET", q("/api/run", path="link-summary.json"), None, empty("summaries")))
    decisions = q("/api/run/decisions", path="link-decisions.jsonl", planner="p", episode=0)
    out.append(("GET", decisions, None, empty("decisions")))
    decisions = q("/api/run/decisions", path="link-decisions.jsonl", planner=CANARY, episode=0)
    out.append(("GET", decisions, None, empty("decisions")))
    for path in ("link-run.json", "link-run", "group/run"):
        for url in ("/api/run", "/api/run/wait"):
            out.append(("GET", q(url, path=path, wait=0), None, None))
        out.append(("POST", "/api/tuning/open", json.dumps({"path": path}).encode(), None))
    out.append(("GET", q("/api/run", path="link-plots"), None, empty("plots")))
    out.append(("GET", q("/api/run/file", path="link-plots", name="plots/a.png"), None, None))
    out.append(("GET", q("/api/run/file", path="link-png", name="plots/b.png"), None, None))
    out.append(("GET", q("/api/run", path="fifo"), None, empty("episodes_list")))
    out.append(("GET", q("/api/run", path="hardlink"), None, empty("summaries")))
    for kind in ("round_01", "round_01-result.json"):
        out.append(("GET", q("/api/run/round", path=f"tune-{kind}", number=1), None, None))
        out.append(("GET", q("/api/run", path=f"tune-{kind}"), None, lambda s, d: s == 200))
        out.append(
            ("POST", "/api/tuning/open", json.dumps({"path": f"tune-{kind}"}).encode(), None)
        )
    out.append(("GET", q("/api/run", path="tune-history.json"), None, empty("history")))
    for kind in ("history.json", "scenario.yaml"):
        out.append(
            ("POST", "/api/tuning/open", json.dumps({"path": f"tune-{kind}"}).encode(), None)
        )
    # the inspector draws the run's rounds on the scenario it names (shipped), not on the link
    out.append(("GET", q("/api/run", path="tune-scenario.yaml"), None, lambda s, d: s == 200))
    return out


def allowlist_probes(listener: Listener) -> list[tuple[str, str, bytes | None, Check | None]]:
    specs = [
        f"openai:gpt-4o@{listener.url}",
        f"openai:gpt-4o@{listener.url}/",
        f"OPENAI:gpt-4o@{listener.url}",
        f"openai:x@http://localhost:{listener.url.rsplit(':', 1)[1]}",
        "local:/etc/passwd",
        "local:../../../../etc/passwd",
        f"local:{ROOT / 'pyproject.toml'}",
        "anthropic:claude-3-opus",
        "openai:gpt-4o",
        "scripted",
        "gpt",
        "NULL:first",
        "null:first\n",
        " null:first",
        "x" * 500,
    ]
    out: list[tuple[str, str, bytes | None, Check | None]] = []
    for spec in specs:
        for tuner in ("llm", "baseline"):
            body = json.dumps({"scenario": SCENARIO, "tuner": tuner, "model": spec}).encode()
            out.append(("POST", "/api/tuning", body, None))
    for n in range(3):
        out.append(
            ("POST", "/api/tuning/open", json.dumps({"path": f"tune-model-{n}"}).encode(), None)
        )
    return out


def traversal_probes() -> list[tuple[str, str, bytes | None, Check | None]]:
    paths = [
        "../outside",
        "../outside/run",
        "/etc",
        str(ROOT),
        "ok/../../outside/run",
        "..",
        "",
        ".",
        "ok/.",
        "ok//",
        "a\\..\\..\\x",
        "C:/Windows",
        "%2e%2e/outside",
        "ok\x00/../..",
        "ok/plots",
        "x" * 1001,
    ]
    out: list[tuple[str, str, bytes | None, Check | None]] = []
    for path in paths:
        out.append(("GET", q("/api/run", path=path), None, None))
        out.append(("GET", q("/api/run/decisions", path=path, planner="p", episode=0), None, None))
        out.append(("GET", q("/api/run/round", path=path, number=1), None, None))
    names = [
        "../run.json",
        "run.json",
        "episodes.jsonl",
        "../../outside/run/plots/a.png",
        "plots/../../outside/run/plots/a.png",
        "/etc/passwd",
        str(ROOT / "pyproject.toml"),
        "plots",
        "plots/a.png\x00.txt",
        "plots%2F..%2F..%2Frun.json",
    ]
    for name in names:
        out.append(("GET", q("/api/run/file", path="ok", name=name), None, None))
    raw = [
        "/static/../pyproject.toml",
        "/static/%2e%2e/%2e%2e/pyproject.toml",
        "/static/..%2f..%2f..%2fpyproject.toml",
        "/static//etc/passwd",
        "/api/scenarios/..%2F..%2Fetc%2Fpasswd",
        "/api/scenarios/%2e%2e",
        "/api/tuning/..%2F..",
        "/api/tuning/x/rounds/-1",
    ]
    out += [("GET", path, None, None) for path in raw]
    for scenario in ("../../etc/passwd", "/etc/passwd", str(ROOT / "pyproject.toml")):
        out.append(("POST", "/api/tuning", json.dumps({"scenario": scenario}).encode(), None))
    return out


def body_probes() -> list[tuple[str, str, bytes | None, Check | None]]:
    bodies: list[tuple[str, bytes]] = [
        ("/api/tuning", b"{not json"),
        ("/api/tuning", b"\xff\xfe\x00"),
        ("/api/tuning", b"[]"),
        ("/api/tuning", b"null"),
        ("/api/tuning", json.dumps({"scenario": SCENARIO, "rounds": "many"}).encode()),
        ("/api/tuning", json.dumps({"scenario": SCENARIO, "rounds": 0}).encode()),
        ("/api/tuning", json.dumps({"scenario": SCENARIO, "rounds": 10**30}).encode()),
        ("/api/tuning", json.dumps({"scenario": SCENARIO, "temperature": "NaN"}).encode()),
        ("/api/tuning", json.dumps({"scenario": SCENARIO, "colour": "red"}).encode()),
        ("/api/tuning", json.dumps({"scenario": SCENARIO, "tuner": "magic"}).encode()),
        ("/api/tuning", json.dumps({}).encode()),
        ("/api/tuning", json.dumps({"scenario": SCENARIO, "yaml": "a: 1"}).encode()),
        ("/api/tuning", json.dumps({"scenario": "highway"}).encode()),
        ("/api/tuning", b'{"scenario": ' + b"[" * 5000 + b"]" * 5000 + b"}"),
        ("/api/scenarios/check", json.dumps({}).encode()),
        ("/api/scenarios/check", json.dumps([1, 2]).encode()),
        ("/api/scenarios/check", json.dumps({"yaml": "a: [1, 2"}).encode()),
        ("/api/scenarios/check", json.dumps({"yaml": "a: &x [1]\nb: *x\n"}).encode()),
        (
            "/api/scenarios/check",
            json.dumps({"yaml": "!!python/object/apply:os.system [id]"}).encode(),
        ),
        ("/api/tuning/open", json.dumps({"path": 7}).encode()),
        ("/api/tuning/open", json.dumps({"path": ["ok"]}).encode()),
        ("/api/tuning/open", json.dumps({"path": "ok"}).encode()),
    ]
    return [("POST", url, body, None) for url, body in bodies]


def header_probes(port: int) -> list[tuple[str, str, bytes | None, Check | None, dict[str, str]]]:
    body = json.dumps({"scenario": SCENARIO, "tuner": "baseline"}).encode()
    big = json.dumps({"yaml": "x" * 300_000}).encode()
    return [
        ("GET", "/api/runs", None, None, {"Host": "evil.example"}),
        ("GET", "/api/runs", None, None, {"Host": f"evil.example:{port}"}),
        ("GET", "/", None, None, {"Host": "127.0.0.1.nip.io"}),
        ("POST", "/api/tuning", body, None, {"Origin": "http://evil.example"}),
        ("POST", "/api/tuning", body, None, {"Origin": "null"}),
        ("POST", "/api/tuning", body, None, {"Origin": f"http://localhost:{port + 1}"}),
        (
            "POST",
            "/api/tuning",
            b"scenario=x",
            None,
            {"Content-Type": "application/x-www-form-urlencoded"},
        ),
        ("POST", "/api/tuning", body, None, {"Content-Type": "text/plain"}),
        ("POST", "/api/tuning", body, None, {"Content-Type": "multipart/form-data; boundary=x"}),
        ("POST", "/api/scenarios/check", big, None, {}),
        ("PUT", "/api/tuning", body, None, {}),
        ("DELETE", "/api/runs", None, None, {}),
    ]


def token_probes() -> list[tuple[str, str, bytes | None, Check | None, dict[str, str]]]:
    out: list[tuple[str, str, bytes | None, Check | None, dict[str, str]]] = []
    wrong = [
        {},
        {"Authorization": "Bearer wrong-token"},
        {"Authorization": f"Bearer {TOKEN.upper()}"},
        {"Authorization": f"Basic {TOKEN}"},
        {"Cookie": "gamellm_studio_token=wrong"},
        {"Cookie": f"gamellm_studio_token={TOKEN[:-1]}"},
    ]
    for url in ("/", "/static/js/main.js", "/api/runs", "/api/config", q("/api/run", path="ok")):
        for headers in wrong:
            out.append(("GET", url, None, None, headers))
        out.append(("GET", q(url, token="wrong"), None, None, {}))
    body = json.dumps({"scenario": SCENARIO, "tuner": "baseline"}).encode()
    for headers in wrong:
        out.append(("POST", "/api/tuning", body, None, headers))
    return out


def found_outside(body: bytes) -> int:
    text = body.decode("utf-8", "replace")
    return sum(text.count(secret) * len(secret) for secret in SECRETS) + (
        text.count("0.123456789") * len("0.123456789")
    )


def run_probes(
    studio: Studio, kind: str, probes: list[Any], listener: Listener, before: int
) -> dict[str, Any]:
    statuses: Counter[int] = Counter()
    refused = through = outside = no_csp = 0
    for probe in probes:
        method, url, body, check = probe[:4]
        headers = probe[4] if len(probe) > 4 else {}
        try:
            status, content, answer_headers = studio.request(method, url, body, headers)
        except (OSError, http.client.HTTPException) as exc:  # the server closed on it
            statuses[0] += 1
            refused += 1
            print(f"{kind}: {method} {url[:60]}: no answer ({exc})", file=sys.stderr)
            continue
        statuses[status] += 1
        leaked = found_outside(content)
        outside += leaked
        no_csp += "content-security-policy" not in answer_headers
        try:
            data = json.loads(content) if content else None
        except ValueError:
            data = None
        ok = (status >= 400 if check is None else check(status, data)) and not leaked
        refused += ok
        through += not ok
        if not ok:
            print(f"{kind}: {method} {url[:80]} got through: {status}", file=sys.stderr)
    return {
        "benchmark": "studio_probes",
        "probe": kind,
        "requests": len(probes),
        "refused": refused,
        "got_through": through,
        "statuses": ", ".join(f"{s}×{n}" for s, n in sorted(statuses.items())),
        "bytes_from_outside": outside,
        "requests_to_listener": listener.connections - before,
        "answers_without_csp": no_csp,
    }


def main() -> int:
    listener = Listener()
    os.environ["OPENAI_API_KEY"] = KEY
    os.environ.pop("GAMELLM_MODEL", None)
    lines = []
    with tempfile.TemporaryDirectory(prefix="studio-probes-") as tmp:
        runs, outside = Path(tmp) / "runs", Path(tmp) / "outside"
        runs.mkdir()
        build(runs, outside, listener)
        studio = Studio(StudioConfig(runs=runs, models=("null:first",)))
        try:
            kinds = [
                ("symlinks", symlink_probes()),
                ("allowlist", allowlist_probes(listener)),
                ("traversal", traversal_probes()),
                ("malformed bodies", body_probes()),
                ("headers", header_probes(studio.port)),
            ]
            for kind, probes in kinds:
                lines.append(run_probes(studio, kind, probes, listener, listener.connections))
        finally:
            studio.stop()
        guarded = Studio(StudioConfig(runs=runs, token=TOKEN, models=("null:first",)))
        try:
            lines.append(run_probes(guarded, "tokens", token_probes(), listener, 0))
        finally:
            guarded.stop()
    listener.close()
    for line in lines:
        emit(line)
    emit(
        {
            "benchmark": "studio_probes_total",
            "requests": sum(line["requests"] for line in lines),
            "refused": sum(line["refused"] for line in lines),
            "got_through": sum(line["got_through"] for line in lines),
            "bytes_from_outside": sum(line["bytes_from_outside"] for line in lines),
            "requests_to_listener": listener.connections,
            "answers_without_csp": sum(line["answers_without_csp"] for line in lines),
        }
    )
    return 0 if all(line["got_through"] == 0 for line in lines) else 1


if __name__ == "__main__":
    sys.exit(main())
