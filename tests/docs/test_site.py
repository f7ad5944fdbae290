"""The documentation site builds with warnings as errors, its doctests pass, and the package
installs from its wheel with every file it needs (the two checks CI runs beside the suite)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def tree_state() -> str:
    """What git sees in the folders a build could write into (ignored files included)."""
    folders = ("docs", "dist", "build")
    return subprocess.run(
        ["git", "status", "--porcelain", "--ignored", "--untracked-files=all", "--", *folders],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout


def script(*argv: str) -> subprocess.CompletedProcess[str]:
    """Run one of scripts/ and fail with the end of its output unless it succeeds, or unless
    it leaves the checkout other than it found it."""
    before = tree_state()
    done = subprocess.run(
        ["bash", *argv], cwd=ROOT, capture_output=True, text=True, timeout=3600, check=False
    )
    assert done.returncode == 0, (done.stdout + done.stderr)[-6000:]
    assert tree_state() == before, "the script wrote into the checkout"
    return done


@pytest.mark.slow
@pytest.mark.timeout(1500)  # the whole site with every example command: minutes
def test_the_site_builds_and_its_examples_pass(tmp_path: Path) -> None:
    script("scripts/build_docs.sh", str(tmp_path))
    html = tmp_path / "html"
    for page in ("index", "tutorial/index", "reference/cli", "reference/formats"):
        assert (html / f"{page}.html").exists(), page
    # the figures the example commands drew are in the pages, and nothing went into docs/
    assert "data:image/png;base64," in (html / "tutorial" / "index.html").read_text("utf-8")
    assert not (ROOT / "docs" / "_generated").exists()
    cli = (html / "reference" / "cli.html").read_text(encoding="utf-8")
    assert "--option-order" in cli and "gamellm poacher" in cli


@pytest.mark.slow
@pytest.mark.timeout(1200)  # a fresh venv, the locked runtime, every smoke command
def test_the_wheel_installs_and_every_command_runs_from_it() -> None:
    done = script("scripts/check_package.sh")
    assert "every smoke command passed" in done.stderr
