"""Generated highways (`highway_scenario`, `gamellm scenario highway`): the shipped highway8 and
highway16 are the generator's output, they solve with the real solver (valid between knots),
some car overtakes, a written file drives, and a size out of range is one line."""

from __future__ import annotations

import itertools
import json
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
    shift_warm_start,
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


def test_drive_json_says_how_many_car_pairs_it_constrained(tmp_path, capsys):
    out = tmp_path / "six.yaml"
    made = run_cli(["scenario", "highway", "--cars", "6", "--seed", "1", "--out", str(out)], capsys)
    assert made.returncode == 0, made.stderr
    drove = run_cli(["drive", str(out), "--json"], capsys)
    assert drove.returncode == 0, drove.stderr
    data = json.loads(drove.stdout)
    assert data["pairs"] == 15  # 6 cars: the pruning applies from 6 on
    assert isinstance(data["pairs_kept"], int) and 1 <= data["pairs_kept"] <= 15
    two = json.loads(run_cli(["drive", "highway", "--json"], capsys).stdout)
    assert two["pairs"] == 1 and two["pairs_kept"] is None  # every pair constrained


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


def _boxes_overlap(game, X, margin, i, j):
    widen = margin * game.radii
    lo_x = X[:, :, 0].min(axis=1) - widen
    hi_x = X[:, :, 0].max(axis=1) + widen
    lo_y = X[:, :, 1].min(axis=1) - widen
    hi_y = X[:, :, 1].max(axis=1) + widen
    return lo_x[i] <= hi_x[j] and lo_x[j] <= hi_x[i] and lo_y[i] <= hi_y[j] and lo_y[j] <= hi_y[i]


@pytest.mark.parametrize("seed", range(5))
def test_the_sweep_and_prune_finds_exactly_the_overlapping_boxes(seed):
    from gamellm.games.trajectory.pairs import near_pairs

    game = TrajectoryGame(scenario_from_dict(highway_scenario(9, seed=seed)))
    rng = np.random.default_rng(seed)
    X = rng.normal(scale=[2.0, 0.3, 0.1, 0.1], size=(game.M, game.N, 4)).cumsum(axis=1) * 0.1
    X[:, :, 0] += rng.uniform(0.0, 20.0, size=(game.M, 1))  # cars spread along the road
    X[:, :, 1] += rng.uniform(-2.0, 2.0, size=(game.M, 1))  # and across it
    found = []
    for margin in (0.0, 0.5, 1.0, 3.0, 10.0, 1000.0):
        expected = tuple(p for p in game.pairs if _boxes_overlap(game, X, margin, *p))
        found.append(near_pairs(game, X, margin))
        assert found[-1] == expected
    assert all(set(a) <= set(b) for a, b in itertools.pairwise(found))  # wider keeps more
    assert any(0 < len(f) < len(game.pairs) for f in found)  # some margin keeps only some
    assert len(found[-1]) == len(game.pairs)


def test_highway8_with_near_pairs_only_is_the_equilibrium_of_every_pair():
    game = TrajectoryGame(load_scenario("highway8"))
    pruned = solve_game(game)
    every = solve_game(game, options=SolverOptions(prune_pairs_from=0))
    assert pruned.success and every.success
    assert pruned.pairs_kept is not None and pruned.pairs_kept < len(game.pairs)
    assert every.pairs_kept is None and f"on {pruned.pairs_kept} of 28 pairs" in pruned.message
    for name in game.players:
        assert np.allclose(pruned.states[name], every.states[name], atol=1e-6)
    assert pruned.constraint_violation < 1e-3
    assert pruned.between_knots["collisions"] == []


def test_a_pair_left_out_that_the_solution_violates_is_added_and_solved_again(monkeypatch):
    from gamellm.games.trajectory import pairs, solver

    calls = []
    real = pairs.near_pairs

    def nothing_near_at_first(game, X, margin):
        calls.append(margin)
        return () if len(calls) == 1 else real(game, X, margin)

    monkeypatch.setattr(solver, "near_pairs", nothing_near_at_first)
    game = TrajectoryGame(load_scenario("highway8"))
    res = solve_game(game)
    assert res.success, res.message
    assert len(calls) >= 2 and calls[1] == 2 * calls[0]  # widened after the first solve
    assert res.pairs_kept is not None and res.pairs_kept > 0
    assert res.between_knots["collisions"] == [] and res.constraint_violation < 1e-3


@pytest.mark.slow
def test_a_receding_horizon_loop_carries_the_kept_pairs_and_their_multipliers():
    from gamellm.games.trajectory import simulate_mpc

    game = TrajectoryGame(load_scenario("highway8"))
    mpc = simulate_mpc(game, None, 4)
    assert mpc.success, mpc.message
    first = solve_game(game)
    shifted = shift_warm_start(game, first.warm, 1)
    assert shifted.pairs == first.warm.pairs
    assert shifted.lam.size == game.with_pairs(first.warm.pairs).n_con


def test_multipliers_follow_their_pairs_into_another_pair_set():
    from gamellm.games.trajectory.solver import WarmStart, _warm_for

    game = TrajectoryGame(load_scenario("highway8"))
    small, large = ((0, 1), (2, 3)), ((0, 1), (1, 2), (2, 3))
    source = game.with_pairs(small)
    lam = np.arange(source.n_con, dtype=float)
    moved = _warm_for(game.with_pairs(large), WarmStart(np.zeros(game.n), lam, 1.0, small))
    target = game.with_pairs(large)
    rows = moved.lam[target.con_slices[0]].reshape(3, game.T)
    old = lam[source.con_slices[0]].reshape(2, game.T)
    assert np.array_equal(rows[0], old[0]) and np.array_equal(rows[2], old[1])
    assert not rows[1].any()  # the new pair starts at zero
    rest = slice(target.con_slices[1].start, None)
    assert np.array_equal(moved.lam[rest], lam[source.con_slices[1].start :])
    assert moved.pairs == large
