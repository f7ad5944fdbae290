"""Every `gamellm` command written in the README and on the documentation site parses with the
real command line (flags, choices, model specs), so an example cannot drift from the CLI.

The site's runnable examples are executed when the site is built (`gamellm-run` blocks and
doctests, tests/docs/test_site.py); the commands checked here are the ones a page shows without
running them — a model behind an API key, a person at the terminal, hours of episodes.
"""

from __future__ import annotations

import argparse
import ast
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from gamellm.cli import build_parser
from gamellm.llm import parse_spec

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
PAGES = [p for p in PAGES if "_build" not in p.parts and "generated" not in p.parts]
FENCE = re.compile(r"^```(bash|sh|console|shell)\s*$(.*?)^```", re.M | re.S)
INLINE = re.compile(r"`((?:\.venv/bin/)?gamellm [^`]+)`")
PLACEHOLDER = re.compile(r"^[A-Z][A-Z0-9_]*(\.[a-z]+)?$|\.\.\.|[\[\]|<>]")


def _commands(page: Path) -> list[tuple[int, str, bool]]:
    """(line, command, whole): fenced commands are whole; inline ones may be fragments."""
    text = page.read_text(encoding="utf-8")
    found: list[tuple[int, str, bool]] = []
    for block in FENCE.finditer(text):
        first = text[: block.start()].count("\n") + 2
        for offset, line in enumerate(block.group(2).splitlines()):
            line = line.strip().removeprefix("$ ")
            for part in re.split(r"&&|;", line):
                part = part.strip()
                if re.match(r"^(\.venv/bin/)?gamellm\b", part):
                    found.append((first + offset - 1, part, True))
    for match in INLINE.finditer(text):
        found.append((text[: match.start()].count("\n") + 1, match.group(1), False))
    return found


CASES = [
    pytest.param(command, whole, id=f"{page.relative_to(ROOT)}:{line}")
    for page in PAGES
    for line, command, whole in _commands(page)
]


def test_the_pages_hold_commands() -> None:
    assert len(CASES) > 30


@pytest.fixture
def plugins(monkeypatch: pytest.MonkeyPatch) -> None:
    """The example task and concept of the how-to pages, registered as those pages do."""
    from gamellm.games.equilibria import concepts

    monkeypatch.syspath_prepend(str(ROOT / "tests" / "tasks" / "tiny"))
    monkeypatch.syspath_prepend(str(ROOT / "tests" / "games" / "equilibria"))
    monkeypatch.setenv("GAMELLM_TASKS", "rendezvous=rendezvous_task:TASK")
    monkeypatch.setenv("GAMELLM_CONCEPTS", "egalitarian=egalitarian_concept:EGALITARIAN")
    monkeypatch.setattr(concepts, "_registered", {})
    monkeypatch.setattr(concepts, "_problems", [])
    monkeypatch.setattr(concepts, "_discovered", False)


def _options(parser: argparse.ArgumentParser, argv: list[str]) -> list[str]:
    """The flags of the (sub)command that `argv` names, for checking a fragment."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and argv and argv[0] in action.choices:
            return _options(action.choices[argv[0]], argv[1:])
    return [o for a in parser._actions for o in a.option_strings]


def _check_names(parser: argparse.ArgumentParser, argv: list[str], command: str) -> None:
    """A fragment or a pattern: its command (unless a placeholder stands for it) and every
    flag it names exist."""
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    if argv and PLACEHOLDER.search(argv[0]):  # `gamellm TASK ...`: a flag of some command
        known = [o for sub in commands.choices.values() for o in _options(sub, [])]
    else:
        assert not argv or argv[0].startswith("-") or argv[0] in commands.choices, command
        known = _options(parser, argv)
    unknown = [a for a in argv if a.startswith("--") and a.split("=")[0] not in known]
    assert not unknown, f"{command}: no such option {unknown}"


@pytest.mark.parametrize(("command", "whole"), CASES)
@pytest.mark.slow
def test_a_documented_command_parses(command: str, whole: bool, plugins: None) -> None:
    argv = shlex.split(command, comments=True)[1:]
    argv = [a for a in argv if "$PORT" not in a] if "$PORT" in command else argv
    parser = build_parser()
    if not whole or any(PLACEHOLDER.search(a) for a in argv):
        _check_names(parser, argv, command)  # a fragment in a sentence, or a pattern
        return
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:
        if stop.code != 0:
            pytest.fail(f"does not parse: {command}")
        return
    model = getattr(args, "model", None)
    for spec in model if isinstance(model, list) else [model] if model else []:
        parse_spec(spec)


@pytest.mark.slow
def test_the_readme_python_example_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The README's Python tour runs as written, with the null model standing in for the
    embedded one (the slow tests and the site exercise that) and its 200-episode comparison cut
    to 20 episodes: the real `run_experiment` runs, and what each line prints is checked."""
    import gamellm.harness
    from gamellm.harness import run_experiment

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, re.M | re.S)
    assert blocks, "the README has no Python example"
    calls: list[dict] = []

    def shorter(*args, **kwargs):
        calls.append(dict(kwargs))
        kwargs["episodes"] = min(kwargs.get("episodes") or 20, 20)
        kwargs["progress"] = False
        return run_experiment(*args, **kwargs)

    monkeypatch.setattr(gamellm.harness, "run_experiment", shorter)
    monkeypatch.setenv("GAMELLM_MODEL", "null:random")
    monkeypatch.chdir(tmp_path)
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {"__name__": "readme"})
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3, lines
    joint = ast.literal_eval(lines[0])  # the team optimum: one option per agent
    assert joint["Responder"] in ("explore N", "go to Rhino") and len(joint) == 2
    assert joint["Drone"] in ("explore S", "explore E")
    solved, solve_ms = lines[1].split()
    assert solved == "True" and float(solve_ms) > 0
    assert len(calls) == 1 and calls[0]["episodes"] == 200 and calls[0]["seed"] == 200000
    rates, paired = lines[2].split("] ", 1)
    assert all(0 <= float(r) <= 1 for r in rates.strip("[").split(", ")) and rates.count(",") == 1
    assert "mcnemar_p" in paired


def test_the_readme_figures_are_the_recorded_ones() -> None:
    """The README's tables are rebuilt from benchmarks/results/ (benchmarks/readme_figures.py);
    a figure edited by hand, or a result re-recorded without refreshing the README, fails."""
    done = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "readme_figures.py"), "--check"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
