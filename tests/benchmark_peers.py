"""The frozen previous implementations kept in benchmarks/ (the peers the speed benchmarks time
against), loaded by path for the tests that check today's code equals them."""

from __future__ import annotations

import importlib.util
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parents[1]


@contextmanager
def benchmark_module(name: str) -> Iterator[ModuleType]:
    """benchmarks/NAME.py as a module, registered while the block runs (its dataclasses need
    their module in sys.modules)."""
    spec = importlib.util.spec_from_file_location(
        f"{name}_peer", ROOT / "benchmarks" / f"{name}.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        del sys.modules[spec.name]
