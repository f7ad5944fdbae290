"""The embedded model behind llama.cpp's OpenAI-compatible HTTP server, on a loopback port.

For the tests and the documentation build, which exercise the `openai:MODEL@URL` path end to end
without a remote service: `with EmbeddedServer() as url: make_client(f"openai:smollm2@{url}")`.
The server is llama-cpp-python's own (`python -m llama_cpp.server`, the `[server]` extra).
"""

from __future__ import annotations

import contextlib
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path
from types import TracebackType
from typing import IO

from gamellm.llm.backends.local import default_model_path
from gamellm.llm.errors import LLMConfigError


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


def _port_free(port: int) -> bool:
    with socket.socket() as probe:
        try:
            probe.bind(("127.0.0.1", port))
        except OSError:
            return False
        return True


class _PortTaken(Exception):
    """The port was taken between choosing it and the server binding it."""


class EmbeddedServer:
    """Start the server on enter (waiting until it answers), stop it on exit; `url` is its
    OpenAI base URL (`http://127.0.0.1:PORT/v1`). The server's output goes to `log`."""

    def __init__(
        self,
        *,
        n_ctx: int = 2048,
        n_threads: int = 1,
        log: Path | None = None,
        start_timeout_s: float = 120.0,
    ) -> None:
        self.port = 0
        self.url = ""
        self.n_ctx = n_ctx
        self.n_threads = n_threads
        self.log = log
        self.start_timeout_s = start_timeout_s
        self._process: subprocess.Popen[bytes] | None = None
        self._log_file: IO[bytes] | None = None

    def __enter__(self) -> str:
        for _ in range(3):  # a port picked free can be taken before the server binds it
            try:
                return self._start()
            except _PortTaken:
                continue
        raise LLMConfigError("llama_cpp.server: no free loopback port after 3 tries")

    def _start(self) -> str:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/v1"
        self._log_file = self.log.open("wb") if self.log is not None else None
        command = [
            sys.executable,
            "-m",
            "llama_cpp.server",
            "--model",
            str(default_model_path()),
            "--host",
            "127.0.0.1",
            "--port",
            str(self.port),
            "--n_ctx",
            str(self.n_ctx),
            "--n_threads",
            str(self.n_threads),
        ]
        output = self._log_file if self._log_file is not None else subprocess.DEVNULL
        self._process = subprocess.Popen(command, stdout=output, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + self.start_timeout_s
        while time.monotonic() < deadline:
            if self._process.poll() is not None:
                self.stop()
                if not _port_free(self.port):
                    raise _PortTaken
                raise LLMConfigError(
                    "llama_cpp.server exited at start (is the llama-cpp-python[server] extra "
                    "installed?)" + (f"; its output is in {self.log}" if self.log else "")
                )
            with contextlib.suppress(OSError):
                urllib.request.urlopen(f"{self.url}/models", timeout=2).close()
                return self.url
            time.sleep(0.3)
        self.stop()
        raise LLMConfigError(f"llama_cpp.server did not answer within {self.start_timeout_s} s")

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.stop()

    def stop(self) -> None:
        """Stop the server (terminate, then kill after 15 s) and close its log."""
        if self._process is not None:
            self._process.terminate()
            try:
                self._process.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self._process.kill()
                self._process.wait()
            self._process = None
        if self._log_file is not None:
            self._log_file.close()
            self._log_file = None
