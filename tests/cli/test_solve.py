"""`gamellm solve`: JSON contract, table output, --all, exit codes and one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import cli_run
from gamellm.cli import main
from gamellm.games import pygambit_available

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
GAMELLM = Path(sys.executable).with_name("gamellm")
HEAD = '{"players": ["A", "B"], '  # start of the bad game files below


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    code = main(["solve", *args])
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *args: str) -> dict:
    code, out, _ = run_cli(capsys, *args, "--json")
    assert code == 0
    assert out.count("\n") == 1  # exactly one JSON object on stdout
    return json.loads(out)


def test_json_output_matches_the_contract(capsys):
    data = run_json(capsys, str(EXAMPLES / "prisoners_dilemma.json"))
    assert set(data) == {
        "concept",
        "method",
        "elapsed_ms",
        "equilibria",
        "count",
        "complete",
        "exact",
        "note",
    }
    assert data["concept"] == "nash" and isinstance(data["elapsed_ms"], float)
    assert data["count"] == 1 and data["complete"] is True and data["exact"] is True
    assert data["note"] == ""
    (eq,) = data["equilibria"]
    assert eq["strategies"] == {
        "Row": {"Cooperate": 0.0, "Defect": 1.0},
        "Col": {"Cooperate": 0.0, "Defect": 1.0},
    }
    assert eq["payoffs"] == {"Row": 1.0, "Col": 1.0}
    assert eq["regrets"] == {"Row": 0.0, "Col": 0.0}
    assert eq["max_regret"] == 0.0
    assert eq["fractions"] == {
        "strategies": {
            "Row": {"Cooperate": "0", "Defect": "1"},
            "Col": {"Cooperate": "0", "Defect": "1"},
        },
        "payoffs": {"Row": "1", "Col": "1"},
    }


def test_all_flag_and_pure_concept(capsys):
    path = str(EXAMPLES / "battle_of_the_sexes.json")
    assert len(run_json(capsys, path)["equilibria"]) == 1
    assert len(run_json(capsys, path, "--all")["equilibria"]) == 3
    assert len(run_json(capsys, path, "--concept", "pure", "--all")["equilibria"]) == 2
    three = str(EXAMPLES / "volunteers_dilemma.json")
    assert len(run_json(capsys, three, "--concept", "pure", "--all")["equilibria"]) == 3


def test_no_pure_equilibrium_is_an_empty_list_and_exit_0(capsys):
    code, out, err = run_cli(
        capsys, str(EXAMPLES / "matching_pennies.json"), "--concept", "pure", "--json"
    )
    assert code == 0
    assert json.loads(out)["equilibria"] == []
    assert "no pure Nash equilibrium" in err


def test_correlated_and_zero_sum_extra_fields(capsys):
    data = run_json(capsys, str(EXAMPLES / "chicken.json"), "--concept", "correlated")
    (eq,) = data["equilibria"]
    assert eq["distribution"] and all(row["probability"] > 0 for row in eq["distribution"])
    assert set(eq["distribution"][0]["actions"]) == {"Driver1", "Driver2"}
    data = run_json(capsys, str(EXAMPLES / "rock_paper_scissors.yaml"), "--concept", "zero-sum")
    assert data["equilibria"][0]["value"] == pytest.approx(0.0, abs=1e-12)
    assert data["method"] == "linprog"


def test_team_and_method_choice(capsys):
    data = run_json(capsys, str(EXAMPLES / "prisoners_dilemma.json"), "--concept", "team")
    assert data["equilibria"][0]["strategies"]["Row"] == {"Cooperate": 1.0, "Defect": 0.0}
    data = run_json(capsys, str(EXAMPLES / "stag_hunt.json"), "--method", "lemke-howson", "--all")
    assert data["method"] == "lemke-howson" and len(data["equilibria"]) == 1


def test_the_report_goes_to_stderr_and_stdout_stays_empty(capsys):
    code, out, err = run_cli(capsys, str(EXAMPLES / "stag_hunt.json"), "--all")
    assert code == 0 and out == ""
    assert "stag_hunt: 2 players, 2x2 actions" in err
    assert "#3" in err and "Stag 0.75, Hare 0.25" in err


def test_with_json_stdout_holds_the_object_and_the_report_stays_on_stderr(capsys):
    code, out, err = run_cli(capsys, str(EXAMPLES / "stag_hunt.json"), "--json")
    assert code == 0
    assert json.loads(out)["concept"] == "nash" and out.count("\n") == 1
    assert "stag_hunt: 2 players" not in out and "stag_hunt: 2 players" in err


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["missing.json"], "cannot read"),
        (["--concept", "best"], "--concept: unknown concept 'best'"),
        (["--method", "magic"], "method: unknown method 'magic'"),
        (["--concept", "zero-sum"], "constant-sum"),
        (["--weights", "1,x"], "--weights"),
    ],
)
def test_bad_input_exits_2_with_one_line(capsys, args, fragment):
    if args[0] != "missing.json":
        args = [str(EXAMPLES / "prisoners_dilemma.json"), *args]
    code, out, err = run_cli(capsys, *args)
    assert code == 2 and out == ""
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        (
            '{"players": ["A", "B"], "actions": [["x"], []], "payoffs": [[[1]], [[1]]]}',
            "actions[1]: expected at least 1 item, got 0 (line 1, column 44)",
        ),
        (
            HEAD + '"actions": [["x"], ["y"]], "payoffs": {"A": [[1]], "C": [[1]]}}',
            "payoffs.C: unknown player",
        ),
        (
            HEAD + '"actions": [["x", "z"], ["y"]], "payoffs": {"A": [[1]], "B": [[1]]}}',
            "payoffs.A: expected shape (2, 1)",
        ),
        (
            HEAD + '"actions": [["x"], ["y"]], "payoffs": {"A": [[NaN]], "B": [[1]]}}',
            "payoffs.A[0][0]: not a finite number",
        ),
        ('{"players": ["A", "B"], "actions": [["x"], ["y"]]', "not valid JSON"),
        (
            HEAD + '"actoins": [["x"], ["y"]], "payoffs": [[[1]], [[1]]]}',
            "game.json: unknown key 'actoins' (did you mean 'actions'?) (line 1, column 25)",
        ),
    ],
)
def test_bad_game_files_exit_2(capsys, tmp_path, content, fragment):
    path = tmp_path / "game.json"
    path.write_text(content)
    code, out, err = run_cli(capsys, str(path), "--json")
    assert code == 2 and out == ""
    assert fragment in err and err.count("\n") == 1


def test_three_player_nash_without_gambit(capsys, monkeypatch):
    import gamellm.games.equilibria.dispatch as dispatch

    monkeypatch.setattr(dispatch, "pygambit_available", lambda: False)
    code, out, err = run_cli(capsys, str(EXAMPLES / "volunteers_dilemma.json"))
    assert code == 2 and out == ""
    assert "install 'gamellm[gambit]' or use --concept pure|team|correlated" in err


@pytest.mark.skipif(not pygambit_available(), reason="pygambit not installed")
def test_three_player_nash_with_gambit(capsys):
    data = run_json(capsys, str(EXAMPLES / "volunteers_dilemma.json"), "--all")
    assert len(data["equilibria"]) == 4
    assert all(eq["max_regret"] <= 1e-6 for eq in data["equilibria"])


def test_help_lists_methods(capsys):
    result = cli_run.run_cli(["solve", "--help"], capsys)
    assert result.returncode == 0
    assert "lemke-howson" in result.stdout and "support-enumeration" in result.stdout


@pytest.mark.slow
def test_console_script_end_to_end():
    """The installed `gamellm` command, as the README's first command runs it."""
    # a subprocess on purpose: this is the suite's test of the console script itself
    result = subprocess.run(
        [str(GAMELLM), "solve", str(EXAMPLES / "prisoners_dilemma.json"), "--json"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["equilibria"][0]["payoffs"] == {"Row": 1.0, "Col": 1.0}
    bad = subprocess.run(
        [str(GAMELLM), "solve", str(EXAMPLES / "nope.json")], capture_output=True, text=True
    )
    assert bad.returncode == 2 and bad.stdout == "" and bad.stderr.count("\n") == 1


def test_method_failure_exits_1(capsys, monkeypatch):
    from gamellm.games.equilibria import bimatrix

    monkeypatch.setattr(bimatrix, "vertex_enumeration", lambda game, **kw: [])
    monkeypatch.setattr(bimatrix, "lemke_howson_robust", lambda game, **kw: ([], False, "injected"))
    code, out, err = run_cli(capsys, str(EXAMPLES / "matching_pennies.json"), "--json")
    assert code == 1
    assert json.loads(out)["equilibria"] == []
    assert "failed: no Nash equilibrium found" in err


# ------------------------------------------------------------------------------ .nfg, --exact
def test_nfg_game_files_solve_and_all_lists_every_extreme_equilibrium(capsys):
    data = run_json(capsys, str(EXAMPLES / "von_stengel_6x6.nfg"), "--all")
    assert data["count"] == 75 and len(data["equilibria"]) == 75
    assert data["complete"] is True and data["exact"] is True
    assert data["method"] == "vertex-enumeration"
    assert all(eq["max_regret"] == 0.0 for eq in data["equilibria"])
    mixed = [
        eq
        for eq in data["equilibria"]
        if "/" in "".join(eq["fractions"]["strategies"]["1"].values())
    ]
    pure = run_json(capsys, str(EXAMPLES / "von_stengel_6x6.nfg"), "--concept", "pure", "--all")
    assert len(mixed) + pure["count"] == 75 and pure["count"] >= 1  # the rest are fractions
    floats = run_json(capsys, str(EXAMPLES / "von_stengel_6x6.nfg"), "--all", "--no-exact")
    assert floats["count"] == 75 and floats["exact"] is False and floats["complete"] is True
    assert "fractions" not in floats["equilibria"][0]
    one = run_json(capsys, str(EXAMPLES / "von_stengel_6x6_small.nfg"))
    assert one["count"] == 75 and len(one["equilibria"]) == 1


def test_exact_flag_gives_fractions(capsys):
    data = run_json(
        capsys,
        str(EXAMPLES / "battle_of_the_sexes.nfg"),
        "--all",
        "--exact",
        "--method",
        "support-enumeration",
    )
    mixed = [
        eq for eq in data["equilibria"] if "/" in eq["fractions"]["strategies"]["Alice"]["Opera"]
    ]
    assert mixed[0]["fractions"]["strategies"]["Alice"] == {"Opera": "3/5", "Football": "2/5"}
    assert mixed[0]["fractions"]["payoffs"] == {"Alice": "6/5", "Bob": "6/5"}
    assert data["exact"] is True and data["complete"] is False  # support enumeration
    assert "equal-size supports" in data["note"]


def test_table_says_whether_the_list_is_complete(capsys):
    code, _, err = run_cli(capsys, str(EXAMPLES / "stag_hunt.json"))
    assert code == 0 and "complete: every extreme equilibrium (3), exact fractions" in err
    code, _, err = run_cli(capsys, str(EXAMPLES / "stag_hunt.json"), "--method", "lemke-howson")
    assert code == 0 and "not complete: lemke-howson finds one equilibrium, not all" in err


@pytest.mark.skipif(not pygambit_available(), reason="pygambit not installed")
def test_three_players_say_plainly_the_list_is_not_complete(capsys):
    path = str(EXAMPLES / "volunteers_dilemma.json")
    data = run_json(capsys, path, "--all")
    assert data["complete"] is False and data["count"] == 4
    assert "some equilibria, not all" in data["note"]
    code, _, err = run_cli(capsys, path, "--all")
    assert code == 0 and "not complete: 3-player game: the mixed equilibria come from" in err
    pure = run_json(capsys, path, "--concept", "pure", "--all")
    assert pure["complete"] is True and pure["note"] == ""


def test_write_nfg_json_and_yaml(capsys, tmp_path):
    source = EXAMPLES / "von_stengel_6x6.nfg"
    for name in ("copy.nfg", "copy.json", "copy.yaml"):
        target = tmp_path / name
        data = run_json(capsys, str(source), "--write", str(target))
        assert data["count"] == 75
        again = run_json(capsys, str(target), "--all")
        assert again["count"] == 75
    from gamellm import NormalFormGame

    original = NormalFormGame.from_file(source)
    copy = NormalFormGame.from_file(tmp_path / "copy.nfg")
    assert copy.to_nfg() == original.to_nfg() and copy.comment == original.comment


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--write", "game.txt"], "--write: expected a file name ending in .nfg, .json, .yaml"),
        (["--write", "missing-dir/game.nfg"], "--write: cannot write 'missing-dir/game.nfg'"),
        (["--exact", "--concept", "pure"], "exact: exact arithmetic is for mixed Nash"),
        (["--exact", "--method", "gambit-lcp"], "exact: method gambit-lcp has no exact mode"),
    ],
)
def test_bad_write_and_exact_flags_exit_2(capsys, tmp_path, monkeypatch, args, fragment):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(capsys, str(EXAMPLES / "prisoners_dilemma.json"), *args)
    assert code == 2 and out == ""
    assert fragment in err and err.count("\n") == 1 and "Traceback" not in err


def test_exact_on_three_players_exits_2(capsys):
    code, out, err = run_cli(capsys, str(EXAMPLES / "volunteers_dilemma.json"), "--exact")
    assert code == 2 and out == "" and "exact: needs a 2-player game" in err


def test_malformed_nfg_exits_2_with_line_and_column(capsys, tmp_path):
    path = tmp_path / "bad.nfg"
    path.write_text('NFG 1 R "t" { "A" "B" } { 2 2 }\n1 2 3 4\n5 6 7 oops\n')
    code, out, err = run_cli(capsys, str(path), "--json")
    assert code == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert f"{path}:3:7: expected a payoff (a number such as 3, -1.5e3 or 3/4), got 'oops'" in err


def test_write_happens_only_after_a_solve_without_input_errors(capsys, tmp_path):
    target = tmp_path / "copy.nfg"
    path = str(EXAMPLES / "volunteers_dilemma.json")
    code, _, err = run_cli(capsys, path, "--exact", "--write", str(target))
    assert code == 2 and "exact: needs a 2-player game" in err and not target.exists()
    code, _, _ = run_cli(capsys, path, "--concept", "pure", "--write", str(target))
    assert code == 0 and target.exists()


def _pure_choice(data: dict) -> dict[str, str]:
    """The action each player of the selected (pure) equilibrium plays."""
    strategies = data["equilibria"][0]["strategies"]
    chosen = {}
    for player, probs in strategies.items():
        ((action, _),) = [(a, p) for a, p in probs.items() if p == 1.0]
        chosen[player] = action
    return chosen


def test_select_picks_among_several_equilibria(capsys):
    """Stag hunt: (Stag, Stag) pays (4, 4), (Hare, Hare) (3, 3). Welfare and payoff dominance
    pick Stag; risk dominance picks Hare (deviation losses 3 x 3 = 9 against 1 x 1 = 1)."""
    game = str(EXAMPLES / "stag_hunt.json")
    stag = {"Hunter1": "Stag", "Hunter2": "Stag"}
    hare = {"Hunter1": "Hare", "Hunter2": "Hare"}
    assert _pure_choice(run_json(capsys, game)) == stag  # the default rule: welfare
    assert _pure_choice(run_json(capsys, game, "--select", "welfare")) == stag
    assert _pure_choice(run_json(capsys, game, "--select", "payoff-dominance")) == stag
    risk = run_json(capsys, game, "--select", "risk-dominance", "--all")
    assert _pure_choice(risk) == hare
    assert risk["count"] == 3  # the rule orders the equilibria; it drops none
    code, out, err = run_cli(capsys, game, "--select", "safest")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "select: unknown rule 'safest'" in err


def test_weights_decide_welfare_selection_and_the_team_objective(capsys):
    """Battle of the sexes: (Opera, Opera) pays (3, 2), (Football, Football) (2, 3). Weighting
    Bob twice gives 7 against 8: Football; weighting Alice twice gives 8 against 7: Opera."""
    game = str(EXAMPLES / "battle_of_the_sexes.json")
    opera = {"Alice": "Opera", "Bob": "Opera"}
    football = {"Alice": "Football", "Bob": "Football"}
    for concept in ("nash", "team"):
        by_bob = run_json(capsys, game, "--concept", concept, "--weights", "1,2")
        by_alice = run_json(capsys, game, "--concept", concept, "--weights", "2,1")
        assert _pure_choice(by_bob) == football, concept
        assert _pure_choice(by_alice) == opera, concept
    code, out, err = run_cli(capsys, game, "--weights", "1,2,3")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "expected 2 numbers (one per player), got 3" in err


def test_ctrl_c_during_a_solve_exits_130_with_one_line(capsys, monkeypatch):
    import gamellm.cli.solve as solve_command

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(solve_command, "solve", interrupted)
    code, out, err = run_cli(capsys, str(EXAMPLES / "prisoners_dilemma.json"), "--json")
    assert code == 130 and out == ""
    assert err == "gamellm solve: interrupted\n"


def test_solve_given_a_scenario_says_so(capsys, tmp_path):
    path = tmp_path / "road.yaml"
    path.write_text(
        "dt: 0.1\nhorizon: 10\nroad: {lanes: {a: 0}, walls: [-1, 1]}\n"
        "players: [{name: A, x0: [0, 0, 0, 0.5]}]\n"
    )
    code, out, err = run_cli(capsys, str(path))
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "road.yaml: this is a scenario, not a game file" in err
    assert "Traceback" not in err
