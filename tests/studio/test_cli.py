"""`gamellm studio`: starts, prints its URL, serves, stops cleanly on Ctrl-C; bad flags exit 2."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

import gamellm.studio.server as server
from gamellm.cli import main


@pytest.mark.slow  # a studio process started and signalled: about 3 s each
@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM])
def test_the_command_serves_and_stops_cleanly_on_ctrl_c(tmp_path, stop):
    # a process of its own: the test signals it, and the server's signal handlers live in it
    env = dict(os.environ, MPLBACKEND="Agg")
    src = Path(__file__).resolve().parents[2] / "src"
    env["PYTHONPATH"] = os.pathsep.join([str(src), env.get("PYTHONPATH", "")])
    command = [sys.executable, "-c", "import sys; from gamellm.cli import main; sys.exit(main())"]
    process = subprocess.Popen(
        [*command, "studio", "--runs", str(tmp_path / "r"), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        line = process.stdout.readline()
        assert line.startswith("gamellm studio: http://127.0.0.1:"), line
        url = line.split(": ", 1)[1].strip()
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200 and b"gamellm studio" in page.read()
        with urllib.request.urlopen(url + "api/runs", timeout=10) as listing:
            assert b'"runs":[]' in listing.read()
        process.send_signal(stop)
        code = process.wait(timeout=20)
        err = process.stderr.read()
    finally:
        if process.poll() is None:
            process.kill()
    assert code == 0, err
    assert "stopped" in err and "Traceback" not in err
    assert (tmp_path / "r").is_dir()


def test_a_non_loopback_host_gets_a_token(monkeypatch, tmp_path, capsys):
    seen = {}
    monkeypatch.setattr(server, "serve", lambda config, open_browser=False: seen.update(c=config))
    assert main(["studio", "--runs", str(tmp_path), "--host", "0.0.0.0"]) == 0
    config = seen["c"]
    assert config.token and len(config.token) >= 16 and config.allowed_hosts is None
    assert config.token in capsys.readouterr().err
    assert (
        main(["studio", "--runs", str(tmp_path), "--host", "0.0.0.0", "--token", "abcdefgh1"]) == 0
    )
    assert seen["c"].token == "abcdefgh1"
    assert main(["studio", "--runs", str(tmp_path)]) == 0
    assert seen["c"].token is None and "127.0.0.1" in seen["c"].allowed_hosts


@pytest.mark.parametrize(
    ("args", "words"),
    [(["--model", "nonsense:x"], "unknown backend"), (["--token", "short"], "at least 8")],
)
def test_bad_flags_exit_2_with_one_line(tmp_path, capsys, args, words):
    assert main(["studio", "--runs", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1


def test_a_port_out_of_range_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as stop:
        main(["studio", "--runs", str(tmp_path), "--port", "70000"])
    assert stop.value.code == 2 and "65535" in capsys.readouterr().err


def test_a_busy_port_is_one_line(tmp_path, capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        assert main(["studio", "--runs", str(tmp_path), "--port", str(port)]) == 2
    err = capsys.readouterr().err
    assert f"--port {port}: cannot listen" in err and "Traceback" not in err


def test_runs_must_be_a_folder(tmp_path, capsys):
    afile = tmp_path / "file"
    afile.write_text("")
    assert main(["studio", "--runs", str(afile)]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_missing_extra_is_named(monkeypatch, tmp_path, capsys):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "uvicorn" else real(name, *a)
    )
    assert main(["studio", "--runs", str(tmp_path)]) == 2
    assert "gamellm[studio]" in capsys.readouterr().err


def test_serve_prints_the_url_it_listens_on(monkeypatch, tmp_path):
    from io import StringIO

    from gamellm.studio import StudioConfig

    ran = {}

    class FakeServer:
        started = True

        def __init__(self, config):
            ran["config"] = config

        def run(self, sockets):
            ran["port"] = sockets[0].getsockname()[1]
            sockets[0].close()

    opened = []
    monkeypatch.setattr(server.uvicorn, "Server", FakeServer)
    monkeypatch.setattr(server.webbrowser, "open", opened.append)
    out = StringIO()
    started = time.monotonic()
    server.serve(StudioConfig(runs=tmp_path, port=0), out=out, open_browser=True)
    url = f"http://127.0.0.1:{ran['port']}/"
    assert out.getvalue() == f"gamellm studio: {url}\n"
    while not opened and time.monotonic() - started < 10:  # --open: the browser gets the URL
        time.sleep(0.01)
    assert opened == [url]


def test_an_address_that_is_not_this_machines_blames_the_host(tmp_path, capsys):
    code = main(["studio", "--runs", str(tmp_path), "--host", "999.1.1.1", "--token", "t" * 12])
    err = capsys.readouterr().err
    assert code == 2 and "--host 999.1.1.1: cannot listen" in err and "Traceback" not in err


_REAL_SERVE = server.serve


class _NoServing:
    """uvicorn.Server that serves nothing: `run` returns once the browser was asked to open the
    page (or at once when `--open` was not given), closing the socket it was handed."""

    started = True
    ran: dict = {}  # noqa: RUF012

    def __init__(self, config):
        pass

    def run(self, sockets):
        _NoServing.ran["port"] = sockets[0].getsockname()[1]
        if _NoServing.ran.get("expect_open"):
            _NoServing.ran["opened"].wait(10)
        sockets[0].close()


def _studio_without_serving(monkeypatch, argv, expect_open: bool) -> tuple[int, list[str], str]:
    """Run `gamellm studio ARGV` with nothing served; (exit code, URLs opened, the URL line
    printed)."""
    import threading
    from io import StringIO

    opened: list[str] = []
    printed = StringIO()

    def serve(config, open_browser=False):
        _REAL_SERVE(config, open_browser=open_browser, out=printed)

    monkeypatch.setattr(server, "serve", serve)
    event = threading.Event()

    def open_page(url):
        opened.append(url)
        event.set()
        return True

    _NoServing.ran = {"expect_open": expect_open, "opened": event}
    monkeypatch.setattr(server.uvicorn, "Server", _NoServing)
    monkeypatch.setattr(server.webbrowser, "open", open_page)
    previous = signal.getsignal(signal.SIGTERM)  # serve() installs its own in the main thread
    try:
        code = main(["studio", *argv])
    finally:
        signal.signal(signal.SIGTERM, previous)
    return code, opened, printed.getvalue()


def test_open_points_the_browser_at_the_url_printed(monkeypatch, tmp_path):
    code, opened, printed = _studio_without_serving(
        monkeypatch, ["--runs", str(tmp_path / "r"), "--port", "0", "--open"], expect_open=True
    )
    url = f"http://127.0.0.1:{_NoServing.ran['port']}/"
    assert code == 0 and opened == [url] and printed == f"gamellm studio: {url}\n"


def test_open_carries_the_token_in_the_url(monkeypatch, tmp_path, capsys):
    argv = ["--runs", str(tmp_path / "r"), "--host", "0.0.0.0", "--port", "0", "--open"]
    code, opened, printed = _studio_without_serving(monkeypatch, argv, expect_open=True)
    err = capsys.readouterr().err
    token = err.split("must carry the token ")[1].split()[0]
    url = f"http://0.0.0.0:{_NoServing.ran['port']}/?token={token}"
    assert code == 0 and opened == [url] and printed == f"gamellm studio: {url}\n"
    argv = [*argv, "--token", "abcdefgh12"]
    code, opened, _ = _studio_without_serving(monkeypatch, argv, expect_open=True)
    assert code == 0 and opened == [f"http://0.0.0.0:{_NoServing.ran['port']}/?token=abcdefgh12"]


def test_without_open_no_browser_is_started(monkeypatch, tmp_path, capsys):
    code, opened, _ = _studio_without_serving(
        monkeypatch, ["--runs", str(tmp_path / "r"), "--port", "0"], expect_open=False
    )
    assert code == 0 and opened == []
    assert "gamellm studio: stopped" in capsys.readouterr().err


def test_runs_default_to_runs_in_the_working_folder(monkeypatch, tmp_path, capsys):
    seen = {}
    monkeypatch.setattr(server, "serve", lambda config, open_browser=False: seen.update(c=config))
    monkeypatch.chdir(tmp_path)
    assert main(["studio"]) == 0
    assert seen["c"].runs == Path("runs") and (tmp_path / "runs").is_dir()
    assert list(tmp_path.iterdir()) == [tmp_path / "runs"]
