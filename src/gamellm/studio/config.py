"""What a studio serves and how: the runs folder, the address, the token, the model factory."""

from __future__ import annotations

import ipaddress
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.llm import make_client

#: (model spec, run folder) -> an LLM client writing its transcript into the run folder.
ClientFactory = Callable[[str | None, Path], Any]

LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
MAX_BODY_BYTES = 256 * 1024


def default_client_factory(spec: str | None, run_dir: Path) -> Any:
    """The client `gamellm tune` would make: the spec's backend, transcript in the run folder."""
    return make_client(spec, transcript_path=str(run_dir / "transcript.jsonl"))


def is_loopback(host: str) -> bool:
    """True for localhost and loopback addresses (127.0.0.0/8, ::1)."""
    name = host.strip().strip("[]").lower()
    if name == "localhost":
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


@dataclass
class StudioConfig:
    """Settings of one studio server (the `gamellm studio` flags, plus test hooks)."""

    runs: Path
    host: str = "127.0.0.1"
    port: int = 8765
    token: str | None = None
    model: str | None = None  # the model spec the page offers first
    client_factory: ClientFactory = default_client_factory
    max_body_bytes: int = MAX_BODY_BYTES
    # Host headers accepted (None: any). A loopback server accepts only loopback names, so a
    # web page elsewhere cannot reach it through a rebound DNS name.
    allowed_hosts: tuple[str, ...] | None = field(default=None)

    def __post_init__(self) -> None:
        self.runs = Path(self.runs)
        if self.allowed_hosts is None and self.token is None and is_loopback(self.host):
            self.allowed_hosts = (*LOOPBACK_NAMES, self.host.strip("[]").lower())
