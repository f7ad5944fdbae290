"""The tuning suite: generated from a seed, shipped as drive-suite, split by seed, every
scenario solvable with its template's own parameters (the real solver), strict to read."""

from __future__ import annotations

from collections import Counter

import pytest

from gamellm.design.tuning.baseline import neutral_start
from gamellm.design.tuning.behaviours import TEMPLATES
from gamellm.design.tuning.motion import motion_template
from gamellm.design.tuning.scene import motion_of
from gamellm.design.tuning.schema import lane_names, player_names
from gamellm.design.tuning.suite import (
    HELDOUT_FROM,
    generate_suite,
    load_suite,
    meets,
    suite_yaml,
    suites_dir,
)
from gamellm.errors import InputError
from gamellm.games.trajectory import TrajectoryGame, solve_game
from gamellm.readers import load_yaml


@pytest.fixture(scope="module")
def shipped():
    return load_suite("drive-suite")


def test_the_shipped_suite_covers_every_template_in_both_parts(shipped):
    assert len(shipped.cases) >= 40
    parts = Counter(c.part for c in shipped.cases)
    assert parts["heldout"] >= 40 and parts["tuning"] >= 8
    for part in ("tuning", "heldout"):
        assert {c.template for c in shipped.cases if c.part == part} == set(TEMPLATES)
    assert {len(c.scenario.players) for c in shipped.cases} == {2, 3, 4}
    assert {len(c.scenario.road.lanes) for c in shipped.cases} == {2, 3}
    assert all((c.seed >= HELDOUT_FROM) == (c.part == "heldout") for c in shipped.cases)


@pytest.mark.slow
def test_the_parts_are_selected_by_name(shipped):
    heldout = load_suite("drive-suite:heldout")
    tuning = load_suite("drive-suite:tuning")
    assert {c.part for c in heldout.cases} == {"heldout"} and heldout.label.endswith(":heldout")
    assert {c.part for c in tuning.cases} == {"tuning"}
    assert len(heldout.cases) + len(tuning.cases) == len(shipped.cases)


def test_the_ground_truth_speaks_stage_ones_vocabulary(shipped):
    for case in shipped.cases:
        template = motion_template(player_names(case.scenario), lane_names(case.scenario))
        slots = {s.key: s for s in template.slots[template.cars[0]]}
        assert set(case.truth) == set(case.scenario.players)
        for fact in case.truth.values():
            assert fact["lane"] in slots["lane"].options
            assert slots["speed"].kind == "num" and fact["speed"] >= 0
            assert set(fact["ahead_of"]) <= set(case.scenario.players)
        assert len(slots["place"].options) == len(template.cars)


@pytest.mark.slow
def test_who_ends_ahead_is_stated_for_the_pairs_each_template_is_about(shipped):
    """Every template but lane_change (whose order the draw leaves open) states who ends ahead
    of whom, and the template's own parameters, solved, end that way."""
    for case in shipped.cases:
        pairs = [(car, other) for car, f in case.truth.items() for other in f["ahead_of"]]
        if case.template == "lane_change":
            assert not pairs
            continue
        expected = len(case.scenario.players) - 1 if case.template == "platoon" else 1
        assert len(pairs) == expected, case.id
        result = solve_game(TrajectoryGame(case.scenario), params=case.params)
        motion = motion_of(result, case.scenario)
        for front, back in pairs:
            assert motion.px(front)[-1] > motion.px(back)[-1], (case.id, front, back)


@pytest.mark.slow
def test_the_generator_is_deterministic_and_writes_the_shipped_file():
    """The shipped file is what the generator writes from seed 0 (regenerate it otherwise)."""
    text = (suites_dir() / "drive-suite.yaml").read_text(encoding="utf-8")
    assert suite_yaml(generate_suite(0)) == text


def test_a_small_generated_suite_reads_back(tmp_path):
    suite = generate_suite(3, counts={"tuning": 1, "heldout": 1}, templates=("merge", "yield"))
    path = tmp_path / "small.yaml"
    path.write_text(suite_yaml(suite), encoding="utf-8")
    loaded = load_suite(f"{path}:heldout")
    assert [c.template for c in loaded.cases] == ["merge", "yield"]
    assert all(c.seed >= HELDOUT_FROM for c in loaded.cases)


@pytest.mark.slow
def test_every_shipped_scenario_is_met_by_its_own_parameters(shipped):
    """The issue's rule: every scenario is solvable (its template's parameters meet it, with
    the real solver; about 2 s for the whole suite)."""
    missed = []
    for case in shipped.cases:
        ok, feedback = meets(case.scenario, case.params)
        if not ok:
            missed.append(f"{case.id}: {feedback}")
    assert not missed


@pytest.mark.slow
def test_no_shipped_scenario_is_met_without_tuning(shipped):
    """The baseline's untuned start (starting lanes and speeds, default weights) meets none:
    every scenario asks for tuning."""
    met = [c.id for c in shipped.cases if meets(c.scenario, neutral_start(c.scenario))[0]]
    assert not met


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "format: gamellm.suite/1\nname: x\nseed: 0\nheldout_from: 5\nscenarioz: []\n",
            "'scenarioz'",
        ),
        ("- 1\n", "expected a mapping"),
    ],
)
def test_a_malformed_suite_file_is_one_input_error(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match=message):
        load_suite(str(path))


def test_an_entry_whose_part_disagrees_with_its_seed_is_refused(tmp_path):
    suite = generate_suite(0, counts={"tuning": 1}, templates=("merge",))
    suite["scenarios"][0]["part"] = "heldout"
    path = tmp_path / "s.yaml"
    path.write_text(suite_yaml(suite), encoding="utf-8")
    with pytest.raises(InputError, match="part"):
        load_suite(str(path))
    data = load_yaml(suite_yaml(generate_suite(0, {"tuning": 1}, ("merge",))), "x")
    data["scenarios"][0]["truth"]["Nobody"] = {"lane": "left", "speed": 0.5}
    path.write_text(suite_yaml(data), encoding="utf-8")
    with pytest.raises(InputError, match="Nobody"):
        load_suite(str(path))


def test_an_order_that_cannot_hold_is_refused(tmp_path):
    data = load_yaml(suite_yaml(generate_suite(0, {"tuning": 1}, ("merge",))), "x")
    truth = data["scenarios"][0]["truth"]
    path = tmp_path / "s.yaml"
    for bad, message in [(["Nobody"], "'Nobody' is not another player"), (["Red"], "another")]:
        truth["Red"]["ahead_of"] = bad
        path.write_text(suite_yaml(data), encoding="utf-8")
        with pytest.raises(InputError, match=message):
            load_suite(str(path))
    truth["Red"]["ahead_of"] = ["Green"]  # Green (the merger) ends ahead of Red too
    path.write_text(suite_yaml(data), encoding="utf-8")
    with pytest.raises(InputError, match="end ahead of one another"):
        load_suite(str(path))


def test_unknown_names_and_parts_are_named():
    with pytest.raises(InputError, match="shipped: drive-suite"):
        load_suite("no-such-suite")
    with pytest.raises(InputError, match="unknown part 'held'"):
        load_suite("drive-suite:held")
