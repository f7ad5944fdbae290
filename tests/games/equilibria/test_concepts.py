"""Solution concepts added from outside: in-process, through $GAMELLM_CONCEPTS, on the CLI and
in the planners' design options; and the errors a broken plug-in gives."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from cli_run import CliResult, run_cli
from gamellm.errors import InputError
from gamellm.games import Concept, NormalFormGame, concept_names, methods, solve
from gamellm.games.equilibria import concepts

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from egalitarian_concept import EGALITARIAN  # noqa: E402

# team picks (grab, share) (total 11); the egalitarian concept picks (share, share): 4 each
GAME = NormalFormGame(
    ["Ann", "Bob"],
    [["share", "grab"], ["share", "grab"]],
    [[[4, 0], [10, 1]], [[4, 0], [1, 1]]],
)


@pytest.fixture
def registered(monkeypatch: pytest.MonkeyPatch):
    monkeypatch.setattr(concepts, "_registered", {})
    monkeypatch.setattr(concepts, "_problems", [])
    monkeypatch.setattr(concepts, "_discovered", True)
    concepts.register_concept(EGALITARIAN)
    yield


def test_a_registered_concept_is_solved_selected_and_listed(registered):
    assert solve(GAME, "team").joint_action() == {"Ann": "grab", "Bob": "share"}
    result = solve(GAME, "egalitarian")
    assert result.success and result.method == "max-min" and result.complete
    assert result.joint_action() == {"Ann": "share", "Bob": "share"}
    assert result.selected.payoffs.tolist() == [4.0, 4.0]
    assert "egalitarian" in concept_names() and concept_names()[:5] == concepts.BUILTIN_CONCEPTS
    assert list(methods("egalitarian")) == ["auto", "max-min"]
    assert solve(GAME, "egalitarian", "max-min").joint_action() == result.joint_action()


def test_planner_design_options_accept_a_registered_concept(registered):
    from gamellm.planners import DesignOptions

    assert DesignOptions(concept="egalitarian").concept == "egalitarian"
    concepts._registered.clear()
    with pytest.raises(InputError, match=r"^concept: expected one of"):
        DesignOptions(concept="egalitarian")


def test_bad_concepts_are_clear_errors(registered):
    with pytest.raises(InputError, match="built-in"):
        concepts.register_concept(Concept("team", EGALITARIAN.function, "no"))
    with pytest.raises(InputError, match="lower-case"):
        Concept("Max Min", EGALITARIAN.function, "no")
    with pytest.raises(InputError, match=r"unknown concept 'fair'.*egalitarian"):
        solve(GAME, "fair")
    concepts.register_concept(Concept("broken", lambda g, w: [(0, 0)], "returns tuples"))
    from gamellm.errors import RunError

    with pytest.raises(RunError, match="expected Equilibrium objects"):
        solve(GAME, "broken")


def test_discovery_skips_a_broken_entry_and_says_why(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
):
    monkeypatch.setattr(concepts, "_registered", {})
    monkeypatch.setattr(concepts, "_problems", [])
    monkeypatch.setattr(concepts, "_discovered", False)
    broken = tmp_path / "raising_concept.py"
    broken.write_text("raise RuntimeError('broken plug-in')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv(
        "GAMELLM_CONCEPTS",
        "egalitarian_concept:EGALITARIAN, no_such_module:X, json:dumps, raising_concept:C",
    )
    assert "egalitarian" in concept_names()
    problems = concepts.discovery_problems()
    assert len(problems) == 3
    assert "no_such_module:X" in problems[0] and "not a Concept" in problems[1]
    assert "RuntimeError: broken plug-in" in problems[2]


@pytest.fixture
def gamellm(capsys: pytest.CaptureFixture[str]):
    """`gamellm ARGS` in-process; concept discovery starts afresh each run (HERE, where the
    plug-in lives, is on sys.path)."""

    def run(*args: str, **env: str) -> CliResult:
        return run_cli(args, capsys, env=env)

    return run


def test_the_cli_solves_with_a_concept_named_in_the_environment(tmp_path: Path, gamellm):
    path = tmp_path / "game.json"
    path.write_text(json.dumps(GAME.to_dict()))
    env = {"GAMELLM_CONCEPTS": "egalitarian_concept:EGALITARIAN"}
    done = gamellm("solve", str(path), "--concept", "egalitarian", "--json", **env)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["concept"] == "egalitarian" and out["method"] == "max-min"
    assert out["equilibria"][0]["payoffs"] == {"Ann": 4.0, "Bob": 4.0}
    assert "egalitarian" in gamellm("poacher", "--help", **env).stdout
    broken = gamellm("solve", str(path), "--json", GAMELLM_CONCEPTS="nowhere:X")
    assert broken.returncode == 0 and "concept not loaded: GAMELLM_CONCEPTS" in broken.stderr
    unknown = gamellm("solve", str(path), "--concept", "egalitarian")
    assert unknown.returncode == 2 and "unknown concept 'egalitarian'" in unknown.stderr
