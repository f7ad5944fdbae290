"""Sweep tests: the built-in tasks registered by path (as the CLI does), the helpers importable
by worker processes, and one real local Ray runtime (2 CPUs) shared by the Ray tests."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from sweep_helpers import worker_env  # noqa: E402

from gamellm.harness.registry import register_path  # noqa: E402
from gamellm.tasks import BUILTIN_TASKS  # noqa: E402

for _name, _path in BUILTIN_TASKS.items():
    register_path(_name, _path)


@pytest.fixture(scope="session")
def ray_runtime(tmp_path_factory):
    """A local Ray runtime with 2 CPUs whose workers import these sources and helpers."""
    ray = pytest.importorskip("ray")
    kill_dir = tmp_path_factory.mktemp("kills")
    saved = dict(os.environ)
    os.environ.update(worker_env(GAMELLM_TEST_KILL_DIR=str(kill_dir)))
    import logging

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level=logging.ERROR)
    try:
        yield {"ray": ray, "kill_dir": kill_dir}
    finally:
        ray.shutdown()
        os.environ.clear()
        os.environ.update(saved)
