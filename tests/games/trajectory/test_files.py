"""Scenario and parameter files: shipped scenarios load, bad files name the field."""

from __future__ import annotations

import math

import pytest

from gamellm.errors import InputError
from gamellm.games.trajectory import (
    PARAM_BOUNDS,
    PARAM_FIELDS,
    list_scenarios,
    load_params,
    load_scenario,
    validate_params,
)


def test_shipped_scenarios_load():
    assert {"highway", "b1", "b3"} <= set(list_scenarios())
    sc = load_scenario("highway")
    assert sc.players == ["Red", "Green"]
    assert sc.road.lanes == {"left": 0.1, "right": -0.1}
    assert sc.road.walls == (-0.2, 0.2)
    red, green = sc.player("Red"), sc.player("Green")
    assert red.x0 == (0.5, 0.1, 0.0, 0.6) and green.x0 == (0.0, 0.1, 0.0, 0.9)
    assert len(load_scenario("b3").players) == 3
    assert load_scenario("b1").horizon == 41


def test_bounds_are_finite_for_every_numeric_field():
    assert set(PARAM_FIELDS) - set(PARAM_BOUNDS) == {"target_lane"}
    for lo, hi in PARAM_BOUNDS.values():
        assert math.isfinite(lo) and math.isfinite(hi) and lo < hi


def test_validate_params_merges_and_keeps_scenario_values():
    sc = load_scenario("highway")
    full = validate_params({"Green": {"target_lane": "right", "w_lane": 0.05}}, sc)
    assert full["Green"]["target_lane"] == "right" and full["Green"]["w_lane"] == 0.05
    assert full["Green"]["target_speed"] == 0.9 and full["Red"]["target_lane"] == "left"
    assert set(full["Red"]) == set(PARAM_FIELDS)


@pytest.mark.parametrize(
    "overrides,needle",
    [
        ({"Blue": {}}, "params: Blue: unknown player"),
        ({"Green": {"w_fun": 1.0}}, "unknown key 'w_fun' in Green"),
        ({"Green": {"target_lane": "middle"}}, "Green.target_lane: unknown lane"),
        ({"Green": {"w_lane": float("nan")}}, "Green.w_lane: Input should be a finite"),
        ({"Green": {"w_lane": 5000}}, "Green.w_lane: Input should be less than"),
        ({"Green": {"w_lane": True}}, "Green.w_lane: Input should be a valid number"),
        ({"Green": {"target_speed": 3.0}}, "Green.target_speed: 3 is outside"),
        ({"Green": {"w_speed": "high"}}, "Green.w_speed"),
        ({"Green": 3}, "params: Green: expected a mapping"),
        ([1, 2], "params"),
    ],
)
def test_bad_params_name_the_field(overrides, needle):
    sc = load_scenario("highway")
    with pytest.raises(InputError) as err:
        validate_params(overrides, sc)
    assert needle in str(err.value)
    assert "\n" not in str(err.value)


def test_load_params_file_errors(tmp_path):
    sc = load_scenario("highway")
    bad = tmp_path / "p.json"
    bad.write_text("{not json")
    with pytest.raises(InputError, match="not valid JSON"):
        load_params(bad, sc)
    with pytest.raises(InputError, match="cannot read"):
        load_params(tmp_path / "missing.json", sc)
    good = tmp_path / "g.json"
    good.write_text('{"Red": {"w_lane": 2.0}}')
    assert load_params(good, sc)["Red"]["w_lane"] == 2.0


GOOD = """
name: t
dt: 0.1
horizon: 10
road: {lanes: {left: 0.1, right: -0.1}, walls: [-0.2, 0.2], speed_limits: [0.0, 1.5]}
players:
  - {name: A, x0: [0, 0.1, 0, 0.5], radius: 0.08}
"""


@pytest.mark.parametrize(
    "old,new,needle",
    [
        ("dt: 0.1", "dt: -1", "dt"),
        ("horizon: 10", "horizon: 1.5", "horizon"),
        ("x0: [0, 0.1, 0, 0.5]", "x0: [0, 0.1]", "players[0].x0"),
        ("radius: 0.08", "radius: 0", "players[0].radius"),
        ("walls: [-0.2, 0.2]", "walls: [0.2, -0.2]", "road.walls"),
        ("left: 0.1", "left: 0.5", "road.lanes.left"),
        ("speed_limits: [0.0, 1.5]", "speed_limits: nope", "road.speed_limits"),
        ("name: A,", "name: '',", "players[0].name"),
        ("radius: 0.08}", "radius: 0.08, params: {w_lane: -1}}", "players[0].params.w_lane"),
        ("name: t", "name: t\ncontrol_bounds: {steer: [1, -1]}", "control_bounds.steer"),
        ("name: t", "name: t\nobstacles: [{x: 1, y: 0}]", "missing key 'radius' in obstacles[0]"),
        ("name: t", "name: t\nsolver: {tol: -1}", "solver.tol"),
        ("name: t", "name: t\nsolver: {armijo: 5}", "solver.armijo: Input should be less than 1"),
        (
            "name: t",
            "name: t\nsolver: {max_outer: 2.5}",
            "solver.max_outer: Input should be a valid integer",
        ),
        ("name: t", "name: t\nsolver: {tol: 1e999}", "solver.tol"),
        ("x0: [0, 0.1, 0, 0.5]", "x0: [0, 0.1, 0, " + "9" * 400 + "]", "players[0].x0"),
        ("horizon: 10", "horizon: 10\nhorizon: 40", "the key 'horizon' is written twice"),
    ],
)
def test_bad_scenarios_name_the_field(tmp_path, old, new, needle):
    assert old in GOOD
    path = tmp_path / "s.yaml"
    path.write_text(GOOD.replace(old, new))
    with pytest.raises(InputError) as err:
        sc = load_scenario(path)
        from gamellm.games.trajectory import TrajectoryGame, solve_game

        solve_game(TrajectoryGame(sc))  # solver options are checked when used
    assert needle in str(err.value), str(err.value)


def test_unreadable_and_unknown_scenarios(tmp_path):
    broken = tmp_path / "b.yaml"
    broken.write_text("road: [unclosed")
    with pytest.raises(InputError, match="not valid YAML"):
        load_scenario(broken)
    with pytest.raises(InputError, match="no file or shipped scenario"):
        load_scenario("no_such_scenario")
    dup = tmp_path / "d.yaml"
    dup.write_text(GOOD + "  - {name: A, x0: [1, 0.1, 0, 0.5]}\n")
    with pytest.raises(InputError, match=r"players\[1\].name"):
        load_scenario(dup)


# The mistakes a new user makes, each named with the key, the line and the column.
MISTAKES = [
    (
        "name: t",
        "name: t\nobstacle: [{x: 1, y: 0, radius: 0.1}]",
        "s.yaml: unknown key 'obstacle' (did you mean 'obstacles'?) (line 3, column 1)",
    ),
    (
        "radius: 0.08}",
        "raduis: 0.08}",
        "s.yaml: unknown key 'raduis' in players[0] (did you mean 'radius'?) (line 7, column 37)",
    ),
    ("name: t", "name: t\nextra: 3", "s.yaml: unknown key 'extra'; known keys: control_bounds,"),
    (
        "horizon: 10",
        "horizn: 40",
        "s.yaml: unknown key 'horizn' (did you mean 'horizon'?) (line 4, column 1)",
    ),
]


@pytest.mark.parametrize(("old", "new", "line"), MISTAKES)
def test_a_misspelt_or_unknown_key_is_named_where_it_is(tmp_path, old, new, line):
    path = tmp_path / "s.yaml"
    path.write_text(GOOD.replace(old, new))
    with pytest.raises(InputError) as err:
        load_scenario(path)
    assert str(err.value).startswith(line), str(err.value)


def test_a_game_file_is_named_as_such(tmp_path):
    path = tmp_path / "pd.yaml"
    path.write_text("players: [A, B]\nactions: [[C, D], [C, D]]\npayoffs: [[[1, 0], [0, 1]]]\n")
    with pytest.raises(InputError, match=r"^pd.yaml: this is a game file, not a scenario$"):
        load_scenario(path)


def test_a_params_file_key_is_named_with_its_line(tmp_path):
    path = tmp_path / "p.json"
    path.write_text('{\n  "Green": {"w_lan": 2.0}\n}\n')
    with pytest.raises(InputError) as err:
        load_params(path, load_scenario("highway"))
    assert str(err.value) == (
        "params file p.json: unknown key 'w_lan' in Green (did you mean 'w_lane'?) "
        "(line 2, column 13)"
    )
