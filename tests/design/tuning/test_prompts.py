"""The motion template: slots from the data file, schema, validation, rendering, no values."""

from __future__ import annotations

import re

import jsonschema
import pytest

from gamellm.design.tuning.motion import load_template, motion_template

CARS = ["Red", "Green"]
LANES = ["left", "right"]


def _answer(**overrides):
    template = motion_template(CARS, LANES)
    data = {}
    for car in CARS:
        data[car] = {}
        for slot in template.slots[car]:
            data[car][slot.key] = 0.6 if slot.kind == "num" else slot.options[0]
    for key, value in overrides.items():
        car, slot = key.split("__")
        data[car][slot] = value
    return template, data


def test_template_has_number_and_choice_slots_per_car_with_lane_names():
    template = motion_template(CARS, LANES)
    kinds = {s.kind for s in template.slots["Green"]}
    assert kinds == {"num", "choice"}
    lane_slot = next(s for s in template.slots["Green"] if s.key == "lane")
    assert lane_slot.options == ("left", "right")
    # The model sees each line once for all cars, without the car's name or a default number.
    assert "lane | aims to drive in the {CHOICE: [left, right]} lane." in template.text()
    assert "speed | aims to drive at [NUM] m/s." in template.text()
    assert "<car>" not in template.text() and not re.search(r"\d", template.text())
    assert lane_slot.sentence == "Green aims to drive in the {CHOICE: [left, right]} lane."


def test_a_valid_answer_renders_a_description_without_slots():
    template, data = _answer(Green__lane="right", Green__speed=0.9)
    jsonschema.validate(data, template.schema())
    values = template.validate(data)
    text = template.render(values)
    assert "Green aims to drive in the right lane." in text
    assert "Green aims to drive at 0.9 m/s." in text
    assert "[NUM" not in text and "{CHOICE" not in text


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"Green__lane": "{CHOICE: [left, right]}"}, "unfilled slot"),
        ({"Green__speed": None}, "unfilled slot"),
        ({"Green__speed": float("nan")}, "finite"),
        ({"Green__lane": "middle"}, "not one of"),
        ({"Green__colour": "blue"}, "unknown slot"),
    ],
)
def test_bad_answers_are_rejected_with_a_reason(override, message):
    template, data = _answer(**override)
    with pytest.raises(ValueError, match=message):
        template.validate(data)


def test_missing_or_unknown_cars_are_rejected():
    template, data = _answer()
    del data["Red"]
    with pytest.raises(ValueError, match="Red: missing"):
        template.validate(data)
    _, data = _answer()
    data["Blue"] = {}
    with pytest.raises(ValueError, match="unknown car"):
        template.validate(data)


def test_prompts_suggest_no_cost_values():
    """Paper §3.1.1: no values or orders of magnitude for the cost parameters in any prompt."""
    for name in (
        "tune_system.txt",
        "motion_task.txt",
        "motion_user.txt",
        "cost_task.txt",
        "cost_user.txt",
        "cost_params.txt",
        "tune_round.txt",
        "tune_history.txt",
        "tune_brief.txt",
    ):
        text = load_template(name)
        assert not re.search(r"\d", text), f"{name} contains a number"


def test_the_system_message_states_ranges_and_no_values():
    """The numbers in the shared system message are the scene's, the goal's and the ranges."""
    from gamellm.design.tuning.llm_tuner import LLMTuner, param_table
    from gamellm.design.tuning.scene import scene_text
    from gamellm.games.trajectory import load_scenario

    scenario = load_scenario("tune_force_overtake")
    goal = scenario.raw["goal"]
    system = LLMTuner(None, scenario, goal)._system
    table = param_table(scenario)
    for part in (scene_text(scenario), goal, table):
        assert part in system
    rest = system.replace(scene_text(scenario), "").replace(goal, "").replace(table, "")
    assert not re.search(r"\d", rest)
    assert "target_speed: wanted speed in m/s, 0 to 1.5" in table
    assert "Weights (0.001 to 1000):" in table
    assert re.findall(r"\d[\d.]*", table) == ["0", "1.5", "0.001", "1000"]
    assert "w_terminal (optional)" in table and "w_lane (optional)" not in table
