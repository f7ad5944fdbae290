"""Generated highways (`highway_scenario`, `gamellm scenario highway`): the shipped highway8 and
highway16 are the generator's output, they solve with the real solver (valid between knots),
some car overtakes, a written file drives, and a size out of range is one line."""

from __future__ import annotations

import itertools
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from tests.cli_run import run_cli

from gamellm.errors import InputError
from gamellm.games.trajectory import (
    SolverOptions,
    TrajectoryGame,
    load_scenario,
    scenario_from_dict,
    solve_game,
    summarize_behaviour,
)
from gamellm.games.trajectory.generate import highway_scenario
from gamellm.games.trajectory.kkt import BANDED_MAX_KL
from gamellm.games.trajectory.loading import _scenario_dir


@pytest.mark.parametrize("cars", [8, 16])
def test_the_shipped_highways_are_the_generators_output(cars):
    shipped = yaml.safe_load((_scenario_dir() / f"highway{cars}.yaml").read_text())
    assert shipped == highway_scenario(cars)


def test_the_layout_is_seeded_and_has_overtakers_of_both_kinds():
    a, b = highway_scenario(12, seed=3), highway_scenario(12, seed=3)
    assert a == b and a != highway_scenario(12, seed=4)
    params = [p["params"] for p in a["players"]]
    lanes = [p["x0"][1] for p in a["players"]]
    assert set(lanes) == {0.2, -0.2}  # the middle lane starts empty
    keeps = [p for p in params if p["target_speed"] == 1.0 and p["target_lane"] != "middle"]
    moves = [p for p in params if p["target_lane"] == "middle"]
    assert keeps and moves
    xs = sorted((p["x0"][1], p["x0"][0]) for p in a["players"])
    same_lane_gaps = [x2 - x1 for (y1, x1), (y2, x2) in itertools.pairwise(xs) if y1 == y2]
    assert min(same_lane_gaps) > 2 * 0.08  # no two cars start overlapping


def test_highway8_solves_valid_between_knots_and_a_car_overtakes():
    scenario = load_scenario("highway8")
    result = solve_game(TrajectoryGame(scenario))
    assert result.success, result.message
    assert result.max_violation < 1e-3
    behaviour = summarize_behaviour(result, scenario)
    assert behaviour.overtakes and behaviour.collisions == [] and behaviour.wall_violations == []


@pytest.mark.slow
def test_highway16_solves_with_superlu():
    game = TrajectoryGame(load_scenario("highway16"))
    assert game.pattern.kl > BANDED_MAX_KL and game.pattern.method_for("auto") == "splu"
    result = solve_game(game)
    assert result.success, result.message
    assert result.max_violation < 1e-3


def test_auto_picks_the_banded_lu_for_few_cars_and_both_factorisations_agree():
    game = TrajectoryGame(scenario_from_dict(highway_scenario(3)))
    assert game.pattern.method_for("auto") == "banded"
    rng = np.random.default_rng(0)
    solved = solve_game(game)
    costs = game.cost_arrays(game.resolve_params(None))
    ev = game.pattern.evaluate(solved.warm.w, game.x0, costs, solved.warm.lam, 1.0)
    data = game.pattern.jacobian(ev, costs, 1.0, 1e-4)
    rhs = rng.normal(size=game.n)
    banded = game.pattern.solve(data, rhs, "banded")
    assert np.allclose(banded, game.pattern.solve(data, rhs, "splu"), atol=1e-8)
    with pytest.raises(ValueError, match="linear_solver: expected one of auto, banded, splu"):
        game.pattern.solve(data, rhs, "dense")
    forced = solve_game(game, options=SolverOptions(linear_solver="splu"))
    assert forced.success and np.allclose(forced.warm.w, solved.warm.w, atol=1e-6)


@pytest.mark.parametrize(("cars", "horizon", "gap"), [(1, 41, 0.6), (65, 41, 0.6), (4, 1, 0.6)])
def test_sizes_out_of_range_name_what_is_wrong(cars, horizon, gap):
    with pytest.raises(InputError, match=r"^(cars|horizon): expected"):
        highway_scenario(cars, horizon=horizon, gap=gap)


def test_the_command_writes_a_file_that_drives(tmp_path, capsys):
    out = tmp_path / "five.yaml"
    done = run_cli(["scenario", "highway", "--cars", "5", "--seed", "7", "--out", str(out)], capsys)
    assert done.returncode == 0 and "written to" in done.stderr
    assert yaml.safe_load(out.read_text()) == highway_scenario(5, seed=7)
    drove = run_cli(["drive", str(out), "--json"], capsys)
    assert drove.returncode == 0, drove.stderr
    shown = run_cli(["scenario", "highway", "--cars", "2"], capsys)
    assert yaml.safe_load(shown.stdout) == highway_scenario(2)


def test_a_size_out_of_range_on_the_command_is_one_line(capsys):
    done = run_cli(["scenario", "highway", "--cars", "1"], capsys)
    assert done.returncode == 2
    assert len(done.stderr.strip().splitlines()) == 1 and "--cars" in done.stderr


@pytest.mark.slow
def test_the_benchmark_prints_floor_lines(tmp_path):
    script = Path(__file__).resolve().parents[3] / "benchmarks" / "trajectory.py"
    done = subprocess.run(
        [sys.executable, str(script), "--runs", "3", "--only", "B1,highway8,B2-MPC"],
        capture_output=True,
        text=True,
        timeout=600,
        check=True,
    )
    lines = [yaml.safe_load(line) for line in done.stdout.splitlines()]
    rows = {line["problem"]: line for line in lines if "floor_ratio" in line}
    assert set(rows) == {"B1", "highway8", "B2-MPC"}
    for row in rows.values():
        assert row["floor_ms"] > 0 and row["floor_ratio"] >= 1.0 and row["warm_median_ms"] > 0
    assert rows["B2-MPC"]["mpc_rate_hz"] > 0
