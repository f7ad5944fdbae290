"""The test servers are the repository's development tools, not part of the installed package."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import gamellm


def test_the_servers_come_from_devtools_and_the_runtime_package_has_none():
    from devtools.loopback import LoopbackServer
    from devtools.serve import EmbeddedServer

    assert LoopbackServer.__module__ == "devtools.loopback"
    assert EmbeddedServer.__module__ == "devtools.serve"
    assert importlib.util.find_spec("gamellm.llm.loopback") is None
    assert importlib.util.find_spec("gamellm.llm.serve") is None
    package = Path(gamellm.__file__).parent
    users = [p for p in package.rglob("*.py") if "devtools" in p.read_text(encoding="utf-8")]
    assert users == []  # the runtime never needs them
