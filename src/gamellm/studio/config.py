"""What a studio serves and how: the runs folder, the address, the token, the models offered.

The models the page may use are fixed when the server starts (`offered`): the `--model` specs
(or, with none, the one `gamellm tune` would use: $GAMELLM_MODEL, else the embedded model),
then the null models, which call nothing. The baseline tuner needs no model. A request names
one of these by its exact spec or gets 403: no base URL or file path ever comes from a request.
"""

from __future__ import annotations

import ipaddress
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gamellm.llm import make_client, resolve_spec

#: (model spec, run folder) -> an LLM client writing its transcript into the run folder.
ClientFactory = Callable[[str | None, Path], Any]

LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
MAX_BODY_BYTES = 256 * 1024
NULL_MODELS = ("null:first", "null:random")  # offered by every studio: they contact nothing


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
    model: str | None = None  # the model the page offers first (None: the first of `models`)
    models: tuple[str, ...] = ()  # more models the page may offer (the --model flags)
    client_factory: ClientFactory = default_client_factory
    max_body_bytes: int = MAX_BODY_BYTES
    # Host headers accepted (None: any). A loopback server accepts only loopback names, so a
    # web page elsewhere cannot reach it through a rebound DNS name.
    allowed_hosts: tuple[str, ...] | None = field(default=None)
    # Every model spec a request may name, resolved once here (LLMConfigError if malformed).
    offered: tuple[str, ...] = field(init=False, default=())

    def __post_init__(self) -> None:
        self.runs = Path(self.runs)
        given = [m for m in (self.model, *self.models) if m is not None and m.strip()]
        specs = [resolve_spec(m) for m in given] or [resolve_spec(None)]
        self.offered = tuple(dict.fromkeys([*specs, *NULL_MODELS]))
        if self.allowed_hosts is None and self.token is None and is_loopback(self.host):
            self.allowed_hosts = (*LOOPBACK_NAMES, self.host.strip("[]").lower())
