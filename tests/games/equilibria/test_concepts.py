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
    monkeypatch.delenv("GAMELLM_CONCEPTS", raising=False)
    monkeypatch.setattr(concepts, "_registered", {})
    monkeypatch.setattr(concepts, "_problems", [])
    monkeypatch.setattr(concepts, "_discovered", False)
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
    del concepts._registered["egalitarian"]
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
        "egalitarian=egalitarian_concept:EGALITARIAN, x=no_such_module:X, d=json:dumps,"
        " c=raising_concept:C, fair=egalitarian_concept:EGALITARIAN, team=test_concepts:TEAM",
    )
    assert "egalitarian" in concept_names() and "fair" not in concept_names()
    problems = concepts.discovery_problems()
    assert len(problems) == 5, problems
    assert "$GAMELLM_CONCEPTS x: cannot import no_such_module:X" in problems[0]
    assert "not a Concept" in problems[1]
    assert "RuntimeError: broken plug-in" in problems[2]
    assert (
        "is the concept 'egalitarian'; declare it as egalitarian=egalitarian_concept"
        in (problems[3])
    )
    assert "'team' is a built-in concept; not replaced" in problems[4]
    assert solve(GAME, "team").method == "argmax"  # the built-in one


TEAM = Concept("team", EGALITARIAN.function, "a plug-in that claims a built-in name")


def test_an_entry_in_the_old_module_attribute_form_is_named_with_the_form_to_write(
    monkeypatch: pytest.MonkeyPatch,
):
    monkeypatch.setattr(concepts, "_registered", {})
    monkeypatch.setattr(concepts, "_problems", [])
    monkeypatch.setattr(concepts, "_discovered", False)
    monkeypatch.setenv("GAMELLM_CONCEPTS", "egalitarian_concept:EGALITARIAN,nowhere:X")
    assert "egalitarian" not in concept_names()
    assert concepts.discovery_problems() == [
        "$GAMELLM_CONCEPTS: 'egalitarian_concept:EGALITARIAN' is not name=module:attribute; "
        "skipped (write egalitarian=egalitarian_concept:EGALITARIAN)",
        "$GAMELLM_CONCEPTS: 'nowhere:X' is not name=module:attribute; skipped "
        "(write NAME=nowhere:X, NAME being the concept's name)",
    ]


def test_a_concept_declared_as_an_entry_point_is_found(monkeypatch: pytest.MonkeyPatch):
    from importlib.metadata import EntryPoint

    import gamellm.plugins

    point = EntryPoint("egalitarian", "egalitarian_concept:EGALITARIAN", "gamellm.concepts")
    other = EntryPoint("rendezvous", "rendezvous_task:TASK", "gamellm.tasks")

    def entry_points(group: str) -> list[EntryPoint]:
        return [p for p in (point, other) if p.group == group]

    monkeypatch.setattr(gamellm.plugins, "entry_points", entry_points)
    monkeypatch.delenv("GAMELLM_CONCEPTS", raising=False)
    monkeypatch.setattr(concepts, "_registered", {})
    monkeypatch.setattr(concepts, "_problems", [])
    monkeypatch.setattr(concepts, "_discovered", False)
    assert concept_names() == (*concepts.BUILTIN_CONCEPTS, "egalitarian")
    assert concepts.discovery_problems() == []
    assert solve(GAME, "egalitarian").method == "max-min"


def test_the_built_in_concepts_are_registered_concept_objects():
    known = concepts.registered_concepts()
    assert tuple(known)[:5] == concepts.BUILTIN_CONCEPTS
    assert all(isinstance(known[name], Concept) for name in concepts.BUILTIN_CONCEPTS)
    assert list(methods("team")) == ["auto", *known["team"].methods(2, with_gambit=True)]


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
    env = {"GAMELLM_CONCEPTS": "egalitarian=egalitarian_concept:EGALITARIAN"}
    done = gamellm("solve", str(path), "--concept", "egalitarian", "--json", **env)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["concept"] == "egalitarian" and out["method"] == "max-min"
    assert out["equilibria"][0]["payoffs"] == {"Ann": 4.0, "Bob": 4.0}
    assert "egalitarian" in gamellm("poacher", "--help", **env).stdout
    broken = gamellm("solve", str(path), "--json", GAMELLM_CONCEPTS="nowhere=nowhere:X")
    assert broken.returncode == 0
    assert "concept not loaded: $GAMELLM_CONCEPTS nowhere: cannot import" in broken.stderr
    old = gamellm("solve", str(path), "--json", GAMELLM_CONCEPTS="egalitarian_concept:EGALITARIAN")
    assert old.returncode == 0
    assert "write egalitarian=egalitarian_concept:EGALITARIAN" in old.stderr
    unknown = gamellm("solve", str(path), "--concept", "egalitarian")
    assert unknown.returncode == 2 and "unknown concept 'egalitarian'" in unknown.stderr
