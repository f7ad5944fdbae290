"""`gamellm drive`: JSON output, exit codes 0/1/2, plots, MPC."""

from __future__ import annotations

import json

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
    assert err.count("\n") == 1 and "params.Green.w_lane" in err


def test_drive_bad_scenario_exit_2(capsys, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("name: x\ndt: 0.1\nhorizon: 10\nroad: {lanes: {a: 0}}\nplayers: []\n")
    code, out, err = _run(capsys, str(path), "--json")
    assert code == 2 and out == "" and "road.walls" in err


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
