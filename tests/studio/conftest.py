"""Fixtures of the studio tests (the helpers live in studio_helpers.py beside this file)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from studio_helpers import ScriptedModels, studio_client


@pytest.fixture
def models() -> ScriptedModels:
    return ScriptedModels()


@pytest.fixture
def runs(tmp_path: Path) -> Path:
    folder = tmp_path / "runs"
    folder.mkdir()
    return folder


@pytest.fixture
def client(runs: Path, models: ScriptedModels):
    with studio_client(runs, models) as test_client:
        yield test_client
