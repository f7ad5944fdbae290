"""Serving the studio: listen on the address (refusing a busy port in one line), print the URL,
open a browser if asked, stop cleanly on Ctrl-C (uvicorn finishes the requests in flight)."""

from __future__ import annotations

import errno
import signal
import socket
import sys
import threading
import time
import webbrowser
from typing import TextIO

import uvicorn

from gamellm.errors import InputError
from gamellm.studio.app import create_app, warm_up
from gamellm.studio.config import StudioConfig


def listen(host: str, port: int) -> socket.socket:
    """A listening socket on host:port (port 0: any free one); InputError if that fails."""
    family = socket.AF_INET6 if ":" in host.strip("[]") else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host.strip("[]"), port))
    except OSError as exc:
        sock.close()
        # a name or address that is not this machine's is the host's fault, else the port's
        foreign = isinstance(exc, socket.gaierror) or exc.errno == errno.EADDRNOTAVAIL
        flag = "--host" if foreign else "--port"
        raise InputError(
            f"{flag} {host if flag == '--host' else port}: cannot listen on {host}:{port} "
            f"({exc.strerror or exc})"
        ) from None
    sock.listen(128)
    sock.set_inheritable(True)
    return sock


def url_of(host: str, port: int, token: str | None) -> str:
    shown = f"[{host.strip('[]')}]" if ":" in host.strip("[]") else host
    return f"http://{shown}:{port}/" + (f"?token={token}" if token else "")


def serve(config: StudioConfig, *, open_browser: bool = False, out: TextIO = sys.stdout) -> None:
    """Serve until interrupted (Ctrl-C or SIGTERM)."""
    sock = listen(config.host, config.port)
    config.port = int(sock.getsockname()[1])
    app = create_app(config)
    warm_up()
    server = uvicorn.Server(
        uvicorn.Config(
            app,
            log_level="warning",
            access_log=False,
            timeout_graceful_shutdown=3,
            lifespan="off",
        )
    )
    url = url_of(config.host, config.port, config.token)
    print(f"gamellm studio: {url}", file=out, flush=True)
    print(f"runs from {config.runs}; Ctrl-C stops the server", file=sys.stderr, flush=True)
    if open_browser:
        threading.Thread(target=_open_when_up, args=(server, url), daemon=True).start()
    # uvicorn shuts down on SIGINT/SIGTERM, then re-raises the signal: SIGTERM is made a
    # KeyboardInterrupt too, and either one ends `serve` normally once the server has stopped.
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _interrupt)
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:
        pass
    finally:
        sock.close()


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _open_when_up(server: uvicorn.Server, url: str) -> None:
    for _ in range(200):
        if server.started:
            webbrowser.open(url)
            return
        time.sleep(0.05)
