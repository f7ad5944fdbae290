"""Shared pytest configuration: slow tests run only with --slow (CI passes it); helper modules
at the top of tests/ (tuning_replies) import by name from every test folder, and the test
servers of the repository's `devtools` package as `devtools.*`; each test process
has an answer cache of its own; the processes it starts share a bytecode cache outside the
checkout; the longest tests start first, so that pytest-xdist's workers
do not finish on one long test while the others wait; every run folder a test writes must fit
the published schemas (`run_folders`): checked after each test over its tmp_path, and at the
end over the folders of module and session fixtures. A test that writes a broken run folder on
purpose is marked `broken_run_folders`."""

from __future__ import annotations

import atexit
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(1, str(Path(__file__).resolve().parents[1]))  # the repository root: devtools

# The longest single tests (minutes each): started before everything else.
LONGEST = ("tests/docs/test_site.py",)


def _hypothesis_profiles() -> None:
    """Under CI (CI=true) the property tests draw the same examples on every run, so a green
    run is the same run on every machine; elsewhere each run explores new ones."""
    try:
        from hypothesis import settings
    except ImportError:  # pragma: no cover - hypothesis is a test dependency
        return
    settings.register_profile("ci", derandomize=True, print_blob=True)
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        settings.load_profile("ci")


_hypothesis_profiles()


def _bytecode_outside_the_tree() -> None:
    """The suite starts a few hundred Python processes (`gamellm` commands, the docs build's
    examples, Ray workers). Where the environment forbids bytecode files
    (PYTHONDONTWRITEBYTECODE, usually to keep __pycache__ out of checkouts), each of them would
    compile every gamellm module again; they share one cache outside the checkout instead
    (PYTHONPYCACHEPREFIX) for the session, so the tree stays as clean as the setting wanted.
    The xdist workers inherit the cache of the process that made it, which removes it at exit."""
    if not os.environ.get("PYTHONDONTWRITEBYTECODE") or os.environ.get("PYTHONPYCACHEPREFIX"):
        return
    folder = tempfile.mkdtemp(prefix="gamellm-test-pycache-")
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    os.environ["PYTHONPYCACHEPREFIX"] = folder
    del os.environ["PYTHONDONTWRITEBYTECODE"]


_bytecode_outside_the_tree()


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--slow", action="store_true", default=False, help="also run slow tests")


def pytest_configure(config: pytest.Config) -> None:
    # A model answer cached by one run must not answer the next one (nor the user's cache be
    # written): every test process, each xdist worker included, gets an empty cache folder.
    worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
    folder = tempfile.mkdtemp(prefix=f"gamellm-test-cache-{worker}-")
    config.stash[CACHE_KEY] = folder
    os.environ["GAMELLM_CACHE_DIR"] = folder


def pytest_unconfigure(config: pytest.Config) -> None:
    folder = config.stash.get(CACHE_KEY, None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)


CACHE_KEY = pytest.StashKey[str]()


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config: pytest.Config, log: Any) -> Any:
    """The fast suite is spread by work stealing (its groups all hold slow tests, and stealing
    balances a thousand short tests better); with --slow, or another --dist, as configured."""
    if config.getoption("--slow") or config.getoption("dist") != "loadgroup":
        return None
    from xdist.scheduler import WorkStealingScheduling

    return WorkStealingScheduling(config, log)


def _start_order(item: pytest.Item) -> int:
    if item.nodeid.startswith(LONGEST):
        return 0
    return 1 if "slow" in item.keywords else 2


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--slow"):
        items.sort(key=_start_order)  # stable: the file order holds within each group
        return
    skip_slow = pytest.mark.skip(reason="slow test: run with --slow")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip_slow)


RUN_FOLDERS_KEY = pytest.StashKey[set[Path]]()


def _schema_problems(root: Path, skip: set[Path] = frozenset()) -> list[str]:
    from run_folders import folder_problems, run_folders

    found: list[str] = []
    for folder in run_folders(root):
        if not any(folder.is_relative_to(done) for done in skip):
            found += folder_problems(folder)
    return found


def _failure(found: list[str]) -> str:
    shown = "\n  ".join(found[:10])
    more = f"\n  ... and {len(found) - 10} more" if len(found) > 10 else ""
    return f"run folders that do not fit their published schemas:\n  {shown}{more}"


@pytest.fixture(scope="session", autouse=True)
def _fixture_run_folders_fit_their_schemas(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Any:
    """At the end: the run folders that module and session fixtures wrote."""
    checked: set[Path] = set()
    request.config.stash[RUN_FOLDERS_KEY] = checked
    yield
    found = _schema_problems(tmp_path_factory.getbasetemp(), checked)
    if found:
        pytest.fail(_failure(found), pytrace=False)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item: pytest.Item) -> Any:
    """After each test that passed with a tmp_path: the run folders it wrote there."""
    result = yield
    tmp_path = getattr(item, "funcargs", {}).get("tmp_path")
    if isinstance(tmp_path, Path):
        item.config.stash[RUN_FOLDERS_KEY].add(tmp_path)
        if item.get_closest_marker("broken_run_folders") is None:
            found = _schema_problems(tmp_path)
            if found:
                pytest.fail(_failure(found), pytrace=False)
    return result
