"""The documentation site builds with warnings as errors, its doctests pass, and the package
installs from its wheel with every file it needs (the two checks CI runs beside the suite)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def script(*argv: str) -> subprocess.CompletedProcess[str]:
    """Run one of scripts/ and fail with the end of its output unless it succeeds."""
    done = subprocess.run(
        ["bash", *argv], cwd=ROOT, capture_output=True, text=True, timeout=3600, check=False
    )
    assert done.returncode == 0, (done.stdout + done.stderr)[-6000:]
    return done


@pytest.mark.slow
def test_the_site_builds_and_its_examples_pass(tmp_path: Path) -> None:
    script("scripts/build_docs.sh", str(tmp_path))
    html = tmp_path / "html"
    for page in ("index", "tutorial/index", "reference/cli", "reference/formats"):
        assert (html / f"{page}.html").exists(), page
    cli = (html / "reference" / "cli.html").read_text(encoding="utf-8")
    assert "--option-order" in cli and "gamellm poacher" in cli


@pytest.mark.slow
def test_the_wheel_installs_and_every_command_runs_from_it() -> None:
    done = script("scripts/check_package.sh")
    assert "every smoke command passed" in done.stderr
