"""`gamellm drive`: JSON output, exit codes 0/1/2, plots, MPC."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from gamellm.cli import main
from gamellm.games.trajectory import load_scenario


def _run(capsys, *argv):
    code = main(["drive", *argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_drive_json_solved(capsys):
    code, out, _ = _run(capsys, "highway", "--json")
    assert code == 0
    data = json.loads(out)
    for key in (
        "success",
        "status",
        "message",
        "iterations",
        "solve_ms",
        "max_violation",
        "trajectories",
        "behaviour",
    ):
        assert key in data
    assert data["success"] is True
    assert len(data["trajectories"]["Red"]["states"]) == 20
    assert data["behaviour"]["ahead_at_end"] == "Red"


@pytest.mark.slow
def test_drive_params_overtake_and_png(capsys, tmp_path):
    params = tmp_path / "p.json"
    params.write_text(
        json.dumps({"Green": {"target_lane": "right", "w_lane": 0.5}, "Red": {"w_lane": 5.0}})
    )
    png = tmp_path / "fig.png"
    code, out, _ = _run(capsys, "highway", "--params", str(params), "--plot", str(png), "--json")
    assert code == 0
    data = json.loads(out)
    assert data["behaviour"]["overtakes"] == []  # 2 s: Green only draws level
    assert data["behaviour"]["draws_level"][0]["side"] == "right"
    assert png.stat().st_size > 1000 and png.read_bytes()[:4] == b"\x89PNG"


def test_drive_bad_params_exit_2_one_line(capsys, tmp_path):
    params = tmp_path / "p.json"
    params.write_text(json.dumps({"Green": {"w_lane": 1e9}}))
    code, out, err = _run(capsys, "highway", "--params", str(params), "--json")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "Green.w_lane" in err


def test_drive_bad_scenario_exit_2(capsys, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "name: x\ndt: 0.1\nhorizon: 10\nroad: {lanes: {a: 0}}\n"
        "players: [{name: A, x0: [0, 0, 0, 0.5]}]\n"
    )
    code, out, err = _run(capsys, str(path), "--json")
    assert code == 2 and out == "" and "missing key 'walls' in road" in err


@pytest.mark.slow
def test_drive_unsolvable_exit_1(capsys, tmp_path):
    data = load_scenario("highway").raw
    data = dict(data, obstacles=[{"x": 1.3, "y": 0.0, "radius": 0.35}])
    data["road"] = dict(data["road"], speed_limits=[0.5, 1.5])
    path = tmp_path / "blocked.yaml"
    path.write_text(yaml.safe_dump(data))
    code, out, _ = _run(capsys, str(path), "--json")
    assert code == 1
    result = json.loads(out)
    assert result["success"] is False and result["message"]


@pytest.mark.slow
def test_drive_mpc_gif(capsys, tmp_path):
    gif = tmp_path / "anim.gif"
    code, out, _ = _run(capsys, "highway", "--mpc", "4", "--plot", str(gif), "--json")
    assert code == 0
    data = json.loads(out)
    assert data["mpc"]["steps"] == 4 and data["mpc"]["rate_hz"] > 0
    assert len(data["trajectories"]["Green"]["states"]) == 5
    assert gif.read_bytes()[:3] == b"GIF"


def test_drive_text_output_goes_to_stderr(capsys):
    code, out, err = _run(capsys, "b3")
    assert code == 0 and out == "" and "b3: solved" in err


def _no_solving(monkeypatch):
    """Make any solve fail the test: a flag error must be found before the game is solved."""
    import gamellm.games.trajectory as trajectory

    def solved(*args, **kwargs):
        raise AssertionError("the game was solved despite a bad flag")

    monkeypatch.setattr(trajectory, "solve_game", solved)
    monkeypatch.setattr(trajectory, "simulate_mpc", solved)


@pytest.mark.parametrize("steps", ["0", "-3", "1001"])
def test_drive_mpc_out_of_range_exit_2_one_line(capsys, monkeypatch, steps):
    _no_solving(monkeypatch)
    code, out, err = _run(capsys, "highway", "--mpc", steps, "--json")
    assert code == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert f"--mpc: expected a number of steps in [1, 1000], got {steps}" in err


def test_drive_mpc_not_a_number_is_a_usage_error(capsys, monkeypatch):
    _no_solving(monkeypatch)
    with pytest.raises(SystemExit) as stop:
        main(["drive", "highway", "--mpc", "ten"])
    assert stop.value.code == 2 and "--mpc: invalid int value: 'ten'" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["fig.jpg", "fig", "fig.png.txt", "anim.GIFF"])
def test_drive_plot_needs_a_png_or_gif_name_exit_2_one_line(capsys, monkeypatch, tmp_path, name):
    _no_solving(monkeypatch)
    target = tmp_path / name
    code, out, err = _run(capsys, "highway", "--plot", str(target), "--json")
    assert code == 2 and out == "" and err.count("\n") == 1 and "Traceback" not in err
    assert f"--plot: expected a .png or .gif file name, got {str(target)!r}" in err
    assert not target.exists()


def test_drive_plot_extension_is_read_in_any_case(capsys, tmp_path):
    png = tmp_path / "FIG.PNG"
    code, out, _ = _run(capsys, "highway", "--plot", str(png), "--json")
    assert code == 0 and json.loads(out)["plot"] == str(png)
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_drive_plot_that_cannot_be_written_keeps_the_solution(capsys, tmp_path):
    taken = tmp_path / "fig.png"
    taken.mkdir()  # a folder of that name: the figure cannot be written there
    code, out, err = _run(capsys, "highway", "--plot", str(taken), "--json")
    data = json.loads(out)
    assert code == 0 and data["success"] is True and data["plot"] is None
    assert data["plot_error"].startswith(f"cannot write {taken}")
    assert f"gamellm drive: warning: cannot write {taken}" in err


GOOD = """name: t
dt: 0.1
horizon: 10
road: {lanes: {left: 0.1, right: -0.1}, walls: [-0.2, 0.2]}
players:
  - {name: A, x0: [0, 0.1, 0, 0.5], radius: 0.08}
"""


@pytest.mark.parametrize(
    ("old", "new", "needle"),
    [
        ("name: t", "name: t\nobstacle: []", "unknown key 'obstacle' (did you mean 'obstacles'?)"),
        ("radius: 0.08", "raduis: 0.08", "unknown key 'raduis' in players[0]"),
        ("name: t", "name: t\nwals: 3", "unknown key 'wals'"),
        ("horizon: 10", "horizn: 40", "unknown key 'horizn' (did you mean 'horizon'?) (line 3"),
    ],
)
def test_drive_names_an_unknown_key_exit_2_one_line(capsys, tmp_path, old, new, needle):
    path = tmp_path / "s.yaml"
    path.write_text(GOOD.replace(old, new))
    code, out, err = _run(capsys, str(path), "--json")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err


def test_drive_given_a_game_file_says_so(capsys):
    game = Path(__file__).resolve().parents[2] / "examples" / "prisoners_dilemma.json"
    code, out, err = _run(capsys, str(game))
    assert code == 2 and out == ""
    assert (
        err.count("\n") == 1
        and "prisoners_dilemma.json: this is a game file, not a scenario" in err
    )
