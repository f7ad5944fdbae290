"""The hashed locks in locks/ agree with pyproject.toml's ranges and with each other, and the
environment the tests run in is the locked one (scripts/install.sh installs it)."""

from __future__ import annotations

import os
import re
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
LOCKS = ROOT / "locks"
DEV_EXTRAS = ("test", "gambit", "studio", "ray", "anthropic", "jit")
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9_.-]*)==([^ ;\\]+)\s*(?:;\s*([^\\]+?))?\s*\\?$")


def read_lock(name: str) -> dict[str, list[tuple[str, str | None, int]]]:
    """Package -> [(version, marker, number of hashes)] for one lock file."""
    entries: dict[str, list[tuple[str, str | None, int]]] = {}
    current: list[tuple[str, str | None, int]] | None = None
    for line in (LOCKS / name).read_text(encoding="utf-8").splitlines():
        match = PIN.match(line)
        if match:
            current = entries.setdefault(canonicalize_name(match[1]), [])
            current.append((match[2], match[3], 0))
        elif line.strip().startswith("--hash=sha256:") and current:
            version, marker, hashes = current[-1]
            current[-1] = (version, marker, hashes + 1)
    return entries


def version_here(entries: list[tuple[str, str | None, int]]) -> str | None:
    """The version a lock entry gives this interpreter (its markers evaluated here)."""
    here = [
        v
        for v, marker, _ in entries
        if marker is None or Requirement(f"x; {marker}").marker.evaluate()
    ]
    assert len(here) <= 1, f"two versions apply here: {here}"
    return here[0] if here else None


def project() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]


def test_every_lock_entry_is_pinned_with_hashes() -> None:
    for name in ("dev.lock", "runtime.lock", "bench.lock"):
        lock = read_lock(name)
        assert len(lock) > 20, name
        for package, entries in lock.items():
            for version, _, hashes in entries:
                assert hashes >= 1, f"{name}: {package}=={version} has no hash"


def test_the_dev_lock_meets_every_range_of_the_runtime_and_the_extras() -> None:
    lock = read_lock("dev.lock")
    meta = project()
    requirements = [Requirement(r) for r in meta["dependencies"]]
    for extra in DEV_EXTRAS:
        requirements += [Requirement(r) for r in meta["optional-dependencies"][extra]]
    env = default_environment()
    for req in requirements:
        if req.marker is not None and not req.marker.evaluate({**env, "extra": ""}):
            continue
        name = canonicalize_name(req.name)
        assert name in lock, f"{req} is not in locks/dev.lock"
        version = version_here(lock[name])
        assert version is not None and req.specifier.contains(version, prereleases=True), (
            f"locks/dev.lock pins {name}=={version}, outside {req}"
        )


def test_the_locks_agree_with_each_other_and_with_the_llama_pin() -> None:
    dev = read_lock("dev.lock")
    for name in ("runtime.lock", "bench.lock"):
        for package, entries in read_lock(name).items():
            if package in dev:
                assert {v for v, _, _ in entries} <= {v for v, _, _ in dev[package]}, (
                    f"{name} and dev.lock pin {package} differently"
                )
    (pinned,) = [r for r in project()["dependencies"] if r.startswith("llama-cpp-python")]
    assert [v for v, _, _ in dev["llama-cpp-python"]] == [pinned.split("==")[1]]


@pytest.mark.skipif(
    os.environ.get("GAMELLM_UNLOCKED") == "1", reason="scripts/check_latest.sh: newest, not locked"
)
def test_this_environment_is_the_locked_one() -> None:
    lock = read_lock("dev.lock")
    differ = []
    for package, entries in lock.items():
        wanted = version_here(entries)
        if wanted is None:
            continue
        try:
            installed = metadata.version(package)
        except metadata.PackageNotFoundError:
            differ.append(f"{package}: not installed (lock {wanted})")
            continue
        if Version(installed) != Version(wanted):
            differ.append(f"{package}: {installed} installed, lock {wanted}")
    assert not differ, "run scripts/install.sh: " + "; ".join(differ)


def test_the_installed_llama_runtime_is_the_lean_build() -> None:
    """scripts/llama_wheel.sh builds libllama and ggml without llama.cpp's `common` library
    (scripts/llama_no_common.cmake): half the compile of every fresh install. This fails when a
    new llama-cpp-python release stops honouring that, so that the build does not double quietly."""
    names = [str(path) for path in metadata.files("llama_cpp_python") or []]
    assert any(name.startswith("llama_cpp/lib/libllama.so") for name in names), names
    assert not [name for name in names if "llama-common" in name], "run scripts/install.sh"
