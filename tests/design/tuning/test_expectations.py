"""Behaviour words and expectation checks on hand-made trajectories."""

from __future__ import annotations

import math

import numpy as np
import pytest
from jsonschema import Draft202012Validator

from gamellm.design.tuning.expectations import (
    CONDITION_NAMES,
    SIDES,
    ExpectBlock,
    Motion,
    check_expectation,
    parse_expectation,
)
from gamellm.errors import InputError
from gamellm.games.trajectory import list_scenarios, load_scenario
from gamellm.typed import DRAFT

LANES = {"left": 0.1, "right": -0.1}
PLAYERS = ["Red", "Green"]


def _traj(xs, ys, vs=None):
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    vs = np.full_like(xs, 0.6) if vs is None else np.asarray(vs, float)
    return np.stack([xs, ys, np.zeros_like(xs), vs], axis=1)


def _motion(green_y, green_x=None, red_y=None, green_v=None):
    n = len(green_y)
    red_x = np.linspace(0.5, 1.1, n)
    green_x = np.linspace(0.0, 1.6, n) if green_x is None else green_x
    red_y = np.full(n, 0.1) if red_y is None else red_y
    return Motion(
        states={"Red": _traj(red_x, red_y), "Green": _traj(green_x, green_y, green_v)},
        radii={"Red": 0.08, "Green": 0.08},
        lanes=LANES,
    )


def _check(block, motion):
    return check_expectation(parse_expectation(block, PLAYERS, LANES), motion)


def test_overtake_on_the_right_is_recognised_and_the_left_is_not():
    n = 11
    right = _motion(np.array([0.1, 0.05, -0.05, -0.1, -0.1, -0.1, -0.1, -0.1, -0.05, 0.0, 0.05]))
    left_y = np.full(n, 0.1)
    left_y[2:9] = 0.3  # off-road, but the side is what is checked here
    left = _motion(left_y)
    want_right = {"overtake": {"who": "Green", "whom": "Red", "side": "right"}}
    assert _check(want_right, right).ok
    result = _check(want_right, left)
    assert not result.ok
    assert "Instead Green overtakes Red on the left;" in result.feedback()
    assert result.margin < 0


def test_staying_behind_fails_overtake_and_passes_no_overtake():
    n = 11
    behind = _motion(
        np.full(n, 0.1), green_x=np.linspace(0.0, 0.9, n), green_v=np.linspace(0.9, 0.6, n)
    )
    overtake = _check({"overtake": {"who": "Green", "whom": "Red"}}, behind)
    assert not overtake.ok and "stays behind Red" in overtake.feedback()
    ok = _check(
        [
            {"no_overtake": {"who": "Green", "whom": "Red"}},
            {"slows_down": {"who": "Green"}},
            {"stays_in_lane": {"who": "Red", "lane": "left"}},
        ],
        behind,
    )
    assert ok.ok, ok.feedback()
    assert ok.margin > 0


def test_lane_and_ahead_conditions_and_collisions():
    n = 11
    m = _motion(np.array([0.1, 0.0, -0.1] + [-0.1] * (n - 3)))
    assert _check({"lane_at_end": {"who": "Green", "lane": "right"}}, m).ok
    assert not _check({"lane_at_end": {"who": "Green", "lane": "left"}}, m).ok
    assert _check({"ahead_at_end": {"who": "Green", "of": "Red"}}, m).ok
    assert _check({"behind_at_end": {"who": "Red", "of": "Green"}}, m).ok
    assert not _check({"stays_in_lane": {"who": "Green"}}, m).ok
    # Same lane, Green driven through Red: a collision fails every expectation.
    crash = _motion(np.full(n, 0.1))
    result = _check({"ahead_at_end": {"who": "Green", "of": "Red"}}, crash)
    assert not result.ok and "collide" in result.feedback()


def test_unsolved_game_fails_with_the_solver_message():
    result = check_expectation([], None, solved=False, solver_message="max iterations")
    assert not result.ok and "max iterations" in result.feedback()
    assert result.margin == -math.inf


@pytest.mark.parametrize(
    ("block", "field"),
    [
        ({"overtake": {"who": "Blue", "whom": "Red"}}, "expect.overtake.who"),
        ({"overtake": {"who": "Green"}}, "expect: missing key 'whom' in overtake"),
        (
            {"overtake": {"who": "Green", "whom": "Red", "side": "up"}},
            "expect: overtake.side: Input should be 'left' or 'right'",
        ),
        ({"lane_at_end": {"who": "Green", "lane": "middle"}}, "expect.lane_at_end.lane"),
        ({"fly": {"who": "Green"}}, "expect: unknown key 'fly'"),
        ({"overtak": {"who": "Green"}}, "unknown key 'overtak' (did you mean 'overtake'?)"),
        (
            {"slows_down": {"who": "Green", "by": float("nan")}},
            "expect: slows_down.by: Input should be a finite number",
        ),
        ({"ahead_at_end": {"who": "Green", "of": "Green"}}, "expect.ahead_at_end.of"),
        ([{"slows_down": {"who": "Green"}, "x": 1}], "unknown key 'x' in [0]"),
    ],
)
def test_bad_expect_blocks_name_the_field(block, field):
    with pytest.raises(InputError) as err:
        parse_expectation(block, PLAYERS, LANES)
    assert field in str(err.value)


EXPECT_SCHEMA = {"$schema": DRAFT, **ExpectBlock.model_json_schema()}
EXPECT = Draft202012Validator(EXPECT_SCHEMA)


def test_the_expect_schema_is_the_parsers_model():
    Draft202012Validator.check_schema(EXPECT_SCHEMA)
    defs = EXPECT_SCHEMA["$defs"]
    assert tuple(defs["Conditions"]["properties"]) == CONDITION_NAMES
    assert defs["Pass"]["required"] == ["who", "whom"]
    assert defs["Pass"]["properties"]["side"]["enum"] == list(SIDES)


@pytest.mark.parametrize("name", [n for n in list_scenarios() if n.startswith("tune_")])
def test_every_shipped_expect_block_passes_schema_and_parser(name):
    scenario = load_scenario(name)
    block = scenario.raw["expect"]
    assert EXPECT.is_valid(block)
    assert parse_expectation(block, scenario.players, scenario.road.lanes)


@pytest.mark.parametrize(
    "block",
    [
        None,
        {},
        [{"slows_down": {"who": "Green", "by": 0.1}}, {"slows_down": {"who": "Red"}}],
        {"stays_in_lane": {"who": "Red"}, "keeps_speed": {"who": "Green", "tol": 0}},
    ],
)
def test_accepted_expect_blocks_pass_both(block):
    parse_expectation(block, PLAYERS, LANES)
    assert EXPECT.is_valid(block)


@pytest.mark.parametrize(
    "block",
    [
        {"overtake": {"who": "Green"}},
        {"overtake": {"who": "Green", "whom": "Red", "side": "up"}},
        {"overtake": {"who": "Green", "whom": "Red", "speed": 1}},
        {"fly": {"who": "Green"}},
        {"slows_down": {"who": "Green", "by": -0.1}},
        {"slows_down": {"who": "Green", "by": "much"}},
        {"slows_down": "Green"},
        [{"slows_down": {"who": "Green"}, "keeps_speed": {"who": "Red"}}],
        [{}],
        ["slows_down"],
        "overtake",
    ],
)
def test_structurally_bad_expect_blocks_fail_both(block):
    with pytest.raises(InputError):
        parse_expectation(block, PLAYERS, LANES)
    assert not EXPECT.is_valid(block)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "overtake:",
            "overtak:",
            "s.yaml: expect: unknown key 'overtak' (did you mean 'overtake'?) (line 11, column 3)",
        ),
        (
            "who: Green, whom: Red",
            "who: Blue, whom: Red",
            "s.yaml: expect.overtake.who: unknown player 'Blue' (players: Red, Green) "
            "(line 11, column 14)",
        ),
    ],
)
def test_an_expect_mistake_names_the_file_line_and_column(tmp_path, old, new, message):
    from gamellm.design.tuning import scenario_expectation
    from gamellm.games.trajectory.loading import _scenario_dir

    text = (_scenario_dir() / "tune_force_overtake.yaml").read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "s.yaml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    with pytest.raises(InputError) as err:
        scenario_expectation(load_scenario(path))
    assert str(err.value) == message
